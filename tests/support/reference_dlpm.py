"""Independent numpy reference of the torsional DLPM drillstring.

Written from docs/theory/dlpm.md ("Reference string B", "The line") and the DLPM
paper (Alkaragoolee & Bryant 2021, docs/theory/dlpm.md), not from the
FMU's C code, so that tests can compare the two.

Method
------
Each line section (pipe, and collar if collar_length > 0) is a lossless
transmission line carried by its Riemann invariants

    a = (w + T/Z) / 2   travelling down,   b = (w - T/Z) / 2   travelling up,

with Z = J_p sqrt(G rho) and one-way delay tau = L sqrt(rho/G); w [rad/s] is
the local speed and T [N.m] the torque carried downward. A section of N cells
moves every invariant one cell per time step h, so a value entering one end
at step n leaves the other end at step n + N, exactly and without numerical
diffusion. The cell array of a section is kept as a window into the history
of the values that entered it: sliding the window by one index per step is
the one-cell shift, done without moving memory (O(1) per step instead of
np.roll's O(N)); the whole history also gives the stored wave energy by one
vectorised cumulative sum after the run. Cost: about 8 bytes x (5 + 2 per
section) of memory per internal step, about 1 s of CPU per 100 s simulated
at h = 2e-4 s.

Grid: h = output_interval / m with the smallest integer m such that h <= dt
and every section's N = round(tau / h) gives a delay (= effective length)
error |N h - tau| / tau below MAX_LENGTH_ERROR (0.1 %). The sample times
k * output_interval are then whole steps. For string B at dt = 2e-4 s:
h = 2e-4 s, N = 3195, length error 0.015 %. grid() reports the numbers.

Ends and joint, all at the step times t_n = n h:
  * joint between sections: continuity of speed and torque, scattering
    a_lower = (2 Z_u a_u + (Z_l - Z_u) b_l) / (Z_u + Z_l),
    b_upper = a_lower + b_l - a_u;
  * top, speed mode: w1 prescribed, T1 = Z (w1 - 2 b_in);
    torque mode: J_d w1' = T_drive - C_d w1 - T1;
  * bottom: J_b w' = T2 - C_b w - T_mud - T_fb, T2 = Z (2 a_in - w).
The lumped ODEs are advanced by the trapezoidal rule (implicit in the linear
terms, so the radiation damping Z w is unconditionally stable); the smooth
sliding friction is treated by one predictor-corrector pass.

Friction (docs/theory/bit_rock.md, Karnopp with Stribeck decay):
T_s = R_b W mu_s, T_c(w) = R_b W (mu_c + (mu_s - mu_c) exp(-gamma_b |w|)),
T_ab = T2 - T_mud. With |w| < band: stick (w held at 0, T_fb = T_ab) if
|T_ab| <= T_s, else break-away with T_fb = T_s sign(T_ab). Otherwise
T_fb = T_c(w) sign(w). A step of an explicit scheme jumps over the band, so
a sliding bit whose speed changes sign or lands in the band is set to w = 0
and the stick test runs at the next step.
"""

import math
import warnings
from array import array

import numpy as np

from closed_form import line_sections, steady_torque, with_defaults

MAX_LENGTH_ERROR = 1e-3  # allowed relative delay error of a section
MAX_REFINE = 16  # h is refined at most this much below dt

DEFAULT_DRIVE_SPEED = 2.0 * math.pi  # rad/s, start value in common.csv


