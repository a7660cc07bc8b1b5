"""The controlled vehicles' per-step work in the bridge, all vehicles in one pass where it can be:
the planner rows, the tracking step and ``moveToXY``, the states as columns, the release at the
route's end (a mixin of the co-simulation loop, :mod:`sumo_cfs.sim.cosim`)."""

from __future__ import annotations

import itertools
import math
import operator
import time
from typing import TYPE_CHECKING

import numpy as np

from ..config import ScenarioConfig
from ..planning.coordinator import RoundPlanner
from ..planning.params import PlannerParams
from ..planning.plans import Plan
from ..results.writer import RunWriter, round4
from ..scenarios.routes import ControlledSpec
from ..vehicle.model import VehicleState, bicycle_steps, states_of
from ..vehicle.pursuit import PursuitController
from ..vehicle.tracking import CREEP_SPEED, TrackingController, ideal_tracking
from .control import Supervisor
from .ends import EndWatch
from .executed import ExecutedBounds
from .stats import RunStats
from .sumo.session import SumoSession
from .sumo.sumo_api import Traffic

GOAL_TOLERANCE = 0.5  # a free-space vehicle within this of its goal has arrived [m]
END_MARGIN = 30.0  # a lane-following vehicle this close to its route's end is released [m]


class Fleet:
    """Per-step work on the controlled vehicles (a mixin of the co-simulation loop)."""

    cfg: ScenarioConfig
    p: PlannerParams
    t: float
    sumo: SumoSession
    w: RunWriter
    coord: RoundPlanner
    spec: dict[str, ControlledSpec]
    states: dict[str, VehicleState]
    commands: dict[str, tuple[float, float]]
    controller: PursuitController | TrackingController
    tracking: str
    supervisor: Supervisor
    bounds: ExecutedBounds | None
    own_max_speed: dict[str, float]
    background: Traffic
    taken_over: set[str]
    arrived: list[str]
    ends: EndWatch
    _columns: tuple | None
    size: dict[str, tuple[float, float]]
    _last_pos: dict[str, tuple[float, float]]
    _last_rec: tuple[list[str], np.ndarray, np.ndarray] | None
    _sizes: tuple[list[str], np.ndarray, np.ndarray] | None
    _command_cols: tuple[list[str], list[float], list[float]] | None
    _ends: tuple[list[str], list, list[float]] | None
    stats: RunStats

    if TYPE_CHECKING:  # provided by the loop's Supervision
        def _hand_back(self, vid: str, why: str) -> list[tuple]: ...

    def _replan(self, vid: str, spec: ControlledSpec, st: VehicleState, t: float,
                initial_plan: Plan | None = None) -> None:
        """A fresh planner for ``vid`` along ``spec``'s route from ``st`` (a recovery, a user's new
        route), with the collision geometry it was first added with."""
        self.coord.remove(vid)
        geometry = (self.cfg.planner.geometry_for(self.cfg.controlled is not None)
                    if vid in self.taken_over else None)
        self.coord.add(vid, spec.route, spec.v_des, st, t, initial_plan=initial_plan,
                       capacity=max(1, len(self.states) - 1), size=self.size[vid],
                       geometry=geometry)

    def _planner_stats(self, t: float, results: dict) -> list[tuple]:
        """The round's rows of planner.csv (and plans.csv), in one pass; the run's totals."""
        if not results:
            return []
        planners = self.coord.planners
        res = list(results.values())
        secs = [r.planning_seconds for r in res]
        solver = [r.solver_seconds for r in res]
        self.stats.round_ms.append(sum(secs) * 1e3)
        self.stats.time_solver += sum(solver)
        ms = (np.array(secs, dtype=float) * 1e3).tolist()
        # the three rounded columns at once (round4: Python's round, compiled)
        rounded = zip(round4(ms), round4(np.array(solver, dtype=float) * 1e3),
                      round4([r.plan_change for r in res]), strict=True)
        rows = [(t, vid, r.status, int(r.fallback), r.cfs_iterations, r.osqp_iterations, q, u,
                 r.active_constraints, len(r.neighbours), c,
                 "resolving" if (pl := planners[vid]).v_des != pl.v_des_original else "normal",
                 pl.v_des, r.objective) for (vid, r), (q, u, c) in zip(results.items(), rounded, strict=True)]
        self.stats.plan_ms += ms
        for row in rows:  # one at a time, as the totals always were
            self.stats.total_cost += row[13]
            self.stats.fallbacks += row[3]
        self.w.buffered("planner", rows)
        # those rejected are plan_rejected events
        events = [(t, "fallback", vid, "", r.status) for vid, r in results.items()
                  if r.fallback and not r.status.startswith("rejected")]
        if self.w.writes("plans"):
            for vid, r in results.items():
                pts = r.plan.points
                self.w.columns("plans", ([t] * len(pts), [vid] * len(pts), range(1, len(pts) + 1),
                                         pts[:, 0], pts[:, 1]))
        return events

    def _track(self, t: float, results: dict, hand_back: dict[str, str]) -> list[tuple]:
        """Hand back those that go back to SUMO; move the others one ``T_r`` along their new
        plans (ideal tracking, or the low-level controller on the bicycle model, all vehicles in
        one pass under the default pursuit controller) and write their poses into SUMO."""
        p, events = self.p, []
        for vid in hand_back:
            events += self._hand_back(vid, hand_back[vid])
        ids = [vid for vid in results if vid not in hand_back]
        res = [results[vid] for vid in ids]
        sts = [self.states[vid] for vid in ids]
        bounds, lead, paths = self.bounds, {}, {}
        if bounds is not None:  # the leaders: bounds on, and the gap metric either way
            bounded = [vid for vid in ids if vid in self.taken_over]
            paths = {vid: self.spec[vid].route.path for vid in bounded}
            lead = bounds.leaders(bounded, self.states, self.size, paths, self.background)
            if not bounds.enabled:
                lead = {}
        if self.tracking == "ideal":
            sim = self.cfg.sim
            keep = {kind: sim.for_vehicles(kind).reverse_keeps_heading for kind in (False, True)}
            nxt = [ideal_tracking(r.plan.points, r.plan.t0, t + p.T_r, p.T_s, st.theta,
                                  math.inf if keep[vid in self.taken_over] else CREEP_SPEED)
                   for vid, r, st in zip(ids, res, sts, strict=True)]
            if lead:
                nxt = bounds.bound_states(t, ids, sts, nxt, lead, paths, events)
            acc = [(n.v - st.v) / p.T_r for n, st in zip(nxt, sts, strict=True)]
            steer = [0.0] * len(ids)
            self.commands.update(zip(ids, zip(acc, steer, strict=True), strict=True))
            self.states = dict(zip(ids, nxt, strict=True))
            cols = tuple(np.array([(n.x, n.y, n.theta, n.v) for n in nxt], dtype=float)
                         .reshape(-1, 4).T)
        else:
            x, y, th, v = self._columns_of(ids, sts)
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
            self.commands.update(zip(ids, zip(acc, steer, strict=True), strict=True))
            self.states = dict(zip(ids, states_of(*(c.tolist() for c in cols)), strict=True))
        if bounds is not None:
            self._observe(ids, sts)
        self._columns = (ids, list(self.states.values()), *cols)  # for _state_columns
        self._command_cols = (ids, acc, steer)  # for the next _record's trajectory rows
        t1 = time.perf_counter()
        self.sumo.move_all(ids, *cols[:3])
        self.stats.time_move += time.perf_counter() - t1
        return events

    def _observe(self, ids: list[str], sts: list[VehicleState]) -> None:
        """The executed steps' metrics of the taken-over vehicles among ``ids`` (states before)."""
        sup, own = self.supervisor, self.own_max_speed
        taken = [k for k, vid in enumerate(ids) if vid in self.taken_over]
        lanes = self.sumo.lane_ids([ids[k] for k in taken])
        limits = [min(sup.lane_speed(lane), own.get(ids[k], math.inf)) if lane else math.nan
                  for k, lane in zip(taken, lanes, strict=True)]
        self.bounds.observe([ids[k] for k in taken], [sts[k] for k in taken],
                            [self.states[ids[k]] for k in taken], limits)

    def _columns_of(self, ids: list[str], sts: list[VehicleState]) -> tuple[np.ndarray, ...]:
        """The x, y, theta, v columns of the states ``sts`` of ``ids``: those the last tracking
        made while they are still its states (the same objects), or else read from them."""
        c = self._columns
        if c is not None and c[0] == ids and all(map(operator.is_, c[1], sts)):
            return c[2:]
        return tuple(np.array([(st.x, st.y, st.theta, st.v) for st in sts], dtype=float)
                     .reshape(-1, 4).T)

    def _state_columns(self) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The controlled vehicles' ids and x, y, theta, v columns: those the tracking made while
        the states are still the ones it made (the same objects), or else read from the states."""
        ids, sts = list(self.states), list(self.states.values())
        cols = self._columns_of(ids, sts)
        self._columns = (ids, sts, *cols)
        return ids, *cols

    def _add_path_lengths(self, ids: list[str], x: np.ndarray, y: np.ndarray) -> None:
        """Add each vehicle's move since its last record to its path length: for the same vehicles
        as the last record's (every step but those in which the fleet changed) in one pass, else
        one by one from the last position of each (the last record's kept in ``_last_pos`` then)."""
        last, pl = self._last_rec, self.stats.path_length
        self._last_rec = (ids, x.copy(), y.copy())
        if last is not None and last[0] == ids:
            d = map(math.hypot, (x - last[1]).tolist(), (y - last[2]).tolist())
            pl.update(zip(ids, map(operator.add, map(pl.get, ids, itertools.repeat(0.0)), d),
                          strict=True))
            return
        if last is not None:
            self._last_pos.update(zip(last[0], zip(last[1].tolist(), last[2].tolist(), strict=True),
                                      strict=True))
        for vid, xi, yi in zip(ids, x.tolist(), y.tolist(), strict=True):
            q = self._last_pos.get(vid)
            if q is not None:
                pl[vid] = pl.get(vid, 0.0) + math.hypot(xi - q[0], yi - q[1])

    def _half_sizes(self, ids: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """The half-lengths and half-widths of the controlled ``ids``: those of the last call for
        the same vehicles (a take-over starts anew: a vehicle's size is set there)."""
        last = self._sizes
        if last is None or last[0] != ids:
            size = [self.size[vid] for vid in ids]
            last = self._sizes = (ids, np.array([h[0] for h in size], dtype=float),
                                  np.array([h[1] for h in size], dtype=float))
        return last[1], last[2]

    def _release_finished(self) -> list[tuple]:
        """Vehicles at their goal or near their route's end leave control: inserted ones are
        removed, taken-over ones are handed back to SUMO, which drives them to their arrival."""
        ids, x, y, _, _ = self._state_columns()
        last = self._ends  # the paths and margins of the last call's vehicles: the same fleet's
        if last is None or last[0] != ids:
            paths = [self.spec[vid].route.path for vid in ids]
            last = self._ends = (ids, paths, [END_MARGIN if q.extend else GOAL_TOLERANCE for q in paths])
        done = self.ends.done(ids, x, y, last[1], last[2])
        events = []
        for vid in done:
            if vid in self.taken_over:
                lane = self.sumo.release(vid, speed=self.states[vid].v)
                self.taken_over.discard(vid)
                events.append((self.t, "released", vid, "", f"lane={lane}"))
            else:
                self.sumo.remove(vid)
                events.append((self.t, "arrived", vid, "", ""))
            self.coord.remove(vid)
            self.supervisor.forget(vid)
            if self.bounds is not None:
                self.bounds.forget(vid)
            del self.states[vid]
            self.arrived.append(vid)
        return events
