"""Reflection coefficient of each surface controller, measured through the FMU.

docs/theory/controllers.md ("Impedance view"): a drive presenting Z_td to
the pipe reflects an up-going wave b as a down-going a = r b with
r = (Z - Z_td) / (Z + Z_td), Z = J_p sqrt(G rho).

Measurement (independent of the formula): reference string B rotating
steadily at 60 RPM with a free bit (friction_law none), a sinusoidal mud
torque at the bit sends waves up the pipe.  At the top the FMU's outputs give
the two waves, a = (w + T/Z)/2 leaving downwards and b = (w - T/Z)/2 arriving,
and r(omega) = A(omega)/B(omega), their Hann-windowed Fourier coefficients at
the excitation frequency.  The formula side is each controller's Z_td in closed
form (drillsim.components, with the drive's inertia and damping).

Measured at f_t = torsional_frequency_1 / 2 pi (0.140 Hz), step 1 ms:
stiff PI r = -0.991 + 0.022i (|r| 0.99: the wave goes back to the bit),
SoftTorque r = -0.420 (|r| 0.42: kp + drive damping = 717 vs Z = 292 N.m.s/rad),
Z-Torque r = 0.003 + 0.103i (|r| 0.10: the top absorbs ~99 % of the energy);
each within 0.01 of its formula.  (Printed by the test; run with -s.)
"""

import math

import numpy as np
import pytest

from drillsim import components as c
from drillsim.master import initial_values, simulate_system
from drillsim.schedule import Schedule


class SineMud:
    """A mud 'model' that is a pure sinusoidal torque at the bit [N.m]."""

    inputs = ("bit_speed", "flow_rate")
    outputs = ("mud_torque",)

    def __init__(self, amplitude, omega):
        self.amplitude, self.omega = amplitude, omega

    def reset(self, t0, inputs):
        return {"mud_torque": self.amplitude * math.sin(self.omega * t0)}

    def step(self, t, dt, inputs):
        return {"mud_torque": self.amplitude * math.sin(self.omega * (t + dt))}


@pytest.fixture(scope="module")
def line():
    v = initial_values(
        {"drive_mode": "torque"}, ["torsional_frequency_1", "pipe_od", "pipe_id", "shear_modulus", "density"]
    )
    z = c.pipe_impedance(v["pipe_od"], v["pipe_id"], v["shear_modulus"], v["density"])
    return z, v["torsional_frequency_1"]


def controllers(z, w1):
    kp_s, ki_s = c.stiff_pi_gains(z, 930.0)
    kp, ki = c.soft_torque_gains(z, 930.0, w1 / (2 * math.pi))
    return {
        "stiff_pi": c.PIController(kp_s, ki_s, "stiff_pi"),
        "soft_torque": c.PIController(kp, ki, "soft_torque"),
        "z_torque": c.ZTorque(kp_s, ki_s, z),
    }


def measure_reflection(topdrive, z, omega, periods=10, step=1e-3, amplitude=300.0):
    stop = round(periods * 2 * math.pi / omega / step) * step
    r = simulate_system(
        {"friction_law": "none", "initial_state": "steady"},
        stop,
        step,
        topdrive=topdrive,
        mud=SineMud(amplitude, omega),
        schedule=Schedule([], {"rpm": 60.0, "wob": 97347.0, "flow_rate": 0.0}),
        output_interval=10 * step,
    )
    t, w, torque = r["time"], r["surface_speed"], r["surface_torque"]
    a = 0.5 * (w + torque / z)
    b = 0.5 * (w - torque / z)
    window = np.hanning(t.size) * np.exp(-1j * omega * t)
    return np.sum(window * a) / np.sum(window * b)


@pytest.mark.parametrize("name", ["stiff_pi", "soft_torque", "z_torque"])
@pytest.mark.parametrize("harmonic", [1.0, 2.0])
def test_measured_reflection_coefficient_matches_the_impedance_formula(line, name, harmonic):
    z, w1 = line
    omega = harmonic * w1
    topdrive = c.TopDrive(controllers(z, w1)[name], c.Drive())
    predicted = topdrive.reflection(omega, z)
    measured = measure_reflection(topdrive, z, omega)
    print(
        f"\n{name} at {harmonic:g} x f_t ({omega / 2 / math.pi:.4f} Hz): measured r = "
        f"{measured:.4f} (|r| {abs(measured):.4f}), formula r = {predicted:.4f} "
        f"(|r| {abs(predicted):.4f})"
    )
    assert abs(measured - predicted) < 0.01


def test_reflection_ranks_the_controllers_as_the_impedance_view_says(line):
    """Stiff PI (kp >> Z) reflects almost all, SoftTorque partly, Z-Torque almost
    nothing, at the stick-slip frequency (formula values, checked above)."""
    z, w1 = line
    r = {name: abs(c.TopDrive(ctrl, c.Drive()).reflection(w1, z)) for name, ctrl in controllers(z, w1).items()}
    assert r["stiff_pi"] > 0.95
    assert 0.3 < r["soft_torque"] < 0.5
    assert r["z_torque"] < 0.15
