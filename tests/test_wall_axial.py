"""Wall friction along the DLPM's axial line (issue 12: the axial laws' drag).

With bit_rock_law = formation_contact or rgd the axial line carries friction nodes at
the torsional ones' places, each sliding against (r_o omega, v) with its own node
speeds.  Independent sources: closed forms of a straight inclined hole written out
here (side force w_b sin(theta), Coulomb drag mu_d w_b sin(theta) L, its share
v / |(r_o omega, v)| while rotating), and tests/support/wall_axial_reference.py, a
finite-difference chain with distributed Coulomb friction written separately from the
FMU's C code.
"""

import math

import numpy as np
import pytest
from support.fmu_session import Drillstring
from support.wall_axial_reference import simulate_axial_wall_string, simulate_coupled_wall_string

G = 9.80665
STEEL, E_STEEL = 7850.0, 2.1e11  # the table's density and youngs_modulus
PIPE_OD, PIPE_ID = 0.127, 0.10861
AREA = math.pi / 4 * (PIPE_OD**2 - PIPE_ID**2)
R_O = PIPE_OD / 2
# a light BHA (axial_mass) and dampers at the bit matched to both lines' impedances:
# the start-up's waves are absorbed at the bit, so the steady state arrives within a
# few round trips (the steady loads then carry the dampers' C v and C omega)
AXIAL_MASS = 2000.0
THETA, LENGTH, MU, RATIO = math.radians(45), 2000.0, 0.3, 0.65
W_B = AREA * STEEL * G  # in air: the buoyed weight per metre is the weight
DAMPING = AREA * math.sqrt(E_STEEL * STEEL)  # axial impedance [N.s/m]
J_POLAR = math.pi / 32 * (PIPE_OD**4 - PIPE_ID**4)
TORSION_DAMPING = J_POLAR * math.sqrt(76.923e9 * STEEL)  # torsional impedance [N.m.s]
STATIC_HOOK_LOAD = AXIAL_MASS * G * math.cos(THETA) + W_B * LENGTH * math.cos(THETA)
DRAG = MU * RATIO * W_B * math.sin(THETA) * LENGTH
H = 1e-3


@pytest.fixture(scope="module")
def straight_hole(tmp_path_factory):
    survey = tmp_path_factory.mktemp("well") / "straight.csv"
    survey.write_text(f"md [m],inclination [deg],azimuth [deg]\n0,45,30\n{LENGTH + 500},45,30\n")
    return str(survey)


def ramp(v, t_ramp):
    # the value at a communication point holds over the step that follows
    return lambda t: {"hook_speed": v * (min(t / t_ramp, 1.0) if t_ramp > 0 else 1.0)}


# off bottom with the axial nodes: the bit's contact force stays below a newton
OFF_BOTTOM = dict(
    string_model="dlpm",
    bit_rock_law="formation_contact",
    formation_stiffness=1.0,
    wob_setpoint=0.0,
    wall_friction=MU,
    wall_friction_ratio=RATIO,
    bha_damping=TORSION_DAMPING,
    axial_mass=AXIAL_MASS,
    axial_damping=DAMPING,
)


def run_off_bottom(stop, inputs, outputs, **start):
    """The FMU from OFF_BOTTOM with ``start`` over it, at steps of H."""
    d = Drillstring(**dict(OFF_BOTTOM, **start))
    try:
        return d.run(stop, h=H, outputs=outputs, inputs=inputs)
    finally:
        d.free()


def trip(survey, v, stop, omega=0.0, law="formation_contact", ramp_time=1.0, outputs=None, **extra):
    """Trip the straight hole off bottom: hook speed ramped from 0 to v in ramp_time."""
    names = outputs or [
        "hook_load",
        "surface_torque",
        "wall_work",
        "string_energy",
        "rop",
        "wob",
        "surface_speed",
        "bit_speed",
        "wall_drag",
        "wall_power_min",
    ]
    start = dict(
        pipe_length=LENGTH,
        well_trajectory=survey,
        bit_rock_law=law,
        initial_state="steady" if omega else "rest",
        drive_speed=omega,
        hook_speed=0.0,
    )
    return run_off_bottom(stop, ramp(v, ramp_time), names, **dict(start, **extra))


