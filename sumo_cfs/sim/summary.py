"""A run's one-row ``summary.csv`` (:class:`RunSummary`) and how the co-simulation loop fills it
(:class:`Summarising`, a mixin of ``cosim._Loop``): counts, collisions, consensus, timings and,
in traffic and user scenarios, the traffic metrics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..results.metrics import consensus_rounds
from ..results.traffic import near_misses, tripinfo_means
from .control import trip_ids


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


class Summarising:
    """The loop's summary row; the attributes it reads are the loop's (``cosim._Loop``)."""

    def _arrivals(self) -> int:
        """Inserted vehicles removed at their goal, plus taken-over ones with a finished trip in
        SUMO's tripinfo.xml (a vehicle handed back off the road would vanish without one)."""
        trips = trip_ids(self.w.tmp / "tripinfo.xml")
        return (sum(1 for v in self.arrived if v not in self.ever_taken_over)
                + len(self.ever_taken_over & trips))

    def summary(self, wall: float) -> RunSummary:
        cfg, ms = self.cfg, np.asarray(self.plan_ms or [math.nan])
        subjects = set(self.spec)
        sumo_ctrl = sum(1 for a, b in self.collided_sumo if a in subjects or b in subjects)
        own_cc = sum(1 for a, b in self.collided_own if b in subjects)
        traffic, tr = {}, cfg.traffic
        if tr is not None or cfg.controlled is not None:  # bundled traffic, or a user's scenario
            traffic = {"vehicles_background": len(self.seen_background - subjects),
                       **self.meter.values(), **self.stops.values(),
                       "vehicles_stuck_at_end": self.meter.stuck_now(self.t, set(self.states)
                                                                     | set(self.background.ids)),
                       **tripinfo_means(self.w.tmp / "tripinfo.xml", tr.warmup if tr else 0.0,
                                        subjects)}
        if tr is not None:
            traffic = {"demand": tr.demand, "penetration": tr.penetration, **traffic,
                       **(near_misses(self.w.tmp / "ssm.xml", tr.ttc_threshold, subjects)
                          if tr.ssm else {})}
        elif cfg.controlled is not None:
            traffic |= {"begin_s": self.t_begin,
                        "count_edges": " ".join(sorted(self.meter.count_edges)),
                        "sumocfg_step_length_s": "" if self.sumocfg_step is None
                        else self.sumocfg_step}
        if self.bounds is not None:
            traffic |= self.bounds.values()
        rms = np.asarray(self.round_ms or [math.nan])
        planned = not self.sumo_drives
        consensus = consensus_rounds(self.consensus) if self.consensus else None
        sim_time = self.t - self.t_begin
        return RunSummary({
            "scenario": cfg.name,
            "planner": cfg.planner.kind,
            "seed": cfg.sim.seed,
            "update_order": cfg.planner.update_order,
            "tracking": cfg.sim.tracking,
            "vehicles_controlled": self.n_controlled,
            "vehicles_arrived": self._arrivals(),
            "vehicles_handed_back": len(self.handed_back),
            "vehicles_without_trip": len(self.ever_taken_over - trip_ids(self.w.tmp / "tripinfo.xml")),
            "collisions_sumo": len(self.collided_sumo),
            "collisions_sumo_controlled": sumo_ctrl,
            "collisions_own": len(self.collided_own),
            "collisions_own_cc": own_cc,
            "collisions_own_cb": len(self.collided_own) - own_cc,
            # blank where there was never a pair of controlled vehicles
            "min_distance": round(self.min_distance, 4) if math.isfinite(self.min_distance) else "",
            "r": cfg.planner.r,
            "consensus_tr": "" if consensus is None else consensus[1] - consensus[0],
            "consensus_at_s": "" if consensus is None or not self.round_times
            else self.round_times[consensus[1]],
            "all_arrived_s": round(self.t, 4) if self.n_controlled and not self.states
            and len(self.arrived) == self.n_controlled else "",
            "mean_path_length_m": round(float(np.mean(list(self.path_length.values()))), 4)
            if self.path_length else "",
            "deadlocks_detected": self.deadlocks,
            "deadlocks_resolved": self.deadlocks_resolved,
            "fallback_plans": self.fallbacks,
            "plans_rejected": self.rejected,
            "recoveries": self.recoveries,
            "teleports": self.teleports,
            "red_light_entries": self.signals.red_light_entries if self.signals else 0,
            "total_cost": round(self.total_cost, 4) if planned else "",
            "planning_ms_mean": round(float(np.mean(ms)), 4) if planned else "",
            "planning_ms_p95": round(float(np.percentile(ms, 95)), 4) if planned else "",
            "planning_ms_max": round(float(np.max(ms)), 4) if planned else "",
            "round_ms_mean": round(float(np.mean(rms)), 4) if planned else "",
            "round_ms_max": round(float(np.max(rms)), 4) if planned else "",
            "sim_time_s": round(sim_time, 4),
            "wall_s": round(wall, 3),
            "real_time_factor": round(sim_time / wall, 3) if wall > 0 else "",
            "time_sumo_s": round(self.time_sumo, 3),
            "time_planning_s": round(self.time_planning, 3),
            "time_bridge_s": round(self.time_loop - self.time_sumo - self.time_planning, 3),
            **traffic,
        })
