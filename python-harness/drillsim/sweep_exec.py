"""Running the points of a sweep: in this process or on Dask, resumable, with a progress bar.

* :class:`ExecutorSpec` says where points run: ``workers=0`` in this process
  (the sequential reference), ``workers=N`` on a local Dask cluster of N
  worker processes (one thread each), ``scheduler='tcp://host:port'`` on an
  existing Dask distributed cluster.  The FMU is sent to the workers as bytes
  (broadcast once), so the workers need drillsim installed but no copy of the FMU.
* :class:`ResultStore` is the CSV of a study and its manifest: rows are
  appended (and flushed) as points finish, a re-run skips the points already
  there, and a finished run rewrites the file in the points' order.
* :func:`run_jobs` ties the two together with a tqdm progress bar (points
  done, failures, time left).

Status of a row: 'ok'; 'failed' (the point's own error: a bad parameter, a
solver failure, the message is the FMU's; or Dask gave up on the point after
it killed the worker processes that ran it); 'error' (the point could not be
run: the cluster went away; run again on resume).  A task may
return a dict with '_status' and '_message' to give a status of its own
(e.g. 'above_range' in the critical-speed study); every status but 'error'
counts as finished.
"""

import csv
import io
import json
import logging
import os
import sys
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

__all__ = ["SweepError", "ExecutorSpec", "Job", "ResultStore", "run_jobs", "guarded",
           "FINISHED"]

#: Statuses that count as done on resume (besides task-specific ones); 'error' is retried.
FINISHED = ("ok", "failed")
RETRIED = ("error",)


class SweepError(ValueError):
    """A usage error: a bad sweep file, or a result directory of another study."""


@dataclass(frozen=True)
class ExecutorSpec:
    """Where the points run.

    workers : int, optional
        Local Dask worker processes (default: the CPUs this process may use);
        0 runs every point in this process, one after the other.
    scheduler : str, optional
        Address of a running Dask scheduler ('tcp://host:port'); overrides ``workers``.
    """

    workers: int = None
    scheduler: str = None

    def describe(self):
        if self.scheduler:
            return f"Dask scheduler {self.scheduler}"
        n = self.n_workers()
        return "this process (sequential)" if n == 0 else \
            f"local Dask cluster of {n} worker process{'es' if n != 1 else ''}"

    def n_workers(self):
        if self.workers is not None:
            return int(self.workers)
        try:
            return len(os.sched_getaffinity(0))
        except AttributeError:
            return os.cpu_count() or 1


@dataclass(frozen=True)
class Job:
    """One point: its key (the CSV text of its axis values) and the task's arguments."""

    key: tuple
    args: tuple


def _one_line(text):
    return " | ".join(line.strip() for line in str(text).splitlines() if line.strip())


def guarded(task, package, *args):
    """Run ``task(package, *args)``; return (status, message, results) and never raise."""
    try:
        results = task(package, *args)
    except Exception as exc:  # the point failed; the sweep goes on
        from .fmu import SimulationError
        text = str(exc) if isinstance(exc, (SimulationError, ValueError)) \
            else f"{type(exc).__name__}: {exc}"
        return "failed", _one_line(text), {}
    results = dict(results)
    status = results.pop("_status", "ok")
    message = _one_line(results.pop("_message", ""))
    return status, message, results


