"""`make check-memory` as a (slow) test: valgrind memcheck on the shipped binary and
an AddressSanitizer/UBSan build of tests/memcheck/memcheck_driver.c, which runs every
model through instantiate, stick-slip steps, FMU state save/restore/serialize,
reset, the error paths and free.  Zero errors and zero leaks, or the target fails."""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_make_check_memory_finds_no_errors_and_no_leaks():
    done = subprocess.run(["make", "-s", "check-memory"], cwd=ROOT, capture_output=True, text=True, timeout=1200)
    output = done.stdout + done.stderr
    assert done.returncode == 0, output[-4000:]
    assert re.search(r"ERROR SUMMARY: 0 errors from 0 contexts", output), output[-4000:]
    assert "All heap blocks were freed -- no leaks are possible" in output
    assert output.count("0 failed checks") == 2  # valgrind run and sanitizer run
    assert "ERROR: AddressSanitizer" not in output and "runtime error:" not in output