@pytest.mark.parametrize("omega", [0.0, 2.0], ids=["sliding", "rotating"])
@pytest.mark.parametrize("v", [-0.3, 0.3], ids=["pulling out", "running in"])
def test_steady_hook_load_while_tripping_an_inclined_hole_is_weight_minus_damping_and_drag(straight_hole, v, omega):
    """Straight hole at 45 deg, formation_contact off bottom, the hook at a constant
    speed v (down positive): in the steady state every node slides at v, so the hook
    load is the buoyed weight along the axis minus the BHA damping's C v minus the drag
    mu_d w_b sin(theta) L v / |(r_o omega, v)| (closed form: Coulomb friction against
    the sliding velocity; pulling out adds it, running in takes it off), within 1 % of
    the drag; rotating, the surface torque is mu_d w_b sin(theta) r_o L times the
    tangential share r_o omega / |(r_o omega, v)| plus the BHA damping's C omega, within
    1 % (rotating, from initial_state = steady: it must hold)."""
    if omega:
        # from the steady state of both lines (the torque's drop when the string starts
        # to slide axially would relax slowly: sliding axially, the torsional friction
        # acts like a viscous damper of r_o^2 f Fs / (r_o |v|) per node)
        stop = 2.0
        r = trip(straight_hole, v, stop=stop, omega=omega, ramp_time=0.0, hook_speed=v)
    else:
        stop = 5.0
        r = trip(straight_hole, v, stop=stop, omega=omega)
    share = abs(v) / math.hypot(R_O * omega, v)
    expected = STATIC_HOOK_LOAD - DAMPING * v - math.copysign(DRAG * share, v)
    late = r["time"] > stop - 1.0
    hook = r["hook_load"][late]
    print(f"v {v} omega {omega}: hook load {hook.mean():.1f} N (ptp {np.ptp(hook):.1f}), expected {expected:.1f} N")
    assert np.all(np.isfinite(r["hook_load"]))
    assert DRAG * share > 0.1 * STATIC_HOOK_LOAD  # the drag is a real share here
    assert np.max(np.abs(hook - expected)) < 0.01 * DRAG * share
    assert np.max(np.abs(r["wob"])) < 1.0  # off bottom
    # the nodes' friction, signed like the motion, is the drag
    assert r["wall_drag"][late].mean() == pytest.approx(math.copysign(DRAG * share, v), rel=0.01)
    if omega:
        wall = MU * RATIO * W_B * math.sin(THETA) * R_O * LENGTH * R_O * omega / math.hypot(R_O * omega, v)
        torque = wall + TORSION_DAMPING * omega
        print(f"surface torque {r['surface_torque'][late].mean():.2f} N.m, expected {torque:.2f} N.m")
        assert r["surface_torque"][late].mean() == pytest.approx(torque, rel=0.01)
    else:
        assert np.max(np.abs(r["surface_torque"])) < 1e-6


def test_rotating_off_bottom_takes_the_whole_friction_as_torque(straight_hole):
    """Rotating steadily at 2 rad/s off bottom with formation_contact, the hook at rest:
    pure rotation gives torque only, mu_d w_b sin(theta) r_o L plus the BHA damping's
    C omega, and no drag: the hook load stays the buoyed weight along the axis (closed
    forms), within 1e-6, and the axial nodes stay at rest (wall_drag 0)."""
    r = trip(straight_hole, 0.0, stop=1.0, omega=2.0, ramp_time=0.0)
    torque = MU * RATIO * W_B * math.sin(THETA) * R_O * LENGTH + TORSION_DAMPING * 2.0
    np.testing.assert_allclose(r["surface_torque"], torque, rtol=1e-6)
    np.testing.assert_allclose(r["hook_load"], STATIC_HOOK_LOAD, rtol=1e-6)
    assert np.max(np.abs(r["wall_drag"])) < 1e-6 * DRAG


def reference_start_up(v, ramp_time, stop, cells):
    band = 1e-3 * R_O  # wall_karnopp_band's default in m/s at the contact
    return simulate_axial_wall_string(
        length=LENGTH,
        area=AREA,
        youngs_modulus=E_STEEL,
        density=STEEL,
        side_force=W_B * math.sin(THETA),
        mu_static=MU,
        ratio=RATIO,
        band=band,
        bha_mass=AXIAL_MASS,
        bha_damping=DAMPING,
        hook_speed=lambda t: v * min(math.floor(t / H + 1e-9) * H / ramp_time, 1.0),
        t_end=stop,
        cells=cells,
    )


