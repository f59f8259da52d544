"""A CVODE failure (docs/interface.md, issue 5): reported through the logger with CVODE's
own flag name, returned as fmi2Error (the instance then is in state Error; never
fmi2Discard, on which fmpy's simulate_fmu would retry the same step for ever), and
never an endless loop inside the FMU.

The failures are provoked with parameters that pass validation but make no
physical sense: a weight on bit of 1e308 N (the friction torque overflows the
right-hand side, CVODE's corrector cannot converge: CV_CONV_FAILURE) and a bit of
1e-9 kg.m2 hit by the first torsional wave (CVODE's steps fall below the resolution
of t, "t + h = t", and it would go on for ever: CV_TOO_MUCH_WORK after mxstep
steps, counted by the solver wrapper because CV_ONE_STEP mode does not)."""

import json
import subprocess
import sys

import numpy as np
import pytest

from fmu_session import FMU_PATH, Drillstring, expect_error

OVERFLOW = {"friction_law": "tanh_rational", "wob_setpoint": 1e308}
STALL = {"friction_law": "none", "bha_inertia": 1e-9}


def fail_run(start):
    """Step until fmi2DoStep fails; return (instance, time of the failure)."""
    ds = Drillstring(**start)
    for _ in range(2000):
        t = ds.time
        try:
            ds.step(1e-3)
        except Exception:
            return ds, t
    ds.free()
    raise AssertionError("no failure within 2 s")


def test_cvode_failure_is_an_error_naming_cvodes_flag_and_leaves_the_instance_in_error():
    """In-process for the overflow only: a regression of the stall case would hang
    inside a C call, which only a child process can time out (below)."""
    flag = "CV_CONV_FAILURE"
    ds, t_fail = fail_run(OVERFLOW)
    try:
        errors = [(s, m) for s, c, m in ds.messages if c == "logStatusError"]
        assert errors and all(s == 3 for s, m in errors)
        assert any(f"CVode failed with {flag}" in m for s, m in errors), errors
        assert any("dlpm: the integration failed at t = 0.6389" in m for s, m in errors), errors
        # the first wave reaches the bit after L sqrt(rho/G) = 0.639 s: that step fails
        assert t_fail == pytest.approx(0.638, abs=1e-9)
        # fmi2Error put the instance into Error: no more steps, but outputs for
        # debugging, reset and free are allowed
        assert expect_error(ds.fmu.doStep, currentCommunicationPoint=ds.time, communicationStepSize=1e-3)
        assert ds.messages[-1][2] == "fmi2DoStep: illegal call in state Error"
        ds.get("bit_speed")
        ds.fmu.reset()
        ds.time = 0.0
        ds.fmu.setupExperiment(startTime=0.0)
        ds.initialize()  # start values again: a sane configuration
        ds.run(1.0, outputs=["bit_speed"])
    finally:
        ds.free()


SIMULATE = """
import json, sys
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
messages = []
def logger(env, name, status, category, message):
    messages.append((status, category.decode(), message.decode()))
try:
    simulate_fmu(sys.argv[1], stop_time=2.0, output_interval=1e-3, start_values=json.loads(sys.argv[2]),
                 logger=logger, debug_logging=False)
    outcome = "finished"
except FMICallException as e:
    outcome = "%s %d" % (e.function, e.status)
print(json.dumps({"outcome": outcome, "messages": messages}))
"""


@pytest.mark.parametrize("start, flag", [(OVERFLOW, "CV_CONV_FAILURE"), (STALL, "CV_TOO_MUCH_WORK")])
def test_fmpy_simulate_fmu_stops_with_the_error_instead_of_looping(start, flag):
    """fmpy retries a step that returned fmi2Discard until the FMU reports
    fmi2Terminated; with fmi2Error it raises.  Run in a child process with a
    timeout, so an endless loop fails the test instead of hanging the suite."""
    values = dict(start, friction_law={"tanh_rational": 2, "none": 0}[start["friction_law"]])  # enumeration values
    done = subprocess.run(
        [sys.executable, "-c", SIMULATE, str(FMU_PATH), json.dumps(values)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["outcome"] == "fmi2DoStep 3"
    errors = [m for s, c, m in result["messages"] if c == "logStatusError" and s == 3]
    assert any(f"CVode failed with {flag}" in m for m in errors), result["messages"]
    assert any("dlpm: the integration failed at t = 0.6389" in m for m in errors), errors
    if start is STALL:
        # before it gives up, CVODE's own warnings say why
        warnings = [m for s, c, m in result["messages"] if c == "logStatusWarning" and s == 1]
        assert any("(CV_WARNING)" in m and "t + h = t" in m for m in warnings), warnings


@pytest.mark.parametrize("h", [1e-15, 3e-16, 2.3e-16])
def test_communication_step_of_an_ulp_after_an_input_change_succeeds(h):
    """A restart towards a target within roundoff of t would make CVODE refuse the
    first step (CV_TOO_CLOSE); the FMU takes it.  The run goes on as one without
    the tiny step, to the solver tolerance."""
    with Drillstring() as a, Drillstring() as b:
        a.run(1.0)
        b.run(1.0)
        a.set(drive_speed=5.0, wob_setpoint=90000.0)
        b.set(drive_speed=5.0, wob_setpoint=90000.0)
        a.fmu.doStep(a.time, h)
        a.time += h
        a.fmu.doStep(a.time, 0.2 - h)
        b.fmu.doStep(b.time, 0.2)
        assert a.errors() == [] and b.errors() == []
        for name in ("bit_speed", "surface_torque", "twist"):
            assert np.isclose(a.get(name), b.get(name), rtol=1e-6, atol=1e-9), name
