"""The source FMU (FMI 2.0.4 section 2.4, "sources"): sources/ holds the C files the
binary was built from, the project headers they include, a buildDescription.xml
(the FMI 3.0 build description, which FMI 2.0.4 admits for FMI 2.0 FMUs) and a
CMakeLists.txt for users; the FMI 2.0 headers and every other third-party header
stay out.  Rebuilt from these sources against Debian's SUNDIALS (static libraries)
the binary reproduces the shipped one's results bit for bit."""

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.model_description import read_build_description

from fmu_session import FMU_PATH, Drillstring

FMI_HEADERS = Path(os.path.dirname(fmpy.__file__), "c-code")
OUR_FOLDERS = ("fmu-src/", "generated/")


def source_names():
    names = zipfile.ZipFile(FMU_PATH).namelist()
    return [n[len("sources/") :] for n in names if n.startswith("sources/") and not n.endswith("/")]


def test_sources_hold_the_c_files_and_only_project_headers():
    names = source_names()
    assert {"buildDescription.xml", "CMakeLists.txt"} <= set(names)
    code = [n for n in names if n.endswith((".c", ".h"))]
    assert all(n.startswith(OUR_FOLDERS) for n in code), code
    for required in (
        "fmu-src/fmi2/entry_points.c",
        "fmu-src/fmi2/instance.c",
        "fmu-src/fmi2/start_values.c",
        "fmu-src/fmi2/fmu_state.c",
        "fmu-src/fmi2/instance.h",
        "fmu-src/fmi2/internal.h",
        "fmu-src/solver/cvode.c",
        "fmu-src/drillstring/models/dlpm.c",
        "fmu-src/drillstring/registry.c",
        "fmu-src/drillstring/laws/karnopp_stribeck.c",
        "fmu-src/drillstring/bit/bit_end.c",
        "fmu-src/solver/integrator.c",
        "generated/variables.c",
        "generated/variables.h",
    ):
        assert required in names, required
    # no FMI, SUNDIALS or other third-party header is shipped
    headers = [n for n in code if n.endswith(".h")]
    assert not [n for n in headers if Path(n).name.startswith(("fmi2", "cvode", "sundials", "nvector", "sun"))]


def test_build_description_validates_and_lists_every_c_file():
    configs = read_build_description(str(FMU_PATH), validate=True)  # against fmi3BuildDescription.xsd
    assert [c.modelIdentifier for c in configs] == ["Drillstring"]
    (files,) = configs[0].sourceFileSets
    c_files = sorted(n for n in source_names() if n.endswith(".c"))
    assert sorted(files.sourceFiles) == c_files
    assert set(files.includeDirectories) == {"fmu-src", "generated"}


def run_case(path):
    """A stick-slip case with inputs that change every step (speed, WOB)."""

    def inputs(t):
        return {"drive_speed": 6.0 + 0.5 * np.sin(0.7 * t), "wob_setpoint": 97347.0 * (1 + 0.05 * np.sin(1.3 * t))}

    with Drillstring(path=path) as ds:
        return ds.run(15.0, h=1e-3, outputs=["bit_speed", "surface_torque", "tob", "twist", "stuck"], inputs=inputs)


def test_binary_rebuilt_from_the_fmus_own_sources_gives_identical_results(tmp_path):
    unzipped = tmp_path / "fmu"
    with zipfile.ZipFile(FMU_PATH) as z:
        z.extractall(unzipped)
    shipped = unzipped / "binaries" / "linux64" / "Drillstring.so"
    shipped_bytes = shipped.read_bytes()
    shipped.unlink()
    build = tmp_path / "build"
    configure = subprocess.run(
        ["cmake", "-S", unzipped / "sources", "-B", build, f"-DFMI_HEADERS={FMI_HEADERS}"],
        capture_output=True,
        text=True,
    )
    assert configure.returncode == 0, configure.stdout + configure.stderr
    compiled = subprocess.run(["cmake", "--build", build, "-j2"], capture_output=True, text=True)
    assert compiled.returncode == 0, compiled.stdout + compiled.stderr
    rebuilt = build / "Drillstring.so"
    assert rebuilt.is_file()
    # self-contained like the shipped one: only fmi2* exported
    symbols = subprocess.run(["nm", "-D", "--defined-only", rebuilt], capture_output=True, text=True).stdout
    assert all(line.split()[-1].startswith("fmi2") for line in symbols.splitlines() if line.strip())
    shutil.copyfile(rebuilt, shipped)
    rebuilt_fmu = tmp_path / "Rebuilt.fmu"
    with zipfile.ZipFile(rebuilt_fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(unzipped.rglob("*")):
            if p.is_file():
                z.write(p, p.relative_to(unzipped).as_posix())

    original, again = run_case(FMU_PATH), run_case(rebuilt_fmu)
    assert original["stuck"].any() and not original["stuck"].all()  # a stick-slip case
    for name in original:
        assert np.array_equal(original[name], again[name]), name
    print(f"rebuilt binary byte-identical to the shipped one: {rebuilt.read_bytes() == shipped_bytes}")


@pytest.mark.parametrize("header", ["fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"])
def test_the_fmi_headers_the_sources_need_are_documented_as_external(header):
    with zipfile.ZipFile(FMU_PATH) as z:
        cmake = z.read("sources/CMakeLists.txt").decode()
        description = z.read("sources/buildDescription.xml").decode()
    assert header in cmake and header in description
    assert "fmi-standard" in cmake and "fmpy" in cmake