def grid(params=None, dt=2e-4, output_interval=1e-3):
    """Time step and cell counts of the characteristic grid.

    Returns a dict: h [s] (internal step), m (steps per output sample) and
    sections (line_sections entries plus N cells, tau_eff = N h [s],
    L_eff [m] and length_error = |L_eff - L| / L).
    """
    if dt <= 0.0 or output_interval <= 0.0:
        raise ValueError("dt (%g s) and output_interval (%g s) must be > 0" % (dt, output_interval))
    sections = line_sections(params)
    m0 = max(1, int(math.ceil(output_interval / dt - 1e-9)))
    best = None
    for m in range(m0, m0 * MAX_REFINE + 1):
        h = output_interval / m
        counts = [max(1, int(round(s["tau"] / h))) for s in sections]
        err = max(abs(n * h - s["tau"]) / s["tau"] for n, s in zip(counts, sections))
        if best is None or err < best[0]:
            best = (err, m, h, counts)
        if err < MAX_LENGTH_ERROR:
            break
    err, m, h, counts = best
    if err >= MAX_LENGTH_ERROR:
        warnings.warn(
            "reference_dlpm: section delay error %.3g %% exceeds "
            "%.3g %%; use a smaller dt" % (100 * err, 100 * MAX_LENGTH_ERROR)
        )
    for s, n in zip(sections, counts):
        s["N"] = n
        s["tau_eff"] = n * h
        s["L_eff"] = s["L"] * n * h / s["tau"]
        s["length_error"] = abs(n * h - s["tau"]) / s["tau"]
    return {"h": h, "m": m, "sections": sections}


def _input_series(value, times, default):
    """Values of a constant or callable input at `times` as a float array.

    A callable is tried once on the whole array (fast for numpy
    expressions) and evaluated point by point if that fails or does not
    return one value per time.
    """
    if value is None:
        value = default
    if not callable(value):
        return np.full(times.shape, float(value))
    try:
        out = np.asarray(value(times), dtype=float)
        if out.shape == times.shape:
            return out
    except Exception:  # scalar-only callables, e.g. using math.sin
        pass
    return np.array([float(value(t)) for t in times])


def _initial_waves(p, sections, omega, wob, mud):
    """Constant (a, b) per section and the surface angle for the start state.

    'rest': everything zero. 'steady': the string turns at omega [rad/s]
    carrying the steady torque T [N.m], a = (omega + T/Z)/2,
    b = (omega - T/Z)/2, pre-twisted by T sum(L_eff / (G J_p)) [rad].
    """
    if p["initial_state"] == "rest":
        return [(0.0, 0.0) for _ in sections], 0.0, 0.0
    if p["initial_state"] != "steady":
        raise ValueError("initial_state %r" % (p["initial_state"],))
    torque = steady_torque(p, omega, wob, mud) if omega != 0.0 else 0.0
    waves = [(0.5 * (omega + torque / s["Z"]), 0.5 * (omega - torque / s["Z"])) for s in sections]
    twist = torque * sum(s["L_eff"] / s["GJ"] for s in sections)
    return waves, twist, omega


def _line_energy(hist, n_cells, z, h, steps):
    """Energy stored in one direction of a section at the given steps [J].

    At step n the cells hold hist[n .. n + N] (the value arriving at the far
    end down to the value just entered); the energy is
    Z * integral of value^2 over the section in time units, trapezoidal.
    """
    sq = hist * hist
    csum = np.concatenate(([0.0], np.cumsum(sq)))
    inner = csum[steps + n_cells + 1] - csum[steps]
    return z * h * (inner - 0.5 * (sq[steps] + sq[steps + n_cells]))


def simulate_dlpm(
    params=None,
    t_end=60.0,
    dt=2e-4,
    drive_speed=None,
    drive_torque=None,
    wob=97347.0,
    mud_torque=0.0,
    output_interval=1e-3,
):
    """Simulate the torsional DLPM and sample it every output_interval.

    params: FMU parameter names (see closed_form.STRING_B for the defaults,
    reference string B). t_end [s]: samples are taken at k*output_interval
    <= t_end, k = 0, 1, ...; the sample at t reports the state at t.
    dt [s]: upper bound of the internal step (see grid()).
    drive_speed [rad/s], drive_torque [N.m], wob [N], mud_torque [N.m]:
    None (common.csv start value), a number, or a callable of t [s].

    Returns a dict of numpy arrays: time [s], bit_speed [rad/s],
    surface_speed [rad/s], surface_torque [N.m], tob [N.m], wob [N],
    bit_angle [rad], twist [rad], stuck [0/1], string_energy [J] (line
    sections + BHA kinetic, + drive kinetic in torque mode).
    """
    p = with_defaults(params)
    if p["bha_inertia"] <= 0.0:
        raise ValueError("bha_inertia (%g kg.m2) must be > 0" % p["bha_inertia"])
    if p["drive_mode"] not in ("speed", "torque"):
        raise ValueError("drive_mode %r" % (p["drive_mode"],))
    if p["friction_law"] not in ("karnopp_stribeck", "none"):
        raise NotImplementedError("friction_law %r" % (p["friction_law"],))
    g = grid(p, dt, output_interval)
    h, m, sections = g["h"], g["m"], g["sections"]
    n_out = int(math.floor(t_end / output_interval + 1e-9))
    steps = n_out * m
    # Step times with the sample instants exactly k * output_interval.
    k, r = np.divmod(np.arange(steps + 1), m)
    times = k * output_interval + r * h

    ws = _input_series(drive_speed, times, DEFAULT_DRIVE_SPEED)
    td = _input_series(drive_torque, times, 0.0)
    wb = np.maximum(_input_series(wob, times, 97347.0), 0.0)
    tm = _input_series(mud_torque, times, 0.0)

    waves, phi1_0, w_start = _initial_waves(p, sections, ws[0], wb[0], tm[0])
    run = _march(p, sections, waves, w_start, h, steps, ws, td, wb, tm)
    return _outputs(p, sections, run, h, m, times, wb, phi1_0)


