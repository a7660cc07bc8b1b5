"""A run's one-row ``summary.csv`` (:class:`RunSummary`), made by :func:`run_summary` from the
run's :class:`RunStats` and its end (:class:`RunEnd`): counts, collisions, consensus, timings and,
in traffic and user scenarios, the traffic metrics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..config import ScenarioConfig
from ..results.metrics import consensus_rounds
from ..results.traffic import TrafficMeter, near_misses, tripinfo_means
from .control import trip_ids
from .executed import ExecutedBounds
from .stats import RunStats
from .stops import StopMeter


@dataclass
class RunSummary:
    """The one-row ``summary.csv`` of a run."""

    values: dict = field(default_factory=dict)

    def line(self) -> str:
        v = self.values
        planned = (f", {self._consensus()}, planning {v['planning_ms_mean']:.2f} ms mean"
                   if v["planner"] != "sumo" else ", driven by SUMO")
        return (f"{v['scenario']} [{v['planner']}]: {v['vehicles_controlled']} controlled, "
                f"{v['collisions_sumo']} SUMO / {v['collisions_own']} own collisions, "
                f"min distance {_metres(v['min_distance'])} (r = {v['r']}){planned}"
                f"{self._executed()}, wall {v['wall_s']:.1f} s ({self._speed()})")

    def _executed(self) -> str:
        """The executed steps' figures, where the taken-over vehicles' steps are measured."""
        v = self.values
        if "emergency_brakes" not in v:
            return ""
        return (f", executed bounds {'on' if v['executed_bounds'] else 'off'}: "
                f"{v['emergency_brakes']} emergency brakes, {v['bound_violations']} steps outside "
                f"the bounds, min leader gap {_metres(v['min_leader_gap'])}")

    def _consensus(self) -> str:
        tr = self.values["consensus_tr"]
        return "no consensus" if tr == "" else f"consensus in {tr} T_r"

    def _speed(self) -> str:
        """The real-time factor in words: 2.7x faster, or 2.5x slower, than real time."""
        f = self.values["real_time_factor"]
        if f == "" or f <= 0:
            return "real-time factor unknown"
        return (f"{f:.1f}x faster than real time" if f >= 1
                else f"{1 / f:.1f}x slower than real time")


def _metres(value: float | str) -> str:
    return "n/a" if value == "" else f"{value:.2f} m"


@dataclass
class RunEnd:
    """What the summary reads off the loop besides its :class:`RunStats`: the vehicles' fates, the
    meters and the run's clock at its end."""

    tmp: Path  # the run folder being written (tripinfo.xml, ssm.xml)
    subjects: set[str]  # the controlled vehicles, ever
    remaining: set[str]  # those still controlled at the end
    background: set[str]  # SUMO's vehicles at the end
    seen_background: set[str]  # SUMO's vehicles, ever
    arrived: list[str]  # left control: removed at their goal, released, handed back
    ever_taken_over: set[str]
    handed_back: set[str]
    meter: TrafficMeter
    stops: StopMeter
    bounds: ExecutedBounds | None
    red_light_entries: int
    sumo_drives: bool
    t: float
    t_begin: float
    sumocfg_step: float | None


def _arrivals(end: RunEnd) -> int:
    """Inserted vehicles removed at their goal, plus taken-over ones with a finished trip in
    SUMO's tripinfo.xml (a vehicle handed back off the road would vanish without one)."""
    trips = trip_ids(end.tmp / "tripinfo.xml")
    return (sum(1 for v in end.arrived if v not in end.ever_taken_over)
            + len(end.ever_taken_over & trips))


