"""Figures of simulation results, one function per plot.

Figures are drawn on matplotlib's Agg canvas directly (no pyplot), so they
never need a display and leave the caller's pyplot backend alone.
"""

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .indices import stick_slip_indices

__all__ = ["plot_time_history", "indices_title"]

RPM_PER_RAD_S = 30.0 / math.pi  # rpm per rad/s
KNM_PER_NM = 1e-3  # kN.m per N.m


def _require(result, names):
    missing = [n for n in names if n not in (result.dtype.names or ())]
    if missing:
        raise ValueError(f"result lacks the field(s) {', '.join(missing)}")


def _legend_above(ax):
    """Legend in one row above the axes' top right corner, clear of the curves."""
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncols=4, fontsize="small",
              frameon=False, borderaxespad=0.2)


def indices_title(ix, transient=0.0):
    """One-line summary of a :func:`stick_slip_indices` dict, for figure titles."""
    period = "no oscillation" if math.isnan(ix["period"]) else f"period {ix['period']:.2f} s"
    after = f" (after {transient:g} s)" if transient else ""
    return (f"stuck {100 * ix['stuck_fraction']:.1f} %, peak {ix['peak_ratio']:.2f} x Omega0, "
            f"{period}, severity {ix['severity']:.2f}, UTR {ix['utr']:.2f}{after}")


def plot_time_history(result, path, transient=0.0, indices=None, title=None):
    """Plot speeds and torques against time and save the figure.

    Parameters
    ----------
    result : numpy structured array
        Fields 'time' [s], 'bit_speed' and 'surface_speed' [rad/s],
        'surface_torque' and 'tob' [N.m]; optional 'stuck' (bool) shades the
        stick phases on the speed axis.
    path : str or Path
        Output file; the format follows the suffix (.png, .pdf, .svg).
    transient : float, s
        Start-up time excluded from the indices in the title (and marked by a
        dotted line).
    indices : dict, optional
        Precomputed :func:`drillsim.indices.stick_slip_indices`; computed here otherwise.
    title : str, optional
        First title line; default 'Drillstring time history'.

    Returns
    -------
    Path
        ``path``.

    Axes: (1) bit and surface speed [rpm], (2) surface torque and torque on
    bit [kN.m].
    """
    _require(result, ["time", "bit_speed", "surface_speed", "surface_torque", "tob"])
    t = np.asarray(result["time"], dtype=float)
    has_stuck = "stuck" in result.dtype.names
    stuck = np.asarray(result["stuck"], dtype=bool) if has_stuck else None
    if indices is None:
        indices = stick_slip_indices(t, result["bit_speed"], result["surface_speed"],
                                     stuck=stuck, transient=transient)

    fig = Figure(figsize=(11, 7), layout="constrained")
    FigureCanvasAgg(fig)
    ax_speed, ax_torque = fig.subplots(2, 1, sharex=True)

    if has_stuck and stuck.any():
        ax_speed.fill_between(t, 0, 1, where=stuck, step="post", color="tab:red", alpha=0.15,
                              linewidth=0, transform=ax_speed.get_xaxis_transform(),
                              label="stuck")
    ax_speed.plot(t, result["surface_speed"] * RPM_PER_RAD_S, color="tab:blue", lw=1.0,
                  label="surface speed")
    ax_speed.plot(t, result["bit_speed"] * RPM_PER_RAD_S, color="tab:orange", lw=0.8,
                  label="bit speed")
    ax_speed.axhline(0.0, color="0.5", lw=0.5)
    ax_speed.set_ylabel("speed [rpm]")
    _legend_above(ax_speed)

    ax_torque.plot(t, result["surface_torque"] * KNM_PER_NM, color="tab:blue", lw=1.0,
                   label="surface torque")
    ax_torque.plot(t, result["tob"] * KNM_PER_NM, color="tab:green", lw=0.8,
                   label="torque on bit")
    ax_torque.set_ylabel("torque [kN.m]")
    ax_torque.set_xlabel("time [s]")
    _legend_above(ax_torque)

    for ax in (ax_speed, ax_torque):
        ax.grid(True, lw=0.3)
        if transient:
            ax.axvline(t[0] + transient, color="0.3", lw=0.8, ls=":")
    ax_speed.set_xlim(t[0], t[-1])
    fig.suptitle((title or "Drillstring time history") + "\n" + indices_title(indices, transient),
                 fontsize="medium")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    return path
