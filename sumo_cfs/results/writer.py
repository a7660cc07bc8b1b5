"""A run's output folder, written so that an interrupted run never leaves files that look complete,
and so that no folder but an earlier run's is ever replaced.

Everything goes to ``<out>.partial/`` first; :meth:`RunWriter.commit` renames it to ``<out>/``
(replacing an older result), so ``<out>/summary.csv`` exists only for a finished run, and its
``manifest.json`` (:mod:`~sumo_cfs.results.manifest`) says which files make it up. A failed or
interrupted run removes its partial folder and leaves an older complete result untouched.

Every folder the writer makes carries the marker file :data:`MARKER`. ``<out>`` (and a left-over
``<out>.partial``) may be replaced only if it is absent, empty, or carries the marker: any other
folder is the user's, and :func:`check_out` refuses it. Nothing else next to ``<out>`` is touched.
An I/O failure is an :class:`OutputError`, one line naming the path.
"""

from __future__ import annotations

import contextlib
import csv
import math
import os
import shutil
import uuid
from collections.abc import Iterable, Sequence
from pathlib import Path
from types import TracebackType

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ..interrupt import deferred
from ..yaml_input import ConfigError
from .manifest import MANIFEST, MARKER, write_manifest

CHUNK_ROWS = 50_000  # rows given as columns are buffered and written this many at a time

TABLES: dict[str, tuple[str, ...]] = {
    "trajectories": ("time", "vehicle_id", "controlled", "x", "y", "speed", "heading", "lane_id",
                     "accel", "steer"),
    "plans": ("time", "vehicle_id", "h", "x", "y"),
    "planner": ("time", "vehicle_id", "status", "fallback", "cfs_iterations", "osqp_iterations",
                "planning_ms", "solver_ms", "active_constraints", "neighbours", "plan_change",
                "deadlock_state", "v_des", "objective"),
    "events": ("time", "kind", "vehicle_id", "other_id", "detail"),
}


_EXACT = 2.0**30  # below this, x * 1e4 is within 6e-8 of the exact product