# ---------------------------------------------------------------------------
# the CSV of a study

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
        self.header = self.key_columns + [f"{n} [{u}]" if u else n for n, u in result_columns] \
            + ["status", "message"]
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
        from . import __version__
        doc = {"manifest": self.manifest, "drillsim": __version__, "columns": self.header,
               "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        self.manifest_path.write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")

    def _check_manifest(self):
        hint = "use another --out directory, or --restart to discard the earlier results"
        if not self.manifest_path.exists():
            raise SweepError(f"{self.path} exists but {self.manifest_path.name} does not, so it "
                             f"cannot be resumed safely; {hint}")
        try:
            old = json.loads(self.manifest_path.read_text())["manifest"]
        except (ValueError, KeyError) as exc:
            raise SweepError(f"{self.manifest_path}: unreadable ({exc}); {hint}") from None
        new = json.loads(json.dumps(self.manifest))  # the JSON view of the new one
        if old != new:
            diff = [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]
            raise SweepError(f"{self.path} holds results of a different study (changed: "
                             f"{', '.join(diff)}); {hint}")

    def _read(self):
        raw = self.path.read_bytes()
        if not raw.endswith(b"\n"):  # a run killed in mid-write: drop the partial row
            cut = raw.rfind(b"\n") + 1
            with open(self.path, "r+b") as f:
                f.truncate(cut)
            raw = raw[:cut]
        rows = list(csv.reader(io.StringIO(raw.decode("utf-8"), newline="")))
        if not rows or rows[0] != self.header:
            raise SweepError(f"{self.path}: its columns differ from this study's "
                             f"({len(rows[0]) if rows else 0} vs {len(self.header)}); use another "
                             "--out directory, or --restart to discard the earlier results")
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
        row = list(key) + [_text(results.get(n, float("nan"))) for n in self.result_names] \
            + [status, _one_line(message)]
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


# ---------------------------------------------------------------------------
# executors

class _Sequential:
    def __init__(self, package):
        self.package = package

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def describe(self):
        return "this process (sequential)"

    def imap_unordered(self, task, jobs):
        for job in jobs:
            yield job, guarded(task, self.package, *job.args)


def _drillsim_version():
    """Runs on each worker: the modules a point needs must import there (and are then
    imported, so the first point does not pay for it)."""
    import importlib
    import drillsim
    for name in ("sweep_worker", "sweep_exec", "sweep", "critical_speed", "bifurcation"):
        importlib.import_module(f"drillsim.{name}")
    import fmpy.fmi2  # noqa: F401
    import fmpy.model_description  # noqa: F401
    return drillsim.__version__


class _Dask:
    def __init__(self, spec, package, connect_timeout=30.0):
        self.spec = spec
        self.package = package
        self.connect_timeout = connect_timeout
        self.cluster = self.client = None
        self.futures = {}

    def __enter__(self):
        from distributed import Client, LocalCluster
        try:
            if self.spec.scheduler:
                self.client = Client(self.spec.scheduler, timeout=self.connect_timeout)
                self.client.wait_for_workers(1, timeout=self.connect_timeout)
            else:
                n = self.spec.n_workers()
                self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                            dashboard_address=None, silence_logs=logging.ERROR)
                self.client = Client(self.cluster)
        except Exception:
            self.__exit__(None, None, None)
            raise
        self._check_workers()
        self.package_future = self.client.scatter(self.package, broadcast=True, hash=True)
        self.run_id = uuid.uuid4().hex[:8]
        return self

    def _check_workers(self):
        from . import __version__
        try:
            versions = self.client.run(_drillsim_version)
        except Exception as exc:
            raise RuntimeError(f"the Dask workers cannot run drillsim ({type(exc).__name__}: "
                               f"{exc}); install drillsim {__version__} in the workers' "
                               "environment") from None
        other = {w: v for w, v in versions.items() if v != __version__}
        if other:
            raise RuntimeError(f"Dask workers run other drillsim versions than {__version__}: "
                               + ", ".join(f"{w}: {v}" for w, v in other.items()))

    def describe(self):
        n = len(self.client.nthreads())
        threads = sum(self.client.nthreads().values())
        where = self.spec.scheduler or "local cluster"
        return f"Dask ({where}): {n} worker{'s' if n != 1 else ''}, {threads} thread" \
               f"{'s' if threads != 1 else ''}"

    def __exit__(self, *exc):
        try:
            if self.futures and self.client is not None:
                self.client.cancel(list(self.futures))
        except Exception:
            pass
        self.futures = {}
        for closer in (self.client, self.cluster):
            if closer is not None:
                try:
                    closer.close()
                except Exception:
                    pass
        self.client = self.cluster = None
        return False

    def imap_unordered(self, task, jobs):
        from distributed import KilledWorker, as_completed
        threads = max(1, sum(self.client.nthreads().values()))
        # enough queued work to hide the scheduler's round trip, few futures for huge sweeps
        window = max(4, 4 * threads)
        pending = iter(enumerate(jobs))
        done = as_completed()

        def submit_next():
            try:
                i, job = next(pending)
            except StopIteration:
                return
            fut = self.client.submit(guarded, task, self.package_future, *job.args,
                                     key=f"drillsim-{self.run_id}-{i}", pure=False, retries=1)
            self.futures[fut] = job
            done.add(fut)

        for _ in range(window):
            submit_next()
        for fut in done:
            job = self.futures.pop(fut)
            try:
                outcome = fut.result()
            except KilledWorker as exc:  # this point took down every worker that ran it
                outcome = ("failed", f"the worker process died running this point (did the "
                           f"FMU crash?): KilledWorker: {exc}", {})
            except Exception as exc:  # a worker or the scheduler went away, ...
                outcome = ("error", f"{type(exc).__name__}: {exc}", {})
            fut.release()
            yield job, outcome
            submit_next()


