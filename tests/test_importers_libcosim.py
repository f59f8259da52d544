"""libcosim (libcosimpy 0.0.6 from PyPI: the Open Simulation Platform's co-simulation
library, its own FMI loader, C++) steps the FMU through a stick-slip run, the inputs
changed by its override manipulator before every step; the result equals fmpy's bit
for bit when fmpy makes the same calls (tests/support/importer_reference.py).

libcosim keeps time in integer nanoseconds: it steps from t_k = k dt / 1e9 with
h = t_(k+1) - t_k, which differs from 0.001 in the last bits, and the FMU integrates
exactly to t + h (stick-slip amplifies a one-ulp change of the communication points
to 1e-5 rad/s within 15 s, so the replay must use libcosim's own doubles)."""

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from fmu_session import FMU_PATH, unzipped_fmu
from importer_reference import BOOLS, REALS, STEPS, WAVES, assert_identical, fmpy_run, wave_value

DT_NS = 1_000_000  # 1 ms


def libcosim_run():
    md, _ = unzipped_fmu()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    log_output_level(CosimLogLevel.ERROR)  # it warns that it ignores Enumeration variables
    execution = CosimExecution.from_step_size(step_size=DT_NS)
    slave = CosimLocalSlave(fmu_path=str(FMU_PATH), instance_name="drillstring")
    index = execution.add_local_slave(local_slave=slave)
    observer = CosimObserver.create_last_value()
    manipulator = CosimManipulator.create_override()
    assert execution.add_observer(observer=observer) and execution.add_manipulator(manipulator=manipulator)
    out = {n: np.empty(STEPS) for n in REALS + BOOLS}
    for k in range(1, STEPS + 1):
        names = list(WAVES)
        assert manipulator.slave_real_values(index, [vr[n] for n in names], [wave_value(n, k) for n in names])
        assert execution.step(), f"libcosim step {k} failed"
        reals = observer.last_real_values(index, [vr[n] for n in REALS])
        bools = observer.last_boolean_values(index, [vr[n] for n in BOOLS])
        for i, n in enumerate(REALS):
            out[n][k - 1] = reals[i]
        for i, n in enumerate(BOOLS):
            out[n][k - 1] = bools[i]
    assert execution.status().current_time == STEPS * DT_NS
    return out, slave, execution


def test_libcosim_run_equals_fmpy_bit_for_bit():
    theirs, _, _ = libcosim_run()
    times = [(k * DT_NS) / 1e9 for k in range(STEPS + 1)]
    sizes = [b - a for a, b in zip(times, times[1:])]
    ours = fmpy_run((times, sizes))
    theirs["time"] = np.asarray(times[1:])
    assert_identical(theirs, {n: ours[n][1:] for n in ours})
