"""Tests of the numpy DLPM reference itself (tests/support/reference_dlpm.py).

Each test measures a physical claim against an independent source: a closed
form (tests/support/closed_form.py), an energy balance, or the expected behaviour
stated in docs/theory/dlpm.md ("Reference string B", DLPM paper section 4).
String B is the default parameter set; rates are in rad/s.
"""

import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

import closed_form as cf
from reference_dlpm import grid, simulate_dlpm

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
WOB = 97347.0  # N, string B


def upward_crossing_times(t, x, level):
    """Times [s] at which x rises through level (linear interpolation)."""
    i = np.nonzero((x[:-1] < level) & (x[1:] >= level))[0]
    frac = (level - x[i]) / (x[i + 1] - x[i])
    return t[i] + frac * (t[i + 1] - t[i])


def spectral_peak(t, x, w_lo, w_hi):
    """Frequency [rad/s] of the largest spectral peak of x in (w_lo, w_hi).

    Hann window and heavy zero padding, so the peak is located to a small
    fraction of the raw bin width 2 pi / T.
    """
    dt = t[1] - t[0]
    n_fft = 1 << 21
    spec = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x)), n_fft))
    w = 2.0 * math.pi * np.fft.rfftfreq(n_fft, dt)
    sel = (w > w_lo) & (w < w_hi)
    return w[sel][np.argmax(spec[sel])]


def energy_residual(res, bha_damping, drive_work=None):
    """Relative mismatch of work in vs dissipation + stored energy change.

    Speed mode: work in = integral(T1 w1 dt); dissipated = integral(tob w_b)
    + integral(C_b w_b^2); stored = change of string_energy.
    """
    t, wb = res["time"], res["bit_speed"]
    if drive_work is None:
        drive_work = trapezoid(res["surface_torque"] * res["surface_speed"], t)
    dissipated = trapezoid(res["tob"] * wb, t) + trapezoid(bha_damping * wb**2, t)
    stored = res["string_energy"][-1] - res["string_energy"][0]
    return (drive_work - dissipated - stored) / drive_work


@pytest.fixture(scope="module")
def stick_slip_60rpm():
    """String B from rest, table at 60 rpm, 60 s, 1 ms samples."""
    return simulate_dlpm({}, 60.0, drive_speed=60 * RPM)


def test_grid_length_error_is_below_one_per_mille():
    """Source: brief for the reference (delay error < 0.1 %), any geometry."""
    for params in ({}, {"collar_length": 200.0, "pipe_length": 1000.0}, {"collar_length": 37.0}):
        for section in grid(params, 2e-4, 1e-3)["sections"]:
            assert section["length_error"] < 1e-3, (params, section)


def test_free_bit_does_not_move_before_the_wave_travel_time():
    """Source: closed form tau = L sqrt(rho/G) and the single-wave response.

    A speed step w0 at the top of a string at rest reaches a free bit after
    tau; until the reflection returns (3 tau) the bit sees the incoming wave
    a = w0 only: J_b w' = 2 Z w0 - (Z + C_b) w, so
    w(t) = 2 Z w0 / (Z + C_b) (1 - exp(-(Z + C_b)(t - tau) / J_b)).
    """
    params = {"friction_law": "none"}
    h = 2e-4
    w0 = 0.1
    res = simulate_dlpm(params, 2.5, dt=h, drive_speed=w0, output_interval=h)
    t, wb = res["time"], res["bit_speed"]
    tau = cf.wave_travel_time(params)
    z = cf.impedance(params)
    jb, cb = cf.STRING_B["bha_inertia"], cf.STRING_B["bha_damping"]

    before = t < tau - 2 * h
    assert np.max(np.abs(wb[before])) == 0.0

    after = (t > tau + 2 * h) & (t < 3 * tau - 2 * h)
    assert np.all(wb[after] > 0.0)
    w_inf = 2 * z * w0 / (z + cb)
    expected = w_inf * (1 - np.exp(-(z + cb) * (t[after] - tau) / jb))
    assert np.max(np.abs(wb[after] - expected)) < 1e-3 * w_inf


