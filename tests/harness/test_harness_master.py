"""The harness master (drillsim.master) against the FMU run on its own.

Oracles: the FMU stepped by fmpy's simulate_fmu (for runs whose inputs do not
react to outputs the master must reproduce it bit for bit), and the closed-form
steady torque of a free bit (bha_damping + mud) * Omega.
"""

import math

import numpy as np
import pytest

from drillsim import components as c, fmu
from drillsim.master import HARNESS_SIGNALS, result_units, simulate_system
from drillsim.schedule import Schedule

COMPARED = ["bit_speed", "surface_speed", "surface_torque", "tob", "twist", "bit_angle", "stuck"]


def test_master_with_a_constant_torque_drive_is_the_fmus_own_torque_mode_bit_for_bit():
    """11 kN.m held by the drive from t = 0 (initial torque = command, so the rate
    limit never acts) on reference string B from rest, 15 s at 1 ms: the bit sticks
    and slips, and every output equals fmpy.simulate_fmu with drive_torque = 11 kN.m."""
    torque = 11e3
    topdrive = c.TopDrive(c.ConstantTorque(torque), c.Drive(initial_torque=torque))
    master = simulate_system({}, 15.0, 1e-3, topdrive=topdrive)
    own = fmu.simulate({"drive_mode": "torque", "drive_torque": torque}, 15.0, 1e-3)
    assert len(master) == len(own) == 15001
    assert master["stuck"].any() and not master["stuck"].all()
    for name in COMPARED:
        assert np.array_equal(master[name], own[name]), name
    assert np.all(master["drive_torque"] == torque)


def test_master_in_prescribed_speed_mode_is_the_fmus_own_speed_mode_bit_for_bit():
    master = simulate_system(
        {}, 10.0, 1e-3, topdrive=None, schedule=Schedule([], {"rpm": 60.0, "wob": 97347.0, "flow_rate": 0})
    )
    own = fmu.simulate({"drive_mode": "speed", "drive_speed": 2 * math.pi}, 10.0, 1e-3)
    for name in COMPARED:
        assert np.array_equal(master[name], own[name]), name


def test_mud_torque_adds_its_closed_form_to_the_steady_surface_torque():
    """Free bit (friction_law none) ramped to 60 RPM in 3 s (a speed step would send
    a sharp front that a lossless line with an inertia at the bit keeps forever),
    Bingham mud: after the transient the string carries
    (bha_damping + c_v) W + (tau_y + k_q Q) tanh(W / w_s)."""
    mud = c.BinghamMud(yield_torque=400.0, viscous_coefficient=1500.0, flow_coefficient=1e4, smoothing_speed=0.05)
    sched = Schedule([{"time": 0.0, "rpm": 60.0, "ramp": 3.0}], {"rpm": 0.0, "wob": 97347.0, "flow_rate": 0.04})
    r = simulate_system({"friction_law": "none"}, 40.0, 1e-3, mud=mud, schedule=sched, output_interval=0.1)
    w = 2 * math.pi
    expected = (50.0 + 1500.0) * w + (400.0 + 1e4 * 0.04) * math.tanh(w / 0.05)
    late = r["time"] > 35.0
    assert np.allclose(r["surface_torque"][late], expected, rtol=5e-3)
    assert np.allclose(r["mud_torque"][late], 1500.0 * w + 800.0 * math.tanh(w / 0.05), rtol=5e-3)


def test_top_drive_starts_bumpless_from_a_steady_state():
    """initial_state steady at 60 RPM: the drive's initial torque balances the string
    and its damping, so under SoftTorque the surface speed stays within 0.1 % of the
    set point (no start-up kick)."""
    z = c.pipe_impedance(0.127, 0.10861, 76.923e9, 7850.0)
    kp, ki = c.soft_torque_gains(z, 930.0, 0.14)
    topdrive = c.TopDrive(c.PIController(kp, ki), c.Drive())
    r = simulate_system(
        {"initial_state": "steady"},
        5.0,
        1e-3,
        topdrive=topdrive,
        schedule=Schedule([], {"rpm": 60.0, "wob": 97347.0, "flow_rate": 0}),
    )
    assert np.max(np.abs(r["surface_speed"] - 2 * math.pi)) < 2e-3 * math.pi
    assert r["drive_torque"][0] == pytest.approx(r["surface_torque"][0] + 425.0 * 2 * math.pi)


def test_master_result_has_every_fmu_variable_of_interest_and_the_harness_signals_with_units():
    md = fmu.model_description()
    r = simulate_system({}, 0.1, 1e-3, output_interval=0.02, topdrive=c.TopDrive(c.ConstantTorque(0.0), c.Drive()))
    assert np.allclose(r["time"], np.arange(0, 0.1001, 0.02))
    io = [v.name for v in md.modelVariables if v.causality in ("input", "output")]
    assert set(io) | set(HARNESS_SIGNALS) <= set(r.dtype.names)
    u = result_units()
    assert u["speed_setpoint"] == "rad/s" and u["drive_torque"] == "N.m" and u["flow_rate"] == "m3/s"


def test_master_refuses_drive_parameters_given_twice():
    with pytest.raises(ValueError, match="drive_inertia"):
        simulate_system({"drive_inertia": 100.0}, 0.1, topdrive=c.TopDrive(c.ConstantTorque(0), c.Drive()))
