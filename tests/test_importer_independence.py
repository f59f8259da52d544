"""Results do not depend on the importer (issue 13, item 11).

Each model's stick-slip case (tests/support/importer_grids.py CASES) over 60 s
at its default tolerance (rel_tolerance = 0, the start value: the model's own)
as three importers run it: communication points t_n = n h (fmpy), t += h
(OMSimulator), and t_n = n h with an fmi2GetFMUstate after every step (which
restarts the solver).  The stated accuracy: the bit speed within 1e-3 of its
range over the run, the stick-slip indices (stuck fraction, peak ratio,
severity, UTR after 20 s) within 0.002.

Before, at the old default rel_tolerance 1e-6, the DLPM's torque-mode case
moved by 0.93 rad/s (12 % of its peak) between the two grids, and its stuck
fraction by 0.010; the model defaults come from this study (README,
"Numerics").  The DLPM with an axial bit-rock law is chaotic: there the claim is
that the grids move a run no more than a 1e-12 change of the drive speed does."""

import numpy as np
import pytest

from importer_grids import CASES, INDICES, STUDY_CASES, compare, first_exceeding, nudged, relative_deviation, run

STOP, TRANSIENT = 60.0, 20.0


@pytest.mark.parametrize("model", list(CASES))
def test_two_grids_and_a_state_save_every_step_agree_at_the_default_tolerance(model):
    row = compare(model, [None], stop=STOP, transient=TRANSIENT)[None]
    ref = row["nh"]["indices"]
    assert ref["stuck_fraction"] > 0 or ref["severity"] > 0.5, ref  # a stick-slip case
    for grid in ("accumulate", "save"):
        r = row[grid]
        assert r["dev"] < 1e-3, (grid, r["dev"])
        for k in INDICES:
            if k in ref and np.isfinite(ref[k]):
                assert abs(r["indices"][k] - ref[k]) < 0.002, (grid, k, r["indices"][k], ref[k])


@pytest.mark.parametrize("model, default", [("dlpm", 1e-10), ("dlpm_formation", 1e-8), ("lumped", 1e-8), ("fe", 1e-6)])
def test_rel_tolerance_0_is_the_models_default(model, default):
    a = run(STUDY_CASES[model], 30.0)
    b = run(STUDY_CASES[model], 30.0, rel_tolerance=default)
    c = run(STUDY_CASES[model], 30.0, rel_tolerance=default * 100)
    assert np.array_equal(a["bit_speed"], b["bit_speed"])
    assert not np.array_equal(a["bit_speed"], c["bit_speed"])  # the tolerance matters


@pytest.mark.parametrize("case", ["dlpm_formation", "dlpm_rgd"])
def test_the_axial_dlpm_is_chaotic_and_the_grids_move_it_no_more_than_a_1e_12_change_of_speed(case):
    """The DLPM's bit bounce cases (formation contact at 60 RPM, RGD at 30 RPM) are chaotic:
    a run whose drive speed differs by 1e-12 (relative, about as much of the bit speed's
    range) leaves the first by more than 1e-4 of that range within 20 s, a growth by 1e8
    (for rgd in jumps at the bit's landings, not at a steady rate: a 1e-10 twin reaches
    1e-4 no sooner).  So no tolerance keeps two importers' traces together for 60 s; what
    the default (rel_tolerance = 0: 1e-8) must give instead is that the grid t += h moves
    the run no more than that 1e-12 does: it leaves 1e-6 and 1e-4 of the range no earlier
    than 2 s before the first of the runs nudged by +1e-12 and -1e-12 (which for rgd leave
    1e-4 six seconds apart).  (Their statistics: README, "Numerics".)"""
    stop = 20.0
    base = run(STUDY_CASES[case], stop)
    grid = run(STUDY_CASES[case], stop, grid="accumulate")
    twins = [run(nudged(case, relative), stop) for relative in (1e-12, -1e-12)]
    span = np.ptp(base["bit_speed"])
    t = base["time"]
    d_twin = np.max([np.abs(twin["bit_speed"] - base["bit_speed"]) for twin in twins], axis=0) / span
    d_grid = np.abs(grid["bit_speed"] - base["bit_speed"]) / span
    levels = (1e-8, 1e-6, 1e-4)
    print(
        f"{case}: the first twin leaves {levels} of the range at {[first_exceeding(d_twin, t, x) for x in levels]} s, "
        f"the grid t += h at {[first_exceeding(d_grid, t, x) for x in levels]} s"
    )
    assert first_exceeding(d_twin, t, 1e-4) < stop
    for level in (1e-6, 1e-4):
        assert first_exceeding(d_grid, t, level) >= first_exceeding(d_twin, t, level) - 2.0, level
    assert relative_deviation(grid["bit_speed"], base["bit_speed"]) > 1e-4  # the claim's premise


def test_a_rel_tolerance_between_0_and_1e_12_is_refused_naming_it():
    from fmu_session import Drillstring, expect_error

    s = Drillstring(initialize=False, rel_tolerance=1e-13)
    try:
        s.fmu.enterInitializationMode()
        assert expect_error(s.fmu.exitInitializationMode)
        assert any("rel_tolerance = 1e-13" in e and "at least 1e-12" in e for e in s.errors()), s.errors()
    finally:
        s.free()
