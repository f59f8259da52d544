"""Every fmi2DoStep ends (issue 13, item 4): configurations whose events chatter
without the solution moving on end the step with fmi2Error and a message saying so,
and CVODE's repeated warnings are logged a few times, then counted.

Each case runs in a subprocess with a wall-clock limit, so a hang fails the test
instead of hanging the suite.  Before the limit on events per communication step,
both cases below never returned from their first fmi2DoStep."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

SUPPORT = Path(__file__).resolve().parent / "support"

RUN = """
import json, sys
sys.path.insert(0, {support!r})
from fmpy.fmi1 import FMICallException
from fmu_session import Drillstring
from lumped_cases import DLPM_RGD, RGD_CASE
start = {start}
s = Drillstring(**start)
status = "ok"
try:
    for k in range(200):
        s.step(1e-3)
except FMICallException:
    status = "error"
print(json.dumps(dict(status=status, time=s.time, errors=s.errors(), messages=len(s.messages))))
"""

# At rel_tolerance 1e-6 (the former default) the events of these cases chatter and the
# event limit ends the step; at the models' defaults (1e-10, 1e-8) CVODE gives up first
# (CV_CONV_FAILURE, CV_TOO_MUCH_WORK: an fmi2Error naming it as well).
CASES = {
    # the axial line of the DLPM damped so hard that the rgd contact flips at once
    "dlpm, rgd, axial_damping 1e15": "dict(DLPM_RGD, axial_damping=1e15, drive_speed=3.0, rel_tolerance=1e-6)",
    # a lumped chain with a spring of 1e30 N.m/rad under the rgd bit
    "lumped, rgd, lumped_stiffness_3 1e30": "dict(RGD_CASE, lumped_stiffness_3=1e30, lumped_inertia_4=100.0, "
    "drive_speed=6.0, rel_tolerance=1e-6)",
}


@pytest.mark.parametrize("name", list(CASES))
def test_chattering_events_end_the_step_with_an_error_naming_them(name):
    code = RUN.format(support=str(SUPPORT), start=CASES[name])
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{name}: fmi2DoStep did not return within 120 s")
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["status"] == "error", result
    assert any("events" in e and "chatter" in e for e in result["errors"]), result["errors"]
    assert result["messages"] < 100, result["messages"]
