#!/usr/bin/env python3
"""Speed of the axial-torsional configurations (issue 'Coupled axial-torsional
dynamics'): the lumped 3-DOF model and the axial-torsional DLPM, 100 s at 1 ms
communication steps in the C driver (bench/fmu_driver.c, built by run_bench.py's
build_driver), repeated interleaved, medians reported.

Targets: lumped 3-DOF >= 5000x real time, axial-torsional DLPM >= 1000x.

Where the time goes, per case: CVODE's statistics (steps and restarts per
simulated second, from the FMU's logSolver message) and the same run at 100 ms
communication steps, where the per-communication-point work (dense output at the
point, outputs, the FMI calls) all but vanishes: that factor bounds what any
saving outside the integration can reach (the DLPM still samples its waves and
the depth record every wave_sample_time, part of its model).

Writes _build/bench/axial_results.md and _build/bench/axial_results.json.
Exit codes: 0 measured (targets met or not), 1 a target missed and --strict,
2 missing inputs or a failed run.
"""

import argparse
import json
import math
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "_build" / "bench"
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "tests" / "support"))

from lumped_cases import DLPM_FORMATION, DLPM_RGD, THREE_DOF  # noqa: E402
from run_bench import BenchError, build_driver  # noqa: E402

RPM = math.pi / 30
TARGETS = {"lumped": 5000.0, "dlpm": 1000.0}


def axial_cases():
    """(name, target key, FMU start values) of the benchmarked configurations."""
    formation, ad = DLPM_FORMATION, DLPM_RGD
    return [
        ("lumped 3-DOF, formation contact, 5 rad/s (stick-slip)", "lumped", dict(THREE_DOF, drive_speed=5.0)),
        ("lumped 3-DOF, formation contact, 20 rad/s (bit bounce)", "lumped", dict(THREE_DOF, drive_speed=20.0)),
        (
            "lumped 3-DOF torsion only (imposed_wob), 5 rad/s",
            "lumped",
            dict(THREE_DOF, drive_speed=5.0, bit_rock_law="imposed_wob"),
        ),
        ("dlpm axial-torsional, formation contact, 60 RPM", "dlpm", dict(formation, drive_speed=60 * RPM)),
        (
            "dlpm axial-torsional, rgd (AD case), 180 RPM steady",
            "dlpm",
            dict(ad, drive_speed=180 * RPM, initial_state="steady"),
        ),
        ("dlpm axial-torsional, rgd (AD case), 30 RPM (stick-slip)", "dlpm", dict(ad, drive_speed=30 * RPM)),
        ("dlpm torsional only (string B defaults), for comparison", "dlpm", dict()),
    ]


def driver_args(var, enums, params):
    out = []
    for name, value in params.items():
        v = var[name]
        if v.type in ("Enumeration", "Integer"):
            if isinstance(value, str):
                value = enums[v.declaredType.name][value]
            out += ["--int", f"{v.valueReference}={int(value)}"]
        elif v.type == "Boolean":
            out += ["--bool", f"{v.valueReference}={int(bool(value))}"]
        else:
            out += ["--real", f"{v.valueReference}={float(value)!r}"]
    return out


STATISTICS = re.compile(
    r"CVODE statistics \(\w+, (\d+) states, \w+\): (\d+) steps, (\d+) right-hand-side evaluations, "
    r"(\d+) error test failures, .* (\d+) restarts"
)


def run_case(exe, so, fmu_dir, var, enums, params, stop, step, log=False):
    cmd = [
        str(exe),
        str(so),
        str(fmu_dir),
        "--stop",
        repr(stop),
        "--step",
        repr(step),
        "--output",
        str(var["bit_speed"].valueReference),
    ] + driver_args(var, enums, params)
    r = subprocess.run(cmd + (["--log"] if log else []), capture_output=True, text=True)
    if r.returncode != 0:
        raise BenchError(f"fmu_driver failed (exit {r.returncode}):\n" + " ".join(cmd) + "\n" + r.stderr[-2000:])
    result = json.loads(r.stdout.strip().splitlines()[-1])
    if log:
        m = STATISTICS.search(r.stdout + r.stderr)
        if not m:
            raise BenchError("no CVODE statistics in the log of:\n" + " ".join(cmd))
        states, steps, rhs, fails, restarts = (int(g) for g in m.groups())
        result.update(states=states, cvode_steps=steps, rhs_evals=rhs, error_test_failures=fails, restarts=restarts)
    return result


def driver_arguments(doc, stop):
    """The command line of a C-driver bench: FMU folder, simulated time, step, repeats."""
    p = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    p.add_argument("--fmu-dir", type=Path, default=ROOT / "_build" / "fmu", help="unzipped FMU (default: %(default)s)")
    p.add_argument("--stop", type=float, default=stop, help="simulated time [s]")
    p.add_argument("--step", type=float, default=0.001, help="communication step [s]")
    p.add_argument("--repeat", type=int, default=3, help="interleaved repeats of each case")
    p.add_argument("--strict", action="store_true", help="exit 1 if a target is missed")
    return p.parse_args()


