"""``sumo_cfs bench planner``: replanning time of CFS-DMPC and of the centralized MCCFS, no SUMO.

For each case it reports the median, p95 and max time of one vehicle's replanning (everything from
receiving the plans to returning the new plan), the wall time of OSQP's ``update`` + ``solve`` alone
(``update`` refactorises the KKT matrix, so it counts), OSQP and CFS iterations, results that were
not ``solved``, footprint overlaps in the executed states and the median and max time of a whole
replanning round: the sum of the vehicles' planning times in that round. MCCFS (the ``mccfs_*``
groups, the same cases) plans all vehicles in one QP and gives each vehicle the round's time
divided by N, so its round time is the joint computation's wall time; the distributed figure is
what one processor running every vehicle's planner in turn would take. A table sets the two
round times side by side, and another the one-by-one round beside the batched round
(``batched_*`` groups: ``planner.batched``, the same plans, the work shared within a layer
shared out over its vehicles). Every case runs once per solver (``planner.solver``, default
both ``osqp`` and ``daqp``), and a last table sets the solvers side by side: replanning and
solve time, their ratio, fallbacks and the worst violation of a linearised collision row at
the returned plans (``-min clearance``: OSQP's inexact solves leave up to ~1e-3 m, an exact
solve ~1e-9). All of that with ``planner.free_first`` off (the default), so that every QP is
the solver's; a last table runs the distributed cases again with it on and sets the two side by
side. It prints the tables, then one line of JSON.
"""

from __future__ import annotations

import json
from collections.abc import Callable

import numpy as np

from ..planning.geometry import rectangles_overlap
from ..planning.preload import warm_up
from ..planning.rollout import Rollout, rollout
from . import cases

Make = Callable[..., cases.Case]  # keyword arguments: planner parameters (the solver)


def _platoon(centralized: bool) -> list[tuple[str, Make]]:
    return [(f"N{n}", lambda n=n, **kw: cases.platoon(n, centralized=centralized, **kw))
            for n in (2, 3, 4, 5)]


def _interacting(centralized: bool) -> list[tuple[str, Make]]:
    c = centralized
    return [
        ("crossing_N2", lambda **kw: cases.crossing(centralized=c, **kw)),
        ("merge_N4", lambda **kw: cases.merge(centralized=c, **kw)),
        *[(f"circle_N{n}", lambda n=n, **kw: cases.circle_swap(n, centralized=c, **kw))
          for n in (8, 10, 20)],
    ]


CASES: dict[str, list[tuple[str, Make]]] = {
    "platoon": _platoon(False),
    "platoon_large": [(f"N{n}", lambda n=n, **kw: cases.platoon(n, **kw)) for n in (10, 20, 50)],
    "interacting": _interacting(False),
    "scaling": [(f"N{n}", lambda n=n, **kw: cases.traffic(n, **kw)) for n in (10, 20, 50, 100)],
    "mccfs_platoon": _platoon(True),
    "mccfs_interacting": _interacting(True),
    "batched_platoon": [("N5", lambda **kw: cases.platoon(5, batched=True, **kw))],
    "batched_scaling": [(f"N{n}", lambda n=n, **kw: cases.traffic(n, batched=True, **kw))
                        for n in (10, 20, 50, 100)],
}
# ``--quick``: one case of each kind, for smoke runs and tests
QUICK: dict[str, list[tuple[str, Make]]] = {
    "platoon": [CASES["platoon"][3]],
    "interacting": [CASES["interacting"][0]],
    "mccfs_platoon": [CASES["mccfs_platoon"][3]],
    "mccfs_interacting": [CASES["mccfs_interacting"][0]],
}
# distributed group -> the centralized group of the same cases
COMPARED = {"platoon": "mccfs_platoon", "interacting": "mccfs_interacting"}
# the distributed groups measured again with planner.free_first
FREE_FIRST = ("platoon", "interacting", "scaling")
# one-by-one group -> the same cases planned in layers (planner.batched)
BATCHED = {"platoon": "batched_platoon", "scaling": "batched_scaling"}


