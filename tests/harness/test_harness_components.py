"""Harness components without the FMU: drive limits, controller laws, mud, schedule.

Oracles are closed forms written out in each test (rate-limited ramp,
saturation, PI sums, the Bingham formula, piecewise-linear set points).
"""

import math

import numpy as np
import pytest

from drillsim import components as c
from drillsim.schedule import Schedule


def test_drive_refers_motor_inertia_through_the_gearbox_square():
    d = c.Drive(gear_ratio=4.0, motor_inertia=10.0, table_inertia=100.0, damping=7.0)
    assert d.inertia == pytest.approx(100.0 + 16.0 * 10.0)
    assert d.fmu_parameters() == {"drive_inertia": pytest.approx(260.0), "drive_damping": 7.0}


def test_drive_torque_ramps_at_the_rate_limit_then_saturates_at_the_torque_limit():
    """Command step 0 -> 80 kN.m at the table, ratio 5: the motor torque rises by
    rate*dt per step (50 kN.m/s) until its 10 kN.m limit, i.e. 50 kN.m at the table."""
    d = c.Drive(gear_ratio=5.0, motor_torque_limit=10e3, motor_torque_rate_limit=50e3)
    d.reset(0.0, {}, 0.0)
    dt = 1e-3
    motor = [d.step(k * dt, dt, {"torque_command": 80e3})["motor_torque"] for k in range(300)]
    expected = np.minimum(50e3 * dt * np.arange(1, 301), 10e3)
    assert np.allclose(motor, expected, rtol=0, atol=1e-9)
    assert d.step(0.3, dt, {"torque_command": 80e3})["drive_torque"] == pytest.approx(50e3)


def test_drive_rejects_a_nonpositive_gear_ratio_by_name():
    with pytest.raises(ValueError, match="gear_ratio = 0.0"):
        c.Drive(gear_ratio=0.0)


def test_pi_command_is_kp_error_plus_the_forward_euler_integral():
    pi = c.PIController(kp=100.0, ki=50.0)
    pi.reset(0.0, {"speed_setpoint": 2.0}, initial_torque=10.0)
    errors = [2.0 - w for w in (0.0, 0.5, 1.0, 1.5)]
    out = [
        pi.step(0.0, 0.1, {"speed_setpoint": 2.0, "surface_speed": w, "surface_torque": 0.0})["torque_command"]
        for w in (0.0, 0.5, 1.0, 1.5)
    ]
    integral = 10.0
    for e, u in zip(errors, out):
        assert u == pytest.approx(100.0 * e + integral)
        integral += 50.0 * e * 0.1


def test_z_torque_reference_drops_by_the_highpassed_torque_over_the_impedance():
    """A torque step of 1000 N.m seen through impedance 500: the reference falls by
    2 rad/s at once and recovers as exp(-corner t) (first-order high-pass)."""
    z = c.ZTorque(kp=0.0, ki=0.0, impedance=500.0, torque_highpass=0.5, min_speed_fraction=0.0)
    z.reset(0.0, {"surface_torque": 0.0}, 0.0)
    dt = 1e-3
    refs = [
        z.step(k * dt, dt, {"speed_setpoint": 6.0, "surface_speed": 6.0, "surface_torque": 1000.0})["speed_reference"]
        for k in range(2001)
    ]
    assert refs[0] == pytest.approx(6.0 - 2.0)
    assert refs[2000] == pytest.approx(6.0 - 2.0 * math.exp(-0.5 * 2.0), abs=2e-3)


def test_z_torque_reference_never_drops_below_its_floor():
    z = c.ZTorque(kp=0.0, ki=0.0, impedance=100.0, min_speed_fraction=0.5)
    z.reset(0.0, {"surface_torque": 0.0}, 0.0)
    out = z.step(0.0, 1e-3, {"speed_setpoint": 6.0, "surface_speed": 0.0, "surface_torque": 5e3})
    assert out["speed_reference"] == pytest.approx(3.0)


