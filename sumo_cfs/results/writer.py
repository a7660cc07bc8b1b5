"""A run's output folder, written so that an interrupted run never leaves files that look complete.

Everything goes to ``<out>.partial/`` first; :meth:`RunWriter.commit` renames it to ``<out>/`` in
one step (replacing an older result), so ``<out>/summary.csv`` exists only for a finished run. A
failed run removes its partial folder and leaves an older complete result untouched.
"""

from __future__ import annotations

import csv
import shutil
from collections.abc import Iterable, Sequence
from pathlib import Path
from types import TracebackType

TABLES: dict[str, tuple[str, ...]] = {
    "trajectories": ("time", "vehicle_id", "controlled", "x", "y", "speed", "heading", "lane_id",
                     "accel", "steer"),
    "plans": ("time", "vehicle_id", "h", "x", "y"),
    "planner": ("time", "vehicle_id", "status", "fallback", "cfs_iterations", "osqp_iterations",
                "planning_ms", "solver_ms", "active_constraints", "neighbours", "plan_change",
                "deadlock_state", "v_des", "objective"),
    "events": ("time", "kind", "vehicle_id", "other_id", "detail"),
}


class RunWriter:
    """CSV tables streamed into a partial folder, committed by one rename."""

    def __init__(self, out: Path, plans: bool = True) -> None:
        self.out = Path(out)
        self.tmp = self.out.with_name(self.out.name + ".partial")
        if self.tmp.exists():
            shutil.rmtree(self.tmp)
        self.tmp.mkdir(parents=True)
        self.committed = False
        self._files = {}
        self._writers = {}
        for name, header in TABLES.items():
            if name == "plans" and not plans:
                continue
            f = open(self.tmp / f"{name}.csv", "w", newline="")  # noqa: SIM115 (closed in close)
            self._files[name] = f
            self._writers[name] = csv.writer(f)
            self._writers[name].writerow(header)

    def rows(self, table: str, rows: Iterable[Sequence]) -> None:
        if table in self._writers:
            self._writers[table].writerows(rows)

    def text(self, name: str, content: str) -> None:
        (self.tmp / name).write_text(content)

    def commit(self, summary: dict) -> Path:
        """Write ``summary.csv`` and move the folder into place."""
        self._close()
        with open(self.tmp / "summary.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(summary))
            w.writeheader()
            w.writerow(summary)
        if self.out.exists():
            old = self.out.with_name(self.out.name + ".old")
            if old.exists():
                shutil.rmtree(old)
            self.out.rename(old)
            self.tmp.rename(self.out)
            shutil.rmtree(old)
        else:
            self.tmp.rename(self.out)
        self.committed = True
        return self.out

    def _close(self) -> None:
        for f in self._files.values():
            f.close()
        self._files.clear()

    def abort(self) -> None:
        self._close()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, exc_type: type | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if not self.committed:  # failed or interrupted: nothing may look complete
            self.abort()
