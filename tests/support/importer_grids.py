#!/usr/bin/env python3
"""One configuration as three importers would run it (issue 13, item 11).

- ``nh``: communication points t_n = t0 + n h (fmpy),
- ``accumulate``: t += h (OMSimulator and many hand-written masters),
- ``save``: t_n = n h with an fmi2GetFMUstate after every step (a master that
  may roll back).

The three grids differ by ulps, and a state save restarts the solver; at a loose
tolerance that moves a stick-slip trajectory visibly.  ``compare`` reports, per
tolerance, the largest bit-speed difference against ``nh`` relative to its range
and the stick-slip indices.

    python tests/support/importer_grids.py CASE [--tolerances 1e-6,1e-8,1e-10] [--stop 60]
    python tests/support/importer_grids.py CASE --ensemble 8 --stop 140 --tolerances 1e-10,1e-8,1e-6
    python tests/support/importer_grids.py CASE --horizons 5,10 --tolerances 1e-6,1e-8,1e-10
"""

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python-harness"))

from drillsim.indices import stick_slip_indices  # noqa: E402
from fmu_session import Drillstring  # noqa: E402
from lumped_cases import DLPM_FORMATION, DLPM_RGD  # noqa: E402
from wall_cases import OFF_BOTTOM_STICK_SLIP  # noqa: E402

RPM = math.pi / 30

# the stick-slip case of each model (rel_tolerance left to the model unless given)
CASES = {
    # string B in torque mode: full stick-slip (the README's example)
    "dlpm": dict(string_model="dlpm", drive_mode="torque", drive_torque=11e3),
    # the Navarro-Lopez 4-DOF chain driven at 4 rad/s (38 RPM): stuck 43 % of the time
    "lumped": dict(string_model="lumped", drive_speed=4.0),
    # reference string A at 60 RPM, tanh-rational bit (the trace set's case)
    "fe": dict(
        string_model="fe", friction_law="tanh_rational", pipe_length=1000.0, collar_length=200.0, drive_speed=60 * RPM
    ),
}
# the DLPM's other stick-slip configurations (the benches' cases), studied for their own default
STUDY_CASES = dict(
    CASES,
    dlpm_formation=dict(DLPM_FORMATION, drive_speed=60 * RPM),
    dlpm_rgd=dict(DLPM_RGD, drive_speed=30 * RPM),
    dlpm_wall=OFF_BOTTOM_STICK_SLIP,
)

INDICES = ("stuck_fraction", "peak_ratio", "severity", "utr")


def run(start, stop, h=1e-3, grid="nh", rel_tolerance=None):
    """time, bit_speed, surface_speed, stuck of one run; 'seconds' its wall time."""
    values = dict(start)
    if rel_tolerance is not None:
        values["rel_tolerance"] = rel_tolerance
    s = Drillstring(name=grid, logging=False, **values)
    v = s.vars
    reals = [v[n].valueReference for n in ("bit_speed", "surface_speed", "wob")]
    stuck_vr = [v["stuck"].valueReference]
    n = int(round(stop / h))
    out = np.empty((n + 1, 4))
    fmu = s.fmu
    state = None
    t = 0.0
    t0 = time.perf_counter()
    try:
        out[0, :3] = fmu.getReal(reals)
        out[0, 3] = fmu.getBoolean(stuck_vr)[0]
        for k in range(1, n + 1):
            t_next = t + h if grid == "accumulate" else k * h
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
            t = t_next
            if grid == "save":
                state = fmu.getFMUstate()
                fmu.freeFMUstate(state)
            out[k, :3] = fmu.getReal(reals)
            out[k, 3] = fmu.getBoolean(stuck_vr)[0]
    finally:
        s.free()
    times = h * np.arange(n + 1)
    return dict(
        time=times,
        bit_speed=out[:, 0],
        surface_speed=out[:, 1],
        wob=out[:, 2],
        stuck=out[:, 3] > 0.5,
        seconds=time.perf_counter() - t0,
    )


def indices(r, transient):
    ix = stick_slip_indices(r["time"], r["bit_speed"], r["surface_speed"], r["stuck"], transient=transient)
    return {k: ix[k] for k in INDICES if k in ix}


def compare(case, tolerances, stop=60.0, transient=20.0):
    """{tolerance: {grid: dict(dev=..., wob_dev=..., indices=..., seconds=...)}}; dev is the
    largest |bit_speed - bit_speed(nh)| over the run divided by the range of bit_speed(nh),
    wob_dev the same for the WOB (zero range: the difference itself)."""
    table = {}
    for tol in tolerances:
        runs = {g: run(STUDY_CASES[case], stop, grid=g, rel_tolerance=tol) for g in ("nh", "accumulate", "save")}
        table[tol] = {
            g: dict(
                dev=relative_deviation(r["bit_speed"], runs["nh"]["bit_speed"]),
                wob_dev=relative_deviation(r["wob"], runs["nh"]["wob"]),
                indices=indices(r, transient),
                seconds=r["seconds"],
                run=r,
            )
            for g, r in runs.items()
        }
    return table


