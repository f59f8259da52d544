"""``drillsim hil``: the Drillstring FMU paced to the wall clock against an external
controller over UDP (hardware-in-the-loop style).

The simulator holds the plant: the Drillstring FMU, the scenario's drive
(motor torque and rate limits) and mud model.  The controller is another
process that receives the surface measurements every step and answers with a
torque command.  The FMU advances one fixed step h = 1/rate per tick of the
wall clock; ticks are absolute (t_wall_0 + k h), so lateness never accumulates.

Protocol (UDP datagrams, little-endian, one exchange per step)
---------------------------------------------------------------
``HELLO``  simulator -> controller: b"DSHL" + UTF-8 JSON
           {"version": 1, "step": h, "controller": {"type": ..., gains...},
            "initial_torque": N.m, "initial": {"speed_setpoint", "surface_speed",
            "surface_torque"}}.  Resent every 0.2 s until answered.
``READY``  controller -> simulator: b"DSOK" + UTF-8 JSON {"name": ...}
``MEASUREMENT`` simulator -> controller, at tick k:
           struct "<4sIdddd": b"DSMS", k, t [s], speed_setpoint [rad/s],
           surface_speed [rad/s], surface_torque [N.m]
``COMMAND`` controller -> simulator: struct "<4sId": b"DSCM", k, torque_command [N.m]
           (the table torque the controller asks of the drive)
``BYE``    simulator -> controller: b"DSBY"; the controller answers b"DSBY".

Timing of tick k: send MEASUREMENT k; step the drive with the command of
step k-1 (held from an earlier step if it did not come), step the FMU and the
mud over [t_k, t_k + h]; wait for COMMAND k until the next tick.  So the
controller has one step to answer, and the exchange is the Jacobi coupling of
the harness master: without misses a HIL run is the offline run
(:func:`drillsim.scenario.run_scenario`) number for number.

A step misses its deadline when COMMAND k has not arrived by tick k+1 or the
simulator's own work for the step ends after tick k+1.  Reported: misses,
tick lateness (start of each step after its scheduled tick: p50, p99, max),
round-trip latency (MEASUREMENT sent to COMMAND received) and the simulator's
work per step.
"""

import gc
import json
import os
import socket
import struct
import sys
import time
from pathlib import Path
from urllib.parse import urlparse

import numpy as np

from .controllers import controller_config, controller_from_config

__all__ = [
    "HELLO",
    "READY",
    "MEASUREMENT",
    "COMMAND",
    "BYE",
    "controller_config",
    "controller_from_config",
    "serve_controller",
    "run_hil",
    "format_report",
    "add_cli",
]

HELLO, READY, BYE = b"DSHL", b"DSOK", b"DSBY"
MEASUREMENT = struct.Struct("<4sIdddd")
COMMAND = struct.Struct("<4sId")
PROTOCOL_VERSION = 1

# sleep until this long before a tick, then spin: time.sleep overshoots by ~0.1 ms
_SPIN = 2e-4
# Linux: the kernel stamps each datagram's arrival (SO_TIMESTAMPNS, not exported by
# Python's socket module), so the round trip excludes the simulator's own work
_SO_TIMESTAMPNS = 35
_TIMESPEC = struct.Struct("@qq")


# ---- the controller side --------------------------------------------------------------


