"""Deviated wells and wall friction (issue 12), measured on the FMU.

Independent sources: the closed forms of a J-well (a vertical section, a circular
build arc and a straight hold) written out here from first principles - buoyed
weight, tension times curvature in the arc, side force w sin(theta) in the hold -
and, for the dynamics, the references in tests/support/ written separately
(soft_string.py: Johancsik's torque and drag on stations; wall_string_reference.py:
a finite-difference string with distributed Karnopp friction).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from support.fmu_session import Drillstring

G = 9.80665
STEEL = 7850.0
PIPE_OD, PIPE_ID = 0.127, 0.10861
AREA = math.pi / 4 * (PIPE_OD**2 - PIPE_ID**2)
R_O = PIPE_OD / 2
AXIAL_MASS = 40000.0  # the table's default: the BHA point mass at the bit

# a 2500 m J-well: vertical to 500 m, 3 deg/30 m to 60 deg, then straight
J_WELL = dict(
    pipe_length=2500.0,
    kickoff_depth=500.0,
    build_rate=math.radians(3) / 30,
    hold_inclination=math.radians(60),
)
OUTPUTS = ["bit_speed", "surface_speed", "surface_torque", "tob", "bit_angle", "twist", "stuck", "hook_load"]


def run(stop=3.0, h=1e-3, outputs=OUTPUTS, inputs=None, **params):
    d = Drillstring(string_model="dlpm", **params)
    try:
        return d.run(stop, h=h, outputs=outputs, inputs=inputs)
    finally:
        d.free()


def j_well_tension(mud_density, wob, kickoff, build_rate, hold, length):
    """Tension profile of the frictionless soft string in the J-well: T at the
    bit, at the end of the build (top of the hold), and T(phi) in the arc."""
    w = AREA * (STEEL - mud_density) * G
    hold_length = length - kickoff - hold / build_rate
    t_bit = -wob + AXIAL_MASS * G * (1 - mud_density / STEEL) * math.cos(hold)
    t_hold_top = t_bit + w * math.cos(hold) * hold_length
    arc = lambda phi: t_hold_top + w / build_rate * (math.sin(hold) - math.sin(phi))  # noqa: E731
    return w, hold_length, t_bit, t_hold_top, arc


def test_vertical_well_without_wall_friction_is_bit_identical():
    """A vertical J-well (no hold inclination, or no build) and wall friction 0
    change nothing: every output of a stick-slip run equal bit for bit."""
    base = run()
    for extra in (dict(kickoff_depth=300.0, build_rate=0.002), dict(hold_inclination=0.5), dict(wall_segments=7)):
        other = run(**extra)
        for name in OUTPUTS:
            np.testing.assert_array_equal(other[name], base[name], err_msg=f"{name} with {extra}")


def test_deviated_well_without_friction_changes_only_the_hook_load():
    """The path alone does not load the torsion: the torsional outputs of the
    vertical well bit for bit; the hook load is the buoyed weight's axial part."""
    base = run(pipe_length=J_WELL["pipe_length"])
    mud = 1200.0
    dev = run(mud_density=mud, **J_WELL)
    for name in OUTPUTS[:-1]:
        np.testing.assert_array_equal(dev[name], base[name], err_msg=name)
    wob = 97347.0  # the default wob_setpoint
    w, hold_length, t_bit, t_hold_top, arc = j_well_tension(
        mud, wob, J_WELL["kickoff_depth"], J_WELL["build_rate"], J_WELL["hold_inclination"], J_WELL["pipe_length"]
    )
    expected = arc(0.0) + w * J_WELL["kickoff_depth"]
    assert dev["hook_load"][-1] == pytest.approx(expected, rel=1e-6)
    assert base["hook_load"][-1] == pytest.approx(
        (AREA * STEEL * J_WELL["pipe_length"] + AXIAL_MASS) * G - wob, rel=1e-12
    )


