#!/usr/bin/env python3
"""Instructions per simulated second of the bench cases, counted by callgrind.

A wall-clock realtime factor moves with the load of this shared 2-core machine;
the instruction count (callgrind's Ir) of the same run does not.  This script
runs each bench case in the lean C driver bench/fmu_driver.c (built by
run_bench.py's build_driver) under `valgrind --tool=callgrind` and reports

  Ir per simulated second = (Ir(run of N steps) - Ir(set-up run)) / ((N - 1) h)

The set-up run is the same command with --stop equal to one step: the driver
always takes at least one step (it has no 0-step mode), so the set-up run is
instantiate + set parameters + initialize + 1 step + terminate + free.
Subtracting it removes the set-up (loading, instantiation, initialization,
free) and the first step; what is left is the cost of steps 2..N (fmi2DoStep
and fmi2GetReal, plus the driver's loop and two clock reads per step, about 50
instructions).  The driver's sort of its N step times (qsort, 15 % of a DLPM
run, and data-dependent: the times differ from run to run) is left out of the
count with callgrind's --toggle-collect=qsort, so the counts repeat.
Also reported from the N-step run: the inclusive Ir of fmi2DoStep alone
(callgrind_annotate --inclusive=yes) per simulated second, which has no set-up
in it at all.

Cases: string B torsional DLPM with the FMU's defaults (run_bench.py), the
axial cases of run_axial_bench.py (axial_cases()), the wall-friction DLPM of
run_wall_bench.py (30 s: the bit breaks free after 10 s), and the FE model of
fe_bench.py: full order with coupling (its 'full' case: the bending DOFs stay
at rest), the same with a lateral deflection (its 'full+lateral': all 140 DOF
integrated, issue 15's "FE full order with coupling") and 12 modes (its
'reduced 12', and with solver = adams its 'reduced 12, adams').  Instruction
counts do not depend on load, so --jobs runs go in parallel.

--compare OTHER.json prints this run / OTHER per case and flags rises above
--threshold percent (default 3); exit code 1 if a case rose (or is missing).
Writes _build/bench/instructions.md and _build/bench/instructions.json (or
--out PREFIX.md/.json).  Exit codes: 0 measured (no flagged rise), 1 a rise
above the threshold with --compare, 2 missing inputs or a failed run.
"""

import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "_build" / "bench"
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "tests"))

import fe_bench  # noqa: E402
from run_axial_bench import axial_cases, driver_args  # noqa: E402
from run_bench import BenchError, build_driver  # noqa: E402
from run_wall_bench import wall_cases  # noqa: E402

# fe_bench.CASES keys: full order (bending DOFs at rest), with a lateral deflection (all 140 DOF), 12 modes
FE_CASES = ("full", "full+lateral", "reduced 12", "reduced 12, adams")


def cases(args):
    """(name, FMU start values, extra driver arguments by output name, simulated time)."""
    out = [("string B torsional DLPM, FMU defaults (run_bench.py)", {}, ["stuck"], args.stop)]
    for name, _, params in axial_cases():
        out.append((f"{name} (run_axial_bench.py)", params, [], args.stop))
    wall_name, wall_params = wall_cases(0)[0]
    out.append(
        (f"DLPM wall friction, {wall_name.split(', wall_segments')[0]} (run_wall_bench.py)", wall_params, [], 30.0)
    )
    for key in FE_CASES:
        params = dict(fe_bench.BASE, **fe_bench.CASES[key])
        label = {
            "full": "FE full order (140 DOF), coupling on",
            "full+lateral": "FE full order, lateral deflection with coupling (140 DOF integrated)",
            "reduced 12": "FE reduced, 12 modes",
            "reduced 12, adams": "FE reduced, 12 modes, solver = adams",
        }[key]
        out.append(
            (
                f"{label}, string A, 100 RPM (fe_bench.py '{key}')",
                params,
                [],
                args.fe_reduced_stop if key.startswith("reduced") else args.fe_stop,
            )
        )
    return out


TOTALS = re.compile(r"^(?:totals|summary):\s*(\d+)", re.M)


