"""FMU state of the lumped model (FMI 2.0 section 2.1.8): a replay from a saved or
serialized state repeats the original run bit for bit, with inputs changing every
step, in each bit-rock law (the rgd case carries its depth-by-angle history)."""

import math

import numpy as np
import pytest

from fmu_session import Drillstring
from lumped_cases import FEED, NAVARRO_LOPEZ, RGD_CASE, THREE_DOF

CONFIGS = {
    "navarro-lopez torque": (
        dict(NAVARRO_LOPEZ, drive_torque=10000.0),
        lambda t: {"drive_torque": 10000.0 + 300.0 * math.sin(0.9 * t)},
    ),
    "formation contact": (
        dict(THREE_DOF, drive_speed=8.0),
        lambda t: {"drive_speed": 8.0 + 0.5 * math.sin(0.7 * t), "hook_speed": FEED * (1 + 0.2 * math.sin(1.1 * t))},
    ),
    "rgd": (
        dict(RGD_CASE, drive_speed=2 * math.pi),
        lambda t: {"drive_speed": 2 * math.pi + 0.3 * math.sin(0.5 * t), "wob_setpoint": 1000.0 * (1 + math.sin(t))},
    ),
}
OUTS = ["bit_speed", "surface_torque", "tob", "wob", "rop", "bit_depth", "depth_of_cut", "stuck", "bit_bounce"]


def run(fmu, t_end, inputs):
    return fmu.run(t_end, h=1e-3, outputs=OUTS, inputs=inputs)


def same(a, b):
    return all(np.array_equal(a[k], b[k]) for k in a)


@pytest.mark.parametrize("config", CONFIGS)
def test_replay_from_saved_state_repeats_the_run_bit_for_bit(config):
    params, inputs = CONFIGS[config]
    with Drillstring(**params) as fmu:
        run(fmu, 14.0, inputs)
        state = fmu.fmu.getFMUstate()
        t_saved = fmu.time
        first = run(fmu, 30.0, inputs)
        fmu.fmu.setFMUstate(state)
        fmu.time = t_saved
        second = run(fmu, 30.0, inputs)
        fmu.fmu.freeFMUstate(state)
    assert first["stuck"].any() or first["bit_bounce"].any() or config == "rgd"
    assert same(first, second)


@pytest.mark.parametrize("config", CONFIGS)
def test_serialized_state_restores_in_a_second_instance_bit_for_bit(config):
    params, inputs = CONFIGS[config]
    with Drillstring(name="a", **params) as a, Drillstring(name="b", **params) as b:
        run(a, 5.0, inputs)
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)
        a.fmu.freeFMUstate(state)
        t_saved = a.time
        original = run(a, 9.0, inputs)
        restored = b.fmu.deSerializeFMUstate(blob)
        b.fmu.setFMUstate(restored)
        b.fmu.freeFMUstate(restored)
        b.time = t_saved
        replay = run(b, 9.0, inputs)
    assert same(original, replay)


def test_saving_a_state_does_not_change_the_run_beyond_rounding():
    """Saving restarts the solver at the communication point (so that a restored
    copy continues identically); the saved-from run must still be the same solution."""
    params, inputs = CONFIGS["formation contact"]
    with Drillstring(**params) as plain:
        ref = run(plain, 8.0, inputs)
    with Drillstring(**params) as fmu:
        part = run(fmu, 4.0, inputs)
        fmu.fmu.freeFMUstate(fmu.fmu.getFMUstate())
        rest = run(fmu, 8.0, inputs)
    w = np.concatenate([part["bit_speed"], rest["bit_speed"][1:]])
    np.testing.assert_allclose(w, ref["bit_speed"], atol=1e-5 * np.abs(ref["bit_speed"]).max())
