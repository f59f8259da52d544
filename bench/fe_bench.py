#!/usr/bin/env python3
"""Speed of the FE model (string_model = fe) against its targets (issue 'FE model').

String A with the thesis bit law at 100 RPM (stick-slip), 60 s at 1 ms
communication steps, timed in the lean C importer bench/fmu_driver.c (built
and run as run_axial_bench.py does) for

  full          140 DOF, coupling on, no lateral excitation (the bending DOFs
                stay exactly zero and are not integrated)
  full+lateral  the same with a lateral initial deflection (lateral_initial_force
                100 N): all 140 DOF integrated, coupling terms active
  reduced 12    fe_modes = 12
  reduced 12, adams
                the same with solver = adams (Adams-Moulton instead of the FE
                model's BDF: the bit stays far from zero speed here)

and in fmpy (a Python doStep loop), and against a scipy solve_ivp (BDF, analytic
Jacobian) run of the same linear-plus-bit-law system (the axial and torsional
families of tests/support/fe_reference.py with the thesis law and the WOB on the bit).
Also the cost of initialization and of the calculated frequencies on fine meshes
(fe_pipe_elements 1000 and 2000, string A at 100 RPM: instantiate to
fmi2ExitInitializationMode, then reading bending_frequency_1..6), each in its own
process with its peak resident memory.
Targets: full >= 20x real time, reduced >= 300x, 1000 elements initialized <= 1 s.  Medians over --repeat runs
(the machine is shared: load drifts hit all alike).  Prints one JSON document.
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "support"))

from fe_cases import STRING_A_100RPM  # noqa: E402
from run_axial_bench import driver_setup, run_case  # noqa: E402

RPM = 2 * math.pi / 60
FMU_DIR = ROOT / "_build" / "fmu"
# the FMU start values of every case: string A at 100 rpm, and what each case adds
BASE = STRING_A_100RPM
CASES = {
    "full": {},
    "full+lateral": {"lateral_initial_force": 100.0},
    "reduced 12": {"fe_modes": 12},
    "reduced 12, adams": {"fe_modes": 12, "solver": "adams"},
}


def run_fmpy(stop, step):
    from fmu_session import Drillstring

    with Drillstring(**STRING_A_100RPM, logging=False) as fmu:
        t, n, do = 0.0, int(round(stop / step)), fmu.fmu.doStep
        t0 = time.perf_counter()
        for _ in range(n):
            do(currentCommunicationPoint=t, communicationStepSize=step)
            t += step
        return stop / (time.perf_counter() - t0)


def run_scipy(stop):
    """solve_ivp BDF of the axial + torsional families (the FMU's 'full' case without
    its unexcited bending DOFs), thesis law, WOB on the bit, analytic Jacobian."""
    from scipy.integrate import solve_ivp

    import fe_reference as ref

    p, omega, wob, kf, x0, k = ref.STRING_A, 100 * RPM, 1e5, 25e6, 1e-3, 0.04
    m, kk, _, fam, _ = ref.assemble(p, wob=wob)
    idx = fam["axial"] + fam["torsion"]
    m, kk = m[np.ix_(idx, idx)], kk[np.ix_(idx, idx)]
    n, nu = len(idx), len(fam["axial"])
    bit_u, bit_phi = nu - 1, n - 1
    minv = np.linalg.inv(m)
    a = -minv @ kk

    def f(w):
        return np.tanh(w) + 2 * w / (1 + w * w)

    def df(w):
        return 1 / np.cosh(w) ** 2 + 2 * (1 - w * w) / (1 + w * w) ** 2

    def rhs(t, y):
        x, v = y[:n], y[n:]
        w_bit, theta = omega + v[bit_phi], omega * t + x[bit_phi]
        load = kf * x0 * (1 - math.sin(theta))
        force = np.zeros(n)
        force[bit_phi] = -k * (wob + load) * f(w_bit)
        force[bit_u] = -load
        return np.concatenate([v, a @ x + minv @ force])

    def jac(t, y):
        x, v = y[:n], y[n:]
        w_bit, theta = omega + v[bit_phi], omega * t + x[bit_phi]
        load = kf * x0 * (1 - math.sin(theta))
        j = np.zeros((2 * n, 2 * n))
        j[:n, n:] = np.eye(n)
        j[n:, :n] = a
        j[n:, n + bit_phi] = -minv[:, bit_phi] * k * (wob + load) * df(w_bit)
        return j

    comp = np.cumsum([le / (p["shear_modulus"] * jp) for le, _, _, jp in ref.mesh(p)])
    torque = k * (wob + kf * x0) * f(omega)
    y0 = np.zeros(2 * n)
    y0[nu:n] = -torque * comp
    y0[:nu] = -kf * x0 * np.cumsum([le / (p["youngs_modulus"] * ar) for le, ar, _, _ in ref.mesh(p)])
    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0, stop), y0, method="BDF", jac=jac, rtol=1e-6, atol=1e-9)
    wall = time.perf_counter() - t0
    return stop / wall, int(sol.nfev), sol.status


INIT_CODE = """
import json, resource, sys, time
sys.path.insert(0, {support!r})
from fmu_session import Drillstring, unzipped_fmu
unzipped_fmu()
t0 = time.perf_counter()
s = Drillstring(string_model="fe", pipe_length=1000.0, pipe_id=0.095, collar_length=200.0, wob_setpoint=1e5,
                drive_speed={speed!r}, fe_pipe_elements={elements}, logging=False)
