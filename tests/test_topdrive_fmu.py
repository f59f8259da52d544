"""The TopDrive FMU (dist/TopDrive.fmu): built by the generic FMI layer from its own
model file and table, equal to the Python components it mirrors.

Oracles: fmpy's validator; the referred inertia J_t + n^2 J_m and the rate-limited
ramp in closed form; drillsim.components (written separately in Python) step by
step; the harness master with the Python top drive for the FMU-to-FMU coupling.
"""

import math
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from drillsim import components as c
from drillsim.fmu import SimulationError
from drillsim.instance import FmuInstance
from drillsim.master import initial_values, simulate_system
from drillsim.scenario import load_scenario
from drillsim.topdrive_fmu import FmuTopDrive, default_topdrive_path, fmu_parameters
from harness_cli import EXAMPLES

FMU = default_topdrive_path()


def test_topdrive_fmu_validates_and_names_its_own_model():
    assert FMU.exists(), f"no {FMU}: run make fmu"
    assert validate_fmu(str(FMU)) == []
    md = read_model_description(str(FMU))
    assert md.coSimulation.modelIdentifier == "TopDrive"
    names = {v.name: v for v in md.modelVariables}
    assert names["drive_torque"].causality == "output"
    assert {"speed_setpoint", "surface_speed", "surface_torque"} == {
        n for n, v in names.items() if v.causality == "input"
    }
    with zipfile.ZipFile(FMU) as z:
        assert "binaries/linux64/TopDrive.so" in z.namelist()
        assert "documentation/index.html" in z.namelist()


@pytest.mark.skipif(shutil.which("nm") is None, reason="needs binutils' nm")
def test_topdrive_binary_exports_only_fmi_functions(tmp_path):
    with zipfile.ZipFile(FMU) as z:
        so = z.extract("binaries/linux64/TopDrive.so", tmp_path)
    out = subprocess.run(["nm", "-D", "--defined-only", so], capture_output=True, text=True).stdout
    symbols = [line.split()[-1] for line in out.splitlines() if line.strip()]
    assert symbols and all(s.startswith("fmi2") for s in symbols), symbols


@pytest.mark.skipif(shutil.which("nm") is None, reason="needs binutils' nm")
def test_topdrive_binary_links_no_solver(tmp_path):
    """TopDrive's model has no ODEs: its binary carries neither the solver layer nor
    SUNDIALS (the Drillstring binary, built the same way, does: the check can see them)."""

    def solver_symbols(fmu, name):
        with zipfile.ZipFile(fmu) as z:
            so = z.extract(f"binaries/linux64/{name}.so", tmp_path / name)
        out = subprocess.run(["nm", so], capture_output=True, text=True, check=True).stdout
        return [
            line.split()[-1]
            for line in out.splitlines()
            if line.split()[-1].startswith(("CVode", "SUN", "N_V", "solver_", "integrator_"))
        ]

    assert solver_symbols(FMU, "TopDrive") == []
    assert len(solver_symbols(FMU.parent / "Drillstring.fmu", "Drillstring")) > 100


def test_calculated_parameters_are_the_referred_inertia_and_the_table_torque_limit():
    v = initial_values(
        {"gear_ratio": 4.0, "motor_inertia": 12.0, "table_inertia": 300.0, "motor_torque_limit": 2e3},
        ["drive_inertia", "table_torque_limit"],
        fmu=FMU,
    )
    assert v["drive_inertia"] == pytest.approx(300.0 + 16 * 12.0)
    assert v["table_torque_limit"] == pytest.approx(8e3)


def test_a_bad_gear_ratio_is_an_error_naming_it():
    with pytest.raises(SimulationError, match=r"gear_ratio = 0: must be > 0"):
        FmuInstance.open({"gear_ratio": 0.0}, fmu=FMU)


def test_motor_torque_ramps_at_its_rate_limit_and_saturates():
    with FmuInstance.open({"controller": "constant_torque", "constant_torque": 80e3}, fmu=FMU) as s:
        motor = []
        for k in range(300):
            s.do_step(k * 1e-3, 1e-3)
            motor.append(s.get_values(["motor_torque"])["motor_torque"])
        assert np.allclose(motor, np.minimum(50e3 * 1e-3 * np.arange(1, 301), 10e3), atol=1e-6)
        assert s.get_values(["drive_torque"])["drive_torque"] == pytest.approx(50e3)


