"""The FMU's messages on bad input name the variable, the value and the limit with
the unit printed right (issue 13, item 8), and the harness never calls an FMI
function in a state that forbids it.

Before: "rel_tolerance = 1 1 is above its maximum 0.01" (the dimensionless unit
"1" printed as a unit), every fmuType but fmi2CoSimulation called
fmi2ModelExchange, pipe_length 1e7 or density 1e30 "could not be set up" naming no
variable, and FmuInstance.close called fmi2Terminate in state Error or
Instantiated (the FMU logged "fmi2Terminate: illegal call in state Error")."""

import ctypes

import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

from drillsim.fmu import ConfigurationError, resolve_start_values
from drillsim.instance import FmuInstance
from fmu_session import FMU_PATH, Drillstring, unzipped_fmu
from lumped_cases import DLPM_RGD


def _exit_init_errors(**start):
    s = Drillstring(initialize=False, **start)
    try:
        s.fmu.enterInitializationMode()
        with pytest.raises(Exception):
            s.fmu.exitInitializationMode()
        return s.errors()
    finally:
        s.free()


def test_a_dimensionless_limit_prints_no_unit():
    errors = _exit_init_errors(rel_tolerance=1.0)
    assert "fmi2ExitInitializationMode: rel_tolerance = 1 is above its maximum 0.01" in errors, errors


def test_a_limit_with_a_unit_prints_it_after_value_and_limit():
    errors = _exit_init_errors(wave_sample_time=1.0)
    assert "fmi2ExitInitializationMode: wave_sample_time = 1 s is above its maximum 0.01 s" in errors, errors


@pytest.mark.parametrize(
    "name, value, phrase",
    [("pipe_length", 1e7, "pipe_length = 1e+07 m"), ("density", 1e30, "density = 1e+30 kg/m3")],
)
def test_a_string_too_long_for_the_wave_history_is_refused_naming_it(name, value, phrase):
    errors = _exit_init_errors(string_model="dlpm", **{name: value})
    assert any(phrase in e and "wave samples" in e and "limit of 4e+06" in e for e in errors), errors
    assert not any("could not be set up" in e for e in errors), errors


@pytest.mark.parametrize("fmu_type, phrase", [(0, "fmuType = fmi2ModelExchange"), (7, "neither fmi2ModelExchange")])
def test_instantiate_names_the_fmu_type_it_was_given(fmu_type, phrase):
    md, unzipped = unzipped_fmu()
    received = []
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="Drillstring", instanceName="t")
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda e, n, s, c, m: received.append(m.decode()))
    slave.dll.fmi2Instantiate.restype = ctypes.c_void_p
    assert not slave.dll.fmi2Instantiate(b"t", fmu_type, md.guid.encode(), None, ctypes.byref(callbacks), 0, 0)
    assert len(received) == 1 and phrase in received[0], received


def test_open_refused_at_initialization_raises_a_configuration_error_without_terminate():
    # pipe_id >= pipe_od passes the table's limits and fails the model's check
    with pytest.raises(ConfigurationError) as info:
        FmuInstance.open({"pipe_id": 0.2}, fmu=FMU_PATH)
    text = str(info.value)
    assert "pipe_id = 0.2 m: must be smaller than pipe_od" in text, text
    assert "fmi2Terminate" not in text, text


def test_close_calls_no_terminate_before_initialization_or_after_an_error():
    md = read_model_description(str(FMU_PATH))
    _, unzipped = unzipped_fmu()
    # Instantiated: closed before initialization
    a = FmuInstance(md, unzipped, name="a", terminate_on_close=True)
    a.start({}, initialize=False)
    a.close()
    # Error: a step that fails (events that chatter, test_conformance_runaway.py)
    b = FmuInstance(md, unzipped, name="b", terminate_on_close=True)
    b.start(resolve_start_values(md, dict(DLPM_RGD, axial_damping=1e15, drive_speed=3.0, rel_tolerance=1e-6)))
    with pytest.raises(Exception):
        for k in range(200):
            b.do_step(k * 1e-3, 1e-3)
    assert any("chatter" in m for m in b.errors()), b.errors()
    b.close()
    # StepComplete: terminated as before
    c = FmuInstance(md, unzipped, name="c", terminate_on_close=True)
    c.start({})
    c.do_step(0.0, 1e-3)
    c.close()
    for inst in (a, b, c):
        assert not any("illegal call" in m for m in inst.errors()), (inst, inst.errors())
    assert not any("fmi2Terminate" in m for m in a.errors() + b.errors())
