"""The ``drillsim sweep``, ``drillsim critical-speed`` and ``drillsim bifurcation`` commands.

:func:`add_sweep_commands` adds them to the ``drillsim`` parser (one call in
:mod:`drillsim.cli`); each is a thin layer over :func:`drillsim.sweeps.sweep.run_sweep`,
:func:`drillsim.sweeps.critical_speed.run_critical_speed` and
:func:`drillsim.sweeps.bifurcation.run_bifurcation`.
"""

import argparse
import sys
from pathlib import Path

__all__ = ["add_sweep_commands"]

EXIT_OK, EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

_SWEEP_FILE = """\
the sweep file (TOML):
  [sweep]             title = "...", combine = "product" (default) or "zip"
  [base]              stop_time, step_size, transient (s; all required)
  [base.start_values] FMU start values, e.g. initial_state = "rest",
                      drive_speed = { value = 60, unit = "rpm" }; the rest
                      are the FMU's defaults (reference string B)
  [axes]              one entry per swept parameter or input, e.g.
                        stribeck_decay = [0.2, 1.1, 2.0]
                        wob_setpoint = { values = [10, 80, 150], unit = "kN" }
                        drive_speed = { start = 20, stop = 300, num = 15, unit = "rpm" }
                      ('step' instead of 'num'; scale = "log" with 'num');
                      units: the variable's or a display unit of the FMU
                      (rpm, kN, kN.m, m/h, deg); enumerations by item name
  See examples/sweeps/*.toml.

where the points run:
  default             a local Dask cluster, one worker process per CPU
  --workers N         N local worker processes; --workers 0: this process,
                      one point after the other (no Dask)
  --scheduler ADDR    an existing Dask cluster (dask scheduler / dask worker
                      from the same venv, drillsim importable on the
                      workers); the FMU is sent to the workers, no shared
                      file system is needed. Start workers with --nthreads 1.

resuming:
  Rows are appended to the CSV as points finish. Running the same command
  again skips the points already in it ('ok' and 'failed'; with
  --retry-failed only 'ok'); rows with status 'error' (a worker died) are
  run again. The base scenario, the study's settings and the FMU must be
  unchanged (checked against DIR/<csv name>.json); axes may be extended.
  Once all points are done the CSV is rewritten in the points' order.

exit status:
  0    every point finished (some may have status 'failed': see the CSV)
  1    points left with status 'error', no FMU, or the cluster failed
  2    usage error: bad options, bad sweep file, DIR holds another study
  130  interrupted (finished points are kept; re-run to resume)
"""

_SWEEP_HELP = """\
Simulate every point of a sweep file and write DIR/sweep.csv: one row per
point with its axis values (in the sweep file's units), the stick-slip
indices after the transient and the run status.

columns of sweep.csv:
  stuck_fraction [1]      time-weighted fraction of the window with the bit stuck
  severity [1]            (max - min bit speed) / (2 mean bit speed)
  utr [1]                 (Omega0 - min bit speed) / Omega0
  period [s]              mean time between stick onsets (spectral if fewer
                          than two; nan without oscillation)
  peak_bit_speed [rad/s]  max bit speed; peak_ratio [1] = max / Omega0
  min_bit_speed, mean_bit_speed [rad/s]
  bounce_fraction [1]     time-weighted fraction with bit_bounce true
                          (0 for the torsional DLPM)
  stick_onsets            stick onsets counted for the period
  status, message         ok | failed (the FMU's message) | error (retried)
"""

_CRITICAL_HELP = """\
For every combination of the sweep file's axes, find the critical value of
a parameter (default: the table speed drive_speed) above which stick-slip
vanishes, by bisection; every run starts from the base scenario's stated
initial_state. The sweep file needs a [critical_speed] table:

  [critical_speed]
  parameter = "drive_speed"   # default
  unit = "rpm"                # unit of low, high, tolerance and the result
  low = 5.0                   # must stick here ...
  high = 400.0                # ... and not here
  tolerance = 2.0             # final bracket width (error <= tolerance / 2)
  stuck_threshold = 0.0       # 'sticks' = stuck fraction after transient > this
  scan = 0                    # >= 2: simulate this many speeds first, then bisect
                              # above the highest that sticks (sticking windows;
                              # column scan_switches counts the switches)
  [critical_speed.plots]      # optional: surfaces to draw
  surfaces = [["stribeck_decay", "wob_setpoint"], ["stribeck_decay", "mu_static - mu_coulomb"]]

writes:
  DIR/critical_speed.csv              one row per combination: critical_speed,
                                      highest_sticking, lowest_smooth, runs, status
                                      (ok | below_range | above_range | failed)
  DIR/critical_speed_interaction.png  interaction plot (DLPM paper Fig. 8 style)
  DIR/critical_speed_surface_*.png    surfaces (DLPM paper Figs. 9-12 style),
                                      averaged over the other factors
"""

_BIFURCATION_HELP = """\
Simulate every point of the sweep file and plot the peaks of a response
after the transient against one axis (the 3-DOF paper's bifurcation
diagrams): one dot per parameter value on a steady branch, a column of dots
where the motion oscillates. Other axes give one colour per combination.
Optional table:

  [bifurcation]
  parameter = "drive_speed"   # horizontal axis (default: the first axis)
  variable = "bit_speed"      # or --variable (e.g. wob for axial models)
  unit = "rpm"                # plot unit (default: the variable's display unit)
  max_peaks = 300             # keep the last this many peaks per point
  prominence = 1e-3           # minimum prominence, fraction of max |variable|

writes DIR/bifurcation.csv (peaks in SI units, space separated) and
DIR/bifurcation.png (with --variable NAME: bifurcation_NAME.csv/.png).
"""