def relative_deviation(x, ref):
    span = float(np.ptp(ref))
    return float(np.max(np.abs(x - ref)) / (span if span > 0 else 1.0))


def nudged(case, relative=1e-12):
    """The case's start values with the drive speed moved by ``relative``: the twin run
    that tells whether a case is chaotic."""
    values = dict(STUDY_CASES[case])
    values["drive_speed"] *= 1 + relative
    return values


def first_exceeding(deviation, time, level):
    """The first time the deviation exceeds level (inf if never)."""
    k = np.flatnonzero(deviation > level)
    return time[k[0]] if k.size else np.inf


def horizon_deviations(case, tolerances, horizons):
    """{tolerance: {T: (bit speed, WOB)}}: how far each tolerance's run (grid t += h) is
    from the last tolerance's over its first T seconds, relative to the last's ranges
    there.  In a chaotic case this is the accuracy that a tolerance still buys."""
    stop = max(horizons)
    runs = {tol: run(STUDY_CASES[case], stop, rel_tolerance=tol) for tol in tolerances}
    ref = runs[tolerances[-1]]
    table = {}
    for tol in tolerances[:-1]:
        table[tol] = {}
        for T in horizons:
            w = ref["time"] <= T
            table[tol][T] = tuple(relative_deviation(runs[tol][k][w], ref[k][w]) for k in ("bit_speed", "wob"))
    return table


ENSEMBLE_TRANSIENT = 20.0


def ensemble(case, tolerance, members, stop):
    """Statistics after ENSEMBLE_TRANSIENT of ``members`` runs whose drive speeds differ by
    k 1e-12 (k = 0 .. members - 1): {name: (mean, standard error)} of the stuck fraction,
    peak ratio, severity, mean and spread of the WOB, mean ROP and bounce share."""
    outputs = ["bit_speed", "surface_speed", "stuck", "wob", "rop", "bit_bounce"]
    rows = []
    for k in range(members):
        with Drillstring(logging=False, rel_tolerance=tolerance, **nudged(case, k * 1e-12)) as s:
            r = s.run(stop, h=1e-3, outputs=outputs)
        ix = stick_slip_indices(r["time"], r["bit_speed"], r["surface_speed"], r["stuck"], transient=ENSEMBLE_TRANSIENT)
        w = r["time"] > ENSEMBLE_TRANSIENT
        rows.append(
            dict(
                stuck_fraction=ix["stuck_fraction"],
                peak_ratio=ix["peak_ratio"],
                severity=ix["severity"],
                wob_mean=r["wob"][w].mean(),
                wob_std=r["wob"][w].std(),
                rop_mean=r["rop"][w].mean(),
                bounce_share=r["bit_bounce"][w].mean(),
            )
        )
    return {
        name: (float(np.mean(x)), float(np.std(x, ddof=1) / np.sqrt(members)))
        for name, x in ((name, [row[name] for row in rows]) for name in rows[0])
    }


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", choices=list(STUDY_CASES))
    p.add_argument("--tolerances", default="1e-6,1e-8,1e-10", help="the last one is the accuracy's reference")
    p.add_argument("--stop", type=float, default=60.0)
    p.add_argument(
        "--ensemble",
        type=int,
        metavar="N",
        help="instead: statistics of N runs 1e-12 apart in drive speed, per tolerance",
    )
    p.add_argument(
        "--horizons",
        metavar="T,...",
        help="instead: each tolerance's deviation from the last one's over the first T s",
    )
    args = p.parse_args()
    tolerances = [float(x) for x in args.tolerances.split(",")]
    if args.horizons:
        horizons = [float(x) for x in args.horizons.split(",")]
        for tol, row in horizon_deviations(args.case, tolerances, horizons).items():
            for T, (bit, wob) in row.items():
                print(
                    f"{args.case} rtol {tol:g} vs {tolerances[-1]:g}, first {T:g} s: bit speed {bit:.2e}, wob {wob:.2e}"
                )
        return
    if args.ensemble:
        for tol in tolerances:
            stats = ensemble(args.case, tol, args.ensemble, args.stop)
            print(f"{args.case} rtol {tol:g}, {args.ensemble} runs of {args.stop:g} s, after {ENSEMBLE_TRANSIENT:g} s:")
            for name, (mean, se) in stats.items():
                print(f"  {name:15s} {mean:.6g} +- {se:.3g}", flush=True)
        return
    table = compare(args.case, tolerances, args.stop, transient=args.stop / 3)
    ref = table[tolerances[-1]]["nh"]["run"]
    for tol, row in table.items():
        for g, r in row.items():
            ix = " ".join(f"{k} {v:.5f}" for k, v in r["indices"].items())
            accuracy = relative_deviation(r["run"]["bit_speed"], ref["bit_speed"])
            print(
                f"{args.case} rtol {tol:g} {g:10s} dev {r['dev']:.2e} wob {r['wob_dev']:.2e} "
                f"vs {tolerances[-1]:g} {accuracy:.2e}  {ix}  {r['seconds']:.1f} s",
                flush=True,
            )


if __name__ == "__main__":
    main()