def serve_controller(port=0, host="127.0.0.1", once=True, announce=print, make=None):
    """Serve HIL sessions: the example controller process (examples/udp_controller.py).

    Binds UDP ``host:port`` (port 0: the system picks one), announces
    ``listening on udp://HOST:PORT``, then answers HELLO with READY and every
    MEASUREMENT with the COMMAND of the controller HELLO described (built by
    ``make(config)``, default :func:`controller_from_config`).  Returns after
    the first session's BYE if ``once``.
    """
    make = make or controller_from_config
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((host, port))
    announce(f"listening on udp://{host}:{sock.getsockname()[1]}", flush=True)
    controller, step, peer = None, None, None
    buffer = bytearray(2048)
    gc.disable()
    try:
        while True:
            n, addr = sock.recvfrom_into(buffer)
            data = bytes(buffer[:n])
            magic = data[:4]
            if magic == b"DSMS" and controller is not None and n == MEASUREMENT.size:
                _, k, t, setpoint, speed, torque = MEASUREMENT.unpack(data)
                out = controller.step(
                    t, step, {"speed_setpoint": setpoint, "surface_speed": speed, "surface_torque": torque}
                )
                sock.sendto(COMMAND.pack(b"DSCM", k, out["torque_command"]), addr)
            elif magic == HELLO:
                hello = json.loads(data[4:].decode())
                if hello.get("version") != PROTOCOL_VERSION:
                    continue
                if addr != peer or controller is None:
                    controller = make(hello["controller"])
                    controller.reset(0.0, hello["initial"], hello["initial_torque"])
                    step, peer = hello["step"], addr
                sock.sendto(READY + json.dumps({"name": type(controller).__name__}).encode(), addr)
            elif magic == BYE:
                sock.sendto(BYE, addr)
                controller, peer = None, None
                if once:
                    return
    finally:
        gc.enable()
        sock.close()


# ---- the simulator side ---------------------------------------------------------------


def _parse_url(url):
    u = urlparse(url)
    if u.scheme != "udp" or not u.hostname or not u.port:
        raise ValueError(f"controller {url!r}: expected udp://HOST:PORT")
    return u.hostname, u.port


def _sleep_until(deadline, clock=time.perf_counter):
    remaining = deadline - clock()
    if remaining > _SPIN:
        time.sleep(remaining - _SPIN)
    while clock() < deadline:
        pass


def _stats_us(x):
    x = np.asarray(x, dtype=float) * 1e6
    if x.size == 0:
        return {"p50": float("nan"), "p99": float("nan"), "max": float("nan")}
    return {"p50": float(np.percentile(x, 50)), "p99": float(np.percentile(x, 99)), "max": float(np.max(x))}


# the hypervisor's CPU steal is read once per window of this many steps: misses in a
# window without steal are the harness's and the FMU's own
STEAL_WINDOW = 100


