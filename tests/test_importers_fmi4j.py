"""FMI4j (info.laht.fmi4j:fmi-import 0.38.0 from Maven Central, JNI over the FMI 2.0
C API) steps the FMU through a stick-slip run with changing inputs; the result
equals fmpy's bit for bit when fmpy makes the same calls (tests/support/importer_reference.py).
The Java stepper is tests/importers/fmi4j (built by `make importers`, or here)."""

import subprocess
from pathlib import Path

from fmu_session import FMU_PATH, unzipped_fmu
from importer_reference import BOOLS, REALS, STEPS, WAVES, assert_identical, fmpy_run

ROOT = Path(__file__).resolve().parents[1]
PROJECT = ROOT / "tests" / "importers" / "fmi4j"
TARGET = PROJECT / "target"


def stepper_classpath():
    jar, classpath = TARGET / "fmi4j-stepper-1.0.jar", TARGET / "classpath.txt"
    sources = [PROJECT / "pom.xml", *PROJECT.rglob("*.java")]
    if not (jar.is_file() and classpath.is_file()) or max(p.stat().st_mtime for p in sources) > jar.stat().st_mtime:
        built = subprocess.run(
            ["mvn", "-q", "-B", "-f", PROJECT / "pom.xml", "package", "dependency:build-classpath"],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert built.returncode == 0, built.stdout + built.stderr
    return f"{jar}:{classpath.read_text().strip()}"


def test_fmi4j_run_equals_fmpy_bit_for_bit():
    md, _ = unzipped_fmu()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    waves = ",".join(f"{vr[n]}={v0!r}:{v1!r}:{p}" for n, (v0, v1, p) in WAVES.items())
    done = subprocess.run(
        [
            "java",
            "-cp",
            stepper_classpath(),
            "drillstring.StepFmu",
            FMU_PATH,
            str(STEPS),
            "0.001",
            ",".join(str(vr[n]) for n in REALS),
            ",".join(str(vr[n]) for n in BOOLS),
            waves,
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    rows = [line.split(",") for line in done.stdout.split()]
    assert len(rows) == STEPS + 1
    theirs = {"time": [float.fromhex(r[0]) for r in rows]}
    for i, n in enumerate(REALS):
        theirs[n] = [float.fromhex(r[1 + i]) for r in rows]
    for i, n in enumerate(BOOLS):
        theirs[n] = [float(r[1 + len(REALS) + i]) for r in rows]
    # FMI4j's master: t += h from 0, h = 0.001
    sizes = [0.001] * STEPS
    assert all(b == a + 0.001 for a, b in zip(theirs["time"], theirs["time"][1:]))
    assert_identical(theirs, fmpy_run((theirs["time"], sizes)))
