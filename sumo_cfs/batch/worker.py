"""One run of a batch in its own process: ``python -m sumo_cfs.batch.worker BASE OUT OVERRIDES_JSON``.

libsumo holds one simulation per process, and a SUMO crash must not take the batch with it, so the
batch engine starts this module once per run. It loads ``BASE`` with the overrides (a JSON object
of dotted keys), resolves its files and co-simulates it without a progress bar; the results go to
``OUT`` through the run writer (``OUT.partial/`` renamed to ``OUT/`` at the end, so
``OUT/summary.csv`` exists only for a complete run).

Exit status 0 with the summary line on stdout. A known failure writes one line starting with
:data:`ERROR_MARK` to stderr and exits with 2 (a config the overrides make invalid), 1 (the run
failed: a vehicle that cannot be placed, SUMO) or 3 (bad arguments); anything else leaves its
traceback, whose last line the engine records.

A worker dies with the process that started it (see :func:`die_with_parent`), so killing a batch
(SIGKILL included) leaves no orphan that goes on writing into the batch folder.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
import time
from pathlib import Path

ERROR_MARK = "sumo_cfs-worker: "  # starts the worker's own one-line failure reasons on stderr
PARENT_ENV = "SUMO_CFS_BATCH_PARENT"  # the pid of the process that started this worker
PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
POLL_PARENT_S = 0.5  # without prctl: how often the watchdog looks at the parent


def die_with_parent(parent: int) -> None:
    """Be killed (SIGKILL) as soon as process ``parent``, which started this one, is gone.

    Linux: ``prctl(PR_SET_PDEATHSIG, SIGKILL)``, set here at the start of the worker rather than in
    a ``preexec_fn`` (which runs Python between fork and exec, unsafe in the engine's threaded
    process). The kernel sends the signal when the *thread* that forked this process ends, not the
    process; that is sound here because that thread (a pool thread of the engine, or of a dask
    worker) blocks in waiting for this process until it has ended, so it can only end before it
    by the whole process dying. The signal needs no cooperation of this process (a run stuck in
    SUMO or OSQP, holding the GIL, dies too). A parent that died before the prctl (during the
    interpreter's start) is caught by comparing ``getppid()`` with ``parent`` right after it.
    Elsewhere a daemon thread polls ``getppid()``: a process whose parent died is re-parented.
    """
    if sys.platform.startswith("linux"):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
        if os.getppid() != parent:
            os.kill(os.getpid(), signal.SIGKILL)
        return
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True,
                     name="sumo_cfs-parent-watch").start()


def _watch_parent(parent: int, interval_s: float = POLL_PARENT_S) -> None:
    """Kill this process once its parent is no longer ``parent`` (it died: re-parented)."""
    while os.getppid() == parent:
        time.sleep(interval_s)
    os.kill(os.getpid(), signal.SIGKILL)


def _fail(message: str, status: int) -> int:
    print(f"{ERROR_MARK}{message}", file=sys.stderr)
    return status


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if os.environ.get(PARENT_ENV, "").isdigit():
        die_with_parent(int(os.environ[PARENT_ENV]))
    if len(args) != 3:
        return _fail("usage: python -m sumo_cfs.batch.worker BASE OUT OVERRIDES_JSON", 3)
    base, out, text = Path(args[0]), Path(args[1]), args[2]
    try:
        overrides = json.loads(text)
    except json.JSONDecodeError as exc:
        return _fail(f"overrides are not valid JSON: {exc}", 3)
    if not isinstance(overrides, dict):
        return _fail("overrides must be a JSON object of dotted keys", 3)

    from ..config import ConfigError
    from ..scenarios.files import load, resolve_files
    from ..scenarios.routes import ScenarioError
    from ..sim.cosim import run
    from ..sim.sumo.session import SumoError

    try:
        cfg, net = load(base, overrides)
        sumocfg, route_files = resolve_files(cfg, base)
    except ConfigError as exc:
        return _fail(f"config: {exc}", 2)
    try:
        summary = run(cfg, net, out, sumocfg=sumocfg, route_files=route_files)
    except ScenarioError as exc:
        return _fail(f"scenario: {exc}", 1)
    except SumoError as exc:
        return _fail(f"SUMO: {exc}", 1)
    print(summary.line())
    return 0


if __name__ == "__main__":
    sys.exit(main())