def run_summary(cfg: ScenarioConfig, stats: RunStats, end: RunEnd, wall: float) -> RunSummary:
    """The summary row of a run of ``cfg`` that took ``wall`` seconds."""
    ms = np.asarray(stats.plan_ms or [math.nan])
    subjects = end.subjects
    sumo_ctrl = sum(1 for a, b in stats.collided_sumo if a in subjects or b in subjects)
    own_cc = sum(1 for a, b in stats.collided_own if b in subjects)
    traffic, tr = {}, cfg.traffic
    if tr is not None or cfg.controlled is not None:  # bundled traffic, or a user's scenario
        traffic = {"vehicles_background": len(end.seen_background - subjects),
                   **end.meter.values(), **end.stops.values(),
                   "vehicles_stuck_at_end": end.meter.stuck_now(end.t, end.remaining
                                                                 | end.background),
                   **tripinfo_means(end.tmp / "tripinfo.xml", tr.warmup if tr else 0.0,
                                    subjects)}
    if tr is not None:
        traffic = {"demand": tr.demand, "penetration": tr.penetration, **traffic,
                   **(near_misses(end.tmp / "ssm.xml", tr.ttc_threshold, subjects)
                      if tr.ssm else {})}
    elif cfg.controlled is not None:
        traffic |= {"begin_s": end.t_begin,
                    "count_edges": " ".join(sorted(end.meter.count_edges)),
                    "sumocfg_step_length_s": "" if end.sumocfg_step is None
                    else end.sumocfg_step}
    if end.bounds is not None:
        traffic |= end.bounds.values()
    rms = np.asarray(stats.round_ms or [math.nan])
    planned = not end.sumo_drives
    consensus = consensus_rounds(stats.consensus) if stats.consensus else None
    sim_time = end.t - end.t_begin
    return RunSummary({
        "scenario": cfg.name,
        "planner": cfg.planner.kind,
        "seed": cfg.sim.seed,
        "update_order": cfg.planner.update_order,
        "tracking": cfg.sim.tracking,
        "vehicles_controlled": stats.n_controlled,
        "vehicles_arrived": _arrivals(end),
        "vehicles_handed_back": len(end.handed_back),
        "vehicles_without_trip": len(end.ever_taken_over - trip_ids(end.tmp / "tripinfo.xml")),
        "collisions_sumo": len(stats.collided_sumo),
        "collisions_sumo_controlled": sumo_ctrl,
        "collisions_own": len(stats.collided_own),
        "collisions_own_cc": own_cc,
        "collisions_own_cb": len(stats.collided_own) - own_cc,
        # blank where there was never a pair of controlled vehicles
        "min_distance": round(stats.min_distance, 4) if math.isfinite(stats.min_distance) else "",
        "r": cfg.planner.r,
        "consensus_tr": "" if consensus is None else consensus[1] - consensus[0],
        "consensus_at_s": "" if consensus is None or not stats.round_times
        else stats.round_times[consensus[1]],
        "all_arrived_s": round(end.t, 4) if stats.n_controlled and not end.remaining
        and len(end.arrived) == stats.n_controlled else "",
        "mean_path_length_m": round(float(np.mean(list(stats.path_length.values()))), 4)
        if stats.path_length else "",
        "deadlocks_detected": stats.deadlocks,
        "deadlocks_resolved": stats.deadlocks_resolved,
        "fallback_plans": stats.fallbacks,
        "plans_rejected": stats.rejected,
        "recoveries": stats.recoveries,
        "teleports": stats.teleports,
        "red_light_entries": end.red_light_entries,
        "total_cost": round(stats.total_cost, 4) if planned else "",
        "planning_ms_mean": round(float(np.mean(ms)), 4) if planned else "",
        "planning_ms_p95": round(float(np.percentile(ms, 95)), 4) if planned else "",
        "planning_ms_max": round(float(np.max(ms)), 4) if planned else "",
        "round_ms_mean": round(float(np.mean(rms)), 4) if planned else "",
        "round_ms_max": round(float(np.max(rms)), 4) if planned else "",
        "sim_time_s": round(sim_time, 4),
        "wall_s": round(wall, 3),
        "real_time_factor": round(sim_time / wall, 3) if wall > 0 else "",
        "time_sumo_s": round(stats.time_sumo, 3),
        "time_planning_s": round(stats.time_planning, 3),
        "time_bridge_s": round(stats.time_loop - stats.time_sumo - stats.time_planning, 3),
        **traffic,
    })
