"""The harness against the real FMU (skipped until dist/Drillstring.fmu exists)."""

import math

import numpy as np
import pytest

from drillsim import fmu, results
from drillsim.demo import run_demo

pytestmark = pytest.mark.skipif(
    not fmu.default_fmu_path().exists(), reason="no FMU (run 'make fmu' or set DRILLSIM_FMU)"
)


def test_enumeration_names_reach_the_fmu():
    r = fmu.simulate({"drive_mode": "torque", "initial_state": "steady"}, 0.01, outputs=["drive_mode", "initial_state"])
    assert r["drive_mode"][-1] == 2 and r["initial_state"][-1] == 2


def test_output_interval_thins_the_rows_of_a_1_ms_run():
    r = fmu.simulate({}, 1.0, step_size=1e-3, output_interval=0.1)
    assert np.allclose(r["time"], np.linspace(0.0, 1.0, 11))
    assert set(fmu.output_names(fmu.model_description())) <= set(r.dtype.names)


def test_a_bad_parameter_is_a_simulation_error_naming_it():
    with pytest.raises(fmu.SimulationError, match="pipe_id"):
        fmu.simulate({"pipe_id": 0.13}, 0.1)


def test_demo_shows_stick_slip_with_the_bit_peaking_at_two_to_three_times_the_table(tmp_path):
    out = run_demo(tmp_path, quiet=True)
    ix = out["indices"]
    assert 0.1 < ix["stuck_fraction"] < 0.9
    assert 2.0 <= ix["peak_ratio"] <= 3.0  # physics notes, DLPM paper section 4
    assert ix["utr"] == pytest.approx(1.0)
    assert math.isfinite(ix["period"]) and ix["period"] > 1.0
    back = results.read_csv(out["csv"])
    assert np.array_equal(back["bit_speed"], out["result"]["bit_speed"])
    assert out["png"].stat().st_size > 10000