def _march(p, sections, waves, w_start, h, steps, ws, td, wb, tm):
    """Step the line sections and the lumped ends; one Python loop in time.

    Returns per-step series w1, w2, t1, tob, stuck and the wave histories
    A[s], B[s]: A[s][n + N_s] is the down-going value entering section s at
    step n (it reaches the bottom at step n + N_s), B[s] likewise for the
    up-going value entering at the bottom.
    """
    ns = len(sections)
    cells = [s["N"] for s in sections]
    zs = [s["Z"] for s in sections]
    a_hist, b_hist = [], []
    for (a0, b0), n_cells in zip(waves, cells):
        a_hist.append(array("d", [a0]) * (steps + n_cells + 2))
        b_hist.append(array("d", [b0]) * (steps + n_cells + 2))
    a_top, b_top, n_top, z_top = a_hist[0], b_hist[0], cells[0], zs[0]
    a_bot, b_bot, n_bot, z_bot = a_hist[-1], b_hist[-1], cells[-1], zs[-1]

    out_w1 = array("d", bytes(8 * (steps + 1)))
    out_w2 = array("d", bytes(8 * (steps + 1)))
    out_t1 = array("d", bytes(8 * (steps + 1)))
    out_tob = array("d", bytes(8 * (steps + 1)))
    out_stuck = array("b", bytes(steps + 1))

    torque_mode = p["drive_mode"] == "torque"
    friction = p["friction_law"] == "karnopp_stribeck"
    jd, cd = p["drive_inertia"], p["drive_damping"]
    jb, cb = p["bha_inertia"], p["bha_damping"]
    band, gamma = p["karnopp_band"], p["stribeck_decay"]
    rmus = p["bit_radius"] * p["mu_static"]
    rmuc = p["bit_radius"] * p["mu_coulomb"]
    rdmu = rmus - rmuc
    # Trapezoidal-rule coefficients of the two lumped inertias.
    top_den = jd / h + 0.5 * (z_top + cd)
    top_num = jd / h - 0.5 * (z_top + cd)
    bot_den = jb / h + 0.5 * (z_bot + cb)
    bot_num = jb / h - 0.5 * (z_bot + cb)

    ws_l, td_l, wb_l, tm_l = ws.tolist(), td.tolist(), wb.tolist(), tm.tolist()
    w1 = ws_l[0] if not torque_mode else w_start
    w2 = w_start

    for n in range(steps + 1):
        # Joints: scatter the waves meeting there (speed, torque continuous).
        for j in range(ns - 1):
            zu, zl = zs[j], zs[j + 1]
            au, bl = a_hist[j][n], b_hist[j + 1][n]
            al = (2.0 * zu * au + (zl - zu) * bl) / (zu + zl)
            a_hist[j + 1][n + cells[j + 1]] = al
            b_hist[j][n + cells[j]] = al + bl - au

        # Top end.
        if not torque_mode:
            w1 = ws_l[n]
        b_in = b_top[n]
        a_top[n + n_top] = w1 - b_in
        out_t1[n] = z_top * (w1 - 2.0 * b_in)
        out_w1[n] = w1

        # Bit: stick test for a bit inside the Karnopp band.
        a_in = a_bot[n]
        stuck = False
        t_fb = 0.0
        in_band = False
        if friction:
            t_s = rmus * wb_l[n]
            if abs(w2) < band:
                in_band = True
                t_ab = z_bot * (2.0 * a_in - w2) - tm_l[n]
                if abs(t_ab) <= t_s:
                    stuck = True
                    w2 = 0.0
                    t_fb = t_ab
                else:
                    t_fb = math.copysign(t_s, t_ab)
            else:
                t_fb = math.copysign(wb_l[n] * (rmuc + rdmu * math.exp(-gamma * abs(w2))), w2)
        b_bot[n + n_bot] = w2 - a_in
        out_w2[n] = w2
        out_tob[n] = t_fb
        out_stuck[n] = stuck
        if n == steps:
            break

        # Advance the drive (torque mode) by the trapezoidal rule.
        if torque_mode:
            b_mid = 0.5 * (b_in + b_top[n + 1])
            w1 = (top_num * w1 + 0.5 * (td_l[n] + td_l[n + 1]) + 2.0 * z_top * b_mid) / top_den

        # Advance the bit.
        if stuck:
            continue  # held at w = 0
        rhs = bot_num * w2 + z_bot * (a_in + a_bot[n + 1]) - 0.5 * (tm_l[n] + tm_l[n + 1])
        w_new = (rhs - t_fb) / bot_den
        if friction and not in_band:
            if w_new * w2 > 0.0 and abs(w_new) >= band:
                # Corrector: average the smooth sliding friction.
                mu_new = rmuc + rdmu * math.exp(-gamma * abs(w_new))
                t_fb_new = math.copysign(wb_l[n + 1] * mu_new, w_new)
                w_new = (rhs - 0.5 * (t_fb + t_fb_new)) / bot_den
            if w_new * w2 <= 0.0 or abs(w_new) < band:
                w_new = 0.0  # slid into the band: stick test next
        w2 = w_new

    return {
        "w1": np.frombuffer(out_w1, dtype=float),
        "w2": np.frombuffer(out_w2, dtype=float),
        "t1": np.frombuffer(out_t1, dtype=float),
        "tob": np.frombuffer(out_tob, dtype=float),
        "stuck": np.frombuffer(out_stuck, dtype=np.int8),
        "A": [np.frombuffer(x, dtype=float) for x in a_hist],
        "B": [np.frombuffer(x, dtype=float) for x in b_hist],
    }


