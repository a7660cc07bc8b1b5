"""The co-simulation loop: SUMO steps the world, CFS-DMPC plans the controlled vehicles.

A thin orchestrator (the shape of CARLA's Co-Simulation/Sumo): every step of ``T_r`` it
1. runs one coordinator round on the controlled vehicles' states (Algorithm 1),
2. advances each controlled vehicle one ``T_r`` along its new plan (ideal tracking, or the tracking
   controller on the kinematic bicycle model),
3. writes the new poses into SUMO with ``moveToXY`` and steps SUMO,
4. records trajectories, plans, planner statistics, SUMO's collisions and our own footprint check.
The controlled vehicles' states are the project's own (SUMO's reported speed is capped and derived
from displacement); SUMO is the world they are written into.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ..config import ScenarioConfig
from ..planning.coordinator import Coordinator
from ..results.metrics import Footprints, consensus_rounds, min_circle_to_rectangle, overlaps
from ..results.writer import RunWriter
from ..scenarios.routes import ControlledSpec, build_vehicles, take_over_spec
from ..vehicle import make_controller
from ..vehicle.model import VehicleState, bicycle_step
from ..vehicle.tracking import ideal_tracking
from .options import SumoOptions
from .session import SumoSession

CONTROLLED_TYPE = "sumo_cfs_controlled"
GOAL_TOLERANCE = 0.5  # a free-space vehicle within this of its goal has arrived [m]
END_MARGIN = 30.0  # a lane-following vehicle this close to its route's end is released [m]


@dataclass
class RunSummary:
    """The one-row ``summary.csv`` of a run."""

    values: dict = field(default_factory=dict)

    def line(self) -> str:
        v = self.values
        consensus = v["consensus_tr"] if v["consensus_tr"] != "" else "never"
        return (f"{v['scenario']}: {v['vehicles_controlled']} controlled, "
                f"{v['collisions_sumo']} SUMO / {v['collisions_own']} own collisions, "
                f"min distance {v['min_distance']:.2f} m (r = {v['r']}), consensus in "
                f"{consensus} T_r, planning {v['planning_ms_mean']:.2f} ms mean, "
                f"wall {v['wall_s']:.1f} s ({v['real_time_factor']:.1f}x real time)")


def run(cfg: ScenarioConfig, net_file: Path, out: Path, steps: int | None = None,
        backend: str = "libsumo", gui: bool = False,
        progress: Callable[[int, int], None] | None = None, sumocfg: Path | None = None,
        route_files: tuple[Path, ...] = ()) -> RunSummary:
    """Run ``cfg`` for ``steps`` steps (default: its duration) and write the results to ``out``.

    ``sumocfg`` / ``route_files``: a user's own SUMO scenario (see ``config.resolve_files``), whose
    vehicles selected by ``cfg.controlled`` are taken over when they depart.
    """
    wall0 = time.perf_counter()
    sim = cfg.sim
    T_r = sim.T_r
    p = cfg.planner.params(T_r)
    n_steps = steps if steps is not None else int(round(sim.duration / T_r))
    specs = build_vehicles(cfg, net_file)
    with RunWriter(out, plans=cfg.outputs.plans) as writer:
        opts = SumoOptions(net_file=net_file, sumocfg=sumocfg, route_files=route_files,
                           step_length=T_r, seed=sim.seed,
                           lateral_resolution=sim.lateral_resolution, gui=gui,
                           collision_output=writer.tmp / "sumo_collisions.xml",
                           tripinfo_output=writer.tmp / "tripinfo.xml")
        with SumoSession.start(opts, backend=backend) as sumo:
            writer.text("sumo_command.txt", " ".join(sumo.command) + "\n")
            writer.text("config.yaml", yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False))
            loop = _Loop(cfg, net_file, specs, sumo, writer, p)
            loop.start()
            for k in range(n_steps):
                if not loop.step(k) and cfg.controlled is None:
                    break
                if progress:
                    progress(k + 1, n_steps)
            summary = loop.summary(time.perf_counter() - wall0)
            sumo.close()
        writer.commit(summary.values)
    return summary


class _Loop:
    def __init__(self, cfg: ScenarioConfig, net_file: Path, specs: list[ControlledSpec],
                 sumo: SumoSession, writer: RunWriter, p) -> None:
        self.cfg, self.net_file, self.sumo, self.w, self.p = cfg, net_file, sumo, writer, p
        self.n_controlled = len(specs)
        self.taken_over: set[str] = set()
        self.coord = Coordinator(p)
        self.controller = make_controller(cfg.sim.controller, cfg.sim.wheelbase, p.T_r)
        self.states: dict[str, VehicleState] = {}
        self.spec = {s.id: s for s in specs}
        self.commands: dict[str, tuple[float, float]] = {}
        self.collided_sumo: set[tuple[str, str]] = set()
        self.collided_own: set[tuple[str, str]] = set()
        self.overlapping: set[tuple[str, str]] = set()
        self.min_distance = math.inf
        self.consensus: list[bool] = []
        self.round_times: list[float] = []
        self.total_cost = 0.0
        self.plan_ms: list[float] = []
        self.fallbacks = 0
        self.deadlocks = 0
        self.teleports = 0
        self.arrived: list[str] = []
        self.t = 0.0

    def start(self) -> None:
        """Insert the controlled vehicles at their start poses; their first step places them."""
        s = self.cfg.planner
        # SUMO does not drive these vehicles: decelerations it infers from our moves (a lateral move
        # lowers its longitudinal speed) are not braking, so they must not raise warnings
        self.sumo.define_controlled_type(CONTROLLED_TYPE, length=2 * s.l, width=2 * s.w,
                                         decel=1000.0, emergency_decel=1000.0)
        specs = list(self.spec.values())
        for spec in specs:
            st = spec.state
            self.sumo.add_controlled(spec.id, list(spec.edges), st.x, st.y, st.theta, st.v,
                                     CONTROLLED_TYPE, lane_index=spec.lane_index)
        self.sumo.step()
        self.t = self.sumo.time
        for spec in specs:
            self.states[spec.id] = spec.state
            self.coord.add(spec.id, spec.route, spec.v_des, spec.state, self.t,
                           capacity=len(specs) - 1)
        events = [(self.t, "taken_over", s.id, "", "") for s in specs] + self._take_over_departed()
        self._record()
        self.w.rows("events", events)

    def _take_over_departed(self) -> list[tuple]:
        """Take over the selected vehicles of a user's scenario that departed in the last step."""
        sel = self.cfg.controlled
        if sel is None:
            return []
        events = []
        for vid in self.sumo.departed():
            info = self.sumo.describe(vid)
            if not sel.matches(vid, info.type_id):
                continue
            st = self.sumo.states([vid])[vid]
            state = VehicleState(st.x, st.y, st.theta, st.speed)
            spec = take_over_spec(vid, state, list(info.route), info.lane_index, info.lane_speed,
                                  self.cfg, self.net_file)
            self.sumo.take_over(vid)
            self.spec[vid] = spec
            self.states[vid] = state
            self.coord.add(vid, spec.route, spec.v_des, state, self.t,
                           capacity=max(1, len(self.states) - 1))
            self.taken_over.add(vid)
            self.n_controlled += 1
            events.append((self.t, "taken_over", vid, "", f"type={info.type_id}"))
        return events

    def step(self, k: int) -> bool:
        """One T_r; returns False when no controlled vehicle is left."""
        p, t = self.p, self.t
        if not self.states:
            if self.cfg.controlled is None:
                return False
            self.sumo.step()  # a user's scenario: wait for selected vehicles to depart
            self.t = self.sumo.time
            events = self._take_over_departed() + self._record()
            self.w.rows("events", events)
            return False
        rnd = self.coord.round(t, self.states)
        self.consensus.append(rnd.consensus)
        self.round_times.append(t)
        events = []
        for e in rnd.deadlock_events:
            self.deadlocks += e.kind == "detected"
            events.append((t, f"deadlock_{e.kind}", e.vehicle, "", f"v_des={e.v_des:.3f}"))
        plan_rows, stat_rows = [], []
        for vid, res in rnd.results.items():
            self.total_cost += res.objective
            self.plan_ms.append(res.planning_seconds * 1e3)
            if res.fallback:
                self.fallbacks += 1
                events.append((t, "fallback", vid, "", res.status))
            pl = self.coord.planners[vid]
            state = "resolving" if pl.v_des != pl.v_des_original else "normal"
            stat_rows.append((t, vid, res.status, int(res.fallback), res.cfs_iterations,
                              res.osqp_iterations, round(res.planning_seconds * 1e3, 4),
                              round(res.solver_seconds * 1e3, 4), res.active_constraints,
                              len(res.neighbours), round(res.plan_change, 4), state, pl.v_des,
                              res.objective))
            plan_rows += [(t, vid, h, x, y) for h, (x, y) in enumerate(res.plan.points, 1)]
        self.w.rows("planner", stat_rows)
        self.w.rows("plans", plan_rows)
        nxt = {}
        for vid, res in rnd.results.items():
            st = self.states[vid]
            if self.cfg.sim.tracking == "ideal":
                nxt[vid] = ideal_tracking(res.plan.points, res.plan.t0, t + p.T_r, p.T_s, st.theta)
                self.commands[vid] = ((nxt[vid].v - st.v) / p.T_r, 0.0)
            else:
                a, delta = self.controller.control(st, res.plan.points, res.plan.t0, t, p.T_s)
                nxt[vid] = bicycle_step(st, a, delta, p.T_r, self.cfg.sim.wheelbase)
                self.commands[vid] = (a, delta)
            self.sumo.move(vid, nxt[vid].x, nxt[vid].y, nxt[vid].theta)
        self.states = nxt
        self.sumo.step()
        self.t = self.sumo.time
        tp = self.sumo.teleports()
        self.teleports += len(tp)
        events += [(self.t, "teleport_start", v, "", "") for v in tp.starting]
        events += [(self.t, "teleport_end", v, "", "") for v in tp.ending]
        for c in self.sumo.collisions():
            pair = (c.collider, c.victim)
            if pair not in self.collided_sumo:
                self.collided_sumo.add(pair)
                events.append((self.t, "collision_sumo", c.collider, c.victim, c.type))
        events += self._record()
        events += self._release_finished()
        events += self._take_over_departed()  # recorded from the next step on
        self.w.rows("events", events)
        return True

    def _record(self) -> list[tuple]:
        """Trajectories of every vehicle at the current time, and the own footprint check."""
        t, s = self.t, self.cfg.planner
        rows, ids, centres, theta, hl, hw, ctrl = [], [], [], [], [], [], []
        others = self.sumo.background_states()
        for vid, st in self.states.items():
            a, delta = self.commands.get(vid, (0.0, 0.0))
            rows.append((t, vid, 1, st.x, st.y, st.v, st.theta, self.sumo.lane_id(vid), a, delta))
            ids.append(vid)
            centres.append((st.x, st.y))
            theta.append(st.theta)
            hl.append(s.l)
            hw.append(s.w)
            ctrl.append(True)
        for vid, o in others.items():
            rows.append((t, vid, 0, o.x, o.y, o.speed, o.theta, o.lane_id, "", ""))
            ids.append(vid)
            centres.append((o.x, o.y))
            theta.append(o.theta)
            hl.append(o.length / 2)
            hw.append(o.width / 2)
            ctrl.append(False)
        self.w.rows("trajectories", rows)
        if not ids:
            return []
        fp = Footprints(ids, np.array(centres, dtype=float), np.array(theta), np.array(hl),
                        np.array(hw), np.array(ctrl))
        self.min_distance = min(self.min_distance, min_circle_to_rectangle(fp))
        now = set(overlaps(fp, self.cfg.sim.collision_radius))
        events = [(t, "collision_own", a, b, "footprints overlap")
                  for a, b in sorted(now - self.overlapping) if (a, b) not in self.collided_own]
        self.collided_own |= now
        self.overlapping = now
        return events

    def _release_finished(self) -> list[tuple]:
        """Vehicles at their goal or near their route's end leave control: inserted ones are
        removed, taken-over ones are handed back to SUMO, which drives them to their arrival."""
        done = []
        for vid, st in self.states.items():
            route = self.spec[vid].route
            s, _ = route.path.project(np.array([[st.x, st.y]]))
            if (not route.path.extend and route.path.length - s[0] < GOAL_TOLERANCE) or \
                    (route.path.extend and route.path.length - s[0] < END_MARGIN):
                done.append(vid)
        events = []
        for vid in done:
            if vid in self.taken_over:
                self.sumo.release(vid)
                self.taken_over.discard(vid)
                events.append((self.t, "released", vid, "", ""))
            else:
                self.sumo.remove(vid)
                events.append((self.t, "arrived", vid, "", ""))
            self.coord.remove(vid)
            del self.states[vid]
            self.arrived.append(vid)
        return events

    def summary(self, wall: float) -> RunSummary:
        cfg, ms = self.cfg, np.asarray(self.plan_ms or [math.nan])
        consensus = consensus_rounds(self.consensus)
        sim_time = self.t
        return RunSummary({
            "scenario": cfg.name,
            "planner": cfg.planner.kind,
            "seed": cfg.sim.seed,
            "update_order": cfg.planner.update_order,
            "tracking": cfg.sim.tracking,
            "vehicles_controlled": self.n_controlled,
            "vehicles_arrived": len(self.arrived),
            "collisions_sumo": len(self.collided_sumo),
            "collisions_own": len(self.collided_own),
            "min_distance": round(self.min_distance, 4),
            "r": cfg.planner.r,
            "consensus_tr": "" if consensus is None else consensus[1] - consensus[0],
            "consensus_at_s": "" if consensus is None or not self.round_times
            else self.round_times[consensus[1]],
            "deadlocks_detected": self.deadlocks,
            "fallback_plans": self.fallbacks,
            "teleports": self.teleports,
            "total_cost": round(self.total_cost, 4),
            "planning_ms_mean": round(float(np.mean(ms)), 4),
            "planning_ms_max": round(float(np.max(ms)), 4),
            "sim_time_s": round(sim_time, 4),
            "wall_s": round(wall, 3),
            "real_time_factor": round(sim_time / wall, 3) if wall > 0 else "",
        })
