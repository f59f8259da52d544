"""``drillsim run`` on every example scenario: exit status, files, printed indices.

Oracles: the files the help text promises (result.csv with 'name [unit]'
headers and every FMU input and output, time_history.png, phase.png), and the
printed indices recomputed from result.csv with drillsim.indices.
"""

import re

import numpy as np
import pytest

from drillsim import fmu, results
from drillsim.indices import stick_slip_indices
from drillsim.scenario import load_scenario
from harness_cli import EXAMPLES, drillsim

EXAMPLE_FILES = sorted(EXAMPLES.glob("*.toml"))


def test_the_examples_include_the_stick_slip_comparison():
    names = {p.name for p in EXAMPLE_FILES}
    assert {"stiff_pi.toml", "soft_torque.toml", "ztorque.toml"} <= names


@pytest.mark.parametrize("example", EXAMPLE_FILES, ids=lambda p: p.stem)
def test_run_writes_csv_with_units_plots_and_prints_the_indices(example, tmp_path):
    out = tmp_path / example.stem
    p = drillsim("run", example, "--out", out, "--no-progress", check=True)
    for name in ("result.csv", "time_history.png", "phase.png"):
        assert (out / name).stat().st_size > (20000 if name.endswith(".png") else 1000), name
        assert f"wrote {out / name}" in p.stdout
    data, unit = results.read_csv(out / "result.csv", with_units=True)
    md = fmu.model_description()
    for v in md.modelVariables:
        if v.causality in ("input", "output"):
            assert v.name in data.dtype.names, v.name
            assert unit[v.name] == (v.unit or (v.declaredType.unit if v.declaredType else "") or "")
    assert unit["time"] == "s" and unit["speed_setpoint"] == "rad/s" and unit["torque_command"] == "N.m"
    scenario = load_scenario(example)
    assert data["time"][-1] == pytest.approx(scenario.stop_time)
    assert np.allclose(np.diff(data["time"]), scenario.output_interval)
    ix = stick_slip_indices(
        data["time"], data["bit_speed"], data["surface_speed"], stuck=data["stuck"], transient=scenario.transient
    )
    printed = {
        k: float(re.search(rf"{label}\s+([-\d.naninf]+)", p.stdout).group(1))
        for k, label in (("stuck_fraction", "stuck fraction"), ("utr", "UTR"), ("severity", "severity"))
    }
    for k, v in printed.items():
        assert v == pytest.approx(ix[k], abs=6e-4), k


def test_run_stop_time_override_and_output_directory_creation(tmp_path):
    out = tmp_path / "a" / "b"
    drillsim("run", EXAMPLES / "soft_torque.toml", "--out", out, "--stop-time", "2.5", "--no-progress", check=True)
    data = results.read_csv(out / "result.csv")
    assert data["time"][-1] == pytest.approx(2.5)


def test_run_shows_a_progress_bar_only_on_runs_longer_than_its_delay(tmp_path, monkeypatch):
    """tqdm writes to stderr once a run has lasted DRILLSIM_PROGRESS_DELAY (default 2 s)."""
    short = drillsim("run", EXAMPLES / "stiff_pi.toml", "--out", tmp_path, "--stop-time", "5", check=True)
    assert "%" not in short.stderr
    monkeypatch.setenv("DRILLSIM_PROGRESS_DELAY", "0")
    p = drillsim("run", EXAMPLES / "stiff_pi.toml", "--out", tmp_path, "--stop-time", "5", check=True)
    assert "simulating" in p.stderr and "step/s" in p.stderr


def test_run_with_the_topdrive_fmu_couples_two_fmus_and_matches_the_python_top_drive(tmp_path):
    drillsim(
        "run", EXAMPLES / "ztorque.toml", "--out", tmp_path / "py", "--stop-time", "5", "--no-progress", check=True
    )
    p = drillsim(
        "run",
        EXAMPLES / "ztorque.toml",
        "--out",
        tmp_path / "fmu",
        "--stop-time",
        "5",
        "--no-progress",
        "--topdrive-fmu",
        check=True,
    )
    assert "(in the TopDrive FMU)" in p.stdout
    a = results.read_csv(tmp_path / "py" / "result.csv")
    b = results.read_csv(tmp_path / "fmu" / "result.csv")
    assert np.max(np.abs(a["bit_speed"] - b["bit_speed"])) < 1e-8
    assert np.max(np.abs(a["drive_torque"] - b["drive_torque"])) < 1e-6
