"""A batch's folder: its ``batch.json`` and ``sweep.yaml``, the check that it is free or holds
this very sweep (``--resume``), the complete runs' rows and ``summary.csv`` (see
:mod:`sumo_cfs.batch.engine` for the layout)."""

from __future__ import annotations

import csv
import json
import os
import shutil
from pathlib import Path

from ..results.manifest import MANIFEST, config_hash, verify
from .lock import BatchError, lock_batch
from .sweep import Run, Sweep

OK, FAILED, TIMEOUT, PENDING = "ok", "failed", "timeout", "pending"


def read_row(path: Path) -> dict:
    with open(path, newline="") as f:
        return next(csv.DictReader(f), {})


def complete_row(run_dir: Path, config_sha256: str | None = None) -> dict | None:
    """The summary row of a complete run folder, None if it is not complete."""
    return None if verify(run_dir, config_sha256) else read_row(run_dir / "summary.csv")


def expected_hash(run: Run) -> str | None:
    """The config hash a run folder of ``run`` must carry (None for an unvalidated sweep)."""
    return config_hash(run.config) if run.config else None


class Summary:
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


def batch_manifest(sweep: Sweep) -> dict:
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
    return (out / "runs" / run.id / MANIFEST).is_file()


def _check(sweep: Sweep, out: Path, resume: bool) -> None:
    """:class:`BatchError` unless ``out`` is free, or holds this very sweep's batch and ``resume``."""
    if out.exists() and not out.is_dir():
        raise BatchError(f"{out}: exists and is not a folder")
    mpath = out / "batch.json"
    if not (mpath.is_file() or (out / "summary.csv").is_file() or (out / "sweep.yaml").is_file()):
        return
    try:
        old = json.loads(mpath.read_text()) if mpath.is_file() else None
    except (OSError, json.JSONDecodeError):
        old = None
    if old is None:
        raise BatchError(f"{out}: already holds other results (summary.csv or sweep.yaml); "
                         f"pass another --out")
    if not _same_runs(old, batch_manifest(sweep)):
        raise BatchError(f"{out}: holds the batch of a different sweep (its runs or their "
                         f"configs differ from {sweep.path}'s); pass another --out")
    if not resume:
        done = sum(complete(out, r) for r in sweep.runs)
        raise BatchError(f"{out}: already holds this sweep's batch ({done} of "
                         f"{len(sweep.runs)} runs complete); pass --resume to complete it, or "
                         f"another --out")


def prepare(sweep: Sweep, out: Path, resume: bool) -> int:
    """Check ``out`` (:func:`_check`), lock it (:func:`~sumo_cfs.batch.lock.lock_batch`), clear
    stale partial run folders, write sweep.yaml and batch.json; returns the lock's descriptor
    (closing it unlocks)."""
    _check(sweep, out, resume=True)  # a foreign folder: refused before anything is written in it
    runs = out / "runs"
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BatchError(f"{out}: cannot create the batch folder: {exc.strerror}") from None
    fd = lock_batch(out)
    try:
        _check(sweep, out, resume)  # again, locked: another batch may have ended in between
        try:
            runs.mkdir(exist_ok=True)
            (out / "logs").mkdir(exist_ok=True)
        except OSError as exc:
            raise BatchError(f"{out}: cannot create the batch folder: {exc.strerror}") from None
        clear_partials(out)
        _write_atomic(out / "batch.json", json.dumps(batch_manifest(sweep), indent=1) + "\n")  # marks it
        _write_atomic(out / "sweep.yaml", sweep.text)
    except BaseException:
        os.close(fd)
        raise
    return fd


def clear_partials(out: Path) -> None:
    for stale in [*(out / "runs").glob("*.partial"), *(out / "runs").glob("*.old")]:
        shutil.rmtree(stale, ignore_errors=True)