@njit(cache=True)
def _round4_fast(x: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """Into ``out``: ``round(x, 4)`` where the scaled value is not within 1e-6 of a half (then the
    nearest integer k of the exact ``x 10^4`` is that of the rounded product, and ``k / 1e4`` is the
    double nearest to ``k 10^-4``, as CPython's correctly rounded ``round`` gives); NaN elsewhere."""
    for i in range(len(x)):
        y = x[i] * 1e4
        if not abs(y) < _EXACT:
            out[i] = np.nan
            continue
        fl = np.floor(y)
        f = y - fl
        if abs(f - 0.5) <= 1e-6:
            out[i] = np.nan
            continue
        k = fl + 1.0 if f > 0.5 else fl
        out[i] = k / 1e4 if k != 0.0 else math.copysign(0.0, x[i])


def round4(values: Sequence[float]) -> list[float]:
    """``[round(v, 4) for v in values]`` (bit for bit), compiled: a Python ``round`` of a float
    costs 0.5 us, three of them per planner row; the values near a half and the non-finite ones
    are left to Python's."""
    x = np.asarray(values, dtype=float)
    out = np.empty(len(x))
    _round4_fast(x, out)
    res = out.tolist()
    for i in np.flatnonzero(np.isnan(out)).tolist():
        res[i] = round(float(x[i]), 4)
    return res


_PLAIN = frozenset((str, float, int, bool))  # written as their str() (a float's is its repr)


def csv_text(cols: Sequence[Sequence]) -> str | None:
    """The text the csv module writes for the rows given as ``cols`` (lists of equal length):
    ``str()`` of each value (a float's is its repr), ``,`` apart, ``\\r\\n`` ended; one %-format
    per row, a third less time than the csv module (whose cost is in the floats' repr). None (the
    csv module writes them) when a value is not exactly a str, float, int or bool (a numpy scalar,
    None) or when a field would be quoted (a ``,``, ``"``, ``\\r`` or ``\\n`` in it)."""
    if len(cols) < 2 or any(not _PLAIN.issuperset(map(type, c)) for c in cols):
        return None
    n, k = len(cols[0]), len(cols)
    text = "".join(map((",".join(["%s"] * k) + "\r\n").__mod__, zip(*cols, strict=True)))
    if text.count(",") != n * (k - 1) or '"' in text or text.count("\n") != n or text.count("\r") != n:
        return None
    return text


class OutputError(Exception):
    """The output cannot be written: one line naming the path. ``during_run``: it failed after the
    run started (exit status 1), not before (2)."""

    def __init__(self, message: str, during_run: bool = False) -> None:
        super().__init__(message)
        self.during_run = during_run


def _reason(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def _replaceable(folder: Path) -> bool:
    """Absent, an empty folder, or one this writer made (it carries the marker)."""
    if not folder.exists() and not folder.is_symlink():
        return True
    if folder.is_symlink() or not folder.is_dir():
        return False
    return (folder / MARKER).is_file() or not any(folder.iterdir())


def check_out_argument(out: object) -> None:
    """Refuse an API caller's ``out`` that is no path (:class:`ConfigError`, one line)."""
    if out is not None and not isinstance(out, str | os.PathLike):
        raise ConfigError(f"out={out!r}: expected a folder's path (a str or Path), "
                          f"got {type(out).__name__}")


def check_out(out: Path) -> None:
    """Refuse an output folder that a run may not write to or replace (:class:`OutputError`)."""
    shown = str(out) or '""'
    absolute = Path(os.path.abspath(out)) if str(out) else None
    if absolute is None or absolute.name in ("", ".", "..") or absolute == Path.cwd() or \
            absolute in Path.cwd().parents:
        raise OutputError(f"--out {shown}: give a folder for the run's files, not the current "
                          "folder, one above it or the root")
    for name in (*absolute.parts, absolute.name + ".partial"):
        if len(os.fsencode(name)) > 255:
            raise OutputError(f"{out}: a folder name in it is longer than 255 bytes")
    partial = out.with_name(out.name + ".partial") if out.name else out
    try:
        for folder in (out, partial):
            if not _replaceable(folder):
                what = ("is a symbolic link" if folder.is_symlink() else "is not a folder"
                        if not folder.is_dir() else "is not empty and not an earlier run's folder "
                        f"(no {MARKER} in it)")
                raise OutputError(f"{folder}: {what}; refusing to replace it, give another --out")
    except OSError as exc:
        raise OutputError(f"{out}: cannot read: {_reason(exc)}") from None


class RunWriter:
    """CSV tables streamed into a partial folder, committed by one rename."""

    def __init__(self, out: Path, plans: bool = True) -> None:
        check_out(Path(out))
        self.out = Path(os.path.abspath(out))
        self.shown = Path(out)  # as the user gave it, for messages
        self.tmp = self.out.with_name(self.out.name + ".partial")
        self.committed = False
        self._files = {}
        self._writers = {}
        # columns (or rows, flagged) not written yet
        self._chunks: dict[str, list[tuple[bool, Sequence[Sequence]]]] = {}
        self._buffered: dict[str, int] = {}
        try:
            if self.tmp.exists():
                shutil.rmtree(self.tmp)  # a left-over of an earlier run (check_out said so)
            self.tmp.mkdir(parents=True)
        except OSError as exc:
            raise OutputError(f"{self.shown}: cannot create the output folder: "
                              f"{_reason(exc)}") from None
        try:
            (self.tmp / MARKER).write_text("a sumo_cfs run folder: a new run may replace it\n")
            for name, header in TABLES.items():
                if name == "plans" and not plans:
                    continue
                f = open(self.tmp / f"{name}.csv", "w", newline="")  # noqa: SIM115 (closed in close)
                self._files[name] = f
                self._writers[name] = csv.writer(f)
                self._writers[name].writerow(header)
        except OSError as exc:
            self.abort()
            raise OutputError(f"{self.tmp}: cannot write: {_reason(exc)}") from None

    def _failed(self, path: Path, exc: OSError) -> OutputError:
        return OutputError(f"{path}: cannot write: {_reason(exc)}; nothing written to "
                           f"{self.shown}", during_run=True)

    def rows(self, table: str, rows: Iterable[Sequence]) -> None:
        if table in self._writers:
            try:
                self._writers[table].writerows(rows)
            except OSError as exc:
                raise self._failed(self.tmp / f"{table}.csv", exc) from None

    def writes(self, table: str) -> bool:
        """Whether ``table`` is written (``plans`` may be off)."""
        return table in self._writers

    def columns(self, table: str, cols: Sequence[Sequence]) -> None:
        """Rows given as columns of equal length (numpy arrays or lists), buffered and written
        :data:`CHUNK_ROWS` rows at a time: the same bytes as :meth:`rows` with their rows (a
        numpy float becomes the Python float it holds, which the csv module writes alike)."""
        if table in self._writers and len(cols[0]):
            self._buffer(table, False, cols, len(cols[0]))

    def buffered(self, table: str, rows: Sequence[Sequence]) -> None:
        """:meth:`rows`, buffered with the columns of :meth:`columns` (in call order)."""
        if table in self._writers and rows:
            self._buffer(table, True, rows, len(rows))

    def _buffer(self, table: str, is_rows: bool, chunk: Sequence[Sequence], n: int) -> None:
        self._chunks.setdefault(table, []).append((is_rows, chunk))
        self._buffered[table] = self._buffered.get(table, 0) + n
        if self._buffered[table] >= CHUNK_ROWS:
            self._flush(table)

    def _flush(self, table: str) -> None:
        chunks, self._buffered[table] = self._chunks.pop(table, []), 0
        try:
            for is_rows, chunk in chunks:
                cols = None if is_rows else [c.tolist() if isinstance(c, np.ndarray) else c
                                             for c in chunk]
                text = None if cols is None else csv_text(cols)  # the csv module's bytes
                if text is not None:
                    self._files[table].write(text)
                else:
                    self._writers[table].writerows(chunk if cols is None else zip(*cols, strict=True))
        except OSError as exc:
            raise self._failed(self.tmp / f"{table}.csv", exc) from None

    def text(self, name: str, content: str) -> None:
        try:
            (self.tmp / name).write_text(content)
        except OSError as exc:
            raise self._failed(self.tmp / name, exc) from None

    def commit(self, summary: dict, info: dict | None = None) -> Path:
        """Write ``summary.csv``, then the manifest (``info`` and every file's size and SHA-256,
        :mod:`~sumo_cfs.results.manifest`), and move the folder into place (signals wait until it
        is done)."""
        self._close()
        try:
            with open(self.tmp / "summary.csv", "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(summary))
                w.writeheader()
                w.writerow(summary)
        except OSError as exc:
            raise self._failed(self.tmp / "summary.csv", exc) from None
        try:
            write_manifest(self.tmp, info or {})
        except OSError as exc:
            raise self._failed(self.tmp / MANIFEST, exc) from None
        if not _replaceable(self.out):  # it changed during the run
            raise OutputError(f"{self.out}: appeared during the run and is not an earlier run's "
                              "folder; refusing to replace it", during_run=True)
        with deferred():
            try:
                self._swap()
            except OSError as exc:
                raise OutputError(f"{self.out}: cannot move the results into place: "
                                  f"{_reason(exc)}", during_run=True) from None
            self.committed = True
        return self.out

    def _swap(self) -> None:
        """``tmp`` -> ``out``; an earlier run in ``out`` goes aside under a unique hidden name
        first, then is removed."""
        if not self.out.exists():
            self.tmp.rename(self.out)
            return
        old = self.out.with_name(f".{self.out.name}.old-{uuid.uuid4().hex}")
        if old.exists():  # cannot happen (a random name); never replace anything there
            raise FileExistsError(17, "the temporary name exists", str(old))
        self.out.rename(old)
        try:
            self.tmp.rename(self.out)
        except OSError:
            old.rename(self.out)  # put the earlier result back
            raise
        shutil.rmtree(old, ignore_errors=True)

    def _close(self) -> None:
        """Close (flush) every table; the first failure is raised after all are closed."""
        failed = None
        for table in list(self._chunks):
            try:
                self._flush(table)
            except OutputError as exc:
                failed = failed or exc
        for name, f in self._files.items():
            try:
                f.close()
            except OSError as exc:
                failed = failed or self._failed(self.tmp / f"{name}.csv", exc)
        self._files.clear()
        if failed is not None:
            raise failed

    def abort(self) -> None:
        """Remove the partial folder (signals wait until it is gone)."""
        with deferred():
            self._chunks.clear()  # never written: the folder goes
            with contextlib.suppress(OutputError):  # a full disk: the files go anyway
                self._close()
            shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, exc_type: type | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if not self.committed:  # failed or interrupted: nothing may look complete
            self.abort()