def test_impedance_rules_follow_the_physics_notes():
    """Z = J_p sqrt(G rho) for reference string B's pipe (J_p = pi/32 (od^4 - id^4));
    SoftTorque: kp = Z, ki = (2 pi f)^2 J; stiff PI: kp = 30 Z."""
    z = c.pipe_impedance(0.127, 0.10861, 76.923e9, 7850.0)
    jp = math.pi / 32 * (0.127**4 - 0.10861**4)
    assert z == pytest.approx(jp * math.sqrt(76.923e9 * 7850.0))
    assert 280 < z < 300
    kp, ki = c.soft_torque_gains(z, 930.0, 0.14)
    assert kp == z and ki == pytest.approx((2 * math.pi * 0.14) ** 2 * 930.0)
    kp, ki = c.stiff_pi_gains(z, 930.0)
    assert kp == pytest.approx(30 * z) and ki == pytest.approx(kp**2 / (4 * 930.0))


def test_soft_torque_is_a_pure_damper_at_its_tuning_frequency():
    """At f_t the integral stiffness cancels the inertia: Z_td = kp + C, real."""
    z = 291.9
    kp, ki = c.soft_torque_gains(z, 930.0, 0.14)
    td = c.TopDrive(c.PIController(kp, ki), c.Drive())
    w = 2 * math.pi * 0.14
    assert td.impedance(w) == pytest.approx(z + 425.0)
    assert td.reflection(w, z) == pytest.approx((z - z - 425.0) / (z + z + 425.0))


def test_bingham_mud_torque_is_the_smoothed_plastic_plus_viscous_drag():
    mud = c.BinghamMud(yield_torque=300.0, viscous_coefficient=40.0, flow_coefficient=1e4, smoothing_speed=0.1)
    for w, q in ((5.0, 0.03), (-2.0, 0.0), (0.0, 0.05), (0.05, 0.02)):
        expected = (300.0 + 1e4 * q) * math.tanh(w / 0.1) + 40.0 * w
        assert mud.step(0.0, 1e-3, {"bit_speed": w, "flow_rate": q})["mud_torque"] == pytest.approx(expected)


def test_schedule_steps_and_ramps_are_piecewise_linear():
    s = Schedule(
        [{"time": 0.0, "rpm": 60.0}, {"time": 10.0, "rpm": 90.0, "ramp": 5.0}, {"time": 12.0, "wob": 50e3}],
        {"rpm": 0.0, "wob": 97347.0, "flow_rate": 0.0},
    )
    t = np.array([0.0, 9.999, 10.0, 12.5, 15.0, 20.0])
    v = s.sample(t)
    rpm = np.array([60, 60, 60, 60 + 30 * 2.5 / 5, 90, 90])
    assert np.allclose(v["speed_setpoint"], rpm * math.pi / 30)
    assert np.allclose(v["wob_setpoint"], [97347, 97347, 97347, 50e3, 50e3, 50e3])
    assert np.all(v["flow_rate"] == 0)
    assert not s.is_constant(20.0) and s.is_constant(9.0)


def test_schedule_is_constant_only_without_changes_after_the_start():
    init = {"rpm": 0.0, "wob": 1.0, "flow_rate": 0.0}
    assert Schedule([{"time": 0.0, "rpm": 60.0}], init).is_constant(100.0)
    assert not Schedule([{"time": 0.0, "rpm": 60.0}, {"time": 5.0, "rpm": 70.0}], init).is_constant(100.0)
    assert Schedule([{"time": 0.0, "rpm": 60.0}, {"time": 500.0, "rpm": 70.0}], init).is_constant(100.0)
    assert not Schedule([{"time": 0.0, "rpm": 60.0, "ramp": 3.0}], init).is_constant(100.0)


def test_schedule_rejects_overlapping_ramps_and_unordered_times():
    init = {"rpm": 0.0, "wob": 0.0, "flow_rate": 0.0}
    with pytest.raises(ValueError, match="rpm changes at 3.0 s while the previous rpm ramp"):
        Schedule([{"time": 0.0, "rpm": 60.0, "ramp": 5.0}, {"time": 3.0, "rpm": 80.0}], init)
    with pytest.raises(ValueError, match="comes before"):
        Schedule([{"time": 5.0, "rpm": 60.0}, {"time": 3.0, "rpm": 80.0}], init)