def callgrind(cmd, out_file):
    """Runs cmd under callgrind; returns (total Ir, the driver's JSON line)."""
    vg = [
        "valgrind",
        "--tool=callgrind",
        "--quiet",
        "--toggle-collect=qsort",
        "--collect-atstart=yes",
        f"--callgrind-out-file={out_file}",
    ]
    r = subprocess.run(vg + cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise BenchError(
            f"callgrind run failed (exit {r.returncode}):\n" + " ".join(vg + cmd) + "\n" + r.stderr[-3000:]
        )
    m = TOTALS.search(Path(out_file).read_text())
    if not m:
        raise BenchError(f"no totals in {out_file}")
    return int(m.group(1)), json.loads(r.stdout.strip().splitlines()[-1])


def inclusive_ir(out_file, function):
    """Inclusive Ir of one function (callgrind_annotate --inclusive=yes)."""
    r = subprocess.run(
        ["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out_file)], capture_output=True, text=True
    )
    if r.returncode != 0:
        raise BenchError(f"callgrind_annotate {out_file} failed:\n{r.stderr[-2000:]}")
    pat = re.compile(r"^\s*([\d,]+)\s.*[:\s]" + re.escape(function) + r"(\s|$|\[|'])")
    for line in r.stdout.splitlines():
        m = pat.match(line)
        if m:
            return int(m.group(1).replace(",", ""))
    return None


def measure_case(ctx, case, tmp):
    name, params, bool_outputs, stop = case
    var, enums, step = ctx["var"], ctx["enums"], ctx["step"]
    base = [
        str(ctx["exe"]),
        str(ctx["so"]),
        str(ctx["fmu_dir"]),
        "--step",
        repr(step),
        "--output",
        str(var["bit_speed"].valueReference),
    ]
    for b in bool_outputs:
        base += ["--bool-output", str(var[b].valueReference)]
    base += driver_args(var, enums, params)
    slug = re.sub(r"[^a-z0-9]+", "_", name.lower())[:60]
    t0 = time.perf_counter()
    ir_n, js_n = callgrind(base + ["--stop", repr(stop)], tmp / f"{slug}.N.out")
    ir_1, js_1 = callgrind(base + ["--stop", repr(step)], tmp / f"{slug}.1.out")
    wall = time.perf_counter() - t0
    n, n1 = js_n["steps"], js_1["steps"]
    if n1 != 1 or n < 2:
        raise BenchError(f"{name}: expected 1 and N >= 2 steps, got {n1} and {n}")
    sim = (n - n1) * step
    dostep = inclusive_ir(tmp / f"{slug}.N.out", "fmi2DoStep")
    dostep_1 = inclusive_ir(tmp / f"{slug}.1.out", "fmi2DoStep")
    return {
        "case": name,
        "params": params,
        "steps": n,
        "step": step,
        "sim_time": js_n["sim_time"],
        "ir_total": ir_n,
        "ir_setup_run": ir_1,
        "ir_per_sim_s": (ir_n - ir_1) / sim,
        "ir_setup_share": ir_1 / ir_n,
        "dostep_ir": dostep,
        "dostep_ir_first_step": dostep_1,
        "dostep_ir_per_sim_s": dostep / js_n["sim_time"] if dostep is not None else None,
        "output_mean": js_n["output_mean"],
        "wall_s": wall,
    }


def git_revision():
    r = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    dirty = subprocess.run(
        ["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True
    ).stdout.strip()
    return (r.stdout.strip() + ("+dirty" if dirty else "")) or None


def compare(rows, other_path, threshold):
    other = json.loads(Path(other_path).read_text())
    by_name = {r["case"]: r for r in other["rows"]}
    lines, risen = [], []
    lines += [
        f"Compared with {other_path} (FMU {other['config']['fmu_dir']}, "
        f"so sha256 {other['config']['so_sha256'][:12]}):",
        "",
        "| case | Ir / sim. s here | Ir / sim. s there | ratio | fmi2DoStep ratio | flag |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        o = by_name.get(r["case"])
        if o is None:
            lines.append(f"| {r['case']} | {r['ir_per_sim_s']:.4g} | missing | - | - | **missing** |")
            risen.append(r["case"])
            continue
        ratio = r["ir_per_sim_s"] / o["ir_per_sim_s"]
        ds = (
            r["dostep_ir_per_sim_s"] / o["dostep_ir_per_sim_s"]
            if r.get("dostep_ir_per_sim_s") and o.get("dostep_ir_per_sim_s")
            else None
        )
        flag = ratio > 1 + threshold / 100
        if flag:
            risen.append(r["case"])
        lines.append(
            f"| {r['case']} | {r['ir_per_sim_s']:.4g} | {o['ir_per_sim_s']:.4g} | {ratio:.4f} | "
            f"{'n/a' if ds is None else f'{ds:.4f}'} | "
            f"{f'**rose > {threshold:g} %**' if flag else 'ok'} |"
        )
    for k in ("step", "stop", "fe_stop", "fe_reduced_stop"):
        if other["config"].get(k) != CONFIG.get(k):
            lines.append(f"\nnote: {k} differs ({other['config'].get(k)} there, {CONFIG.get(k)} here)")
    lines.append("")
    lines.append(f"{len(risen)} case(s) above +{threshold:g} %" + (": " + "; ".join(risen) if risen else ""))
    return "\n".join(lines) + "\n", risen


CONFIG = {}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmu-dir", type=Path, default=ROOT / "_build" / "fmu", help="unzipped FMU (default: %(default)s)")
    p.add_argument("--compare", type=Path, help="an earlier instructions.json: print ratios, flag rises")
    p.add_argument("--threshold", type=float, default=3.0, help="flagged rise [%%] (default: %(default)s)")
    p.add_argument(
        "--stop",
        type=float,
        default=10.0,
        help="simulated time of the DLPM and lumped cases [s] (default: %(default)s)",
    )
    p.add_argument(
        "--fe-stop", type=float, default=2.0, help="simulated time of the full-order FE case [s] (default: %(default)s)"
    )
    p.add_argument(
        "--fe-reduced-stop",
        type=float,
        default=10.0,
        help="simulated time of the 12-mode FE case [s] (default: %(default)s)",
    )
    p.add_argument("--step", type=float, default=0.001, help="communication step [s] (default: %(default)s)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel runs (default: %(default)s)")
    p.add_argument("--only", help="run only the cases whose name contains this text")
    p.add_argument(
        "--out",
        type=Path,
        default=BUILD / "instructions",
        help="output prefix: writes PREFIX.md and PREFIX.json (default: %(default)s)",
    )
    args = p.parse_args()
    so = args.fmu_dir / "binaries" / "linux64" / "Drillstring.so"
    md_path = args.fmu_dir / "modelDescription.xml"
    if not so.is_file() or not md_path.is_file():
        raise BenchError(f"missing {so} or {md_path}: build the FMU first (make fmu)")
    if args.compare and not args.compare.is_file():
        raise BenchError(f"missing {args.compare}")
    from fmpy import read_model_description

    md = read_model_description(str(md_path), validate=False)
    ctx = {
        "var": {v.name: v for v in md.modelVariables},
        "enums": {t.name: {i.name: int(i.value) for i in t.items} for t in md.typeDefinitions},
        "exe": build_driver(),
        "so": so.resolve(),
        "fmu_dir": args.fmu_dir.resolve(),
        "step": args.step,
    }
    vg = subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout.strip()
    CONFIG.update(
        stop=args.stop,
        fe_stop=args.fe_stop,
        fe_reduced_stop=args.fe_reduced_stop,
        step=args.step,
        fmu_dir=str(args.fmu_dir.resolve()),
        so_sha256=hashlib.sha256(so.read_bytes()).hexdigest(),
        driver_sha256=hashlib.sha256(Path(ctx["exe"]).read_bytes()).hexdigest(),
        valgrind=vg,
        git=git_revision(),
        host_cpu_count=os.cpu_count(),
    )
    todo = [c for c in cases(args) if not args.only or args.only in c[0]]
    if not todo:
        raise BenchError(f"no case matches --only {args.only!r}")
    t0 = time.perf_counter()
    with (
        tempfile.TemporaryDirectory(prefix="callgrind_bench_") as tmp,
        ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool,
    ):
        futures = [pool.submit(measure_case, ctx, c, Path(tmp)) for c in todo]
        rows = []
        for f in futures:
            rows.append(f.result())
            print(
                f"{rows[-1]['case']}: {rows[-1]['ir_per_sim_s']:.6g} Ir / simulated s ({rows[-1]['wall_s']:.0f} s)",
                flush=True,
            )
    wall = time.perf_counter() - t0
    lines = [
        "# Instructions per simulated second (callgrind)",
        "",
        f"FMU {CONFIG['fmu_dir']} (Drillstring.so sha256 {CONFIG['so_sha256'][:12]}), revision {CONFIG['git']}, "
        f"{vg}; {args.step * 1e3:g} ms steps; DLPM/lumped {args.stop:g} s, FE full {args.fe_stop:g} s, "
        f"FE 12 modes {args.fe_reduced_stop:g} s simulated; {wall:.0f} s wall in all.",
        "",
        "Ir / sim. s = (Ir of the N-step run - Ir of the 1-step set-up run) / ((N - 1) x step); "
        "fmi2DoStep = its inclusive Ir in the N-step run / (N x step). "
        "The driver's qsort of its step times is not counted (--toggle-collect=qsort).",
        "",
        "| case | steps | Ir / sim. s | fmi2DoStep Ir / sim. s | Ir N-step run | Ir set-up run |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        ds = "n/a" if r["dostep_ir_per_sim_s"] is None else f"{r['dostep_ir_per_sim_s']:.6g}"
        lines.append(
            f"| {r['case']} | {r['steps']} | {r['ir_per_sim_s']:.6g} | {ds} | "
            f"{r['ir_total']:,} | {r['ir_setup_run']:,} |"
        )
    text = "\n".join(lines) + "\n"
    risen = []
    if args.compare:
        ctext, risen = compare(rows, args.compare, args.threshold)
        text += "\n" + ctext
    args.out.parent.mkdir(parents=True, exist_ok=True)
    md_out, json_out = args.out.with_suffix(".md"), args.out.with_suffix(".json")
    md_out.write_text(text)
    json_out.write_text(
        json.dumps(
            {
                "config": CONFIG,
                "wall_s": wall,
                "rows": rows,
                "compared_with": str(args.compare) if args.compare else None,
                "risen": risen,
            },
            indent=2,
        )
        + "\n"
    )
    print()
    print(text)
    print(f"written: {md_out}, {json_out}")
    return 1 if risen else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BenchError as e:
        print(f"callgrind_bench: {e}", file=sys.stderr)
        sys.exit(2)
