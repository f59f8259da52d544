"""Logging (FMI 2.0.4 sections 2.1.5 and 2.2.4): the declared log categories, what
each carries, fmi2SetDebugLogging, and instanceName/componentEnvironment passed
through to the importer's logger unchanged.

Semantics tested (the standard's, where it speaks): fmi2Instantiate(loggingOn)
switches debug logging on or off; fmi2SetDebugLogging(on, 0 categories) enables all,
(on, list) exactly the listed ones, (off, 0) none, (off, list) switches the listed
ones off.  Messages with a status other than fmi2OK (logStatusError,
logStatusWarning) reach the logger whatever the setting.  fmi2Instantiate with
loggingOn enables every category except logCalls, which is one message per call and
must be asked for."""

import ctypes
import re

import numpy as np
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Real, fmi2ValueReference

from fmu_session import FMU_PATH, Drillstring, expect_error, unzipped_fmu

CATEGORIES = ["logStatusError", "logStatusWarning", "logEvents", "logSolver", "logCalls"]
EVENT = re.compile(r"^t = (\S+) s: bit (stick|slip) -> (stick|slip forward|slip backward) ")
STATISTICS = re.compile(
    r"CVODE statistics \(dlpm, (\d) states, Adams\): (\d+) steps, (\d+) right-hand-side evaluations, "
    r"(\d+) error test failures, (\d+) nonlinear iterations, (\d+) root-function evaluations, "
    r"(\d+) restarts"
)


def categories(ds):
    return {c for s, c, m in ds.messages}


def stick_slip_run(ds, t_end=15.0):
    return ds.run(t_end, h=1e-3, outputs=["stuck"])


def test_log_categories_are_declared_in_the_model_description():
    md = read_model_description(str(FMU_PATH))
    declared = [c.name for c in md.logCategories]
    assert declared == CATEGORIES
    assert all(c.description for c in md.logCategories)


def test_only_declared_categories_are_used():
    with Drillstring() as ds:
        ds.fmu.setDebugLogging(True, [])
        stick_slip_run(ds, 6.0)
        ds.fmu.terminate()
        assert categories(ds) <= set(CATEGORIES)
        assert categories(ds) >= {"logEvents", "logSolver", "logCalls"}


def test_events_log_every_stick_slip_transition_at_its_time():
    """logEvents: each change of the `stuck` output between two communication
    points has a logged transition of that kind inside the interval."""
    with Drillstring() as ds:
        ds.fmu.setDebugLogging(True, ["logEvents"])
        before = len(ds.messages)
        r = stick_slip_run(ds)
        events = []
        for s, c, m in ds.messages[before:]:
            assert c == "logEvents" and s == 0, (c, m)
            match = EVENT.match(m)
            assert match, m
            events.append((float(match.group(1)), match.group(3) == "stick"))
    t, stuck = r["time"], r["stuck"]
    flips = np.nonzero(stuck[1:] != stuck[:-1])[0]
    assert len(flips) >= 3  # break-away, re-stick, break-away again
    for k in flips:
        to_stick = bool(stuck[k + 1])
        inside = [e for e in events if t[k] < e[0] <= t[k + 1] + 1e-12 and e[1] == to_stick]
        assert inside, (t[k], t[k + 1], to_stick)
    assert len(events) >= len(flips)
    assert all(a[0] <= b[0] for a, b in zip(events, events[1:]))  # in time order


def test_solver_statistics_are_logged_at_terminate_only_with_log_solver():
    with Drillstring() as ds:
        ds.fmu.setDebugLogging(True, ["logSolver", "logEvents"])
        stick_slip_run(ds, 8.0)
        n_events = sum(1 for s, c, m in ds.messages if c == "logEvents")
        assert not [m for s, c, m in ds.messages if c == "logSolver"]  # nothing before terminate
        ds.fmu.terminate()
        stats = [m for s, c, m in ds.messages if c == "logSolver"]
    assert len(stats) == 1, stats
    match = STATISTICS.search(stats[0])
    assert match, stats[0]
    n_states, steps, rhs, _, _, g_evals, restarts = map(int, match.groups())
    assert n_states == 2 and steps > 100 and rhs >= steps and g_evals > 0
    assert restarts >= n_events > 0  # every transition restarts CVODE
    with Drillstring() as quiet:
        quiet.fmu.setDebugLogging(True, ["logEvents"])
        quiet.run(0.1)
        quiet.fmu.terminate()
        assert "logSolver" not in categories(quiet)


def test_calls_are_logged_only_when_asked_for():
    with Drillstring() as ds:
        ds.run(0.002)
        assert not [m for s, c, m in ds.messages if c == "logCalls" and "fmi2DoStep" in m]
        ds.fmu.setDebugLogging(True, ["logCalls"])
        ds.set(drive_speed=4.5)
        ds.step(1e-3)
        calls = [m for s, c, m in ds.messages if c == "logCalls"]
    assert "fmi2SetReal: drive_speed = 4.5" in calls
    assert any(
        m.startswith("fmi2DoStep(currentCommunicationPoint = 0.002") and "communicationStepSize = 0.001" in m
        for m in calls
    ), calls