@pytest.mark.parametrize("segments", [20, 100])
def test_steady_rotation_torque_rises_by_the_dynamic_wall_friction(segments):
    """Rotating off bottom at a steady speed in the J-well: the surface torque is the
    BHA damping plus mu_d r_o integral(N ds), N = w sin(theta) in the hold and
    |T b - w sin(phi)| in the build arc (closed form, integrated by quad)."""
    mu, ratio, omega, bha_damping = 0.3, 0.65, 2.0, 50.0
    w, hold_length, t_bit, t_hold_top, arc = j_well_tension(
        0.0, 0.0, J_WELL["kickoff_depth"], J_WELL["build_rate"], J_WELL["hold_inclination"], J_WELL["pipe_length"]
    )
    b, hold = J_WELL["build_rate"], J_WELL["hold_inclination"]
    arc_force, _ = quad(lambda phi: abs(arc(phi) * b - w * math.sin(phi)) / b, 0.0, hold, limit=200)
    normal = w * math.sin(hold) * hold_length + arc_force
    expected = ratio * mu * R_O * normal + bha_damping * omega
    r = run(
        stop=2.0,
        initial_state="steady",
        drive_speed=omega,
        wob_setpoint=0.0,
        wall_friction=mu,
        wall_friction_ratio=ratio,
        wall_segments=segments,
        bha_damping=bha_damping,
        outputs=["surface_torque", "bit_speed", "wall_torque", "stuck_length"],
        **J_WELL,
    )
    assert np.all(np.isfinite(r["surface_torque"]))
    np.testing.assert_allclose(r["surface_torque"], expected, rtol=2e-3)
    np.testing.assert_allclose(r["bit_speed"], omega, rtol=1e-6)
    np.testing.assert_allclose(r["wall_torque"], expected - bha_damping * omega, rtol=2e-3)
    assert np.all(r["stuck_length"] == 0)


def off_bottom_stick_slip(stop=20.0, **extra):
    """The J-well rotated from rest off bottom, the top speed ramped to 1 rad/s in 5 s."""
    params = dict(wob_setpoint=0.0, drive_speed=0.0, wall_friction=0.3, **J_WELL)
    params.update(extra)
    return run(
        stop=stop,
        outputs=["surface_torque", "surface_speed", "bit_speed", "string_energy", "wall_work", "stuck_length"],
        inputs=lambda t: {"drive_speed": min(t / 5.0, 1.0)},
        **params,
    )


def test_wall_friction_only_dissipates_and_the_energy_balances():
    """Off-bottom stick-slip: the wall's work never decreases (friction never drives an
    element), and the work of the top drive equals the energy stored in the string plus
    the wall's work plus the BHA damping's (bha_damping * bit speed^2), within 0.5 % of
    the input work."""
    r = off_bottom_stick_slip(bha_damping=50.0)
    assert np.all(np.isfinite(r["surface_torque"]))
    assert np.all(np.diff(r["wall_work"]) >= 0)
    assert r["wall_work"][-1] > 0
    t = r["time"]
    power_in = r["surface_torque"] * r["surface_speed"]
    work_in = np.concatenate([[0], np.cumsum(0.5 * (power_in[1:] + power_in[:-1]) * np.diff(t))])
    damping = 50.0 * r["bit_speed"] ** 2
    work_damping = np.concatenate([[0], np.cumsum(0.5 * (damping[1:] + damping[:-1]) * np.diff(t))])
    balance = work_in - (r["string_energy"] - r["string_energy"][0]) - r["wall_work"] - work_damping
    assert np.max(np.abs(balance)) < 5e-3 * work_in[-1]
    assert r["stuck_length"].max() == pytest.approx(J_WELL["pipe_length"])  # all held at the start


def j_well_tripping_hook_load(mu, v):
    """Hook load while tripping without rotation (closed form in the hold, the arc's
    capstan-like ODE dT/dphi integrated by solve_ivp, the vertical part's weight)."""
    from scipy.integrate import solve_ivp

    w, hold_length, t_bit, _, _ = j_well_tension(
        0.0, 0.0, J_WELL["kickoff_depth"], J_WELL["build_rate"], J_WELL["hold_inclination"], J_WELL["pipe_length"]
    )
    b, hold, sign = J_WELL["build_rate"], J_WELL["hold_inclination"], math.copysign(1.0, v)
    # friction against the motion: pulling out (v < 0) adds to the tension going up
    t_hold_top = t_bit + w * hold_length * (math.cos(hold) - sign * mu * math.sin(hold))

    def dT_dphi(phi, T):  # going up the arc phi decreases: dT/dphi = -(dT/ds) / b
        return [-(w * math.cos(phi) - sign * mu * abs(T[0] * b - w * math.sin(phi))) / b]

    arc = solve_ivp(dT_dphi, (hold, 0.0), [t_hold_top], rtol=1e-11, atol=1e-6)
    return arc.y[0, -1] + w * J_WELL["kickoff_depth"]


