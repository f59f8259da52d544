"""fmi-sim 0.7.0 (from the Rust package registry, the pure-Rust FMI simulator of the rust-fmi project,
its own FMI 2.0 loader) runs the FMU through a 15 s stick-slip case; its CSV equals
fmpy's run bit for bit (fmi-sim steps at t = k h, prints round-trip decimals).

Slow: building fmi-sim from the Rust package registry takes 15-30 minutes on the 2-core machine
(`make importers-slow`, into _build/fmi-sim); the test builds it when missing."""

import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fmu_session import FMU_PATH, Drillstring

ROOT = Path(__file__).resolve().parents[1]
FMI_SIM = ROOT / "_build" / "fmi-sim" / "bin" / "fmi-sim"


@pytest.mark.slow
def test_fmi_sim_run_equals_fmpy_bit_for_bit(tmp_path):
    if not FMI_SIM.is_file():
        built = subprocess.run(["make", "-s", "importers-slow"], cwd=ROOT, capture_output=True, text=True, timeout=3600)
        assert built.returncode == 0, built.stdout[-3000:] + built.stderr[-3000:]
    out = tmp_path / "fmi-sim.csv"
    done = subprocess.run(
        [FMI_SIM, "--model", FMU_PATH, "-o", out, "co-simulation", "--step", "0.001", "-n", "0", "-s", "0", "-f", "15"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    rows = list(csv.DictReader(out.open()))
    with Drillstring() as ds:
        ours = ds.run(15.0, h=1e-3, outputs=["bit_speed", "surface_torque", "tob", "twist", "stuck"])
    assert len(rows) == len(ours["time"])
    assert np.array_equal([float(r["time"]) for r in rows], ours["time"])
    assert np.sum(np.diff(ours["stuck"]) != 0) >= 3  # stick-slip
    for name in ("bit_speed", "surface_torque", "tob", "twist"):
        assert np.array_equal([float(r[name]) for r in rows], ours[name]), name
    assert np.array_equal([r["stuck"] == "true" for r in rows], ours["stuck"])
