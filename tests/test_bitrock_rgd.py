"""Richard-Germay-Detournay bit-rock law (bit_rock_law = rgd) on the lumped model
with the Aarsnes-Detournay dimensional case (lumped_cases.RGD_CASE), against the
law's closed-form steady relations and a linear stability analysis of the steady
state (tests/support/rgd_stability.py: characteristic equation of the delay equations,
roots counted by the argument principle; written from the law, not from the C)."""

import math

import numpy as np
import pytest

from fmu_session import Drillstring
from lumped_cases import FEED, RGD_CASE
from rgd_stability import steady, unstable_roots

RPM = math.pi / 30
LAW = dict(a=0.108, eps=60e6, zeta=0.6, sigma=60e6, wear=1.2e-3, mu=0.6, gamma=1.0)
OUTS = ["bit_speed", "stuck", "wob", "tob", "rop", "depth_of_cut", "bit_bounce"]


def perturbed_steady_run(rpm, t_end=60.0, **kw):
    """Start in steady drilling, nudge the drive speed by 0.1 % for one second."""
    omega = rpm * RPM
    params = dict(RGD_CASE, initial_state="steady", drive_speed=omega, **kw)
    with Drillstring(**params) as fmu:
        r = fmu.run(
            t_end, h=1e-2, outputs=OUTS, inputs=lambda t: {"drive_speed": omega * (1.001 if 1.0 <= t < 2.0 else 1.0)}
        )
        assert not fmu.errors()
    return r


def window(r, name, a, b):
    m = (r["time"] > a) & (r["time"] <= b)
    return r[name][m]


@pytest.mark.parametrize("rpm", [120.0, 180.0])
def test_steady_drilling_under_imposed_feed_has_the_closed_form_depth_of_cut_and_forces(rpm):
    """Hook fed at 30 m/h, a stable operating point: after a perturbation the bit
    drills at ROP = V with d = 2 pi V/Omega per revolution (the delay is the time of
    one blade passage at this speed, not a fixed one: two speeds, two depths),
    W = zeta eps a d + sigma a l and T = eps a^2 d/2 + mu gamma a sigma a l/2."""
    omega = rpm * RPM
    d, W, T = steady(omega, FEED, **LAW)
    r = perturbed_steady_run(rpm)
    assert np.ptp(window(r, "bit_speed", 1.0, 10.0)) > 1e-3 * omega  # the nudge was felt
    for name, value in (("rop", FEED), ("depth_of_cut", d), ("wob", W), ("tob", T), ("bit_speed", omega)):
        np.testing.assert_allclose(window(r, name, 50.0, 60.0), value, rtol=2e-4, err_msg=name)


def test_steady_drilling_under_constant_hook_load_has_the_closed_form_rate_of_penetration():
    """A hook that holds a constant load (axial_stiffness = axial_damping = 0): the
    bit carries W0 = 40 kN, so d = (W0 - sigma a l)/(zeta eps a) and the rate of
    penetration is ROP = Omega d/(2 pi) (closed form of the same law)."""
    W0, omega = 40e3, 150 * RPM
    d = (W0 - LAW["sigma"] * LAW["a"] * LAW["wear"]) / (LAW["zeta"] * LAW["eps"] * LAW["a"])
    _, W, T = steady(omega, omega * d / (2 * math.pi), **LAW)
    r = perturbed_steady_run(150.0, axial_stiffness=0.0, axial_damping=0.0, wob_setpoint=W0)
    assert W == pytest.approx(W0, rel=1e-12)
    for name, value in (("depth_of_cut", d), ("rop", omega * d / (2 * math.pi)), ("wob", W0), ("tob", T)):
        np.testing.assert_allclose(window(r, name, 50.0, 60.0), value, rtol=2e-4, err_msg=name)


def test_operating_points_oscillate_where_linear_stability_says_and_only_there():
    """Linear stability of steady drilling (rgd_stability.py) puts the boundary of
    this case between 100 and 110 RPM.  Nudged from steady drilling, the FMU's bit
    speed oscillation grows at 60 and 90 RPM (inside: at 60 RPM to a swing larger
    than the drive speed itself) and dies out at 120 and 180 RPM (outside)."""
    chain = ([97.5, 197.5], [938.0, 938.0], [0.0, 0.0], [0.0, 300.0])
    axial = (RGD_CASE["axial_mass"], RGD_CASE["axial_stiffness"], RGD_CASE["axial_damping"])
    law = (4, LAW["a"], LAW["eps"], LAW["zeta"])
    for rpm in (60.0, 90.0, 120.0, 180.0):
        unstable = unstable_roots(chain, axial, law, rpm * RPM, FEED) > 0
        r = perturbed_steady_run(rpm)
        nudge = 1e-3 * rpm * RPM
        late = np.ptp(window(r, "bit_speed", 40.0, 60.0))
        print(
            f"{rpm} RPM: linearly {'unstable' if unstable else 'stable'}, bit speed range 40-60 s "
            f"{late / nudge:.3g} x the nudge, stuck {window(r, 'stuck', 40.0, 60.0).mean():.3f}"
        )
        assert unstable == (rpm < 105.0)
        if unstable:
            assert late > 100 * nudge
        else:
            assert late < 0.1 * nudge
        if rpm == 60.0:
            assert late > rpm * RPM


def test_bit_at_rest_on_bottom_indents_until_the_cutting_force_carries_the_load():
    """Drive at rest, constant hook load W0: the bit sinks into the rock until the
    cutting force of the depth it pressed in (zeta eps a d, d = N x: every blade
    presses into its own groove) plus the wear-flat contact carries W0 - a static
    balance of the law with no rotation, no bounce and no sticking torque lost."""
    W0 = 20e3
    params = dict(RGD_CASE, drive_speed=0.0, axial_stiffness=0.0, axial_damping=2e5, wob_setpoint=W0, hook_speed=0.0)
    with Drillstring(**params) as fmu:
        r = fmu.run(20.0, h=1e-2, outputs=OUTS + ["bit_depth"])
    full = LAW["sigma"] * LAW["a"] * LAW["wear"]
    cut = LAW["zeta"] * LAW["eps"] * LAW["a"]
    d_c = 1e-4  # rgd_contact_depth default
    d = W0 / (cut + full / d_c) if W0 < cut * d_c + full else (W0 - full) / cut
    assert r["stuck"].all() and not r["bit_bounce"][1:].any()
    assert r["wob"][-1] == pytest.approx(W0, rel=1e-6)
    assert r["depth_of_cut"][-1] == pytest.approx(d, rel=1e-6)
    assert r["bit_depth"][-1] == pytest.approx(d / 4, rel=1e-6)
