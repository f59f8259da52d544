"""Findings of `make fuzz` (tests/fuzz/fuzz_fmi.c under ASan/UBSan) as regression
tests through the FMI API; the raw fuzzer inputs are in tests/fuzz/regressions and
replayed by `make fuzz` first.

1. huge-wave-history: a pipe so long (or a wave sample time so short) that the wave
   history of the DLPM needed 10^16 bytes: ASan's allocation-size-too-big, and for
   pipe_length = 1e308 an out-of-range double-to-long cast (undefined behaviour) in
   wave_init.  Now wave_init refuses more than WAVE_MAX_SAMPLES (4e6) samples and
   fmi2ExitInitializationMode returns fmi2Error with a message."""

import pytest

from fmu_session import Drillstring, expect_error


@pytest.mark.parametrize("start", [
    {"pipe_length": 1e308},
    {"pipe_length": 1e7},
    {"pipe_length": 2e4, "wave_sample_time": 1e-6},
    {"collar_length": 1e300},
])
def test_configuration_needing_an_absurd_wave_history_is_an_error_not_a_crash(start):
    fmu = Drillstring(initialize=False, **start)
    try:
        fmu.fmu.enterInitializationMode()
        assert expect_error(fmu.fmu.exitInitializationMode)
        assert any("the dlpm model could not be set up with these parameters" in m for m in fmu.errors())
        assert expect_error(fmu.fmu.doStep, currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        fmu.fmu.reset()  # and the instance recovers
        fmu.fmu.setupExperiment(startTime=0.0)
        fmu.initialize()
        fmu.step(1e-3)
    finally:
        fmu.free()


def test_a_long_string_within_the_limit_still_runs():
    """20 km of pipe at the default 1 ms wave sampling: 2.9e4 samples, far below the limit."""
    with Drillstring(pipe_length=2e4) as fmu:
        fmu.run(0.05)
        assert fmu.errors() == []