def open_executor(spec, package):
    """A context manager for ``spec`` whose ``imap_unordered(task, jobs)`` yields (job, outcome)."""
    if spec.scheduler is None and spec.n_workers() == 0:
        return _Sequential(package)
    return _Dask(spec, package)


# ---------------------------------------------------------------------------

def run_jobs(task, jobs, package, store, executor, progress=True, restart=False,
             retry_failed=False, max_points=None, desc="sweep"):
    """Run the unfinished ``jobs`` and write their rows to ``store``.

    Returns the summary dict described in :func:`drillsim.sweep.run_sweep`.
    """
    store.open(restart=restart)
    t0 = time.perf_counter()
    todo = [j for j in jobs if not store.finished(j.key, retry_failed)]
    if max_points is not None:
        todo = todo[:max(0, int(max_points))]
    keys = [j.key for j in jobs]
    counts = {"new": 0}
    where = executor.describe()
    t_ready = t_last = None
    bar = None
    try:
        if todo:
            from tqdm import tqdm
            failed = sum(1 for k in keys if store.status(k) == "failed" and
                         store.finished(k, retry_failed))
            with open_executor(executor, package) as ex:
                where = ex.describe()
                t_ready = time.perf_counter()
                bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc=desc, unit="pt",
                           disable=not progress, file=sys.stderr, dynamic_ncols=True,
                           smoothing=0.1)
                bar.set_postfix_str(f"failed {failed}")
                for job, (status, message, results) in ex.imap_unordered(task, todo):
                    store.write(job.key, status, message, results)
                    counts["new"] += 1
                    if status in ("failed", "error"):
                        failed += 1
                        bar.set_postfix_str(f"failed {failed}", refresh=False)
                    bar.update(1)
                    t_last = time.perf_counter()
        store.finalize(keys)
    finally:
        if bar is not None:
            bar.close()
        store.close()
    t_end = time.perf_counter()
    seconds = t_end - t0
    # from the executor being ready to the last result (its shutdown left out)
    run_seconds = t_last - t_ready if t_last is not None else 0.0
    statuses = [store.status(k) for k in keys]
    summary = {"csv": store.path, "points": len(jobs), "where": where,
               "done": sum(1 for k in keys if store.finished(k)),
               "ok": statuses.count("ok"), "failed": statuses.count("failed"),
               "error": statuses.count("error"),
               "other": sum(1 for s in statuses if s not in (None, "ok", "failed", "error")),
               "new": counts["new"], "seconds": seconds,
               "startup_seconds": (t_ready - t0) if t_ready is not None else 0.0,
               "run_seconds": run_seconds,
               "points_per_minute": 60.0 * counts["new"] / seconds if seconds > 0 else float("nan"),
               "run_points_per_minute": 60.0 * counts["new"] / run_seconds if run_seconds > 0
               else float("nan")}
    return summary