def _cumtrapz(y, h):
    """Cumulative trapezoidal integral of equally spaced y, starting at 0."""
    out = np.empty_like(y)
    out[0] = 0.0
    np.cumsum(0.5 * h * (y[1:] + y[:-1]), out=out[1:])
    return out


def _outputs(p, sections, run, h, m, times, wb, phi1_0):
    """Angles and energies from the per-step series, sampled every m steps."""
    idx = np.arange(0, len(times), m)
    w1, w2 = run["w1"], run["w2"]
    phi1 = phi1_0 + _cumtrapz(w1, h)
    phi2 = _cumtrapz(w2, h)
    energy = 0.5 * p["bha_inertia"] * w2[idx] ** 2
    if p["drive_mode"] == "torque":
        energy += 0.5 * p["drive_inertia"] * w1[idx] ** 2
    for s, a_h, b_h in zip(sections, run["A"], run["B"]):
        energy += _line_energy(a_h, s["N"], s["Z"], h, idx)
        energy += _line_energy(b_h, s["N"], s["Z"], h, idx)
    return {
        "time": times[idx],
        "bit_speed": w2[idx].copy(),
        "surface_speed": w1[idx].copy(),
        "surface_torque": run["t1"][idx].copy(),
        "tob": run["tob"][idx].copy(),
        "wob": wb[idx].copy(),
        "bit_angle": phi2[idx],
        "twist": (phi1 - phi2)[idx],
        "stuck": run["stuck"][idx].astype(int),
        "string_energy": energy,
    }
