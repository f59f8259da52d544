"""Stick-slip indices of a bit-speed record.

The definitions are those of docs/theory/controllers.md ("Stick-slip
indices").  All averages are time-weighted with the trapezoidal
rule on the actual sample times, so a record with a variable output interval
gives the same indices as a uniformly sampled one.
"""

import numpy as np

__all__ = ["stick_slip_indices"]

_trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 has only trapz


def stick_slip_indices(
    time, bit_speed, surface_speed=None, stuck=None, transient=0.0, threshold=1e-3, min_slip_speed=None
):
    """Stick-slip indices of a time history.

    Parameters
    ----------
    time : array_like, s
        Sample times, non-decreasing.
    bit_speed : array_like, rad/s
        Bit angular velocity w_b at those times.
    surface_speed : array_like, rad/s, optional
        Surface (rotary table / top drive) speed.  Its time-weighted mean is
        the reference speed Omega0.  Without it Omega0 is the mean bit speed
        (the same thing in a statistically steady state, where the twist of
        the string stays bounded).
    stuck : array_like of bool, optional
        The FMU's stick-phase flag.  Without it the bit counts as stuck where
        ``|bit_speed| < threshold``.
    transient : float, s
        Duration at the start of the record that is ignored: only samples with
        ``time >= time[0] + transient`` are used.
    threshold : float, rad/s
        Speed below which the bit counts as stuck when ``stuck`` is not given;
        also the smallest peak-to-peak bit speed that counts as an oscillation.
    min_slip_speed : float, rad/s, optional
        For the period only: a slip phase counts as one (so that the next stick
        onset starts a new cycle) only if |w_b| reaches this speed in it;
        default 0.1 |Omega0|, or ``threshold`` if Omega0 is 0.  A bit that
        breaks away and re-sticks at a crawl (a stutter at break-away) is then
        one stick phase, not an extra cycle.  Use 0 to count every onset.

    Returns
    -------
    dict
        stuck_fraction : 1
            Fraction of the time after the transient that the bit is stuck.
        severity : 1
            (max w_b - min w_b) / (2 mean w_b); NaN if mean w_b is 0.
        utr : 1
            Under-travel ratio (Omega0 - min w_b) / Omega0; NaN if Omega0 is 0.
        peak_ratio : 1
            max w_b / Omega0; NaN if Omega0 is 0.
        period : s
            Mean time between successive stick onsets (a sample flagged stuck
            after one that is not, and after a slip reaching
            ``min_slip_speed``).  With fewer than two onsets: the period of
            the dominant peak of the bit-speed spectrum.  NaN when there is no
            oscillation: the detrended peak-to-peak bit speed is below
            ``threshold`` or the dominant period exceeds half the window (fewer
            than two cycles cannot be told from a drift).
        mean_bit_speed : rad/s
            Time-weighted mean bit speed.
        mean_surface_speed : rad/s
            Omega0 as used above.
        max_bit_speed, min_bit_speed : rad/s
            Extremes of the bit speed after the transient.
        stick_onsets : int
            Number of stick onsets after the transient that count for the period.

    Raises
    ------
    ValueError
        Arrays of different lengths, decreasing time, or fewer than two
        samples spanning a positive duration after the transient.
    """
    t = np.asarray(time, dtype=float)
    w = np.asarray(bit_speed, dtype=float)
    if t.ndim != 1 or w.shape != t.shape:
        raise ValueError(f"time {t.shape} and bit_speed {w.shape} must be 1-D arrays of one length")
    if t.size and np.any(np.diff(t) < 0):
        raise ValueError("time must be non-decreasing")
    if t.size == 0:
        raise ValueError("empty time history")
    span = t[-1] - t[0]
    keep = t >= t[0] + transient - 1e-9 * max(abs(span), 1.0)
    t, w = t[keep], w[keep]
    if t.size < 2 or t[-1] <= t[0]:
        raise ValueError(
            f"the record after the transient of {transient} s must hold at least "
            "two samples spanning a positive duration"
        )
    duration = t[-1] - t[0]

    if stuck is None:
        s = np.abs(w) < threshold
    else:
        s = _same_length(stuck, keep, "stuck").astype(bool)
    if surface_speed is None:
        omega0 = _mean(w, t)
    else:
        omega0 = _mean(_same_length(surface_speed, keep, "surface_speed").astype(float), t)

    w_mean = _mean(w, t)
    w_max, w_min = float(w.max()), float(w.min())
    if min_slip_speed is None:
        min_slip_speed = 0.1 * abs(omega0) if omega0 != 0 else threshold
    onsets = _cycle_onsets(s, w, min_slip_speed)
    if onsets.size >= 2:
        period = float((t[onsets[-1]] - t[onsets[0]]) / (onsets.size - 1))
    else:
        period = _spectral_period(t, w, threshold)

    return {
        "stuck_fraction": float(_trapezoid(s.astype(float), t) / duration),
        "severity": _ratio(w_max - w_min, 2.0 * w_mean),
        "utr": _ratio(omega0 - w_min, omega0),
        "peak_ratio": _ratio(w_max, omega0),
        "period": period,
        "mean_bit_speed": w_mean,
        "mean_surface_speed": omega0,
        "max_bit_speed": w_max,
        "min_bit_speed": w_min,
        "stick_onsets": int(onsets.size),
    }