def overlap_count(run: Rollout, l: float, w: float) -> int:
    """(step, pair) footprint overlaps in the executed states, footprints ``l`` x ``w`` half
    sizes [m]."""
    n = 0
    for states in run.states:
        s = list(states.values())
        if len(s) < 2:
            continue
        i, j = np.triu_indices(len(s), 1)
        c = np.array([v.position for v in s])
        th = np.array([v.theta for v in s])
        n += int(np.count_nonzero(rectangles_overlap(c[i], th[i], c[j], th[j], l, w, l, w)))
    return n


def measure(make: Make, repeats: int, solver: str = "osqp", free_first: bool = False
            ) -> dict[str, float]:
    """Run a case ``repeats`` times from scratch with ``solver`` (every QP solved by it unless
    ``free_first``) and pool its timings."""
    plan_s, solver_s, iters, cfs, totals, not_solved, infeasible, overlaps = [], [], [], [], [], 0, 0, 0
    violation = 0.0
    warm_up()  # the compiled kernels' loading is not a replanning's time
    for _ in range(repeats):
        case = make(solver=solver, free_first=free_first)
        run = rollout(case.coordinator, case.states, case.steps, tracking=case.tracking)
        overlaps += overlap_count(run, case.coordinator.p.l, case.coordinator.p.w)
        for rnd in run.rounds:
            totals.append(sum(res.planning_seconds for res in rnd.results.values()))
            for res in rnd.results.values():
                plan_s.append(res.planning_seconds)
                solver_s.append(res.solver_seconds)
                iters.append(res.osqp_iterations)
                cfs.append(res.cfs_iterations)
                not_solved += res.fallback
                infeasible += res.fallback and "infeasible" in res.status
                violation = max(violation, -min(res.clearance.values(), default=0.0))
    ms = 1e3 * np.asarray(plan_s)
    return {
        "median_ms": round(float(np.median(ms)), 4),
        "p95_ms": round(float(np.percentile(ms, 95)), 4),
        "max_ms": round(float(np.max(ms)), 4),
        "solver_median_ms": round(float(np.median(solver_s)) * 1e3, 4),
        "iterations_median": float(np.median(iters)),
        "cfs_iterations_median": float(np.median(cfs)),
        "cfs_iterations_max": int(np.max(cfs)),
        "total_median_ms": round(float(np.median(totals)) * 1e3, 4),  # per round, all vehicles
        "total_mean_ms": round(float(np.mean(totals)) * 1e3, 4),
        "total_max_ms": round(float(np.max(totals)) * 1e3, 4),
        "not_solved": int(not_solved),
        "infeasible": int(infeasible),  # of not_solved: certified (primal) infeasible
        "row_violation_max_m": float(f"{violation:.3g}"),  # worst linearised collision row [m]
        "overlaps": int(overlaps),
        "replannings": len(plan_s),
        # answered by the free optimum (0 iterations; a DAQP solve can take 0 too)
        "iterations_0_share": round(float(np.mean(np.asarray(iters) == 0)), 3),
    }


def compare(out: dict[str, dict[str, dict]]) -> dict[str, dict[str, dict]]:
    """Per case: the median and mean round time of both planners, and centralized / distributed
    (how many times longer MCCFS takes for a round)."""
    res: dict[str, dict[str, dict]] = {}
    for dist, cent in COMPARED.items():
        if dist not in out or cent not in out:
            continue
        res[dist] = {}
        for key, d in out[dist].items():
            c = out[cent][key]
            res[dist][key] = {
                "distributed_median_ms": d["total_median_ms"],
                "centralized_median_ms": c["total_median_ms"],
                "ratio_median": round(c["total_median_ms"] / d["total_median_ms"], 2),
                "distributed_mean_ms": d["total_mean_ms"],
                "centralized_mean_ms": c["total_mean_ms"],
                "ratio_mean": round(c["total_mean_ms"] / d["total_mean_ms"], 2),
            }
    return res


