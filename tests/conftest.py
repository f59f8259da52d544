"""pytest configuration shared by the suite."""

import ctypes

import pytest


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long-running checks (valgrind, importers built from source); "
                                       "deselect with -m 'not slow'")


# fmpy 0.3.32's native logger proxy (fmpy/logging) keeps one global Python callback:
# simulate_fmu(logger=f) -- drillsim's simulate does so -- leaves it pointing at f's
# freed ctypes thunk, and the next message any FMU sends through fmpy's default
# callbacks (a warning is always sent) jumps there: the whole pytest process dies
# with a segfault, depending on the order of the tests.  Re-point it at a callback
# that lives as long as the process before every test.
_PERMANENT_LOGGER = []


@pytest.fixture(autouse=True)
def _restore_fmpy_logger_proxy():
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage
    from fmpy.logging import addLoggerProxy

    if not _PERMANENT_LOGGER:
        _PERMANENT_LOGGER.append(fmi2CallbackLoggerTYPE(printLogMessage))
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _PERMANENT_LOGGER[0]
    addLoggerProxy(ctypes.byref(callbacks))
    yield
