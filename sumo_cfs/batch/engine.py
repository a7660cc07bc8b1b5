"""Running a sweep: every run in its own process, on a local pool or a dask cluster; resume; summary.

The batch folder ``DIR``::

    DIR/sweep.yaml          the sweep file, copied
    DIR/batch.json          the expanded runs (id, overrides, resolved config): what --resume checks
    DIR/runs/<run id>/      each run's results, as ``sumo_cfs run`` writes them (atomically)
    DIR/logs/<run id>.log   the stderr of a run that failed (removed when it later succeeds)
    DIR/summary.csv         one row per run (see :class:`_Summary`), rewritten after every run
    DIR/summary_median.csv  per sweep point, the median over the seeds (written at the end)

A run is complete iff ``DIR/runs/<run id>/summary.csv`` exists: the run writer renames its partial
folder into place only at the very end, so a killed worker leaves only ``<run id>.partial/``.

Execution. :func:`run_task` starts ``python -m sumo_cfs.batch.worker`` for one run and waits for it
(with the sweep's ``timeout_s``), so libsumo's one-simulation-per-process limit and SUMO crashes
stay inside that process. The same function is what a local ``ThreadPoolExecutor`` (one thread per
concurrent run, default ``os.cpu_count()``) and a dask ``distributed`` cluster (``--scheduler``)
execute; with a cluster its workers must see the same file system paths (a shared folder) and have
this package installed. Worker processes get one BLAS/OpenMP thread each unless the environment
says otherwise, so N concurrent runs use N cores.
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from ..results.batch_plot import median_table
from .sweep import Run, Sweep
from .worker import ERROR_MARK

OK, FAILED, TIMEOUT, PENDING = "ok", "failed", "timeout", "pending"
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
CONNECT_TIMEOUT_S = 10
KEEP_STDERR = 20_000  # characters of a failed run's stderr kept for its log


class BatchError(Exception):
    """Bad input for a batch (a used output folder, an unreachable scheduler): one line."""


@dataclass(frozen=True)
class BatchResult:
    total: int
    ok: int  # completed now
    failed: int  # failed or timed out now
    skipped: int  # complete before (--resume)
    summary: Path

    def line(self) -> str:
        return (f"{self.total} runs: ok {self.ok}, failed {self.failed}, skipped (resumed) "
                f"{self.skipped}; summary {self.summary}")


def _text(data: str | bytes | None) -> str:
    if data is None:
        return ""
    return data.decode(errors="replace") if isinstance(data, bytes) else data


def _reason(stderr: str) -> str:
    """The worker's own failure line if it wrote one, else the last line of stderr."""
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    own = [ln for ln in lines if ln.startswith(ERROR_MARK)]
    if own:
        return own[-1].removeprefix(ERROR_MARK)
    return lines[-1] if lines else ""


def _read_row(path: Path) -> dict:
    with open(path, newline="") as f:
        return next(csv.DictReader(f), {})


def run_task(base: str, out_dir: str, overrides_json: str, timeout_s: float | None) -> dict:
    """Run one simulation in a new process and wait for it; never raises for a failed run.

    Returns ``status`` (ok / failed / timeout), ``error`` (one line), ``row`` (the run's summary
    row, for an ok run), ``stderr`` (its tail, for a failed run), ``returncode`` and ``wall_s``.
    """
    cmd = [sys.executable, "-m", "sumo_cfs.batch.worker", base, out_dir, overrides_json]
    env = dict(os.environ)
    for var in THREAD_VARS:
        env.setdefault(var, "1")
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, env=env,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as exc:
        shutil.rmtree(out_dir + ".partial", ignore_errors=True)
        stderr = _text(exc.stderr)
        return {"status": TIMEOUT, "error": f"timed out after {timeout_s:g} s", "row": None,
                "stderr": stderr[-KEEP_STDERR:], "returncode": None,
                "wall_s": round(time.perf_counter() - t0, 3)}
    wall = round(time.perf_counter() - t0, 3)
    summary = Path(out_dir) / "summary.csv"
    if proc.returncode == 0 and summary.is_file():
        return {"status": OK, "error": "", "row": _read_row(summary), "stderr": "",
                "returncode": 0, "wall_s": wall}
    last = _reason(proc.stderr)
    if proc.returncode < 0:
        try:
            name = signal.Signals(-proc.returncode).name
        except ValueError:
            name = f"signal {-proc.returncode}"
        error = f"killed by {name}" + (f": {last}" if last else "")
    elif proc.returncode == 0:
        error = "the worker ended without writing summary.csv"
    else:
        error = last or f"exit status {proc.returncode}"
    return {"status": FAILED, "error": error, "row": None, "stderr": proc.stderr[-KEEP_STDERR:],
            "returncode": proc.returncode, "wall_s": wall}