@pytest.mark.parametrize("v", [-0.3, 0.3], ids=["pulling out", "running in"])
def test_tripping_start_up_hook_load_matches_the_finite_difference_reference(straight_hole, v):
    """Start-up from rest, the hook ramped to v in 0.5 s: the front of the motion runs
    down the string and breaks it free element by element (static friction 0.3, dynamic
    0.195).  The hook load history of the FMU at wall_segments = 50, 100, 200 against the
    lumped-mass chain of tests/support/wall_axial_reference.py at 2000 cells: the
    largest difference over 4 s falls with the segments and is within 2 % of the drag
    at 200."""
    stop, ramp_time = 4.0, 0.5
    ref = reference_start_up(v, ramp_time, stop, cells=2000)
    ref_hook = STATIC_HOOK_LOAD - ref["top_compression"]
    errors = {}
    for segments in (50, 100, 200):
        r = trip(straight_hole, v, stop, ramp_time=ramp_time, wall_segments=segments, outputs=["hook_load"])
        errors[segments] = np.max(np.abs(r["hook_load"] - ref_hook)) / DRAG
    print("hook load error / drag", {k: f"{e:.4f}" for k, e in errors.items()})
    assert np.ptp(ref_hook) > DRAG  # a real transient
    assert errors[200] < 0.02
    assert errors[200] < errors[50]


@pytest.mark.parametrize("v", [-0.3, 0.3], ids=["pulling out", "running in"])
def test_rotating_tripping_start_up_matches_the_coupled_finite_difference_reference(straight_hole, v):
    """Rotating steadily at 2 rad/s, the hook ramped from rest to v in 0.5 s: the drag
    comes in while the surface torque falls from 5171 N.m to 2767 N.m as the friction
    turns towards the axial motion (the coupling of the two lines through each node's
    sliding velocity).  Against simulate_coupled_wall_string of
    tests/support/wall_axial_reference.py (torsion and axial chains with the vector
    friction, 2000 cells) over 3 s: the surface torque within 0.5 % of its drop and the
    hook load within 1 % of the drag at wall_segments = 200, the torque's error falling
    from 50 to 200 segments."""
    stop, ramp_time, omega = 3.0, 0.5, 2.0
    ref = simulate_coupled_wall_string(
        length=LENGTH,
        area=AREA,
        polar_moment=J_POLAR,
        radius=R_O,
        youngs_modulus=E_STEEL,
        shear_modulus=76.923e9,
        density=STEEL,
        side_force=W_B * math.sin(THETA),
        mu_static=MU,
        ratio=RATIO,
        band=1e-3 * R_O,
        bha_mass=AXIAL_MASS,
        bha_damping=DAMPING,
        bha_inertia=528.0,  # the table's default
        bha_torsion_damping=TORSION_DAMPING,
        top_speed=omega,
        hook_speed=lambda t: v * min(math.floor(t / H + 1e-9) * H / ramp_time, 1.0),
        t_end=stop,
        cells=2000,
    )
    ref_hook = STATIC_HOOK_LOAD - ref["top_compression"]
    drop = ref["surface_torque"][0] - ref["surface_torque"][-1]
    torque_errors, hook_errors = {}, {}
    for segments in (50, 100, 200):
        r = trip(
            straight_hole,
            v,
            stop,
            omega=omega,
            ramp_time=ramp_time,
            wall_segments=segments,
            outputs=["hook_load", "surface_torque"],
        )
        torque_errors[segments] = np.max(np.abs(r["surface_torque"] - ref["surface_torque"])) / drop
        hook_errors[segments] = np.max(np.abs(r["hook_load"] - ref_hook)) / DRAG
    print("torque error / drop", {k: f"{e:.4f}" for k, e in torque_errors.items()})
    print("hook load error / drag", {k: f"{e:.4f}" for k, e in hook_errors.items()})
    assert drop > 0.4 * ref["surface_torque"][0]  # the rotation gives up a real share
    assert torque_errors[200] < 5e-3 and hook_errors[200] < 0.01
    assert torque_errors[200] < torque_errors[50]


