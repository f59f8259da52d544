#!/usr/bin/env python3
"""Zip the assembled FMU tree into an .fmu archive.

Usage: package_fmu.py FMU_DIR OUTPUT.fmu

FMU_DIR holds modelDescription.xml and binaries/ (written by the CMake build);
documentation/ is added from build/documentation.
"""

import sys
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    tree, output = Path(sys.argv[1]), Path(sys.argv[2])
    for required in ("modelDescription.xml", "binaries/linux64/Drillstring.so"):
        if not (tree / required).is_file():
            sys.exit(f"package_fmu.py: {tree / required} is missing: build the binary first")
    output.parent.mkdir(parents=True, exist_ok=True)
    files = sorted(p for p in tree.rglob("*") if p.is_file())
    docs = sorted(p for p in (HERE / "documentation").rglob("*") if p.is_file())
    tmp = output.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for p in files:
            z.write(p, p.relative_to(tree).as_posix())
        for p in docs:
            z.write(p, "documentation/" + p.relative_to(HERE / "documentation").as_posix())
    tmp.replace(output)  # never leave a half-written FMU behind
    print(f"wrote {output}")


if __name__ == "__main__":
    main()
