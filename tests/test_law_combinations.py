"""Every model x bit_rock_law x friction_law: it runs, or it is refused at
fmi2ExitInitializationMode with a message naming both the model and the law.

The laws are one file each behind one operations table (fmu-src/drillstring/laws/),
shared by all models; the FE model's bit does not move axially, so the axial laws
(formation_contact, rgd) are refused for it.  A combination that runs must give
finite outputs with fmi2OK for 2 s of stick-slip drilling from rest at 1 ms steps.
"""

import itertools
import math

import numpy as np
import pytest

from fmu_session import Drillstring

MODELS = ["dlpm", "fe", "lumped"]
BIT_ROCK_LAWS = ["imposed_wob", "formation_contact", "rgd"]
FRICTION_LAWS = ["none", "karnopp_stribeck", "tanh_rational"]
REFUSED = {("fe", "formation_contact"), ("fe", "rgd")}
OUTPUTS = ["bit_speed", "surface_torque", "tob", "wob", "bit_angle", "twist", "bit_depth", "depth_of_cut"]

# a short FE string keeps the walk quick; the others use their defaults
START = {
    "fe": dict(pipe_length=1000.0, collar_length=200.0, fe_pipe_elements=8, fe_collar_elements=2),
    "dlpm": {},
    "lumped": {},
}


def configuration(model, bit_rock_law, friction_law):
    start = dict(
        START[model],
        string_model=model,
        bit_rock_law=bit_rock_law,
        friction_law=friction_law,
        drive_speed=60 * math.pi / 30,
    )
    if bit_rock_law == "rgd":
        start.update(bit_radius=0.108, wob_setpoint=0.0, hook_speed=30 / 3600)
    if bit_rock_law == "formation_contact":
        start.update(hook_speed=30 / 3600, formation_stiffness=50e6)
    return start


@pytest.mark.parametrize(
    "model,bit_rock_law,friction_law", list(itertools.product(MODELS, BIT_ROCK_LAWS, FRICTION_LAWS))
)
def test_combination_runs_or_is_refused_by_name(model, bit_rock_law, friction_law):
    ds = Drillstring(initialize=False, **configuration(model, bit_rock_law, friction_law))
    try:
        ds.fmu.enterInitializationMode()
        if (model, bit_rock_law) in REFUSED:
            from fmu_session import expect_error

            assert expect_error(ds.fmu.exitInitializationMode)
            errors = " ".join(ds.errors())
            assert f"bit_rock_law = {bit_rock_law}" in errors and f"string_model = {model}" in errors, errors
            return
        ds.fmu.exitInitializationMode()
        result = ds.run(2.0, h=1e-3, outputs=OUTPUTS)
        for name in OUTPUTS:
            assert np.all(np.isfinite(result[name])), name
        # the top turned: the surface angle (twist + bit angle) follows the 6.28 rad/s drive
        assert result["twist"][-1] + result["bit_angle"][-1] > 1.0
        assert not ds.errors()
    finally:
        ds.free()


@pytest.mark.parametrize("model", ["dlpm", "lumped"])
def test_rgd_gives_the_torque_whatever_the_friction_law(model):
    """rgd's torque on bit comes from the law itself (cutting and wear-flat forces),
    so friction_law must not change the result, bit for bit."""
    runs = []
    for friction_law in FRICTION_LAWS:
        with Drillstring(**configuration(model, "rgd", friction_law)) as ds:
            runs.append(ds.run(2.0, h=1e-3, outputs=["tob", "bit_speed"]))
    for other in runs[1:]:
        assert np.array_equal(runs[0]["tob"], other["tob"])
        assert np.array_equal(runs[0]["bit_speed"], other["bit_speed"])
    assert np.max(np.abs(runs[0]["tob"])) > 100.0  # the law did load the bit