@pytest.mark.parametrize("v", [-0.3, 0.3], ids=["pulling out", "running in"])
def test_axial_wall_friction_only_dissipates_and_the_energy_balances(straight_hole, v):
    """Tripping with rotation (steady 2 rad/s, hook ramped to v): no node's friction
    drives it (wall_power_min, the smallest F w over the torsional and axial nodes, is
    never negative, and the wall's work never decreases), no output is NaN, and the
    work put in equals the stored energy's change plus the wall's work plus the BHA
    dampers' (work balance; input = surface torque x speed + F1 V with F1 = static hook
    load - hook_load the dynamic force at the hook), within 0.5 % of the input."""
    r = trip(straight_hole, v, stop=4.0, omega=2.0, ramp_time=0.5)
    for name, values in r.items():
        assert np.all(np.isfinite(values)), name
    assert np.all(np.diff(r["wall_work"]) >= 0)
    # every node, torsional and axial, at every communication point: F w >= 0
    assert r["wall_power_min"].min() >= 0.0
    t = r["time"]
    speed = np.array([ramp(v, 0.5)(s)["hook_speed"] for s in t[:-1]])  # held over each step

    def trap(y):
        return np.concatenate([[0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])

    torsion_in = trap(r["surface_torque"] * r["surface_speed"])
    force = STATIC_HOOK_LOAD - r["hook_load"]
    # the hook's force over a step at the step's speed
    axial_in = np.concatenate([[0], np.cumsum(0.5 * (force[1:] + force[:-1]) * speed * np.diff(t))])
    dampers = trap(DAMPING * r["rop"] ** 2) + trap(TORSION_DAMPING * r["bit_speed"] ** 2)
    work_in = torsion_in + axial_in
    balance = work_in - (r["string_energy"] - r["string_energy"][0]) - r["wall_work"] - dampers
    print(
        f"input {work_in[-1]:.6g} J, wall {r['wall_work'][-1]:.6g} J, worst imbalance {np.max(np.abs(balance)):.4g} J"
    )
    assert r["wall_work"][-1] > 0.5 * work_in[-1]
    assert np.max(np.abs(balance)) < 5e-3 * work_in[-1]


# a J-well with a horizontal section: vertical to 500 m, 3 deg/30 m to 90 deg (a 900 m
# arc), then 1100 m horizontal
HORIZONTAL = dict(
    pipe_length=2500.0, kickoff_depth=500.0, build_rate=math.radians(3) / 30, hold_inclination=math.pi / 2
)


def horizontal_tripping_hook_load(mu_d, v):
    """Soft-string hook load tripping the horizontal well without rotation (Coulomb
    drag against the motion): from the bit's load (the BHA's weight less its damper's
    C v), the horizontal part's drag mu_d w_b H, the arc's ODE dT/ds = w cos(phi) -+
    mu_d |T kappa - w sin(phi)| integrated by solve_ivp going up, the vertical part's
    weight.  The damper's force is a tension like any other: the arc's side force
    carries it."""
    from scipy.integrate import solve_ivp

    k, hold, kickoff = HORIZONTAL["build_rate"], HORIZONTAL["hold_inclination"], HORIZONTAL["kickoff_depth"]
    horizontal = HORIZONTAL["pipe_length"] - kickoff - hold / k
    sign = math.copysign(1.0, v)  # pulling out (v < 0): the drag adds to the tension going up
    t_bit = AXIAL_MASS * G * math.cos(hold) - DAMPING * v
    t_arc_bottom = t_bit + W_B * horizontal * (math.cos(hold) - sign * mu_d * math.sin(hold))

    def dT_dphi(phi, T):  # going up the arc phi falls: dT/dphi = -(dT/ds) / k
        return [-(W_B * math.cos(phi) - sign * mu_d * abs(T[0] * k - W_B * math.sin(phi))) / k]

    arc = solve_ivp(dT_dphi, (hold, 0.0), [t_arc_bottom], rtol=1e-11, atol=1e-6)
    return arc.y[0, -1] + W_B * kickoff


@pytest.mark.parametrize("v", [-0.3, 0.3], ids=["pulling out", "running in"])
def test_tripping_a_horizontal_section_carries_the_soft_string_drag_along_the_axial_line(v):
    """The horizontal well tripped off bottom with formation_contact, the hook ramped to v:
    the steady hook load is the soft string's (closed form in the horizontal part, the
    arc's ODE, the vertical weight) less the BHA damping's C v: its mean over the last
    second within 0.2 % of the drag, every sample within 2 % (the waves of the start-up
    still ring); no NaN and no node driven by its friction."""
    r = trip("", v, stop=6.0, **HORIZONTAL)
    expected = horizontal_tripping_hook_load(MU * RATIO, v)
    drag = abs(horizontal_tripping_hook_load(MU * RATIO, v) - horizontal_tripping_hook_load(0.0, v))
    late = r["time"] > 5.0
    print(f"v {v}: hook load {r['hook_load'][late].mean():.1f} N, expected {expected:.1f} N, drag {drag:.1f} N")
    for name, values in r.items():
        assert np.all(np.isfinite(values)), name
    assert drag > 0.2 * abs(expected)
    assert abs(r["hook_load"][late].mean() - expected) < 2e-3 * drag
    assert np.max(np.abs(r["hook_load"][late] - expected)) < 0.02 * drag
    assert r["wall_power_min"].min() >= 0.0


def pull_while_rotating_in_the_j_well(mu, omega, dv, t1, stop, **extra):
    """wall_torque of the 60 deg J-well rotated steadily off bottom, the hook pulled at
    dv from t1."""
    start = dict(HORIZONTAL, hold_inclination=math.radians(60), initial_state="steady", drive_speed=omega)
    return run_off_bottom(
        stop,
        lambda t: {"hook_speed": -dv if t >= t1 else 0.0},
        ["wall_torque"],
        **dict(start, hook_speed=0.0, wall_friction=mu, **extra),
    )


def test_a_tension_wave_moves_the_side_forces_of_the_build_only_when_it_gets_there():
    """The 60 deg J-well rotated steadily at 40 rad/s off bottom (wall friction 0.02), the
    hook pulled at 0.01 m/s from t1: a tension step Z dv runs down at c = sqrt(E / rho).
    Johancsik's side force in the build, N = |T kappa - w sin(inc)| with the tension
    ahead of the weight, grows by kappa Z dv where the front has passed, so the wall
    torque (the string slides at the dynamic level) stays as it is until the front
    reaches the kickoff, grows linearly as it crosses the build, and holds at
    mu_d r_o kappa Z dv L_build along the straight hold until the front reaches the bit.
    Measured: the plateau -0.18 % off it at 200 and at 400 segments (the front's drag and
    the torque's share of the sliding), the ramp's midpoint within 5 % (the nodes see
    the front a grid step late).  A side force set from the hook speed at t1 would
    move at once; one whose elements at the build's ends let the straight part's weight
    cancel the curve's tension term was an element's worth low (-2.2 % at 200
    segments, -1.2 % at 400)."""
    mu, omega, dv, t1 = 0.02, 40.0, 0.01, 0.5
    kappa, kickoff, length = HORIZONTAL["build_rate"], HORIZONTAL["kickoff_depth"], HORIZONTAL["pipe_length"]
    build = math.radians(60) / kappa
    c = math.sqrt(E_STEEL / STEEL)
    expected = mu * RATIO * R_O * kappa * DAMPING * dv * build
    t_kickoff, t_end = t1 + kickoff / c, t1 + (kickoff + build) / c
    deficit = {}
    for segments in (200, 400):
        r = pull_while_rotating_in_the_j_well(mu, omega, dv, t1, t1 + 0.4, wall_segments=segments)
        t, torque = r["time"], r["wall_torque"]
        assert np.all(np.isfinite(torque))
        change = torque - torque[np.searchsorted(t, t1)]
        before = (t >= t1) & (t < t_kickoff - 2 * H)
        plateau = (t > t_end + 0.01) & (t < t1 + length / c)
        halfway = np.interp(0.5 * (t_kickoff + t_end), t, change)
        deficit[segments] = change[plateau].mean() / expected - 1
        print(
            f"wall_segments {segments}: wall torque {torque[0]:.1f} N.m; change before the front reaches the "
            f"kickoff {np.abs(change[before]).max():.2e} N.m, plateau {change[plateau].mean():.4f} N.m "
            f"({deficit[segments]:+.2%} of the closed form {expected:.4f}; spread {np.ptp(change[plateau]):.1e}), "
            f"halfway {halfway:.4f}"
        )
        assert np.abs(change[before]).max() < 1e-3 * expected
        assert np.ptp(change[plateau]) < 0.01 * expected
        assert abs(halfway - 0.5 * expected) < 0.05 * expected
    assert abs(deficit[200]) < 0.005 and abs(deficit[400]) < 0.005


def test_formation_contact_starts_rotating_from_rest_and_drills_on_bottom_in_the_j_well():
    """Starting rotation from rest (top speed ramped to 1 rad/s in 3 s) while drilling on
    bottom at 30 m/h in the 60 deg J-well with formation_contact and its axial nodes: the
    string breaks free (the twist of the break-free torque takes about 30 s to wind up;
    the bit turns after 35 s), the bit stays on bottom, no output is
    NaN, and no node is driven by its friction (wall_power_min >= 0, wall_work never
    decreasing)."""
    law = "formation_contact"
    d = Drillstring(
        string_model="dlpm",
        bit_rock_law=law,
        drive_speed=0.0,
        hook_speed=30.0 / 3600.0,
        wall_friction=MU,
        **dict(HORIZONTAL, hold_inclination=math.radians(60)),
    )
    try:
        r = d.run(
            40.0,
            h=H,
            outputs=["bit_speed", "surface_torque", "hook_load", "wob", "wall_work", "wall_power_min", "wall_drag"],
            inputs=lambda t: {"drive_speed": min(t / 3.0, 1.0)},
        )
    finally:
        d.free()
    for name, values in r.items():
        assert np.all(np.isfinite(values)), name
    assert r["wall_power_min"].min() >= 0.0
    assert np.all(np.diff(r["wall_work"]) >= 0) and r["wall_work"][-1] > 0
    assert r["wob"][r["time"] > 1.0].min() > 0  # on bottom
    moving = r["time"][np.abs(r["bit_speed"]) > 1e-3]
    print(f"{law}: the bit first turns at {moving[0] if moving.size else math.nan:.3f} s")
    assert r["bit_speed"][r["time"] > 35.0].max() > 0.1


@pytest.mark.parametrize("law", ["imposed_wob", "formation_contact"])
def test_a_collar_shorter_than_one_pipe_element_is_refused_with_the_numbers(law):
    """wall_segments = 7 over 2500 m of pipe and a 200 m collar gives the collar one
    element of 200 m, shorter than a pipe element (417 m): a wave would cross it in less
    than one node step (the nodes would read values not yet computed; the hook load was
    NaN while tripping).  fmi2ExitInitializationMode refuses it and names the numbers and
    the smallest wall_segments that works (ceil(2700 / 200) = 14); 14 runs."""
    start = dict(
        string_model="dlpm",
        bit_rock_law=law,
        pipe_length=2500.0,
        collar_length=200.0,
        kickoff_depth=500.0,
        build_rate=math.radians(3) / 30,
        hold_inclination=math.radians(60),
        wall_friction=MU,
        hook_speed=0.3,
        wob_setpoint=0.0,
        formation_stiffness=1.0,
    )
    s = Drillstring(initialize=False, wall_segments=7, **start)
    try:
        s.fmu.enterInitializationMode()
        with pytest.raises(Exception):
            s.fmu.exitInitializationMode()
        errors = s.errors()
    finally:
        s.free()
    message = (
        "wall_segments = 7, pipe_length = 2500 m, collar_length = 200 m: the collar's element (200 m) is shorter "
        "than a pipe element (416.667 m); raise wall_segments to at least 14"
    )
    assert any(message in e for e in errors), errors
    d = Drillstring(wall_segments=14, **start)
    try:
        r = d.run(1.0, h=H, outputs=["hook_load"])
    finally:
        d.free()
    assert np.all(np.isfinite(r["hook_load"]))


# The Coulomb cone: a node held (or in its Karnopp band) in both directions carries
# a friction vector within the static level Fs, each line testing against what the
# other line's friction, one grid step old, leaves of it: sqrt(Fs^2 - F_other^2).
CONE_LENGTH = 200.0
G_SHEAR = 76.923e9  # the table's shear_modulus
CONE_STATIC_HOOK_LOAD = AXIAL_MASS * G * math.cos(THETA) + W_B * CONE_LENGTH * math.cos(THETA)


def start_up_both_ways(survey, top_speed, hook_speed, stop, outputs, **extra):
    """From rest, the top drive's speed and the hook's (down positive) stepped at t = 0,
    the bit free (no bit friction, off bottom)."""
    start = dict(
        pipe_length=CONE_LENGTH,
        well_trajectory=survey,
        friction_law="none",
        initial_state="rest",
        drive_speed=top_speed,
        hook_speed=hook_speed,
    )
    return run_off_bottom(
        stop, lambda t: {"drive_speed": top_speed, "hook_speed": hook_speed}, outputs, **dict(start, **extra)
    )


def test_a_node_held_both_ways_breaks_free_when_the_vector_of_its_loads_reaches_the_static_level(straight_hole):
    """200 m of pipe in 20 elements of l = 10 m; the top node holds 1.5 elements, Fs0 =
    mu_s w_b sin(theta) r_o 1.5 l.  Held, it reflects what the top sends: each round
    trip of the top element adds 2 Z V to its torque, on average the element's static
    stiffness times the top's angle, k_t V t with k_t = GJ / l (Z / tau), and k_a v t
    axially with k_a = EA / l.  Speeds chosen so that each load alone reaches Fs0 at
    0.15 s: their vector (torque, r_o force) reaches it at t* = Fs0 / |(k_t V, r_o k_a v)|
    = 0.15 / sqrt(2) s, when each alone is at 71 % of it.  The node breaks free
    torsionally (stuck_length drops by 15 m) within one round trip 2 tau_t (6.4 ms) of
    t*, not at the 0.15 s of a test per direction."""
    ell, t_alone = CONE_LENGTH / 20, 0.15
    fs0 = MU * W_B * math.sin(THETA) * R_O * 1.5 * ell
    k_t, k_a = G_SHEAR * J_POLAR / ell, E_STEEL * AREA / ell
    top_speed, hook_speed = fs0 / (k_t * t_alone), -fs0 / (R_O * k_a * t_alone)  # pulling out: off bottom
    r = start_up_both_ways(straight_hole, top_speed, hook_speed, 0.25, ["stuck_length"], wall_segments=20)
    t = r["time"]
    free = t[r["stuck_length"] < CONE_LENGTH - 1.0]
    t_joint = fs0 / math.hypot(k_t * top_speed, R_O * k_a * hook_speed)
    t_per_direction = min(fs0 / (k_t * top_speed), fs0 / (R_O * k_a * abs(hook_speed)))
    round_trip = 2 * ell / math.sqrt(G_SHEAR / STEEL)
    assert free.size, "the top node never broke free"
    print(
        f"V {top_speed:.4g} rad/s, v {hook_speed:.4g} m/s, Fs0 {fs0:.2f} N.m: the top node breaks free at "
        f"{free[0]:.4f} s; cone t* {t_joint:.4f} s, per direction {t_per_direction:.4f} s, "
        f"round trip {round_trip:.4f} s"
    )
    # the top node alone: its 1.5 elements
    assert r["stuck_length"][np.searchsorted(t, free[0])] == pytest.approx(CONE_LENGTH - 1.5 * ell)
    # each load alone stays below the level when the node breaks free
    assert k_t * top_speed * free[0] < fs0 and R_O * k_a * abs(hook_speed) * free[0] < fs0
    assert abs(free[0] - t_joint) < round_trip
    assert t_per_direction - free[0] > 0.5 * (t_per_direction - t_joint)


def cone_reference(top_speed, hook_speed, band, stop, joint):
    return simulate_coupled_wall_string(
        length=CONE_LENGTH,
        area=AREA,
        polar_moment=J_POLAR,
        radius=R_O,
        youngs_modulus=E_STEEL,
        shear_modulus=G_SHEAR,
        density=STEEL,
        side_force=W_B * math.sin(THETA),
        mu_static=MU,
        ratio=RATIO,
        band=band * R_O,
        bha_mass=AXIAL_MASS,
        bha_damping=DAMPING,
        bha_inertia=528.0,  # the table's default
        bha_torsion_damping=TORSION_DAMPING,
        top_speed=top_speed,
        hook_speed=lambda t: hook_speed,
        t_end=stop,
        cells=200,
        initial_state="rest",
        joint=joint,
    )


def test_creeping_start_up_in_both_directions_matches_the_joint_coulomb_reference(straight_hole):
    """From rest, the top stepped to 0.02 rad/s and the hook to 0.4 mm/s upwards, with
    wall_karnopp_band = 0.05 rad/s: the string creeps inside the band, each node at the
    static level once free, and twist and stretch run down together (200 m, 200
    segments).  The vector of the surface loads (torque, r_o (hook load - static)),
    the sum of the nodes' friction vectors while the string creeps, against
    simulate_coupled_wall_string's joint Coulomb law (200 cells): within 5 % of the
    string's static level mu_s w_b sin(theta) r_o L over 4.5 s (measured 3.4 %, 1.1 %
    until the bit turns), the
    same reference tested per direction more than 5 times as far; after 3.5 s it is that
    level within 3 % (per direction it tends to sqrt(2) times it).  The bit starts to
    turn within 10 % of the reference's time (measured 6 %), the per-direction one at
    least 3 times as far.  The split between torque and hook load is printed, not
    judged: inside the band the nodes keep the split they broke free with, the
    reference turns it towards the sliding velocity."""
    top_speed, hook_speed, band, stop = 0.02, -4e-4, 0.05, 4.5
    r = start_up_both_ways(
        straight_hole,
        top_speed,
        hook_speed,
        stop,
        ["surface_torque", "hook_load", "bit_speed"],
        wall_karnopp_band=band,
    )
    refs = {joint: cone_reference(top_speed, hook_speed, band, stop, joint) for joint in (True, False)}
    level = MU * W_B * math.sin(THETA) * R_O * CONE_LENGTH

    def load_vector(torque, hook_load):
        return np.hypot(torque, R_O * (hook_load - CONE_STATIC_HOOK_LOAD))

    def first_turn(time, bit_speed):
        moving = time[np.abs(bit_speed) > 0.01 * top_speed]
        return moving[0] if moving.size else math.inf

    fmu = load_vector(r["surface_torque"], r["hook_load"])
    ref = {j: load_vector(x["surface_torque"], CONE_STATIC_HOOK_LOAD - x["top_compression"]) for j, x in refs.items()}
    error = np.max(np.abs(fmu - ref[True])) / level
    per_direction = np.max(np.abs(ref[False] - ref[True])) / level
    late = r["time"] > 3.5
    turns = first_turn(r["time"], r["bit_speed"])
    ref_turns = {j: first_turn(x["time"], x["bit_speed"]) for j, x in refs.items()}
    split = {
        "torque": np.max(np.abs(r["surface_torque"] - refs[True]["surface_torque"])) / level,
        "hook load": np.max(np.abs(r["hook_load"] - CONE_STATIC_HOOK_LOAD + refs[True]["top_compression"]))
        * R_O
        / level,
    }
    print(
        f"load vector / static level {level:.1f} N.m: error {error:.4f}, per direction {per_direction:.4f}; "
        f"late: FMU {fmu[late].mean() / level:.4f}, reference {ref[True][late].mean() / level:.4f}, "
        f"per direction {ref[False][late].mean() / level:.4f}"
    )
    print(f"bit turns: FMU {turns:.3f} s, reference {ref_turns[True]:.3f} s, per direction {ref_turns[False]:.3f} s")
    print("split, largest difference / static level:", {k: f"{e:.3f}" for k, e in split.items()})
    assert np.all(np.isfinite(fmu))
    assert error < 0.05
    assert per_direction > 5 * error
    assert np.max(np.abs(fmu[late] / level - 1)) < 0.03
    assert ref[False][late].mean() > 1.3 * level
    assert abs(turns - ref_turns[True]) < 0.1 * ref_turns[True]
    assert abs(ref_turns[False] - ref_turns[True]) > 3 * abs(turns - ref_turns[True])
