"""Stick-slip indices on synthetic signals with closed-form answers (no FMU needed)."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    from drillsim.indices import stick_slip_indices
except ImportError:  # not installed: use the source tree
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python-harness"))
    from drillsim.indices import stick_slip_indices

DT = 1e-3  # s


def square_wave(period=5.0, stuck_time=2.0, slip_speed=12.0, cycles=20):
    """Bit at rest for stuck_time [s], then at slip_speed [rad/s], repeated; t from 0."""
    n_period = int(round(period / DT))
    n_stuck = int(round(stuck_time / DT))
    i = np.arange(cycles * n_period + 1)
    t = i * DT
    w = np.where(i % n_period < n_stuck, 0.0, slip_speed)
    return t, w


def test_square_wave_stuck_fraction_and_period_are_the_duty_cycle_and_the_cycle_time():
    t, w = square_wave(period=5.0, stuck_time=2.0)
    ix = stick_slip_indices(t, w)
    assert ix["stuck_fraction"] == pytest.approx(0.4, abs=1e-4)
    assert ix["period"] == pytest.approx(5.0, rel=1e-9)
    assert ix["stick_onsets"] == 20


def test_a_stutter_at_break_away_is_not_a_new_cycle():
    # in one stick phase the bit creeps at 2 mm/s for 50 ms and sticks again
    t, w = square_wave(period=5.0, stuck_time=2.0, slip_speed=12.0)
    creep = (t >= 31.0) & (t < 31.05)
    w[creep] = 0.002
    ix = stick_slip_indices(t, w)
    assert ix["period"] == pytest.approx(5.0, rel=1e-9)
    assert ix["stick_onsets"] == 20
    every = stick_slip_indices(t, w, min_slip_speed=0.0)
    assert every["stick_onsets"] == 21
    assert every["period"] == pytest.approx(95.0 / 20)


def test_square_wave_stuck_flag_gives_the_same_indices_as_the_speed_threshold():
    t, w = square_wave(period=4.0, stuck_time=1.0, cycles=10)
    by_threshold = stick_slip_indices(t, w)
    by_flag = stick_slip_indices(t, w, stuck=w == 0.0)
    assert by_flag == pytest.approx(by_threshold, nan_ok=True)
    assert by_flag["stuck_fraction"] == pytest.approx(0.25, abs=1e-4)


def test_square_wave_severity_utr_and_peak_ratio_follow_from_the_extremes():
    slip = 12.0
    t, w = square_wave(period=5.0, stuck_time=2.0, slip_speed=slip)
    omega0 = 0.6 * slip  # the mean bit speed, driven at that surface speed
    ix = stick_slip_indices(t, w, surface_speed=np.full_like(t, omega0))
    assert ix["mean_bit_speed"] == pytest.approx(omega0, rel=1e-3)
    assert ix["severity"] == pytest.approx(slip / (2 * omega0), rel=1e-3)
    assert ix["utr"] == pytest.approx(1.0)
    assert ix["peak_ratio"] == pytest.approx(slip / omega0)


def test_sinusoid_severity_and_utr_are_amplitude_over_mean():
    w0, a, period = 10.0, 3.0, 4.0
    t = np.arange(0.0, 40.0 + DT / 2, DT)
    w = w0 + a * np.sin(2 * math.pi * t / period)
    ix = stick_slip_indices(t, w, surface_speed=np.full_like(t, w0))
    assert ix["severity"] == pytest.approx(a / w0, rel=1e-6)
    assert ix["utr"] == pytest.approx(a / w0, rel=1e-6)
    assert ix["peak_ratio"] == pytest.approx((w0 + a) / w0, rel=1e-6)
    assert ix["stuck_fraction"] == 0.0


def test_sinusoid_without_stick_onsets_takes_its_period_from_the_spectrum():
    w0, a, period = 10.0, 3.0, 4.0
    t = np.arange(0.0, 40.0 + DT / 2, DT)
    w = w0 + a * np.sin(2 * math.pi * t / period)
    ix = stick_slip_indices(t, w)
    assert ix["stick_onsets"] == 0
    assert ix["period"] == pytest.approx(period, rel=1e-3)
    assert ix["utr"] == pytest.approx(a / w0, rel=1e-6)  # Omega0 = mean bit speed


def test_constant_speed_is_not_stuck_not_severe_and_has_no_period():
    t = np.arange(0.0, 30.0 + DT / 2, DT)
    w = np.full_like(t, 6.283185)
    ix = stick_slip_indices(t, w, surface_speed=w)
    assert ix["stuck_fraction"] == 0.0
    assert ix["severity"] == 0.0
    assert ix["utr"] == 0.0
    assert ix["peak_ratio"] == pytest.approx(1.0)
    assert math.isnan(ix["period"])
    assert ix["mean_bit_speed"] == pytest.approx(6.283185)


def test_slow_drift_is_not_an_oscillation():
    t = np.arange(0.0, 30.0 + DT / 2, DT)
    w = 6.0 + 0.5 * (1.0 - np.exp(-t / 10.0))  # settling, no cycle
    assert math.isnan(stick_slip_indices(t, w)["period"])


def test_stuck_fraction_is_time_weighted_not_sample_counted():
    # stick phases sampled ten times more densely than slip phases
    t_parts, w_parts = [], []
    for k in range(10):
        t_parts.append(k * 5.0 + np.arange(0.0, 2.0, DT))  # stuck 2 s at 1 ms
        w_parts.append(np.zeros(2000))
        t_parts.append(k * 5.0 + 2.0 + np.arange(0.0, 3.0, 10 * DT))  # slip 3 s at 10 ms
        w_parts.append(np.full(300, 8.0))
    t = np.concatenate(t_parts + [np.array([50.0])])
    w = np.concatenate(w_parts + [np.array([0.0])])
    ix = stick_slip_indices(t, w)
    assert ix["stuck_fraction"] == pytest.approx(0.4, abs=2e-3)
    assert ix["mean_bit_speed"] == pytest.approx(0.6 * 8.0, rel=2e-3)
    assert ix["period"] == pytest.approx(5.0, rel=1e-9)


def test_transient_is_excluded_from_every_index():
    t = np.arange(0.0, 60.0 + DT / 2, DT)
    w = np.where(t < 20.0, 0.0, 6.0)  # stuck during the first 20 s, then steady
    ix = stick_slip_indices(t, w, transient=20.0)
    assert ix["stuck_fraction"] == 0.0
    assert ix["severity"] == 0.0
    assert math.isnan(ix["period"])
    assert stick_slip_indices(t, w)["stuck_fraction"] == pytest.approx(1 / 3, abs=1e-4)


def test_bit_at_rest_the_whole_time_is_fully_stuck():
    t = np.arange(0.0, 10.0 + DT / 2, DT)
    w = np.zeros_like(t)
    ix = stick_slip_indices(t, w, surface_speed=np.full_like(t, 2.0))
    assert ix["stuck_fraction"] == 1.0
    assert ix["utr"] == 1.0
    assert math.isnan(ix["severity"])  # mean bit speed 0
    assert math.isnan(ix["period"])


def test_bad_records_raise_value_errors():
    t = np.arange(0.0, 1.0, DT)
    with pytest.raises(ValueError, match="length"):
        stick_slip_indices(t, t[:-1])
    with pytest.raises(ValueError, match="non-decreasing"):
        stick_slip_indices(t[::-1], t)
    with pytest.raises(ValueError, match="transient"):
        stick_slip_indices(t, t, transient=5.0)
    with pytest.raises(ValueError, match="stuck"):
        stick_slip_indices(t, t, stuck=[True])
