"""The 3-DOF paper's trends (docs/theory/lumped.md, abstract and
conclusion), measured on the lumped model with formation contact (lumped_cases.
THREE_DOF: the paper's structure; its Table 1 was lost, so the numbers are ours).

The paper: raising the drive speed shortens sticking and can remove it, but brings
bit bounce; a higher nominal WOB lengthens sticking and raises the drive speed
needed to escape stick-slip; a stiffer formation gives a smaller axial amplitude.
Each test measures the claim over a sweep; none compares with the paper's numbers."""

import numpy as np

from fmu_session import Drillstring
from lumped_cases import THREE_DOF

T_END, SETTLE, H = 100.0, 40.0, 1e-2


def measure(**kw):
    """Stuck fraction, mean stick-phase duration [s], bounce fraction and axial
    amplitude (half the range of the bit depth relative to the hook) after SETTLE."""
    p = dict(THREE_DOF, **kw)
    with Drillstring(**p) as fmu:
        r = fmu.run(T_END, h=H, outputs=["stuck", "bit_bounce", "bit_depth"])
    late = r["time"] > SETTLE
    st = r["stuck"][late]
    starts = np.flatnonzero(st[1:] & ~st[:-1]) + 1
    ends = np.flatnonzero(~st[1:] & st[:-1]) + 1
    durations = [(ends[ends > a][0] - a) * H for a in starts if (ends > a).any()]
    u = r["bit_depth"] - p["hook_speed"] * r["time"]
    return {
        "stuck": float(st.mean()),
        "stick_duration": float(np.mean(durations)) if durations else 0.0,
        "bounce": float(r["bit_bounce"][late].mean()),
        "amplitude": float(np.ptp(u[late]) / 2),
    }


def test_raising_drive_speed_shortens_sticking_and_finally_removes_it():
    """Paper: 'Increasing driving angular velocity is helpful to reduce the duration of
    sticking and even make the system stick-slip free.'"""
    speeds = [2.0, 5.0, 8.0, 12.0, 20.0]
    m = [measure(drive_speed=w) for w in speeds]
    durations = [x["stick_duration"] for x in m]
    print("stick durations [s]:", dict(zip(speeds, np.round(durations, 2))))
    sticking = [d for d in durations if d > 0]
    assert len(sticking) >= 3 and all(a > b for a, b in zip(sticking, sticking[1:]))
    assert m[0]["stuck"] > 0.3 and m[-1]["stuck"] == 0.0


def test_bit_bounce_appears_above_a_drive_speed_and_not_below():
    """Paper: 'bit-bounce may occur if driving angular velocity is too large' (WOB
    reaching zero only above a drive speed).  Here the onset lies between 5 and 7
    rad/s: the slip phases of stick-slip first excite the bit on its formation
    spring (3 lobes per revolution), and every faster speed of the sweep bounces."""
    below = {w: measure(drive_speed=w)["bounce"] for w in (2.0, 4.0, 5.0)}
    above = {w: measure(drive_speed=w)["bounce"] for w in (7.0, 10.0, 14.0, 20.0, 30.0, 40.0)}
    print("bounce fraction below:", below, "above:", above)
    assert all(b == 0.0 for b in below.values())
    assert all(b > 0.05 for b in above.values())


def escape_speed(wob, lo=2.0, hi=40.0, tol=1.0):
    """Lowest drive speed [rad/s] above which the bit no longer sticks (bisection)."""
    assert measure(drive_speed=lo, wob_setpoint=wob)["stuck"] > 0
    assert measure(drive_speed=hi, wob_setpoint=wob)["stuck"] == 0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if measure(drive_speed=mid, wob_setpoint=wob)["stuck"] > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_higher_nominal_wob_lengthens_sticking_and_raises_the_escape_speed():
    """Paper: 'the greater W0 is, the longer the duration of stick state' (its Table 3)
    and 'the greater W0 is, the greater the driving angular velocity to overcome
    stick-slip' (its Table 4)."""
    light, heavy = 50e3, 150e3
    d_light = measure(drive_speed=4.0, wob_setpoint=light)["stick_duration"]
    d_heavy = measure(drive_speed=4.0, wob_setpoint=heavy)["stick_duration"]
    e_light, e_heavy = escape_speed(light), escape_speed(heavy)
    print(
        f"stick duration at 4 rad/s: {d_light:.2f} s (50 kN), {d_heavy:.2f} s (150 kN); "
        f"escape speed {e_light:.1f} rad/s (50 kN), {e_heavy:.1f} rad/s (150 kN)"
    )
    assert d_heavy > 1.5 * d_light > 0
    assert e_heavy > e_light + 4.0


def test_stiffer_formation_lowers_the_axial_amplitude():
    """Paper: 'The larger the formation stiffness is, the smaller the amplitude of the
    axial vibration response' (15, 50 and 100 MN/m, its Figs. 16-18), here at drive
    speeds below the bit-on-formation resonances."""
    for w in (2.0, 5.0):
        amp = [measure(drive_speed=w, formation_stiffness=kf)["amplitude"] for kf in (15e6, 50e6, 100e6)]
        print(f"axial amplitude at {w} rad/s [mm]:", np.round(np.array(amp) * 1e3, 3))
        assert amp[0] > amp[1] > amp[2] > 0