def _steal_seconds():
    """CPU time the hypervisor took from this machine's CPUs so far [s] (Linux
    /proc/stat 'steal', summed over CPUs), or None where unknown."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def _window_steal(marks, n):
    """Per step, the CPU steal [s] over both CPUs in its window of STEAL_WINDOW steps (NaN
    where unknown); marks: the counter at each window's start and at the run's end."""
    steal = np.full(n, np.nan)
    for w in range(len(marks) - 1):
        if marks[w] is not None and marks[w + 1] is not None:
            steal[w * STEAL_WINDOW : (w + 1) * STEAL_WINDOW] = marks[w + 1] - marks[w]
    return steal


def _set_realtime(cpu=None, realtime=False):
    notes = []
    if cpu is not None:
        try:
            os.sched_setaffinity(0, {cpu})
            notes.append(f"pinned to CPU {cpu}")
        except OSError as exc:
            notes.append(f"could not pin to CPU {cpu}: {exc.strerror}")
    if realtime:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(50))
            notes.append("SCHED_FIFO priority 50")
        except (OSError, AttributeError) as exc:
            notes.append(f"no SCHED_FIFO ({getattr(exc, 'strerror', exc)})")
    return notes


def run_hil(
    scenario, controller_url, rate=1000.0, duration=10.0, fmu=None, cpu=None, realtime=False, handshake_timeout=5.0
):
    """Run a scenario in real time against a UDP controller.

    Parameters
    ----------
    scenario : :class:`drillsim.scenario.Scenario`
        String, drive, mud, schedule; its controller section gives the
        controller description sent in HELLO (the external process may ignore
        it).  Its step is replaced by 1/rate.
    controller_url : str
        ``udp://HOST:PORT``
    rate : float, Hz
    duration : float, s (a whole number of steps)

    Returns
    -------
    dict
        'result' (structured array like the master's, at the scenario's
        output interval rounded to whole steps), 'timing' (per-step arrays:
        lateness, rtt (NaN when missed), work [s], missed (bool)) and the
        summary figures (see :func:`format_report`).
    """
    from .instance import FmuInstance
    from .master import Recorder, prepare

    if scenario.controller_type == "prescribed_speed":
        raise ValueError("hil needs a controller in front of a drive; prescribed_speed has none")
    h = 1.0 / rate
    n = int(round(duration * rate))
    if n < 1 or abs(n * h - duration) > 1e-9 * duration:
        raise ValueError(f"duration {duration} s must be a whole number of steps of {h} s")
    built = scenario.build(fmu)
    topdrive, mud = built["topdrive"], built["mud"]
    drive = topdrive.drive
    k_out = max(1, int(round(scenario.output_interval * rate)))
    plan = prepare(built["start_values"], n * h, h, topdrive, built["schedule"], k_out * h, fmu)
    times, speed_sp, wob_sp, flow = (plan["times"], plan["speed_setpoint"], plan["wob_setpoint"], plan["flow_rate"])
    hook_sp = plan["hook_speed"]
    notes = _set_realtime(cpu, realtime)

    host, port = _parse_url(controller_url)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.connect((host, port))
    stamped = False
    if sys.platform.startswith("linux"):
        try:
            sock.setsockopt(socket.SOL_SOCKET, _SO_TIMESTAMPNS, 1)
            stamped = True
        except OSError:
            pass
    notes.append(
        "round trip from kernel arrival stamps" if stamped else "round trip up to when the simulator reads the reply"
    )
    slave = FmuInstance.open(plan["start_values"], fmu=fmu)
    try:
        feedback = slave.real_port(["surface_speed", "surface_torque", "bit_speed"])
        drive_port = slave.real_port(["drive_torque", "wob_setpoint", "mud_torque", "hook_speed"])
        rec = Recorder(slave, plan["rows"], times)
        y = slave.read(feedback)
        ws, ts, wb = y[0], y[1], y[2]
        initial = {"speed_setpoint": float(speed_sp[0]), "surface_speed": ws, "surface_torque": ts}
        torque0 = topdrive.initial_torque(initial)
        d = drive.reset(times[0], {}, torque0)
        mu = mud.reset(times[0], {"bit_speed": wb, "flow_rate": flow[0]})
        hello = (
            HELLO
            + json.dumps(
                {
                    "version": PROTOCOL_VERSION,
                    "step": h,
                    "controller": controller_config(topdrive.controller),
                    "initial_torque": torque0,
                    "initial": initial,
                }
            ).encode()
        )
        peer = _handshake(sock, hello, handshake_timeout)

        lateness = np.zeros(n)
        rtt = np.full(n, np.nan)
        pickup = np.full(n, np.nan)
        work = np.zeros(n)
        missed = np.zeros(n, dtype=bool)
        steal_marks = []  # the steal counter at the start of each window, then at the end
        late_replies = 0
        buffer = bytearray(64)
        values = drive_port[1]
        command = torque0  # the drive's command; held when an answer is missed
        applied = np.zeros(n)  # command the drive received after step k
        clock = time.perf_counter
        gc_was_enabled = gc.isenabled()
        gc.disable()
        t0_wall = clock() + 0.05  # first tick shortly after the handshake
        try:
            _sleep_until(t0_wall)
            for k in range(n + 1):
                t = times[k]
                tick = t0_wall + k * h
                if k % STEAL_WINDOW == 0 or k == n:
                    steal_marks.append(_steal_seconds())
                start = clock()
                if k < n:
                    lateness[k] = start - tick
                    sent = clock()
                    sent_ns = time.time_ns()
                    sock.send(MEASUREMENT.pack(b"DSMS", k, t, speed_sp[k], ws, ts))
                if k > 0:
                    d = drive.step(times[k - 1], h, {"torque_command": command})
                values[0] = d["drive_torque"]
                values[1] = wob_sp[k]
                values[2] = mu["mud_torque"]
                values[3] = hook_sp[k]
                slave.write(drive_port)
                if rec.due(k):
                    rec.take(
                        {
                            "speed_setpoint": speed_sp[k],
                            "flow_rate": flow[k],
                            "torque_command": command,
                            "motor_torque": d["motor_torque"],
                            "speed_reference": 0.0,
                        }
                    )
                if k == n:
                    break
                mu = mud.step(t, h, {"bit_speed": wb, "flow_rate": flow[k]})
                slave.do_step(t, times[k + 1] - t)
                y = slave.read(feedback)
                ws, ts, wb = y[0], y[1], y[2]
                work[k] = clock() - start
                # the controller's answer for this step, before the next tick
                deadline = tick + h
                pending = None
                while pending is None:
                    remaining = deadline - clock()
                    if remaining <= 0:
                        break
                    sock.settimeout(remaining)
                    try:
                        got, anc, _, _ = sock.recvmsg_into([buffer], 64)
                    except (socket.timeout, BlockingIOError):
                        break
                    except ConnectionRefusedError:
                        raise RuntimeError(
                            f"controller at {controller_url} is not running (connection refused)"
                        ) from None
                    if got == COMMAND.size and buffer[:4] == b"DSCM":
                        _, kr, cmd = COMMAND.unpack_from(buffer)
                        if kr == k:
                            pending = cmd
                            rtt[k] = pickup[k] = clock() - sent
                            for level, kind, data in anc:
                                if level == socket.SOL_SOCKET and kind == _SO_TIMESTAMPNS:
                                    sec, nsec = _TIMESPEC.unpack_from(data)
                                    rtt[k] = (sec * 1_000_000_000 + nsec - sent_ns) * 1e-9
                        else:
                            late_replies += 1
                if pending is not None:
                    command = pending
                applied[k] = command
                if pending is None or clock() > deadline:
                    missed[k] = True
                _sleep_until(deadline)
        finally:
            if gc_was_enabled:
                gc.enable()
        _goodbye(sock)
        result = rec.result()
    finally:
        sock.close()
        slave.close()

    received = ~np.isnan(rtt)
    steal = _window_steal(steal_marks, n)
    report = {
        "result": result,
        "built": built,
        "timing": {
            "lateness": lateness,
            "rtt": rtt,
            "pickup": pickup,
            "work": work,
            "missed": missed,
            "command": applied,
            "steal": steal,
        },
        "steps": n,
        "rate": rate,
        "step": h,
        "duration": n * h,
        "peer": peer,
        "misses": int(missed.sum()),
        "miss_fraction": float(missed.mean()),
        "replies_missing": int((~received).sum()),
        "late_replies": late_replies,
        "overruns": int((work > h).sum()),
        "lateness_us": _stats_us(lateness),
        "rtt_us": _stats_us(rtt[received]),
        "work_us": _stats_us(work),
        "pickup_us": _stats_us(pickup[received]),
        "notes": notes,
        "steal_s": None if steal_marks[0] is None or steal_marks[-1] is None else steal_marks[-1] - steal_marks[0],
        "steal_free_steps": int((steal == 0).sum()),
        "steal_free_misses": int(missed[steal == 0].sum()),
    }
    first = np.flatnonzero(missed)
    report["first_miss_step"] = int(first[0]) if first.size else None
    return report


def _handshake(sock, hello, timeout):
    buffer = bytearray(2048)
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        sock.send(hello)
        sock.settimeout(0.2)
        try:
            n = sock.recv_into(buffer)
        except socket.timeout:
            continue
        except ConnectionRefusedError:
            time.sleep(0.2)
            continue
        if bytes(buffer[:4]) == READY:
            return json.loads(bytes(buffer[4:n]).decode() or "{}")
    raise RuntimeError(f"the controller did not answer HELLO within {timeout} s")


def _goodbye(sock):
    # drain stale commands, then say goodbye (best effort)
    sock.settimeout(0.0)
    for _ in range(3):
        try:
            sock.send(BYE)
            sock.settimeout(0.2)
            while True:
                data = sock.recv(64)
                if data[:4] == BYE:
                    return
        except (socket.timeout, BlockingIOError, ConnectionRefusedError):
            continue


def format_report(r):
    """Text of a HIL report."""
    lat, rtt, work, pick = r["lateness_us"], r["rtt_us"], r["work_us"], r["pickup_us"]
    lines = [
        f"HIL run: {r['steps']} steps of {r['step'] * 1e3:g} ms ({r['rate']:g} Hz, "
        f"{r['duration']:g} s) against {r['peer'].get('name', 'the controller')}",
        f"  deadline misses       {r['misses']} ({100 * r['miss_fraction']:.3f} %)"
        f"  [commands missing {r['replies_missing']}, late replies {r['late_replies']}, "
        f"overruns {r['overruns']}]",
        f"  tick lateness [us]    p50 {lat['p50']:.1f}  p99 {lat['p99']:.1f}  max {lat['max']:.1f}",
        f"  round trip [us]       p50 {rtt['p50']:.1f}  p99 {rtt['p99']:.1f}  max {rtt['max']:.1f}",
        f"  simulator work [us]   p50 {work['p50']:.1f}  p99 {work['p99']:.1f}  max {work['max']:.1f}",
        f"  command picked up [us] p50 {pick['p50']:.1f}  p99 {pick['p99']:.1f}  max {pick['max']:.1f}"
        "  (after the simulator's work)",
    ]
    if r.get("steal_s") is not None:
        lines.append(
            f"  CPU steal             {1e3 * r['steal_s']:.0f} ms over both CPUs during the run "
            "(time the hypervisor ran something else)"
        )
        lines.append(
            f"  without steal         {r['steal_free_misses']} misses in {r['steal_free_steps']} steps "
            f"(the {STEAL_WINDOW}-step windows in which the hypervisor took no CPU time)"
        )
    if r["notes"]:
        lines.append("  scheduling: " + "; ".join(r["notes"]))
    return "\n".join(lines)


def write_outputs(report, out_dir, fmu=None):
    """Write result.csv and timing.csv of a HIL report into out_dir; return the paths."""
    from .master import result_units
    from .results import write_csv

    out = Path(out_dir)
    files = [write_csv(report["result"], out / "result.csv", units=result_units(fmu))]
    tm = report["timing"]
    n = report["steps"]
    timing = np.empty(
        n,
        dtype=[
            ("step", np.int64),
            ("time", float),
            ("lateness", float),
            ("round_trip", float),
            ("work", float),
            ("missed", bool),
            ("command", float),
            ("steal", float),
        ],
    )
    timing["step"] = np.arange(n)
    timing["time"] = np.arange(n) * report["step"]
    timing["lateness"], timing["round_trip"] = tm["lateness"], tm["rtt"]
    timing["work"], timing["missed"], timing["command"] = tm["work"], tm["missed"], tm["command"]
    timing["steal"] = tm["steal"]
    files.append(
        write_csv(
            timing,
            out / "timing.csv",
            units={"time": "s", "lateness": "s", "round_trip": "s", "work": "s", "command": "N.m", "steal": "s"},
        )
    )
    return files


# ---- CLI ------------------------------------------------------------------------------

HELP = "run the FMU in real time against an external controller over UDP"

DESCRIPTION = """\
Run the string, drive and mud of SCENARIO.toml in real time: the Drillstring
FMU advances one fixed step of 1/RATE seconds per tick of the wall clock and,
every step, sends the surface measurements to an external controller process
over UDP and applies the torque command it answers (through the scenario's
drive: torque and rate limits).  The example controller process ships as
python-harness/examples/udp_controller.py; it runs whatever controller the
scenario describes (sent in the handshake) with drillsim's controller classes.