@pytest.mark.parametrize("hook_speed", [-0.2, 0.2])
def test_hook_load_while_tripping_follows_the_drag(hook_speed):
    """Pulling out (hook_speed < 0) and running in (> 0) the J-well without rotation,
    bit off bottom: the hook load of the soft string with drag mu_d N against the
    motion (closed form and an ODE in the arc), within 0.1 %."""
    mu, ratio = 0.3, 0.65
    r = run(
        stop=0.5,
        wob_setpoint=0.0,
        drive_speed=0.0,
        hook_speed=hook_speed,
        wall_friction=mu,
        wall_friction_ratio=ratio,
        outputs=["hook_load", "surface_torque", "wall_torque"],
        **J_WELL,
    )
    expected = j_well_tripping_hook_load(mu * ratio, hook_speed)
    static = j_well_tripping_hook_load(0.0, hook_speed)
    assert abs(expected - static) > 0.1 * static  # the drag is large here
    np.testing.assert_allclose(r["hook_load"], expected, rtol=1e-3)
    np.testing.assert_allclose(r["surface_torque"], 0.0, atol=1e-6)  # no rotation, no torque


# ---- against the independent references of tests/support -------------------------

SURVEY = """md [m],inclination [deg],azimuth [deg]
0,0,0
400,0,0
900,25,40
1500,55,95
2300,55,95
"""


def soft_string_reference(params, survey_path=None, **case):
    """Johancsik's torque and drag from tests/support/soft_string.py for FMU parameters."""
    from soft_string import j_well, read_survey_csv, torque_drag

    sections = [(params["pipe_length"], PIPE_OD, PIPE_ID)]
    if params.get("collar_length", 0.0) > 0:
        sections.append((params["collar_length"], 0.2286, 0.0762))
    length = sum(s[0] for s in sections)
    if survey_path:
        survey = read_survey_csv(survey_path)
    else:
        survey = j_well(params["kickoff_depth"], params["build_rate"], params["hold_inclination"], length)
    return torque_drag(
        survey, sections, mud_density=params.get("mud_density", 0.0), bottom_mass=AXIAL_MASS, elements=4000, **case
    )


@pytest.fixture(params=["j-well, collar, mud", "3-D survey file", "horizontal section"])
def well(request, tmp_path):
    if request.param == "3-D survey file":
        path = tmp_path / "survey.csv"
        path.write_text(SURVEY)
        return dict(pipe_length=2300.0, well_trajectory=str(path)), str(path)
    if request.param == "horizontal section":
        # vertical to 500 m, 5 deg/30 m to 90 deg (at 1040 m), then 1260 m horizontal
        horizontal = dict(kickoff_depth=500.0, build_rate=math.radians(5) / 30, hold_inclination=math.pi / 2)
        return dict(horizontal, pipe_length=2300.0), None
    return dict(J_WELL, pipe_length=2300.0, collar_length=200.0, mud_density=1200.0), None


@pytest.mark.parametrize(
    "operation, omega, v, wob",
    [
        ("rotating off bottom", 2.0, 0.0, 0.0),
        ("rotating on bottom", 2.0, 0.0, 60e3),
        ("pulling out", 0.0, -0.3, 0.0),
        ("running in", 0.0, 0.3, 0.0),
        ("running in while rotating", 2.0, 0.3, 0.0),
    ],
)
def test_torque_and_drag_match_the_soft_string_reference(well, operation, omega, v, wob):
    """Steady surface torque (less the bit's torque and the BHA damping) and hook load of
    each operation against the soft-string reference of tests/support (stations,
    minimum curvature, Johancsik increments), within 1 %."""
    params, survey = well
    mu, ratio = 0.25, 0.65
    r = run(
        stop=1.0,
        initial_state="steady" if omega else "rest",
        drive_speed=omega,
        hook_speed=v,
        wob_setpoint=wob,
        wall_friction=mu,
        wall_friction_ratio=ratio,
        outputs=["surface_torque", "tob", "hook_load", "bit_speed"],
        **params,
    )
    expected = soft_string_reference(params, survey, mu=mu * ratio, wob=wob, axial_speed=v, rotation_speed=omega)
    wall_torque = r["surface_torque"][-1] - r["tob"][-1] - 50.0 * r["bit_speed"][-1]
    assert r["hook_load"][-1] == pytest.approx(expected["hook_load"], rel=1e-2)
    if omega:
        assert wall_torque == pytest.approx(expected["surface_torque"], rel=1e-2)
    else:
        assert abs(r["surface_torque"][-1]) < 1e-6


