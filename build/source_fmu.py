#!/usr/bin/env python3
"""Write the sources/ folder of a source FMU (FMI 2.0.4 section 2.4: "sources"):
the C files the binary was built from, the headers they include, a
buildDescription.xml (the FMI 3.0 build description, which FMI 2.0.4 allows in
sources/) and a CMakeLists.txt for users.

Usage: source_fmu.py --name NAME --root ROOT --generated GEN --out TREE/sources
                     --libraries "cvode nvecserial ..." SOURCE.c...

Files under ROOT keep their path relative to ROOT (fmu-src/...), generated ones go
to generated/.  Quoted #includes are followed; one that is not found in the
project is external (the FMI 2.0 headers, SUNDIALS) and is never copied: third-
party headers stay out of the FMU.
"""

import argparse
import re
import shutil
import sys
from pathlib import Path
from xml.sax.saxutils import quoteattr

HERE = Path(__file__).resolve().parent
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
# the headers a source may include without shipping them
EXTERNAL = {"fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"}
COMPILER_OPTIONS = "-std=c99 -O2 -fvisibility=hidden"


def placed(path, root, generated):
    """Where a project file goes inside sources/."""
    path = path.resolve()
    if path.is_relative_to(generated):
        return Path("generated") / path.relative_to(generated)
    if path.is_relative_to(root):
        return path.relative_to(root)
    sys.exit(f"source_fmu.py: {path} is neither under {root} nor under {generated}")


def closure(sources, search):
    """The sources and every project header they include, transitively."""
    files, todo = [], [Path(s).resolve() for s in sources]
    while todo:
        f = todo.pop()
        if f in files:
            continue
        files.append(f)
        for name in INCLUDE.findall(f.read_text(encoding="ascii")):
            candidates = [f.parent / name] + [d / name for d in search]
            found = [c.resolve() for c in candidates if c.is_file()]
            if found:
                todo.append(found[0])
            elif Path(name).name not in EXTERNAL:
                sys.exit(f"source_fmu.py: {f} includes {name}, found neither in the project nor among {EXTERNAL}")
    return files


def build_description(name, sources, include_dirs, libraries):
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<!-- FMI 3.0 build description, allowed in sources/ of an FMI 2.0 FMU since FMI 2.0.4.",
        "     Not included: the FMI 2.0 headers (fmi2Functions.h, fmi2FunctionTypes.h, fmi2TypesPlatform.h)",
        "     of the FMI standard, https://github.com/modelica/fmi-standard (also in fmpy's c-code/). -->",
        '<fmiBuildDescription fmiVersion="3.0">',
        f'  <BuildConfiguration modelIdentifier="{name}" description='
        + quoteattr(
            f"{name} as shipped: the generic FMI 2.0 layer, the models and bit laws, the variable "
            "tables generated from modelDescription/, linked with SUNDIALS CVODE 6 (static)"
        )
        + ">",
        f'    <SourceFileSet language="C99" compiler="gcc" compilerOptions="{COMPILER_OPTIONS}">',
    ]
    lines += [f'      <SourceFile name="{s.as_posix()}"/>' for s in sources]
    lines.append('      <PreprocessorDefinition name="_POSIX_C_SOURCE" value="200809L"/>')
    lines.append('      <PreprocessorDefinition name="NDEBUG"/>')
    lines += [f'      <IncludeDirectory name="{d.as_posix()}"/>' for d in include_dirs]
    lines.append("    </SourceFileSet>")
    lines += [
        f'    <Library name="sundials_{lib}" version="6" external="true" '
        f'description="SUNDIALS {lib} (Debian: libsundials-dev), linked statically"/>'
        for lib in libraries
    ]
    lines += ["  </BuildConfiguration>", "</fmiBuildDescription>", ""]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--name", required=True)
    parser.add_argument("--root", required=True, type=Path)
    parser.add_argument("--generated", required=True, type=Path)
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--libraries", required=True)
    parser.add_argument("sources", nargs="+", type=Path)
    a = parser.parse_args()
    root, generated = a.root.resolve(), a.generated.resolve()
    search = [root / "fmu-src", generated]
    files = closure(a.sources, search)
    if a.out.exists():
        shutil.rmtree(a.out)  # no stale files from earlier builds
    for f in files:
        target = a.out / placed(f, root, generated)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(f, target)
    sources = sorted(placed(f, root, generated) for f in files if f.suffix == ".c")
    include_dirs = [placed(d, root, generated) for d in search]
    libraries = a.libraries.split()
    (a.out / "buildDescription.xml").write_text(build_description(a.name, sources, include_dirs, libraries))
    template = (HERE / "source-fmu" / "CMakeLists.txt").read_text()
    cmake = (
        template.replace("@NAME@", a.name)
        .replace("@SOURCES@", "\n    ".join(s.as_posix() for s in sources))
        .replace("@INCLUDE_DIRS@", " ".join(d.as_posix() for d in include_dirs))
        .replace("@SUNDIALS_LIBRARIES@", " ".join(libraries))
        .replace("@COMPILER_OPTIONS@", COMPILER_OPTIONS)
    )
    (a.out / "CMakeLists.txt").write_text(cmake)


if __name__ == "__main__":
    main()