def test_free_bit_rings_at_the_first_closed_form_frequency():
    """Source: closed_form.torsional_frequencies (clamped top, J_b at bit).

    Friction none and C_b = 0 make the string lossless, so the ringing after
    a small speed step is the undamped modes of the closed-form equation
    Z cos(kL) = w J_b sin(kL).
    """
    params = {"friction_law": "none", "bha_damping": 0.0}
    res = simulate_dlpm(params, 300.0, dt=1e-3, drive_speed=0.1, output_interval=1e-2)
    w1 = cf.torsional_frequencies(params, 2)[0]
    measured = spectral_peak(res["time"], res["bit_speed"], 0.5 * w1, 1.5 * w1)
    assert abs(measured / w1 - 1) < 0.01


def test_collar_joint_rings_at_the_transfer_matrix_frequencies():
    """Source: closed_form.torsional_frequencies, two sections chained.

    Pipe 1000 m + collar 200 m (string A geometry) with a nearly free bit
    (J_b = 1 kg.m2): the first three ringing peaks must match the roots of
    the transfer-matrix equation, which checks the joint scattering.
    """
    params = {
        "friction_law": "none",
        "bha_damping": 0.0,
        "bha_inertia": 1.0,
        "pipe_length": 1000.0,
        "pipe_id": 0.095,
        "collar_length": 200.0,
    }
    res = simulate_dlpm(params, 300.0, dt=1e-3, drive_speed=0.1, output_interval=1e-2)
    for w_cf in cf.torsional_frequencies(params, 3):
        measured = spectral_peak(res["time"], res["bit_speed"], 0.8 * w_cf, 1.2 * w_cf)
        assert abs(measured / w_cf - 1) < 0.01, (w_cf, measured)


def test_closed_form_frequencies_of_string_a_match_the_thesis_fe_table():
    """Source: thesis Table 5-3 (FE, 20 pipe + 4 collar elements), rad/s.

    The exact continuous frequencies (bit free, J_b = 0) lie at or below the
    consistent-mass FE values (Rayleigh-Ritz bound) and close to them.
    """
    params = {"pipe_length": 1000.0, "pipe_id": 0.095, "collar_length": 200.0, "bha_inertia": 0.0}
    fe = np.array([1.705, 10.1197, 19.8168, 29.7083, 39.699])
    exact = cf.torsional_frequencies(params, 5)
    rel = fe / exact - 1
    assert abs(rel[0]) < 1e-3
    assert np.all(rel > -1e-4) and np.all(rel < 0.02)


def test_energy_audit_closes_in_stick_slip(stick_slip_60rpm):
    """Source: energy balance of the lossless line with lumped ends.

    Drive work = bit friction and damping dissipation + change of the
    stored string energy, within 1 % over 60 s of stick-slip. The stored
    energy is only a few per cent of the work, so the mismatch must also be
    below 1 % of the swing of string_energy over the cycle.
    """
    res = stick_slip_60rpm
    assert res["stuck"].any()
    residual = energy_residual(res, cf.STRING_B["bha_damping"])
    assert abs(residual) < 0.01
    work = trapezoid(res["surface_torque"] * res["surface_speed"], res["time"])
    swing = np.ptp(res["string_energy"])
    assert abs(residual) * work < 0.01 * swing


def test_energy_audit_closes_in_torque_mode():
    """Source: energy balance with the drive inertia in the string energy.

    Work of the drive torque = drive damping + bit dissipation + change of
    string_energy (which then includes 0.5 J_d w1^2), within 1 %.
    """
    torque = 12000.0
    res = simulate_dlpm({"drive_mode": "torque"}, 30.0, drive_torque=torque)
    t, w1 = res["time"], res["surface_speed"]
    assert np.ptp(w1) > 1.0  # the drive really moved
    cd = cf.STRING_B["drive_damping"]
    net_work = trapezoid(torque * w1 - cd * w1**2, t)
    residual = energy_residual(res, cf.STRING_B["bha_damping"], net_work)
    assert abs(residual) < 0.01


def test_string_b_sticks_and_slips_at_60_rpm(stick_slip_60rpm):
    """Source: docs/theory/dlpm.md string B / DLPM paper section 4.

    Below the critical speed the bit sticks and slips; in the slip phase it
    peaks at 2-3 x the table speed (checked here as 1.5-4 x), measured on
    the limit cycle after the first 20 s.
    """
    res = stick_slip_60rpm
    late = res["time"] >= 20.0
    omega = 60 * RPM
    stuck_fraction = res["stuck"][late].mean()
    peak_ratio = res["bit_speed"][late].max() / omega
    assert stuck_fraction > 0.1
    assert 1.5 < peak_ratio < 4.0
    periods = np.diff(upward_crossing_times(res["time"][late], res["bit_speed"][late], 2 * omega))
    assert len(periods) >= 3
    assert np.ptp(periods) < 0.1 * periods.mean()  # a regular limit cycle