def _failure(exc: BaseException) -> dict:
    """An executor-side failure (a dask worker lost, say) as a run outcome."""
    msg = str(exc).strip().splitlines()
    return {"status": FAILED, "error": f"{type(exc).__name__}: {msg[-1] if msg else ''}".rstrip(": "),
            "row": None, "stderr": "", "returncode": None, "wall_s": ""}


Jobs = list[tuple[Run, tuple]]


def _local(jobs: Jobs, workers: int) -> Iterator[tuple[Run, dict]]:
    from concurrent.futures import ThreadPoolExecutor, as_completed

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sumo_cfs-batch")
    try:
        futures = {pool.submit(run_task, *args): run for run, args in jobs}
        for f in as_completed(futures):
            try:
                yield futures[f], f.result()
            except Exception as exc:  # noqa: BLE001 (a run's failure is recorded, the batch goes on)
                yield futures[f], _failure(exc)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def connect(address: str):
    """A ``distributed.Client`` of the scheduler at ``address``, or :class:`BatchError`."""
    try:
        from distributed import Client
    except ImportError:
        raise BatchError("--scheduler needs the distributed package (pip install distributed)") \
            from None
    try:
        return Client(address, timeout=CONNECT_TIMEOUT_S)
    except Exception as exc:  # noqa: BLE001 (any way of not connecting is bad input)
        detail = str(exc).strip().splitlines()
        raise BatchError(f"--scheduler {address}: cannot connect"
                         + (f": {detail[0]}" if detail else "")) from None


def _distributed(jobs: Jobs, client) -> Iterator[tuple[Run, dict]]:
    from distributed import as_completed

    futures: dict = {}
    try:
        for run, args in jobs:
            fut = client.submit(run_task, *args, pure=False)
            futures[fut.key] = (fut, run)
        for fut in as_completed([f for f, _ in futures.values()]):
            run = futures[fut.key][1]
            try:
                yield run, fut.result()
            except Exception as exc:  # noqa: BLE001 (a lost worker fails that run only)
                yield run, _failure(exc)
    finally:
        with contextlib.suppress(Exception):
            client.cancel([f for f, _ in futures.values()])


class _Summary:
    """``DIR/summary.csv``: ``run_id``, ``status``, ``error``, every swept key (its value in the
    run's resolved config), then the union of the runs' own summary columns in order of first
    appearance (run order); a value a run lacks is empty. Status is ok, failed, timeout or pending
    (not run yet: the batch was interrupted). Rewritten whole and atomically after every run."""

    def __init__(self, path: Path, sweep: Sweep) -> None:
        self.path, self.sweep = path, sweep
        self.state = {r.id: (PENDING, "", {}) for r in sweep.runs}

    def set(self, run: Run, status: str, error: str, row: dict | None) -> None:
        self.state[run.id] = (status, error, row or {})

    @staticmethod
    def _cell(value) -> str:
        if value is None:
            return ""
        if isinstance(value, dict | list):
            return json.dumps(value, separators=(",", ":"))
        return str(value)

    def write(self) -> None:
        head = ["run_id", "status", "error", *self.sweep.swept]
        cols = list(head)
        for _, _, row in self.state.values():
            cols += [c for c in row if c not in cols]
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=cols, restval="", extrasaction="ignore")
            w.writeheader()
            for run in self.sweep.runs:
                status, error, row = self.state[run.id]
                swept = {k: self._cell(run.values.get(k)) for k in self.sweep.swept}
                w.writerow({**row, **swept, "run_id": run.id, "status": status, "error": error})
        os.replace(tmp, self.path)


def _manifest(sweep: Sweep) -> dict:
    return {"format": 1, "sweep": str(sweep.path.resolve()), "base": str(sweep.base),
            "quick": sweep.quick, "timeout_s": sweep.timeout_s, "swept": sweep.swept,
            "runs": [{"id": r.id, "overrides": r.overrides, "config": r.config} for r in sweep.runs]}


def _same_runs(old: dict, new: dict) -> bool:
    def key(m: dict) -> list:
        return [(r.get("id"), r.get("config")) for r in m.get("runs", [])]

    return key(json.loads(json.dumps(old))) == key(json.loads(json.dumps(new)))


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def complete(out: Path, run: Run) -> bool:
    return (out / "runs" / run.id / "summary.csv").is_file()


