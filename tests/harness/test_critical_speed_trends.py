"""drillsim critical-speed: bisection, and the DLPM paper's trends measured on the real FMU."""

import csv
import math

import pytest

import drillsim.sweeps.critical_speed as cs
from drillsim.fmu import simulate
from drillsim.indices import stick_slip_indices
from drillsim.sweeps.executor import ExecutorSpec
from sweep_cases import ROOT, drillsim, package, spec_of

SMALL_STUDY = ROOT / "examples" / "sweeps" / "critical_speed_small.toml"


def _threshold_study(low, high, tolerance, axes="stribeck_decay = [0.2, 0.9, 2.0]", extra=""):
    return spec_of(f"""
[base]
stop_time = 90.0
step_size = 0.002
transient = 60.0
[base.start_values]
initial_state = "rest"
[axes]
{axes}
[critical_speed]
unit = "rpm"
low = {low}
high = {high}
tolerance = {tolerance}
{extra}
""")


@pytest.mark.parametrize("threshold", [1.0, 57.3, 123.456, 250.0, 399.0])
def test_bisection_ends_within_half_a_tolerance_of_a_known_threshold(monkeypatch, tmp_path, threshold):
    """With a stand-in 'sticks' that switches at a known speed, the critical speed is within
    tolerance/2 of it after 2 + ceil(log2((high - low) / tolerance)) runs (the bisection
    count); thresholds outside [low, high] give below_range / above_range."""
    spec = _threshold_study(20.0, 400.0, 2.0)
    calls = []

    def fake_sticks(package, base, overrides, settings, value):
        calls.append(value)
        return value < threshold * (1 + overrides["stribeck_decay"])

    monkeypatch.setattr(cs, "sticks", fake_sticks)
    s = cs.run_critical_speed(spec, tmp_path, package(), ExecutorSpec(workers=0), progress=False, plots=False)
    with open(s["csv"], newline="") as f:
        body = list(csv.DictReader(f))
    assert len(body) == 3
    expected_runs = 2 + math.ceil(math.log2((400.0 - 20.0) / 2.0))
    for row in body:
        true = threshold * (1 + float(row["stribeck_decay [s/rad]"]))
        if true < 20.0:
            assert row["status"] == "below_range" and row["runs"] == "1"
            assert math.isnan(float(row["critical_speed [rpm]"]))
        elif true >= 400.0:
            assert row["status"] == "above_range" and row["runs"] == "2"
        else:
            assert row["status"] == "ok"
            assert abs(float(row["critical_speed [rpm]"]) - true) <= 1.0
            assert float(row["highest_sticking [rpm]"]) < true <= float(row["lowest_smooth [rpm]"])
            assert int(row["runs"]) == expected_runs


def _window_study(scan):
    return _threshold_study(20.0, 400.0, 2.0, axes="stribeck_decay = [0.9]", extra=f"scan = {scan}")


def _window_sticks(calls):
    """A stand-in 'sticks': sticking below 50 rpm and again in (120, 200) rpm."""

    def fake_sticks(package, base, overrides, settings, value):
        calls.append(value)
        return value < 50.0 or 120.0 < value < 200.0

    return fake_sticks


def _run_rows(spec, tmp_path):
    s = cs.run_critical_speed(spec, tmp_path, package(), ExecutorSpec(workers=0), progress=False, plots=False)
    with open(s["csv"], newline="") as f:
        return list(csv.DictReader(f))


def test_plain_bisection_misses_a_sticking_window_and_a_scan_finds_its_top(monkeypatch, tmp_path):
    """Sticking below 50 rpm and again in (120, 200) rpm: plain bisection (scan = 0) closes in
    on the lower switch (its first midpoint, 210 rpm, runs smoothly), a scan of 9 speeds
    (spacing 47.5 rpm, 162.5 rpm sticks) brackets the window's top: 200 rpm within tolerance/2,
    with 3 switches along the scan and 9 + ceil(log2(47.5 / 2)) runs."""
    calls = []
    monkeypatch.setattr(cs, "sticks", _window_sticks(calls))
    (plain,) = _run_rows(_window_study(0), tmp_path / "plain")
    assert plain["status"] == "ok" and abs(float(plain["critical_speed [rpm]"]) - 50.0) <= 1.0
    assert "scan_switches" not in plain
    calls.clear()
    (scanned,) = _run_rows(_window_study(9), tmp_path / "scan")
    assert scanned["status"] == "ok"
    assert abs(float(scanned["critical_speed [rpm]"]) - 200.0) <= 1.0
    assert float(scanned["highest_sticking [rpm]"]) < 200.0 <= float(scanned["lowest_smooth [rpm]"])
    assert int(scanned["scan_switches"]) == 3
    assert int(scanned["runs"]) == len(calls) == 9 + math.ceil(math.log2(47.5 / 2.0))