def test_bit_torque_follows_the_karnopp_stribeck_law(stick_slip_60rpm):
    """Source: docs/theory/bit_rock.md Karnopp friction with Stribeck decay (eq. 9-12).

    Sliding: tob = T_c(w_b) sign(w_b). Stuck: the string holds the bit with
    0 < tob <= T_s = R_b W mu_s (the table winds the string up forward).
    A stick phase ends when the applied torque exceeds T_s, so the first
    sample after it reports about T_s (break-away friction, or sliding
    friction at a still small speed). The applied torque can jump across
    T_s between samples (wave fronts stay sharp in the lossless line), so
    the last stuck sample may be well below T_s.
    """
    res = stick_slip_60rpm
    wb, tob, stuck = res["bit_speed"], res["tob"], res["stuck"] == 1
    band = cf.STRING_B["karnopp_band"]
    sliding = np.abs(wb) >= band
    expected = np.array([math.copysign(cf.coulomb_torque({}, w, WOB), w) for w in wb[sliding]])
    assert np.allclose(tob[sliding], expected, rtol=1e-12)

    t_s = cf.STRING_B["bit_radius"] * WOB * cf.STRING_B["mu_static"]
    late = res["time"] >= 20.0
    held = tob[stuck & late]
    assert np.all(held > 0.0) and np.all(held <= t_s)
    ends = np.nonzero(stuck[:-1] & ~stuck[1:] & late[:-1])[0]
    assert len(ends) >= 3
    assert np.allclose(tob[ends + 1], t_s, rtol=0.01)


def test_string_b_stops_sticking_at_200_rpm():
    """Source: docs/theory/dlpm.md string B (stick-slip only below a critical speed).

    At 200 rpm with gamma_b = 0.9 the start-up transient may stick, but
    after 60 s the bit no longer sticks.
    """
    res = simulate_dlpm({"stribeck_decay": 0.9}, 120.0, drive_speed=200 * RPM)
    late = res["time"] >= 60.0
    assert not res["stuck"][late].any()
    assert res["bit_speed"][late].min() > 0.5 * 200 * RPM


@pytest.mark.parametrize("mode", ["speed", "torque"])
def test_steady_initial_state_is_an_equilibrium(mode):
    """Source: closed_form.steady_torque and the stiffness L / (G J_p).

    Started steady at 200 rpm (torque mode: drive torque = T + C_d Omega),
    the string stays steady: speeds, torque and twist do not move.
    """
    omega = 200 * RPM
    params = {"initial_state": "steady", "drive_mode": mode}
    torque = cf.steady_torque(params, omega, WOB)
    drive = torque + cf.STRING_B["drive_damping"] * omega
    res = simulate_dlpm(params, 20.0, drive_speed=omega, drive_torque=drive)
    section = cf.line_sections(params)[0]
    twist = torque * section["L"] / section["GJ"]
    assert np.allclose(res["bit_speed"], omega, rtol=1e-9)
    assert np.allclose(res["surface_speed"], omega, rtol=1e-9)
    assert np.allclose(res["surface_torque"], torque, rtol=1e-9)
    assert np.allclose(res["twist"], twist, rtol=1e-3)
    assert not res["stuck"].any()


def test_stick_slip_does_not_depend_on_the_karnopp_band():
    """Source: docs/theory/dlpm.md string B (band between 1e-6 and 1e-3 rad/s)."""
    omega = 60 * RPM
    stats = []
    for band in (1e-6, 1e-3):
        res = simulate_dlpm({"karnopp_band": band}, 40.0, drive_speed=omega)
        late = res["time"] >= 20.0
        periods = np.diff(upward_crossing_times(res["time"][late], res["bit_speed"][late], 2 * omega))
        stats.append((res["stuck"][late].mean(), res["bit_speed"][late].max(), periods.mean()))
    (f1, p1, t1), (f2, p2, t2) = stats
    assert abs(f1 - f2) < 0.01
    assert abs(p1 / p2 - 1) < 0.01
    assert abs(t1 / t2 - 1) < 0.01
