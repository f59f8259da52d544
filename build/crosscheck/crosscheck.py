#!/usr/bin/env python3
"""Write the FMI cross-check package of the FMU: for every case in cases.json (one
stick-slip case per model) the folder

    OUT/fmus/2.0/cs/<platform>/<tool>/<version>/<M>/
        <M>.fmu       the FMU with the case's start values as its defaults
        <M>_in.csv    the inputs (time first; a repeated time is a step)
        <M>_ref.csv   the reference result (time first, outputs)
        <M>_ref.opt   StartTime, StopTime, StepSize, RelTol
        ReadMe.txt

in the layout of the modelica/fmi-cross-check repository, M = Drillstring_<model>.
The start values reach the FMU as resources/start_values.csv (read by
fmi2Instantiate) and as the start attributes of its modelDescription.xml, so an
importer that sets no parameters runs the case.  The reference is the FMU's own
result, simulated with fmpy from the package alone (default start values, the
_in.csv inputs), as an exporting tool provides it.

Usage: crosscheck.py FMU OUT [--cases cases.json]
"""

import argparse
import ctypes
import json
import re
import shutil
import sys
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage

HERE = Path(__file__).resolve().parent
TOOL, TOOL_VERSION, PLATFORM = "Drillstring-FMU", "0.1", "linux64"


def package_name(case):
    return f"Drillstring_{case['model']}"


def case_folder(out, case):
    return Path(out, "fmus", "2.0", "cs", PLATFORM, TOOL, TOOL_VERSION, package_name(case))


def numeric_start_values(md, start_values):
    """Start values by variable name as numbers (enumeration items by their values)."""
    variables = {v.name: v for v in md.modelVariables}
    items = {t.name: {i.name: int(i.value) for i in t.items} for t in md.typeDefinitions}
    out = {}
    for name, value in start_values.items():
        v = variables[name]
        if v.causality not in ("parameter", "input"):
            sys.exit(f"crosscheck.py: {name} is no parameter or input")
        if isinstance(value, str):
            value = items[v.declaredType.name][value]
        out[name] = float(value) if v.type == "Real" else int(value)
    return out


def with_start_values(xml, values):
    """modelDescription.xml text with the start attributes of `values` replaced."""
    for name, value in values.items():
        pattern = re.compile(r'(<ScalarVariable name="%s"[^>]*>\s*<\w+[^>]*?start=")[^"]*(")' % re.escape(name))
        literal = repr(value)
        xml, n = pattern.subn(lambda m: m.group(1) + literal + m.group(2), xml)
        if n != 1:
            sys.exit(f"crosscheck.py: no start attribute of {name} in modelDescription.xml")
    return xml


def write_package_fmu(source_fmu, target, values):
    """Copy the FMU; with start values, add resources/start_values.csv and state them in the XML."""
    if not values:
        shutil.copyfile(source_fmu, target)
        return
    with zipfile.ZipFile(source_fmu) as src, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = with_start_values(data.decode("utf-8"), values).encode("utf-8")
            if item.filename != "resources/start_values.csv":
                dst.writestr(item, data)
        rows = "".join(f"{name},{value!r}\n" for name, value in values.items())
        dst.writestr("resources/start_values.csv", "name,value\n" + rows)


def input_array(case):
    names = case["inputs"]["names"]
    rows = [tuple(r) for r in case["inputs"]["rows"]]
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


def write_csv(path, table):
    names = table.dtype.names
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in table:
            f.write(",".join(repr(float(row[n])) for n in names) + "\n")


def simulate_case(fmu, case, inputs):
    """An importer's run of the package: default start values, the _in.csv inputs."""
    return simulate_fmu(
        str(fmu),
        start_time=0.0,
        stop_time=case["stop_time"],
        step_size=case["step_size"],
        output_interval=case["output_interval"],
        relative_tolerance=case["rel_tol"],
        input=inputs,
        output=case["outputs"],
    )


# fmpy 0.3.32's native logger proxy keeps one global callback: simulate_fmu(logger=f)
# leaves it pointing at f's freed ctypes thunk, and the next message an FMU sends
# through fmpy's default callbacks jumps there (a segfault).  Point it back at a
# callback that lives as long as the process after every run with a logger.
_PERMANENT_LOGGER = fmi2CallbackLoggerTYPE(printLogMessage)


def restore_fmpy_logger_proxy():
    from fmpy.logging import addLoggerProxy

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _PERMANENT_LOGGER
    addLoggerProxy(ctypes.byref(callbacks))


def model_available(fmu, values):
    """Does the FMU have the model the start values select?  (Other errors stop.)"""
    messages = []
    try:
        try:
            simulate_fmu(
                str(fmu),
                stop_time=1e-3,
                step_size=1e-3,
                start_values=values,
                logger=lambda env, name, status, category, message: messages.append(message.decode()),
            )
        finally:
            restore_fmpy_logger_proxy()
    except FMICallException:
        if any("is not available in this FMU" in m for m in messages):
            return False
        sys.exit("crosscheck.py: the case fails in %s: %s" % (fmu, " | ".join(messages)))
    return True


def write_case(fmu, out, case):
    md = read_model_description(str(fmu))
    values = numeric_start_values(md, case.get("start_values", {}))
    if not model_available(fmu, values):
        print(f"crosscheck.py: {package_name(case)}: model {case['model']} is not in {fmu}, skipped")
        return None
    folder = case_folder(out, case)
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    m = package_name(case)
    package = folder / f"{m}.fmu"
    write_package_fmu(fmu, package, values)
    inputs = input_array(case)
    write_csv(folder / f"{m}_in.csv", inputs)
    result = simulate_case(package, case, inputs)
    table = np.zeros(len(result), dtype=[(n, np.float64) for n in result.dtype.names])
    for n in result.dtype.names:
        table[n] = result[n]
    write_csv(folder / f"{m}_ref.csv", table)
    (folder / f"{m}_ref.opt").write_text(
        f"StartTime,0.0\nStopTime,{case['stop_time']!r}\nStepSize,{case['step_size']!r}\nRelTol,{case['rel_tol']!r}\n"
    )
    (folder / "ReadMe.txt").write_text(
        f"{m}: {case['description']}\n\n"
        f"Simulate {m}.fmu (FMI 2.0 Co-Simulation) from 0 to {case['stop_time']} s with communication step "
        f"{case['step_size']} s and the inputs of {m}_in.csv (held over each step); set no parameters: the "
        f"package's start values are the case.  Compare {', '.join(case['outputs'])} with {m}_ref.csv "
        f"(sampled every {case['output_interval']} s).\n\n"
        f"Written by build/crosscheck/crosscheck.py of the Drillstring project.\n"
    )
    stuck = table["stuck"] if "stuck" in table.dtype.names else None
    phases = int(np.sum(np.diff(stuck) != 0)) if stuck is not None else -1
    print(f"crosscheck.py: {folder}: {len(table)} samples, {phases} stick/slip changes")
    return folder


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("fmu", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--cases", type=Path, default=HERE / "cases.json")
    a = parser.parse_args()
    cases = json.loads(a.cases.read_text())["cases"]
    written = [f for f in (write_case(a.fmu, a.out, c) for c in cases) if f]
    if not written:
        sys.exit("crosscheck.py: no case written")


if __name__ == "__main__":
    main()
