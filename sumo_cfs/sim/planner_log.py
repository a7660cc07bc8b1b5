"""A round's rows of ``planner.csv`` and ``plans.csv``, and the run's planner totals."""

from __future__ import annotations

import numpy as np

from ..results.writer import RunWriter, round4
from .stats import RunStats


def planner_rows(t: float, results: dict, planners: dict, stats: RunStats,
                 w: RunWriter) -> list[tuple]:
    """The round's rows of planner.csv (and plans.csv), in one pass; the run's totals."""
    if not results:
        return []
    res = list(results.values())
    secs = [r.planning_seconds for r in res]
    solver = [r.solver_seconds for r in res]
    stats.round_ms.append(sum(secs) * 1e3)
    stats.time_solver += sum(solver)
    ms = (np.array(secs, dtype=float) * 1e3).tolist()
    # the three rounded columns at once (round4: Python's round, compiled)
    rounded = zip(round4(ms), round4(np.array(solver, dtype=float) * 1e3),
                  round4([r.plan_change for r in res]), strict=True)
    rows = [(t, vid, r.status, int(r.fallback), r.cfs_iterations, r.osqp_iterations, q, u,
             r.active_constraints, len(r.neighbours), c,
             "resolving" if (pl := planners[vid]).v_des != pl.v_des_original else "normal",
             pl.v_des, r.objective) for (vid, r), (q, u, c) in zip(results.items(), rounded, strict=True)]
    stats.plan_ms += ms
    for row in rows:  # one at a time, as the totals always were
        stats.total_cost += row[13]
        stats.fallbacks += row[3]
    w.buffered("planner", rows)
    # those rejected are plan_rejected events
    events = [(t, "fallback", vid, "", r.status) for vid, r in results.items()
              if r.fallback and not r.status.startswith("rejected")]
    if w.writes("plans"):
        for vid, r in results.items():
            pts = r.plan.points
            w.columns("plans", ([t] * len(pts), [vid] * len(pts), range(1, len(pts) + 1),
                                pts[:, 0], pts[:, 1]))
    return events