Protocol (little-endian UDP datagrams; see drillsim/hil.py):
  HELLO       "DSHL" + JSON (step, controller type and gains, initial state)
  READY       "DSOK" + JSON
  MEASUREMENT "<4sIdddd": "DSMS", step k, t [s], speed_setpoint [rad/s],
              surface_speed [rad/s], surface_torque [N.m]
  COMMAND     "<4sId": "DSCM", step k, torque_command [N.m] (table torque)
  BYE         "DSBY"
The controller has one step to answer; its command is applied in the next
step (the harness master's coupling, so a run without misses equals
'drillsim run' number for number).  A missing command is a deadline miss and
the previous command is held.

Reports deadline misses (no command by the next tick, or a step whose own
work overran it), tick lateness (p50, p99, max), the controller's round-trip
latency and the simulator's work per step; with --out also writes
DIR/result.csv (as 'drillsim run') and DIR/timing.csv (per step: tick
lateness, round trip, work [s], missed, the torque command the drive
received at the end of the step [N.m], and the hypervisor's CPU steal in the
step's window of 100 steps [s])."""

EPILOG = """\
example (two shells, or one with &):
  python python-harness/examples/udp_controller.py --port 47000 &
  drillsim hil python-harness/examples/soft_torque.toml --rate 1000 \\
      --controller udp://127.0.0.1:47000 --duration 10 --out out/hil

On a shared machine, give both processes real-time priority (--realtime here
and in udp_controller.py; SCHED_FIFO needs the privilege): at normal priority
other processes' load shows up as deadline misses.

exit status: 0, 1 when the run fails (no controller, bad URL), 3 when more
than --max-miss of the steps missed their deadline."""


def _cmd(args):
    from .fmu import default_fmu_path
    from .scenario import load_scenario

    scenario = load_scenario(args.scenario)
    fmu = args.fmu or default_fmu_path()
    report = run_hil(
        scenario,
        args.controller,
        rate=args.rate,
        duration=args.duration,
        fmu=fmu,
        cpu=args.cpu,
        realtime=args.realtime,
        handshake_timeout=args.connect_timeout,
    )
    print(f"scenario {scenario.source}: {scenario.title}")
    print(format_report(report))
    if args.out:
        for f in write_outputs(report, args.out, fmu):
            print(f"wrote {f}")
    if report["miss_fraction"] > args.max_miss:
        print(
            f"drillsim hil: {100 * report['miss_fraction']:.3f} % of the steps missed their "
            f"deadline (allowed {100 * args.max_miss:g} %)",
            file=sys.stderr,
        )
        return 3
    return 0


def add_cli(sub):
    """Register ``drillsim hil`` on an argparse subparsers object."""
    import argparse

    p = sub.add_parser(
        "hil", help=HELP, description=DESCRIPTION, epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("scenario", metavar="SCENARIO.toml", help="scenario file (see 'drillsim run -h')")
    p.add_argument("--controller", metavar="URL", required=True, help="the controller process, udp://HOST:PORT")
    p.add_argument(
        "--rate", metavar="HZ", type=float, default=1000.0, help="steps per second of wall clock (default: %(default)g)"
    )
    p.add_argument(
        "--duration",
        metavar="S",
        type=float,
        default=10.0,
        help="simulated = wall-clock time [s] (default: %(default)g)",
    )
    p.add_argument("--out", metavar="DIR", default=None, help="write DIR/result.csv and DIR/timing.csv")
    p.add_argument(
        "--max-miss",
        metavar="FRACTION",
        type=float,
        default=0.01,
        help="exit 3 if a larger fraction of steps miss (default: %(default)g)",
    )
    p.add_argument(
        "--connect-timeout",
        metavar="S",
        type=float,
        default=5.0,
        help="give up if the controller does not answer HELLO within S seconds (default: %(default)g)",
    )
    p.add_argument("--cpu", metavar="N", type=int, default=None, help="pin the simulator to CPU N")
    p.add_argument("--realtime", action="store_true", help="ask for SCHED_FIFO scheduling (needs the privilege)")
    p.add_argument(
        "--fmu",
        metavar="FILE",
        default=None,
        help="Drillstring FMU (default: $DRILLSIM_FMU or <repo>/dist/Drillstring.fmu)",
    )
    p.set_defaults(func=_cmd)
    return p