def _print_compare(cmp: dict[str, dict[str, dict]], echo: Callable[[str], None]) -> None:
    echo("round time (all vehicles): distributed CFS-DMPC vs centralized MCCFS, same run")
    echo(f"{'':<30}{'--------------- median ---------------':>38}"
         f"{'---------------- mean ----------------':>40}")
    echo(f"{'case':<30}{'distr ms':>12}{'centr ms':>12}{'centr/distr':>14}"
         f"{'distr ms':>14}{'centr ms':>12}{'centr/distr':>14}")
    for group, entries in cmp.items():
        for key, c in entries.items():
            echo(f"{group + ' ' + key:<30}{c['distributed_median_ms']:>12.3f}"
                 f"{c['centralized_median_ms']:>12.3f}{c['ratio_median']:>14.2f}"
                 f"{c['distributed_mean_ms']:>14.3f}{c['centralized_mean_ms']:>12.3f}"
                 f"{c['ratio_mean']:>14.2f}")


def _print_solvers(by: dict[str, dict[str, dict]], solvers: tuple[str, ...],
                   echo: Callable[[str], None]) -> None:
    """Per case, each solver's median replanning and solve time, their ratio, fallbacks and worst
    row violation, and the first solver's replanning time over each other's (the speed-up)."""
    echo("solvers side by side, same run: median replanning ms / solve ms / ratio / fallbacks / "
         "worst row violation m" + (f"; speed-up = {solvers[0]} / other" if len(solvers) > 1
                                     else ""))
    head = "".join(f"{name + ' plan':>11}{'solve':>8}{'ratio':>7}{'fail':>6}{'viol':>10}"
                   for name in solvers)
    echo(f"{'case':<30}{head}" + "".join(f"{'x ' + n:>10}" for n in solvers[1:]))
    first = by[solvers[0]]
    for group, entries in first.items():
        for key in entries:
            ms = [by[name][group][key] for name in solvers]
            cols = "".join(f"{m['median_ms']:>11.3f}{m['solver_median_ms']:>8.3f}"
                           f"{m['median_ms'] / m['solver_median_ms']:>7.2f}{m['not_solved']:>6d}"
                           f"{m['row_violation_max_m']:>10.1e}" for m in ms)
            speed = "".join(f"{ms[0]['median_ms'] / m['median_ms']:>10.2f}" for m in ms[1:])
            echo(f"{group + ' ' + key:<30}{cols}{speed}")


def _print_batched(by: dict[str, dict], echo: Callable[[str], None]) -> dict[str, dict]:
    """The round time one by one beside the batched round (the same plans), per case measured."""
    echo("")
    echo("round time (all vehicles): one by one vs batched (planner.batched, the same plans)")
    echo(f"{'case':<30}{'1-by-1 ms':>12}{'batched ms':>12}{'ratio':>8}"
         f"{'per veh ms':>12}{'batched':>10}")
    batched: dict[str, dict] = {}
    for single, group in BATCHED.items():
        for key, b in by.get(group, {}).items():
            a = by[single][key]
            batched[f"{single} {key}"] = row = {
                "one_by_one_median_ms": a["total_median_ms"],
                "batched_median_ms": b["total_median_ms"],
                "ratio": round(a["total_median_ms"] / b["total_median_ms"], 2),
                "one_by_one_per_vehicle_ms": a["median_ms"],
                "batched_per_vehicle_ms": b["median_ms"],
            }
            echo(f"{single + ' ' + key:<30}{row['one_by_one_median_ms']:>12.3f}"
                 f"{row['batched_median_ms']:>12.3f}{row['ratio']:>8.2f}"
                 f"{row['one_by_one_per_vehicle_ms']:>12.3f}{row['batched_per_vehicle_ms']:>10.3f}")
    return batched