def first_motion(r, name="bit_speed", threshold=1e-3):
    moving = np.nonzero(r[name] > threshold)[0]
    assert moving.size, f"{name} never exceeds {threshold}"
    return moving[0]


def test_string_breaks_free_from_the_top_down_at_aarsnes_and_shors_closed_forms():
    """Turned slowly from rest (0.4 rad/s, below a Karnopp band of 2 rad/s so that the
    sliding part holds the static level), the string frees from the top down and the
    bit first moves when the surface torque reaches tau_max = integral mu_s N r_o ds and
    the top has turned by the twist integral tau(s)/(G J) ds (Aarsnes & Shor 2018; the
    closed forms of tests/support/wall_string_reference.py on the soft string's N):
    within 1 % for 50 to 200 elements."""
    import wall_string_reference as ref

    params = dict(J_WELL, wall_friction=0.3, wall_karnopp_band=2.0, wob_setpoint=0.0)
    kwargs, _ = ref.wall_string_case(dict(params), bottom_mass=AXIAL_MASS)
    tau_max = ref.break_free_torque(kwargs["side_force"], 0.3, kwargs["pipe"])
    twist = ref.break_free_twist(kwargs["side_force"], 0.3, kwargs["pipe"])
    speeds = [f"string_speed_{k}" for k in (4, 8, 12, 16)]
    for segments in (50, 200):
        r = run(
            stop=50.0,
            h=5e-3,
            drive_speed=0.4,
            wall_segments=segments,
            outputs=["bit_speed", "surface_torque", "twist", "bit_angle"] + speeds,
            **params,
        )
        k = first_motion(r)
        assert r["surface_torque"][k] == pytest.approx(tau_max, rel=1e-2), segments
        assert r["twist"][k] + r["bit_angle"][k] == pytest.approx(twist, rel=1e-2), segments
        starts = [first_motion(r, name) for name in speeds]
        assert starts == sorted(starts) and starts[-1] < k, (segments, starts, k)


def slip_cycles(t, torque, bit, band, stuck_time, stuck, contact):
    """(peak, trough, release time) of each slip of an off-bottom cycle: a slip starts when the
    bit first exceeds 3 bands (after a re-stick) and ends when half the contact length is held
    again; peak: the largest surface torque since the previous slip, trough: the smallest during it."""
    out, start, prev = [], 0, 0
    while True:
        fast = np.flatnonzero(bit[start:] > 3.0 * band)
        if not fast.size:
            return out
        i = start + fast[0]
        held = np.flatnonzero((stuck_time > t[i]) & (stuck >= 0.5 * contact))
        if not held.size:
            return out
        end = np.searchsorted(t, stuck_time[held[0]], side="right")
        out.append((torque[prev : i + 1].max(), torque[i:end].min(), t[i]))
        start = prev = end


