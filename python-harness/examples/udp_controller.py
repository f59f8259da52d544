#!/usr/bin/env python3
"""Example external controller for ``drillsim hil``: a UDP server, one exchange per step.

    python python-harness/examples/udp_controller.py --port 47000
    drillsim hil python-harness/examples/soft_torque.toml --controller udp://127.0.0.1:47000

The simulator opens a session with HELLO (JSON: step, controller type and
gains, initial torque and measurements); this process builds that controller
with drillsim's classes (drillsim.components: PIController for stiff_pi and
soft_torque, ZTorque, ConstantTorque) and answers READY.  Then, every step:

    receive  MEASUREMENT "<4sIdddd": b"DSMS", k, t [s], speed_setpoint [rad/s],
             surface_speed [rad/s], surface_torque [N.m]
    send     COMMAND     "<4sId":    b"DSCM", k, torque_command [N.m]

A session ends with BYE.  To try your own control law, pass a factory
to serve_controller (``make=``) returning an object with
``reset(t0, inputs, initial_torque)`` and ``step(t, dt, inputs) -> {"torque_command": ...}``.
"""

import argparse
import os
import sys
from pathlib import Path

# run from a checkout without installing drillsim
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from drillsim.hil import serve_controller  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default: %(default)s)")
    p.add_argument(
        "--port", type=int, default=47000, help="UDP port (default: %(default)s; 0 = any free port, printed)"
    )
    p.add_argument("--once", action="store_true", help="exit after the first session")
    p.add_argument("--cpu", type=int, default=None, help="pin this process to CPU N")
    p.add_argument(
        "--realtime",
        action="store_true",
        help="ask for SCHED_FIFO scheduling (needs the privilege; else a note on stderr)",
    )
    args = p.parse_args(argv)
    if args.cpu is not None:
        os.sched_setaffinity(0, {args.cpu})
    if args.realtime:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(50))
        except (OSError, AttributeError) as exc:
            print(f"udp_controller: no SCHED_FIFO ({exc}); running at normal priority", file=sys.stderr)
    try:
        serve_controller(args.port, args.host, once=args.once)
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