def controllers():
    z = 291.9
    kp, ki = c.stiff_pi_gains(z, 930.0)
    return {
        "constant_torque": c.ConstantTorque(12e3),
        "stiff_pi": c.PIController(kp, ki, "stiff_pi"),
        "soft_torque": c.PIController(z, 718.3, "soft_torque"),
        "z_torque": c.ZTorque(kp, ki, z),
    }


@pytest.mark.parametrize("kind", ["constant_torque", "stiff_pi", "soft_torque", "z_torque"])
def test_each_controller_steps_like_its_python_class(kind):
    """Random-ish measurements (including torque swings that hit the Z-Torque floor
    and commands beyond the drive's limits), 2000 steps of 1 ms: every output within
    1e-9 of the Python TopDrive (the FMU's step is t_end - t, a rounding from h)."""
    py = c.TopDrive(controllers()[kind], c.Drive(initial_torque=3e3))
    rng = np.random.default_rng(6)
    speed = 6.0 + np.cumsum(rng.normal(0, 0.05, 2000))
    torque = 9e3 + 4e3 * np.sin(np.arange(2000) * 2e-3) + rng.normal(0, 200, 2000)
    inputs0 = {"speed_setpoint": 2 * math.pi, "surface_speed": speed[0], "surface_torque": torque[0]}
    start = {**fmu_parameters(py), **inputs0}
    py_out = [py.reset(0.0, inputs0)]
    with FmuInstance.open(start, fmu=FMU) as s:
        names = list(c.TopDrive.outputs)
        fmu_out = [s.get_values(names)]
        for k in range(1, 2000):
            u = {"speed_setpoint": 2 * math.pi, "surface_speed": speed[k], "surface_torque": torque[k]}
            s.set_values(u)
            s.do_step((k - 1) * 1e-3, 1e-3)
            fmu_out.append(s.get_values(names))
            py_out.append(py.step((k - 1) * 1e-3, 1e-3, u))
    for name in names:
        a = np.array([o[name] for o in fmu_out])
        b = np.array([o[name] for o in py_out])
        assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * np.max(np.abs(b)) + 1e-12), name
    if kind == "z_torque":
        assert np.any(np.isclose([o["speed_reference"] for o in py_out], math.pi))  # the floor


def test_fmu_state_replays_bit_for_bit():
    with FmuInstance.open({"controller": "z_torque"}, fmu=FMU) as s:

        def run(k0, k1):
            out = []
            for k in range(k0, k1):
                s.set_values({"surface_speed": 6.0 + 0.01 * math.sin(k), "surface_torque": 9e3 + 50 * k})
                s.do_step(k * 1e-3, 1e-3)
                out.append(s.get_values(["drive_torque", "speed_reference"]))
            return out

        run(0, 100)
        state = s.fmu.getFMUstate()
        first = run(100, 300)
        s.fmu.setFMUstate(state)
        s.fmu.freeFMUstate(state)
        assert run(100, 300) == first


def test_fmu_to_fmu_coupling_equals_the_python_top_drive():
    """stiff_pi.toml for 30 s (stick-slip): Drillstring.fmu + TopDrive.fmu through the
    harness master against Drillstring.fmu + the Python classes."""
    built = load_scenario(EXAMPLES / "stiff_pi.toml").build()
    args = (built["start_values"], 30.0, 1e-3)
    kw = {"mud": built["mud"], "schedule": built["schedule"], "output_interval": 0.01}
    python = simulate_system(*args, topdrive=built["topdrive"], **kw)
    fmu_td = FmuTopDrive.like(built["topdrive"])
    try:
        fmus = simulate_system(*args, topdrive=fmu_td, **kw)
    finally:
        fmu_td.close()
    assert python["stuck"].any()
    assert np.array_equal(python["stuck"], fmus["stuck"])
    for name in ("bit_speed", "surface_speed"):
        assert np.max(np.abs(python[name] - fmus[name])) < 1e-8, name
    for name in ("surface_torque", "drive_torque", "torque_command"):
        assert np.max(np.abs(python[name] - fmus[name])) < 1e-6, name