t1 = time.perf_counter()
bending = [s.get(f"bending_frequency_{{i}}") for i in range(1, 7)]
t2 = time.perf_counter()
s.free()
print(json.dumps(dict(initialization=t1 - t0, bending_frequencies=t2 - t1, bending_frequency_1=bending[0],
                      peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)))
"""


def run_initialization(elements, repeat):
    """Seconds to initialize and to read the bending frequencies (best of repeat), peak RSS [MB]."""
    runs = []
    for _ in range(repeat):
        code = INIT_CODE.format(support=str(ROOT / "tests" / "support"), speed=100 * RPM, elements=elements)
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=600)
        runs.append(json.loads(r.stdout.strip().splitlines()[-1]))
    best = {k: min(r[k] for r in runs) for k in ("initialization", "bending_frequencies", "peak_rss_mb")}
    return dict(best, bending_frequency_1=runs[0]["bending_frequency_1"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stop", type=float, default=60.0, help="simulated time [s]")
    ap.add_argument("--step", type=float, default=1e-3, help="communication step [s]")
    ap.add_argument("--repeat", type=int, default=3, help="repeats of each timed C run")
    ap.add_argument("--scipy-stop", type=float, default=10.0, help="simulated time of the scipy reference [s]")
    args = ap.parse_args()
    so, var, enums, exe = driver_setup(FMU_DIR)
    rtf = {name: [] for name in CASES}
    for _ in range(args.repeat):
        for name, extra in CASES.items():
            run = run_case(exe, so.resolve(), FMU_DIR, var, enums, dict(BASE, **extra), args.stop, args.step)
            rtf[name].append(run["realtime_factor"])
    out = {
        "load_average": os.getloadavg(),
        "c_driver_realtime_factor": {n: statistics.median(v) for n, v in rtf.items()},
        "c_driver_runs": rtf,
        "fmpy_realtime_factor_full": run_fmpy(args.stop, args.step),
    }
    scipy_rtf, nfev, status = run_scipy(args.scipy_stop)
    out["scipy_bdf_realtime_factor"] = scipy_rtf
    out["scipy_bdf_rhs_evaluations"] = nfev
    out["c_full_over_scipy"] = out["c_driver_realtime_factor"]["full"] / scipy_rtf
    out["fine_mesh"] = {n: run_initialization(n, args.repeat) for n in (1000, 2000)}
    out["targets_met"] = {
        "full >= 20x": out["c_driver_realtime_factor"]["full"] >= 20,
        "reduced 12 >= 300x": out["c_driver_realtime_factor"]["reduced 12"] >= 300,
        "1000 elements initialized <= 1 s": out["fine_mesh"][1000]["initialization"] <= 1.0,
    }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