def _common(p):
    p.add_argument("sweep_file", metavar="SWEEP.toml", help="the sweep file")
    p.add_argument(
        "--out",
        metavar="DIR",
        default=None,
        help="result directory, created if missing (default: out/<sweep file name>)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        metavar="N",
        type=int,
        default=None,
        help="local Dask worker processes (default: one per CPU; 0: no Dask, run the points in this process)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDR",
        default=None,
        help="address of a running Dask scheduler, e.g. tcp://10.0.0.5:8786",
    )
    p.add_argument(
        "--fmu", metavar="FILE", default=None, help="FMU to run (default: $DRILLSIM_FMU or <repo>/dist/Drillstring.fmu)"
    )
    p.add_argument("--restart", action="store_true", help="discard earlier results in DIR instead of resuming")
    p.add_argument("--retry-failed", action="store_true", help="run points with status 'failed' again")
    p.add_argument(
        "--max-points", metavar="N", type=int, default=None, help="stop after N new points (run a sweep in chunks)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_sweep_commands(sub):
    """Add sweep, critical-speed and bifurcation to the subparsers ``sub`` of ``drillsim``."""
    fmt = argparse.RawDescriptionHelpFormatter
    p = sub.add_parser(
        "sweep",
        help="stick-slip indices over a grid of parameters (Dask)",
        description=_SWEEP_HELP,
        epilog=_SWEEP_FILE,
        formatter_class=fmt,
    )
    _common(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser(
        "critical-speed",
        help="critical table speed by bisection for every combination (Dask)",
        description=_CRITICAL_HELP,
        epilog=_SWEEP_FILE,
        formatter_class=fmt,
    )
    _common(p)
    p.add_argument("--no-plots", action="store_true", help="write the CSV only")
    p.set_defaults(func=_cmd_critical)

    p = sub.add_parser(
        "bifurcation",
        help="bifurcation diagram: peaks after the transient against a swept parameter (Dask)",
        description=_BIFURCATION_HELP,
        epilog=_SWEEP_FILE,
        formatter_class=fmt,
    )
    _common(p)
    p.add_argument(
        "--variable",
        metavar="NAME",
        default=None,
        help="output whose peaks are plotted (default: [bifurcation] variable or bit_speed)",
    )
    p.add_argument("--no-plot", action="store_true", help="write the CSV only")
    p.set_defaults(func=_cmd_bifurcation)
    return sub


def _prepare(args):
    from ..fmu import default_fmu_path
    from .executor import ExecutorSpec
    from .spec import load_sweep
    from .worker import FmuPackage

    if args.workers is not None and args.workers < 0:
        raise _Usage(f"--workers {args.workers}: give 0 or more")
    if args.max_points is not None and args.max_points < 0:
        raise _Usage(f"--max-points {args.max_points}: give 0 or more")
    fmu = Path(args.fmu) if args.fmu else default_fmu_path()
    package = FmuPackage.from_path(fmu)
    if not Path(args.sweep_file).is_file():
        raise _Usage(f"no sweep file {args.sweep_file}")
    spec = load_sweep(args.sweep_file, fmu)
    out = Path(args.out) if args.out else Path("out") / Path(args.sweep_file).stem
    executor = ExecutorSpec(workers=args.workers, scheduler=args.scheduler)
    common = dict(
        package=package,
        executor=executor,
        progress=not args.no_progress,
        restart=args.restart,
        retry_failed=args.retry_failed,
        max_points=args.max_points,
    )
    return spec, out, common


class _Usage(Exception):
    pass


def _report(name, summary, extra=()):
    s = summary
    rate = "" if s["new"] == 0 else f" ({s['points_per_minute']:.0f} points/min)"
    print(f"{name}: {s['points']} points, {s['new']} run now in {s['seconds']:.1f} s{rate} on {s['where']}")
    parts = [f"{s['ok']} ok", f"{s['failed']} failed"]
    if s.get("other"):
        parts.append(f"{s['other']} out of range")
    if s["error"]:
        parts.append(f"{s['error']} error (re-run to retry)")
    left = s["points"] - s["done"]
    if left:
        parts.append(f"{left} not done")
    print("  " + ", ".join(parts))
    print(f"  wrote {s['csv']}")
    for p in extra:
        print(f"  wrote {p}")
    return EXIT_FAILURE if s["error"] else EXIT_OK


def _run(args, name, body):
    from .spec import SweepError

    try:
        return body()
    except (SweepError, _Usage) as exc:
        print(f"drillsim {name}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(
            f"drillsim {name}: interrupted; the finished points are in the CSV, run the same command again to resume",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED


def _cmd_sweep(args):
    def body():
        from .sweep import run_sweep

        spec, out, common = _prepare(args)
        return _report("sweep", run_sweep(spec, out, **common))

    return _run(args, "sweep", body)


def _cmd_critical(args):
    def body():
        from .critical_speed import format_table, run_critical_speed

        spec, out, common = _prepare(args)
        s = run_critical_speed(spec, out, plots=not args.no_plots, **common)
        if s["done"] == s["points"]:
            print(format_table(s["csv"], spec, s["settings"]))
        return _report("critical-speed", s, s["plots"])

    return _run(args, "critical-speed", body)


def _cmd_bifurcation(args):
    def body():
        from .bifurcation import run_bifurcation

        spec, out, common = _prepare(args)
        s = run_bifurcation(spec, out, variable=args.variable, plot=not args.no_plot, **common)
        return _report("bifurcation", s, s["plots"])

    return _run(args, "bifurcation", body)
