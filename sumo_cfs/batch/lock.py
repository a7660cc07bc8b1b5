"""A batch folder's lock: ``DIR/.lock``, held (``flock``) by the live batch, which writes its pid
into it. The kernel drops the lock when its holder dies, so a stale lock (a killed batch's) is
simply taken by the next batch. ``sumo_cfs run`` and :func:`sumo_cfs.run` refuse to write into a
folder inside a batch folder whose lock is held: that run would pass for one of the batch's."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

LOCK = ".lock"
BATCH_FILE = "batch.json"  # marks a batch folder


class BatchError(Exception):
    """Bad input for a batch (a used output folder, an unreachable scheduler): one line."""


def _pid(fd: int) -> str:
    pid = os.pread(fd, 32, 0).decode(errors="replace").strip()
    return f" (pid {pid})" if pid.isdigit() else ""


def lock_batch(out: Path) -> int:
    """Lock ``out/.lock`` and return its descriptor (closing it unlocks); :class:`BatchError` if
    another batch holds it. Never removed: that would let the next two batches lock two different
    files."""
    path = out / LOCK
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise BatchError(f"{path}: cannot create the batch's lock file: {exc.strerror}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        holder = _pid(fd)
        os.close(fd)
        if not isinstance(exc, BlockingIOError):
            raise BatchError(f"{path}: cannot lock: {exc.strerror}") from None
        raise BatchError(f"{out}: another batch is running in this folder{holder}; wait for it "
                         f"to end, or pass another --out") from None
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return fd


def live_batch(folder: Path) -> tuple[Path, str] | None:
    """The batch folder that ``folder`` is in (or is) and that a live batch holds, with the
    holder's pid as `` (pid N)``; None if there is none."""
    here = Path(os.path.abspath(folder))
    for parent in (here, *here.parents):
        try:  # a name too long or a folder not readable holds no batch
            if not (parent / LOCK).is_file() or not (parent / BATCH_FILE).is_file():
                continue
            fd = os.open(parent / LOCK, os.O_RDONLY)
        except OSError:
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return parent, _pid(fd)
        except OSError:
            continue
        finally:
            os.close(fd)
    return None


def refuse_live_batch(folder: Path) -> None:
    """:class:`~sumo_cfs.results.writer.OutputError` if ``folder`` is inside a live batch's
    folder (:func:`live_batch`)."""
    from ..results.writer import OutputError

    found = live_batch(folder)
    if found is not None:
        raise OutputError(f"{folder}: inside the folder of a running batch, {found[0]}"
                          f"{found[1]}; refusing to write there while it runs, give another --out")
