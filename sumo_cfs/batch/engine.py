"""Running a sweep: every run in its own process, on a local pool or a dask cluster; resume; summary.

The batch folder ``DIR``::

    DIR/sweep.yaml          the sweep file, copied
    DIR/batch.json          the expanded runs (id, overrides, resolved config): what --resume checks
    DIR/runs/<run id>/      each run's results, as ``sumo_cfs run`` writes them (atomically)
    DIR/logs/<run id>.log   the stderr of a run that failed (removed when it later succeeds)
    DIR/summary.csv         one row per run (:class:`~sumo_cfs.batch.folder.Summary`), rewritten each run
    DIR/summary_median.csv  per sweep point, the median over the seeds (written at the end)

A run is complete iff ``DIR/runs/<run id>/`` matches its ``manifest.json`` (every file's size and
SHA-256) and the manifest's config hash is that of the run's resolved config in batch.json: the run
writer renames its partial folder into place only at the very end, so a killed worker leaves only
``<run id>.partial/``, and ``--resume`` re-runs (one line on stderr each) a folder that was damaged,
or written by another command, since.

Execution. :func:`run_task` starts ``python -m sumo_cfs.batch.worker`` for one run and waits for it
(with the sweep's ``timeout_s``), so libsumo's one-simulation-per-process limit and SUMO crashes
stay inside that process. The same function is what a local ``ThreadPoolExecutor`` (one thread per
concurrent run, default ``os.cpu_count()``) and a dask ``distributed`` cluster (``--scheduler``)
execute; with a cluster its workers must see the same file system paths (a shared folder) and have
this package installed. Worker processes get one BLAS/OpenMP thread each unless the environment
says otherwise, so N concurrent runs use N cores.

Dying together. The kernel kills a worker when the process that started it dies, SIGKILL included
(:func:`~sumo_cfs.batch.worker.die_with_parent`); workers stay in the batch's process group, so a
terminal's Ctrl-C reaches them too. On SIGINT or SIGTERM (:class:`BatchTerminated`) the batch stops
submitting, terminates its workers (SIGKILL after :data:`STOP_GRACE_S`), removes their partial
folders and rewrites the summary: complete runs ok, the rest pending (a dask cluster's tasks are
only cancelled). The live batch holds ``DIR/.lock`` (``flock``, dropped by the kernel when its
holder dies), so a second batch on the folder, ``--resume`` included, is refused.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from ..results.batch_plot import median_table
from ..results.manifest import verify
from .folder import (
    FAILED,
    OK,
    PENDING,
    TIMEOUT,
    Summary,
    clear_partials,
    complete_row,
    expected_hash,
    prepare,
    read_row,
)
from .lock import BatchError
from .sweep import Run, Sweep
from .worker import ERROR_MARK, PARENT_ENV

THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
CONNECT_TIMEOUT_S = 10
KEEP_STDERR = 20_000  # characters of a failed run's stderr kept for its log
STOP_GRACE_S = 5.0  # an interrupted batch's workers: SIGTERM, then SIGKILL after this
WAKE_S = 0.1  # the local pool's main thread: longest wait between looks at pending signals


class BatchTerminated(SystemExit):
    """The batch got SIGTERM and has stopped (summary rewritten). A ``SystemExit`` with status 143,
    so that a caller that does not catch it ends as SIGTERM would, without a traceback."""

    def __init__(self) -> None:
        super().__init__(128 + signal.SIGTERM)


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


def _reason(stderr: str) -> str:
    """The worker's own failure line if it wrote one, else the last line of stderr."""
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    own = [ln for ln in lines if ln.startswith(ERROR_MARK)]
    if own:
        return own[-1].removeprefix(ERROR_MARK)
    return lines[-1] if lines else ""


