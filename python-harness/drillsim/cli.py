"""The ``drillsim`` command: a thin layer over the drillsim functions.

Exit codes: 0 success, 1 simulation failure (message on stderr), 2 usage error.
"""

import argparse
import sys

__all__ = ["main", "build_parser"]

EXIT_OK, EXIT_FAILURE, EXIT_USAGE = 0, 1, 2

_DESCRIPTION = """\
Simulate the Drillstring stick-slip FMU (FMI 2.0 Co-Simulation) through FMPy
and report stick-slip indices, CSV time histories and plots.

All quantities are SI in the FMU and in the CSV files (rad/s, N, N.m, m, s);
plots show speeds in rpm and torques in kN.m."""

_EPILOG = """\
the FMU:
  By default drillsim runs dist/Drillstring.fmu of its repository (built by
  'make fmu'). The environment variable DRILLSIM_FMU, or --fmu, names another.

stick-slip indices (after the transient; time-weighted):
  stuck fraction   fraction of the time the bit is stuck (the FMU's 'stuck' flag)
  peak ratio       max bit speed / mean surface speed Omega0
  period           mean time between successive stick onsets [s]
  severity         (max - min bit speed) / (2 mean bit speed)
  UTR              (Omega0 - min bit speed) / Omega0

exit status:
  0  success
  1  the simulation failed (the FMU's message is printed on stderr)
  2  usage error (unknown command or option)

examples:
  drillsim demo --out out/demo
  DRILLSIM_FMU=/path/to/Drillstring.fmu drillsim demo
"""

_DEMO_HELP = """\
Reference string B (the FMU's default parameters: 2000 m of 5 in pipe, 528 kg.m2
lumped BHA, Karnopp-Stribeck friction, WOB 97,347 N) in speed mode at 60 RPM,
starting from rest; 120 s at 1 ms communication steps. Writes DIR/demo.csv (one
header line 'name [unit]', SI units) and DIR/demo.png (speeds in rpm with the
stick phases shaded, torques in kN.m) and prints the stick-slip indices after a
20 s transient."""


def build_parser():
    """The argparse parser of the ``drillsim`` command."""
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="drillsim", description=_DESCRIPTION, epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"drillsim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    demo = sub.add_parser(
        "demo", help="the foundation demo: reference string B at 60 RPM from rest",
        description=_DEMO_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    demo.add_argument("--out", metavar="DIR", default="out/demo",
                      help="output directory, created if missing (default: %(default)s)")
    demo.add_argument("--fmu", metavar="FILE", default=None,
                      help="FMU to run (default: $DRILLSIM_FMU or <repo>/dist/Drillstring.fmu)")
    demo.set_defaults(func=_cmd_demo)
    from .sweep_cli import add_sweep_commands  # sweep, critical-speed, bifurcation
    add_sweep_commands(sub)
    return parser


def _cmd_demo(args):
    from .demo import run_demo
    run_demo(args.out, fmu=args.fmu)
    return EXIT_OK


def main(argv=None):
    """Run the command line ``argv`` (default ``sys.argv[1:]``); return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)  # exits with status 2 on a usage error
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print("drillsim: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a failed simulation, a missing FMU, an unwritable file
        print(f"drillsim {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_FAILURE


if __name__ == "__main__":
    sys.exit(main())
