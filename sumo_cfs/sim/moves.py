"""The controlled vehicles' moves, all vehicles in one pass where it can be: the tracking step
along the new plans and ``moveToXY``, the executed steps' metrics, the release at the route's end
(a collaborator of the co-simulation loop, :mod:`sumo_cfs.sim.loop`)."""

from __future__ import annotations

import math
import time

import numpy as np

from ..config import ScenarioConfig
from ..planning.coordinator import RoundPlanner
from ..planning.params import PlannerParams
from ..vehicle import make_controller
from ..vehicle.model import VehicleState, bicycle_steps, states_of
from ..vehicle.pursuit import PursuitController
from ..vehicle.tracking import CREEP_SPEED, TrackingController, ideal_tracking
from .control import Supervisor
from .ends import EndWatch
from .executed import ExecutedBounds
from .fleet import Fleet
from .stats import RunStats
from .sumo.session import SumoSession
from .sumo.sumo_api import Traffic

GOAL_TOLERANCE = 0.5  # a free-space vehicle within this of its goal has arrived [m]
END_MARGIN = 30.0  # a lane-following vehicle this close to its route's end is released [m]


class Mover:
    """Moves the fleet along its plans and writes the poses into SUMO."""

    def __init__(self, cfg: ScenarioConfig, p: PlannerParams, sumo: SumoSession, fleet: Fleet,
                 coord: RoundPlanner, supervisor: Supervisor, bounds: ExecutedBounds | None,
                 stats: RunStats) -> None:
        self.cfg, self.p, self.sumo, self.fleet, self.coord = cfg, p, sumo, fleet, coord
        self.supervisor, self.bounds, self.stats = supervisor, bounds, stats
        # ORCA's agents are holonomic: they move exactly along their new velocity
        self.tracking = "ideal" if cfg.planner.kind == "orca" else cfg.sim.tracking
        self.controller: PursuitController | TrackingController = make_controller(
            cfg.sim.controller, cfg.sim.wheelbase, p.T_r)
        self.ends = EndWatch()

    def track(self, t: float, results: dict, hand_back: dict[str, str],
              background: Traffic) -> list[tuple]:
        """Move the vehicles of ``results`` but those handed back one ``T_r`` along their new
        plans (ideal tracking, or the low-level controller on the bicycle model, all vehicles in
        one pass under the default pursuit controller) and write their poses into SUMO."""
        p, fleet, events = self.p, self.fleet, []
        ids = [vid for vid in results if vid not in hand_back]
        res = [results[vid] for vid in ids]
        sts = [fleet.states[vid] for vid in ids]
        bounds, lead, paths = self.bounds, {}, {}
        if bounds is not None:  # the leaders: bounds on, and the gap metric either way
            bounded = [vid for vid in ids if vid in fleet.taken_over]
            paths = {vid: fleet.spec[vid].route.path for vid in bounded}
            lead = bounds.leaders(bounded, fleet.states, fleet.size, paths, background)
            if not bounds.enabled:
                lead = {}
        if self.tracking == "ideal":
            sim = self.cfg.sim
            keep = {kind: sim.for_vehicles(kind).reverse_keeps_heading for kind in (False, True)}
            nxt = [ideal_tracking(r.plan.points, r.plan.t0, t + p.T_r, p.T_s, st.theta,
                                  math.inf if keep[vid in fleet.taken_over] else CREEP_SPEED)
                   for vid, r, st in zip(ids, res, sts, strict=True)]
            if lead:
                nxt = bounds.bound_states(t, ids, sts, nxt, lead, paths, events)
            acc = [(n.v - st.v) / p.T_r for n, st in zip(nxt, sts, strict=True)]
            steer = [0.0] * len(ids)
            fleet.commands.update(zip(ids, zip(acc, steer, strict=True), strict=True))
            fleet.states = dict(zip(ids, nxt, strict=True))
            cols = tuple(np.array([(n.x, n.y, n.theta, n.v) for n in nxt], dtype=float)
                         .reshape(-1, 4).T)
        else:
            x, y, th, v = fleet.columns_of(ids, sts)
            plans = [r.plan.points for r in res]
            t0 = np.array([r.plan.t0 for r in res], dtype=float)
            if isinstance(self.controller, PursuitController):
                a, delta = self.controller.control_all(x, y, th, v, plans, t0, t, p.T_s)
            else:
                a, delta = np.array([self.controller.control(st, pl, q, t, p.T_s) for st, pl, q
                                     in zip(sts, plans, t0.tolist(), strict=True)]).reshape(-1, 2).T
            if lead:
                a, delta = bounds.bound_controls(t, ids, v, th, a, delta, lead, paths, events)
            cols = bicycle_steps(x, y, th, v, a, delta, p.T_r, self.cfg.sim.wheelbase)
            acc, steer = a.tolist(), delta.tolist()
            fleet.commands.update(zip(ids, zip(acc, steer, strict=True), strict=True))
            fleet.states = dict(zip(ids, states_of(*(c.tolist() for c in cols)), strict=True))
        if bounds is not None:
            self._observe(ids, sts)
        fleet.columns = (ids, list(fleet.states.values()), *cols)  # for state_columns
        fleet.command_columns = (ids, acc, steer)  # for the next record's trajectory rows
        t1 = time.perf_counter()
        self.sumo.move_all(ids, *cols[:3])
        self.stats.time_move += time.perf_counter() - t1
        return events

    def _observe(self, ids: list[str], sts: list[VehicleState]) -> None:
        """The executed steps' metrics of the taken-over vehicles among ``ids`` (states before)."""
        sup, own = self.supervisor, self.fleet.own_max_speed
        taken = [k for k, vid in enumerate(ids) if vid in self.fleet.taken_over]
        lanes = self.sumo.lane_ids([ids[k] for k in taken])
        limits = [min(sup.lane_speed(lane), own.get(ids[k], math.inf)) if lane else math.nan
                  for k, lane in zip(taken, lanes, strict=True)]
        self.bounds.observe([ids[k] for k in taken], [sts[k] for k in taken],
                            [self.fleet.states[ids[k]] for k in taken], limits)

    def release_finished(self, t: float) -> list[tuple]:
        """Vehicles at their goal or near their route's end leave control: inserted ones are
        removed, taken-over ones are handed back to SUMO, which drives them to their arrival."""
        fleet = self.fleet
        ids, x, y, _, _ = fleet.state_columns()
        last = fleet.end_columns  # the paths and margins of the last call's vehicles: the same fleet's
        if last is None or last[0] != ids:
            paths = [fleet.spec[vid].route.path for vid in ids]
            last = fleet.end_columns = (ids, paths, [END_MARGIN if q.extend else GOAL_TOLERANCE
                                                     for q in paths])
        done = self.ends.done(ids, x, y, last[1], last[2])
        events = []
        for vid in done:
            if vid in fleet.taken_over:
                lane = self.sumo.release(vid, speed=fleet.states[vid].v)
                fleet.taken_over.discard(vid)
                events.append((t, "released", vid, "", f"lane={lane}"))
            else:
                self.sumo.remove(vid)
                events.append((t, "arrived", vid, "", ""))
            self.coord.remove(vid)
            self.supervisor.forget(vid)
            if self.bounds is not None:
                self.bounds.forget(vid)
            del fleet.states[vid]
            fleet.arrived.append(vid)
        return events