@pytest.mark.parametrize("model", ["dlpm", "lumped"])
def test_a_bit_off_bottom_holds_no_torque_and_turns_when_the_twist_reaches_it(model):
    """formation_contact off bottom (the rock barely touched: formation_stiffness 1 N/m,
    no WOB setpoint), the top driven at 1 rad/s from rest, inputs held: the bit's static
    limit mu_s R W is next to nothing, so the torque on the bit stays within it and the
    bit turns once the twist arrives (the DLPM's front after L / c, 0.64 s for string B;
    the lumped chain at once).  Settled at rest under no torque and no limit, its stick
    roots started at exactly zero, which CVODE does not report when they leave it: the
    bit held 1802 N.m (dlpm) and 990 N.m (lumped) and never turned."""
    mu_static, bit_radius = 0.8, 0.1  # set here, so that the limit is known
    d = Drillstring(
        string_model=model,
        bit_rock_law="formation_contact",
        formation_stiffness=1.0,
        wob_setpoint=0.0,
        initial_state="rest",
        drive_speed=1.0,
        mu_static=mu_static,
        bit_radius=bit_radius,
    )
    try:
        r = d.run(4.0, h=1e-3, outputs=["bit_speed", "tob", "wob", "stuck"])
    finally:
        d.free()
    moving = r["time"][r["stuck"] == 0]
    limit = mu_static * bit_radius * r["wob"].max()
    print(
        f"{model}: WOB at most {r['wob'].max():.2e} N, |TOB| at most {np.abs(r['tob']).max():.2e} N.m "
        f"(limit {limit:.2e}); the bit first slips at {moving[0] if moving.size else math.nan:.3f} s, "
        f"turns at {r['bit_speed'][-1]:.3f} rad/s at the end"
    )
    assert r["wob"].max() < 1.0
    assert np.abs(r["tob"]).max() <= limit * (1 + 1e-9)
    assert moving.size and np.all(r["stuck"][r["time"] > 1.0] == 0)
    assert r["bit_speed"][-1] > 0.5


def test_a_bit_fed_onto_the_rock_from_rest_is_loaded_from_the_first_step():
    """rgd on the lumped chain from rest with no WOB setpoint, the hook feeding at 30
    m/h: the bit starts on the rock (depth of cut exactly 0), so the feed presses it in
    at once (the DLPM's bit waits for the axial front) and the law's
    WOB, c zeta eps a d + (d / d_c) sigma a l while the wear flats come into contact (c the
    cutting factor, fading over rgd_cut_band as the bit moves up), carries it from the
    first step (the law written out here from the RGD paper's forms).  The
    landing root started at exactly zero, which CVODE does not report when it leaves
    it: the lumped bit sank 2.3e-5 m into the rock without a load for 83 ms, then took
    5.7 kN at once."""
    start = configuration("lumped", "rgd", "none")
    with Drillstring(**dict(start, initial_state="rest")) as ds:
        r = ds.run(0.05, h=1e-3, outputs=["wob", "depth_of_cut", "bit_speed", "rop"])
    a, eps, zeta = start["bit_radius"], 60e6, 0.6  # rgd_intrinsic_energy, rgd_cutter_inclination defaults
    sigma, wear, d_c = 60e6, 1.2e-3, 1e-4  # rgd_contact_strength, rgd_wear_flat_length, rgd_contact_depth
    cut_band = 0.01  # rgd_cut_band: the cutters fade out over this much upward speed
    d = r["depth_of_cut"][1:]
    cutting = 0.5 * a * r["bit_speed"][1:] + zeta * r["rop"][1:]
    factor = np.clip(1 + np.minimum(cutting, 0) / (zeta * cut_band), 0, 1)
    law = factor * zeta * eps * a * d + np.minimum(d / d_c, 1.0) * sigma * a * wear
    print(f"depth of cut at 1 ms {d[0]:.3e} m, WOB {r['wob'][1]:.4g} N (law {law[0]:.4g} N)")
    assert d[0] > 0 and np.all(d > 0)
    assert r["wob"][1:] == pytest.approx(law, rel=1e-6, abs=1e-9)
