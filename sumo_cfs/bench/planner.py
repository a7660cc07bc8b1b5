"""``sumo_cfs bench planner``: per-vehicle replanning time of CFS-DMPC without SUMO.

For each case it reports the median, p95 and max time of one vehicle's replanning (everything from
receiving the plans to returning the new plan), the wall time of OSQP's ``update`` + ``solve`` alone
(``update`` refactorises the KKT matrix, so it counts), OSQP iterations, results that were not
``solved`` and the median time of a whole round (all vehicles). It prints a table, then one line
of JSON.
"""

from __future__ import annotations

import json
from collections.abc import Callable

import numpy as np

from ..planning.rollout import rollout
from . import cases

CASES: dict[str, list[tuple[str, Callable[[], cases.Case]]]] = {
    "platoon": [(f"N{n}", lambda n=n: cases.platoon(n)) for n in (2, 3, 4, 5)],
    "interacting": [
        ("crossing_N2", lambda: cases.crossing()),
        ("merge_N4", lambda: cases.merge()),
        ("circle_N8", lambda: cases.circle_swap(8)),
    ],
    "scaling": [(f"N{n}", lambda n=n: cases.traffic(n)) for n in (10, 20, 50, 100)],
}


def measure(make: Callable[[], cases.Case], repeats: int) -> dict[str, float]:
    """Run a case ``repeats`` times from scratch and pool its timings."""
    plan_s, solver_s, iters, rounds, not_solved, infeasible = [], [], [], [], 0, 0
    for _ in range(repeats):
        case = make()
        run = rollout(case.coordinator, case.states, case.steps, tracking=case.tracking)
        rounds += run.round_seconds
        for rnd in run.rounds:
            for res in rnd.results.values():
                plan_s.append(res.planning_seconds)
                solver_s.append(res.solver_seconds)
                iters.append(res.osqp_iterations)
                not_solved += res.fallback
                infeasible += res.fallback and "infeasible" in res.status
    ms = 1e3 * np.asarray(plan_s)
    return {
        "median_ms": round(float(np.median(ms)), 4),
        "p95_ms": round(float(np.percentile(ms, 95)), 4),
        "max_ms": round(float(np.max(ms)), 4),
        "solver_median_ms": round(float(np.median(solver_s)) * 1e3, 4),
        "iterations_median": float(np.median(iters)),
        "total_median_ms": round(float(np.median(rounds)) * 1e3, 4),
        "not_solved": int(not_solved),
        "infeasible": int(infeasible),  # of not_solved: certified (primal) infeasible by OSQP
        "replannings": len(plan_s),
    }


def run(repeats: int = 3, echo: Callable[[str], None] = print) -> dict[str, dict[str, dict]]:
    """Measure every case; print the table as it goes and return the JSON-able results."""
    out: dict[str, dict[str, dict]] = {}
    echo(f"{'case':<24}{'median':>9}{'p95':>9}{'max':>9}{'osqp':>9}{'ratio':>7}{'iters':>7}"
         f"{'round':>10}{'failed':>8}{'infeas':>8}")
    echo(f"{'':<24}{'ms':>9}{'ms':>9}{'ms':>9}{'ms':>9}{'':>7}{'':>7}{'ms':>10}{'':>8}{'':>8}")
    for group, entries in CASES.items():
        out[group] = {}
        for key, make in entries:
            m = measure(make, repeats)
            out[group][key] = m
            ratio = m["median_ms"] / m["solver_median_ms"]
            echo(f"{group + ' ' + key:<24}{m['median_ms']:>9.3f}{m['p95_ms']:>9.3f}"
                 f"{m['max_ms']:>9.3f}{m['solver_median_ms']:>9.3f}{ratio:>7.2f}"
                 f"{m['iterations_median']:>7.0f}{m['total_median_ms']:>10.3f}"
                 f"{m['not_solved']:>8d}{m['infeasible']:>8d}")
    return out


def main(repeats: int = 3) -> None:
    print(json.dumps(run(repeats)))