def driver_setup(fmu_dir):
    """(binary, variables by name, enumeration values by type and item, the C driver)."""
    so = fmu_dir / "binaries" / "linux64" / "Drillstring.so"
    md_path = fmu_dir / "modelDescription.xml"
    if not so.is_file() or not md_path.is_file():
        raise BenchError(f"missing {so} or {md_path}: build the FMU first (make fmu)")
    from fmpy import read_model_description

    md = read_model_description(str(md_path), validate=False)
    var = {v.name: v for v in md.modelVariables}
    enums = {t.name: {i.name: int(i.value) for i in t.items} for t in md.typeDefinitions}
    return so, var, enums, build_driver()


def measure_interleaved(exe, so, args, var, enums, cases, steps=None):
    """One logged run per case (its CVODE statistics), then ``args.repeat`` repeats of
    every case at every communication step of ``steps`` (default: ``args.step``),
    interleaved so that the load drifts alike for all.  ``cases``: (name, FMU start
    values).  Returns (statistics by name, {step: {name: [runs]}}, load average at
    the start of the repeats)."""
    steps = steps or [args.step]
    stats = {
        name: run_case(exe, so.resolve(), args.fmu_dir, var, enums, params, args.stop, args.step, log=True)
        for name, params in cases
    }
    runs = {h: {name: [] for name, _ in cases} for h in steps}
    load_start = os.getloadavg()
    for i in range(args.repeat):
        print(f"repeat {i + 1}/{args.repeat}", flush=True)
        for name, params in cases:
            for h in steps:
                runs[h][name].append(run_case(exe, so.resolve(), args.fmu_dir, var, enums, params, args.stop, h))
    return stats, runs, load_start


def medians(runs):
    """The median realtime factor and step times [us] of repeated runs."""
    keys = {"rtf": "realtime_factor", "mean_us": "mean_us", "p50_us": "p50_us", "p99_us": "p99_us", "max_us": "max_us"}
    return {k: statistics.median(s[key] for s in runs) for k, key in keys.items()}


def main():
    args = driver_arguments(__doc__, 100.0)
    so, var, enums, exe = driver_setup(args.fmu_dir)
    cases = axial_cases()
    stats, runs, load_start = measure_interleaved(
        exe, so, args, var, enums, [(name, params) for name, _, params in cases], steps=[args.step, 0.1]
    )
    rows, missed = [], []
    for name, key, params in cases:
        st = runs[args.step][name]
        row = {"case": name, "target_x": TARGETS[key], **medians(st)}
        row.update(
            met=row["rtf"] >= TARGETS[key],
            params=params,
            runs=st,
            rtf_100ms=medians(runs[0.1][name])["rtf"],
            steps_per_s=stats[name]["cvode_steps"] / args.stop,
            restarts_per_s=stats[name]["restarts"] / args.stop,
            statistics=stats[name],
        )
        rows.append(row)
        if not row["met"] and "comparison" not in name:
            missed.append(name)
    lines = [
        "# Axial-torsional speed (C driver, 1 ms steps)",
        "",
        f"{args.stop:g} s simulated per run, median of {args.repeat} interleaved repeats; "
        f"load average {load_start[0]:.2f} at the start, {os.getloadavg()[0]:.2f} at the end "
        f"({os.cpu_count()} cores).",
        "",
        "| case | realtime factor | target | met | mean / p50 / p99 / max step [us] "
        "| CVODE steps / restarts per s | at 100 ms steps |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['case']} | {r['rtf']:.0f}x | >= {r['target_x']:.0f}x | "
            f"{'yes' if r['met'] else 'no'} | {r['mean_us']:.2f} / {r['p50_us']:.2f} / "
            f"{r['p99_us']:.2f} / {r['max_us']:.0f} | {r['steps_per_s']:.0f} / {r['restarts_per_s']:.1f} "
            f"| {r['rtf_100ms']:.0f}x |"
        )
    text = "\n".join(lines) + "\n"
    BUILD.mkdir(parents=True, exist_ok=True)
    (BUILD / "axial_results.md").write_text(text)
    (BUILD / "axial_results.json").write_text(
        json.dumps({"rows": rows, "load_start": load_start, "load_end": os.getloadavg()}, indent=2) + "\n"
    )
    print(text)
    print(f"written: {BUILD / 'axial_results.md'}, {BUILD / 'axial_results.json'}")
    return 1 if (args.strict and missed) else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BenchError as e:
        print(f"run_axial_bench: {e}", file=sys.stderr)
        sys.exit(2)