def _same_length(values, keep, name):
    a = np.asarray(values)
    if a.shape != keep.shape:
        raise ValueError(f"{name} {a.shape} must have the length of time {keep.shape}")
    return a[keep]


def _cycle_onsets(s, w, min_slip_speed):
    """Indices of stick onsets preceded (since the last counted one) by a real slip."""
    raw = np.flatnonzero(s[1:] & ~s[:-1]) + 1
    if raw.size < 2 or min_slip_speed <= 0:
        return raw
    speed = np.abs(w)
    counted = [raw[0]]
    for i in raw[1:]:
        if speed[counted[-1] : i].max() >= min_slip_speed:
            counted.append(i)
    return np.array(counted)


def _mean(x, t):
    """Time-weighted (trapezoidal) mean of x over t."""
    return float(_trapezoid(x, t) / (t[-1] - t[0]))


def _ratio(a, b):
    return float(a / b) if b != 0 else float("nan")


def _spectral_period(t, w, threshold):
    """Period [s] of the dominant spectral peak of w(t), NaN if none.

    The record is resampled on a uniform grid (median time step), the linear
    trend removed, a Hann window applied and the FFT zero-padded eightfold; the
    peak is refined by a parabola through the log magnitudes.
    """
    duration = t[-1] - t[0]
    steps = np.diff(t)
    dt = float(np.median(steps[steps > 0]))
    n = int(min(np.floor(duration / dt) + 1, 2**20))
    if n < 8:
        return float("nan")
    dt = duration / (n - 1)
    tu = t[0] + dt * np.arange(n)
    x = np.interp(tu, t, w)
    x = x - np.polyval(np.polyfit(tu - tu[0], x, 1), tu - tu[0])
    if np.ptp(x) < threshold:
        return float("nan")
    nfft = 1 << int(np.ceil(np.log2(8 * n)))
    mag = np.abs(np.fft.rfft(x * np.hanning(n), nfft))
    freq = np.fft.rfftfreq(nfft, dt)
    k = 1 + int(np.argmax(mag[1:]))
    if mag[k] <= 0.0 or freq[k] < 2.0 / duration:  # fewer than two cycles: a drift
        return float("nan")
    f = freq[k]
    if k < mag.size - 1 and mag[k - 1] > 0 and mag[k + 1] > 0:
        a, b, c = np.log(mag[k - 1 : k + 2])
        denom = a - 2.0 * b + c
        if denom < 0:
            f += 0.5 * (a - c) / denom * (freq[1] - freq[0])
    return float(1.0 / f) if f > 0 else float("nan")