class WorkerProcs:
    """The live worker processes of one local batch, so that an interrupted batch can end them."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._live: set[subprocess.Popen] = set()
        self._stopped = False

    def start(self, cmd: list[str], env: dict) -> subprocess.Popen | None:
        """A started worker, or None once :meth:`stop` was called (the batch is stopping)."""
        with self._lock:
            if self._stopped:
                return None
            proc = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            self._live.add(proc)
            return proc

    def forget(self, proc: subprocess.Popen) -> None:
        with self._lock:
            self._live.discard(proc)

    def stop(self, grace_s: float = STOP_GRACE_S) -> None:
        """Start no more workers; SIGTERM the live ones, SIGKILL those left after ``grace_s``."""
        with self._lock:
            self._stopped = True
            live = list(self._live)
        for proc in live:
            proc.terminate()
        deadline = time.monotonic() + grace_s
        for proc in live:
            try:
                proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()


def run_task(base: str, out_dir: str, overrides_json: str, timeout_s: float | None,
             config_sha256: str | None = None, procs: WorkerProcs | None = None) -> dict:
    """Run one simulation in a new process and wait for it; never raises for a failed run.

    Returns ``status`` (ok / failed / timeout; pending if ``procs`` is stopped, nothing run),
    ``error`` (one line), ``row`` (the run's summary row, for an ok run), ``stderr`` (its tail, for
    a failed run), ``returncode`` and ``wall_s``. A complete run folder (its manifest verified,
    of the config ``config_sha256``) is ok whatever the worker did (it may have lost a race with
    another process that completed it). ``procs``: the local batch's registry; a dask worker runs
    this without one.
    """
    cmd = [sys.executable, "-m", "sumo_cfs.batch.worker", base, out_dir, overrides_json]
    env = dict(os.environ)
    for var in THREAD_VARS:
        env.setdefault(var, "1")
    env[PARENT_ENV] = str(os.getpid())
    procs = procs or WorkerProcs()
    t0 = time.perf_counter()
    proc = procs.start(cmd, env)
    if proc is None:
        return {"status": PENDING, "error": "", "row": None, "stderr": "", "returncode": None,
                "wall_s": ""}
    timed_out = False
    try:
        _, stderr = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        timed_out = True
        proc.kill()
        _, stderr = proc.communicate()
    finally:
        if proc.returncode is None:  # an error in the wait itself: leave no worker behind
            proc.kill()
            proc.wait()
        procs.forget(proc)
    wall = round(time.perf_counter() - t0, 3)
    row = complete_row(Path(out_dir), config_sha256)
    if row is not None:
        return {"status": OK, "error": "", "row": row, "stderr": "", "returncode": proc.returncode,
                "wall_s": wall}
    if timed_out:
        shutil.rmtree(out_dir + ".partial", ignore_errors=True)
        return {"status": TIMEOUT, "error": f"timed out after {timeout_s:g} s", "row": None,
                "stderr": stderr[-KEEP_STDERR:], "returncode": None, "wall_s": wall}
    last = _reason(stderr)
    if proc.returncode < 0:
        try:
            name = signal.Signals(-proc.returncode).name
        except ValueError:
            name = f"signal {-proc.returncode}"
        error = f"killed by {name}" + (f": {last}" if last else "")
    elif proc.returncode == 0:
        error = f"the worker's run folder is not complete: {verify(Path(out_dir), config_sha256)}"
    else:
        error = last or f"exit status {proc.returncode}"
    return {"status": FAILED, "error": error, "row": None, "stderr": stderr[-KEEP_STDERR:],
            "returncode": proc.returncode, "wall_s": wall}


def _failure(exc: BaseException) -> dict:
    """An executor-side failure (a dask worker lost, say) as a run outcome."""
    msg = str(exc).strip().splitlines()
    return {"status": FAILED, "error": f"{type(exc).__name__}: {msg[-1] if msg else ''}".rstrip(": "),
            "row": None, "stderr": "", "returncode": None, "wall_s": ""}


Jobs = list[tuple[Run, tuple]]


def _local(jobs: Jobs, workers: int) -> Iterator[tuple[Run, dict]]:
    """Outcomes as runs end. The main thread waits in slices of :data:`WAKE_S`: CPython runs a
    signal's handler in the main thread, and a signal the kernel gave another thread (any thread
    may get a process's signal) would otherwise wait until the next run ends."""
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="sumo_cfs-batch")
    procs = WorkerProcs()
    try:
        futures = {pool.submit(run_task, *args, procs=procs): run for run, args in jobs}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, timeout=WAKE_S, return_when=FIRST_COMPLETED)
            for f in sorted(done, key=lambda f: futures[f].id):
                try:
                    yield futures[f], f.result()
                except Exception as exc:  # noqa: BLE001 (a run's failure is recorded, the batch goes on)
                    yield futures[f], _failure(exc)
    finally:  # on an interrupt too: end the running workers before waiting for their threads
        procs.stop()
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


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """In the main thread, SIGTERM raises :class:`BatchTerminated` (once: a second one while the
    batch stops is ignored, so the stop is not cut short)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []

    def handler(signum: int, frame) -> None:
        if not got:
            got.append(signum)
            raise BatchTerminated

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old if old is not None else signal.SIG_DFL)


def run_batch(sweep: Sweep, out: Path, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, progress: bool = True,
              on_done: Callable[[Run, dict], None] | None = None) -> BatchResult:
    """Run every run of ``sweep`` not complete yet into ``out``; see the module docstring.

    ``workers``: concurrent runs on the local pool (default ``os.cpu_count()``); ``scheduler``: a
    dask scheduler's address instead. ``resume``: skip complete runs of the same sweep in ``out``.
    ``progress``: a tqdm bar on stderr if it is a terminal; ``on_done(run, outcome)`` is called
    after each run (the outcome as :func:`run_task` returns it). Raises :class:`BatchError` for bad
    input (nothing has run then), including a folder another batch is running in. KeyboardInterrupt
    and :class:`BatchTerminated` (SIGTERM) leave a valid summary: complete runs ok, unfinished
    ones pending.
    """
    out = Path(out).resolve()
    client = connect(scheduler) if scheduler else None
    try:
        lock = prepare(sweep, out, resume)
        try:
            with _sigterm_raises():
                return _execute(sweep, out, workers, client, resume, progress, on_done)
        finally:
            os.close(lock)
    finally:
        if client is not None:
            client.close()


def _execute(sweep: Sweep, out: Path, workers: int | None, client, resume: bool, progress: bool,
             on_done: Callable[[Run, dict], None] | None) -> BatchResult:
    """The body of :func:`run_batch`, in a prepared and locked ``out``."""
    from tqdm import tqdm

    summary = Summary(out / "summary.csv", sweep)
    skipped = 0
    todo = []
    for run in sweep.runs:
        folder = out / "runs" / run.id
        why = verify(folder, expected_hash(run)) if resume else "not resumed"
        if why is None:
            summary.set(run, OK, "", read_row(folder / "summary.csv"))
            skipped += 1
        else:
            if resume and folder.exists():
                print(f"sumo_cfs: rerunning {run.id}: {why}", file=sys.stderr)
            todo.append(run)
    summary.write()
    jobs = [(run, (str(sweep.base), str(out / "runs" / run.id), json.dumps(run.overrides),
                   sweep.timeout_s, expected_hash(run))) for run in todo]
    if client is not None:
        results = _distributed(jobs, client)
    else:
        results = _local(jobs, workers or os.cpu_count() or 1)
    bar = tqdm(total=len(todo), unit="run", desc=sweep.name, file=sys.stderr,
               disable=not progress or not sys.stderr.isatty())
    ok = failed = 0
    try:
        bar.set_postfix(failed=0)
        with contextlib.closing(results):  # closing stops the local workers still running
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
    except (KeyboardInterrupt, BatchTerminated):
        for run in todo:  # a run that completed as the batch stopped is ok, not pending
            row = complete_row(out / "runs" / run.id, expected_hash(run))
            if row is not None:
                summary.set(run, OK, "", row)
        if client is None:  # the local workers are gone; a cluster's may still write theirs
            clear_partials(out)
        summary.write()
        raise
    finally:
        bar.close()
    if ok + skipped:
        median_table(out)
    return BatchResult(len(sweep.runs), ok, failed, skipped, out / "summary.csv")
