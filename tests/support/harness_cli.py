"""Run the drillsim command of this checkout as a user would, in a subprocess.

PYTHONPATH puts this checkout's python-harness/ first, so the tests exercise
the code next to them even where the venv has another copy installed.
"""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HARNESS = ROOT / "python-harness"
EXAMPLES = HARNESS / "examples"


def env():
    e = dict(os.environ)
    e["PYTHONPATH"] = os.pathsep.join([str(HARNESS)] + ([e["PYTHONPATH"]] if e.get("PYTHONPATH") else []))
    e.setdefault("MPLBACKEND", "Agg")
    return e


def drillsim(*args, timeout=300, check=False):
    """``python -m drillsim ARGS``; returns the CompletedProcess (text output)."""
    p = subprocess.run(
        [sys.executable, "-m", "drillsim", *map(str, args)],
        capture_output=True,
        text=True,
        env=env(),
        timeout=timeout,
        cwd=ROOT,
    )
    if check and p.returncode != 0:
        raise AssertionError(f"drillsim {' '.join(map(str, args))} exited {p.returncode}:\n{p.stdout}\n{p.stderr}")
    return p
