"""The FMU's DLPM against the independent numpy reference (tests/support/reference_dlpm.py:
a characteristic grid with explicit Karnopp handling, no CVODE, no event location).

Stick-slip on a 2 km string is sensitive: two correct solvers stay together for
many cycles and then drift apart by a fraction of a cycle (a grazing re-stick, the
reference's 0.015 % grid length error).  The comparison therefore covers the first
60 s, where the trajectories should coincide, and the indices over that window."""

import math

import numpy as np
import pytest

from fmu_session import Drillstring
from reference_dlpm import simulate_dlpm

RPM = 2 * math.pi / 60


def cycle_starts(time, bit_speed, level):
    """Times where the bit speed rises through `level` [s]: one per stick-slip
    cycle (micro-slips inside a stick phase stay far below it)."""
    up = (bit_speed[:-1] < level) & (bit_speed[1:] >= level)
    return time[1:][up]


def indices(r, t0, t1):
    m = (r["time"] >= t0) & (r["time"] <= t1)
    starts = cycle_starts(r["time"][m], r["bit_speed"][m], np.mean(r["surface_speed"][m]))
    return {
        "stuck_fraction": float(np.mean(r["stuck"][m])),
        "peak_bit_speed": float(np.max(r["bit_speed"][m])),
        "period": float(np.mean(np.diff(starts))) if len(starts) > 2 else math.nan,
    }


CASES = {
    "string B, 60 rpm, speed mode": dict(params={}, fmu={}),
    "string B with 200 m collar": dict(params={"collar_length": 200.0}, fmu={"collar_length": 200.0}),
    "string B, torque mode": dict(params={"drive_mode": "torque"}, fmu={"drive_mode": "torque"}, torque=11000.0),
}


@pytest.mark.parametrize("case", CASES)
def test_fmu_trajectory_and_indices_match_numpy_reference(case):
    c = CASES[case]
    t_end, omega = 60.0, 60 * RPM
    torque = c.get("torque")
    if torque is None:
        ref = simulate_dlpm(c["params"], t_end, dt=1e-4, drive_speed=omega)
        with Drillstring(drive_speed=omega, **c["fmu"]) as fmu:
            got = fmu.run(t_end, h=1e-3)
    else:
        ref = simulate_dlpm(c["params"], t_end, dt=1e-4, drive_torque=torque)
        with Drillstring(drive_torque=torque, **c["fmu"]) as fmu:
            got = fmu.run(t_end, h=1e-3)
    assert len(ref["time"]) == len(got["time"])
    a, b = indices(ref, 5.0, t_end), indices(got, 5.0, t_end)
    print(case, "reference", a, "fmu", b)
    assert b["stuck_fraction"] > 0.05  # the case really is stick-slip
    assert b["stuck_fraction"] == pytest.approx(a["stuck_fraction"], abs=0.005)
    assert b["peak_bit_speed"] == pytest.approx(a["peak_bit_speed"], rel=0.005)
    assert b["period"] == pytest.approx(a["period"], rel=0.005)
    # the first 40 s coincide sample by sample
    early = got["time"] <= 40.0
    rms = np.sqrt(np.mean((got["bit_speed"][early] - ref["bit_speed"][early]) ** 2))
    assert rms < 0.005 * np.max(np.abs(ref["bit_speed"][early]))
