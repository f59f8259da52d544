"""The CSV of a study and its manifest, resumable.

:class:`ResultStore`: rows are appended (and flushed) as points finish, a
re-run skips the points already there, and a finished run rewrites the file in
the points' order.  A directory of another study (its manifest differs) is
refused with a :class:`~drillsim.sweeps.spec.SweepError`.
"""

import csv
import io
import json
import os
import time
from pathlib import Path

from .spec import SweepError

__all__ = ["ResultStore", "FINISHED", "RETRIED", "one_line"]

#: Statuses that count as done on resume (besides task-specific ones); 'error' is retried.
FINISHED = ("ok", "failed")
RETRIED = ("error",)


def one_line(text):
    """``text`` on one line: its non-blank lines joined by ' | '."""
    return " | ".join(line.strip() for line in str(text).splitlines() if line.strip())


def _text(value):
    if value is None:
        return "nan"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    try:  # numpy scalars
        import numpy as np

        if isinstance(value, np.integer):
            return str(int(value))
        if isinstance(value, np.floating):
            return repr(float(value))
    except ImportError:  # pragma: no cover
        pass
    return str(value)


class ResultStore:
    """``path`` (CSV) and ``path.with_suffix('.json')`` (manifest) of one study.

    Parameters
    ----------
    path : Path
    key_columns : list of str
        Headers of the columns that identify a point (the axes, 'name [unit]').
    result_columns : list of (name, unit)
    manifest : dict
        What must not change between a run and its resumption (base scenario,
        study settings, FMU digest); compared on open.
    """

    def __init__(self, path, key_columns, result_columns, manifest):
        self.path = Path(path)
        self.manifest_path = self.path.with_suffix(".json")
        self.key_columns = list(key_columns)
        self.result_names = [n for n, _ in result_columns]
        self.header = self.key_columns + [f"{n} [{u}]" if u else n for n, u in result_columns] + ["status", "message"]
        self.manifest = manifest
        self.rows = {}  # key -> list of cells
        self._file = None

    # -- opening and resuming
    def open(self, restart=False):
        """Create the files, or read the rows of an earlier run of the same study."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if restart:
            for p in (self.path, self.manifest_path):
                if p.exists():
                    p.unlink()
        if self.path.exists() and self.path.stat().st_size > 0:
            self._check_manifest()
            self._read()
        else:
            self._write_manifest()
            with open(self.path, "w", newline="") as f:
                csv.writer(f, lineterminator="\n").writerow(self.header)
        self._file = open(self.path, "a", newline="")
        self._writer = csv.writer(self._file, lineterminator="\n")
        return self

    def _write_manifest(self):
        from .. import __version__

        doc = {
            "manifest": self.manifest,
            "drillsim": __version__,
            "columns": self.header,
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        self.manifest_path.write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")

    def _check_manifest(self):
        hint = "use another --out directory, or --restart to discard the earlier results"
        if not self.manifest_path.exists():
            raise SweepError(
                f"{self.path} exists but {self.manifest_path.name} does not, so it cannot be resumed safely; {hint}"
            )
        try:
            old = json.loads(self.manifest_path.read_text())["manifest"]
        except (ValueError, KeyError) as exc:
            raise SweepError(f"{self.manifest_path}: unreadable ({exc}); {hint}") from None
        new = json.loads(json.dumps(self.manifest))  # the JSON view of the new one
        if old != new:
            diff = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
            raise SweepError(f"{self.path} holds results of a different study (changed: {', '.join(diff)}); {hint}")

    def _read(self):
        raw = self.path.read_bytes()
        if not raw.endswith(b"\n"):  # a run killed in mid-write: drop the partial row
            cut = raw.rfind(b"\n") + 1
            with open(self.path, "r+b") as f:
                f.truncate(cut)
            raw = raw[:cut]
        rows = list(csv.reader(io.StringIO(raw.decode("utf-8"), newline="")))
        if not rows or rows[0] != self.header:
            raise SweepError(
                f"{self.path}: its columns differ from this study's "
                f"({len(rows[0]) if rows else 0} vs {len(self.header)}); use another "
                "--out directory, or --restart to discard the earlier results"
            )
        nk = len(self.key_columns)
        for row in rows[1:]:
            if len(row) == len(self.header):
                self.rows[tuple(row[:nk])] = row

    # -- rows
    def status(self, key):
        row = self.rows.get(key)
        return row[-2] if row else None

    def finished(self, key, retry_failed=False):
        s = self.status(key)
        if s is None or s in RETRIED:
            return False
        return not (retry_failed and s == "failed")

    def write(self, key, status, message, results):
        """Append one row now (flushed, so an interruption loses nothing finished)."""
        row = list(key) + [_text(results.get(n, float("nan"))) for n in self.result_names] + [status, one_line(message)]
        self._writer.writerow(row)
        self._file.flush()
        self.rows[tuple(key)] = row

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None

    def finalize(self, keys):
        """Rewrite the CSV with one row per point: ``keys`` order first, then any others."""
        self.close()
        order = [k for k in keys if k in self.rows]
        seen = set(order)
        order += [k for k in self.rows if k not in seen]
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(self.header)
            w.writerows(self.rows[k] for k in order)
        os.replace(tmp, self.path)