def _prepare(sweep: Sweep, out: Path, resume: bool) -> None:
    """Check that ``out`` is free (or, with ``resume``, holds this very sweep); clear stale
    partial run folders; write sweep.yaml and batch.json."""
    if out.exists() and not out.is_dir():
        raise BatchError(f"{out}: exists and is not a folder")
    manifest = _manifest(sweep)
    mpath = out / "batch.json"
    used = mpath.is_file() or (out / "summary.csv").is_file() or (out / "sweep.yaml").is_file()
    if used:
        try:
            old = json.loads(mpath.read_text()) if mpath.is_file() else None
        except (OSError, json.JSONDecodeError):
            old = None
        if old is None:
            raise BatchError(f"{out}: already holds other results (summary.csv or sweep.yaml); "
                             f"pass another --out")
        if not _same_runs(old, manifest):
            raise BatchError(f"{out}: holds the batch of a different sweep (its runs or their "
                             f"configs differ from {sweep.path}'s); pass another --out")
        if not resume:
            done = sum(complete(out, r) for r in sweep.runs)
            raise BatchError(f"{out}: already holds this sweep's batch ({done} of "
                             f"{len(sweep.runs)} runs complete); pass --resume to complete it, or "
                             f"another --out")
    runs = out / "runs"
    try:
        runs.mkdir(parents=True, exist_ok=True)
        (out / "logs").mkdir(exist_ok=True)
    except OSError as exc:
        raise BatchError(f"{out}: cannot create the batch folder: {exc.strerror}") from None
    for stale in [*runs.glob("*.partial"), *runs.glob("*.old")]:
        shutil.rmtree(stale, ignore_errors=True)
    _write_atomic(mpath, json.dumps(manifest, indent=1) + "\n")  # first: it marks the folder
    _write_atomic(out / "sweep.yaml", sweep.text)


def run_batch(sweep: Sweep, out: Path, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, progress: bool = True,
              on_done: Callable[[Run, dict], None] | None = None) -> BatchResult:
    """Run every run of ``sweep`` not complete yet into ``out``; see the module docstring.

    ``workers``: concurrent runs on the local pool (default ``os.cpu_count()``); ``scheduler``: a
    dask scheduler's address instead. ``resume``: skip complete runs of the same sweep in ``out``.
    ``progress``: a tqdm bar on stderr if it is a terminal; ``on_done(run, outcome)`` is called
    after each run (the outcome as :func:`run_task` returns it). Raises :class:`BatchError` for bad input
    (nothing has run then); KeyboardInterrupt leaves a valid summary (unfinished runs pending).
    """
    from tqdm import tqdm

    out = Path(out).resolve()
    client = connect(scheduler) if scheduler else None
    try:
        _prepare(sweep, out, resume)
    except BaseException:
        if client is not None:
            client.close()
        raise
    summary = _Summary(out / "summary.csv", sweep)
    skipped = 0
    todo = []
    for run in sweep.runs:
        if resume and complete(out, run):
            summary.set(run, OK, "", _read_row(out / "runs" / run.id / "summary.csv"))
            skipped += 1
        else:
            todo.append(run)
    summary.write()
    jobs = [(run, (str(sweep.base), str(out / "runs" / run.id), json.dumps(run.overrides),
                   sweep.timeout_s)) for run in todo]
    if client is not None:
        results = _distributed(jobs, client)
    else:
        results = _local(jobs, workers or os.cpu_count() or 1)
    bar = tqdm(total=len(todo), unit="run", desc=sweep.name, file=sys.stderr,
               disable=not progress or not sys.stderr.isatty())
    ok = failed = 0
    try:
        bar.set_postfix(failed=0)
        with contextlib.closing(results):
            for run, res in results:
                summary.set(run, res["status"], res["error"], res["row"])
                summary.write()
                log = out / "logs" / f"{run.id}.log"
                if res["status"] == OK:
                    ok += 1
                    log.unlink(missing_ok=True)
                else:
                    failed += 1
                    log.write_text(f"{res['error']}\n\n{res['stderr']}")
                bar.update(1)
                bar.set_postfix(failed=failed)
                if on_done:
                    on_done(run, res)
    finally:
        bar.close()
        if client is not None:  # also when no run was left to submit
            client.close()
    if ok + skipped:
        median_table(out)
    return BatchResult(len(sweep.runs), ok, failed, skipped, out / "summary.csv")