def test_off_bottom_stick_slip_cycles_between_tau_max_and_tau_min():
    """Aarsnes & Shor's quasi-static cycle off bottom: the surface torque swings between tau_max =
    integral mu_s N r_o ds and tau_min = tau_max (2 f - 1) (lower_torque_level of
    tests/support/wall_string_reference.py) once the three conditions of a whole-string release
    hold (measured in this J-well):
    - top speed V below the Karnopp band b, so that the sliding part keeps the static level while
      the twist runs down (above it the string frees top-down at the dynamic level, at about 0.7
      tau_max).  A DLPM node takes the dynamic level when its speed under it would reach b: V +
      (1 - f) F_node / (Zu + Zl) < b, about 0.05 rad/s of margin at 200 elements, 0.025 at 400
      (at 200, V = 0.4 and b = 0.5 let a part of the string slip early; 0.2 and 0.25 lose the cycle);
    - 2 V above b: the free end doubles the speed of the creeping wave arriving at it, so the
      bottom drops to the dynamic level as the whole string reaches the static one, and the drop
      runs up the string (V = 0.2 b creeps for ever; at V = 0.6 b the swing stops at 0.31-0.37
      tau_max);
    - a light, undamped bottom: BHA 10 kg.m2 against the pipe's 233 (at 30 kg.m2 the troughs are
      0.26-0.30 tau_max; with string B's 528 kg.m2 and 50 N.m.s/rad the string re-sticks and frees
      twice during the bit's 3 s swing and the lowest torque is 0.35-0.42 tau_max, 0.24-0.28 in
      the reference).
    Then, at V = 0.8 b, every cycle's peak is tau_max + Z V (Z the pipe's impedance: the torque
    of the creeping wave; within 0.2 % of tau_max), the trough mirrors the peak about the dynamic
    level f tau_max (their mean within 0.5 %), and so the trough tends to tau_min as V -> 0: -5 to
    -8 % at V = 0.8 rad/s, -3 % at 0.4 (Z V is 1.75 % of tau_max at 0.8).  The independent finite-difference reference
    (simulate_wall_string, 200 cells) gives the same cycles: troughs within 3.5 %, release times
    within 0.5 %."""
    import wall_string_reference as ref

    ratio, contact = 0.65, J_WELL["pipe_length"] - J_WELL["kickoff_depth"]
    params = dict(
        J_WELL, wall_friction=0.3, wall_friction_ratio=ratio, wob_setpoint=0.0, bha_inertia=10.0, bha_damping=0.0
    )
    kwargs, _ = ref.wall_string_case(dict(params), bottom_mass=AXIAL_MASS)
    tau_max = ref.break_free_torque(kwargs["side_force"], 0.3, kwargs["pipe"])
    tau_min = ref.lower_torque_level(tau_max, ratio)
    z = ref.polar_moment(PIPE_OD, PIPE_ID) * math.sqrt(ref.SHEAR_MODULUS * ref.DENSITY)
    worst = {}
    for speed in (0.8, 0.4):
        band = speed / 0.8
        stop = 2.3 * ref.break_free_twist(kwargs["side_force"], 0.3, kwargs["pipe"]) / speed + 5.0  # two cycles
        r = run(
            stop=stop,
            h=5e-3,
            drive_speed=speed,
            wall_karnopp_band=band,
            wall_segments=400,
            outputs=["bit_speed", "surface_torque", "stuck_length"],
            **params,
        )
        got = slip_cycles(r["time"], r["surface_torque"], r["bit_speed"], band, r["time"], r["stuck_length"], contact)
        e = ref.simulate_wall_string(
            stop_time=stop, top_speed=lambda t: speed, cells=200, sample_interval=5e-3, **dict(kwargs, band=band)
        )
        want = slip_cycles(
            e["time"], e["surface_torque"], e["bit_speed"], band, e["sample_time"], e["stuck_length"], contact
        )
        print(f"V = {speed}: FMU {np.round(np.array(got) / [tau_max, tau_max, 1], 4).tolist()}")
        print(f"        reference {np.round(np.array(want) / [tau_max, tau_max, 1], 4).tolist()}")
        assert len(got) == len(want) == 2, (got, want)
        for (peak, trough, release), (ref_peak, ref_trough, ref_release) in zip(got, want):
            for p, q in ((peak, trough), (ref_peak, ref_trough)):
                assert abs(p - (tau_max + z * speed)) < 2e-3 * tau_max
                assert abs(0.5 * (p + q) - ratio * tau_max) < 5e-3 * tau_max
            assert trough == pytest.approx(ref_trough, rel=0.035)
            assert release == pytest.approx(ref_release, rel=5e-3)
        worst[speed] = max(abs(q / tau_min - 1.0) for _, q, _ in got + want)
    assert worst[0.4] < 0.035 and worst[0.4] < 0.6 * worst[0.8], worst