@pytest.mark.parametrize("threshold", [57.3, 399.0])
def test_scan_agrees_with_bisection_on_a_single_switch(monkeypatch, tmp_path, threshold):
    """One switch: the scanned search ends within tolerance/2 of it, as bisection does, with
    one switch counted; at 399 rpm the switch lies in the scan's last interval."""
    monkeypatch.setattr(cs, "sticks", lambda package, base, overrides, settings, value: value < threshold)
    (row,) = _run_rows(_window_study(5), tmp_path)
    assert row["status"] == "ok" and abs(float(row["critical_speed [rpm]"]) - threshold) <= 1.0
    assert int(row["scan_switches"]) == 1


@pytest.mark.parametrize("scan", ["1", "-3", "2.5", "true", '"8"'])
def test_a_bad_scan_is_refused_by_name(scan):
    with pytest.raises(Exception) as err:
        spec = _window_study(scan)
        cs.critical_speed_settings(spec)
    message = str(err.value).lower()
    assert "scan" in message and scan.strip('"').lower() in message


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    """examples/sweeps/critical_speed_small.toml through the CLI on two local workers."""
    out = tmp_path_factory.mktemp("critical")
    done = drillsim("critical-speed", SMALL_STUDY, "--out", out, "--workers", "2", "--no-progress")
    assert done.returncode == 0, done.stderr
    with open(out / "critical_speed.csv", newline="") as f:
        body = list(csv.DictReader(f))
    crit = {
        (float(r["stribeck_decay [s/rad]"]), float(r["wob_setpoint [kN]"])): float(r["critical_speed [rpm]"])
        for r in body
    }
    print(done.stdout)
    return out, body, crit


def test_critical_speed_rises_when_decay_factor_falls(small_study):
    """DLPM paper section 4 and conclusion (2): a lower decay factor gamma_b raises the
    critical speed, at both WOBs (string B, mu_s 0.8, mu_c 0.5, from rest)."""
    _, _, crit = small_study
    for wob in (50.0, 150.0):
        assert crit[(0.2, wob)] > crit[(2.0, wob)] + 8, crit


def test_critical_speed_rises_with_weight_on_bit(small_study):
    """DLPM paper Figs. 8-9: a higher WOB raises the critical speed, at both decay factors."""
    _, _, crit = small_study
    for decay in (0.2, 2.0):
        assert crit[(decay, 150.0)] > crit[(decay, 50.0)] + 8, crit


def test_critical_speed_bracket_holds_in_independent_fmpy_runs(small_study):
    """The bracket of one combination, re-run through fmpy.simulate_fmu from rest: the bit
    still sticks 60-90 s after the start at the bracket's lower end and never does at its
    upper end; the bracket is at most the stated 4 rpm wide."""
    _, body, _ = small_study
    row = next(r for r in body if r["stribeck_decay [s/rad]"] == "2.0" and r["wob_setpoint [kN]"] == "150.0")
    lo, hi = float(row["highest_sticking [rpm]"]), float(row["lowest_smooth [rpm]"])
    assert 0 < hi - lo <= 4.0

    def stuck_fraction(rpm):
        r = simulate(
            {
                "initial_state": "rest",
                "drive_speed": (rpm, "rpm"),
                "stribeck_decay": 2.0,
                "wob_setpoint": (150.0, "kN"),
            },
            90.0,
            step_size=0.002,
            outputs=["bit_speed", "stuck"],
        )
        return stick_slip_indices(r["time"], r["bit_speed"], stuck=r["stuck"], transient=60.0)["stuck_fraction"]

    assert stuck_fraction(lo) > 0
    assert stuck_fraction(hi) == 0


def test_critical_speed_writes_interaction_and_surface_plots(small_study):
    """The CLI draws the Fig. 8-style interaction plot and the Figs. 9-12-style surface
    (decay factor x WOB) as non-trivial PNGs."""
    out, _, _ = small_study
    for name in ("critical_speed_interaction.png", "critical_speed_surface_stribeck_decay_wob_setpoint.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
