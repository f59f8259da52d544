"""drillsim bifurcation: peak detection, and the stick-slip / smooth branches of string B."""

import math

import numpy as np

from drillsim.sweeps.bifurcation import bifurcation_settings, find_peaks, read_bifurcation, run_bifurcation
from drillsim.sweeps.executor import ExecutorSpec
from sweep_cases import drillsim, package, spec_of

RPM = math.pi / 30


def test_peaks_of_a_sine_are_its_maxima_and_stick_plateaus_are_no_peaks():
    """Closed form: sin(2 pi t / T) over 7 periods has 7 maxima of 1 at t = T/4 + k T; a
    stick-slip-like signal (plateaus at 0 between half-sine slips) has one peak per slip;
    a flat top counts once; prominence drops ripples."""
    t = np.linspace(0, 7.0, 7001)
    idx = find_peaks(np.sin(2 * np.pi * t))
    assert idx.size == 7
    np.testing.assert_allclose(t[idx], 0.25 + np.arange(7), atol=1e-3)
    np.testing.assert_allclose(np.sin(2 * np.pi * t[idx]), 1.0, atol=1e-6)

    slip = np.where(np.sin(2 * np.pi * t / 2) > 0, 3 * np.sin(2 * np.pi * t / 2), 0.0)
    assert find_peaks(slip).size == 4  # slips peak at t = 0.5, 2.5, 4.5, 6.5

    flat = np.array([0, 1, 2, 2, 2, 1, 0, 1, 0], dtype=float)
    assert list(find_peaks(flat)) == [2, 7]
    ripple = 1.0 + 1e-6 * np.sin(40 * np.pi * t) + np.sin(2 * np.pi * t)
    assert find_peaks(ripple, prominence=1e-3).size == 7


BIFURCATION = """\
[base]
stop_time = 120.0
step_size = 0.002
transient = 60.0
[base.start_values]
initial_state = "rest"
[axes]
drive_speed = { values = [60, 200], unit = "rpm" }
[bifurcation]
unit = "rpm"
"""


def test_bit_speed_peaks_of_stick_slip_reach_two_to_three_times_the_table_speed(tmp_path):
    """docs/theory/dlpm.md / DLPM paper section 4: at 60 rpm string B sticks and slips, the bit
    speed peaking at 2-3.5x the table speed (several peaks, not steady); at 200 rpm it
    drills smoothly, every peak within 0.5-1.5x the table speed."""
    spec = spec_of(BIFURCATION)
    s = run_bifurcation(spec, tmp_path, package(), ExecutorSpec(workers=0), progress=False)
    assert s["ok"] == 2 and (tmp_path / "bifurcation.png").stat().st_size > 20_000
    rows = {r["drive_speed"]: r for r in read_bifurcation(s["csv"], spec, s["settings"])}
    slow, fast = rows[60.0], rows[200.0]
    assert not slow["steady"] and slow["peaks"].size >= 4
    ratio = slow["peaks"].max() / (60 * RPM)
    assert 2.0 < ratio < 3.5
    assert (fast["peaks"] > 0.5 * 200 * RPM).all() and (fast["peaks"] < 1.5 * 200 * RPM).all()


def test_wob_of_the_torsional_dlpm_is_one_steady_branch_at_the_setpoint(tmp_path):
    """--variable wob: the DLPM imposes the WOB (docs/theory/bit_rock.md), so the diagram is one dot
    per speed at wob_setpoint (97,347 N, the FMU default)."""
    path = tmp_path / "wob.toml"
    path.write_text(
        BIFURCATION.replace("stop_time = 120.0", "stop_time = 20.0")
        .replace("transient = 60.0", "transient = 10.0")
        .replace('[bifurcation]\nunit = "rpm"\n', "")
    )
    done = drillsim(
        "bifurcation", path, "--out", tmp_path / "out", "--variable", "wob", "--workers", "0", "--no-progress"
    )
    assert done.returncode == 0, done.stderr
    spec = spec_of(path.read_text(), path)
    settings = bifurcation_settings(spec, "wob")
    assert settings["unit"] == "kN"
    rows = read_bifurcation(tmp_path / "out" / "bifurcation_wob.csv", spec, settings)
    assert len(rows) == 2
    for r in rows:
        assert r["steady"] and r["peaks"].tolist() == [97347.0]
    assert (tmp_path / "out" / "bifurcation_wob.png").exists()