def test_off_bottom_stick_slip_matches_the_finite_difference_reference():
    """String B's pipe (2000 m) in the J-well, rotated off bottom at 1 rad/s from rest with
    the default Karnopp band: the time the bit breaks free, and over 12-30 s the mean and
    the spread of the surface torque and of the bit speed, against the lumped-mass
    finite-difference reference of tests/support/wall_string_reference.py (300 cells):
    with the default wall_segments within 4 %, 0.5 %, 10 % and 10 %; the spread of the
    torque converges with wall_segments (50 and 100 elements are 25-30 % off)."""
    import wall_string_reference as ref

    params = dict(J_WELL, pipe_length=2000.0, wall_friction=0.3, wob_setpoint=0.0)
    kwargs, _ = ref.wall_string_case(dict(params), bottom_mass=AXIAL_MASS)
    expected = ref.simulate_wall_string(stop_time=30.0, top_speed=lambda t: 1.0, cells=300, **kwargs)

    def measures(t, torque, bit):
        window = t > 12.0
        return t[first_motion({"bit_speed": bit})], torque[window].mean(), torque[window].std(), bit[window].std()

    want = measures(expected["time"], expected["surface_torque"], expected["bit_speed"])
    got = {}
    for segments in (50, None):
        extra = {} if segments is None else dict(wall_segments=segments)
        r = run(stop=30.0, h=2e-3, drive_speed=1.0, outputs=["bit_speed", "surface_torque"], **params, **extra)
        got[segments] = measures(r["time"], r["surface_torque"], r["bit_speed"])
    first, mean, spread, bit_spread = got[None]
    assert first == pytest.approx(want[0], rel=0.04)
    assert mean == pytest.approx(want[1], rel=0.005)
    assert spread == pytest.approx(want[2], rel=0.10)
    assert bit_spread == pytest.approx(want[3], rel=0.10)
    assert abs(got[50][2] - want[2]) > 2 * abs(spread - want[2])


def test_a_bit_off_bottom_integrated_exactly_agrees_with_cvode():
    """Off bottom (no WOB) the bit carries no torque, and the DLPM integrates it exactly
    under the arriving wave (linear between the lowest wall node's grid times) instead
    of with CVODE.  The same J-well rotated off bottom with a WOB of 1e-9 N (a torque of
    1e-10 N.m at most) takes CVODE: at rel_tolerance 1e-12 the two agree within 1e-9 of
    the bit speed's and the surface torque's range over 20 s, through the break-free at
    11.6 s and the string's stick-slip after it.  (At CVODE's default 1e-10 they differ
    by 2.2e-8: CVODE's own error.)"""
    params = dict(J_WELL, wall_friction=0.3, drive_speed=1.0, outputs=["bit_speed", "surface_torque"])
    exact = run(stop=20.0, wob_setpoint=0.0, **params)
    cvode = run(stop=20.0, wob_setpoint=1e-9, rel_tolerance=1e-12, **params)
    moved = exact["time"][np.argmax(exact["bit_speed"] != 0)]
    deviation = {
        name: np.max(np.abs(exact[name] - cvode[name])) / np.ptp(cvode[name])
        for name in ("bit_speed", "surface_torque")
    }
    print(f"the bit first turns at {moved:.3f} s; exact against CVODE, relative to the range: {deviation}")
    assert 10.0 < moved < 13.0 and np.ptp(cvode["bit_speed"]) > 0.5
    assert deviation["bit_speed"] < 1e-9 and deviation["surface_torque"] < 1e-9


def test_a_wob_set_on_a_bit_that_turned_freely_brakes_it_the_way_it_turns():
    """The exact free bit has no Karnopp events: a mud torque of 300 N.m turns it
    backwards from rest at once, and the twist later turns it forwards.  A WOB of 50 kN
    set at 15 s hands it back to CVODE and the bit's friction: it must oppose the bit's
    motion (TOB w >= 0) and stop it.  Taken over with the direction it broke away in, the
    bit was driven forwards by its friction (TOB -3.9 kN.m at 1.3 rad/s, up to 9.9
    rad/s)."""
    r = run(
        stop=20.0,
        outputs=["bit_speed", "tob"],
        inputs=lambda t: {"wob_setpoint": 0.0 if t < 15.0 else 50e3},
        **J_WELL,
        wall_friction=0.3,
        drive_speed=1.0,
        mud_torque=300.0,
        wob_setpoint=0.0,
    )
    before, after = r["time"] < 15.0, r["time"] > 15.0
    w, tob = r["bit_speed"][after], r["tob"][after]
    print(
        f"before 15 s the bit turned between {r['bit_speed'][before].min():.4f} and {r['bit_speed'][before].max():.3f}"
    )
    print(f"after: TOB {tob.min():.0f} to {tob.max():.0f} N.m, bit speed {w.min():.3f} to {w.max():.3f} rad/s")
    assert r["bit_speed"][before].min() < 0 < 1.0 < r["bit_speed"][before].max()
    assert np.all(tob * w >= 0) and w.max() <= r["bit_speed"][before][-1] and w[-1] == 0