def test_instantiate_with_logging_off_logs_nothing_but_errors():
    with Drillstring(logging=False) as ds:
        stick_slip_run(ds, 6.0)
        ds.fmu.terminate()
        assert ds.messages == []
        vr = ds.vars["pipe_length"].valueReference
        assert expect_error(ds.fmu.setReal, [vr], [1.0])
        assert [(s, c) for s, c, m in ds.messages] == [(3, "logStatusError")]


def test_set_debug_logging_follows_the_standard():
    with Drillstring() as ds:

        def logged_after(action):
            before = len(ds.messages)
            action()
            return {c for s, c, m in ds.messages[before:]}

        def step_and_terminate_probe():
            ds.step(1e-3)  # logCalls
            ds.fmu.getFMUstate()  # logCalls

        # on with no categories: everything, logCalls included
        ds.fmu.setDebugLogging(True, [])
        assert "logCalls" in logged_after(step_and_terminate_probe)
        # on with a list: exactly those
        ds.fmu.setDebugLogging(True, ["logSolver"])
        assert logged_after(step_and_terminate_probe) == set()
        # off with a list: those off, the others stay
        ds.fmu.setDebugLogging(True, [])
        ds.fmu.setDebugLogging(False, ["logCalls"])
        assert "logCalls" not in logged_after(step_and_terminate_probe)
        ds.fmu.setDebugLogging(True, ["logCalls", "logEvents"])
        ds.fmu.setDebugLogging(False, ["logEvents"])
        assert logged_after(step_and_terminate_probe) == {"logCalls"}
        # off with no categories: nothing
        ds.fmu.setDebugLogging(False, [])
        assert logged_after(step_and_terminate_probe) == set()
        # an unknown name is refused (with its name) and changes nothing
        assert expect_error(ds.fmu.setDebugLogging, True, ["logCalls", "logEverything"])
        assert 'unknown log category "logEverything"' in ds.messages[-1][2]
        assert logged_after(step_and_terminate_probe) == set()


def test_errors_and_warnings_reach_the_logger_with_status_and_category_whatever_the_setting():
    with Drillstring() as ds:
        ds.fmu.setDebugLogging(False, [])
        assert expect_error(ds.fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=-1.0)
        status, category, message = ds.messages[-1]
        assert (status, category) == (3, "logStatusError") and message.startswith("fmi2DoStep:")
    # a warning: a resource location that is no file URI (this FMU reads no resources)
    md, unzipped = unzipped_fmu()
    received = []
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="Drillstring", instanceName="w")
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda e, n, s, c, m: received.append((s, c.decode(), m.decode())))
    slave.dll.fmi2Instantiate.restype = ctypes.c_void_p
    component = slave.dll.fmi2Instantiate(
        b"w", 1, md.guid.encode(), b"http://example.org/a%20b", ctypes.byref(callbacks), 0, 0
    )
    assert component
    slave.dll.fmi2FreeInstance(ctypes.c_void_p(component))
    assert len(received) == 1
    status, category, message = received[0]
    assert (status, category) == (1, "logStatusWarning")
    # the message is pre-formatted: an importer that formats it finds no '%' directives
    assert "%" not in message and "http://example.org/a#20b" in message


def test_instance_name_and_component_environment_reach_the_logger_unchanged():
    md, unzipped = unzipped_fmu()
    received = []
    marker = ctypes.c_int(42)
    environment = ctypes.addressof(marker)

    def logger(env, name, status, category, message):
        received.append((env, name.decode(), category.decode(), message.decode()))

    slave = FMU2Slave(
        guid=md.guid, unzipDirectory=unzipped, modelIdentifier="Drillstring", instanceName="rig 7 / string A"
    )
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.componentEnvironment = environment
    slave.instantiate(callbacks=callbacks, loggingOn=True)
    try:
        slave.setDebugLogging(True, [])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(0.0, 1e-3)
        vr = (fmi2ValueReference * 1)(9999)
        status = slave.dll.fmi2GetReal(ctypes.c_void_p(slave.component), vr, 1, (fmi2Real * 1)())
        assert status == 3
        slave.terminate()
    finally:
        slave.freeInstance()
    cats = {c for e, n, c, m in received}
    assert {"logCalls", "logSolver", "logStatusError"} <= cats
    assert all(e == environment for e, n, c, m in received)
    assert all(n == "rig 7 / string A" for e, n, c, m in received)
    assert ctypes.cast(received[0][0], ctypes.POINTER(ctypes.c_int)).contents.value == 42


def test_instantiate_failures_are_logged_through_the_given_logger():
    md, unzipped = unzipped_fmu()
    received = []
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="Drillstring", instanceName="g")
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda e, n, s, c, m: received.append((n, s, c.decode(), m.decode())))
    slave.dll.fmi2Instantiate.restype = ctypes.c_void_p
    wrong_guid = b"{00000000-0000-0000-0000-000000000000}"
    assert not slave.dll.fmi2Instantiate(b"g", 1, wrong_guid, None, ctypes.byref(callbacks), 0, 0)
    assert not slave.dll.fmi2Instantiate(b"g", 0, md.guid.encode(), None, ctypes.byref(callbacks), 0, 0)
    assert [(n, s, c) for n, s, c, m in received] == [(b"g", 3, "logStatusError")] * 2
    assert "GUID does not match" in received[0][3] and "Co-Simulation only" in received[1][3]