def _free_first(groups: dict[str, list[tuple[str, Make]]], by: dict[str, dict[str, dict]],
                solvers: tuple[str, ...], repeats: int, echo: Callable[[str], None]) -> dict:
    """The distributed cases again with ``planner.free_first``, beside the same
    cases solved by the solver every time (the tables above): median replanning, speed-up and
    the share of QPs the free optimum answered."""
    echo("")
    echo("planner.free_first beside the solver every time, same run: median "
         "replanning ms, speed-up, share of QPs answered without a solve (osqp: exact; daqp can "
         "also take 0 iterations)")
    echo(f"{'case':<30}{'solver':>7}{'every ms':>10}{'free ms':>10}{'speed-up':>10}{'share':>8}")
    out: dict[str, dict] = {name: {} for name in solvers}
    for group in FREE_FIRST:
        for key, make in groups.get(group, []):
            for name in solvers:
                m = measure(make, repeats, name, free_first=True)
                base = by[name][group][key]["median_ms"]
                out[name][f"{group} {key}"] = {**m, "every_median_ms": base,
                                               "speedup": round(base / m["median_ms"], 2)}
                echo(f"{group + ' ' + key:<30}{name:>7}{base:>10.3f}{m['median_ms']:>10.3f}"
                     f"{base / m['median_ms']:>10.2f}{m['iterations_0_share']:>8.2f}")
    return out


def run(repeats: int = 3, solvers: tuple[str, ...] = ("osqp", "daqp"), quick: bool = False,
        echo: Callable[[str], None] = print) -> dict[str, dict]:
    """Measure every case with every solver; print the tables as it goes and return the
    JSON-able results: per solver its groups (and ``centralized_vs_distributed``)."""
    out: dict[str, dict] = {}
    groups = QUICK if quick else CASES
    echo(f"{'case':<30}{'solver':>7}{'median':>9}{'p95':>9}{'max':>9}{'solve':>9}{'ratio':>7}"
         f"{'iters':>7}{'cfs':>5}{'round':>10}{'failed':>8}{'infeas':>8}{'overlap':>8}")
    echo(f"{'':<30}{'':>7}{'ms':>9}{'ms':>9}{'ms':>9}{'ms':>9}{'':>7}{'':>7}{'':>5}{'ms':>10}")
    by: dict[str, dict[str, dict]] = {name: {} for name in solvers}
    for group, entries in groups.items():
        for name in solvers:
            by[name][group] = {}
        for key, make in entries:
            for name in solvers:
                m = measure(make, repeats, name)
                by[name][group][key] = m
                ratio = m["median_ms"] / m["solver_median_ms"]
                echo(f"{group + ' ' + key:<30}{name:>7}{m['median_ms']:>9.3f}{m['p95_ms']:>9.3f}"
                     f"{m['max_ms']:>9.3f}{m['solver_median_ms']:>9.3f}{ratio:>7.2f}"
                     f"{m['iterations_median']:>7.0f}{m['cfs_iterations_median']:>5.0f}"
                     f"{m['total_median_ms']:>10.3f}{m['not_solved']:>8d}{m['infeasible']:>8d}"
                     f"{m['overlaps']:>8d}")
    for name in solvers:
        cmp = compare(by[name])
        echo("")
        echo(f"solver {name}:")
        _print_compare(cmp, echo)
        out[name] = {**by[name], "centralized_vs_distributed": cmp,
                     "batched_vs_one_by_one": _print_batched(by[name], echo)}
    echo("")
    _print_solvers(by, solvers, echo)
    free = _free_first(groups, by, solvers, repeats, echo)
    for name in solvers:
        out[name]["free_first"] = free[name]
    return out


def main(repeats: int = 3, solvers: tuple[str, ...] = ("osqp", "daqp"), quick: bool = False) -> None:
    print(json.dumps(run(repeats, solvers, quick)))