@pytest.mark.parametrize("law", ["imposed_wob", "formation_contact", "rgd"])
def test_wall_friction_runs_with_every_bit_law(law):
    """Drilling on bottom in the J-well with each bit law (the axial laws with the
    drag along their axial line): finite outputs, the wall's work only grows, no node's
    friction drives it, and the wall
    torque is a real share of the surface torque."""
    r = run(
        stop=4.0,
        bit_rock_law=law,
        hook_speed=30.0 / 3600.0,
        wall_friction=0.3,
        outputs=[
            "surface_torque",
            "bit_speed",
            "wob",
            "hook_load",
            "wall_torque",
            "wall_work",
            "stuck_length",
            "wall_power_min",
        ],
        **J_WELL,
    )
    for name, values in r.items():
        assert np.all(np.isfinite(values)), name
    assert np.all(np.diff(r["wall_work"]) >= 0) and r["wall_work"][-1] > 0
    assert r["wall_power_min"].min() >= 0.0  # no node, torsional or axial, driven by its friction
    assert 0.2 < r["wall_torque"][-1] / r["surface_torque"][-1] < 1.0


@pytest.mark.parametrize("operation", ["rotating", "pulling out", "running in"])
def test_straight_inclined_hole_closed_forms(operation, tmp_path):
    """A hole straight at 45 deg from the surface (a two-station survey): side force
    w_b sin(theta) everywhere, so rotating adds mu_d w_b sin(theta) r_o L to the surface
    torque, and the hook load pulling out / running in is T_bit + w_b L (cos(theta) +- mu_d
    sin(theta)) (closed forms; mud 1100 kg/m3 buoys the string and the BHA's point mass)."""
    theta, L, mud, mu, ratio = math.radians(45), 2000.0, 1100.0, 0.3, 0.65
    survey = tmp_path / "straight.csv"
    survey.write_text(f"md [m],inclination [deg],azimuth [deg]\n0,45,30\n{L + 500},45,30\n")
    w = AREA * (STEEL - mud) * G
    t_bit = AXIAL_MASS * G * (1 - mud / STEEL) * math.cos(theta)
    omega, v = {"rotating": (2.0, 0.0), "pulling out": (0.0, -0.3), "running in": (0.0, 0.3)}[operation]
    r = run(
        stop=1.0,
        pipe_length=L,
        well_trajectory=str(survey),
        mud_density=mud,
        initial_state="steady" if omega else "rest",
        drive_speed=omega,
        hook_speed=v,
        wob_setpoint=0.0,
        wall_friction=mu,
        wall_friction_ratio=ratio,
        bha_damping=0.0,
        outputs=["surface_torque", "hook_load"],
    )
    mu_d = mu * ratio
    if omega:
        assert r["surface_torque"][-1] == pytest.approx(mu_d * w * math.sin(theta) * R_O * L, rel=1e-6)
        assert r["hook_load"][-1] == pytest.approx(t_bit + w * L * math.cos(theta), rel=1e-6)
    else:
        sign = 1.0 if v < 0 else -1.0
        expected = t_bit + w * L * (math.cos(theta) + sign * mu_d * math.sin(theta))
        assert r["hook_load"][-1] == pytest.approx(expected, rel=1e-6)


def test_string_energy_of_a_rest_start_is_zero_and_grows_as_the_front_enters():
    """A speed step of 1 rad/s at t = 0 on the string at rest: nothing stored at t = 0,
    then the front's Z w^2 t while it is in the top element (closed form of a lossless
    line driven at constant speed)."""
    from wall_cases import OFF_BOTTOM_STICK_SLIP

    r = run(
        stop=0.003, outputs=["string_energy"], **{k: v for k, v in OFF_BOTTOM_STICK_SLIP.items() if k != "string_model"}
    )
    Z = math.pi / 32 * (PIPE_OD**4 - PIPE_ID**4) * math.sqrt(76.923e9 * STEEL)
    assert r["string_energy"][0] == 0.0
    np.testing.assert_allclose(r["string_energy"][1:], Z * 1.0**2 * r["time"][1:], rtol=1e-6)
