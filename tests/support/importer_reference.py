"""The fmpy side of the importer comparisons (tests/test_importers_*.py): the same
FMI call sequence another importer makes -- the same communication points and step
sizes as doubles, the same inputs before each step -- driven through fmpy, so the
results must agree bit for bit.

The stick-slip case: reference string B in speed mode, drive speed and WOB square
waves (plain arithmetic, so every importer, in any language, feeds the same
doubles)."""

import numpy as np

from fmu_session import Drillstring

STEPS = 15000
REALS = ["bit_speed", "surface_torque"]
BOOLS = ["stuck"]
# name: (first half value, second half value, period in steps)
WAVES = {"drive_speed": (6.0, 5.0, 4000), "wob_setpoint": (97347.0, 90000.0, 6000)}


def wave_value(name, k):
    """The input applied before step k >= 1."""
    v0, v1, period = WAVES[name]
    return v0 if (k - 1) % period < period // 2 else v1


def fmpy_run(points, path=None):
    """Step through fmpy at communication points t[0..n] (step k from t[k-1] to t[k]
    with h = the importer's step size); returns time and the outputs at every point."""
    times, sizes = points
    kwargs = {} if path is None else {"path": path}
    out = {n: np.empty(len(times)) for n in REALS + BOOLS}
    with Drillstring(**kwargs) as ds:
        for k in range(len(times)):
            if k > 0:
                ds.set(**{n: wave_value(n, k) for n in WAVES})
                ds.fmu.doStep(times[k - 1], sizes[k - 1])
            for n in REALS + BOOLS:
                out[n][k] = ds.get(n)
        assert ds.errors() == []
    out["time"] = np.asarray(times, dtype=float)
    return out


def assert_identical(theirs, ours):
    assert len(theirs["time"]) == len(ours["time"])
    assert np.array_equal(theirs["time"], ours["time"])
    stuck = np.asarray(ours["stuck"], dtype=bool)
    assert stuck.any() and not stuck.all() and np.sum(np.diff(stuck) != 0) >= 3  # stick-slip
    for name in REALS + BOOLS:
        a, b = np.asarray(theirs[name], dtype=float), np.asarray(ours[name], dtype=float)
        assert np.array_equal(a, b), (name, np.max(np.abs(a - b)))
