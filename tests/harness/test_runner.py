"""The C stepping loop (drillsim.runner, issue 15): runs whose inputs are known in advance
step in C, and give the per-step Python paths' results bit for bit.

Each test runs the same case twice, once in the C loop and once on the path it
replaces (the sweep runner's Python loop, fmpy.simulate_fmu, the master's Python
loop), and compares the bytes of the records."""

import math

import numpy as np
import pytest

from drillsim import fmu, runner
from drillsim.master import simulate_system
from drillsim.schedule import Schedule
from drillsim.sweeps.worker import run_fmu
from lumped_cases import DLPM_RGD, NAVARRO_LOPEZ
from sweep_cases import package

pytestmark = pytest.mark.skipif(
    runner.find(fmu.default_fmu_path()) is None, reason="no drillsim_runner.so beside the FMU (make fmu)"
)

SWEEP_OUTPUTS = ["bit_speed", "surface_speed", "stuck", "bit_bounce"]


@pytest.fixture
def per_step(monkeypatch):
    """Hide the runner library: the callers step from Python (fmpy for simulate)."""

    def without():
        monkeypatch.setenv(runner.RUNNER_ENV, "/nonexistent/drillsim_runner.so")
        assert runner.find(fmu.default_fmu_path()) is None

    return without


@pytest.mark.parametrize(
    "options",
    [{}, {"record_from": 60.0}, {"record_from": 60.0, "stop_when_true": ("stuck", 60.0)}],
    ids=["every step", "after the transient", "stop at the first stuck sample"],
)
def test_sweep_runs_in_c_equal_the_python_loop_bit_for_bit(options):
    """A 90 s point of the critical-speed study (string B from rest at 60 rpm, 2 ms)."""
    values = {"initial_state": "rest", "drive_speed": 2 * math.pi}
    c, c_info = run_fmu(package(), values, 90.0, 0.002, SWEEP_OUTPUTS, **options)
    py, py_info = run_fmu(package(), values, 90.0, 0.002, SWEEP_OUTPUTS, per_step=True, **options)
    assert (c_info["loop"], py_info["loop"]) == ("c", "python")
    assert c_info["stopped_early"] == py_info["stopped_early"] == ("stop_when_true" in options)
    assert len(c) == len(py) > 100 and c.dtype == py.dtype
    assert c.tobytes() == py.tobytes()


@pytest.mark.parametrize(
    "case",
    [
        ({"drive_speed": (60, "rpm"), "stribeck_decay": 0.9}, 30.0, 0.002, None, SWEEP_OUTPUTS),
        ({"drive_mode": "torque", "initial_state": "steady"}, 2.0, 1e-3, 0.1, None),
        (NAVARRO_LOPEZ, 20.0, 1e-3, None, ["bit_speed", "surface_speed", "stuck", "drive_mode", "string_model"]),
        (dict(DLPM_RGD, drive_speed=3.0), 5.0, 1e-3, 0.01, ["bit_speed", "wob", "bit_depth", "bit_bounce"]),
    ],
    ids=["dlpm stick-slip, fmpy rpm", "torque mode, every output, 0.1 s rows", "lumped 4-DOF", "dlpm rgd"],
)
def test_simulate_in_c_equals_fmpy_simulate_fmu_bit_for_bit(case, per_step):
    """drillsim.simulate without input: the C loop's result is fmpy's (same type, fields,
    dtypes, rows and bytes; Integer and enumeration outputs included)."""
    start, stop, step, interval, outputs = case
    c = fmu.simulate(start, stop, step_size=step, output_interval=interval, outputs=outputs)
    per_step()
    ref = fmu.simulate(start, stop, step_size=step, output_interval=interval, outputs=outputs)
    assert type(c) is type(ref) and c.dtype == ref.dtype
    assert len(c) == len(ref) and c["time"][-1] == stop
    assert c.tobytes() == ref.tobytes()


def test_a_scheduled_master_run_in_c_equals_the_python_loop_bit_for_bit(per_step):
    """simulate_system with a schedule and no components (ramps in speed and WOB)."""
    sched = Schedule(
        [{"time": 2.0, "rpm": 120.0, "ramp": 3.0}, {"time": 6.0, "wob": 60e3}, {"time": 8.0, "rpm": 40.0}],
        {"rpm": 60.0, "wob": 97347.0, "flow_rate": 0.0},
    )
    c = simulate_system({"initial_state": "rest"}, 12.0, 1e-3, schedule=sched, output_interval=0.01)
    per_step()
    py = simulate_system({"initial_state": "rest"}, 12.0, 1e-3, schedule=sched, output_interval=0.01)
    assert c.dtype == py.dtype and len(c) == len(py) == 1201
    assert c.tobytes() == py.tobytes()
    assert c["drive_speed"][-1] == pytest.approx(40 * math.pi / 30) and c["wob_setpoint"][-1] == 60e3


def test_a_step_that_fails_in_the_c_loop_is_a_simulation_error_naming_the_call_and_time():
    """DLPM + rgd with axial_damping 1e15 (test_conformance_runaway): the first step ends
    with fmi2Error; simulate raises naming fmi2DoStep, t = 0 and the FMU's message."""
    with pytest.raises(fmu.SimulationError) as err:
        fmu.simulate(dict(DLPM_RGD, axial_damping=1e15, drive_speed=3.0, rel_tolerance=1e-6), 0.2)
    text = str(err.value)
    assert "fmi2DoStep at t = 0.0 s failed with status 3" in text
    assert "chatter" in text


@pytest.mark.parametrize("start, stop, step", [(0.0, 0.3, 0.1), (0.0, 1.0, 0.003), (0.5, 2.0, 0.002), (0, 90, 0.002)])
def test_the_communication_grid_is_fmpys(start, stop, step):
    """runner.communication_grid against fmpy's simulateCS rule, point by point."""
    expected, time, n = [start], start, 0
    while not (time > stop or math.isclose(time, stop)):
        nxt = start + (n + 1) * step
        if nxt > stop and not math.isclose(nxt, stop):
            nxt = stop
        expected.append(nxt)
        time, n = nxt, n + 1
    grid = runner.communication_grid(start, stop, step)
    assert np.array_equal(grid, np.array(expected, dtype=float))
