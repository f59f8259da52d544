"""The `solver` parameter: CVODE's Adams or BDF methods, per configuration.

`auto` (the start value) is each model's own method: Adams for the DLPM and the
lumped chain, BDF for the FE model.  Measured here: the method a run used (the
logSolver statistics name it), that `auto` is bit for bit the run of the method it
stands for, and that the other method integrates the same equations to the same
solution within the tolerance's reach (two independent integrations: their
difference bounds both errors).  And why the FE model's own method is BDF even with
fe_modes > 0: the Karnopp bit's slope near zero speed makes Adams crawl."""

import re

import numpy as np
import pytest

from fe_cases import RPM, STRING_A_100RPM
from fmu_session import Drillstring
from lumped_cases import THREE_DOF

STATISTICS = re.compile(r"CVODE statistics \(([\w ]+), (\d+) states, (Adams|BDF)\): (\d+) steps")
# fe_bench.py's 12-mode case: string A at 100 rpm, tanh_rational bit, steady start
FE_MODES_100RPM = dict(STRING_A_100RPM, fe_modes=12)
# (start values, simulated time, the model's default rel_tolerance, its own method)
CASES = {
    "dlpm string B stick-slip": (dict(), 10.0, 1e-10, "Adams"),
    "lumped from rest": (dict(string_model="lumped"), 10.0, 1e-8, "Adams"),
    "lumped 3-DOF formation contact, 5 rad/s": (dict(THREE_DOF, drive_speed=5.0), 10.0, 1e-8, "Adams"),
    "fe 12 modes, 100 rpm": (FE_MODES_100RPM, 5.0, 1e-6, "BDF"),
}


def run(start, stop):
    """bit speed every ms, and the method and steps of the statistics"""
    with Drillstring(**start) as ds:
        ds.fmu.setDebugLogging(True, ["logSolver"])
        r = ds.run(stop, h=1e-3, outputs=["bit_speed"])
        ds.fmu.terminate()
        stats = [m for s, c, m in ds.messages if c == "logSolver" and m.startswith("CVODE statistics")]
    assert len(stats) == 1, stats
    match = STATISTICS.search(stats[0])
    assert match, stats[0]
    return r["bit_speed"], match.group(3), int(match.group(4))


@pytest.mark.parametrize("name", list(CASES))
def test_auto_is_the_models_own_method_and_the_other_agrees_within_the_tolerance(name):
    start, stop, rtol, own = CASES[name]
    w_auto, method_auto, _ = run(dict(start), stop)
    assert method_auto == own
    w = {}
    for choice, label in (("adams", "Adams"), ("bdf", "BDF")):
        w[label], method, steps = run(dict(start, solver=choice), stop)
        assert method == label and steps > 0
    assert np.array_equal(w_auto, w[own])  # auto is that method, bit for bit
    other = "BDF" if own == "Adams" else "Adams"
    assert not np.array_equal(w[own], w[other])  # a second integration, not the same one
    span = np.ptp(w_auto)
    deviation = np.max(np.abs(w[other] - w_auto)) / span
    assert span > 0.1 and deviation < 1e3 * rtol, (name, deviation)


def test_adams_crawls_on_the_fe_karnopp_bit_which_is_why_fe_keeps_bdf():
    """String B's defaults on 12 modes: the Karnopp bit (stick-slip) is stiff."""
    start = dict(string_model="fe", fe_modes=12, drive_speed=60 * RPM)
    w_bdf, method_bdf, steps_bdf = run(dict(start), 0.5)
    w_adams, method_adams, steps_adams = run(dict(start, solver="adams"), 0.5)
    assert (method_bdf, method_adams) == ("BDF", "Adams")
    assert steps_adams > 100 * steps_bdf, (steps_adams, steps_bdf)
    # the same bit, held near rest by the stick (|w| < 2e-3 rad/s): within 1e-5 of the drive speed
    assert np.max(np.abs(w_adams - w_bdf)) < 1e-5 * start["drive_speed"]
