"""Per-vehicle supervision in the bridge: the plausibility guard, recovery and hand-back decisions.

* **Guard.** Every new plan of a guarded vehicle is checked
  (:func:`~sumo_cfs.planning.guard.check_plan`); a rejected one is replaced by the fallback plan
  and recorded as ``rejected: <why>``.
* **Recovery.** A vehicle whose replanning falls back (or is rejected) ``recovery_after`` times in
  a row is re-planned from its current state along its lane: a fresh planner (previous plan a
  straight plan along the lane centreline from its projection, no duals, its original desired
  speed). If it falls back as many times again without a plan in between, or it is off every
  lane when it should recover, a taken-over vehicle is handed back to SUMO on a lane of its
  route; a configured one is recovered again (SUMO has no driver for it).
* **Off the road.** A taken-over vehicle with no lane centreline within ``offroad_distance`` for
  more than ``offroad_after`` seconds is handed back.

:class:`Supervisor` decides (no SUMO calls); :class:`Supervision`, a collaborator of the bridge's
loop (:mod:`sumo_cfs.sim.loop`), acts on its decisions.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..config import ControlSelector, ScenarioConfig, SimConfig
from ..planning.coordinator import RoundPlanner
from ..planning.fallback import A_BRAKE, fallback_plan
from ..planning.guard import GuardLimits, check_plan
from ..planning.params import PlannerParams
from ..planning.plans import Plan, PlanResult
from ..planning.reference import Path as RefPath
from ..planning.reference import Route
from ..planning.rejoin import rejoin
from ..planning.stopline import StopLine
from ..results.traffic import finished_trips
from ..scenarios.routes import ScenarioError, read_net, take_over_spec
from ..vehicle.model import VehicleState
from .executed import ExecutedBounds
from .fleet import Fleet
from .stats import RunStats
from .sumo.session import SumoError, SumoSession

RECOVER, HAND_BACK = "recover", "hand_back"


@dataclass
class _Health:
    falling: int = 0  # consecutive fallback or rejected replannings
    recovered: bool = False  # recovered since its last accepted plan
    off_since: float | None = None  # off the road since this time [s]


def lane_plan(path: RefPath, state: VehicleState, t: float, T_s: float, H: int) -> Plan:
    """A straight plan along ``path`` from the projection of the vehicle, at its speed."""
    s0 = path.project(np.array([[state.x, state.y]]))[0][0]
    return Plan(path.at(s0 + state.v * T_s * np.arange(H))[0], t, T_s)


def trip_ids(tripinfo: Path) -> set[str]:
    """The ids of the vehicles with a finished trip in SUMO's ``tripinfo.xml`` (none if it is
    missing; see :func:`~sumo_cfs.results.traffic.finished_trips`)."""
    return {el.get("id", "") for el in finished_trips(tripinfo)}


class Supervisor:
    """Guard, recovery and hand-back decisions for the controlled vehicles of one run."""

    def __init__(self, sim: SimConfig, net_file: Path, T_s: float, T_r: float,
                 bounded: bool = False) -> None:
        self.sim, self.net_file, self.T_s, self.T_r = sim, net_file, T_s, T_r
        # the taken-over vehicles' steps are bounded (sim/executed.py), heading and reversing too:
        # a plan's turn is then no reason to reject it
        self.bounded = bounded
        self._health: dict[str, _Health] = {}
        self._limits: dict[tuple[float, float, float, bool], GuardLimits] = {}  # by limits' arguments
        self._lane_speed: dict[str, float] = {}

    def lane_speed(self, lane: str) -> float:
        """The speed limit of SUMO's ``lane`` [m/s] (cached), NaN off the road (``''``)."""
        speed = self._lane_speed.get(lane)
        if speed is None:
            speed = self._lane_speed[lane] = (read_net(self.net_file).getLane(lane).getSpeed()
                                              if lane else math.nan)
        return speed

    def along_route(self, st: VehicleState, route: Route) -> bool:
        """Whether the vehicle heads within ``executed_heading_deg`` of its route's direction, as
        its bounded steps keep it; turned further (placed, or turned by SUMO) no step brings it
        back, and a plan's turn is a fault again."""
        s, _ = route.path.project(np.array([[st.x, st.y]]))
        tangent = route.path.at(s)[1][0]
        dev = math.remainder(st.theta - math.atan2(tangent[1], tangent[0]), 2 * math.pi)
        return abs(dev) <= math.radians(self.sim.executed_heading_deg) + 1e-9

    def limits(self, v_des: float, lane_speed: float, own_max_speed: float,
               bounded: bool = False, steps_bounded: bool = False) -> GuardLimits:
        """The guard's limits for a vehicle with desired speed ``v_des`` now (raised while it
        breaks a deadlock) on a lane with limit ``lane_speed`` (NaN off the road) and vType
        ``maxSpeed`` ``own_max_speed`` [m/s]: speed <= factor x max(v_des, min(lane, maxSpeed)).
        Made once per combination (they are few: the lanes' limits, the vehicles' speeds).
        ``bounded``: its steps are bounded (:mod:`.executed`) and it heads along its route, so a
        plan's turn is no reason; ``steps_bounded``: its steps are bounded, so its next step is
        measured from the plan's start if it is within ``offroad_distance`` of the vehicle
        (:attr:`GuardLimits.plan_start_within`)."""
        key = (v_des, lane_speed, own_max_speed, bounded, steps_bounded)
        limits = self._limits.get(key)
        if limits is None:
            if len(self._limits) > 4096:  # desired speeds raised while breaking deadlocks vary
                self._limits.clear()
            limits = self._limits[key] = self._make_limits(v_des, lane_speed, own_max_speed,
                                                           bounded, steps_bounded)
        return limits

    def _make_limits(self, v_des: float, lane_speed: float, own_max_speed: float,
                     bounded: bool, steps_bounded: bool) -> GuardLimits:
        s = self.sim
        lane = 0.0 if math.isnan(lane_speed) else min(lane_speed, own_max_speed)
        heading = math.inf if bounded else math.radians(s.guard_heading_deg)
        return GuardLimits(max(v_des, lane) * s.guard_speed_factor, s.guard_accel, heading,
                           s.guard_road_margin,
                           road_points=2 + math.ceil(2 * self.T_r / self.T_s - 1e-9),
                           plan_start_within=(s.offroad_distance
                                              if steps_bounded and s.guard_from_plan_start
                                              else 0.0))

    def check(self, res: PlanResult, previous: Plan, t: float, state: VehicleState,
              limits: GuardLimits, route: Route, stop: StopLine | None = None) -> PlanResult:
        """``res``, or the fallback plan in its place when its new plan is implausible (braking
        to an active ``stop`` line rather than through it)."""
        if res.fallback:
            return res
        why = check_plan(res.plan.points, self.T_s, (state.x, state.y), state.theta, limits, route)
        if why is None:
            return res
        plan = fallback_plan(previous, t, len(res.plan.points), state.position, state.v, A_BRAKE,
                             stop=stop)
        return replace(res, plan=plan, status=f"rejected: {why}", fallback=True, clearance={})

    def after_replanning(self, vid: str, fell_back: bool) -> str | None:
        """Count a replanning; ``RECOVER`` or ``HAND_BACK`` when the vehicle has fallen back
        ``recovery_after`` times in a row (``HAND_BACK`` if it has recovered since its last plan)."""
        h = self._health.get(vid) or self._health.setdefault(vid, _Health())
        if not fell_back:
            h.falling, h.recovered = 0, False
            return None
        h.falling += 1
        if h.falling < self.sim.recovery_after:
            return None
        h.falling = 0
        if h.recovered:
            return HAND_BACK
        h.recovered = True
        return RECOVER

    def off_road_too_long(self, vid: str, t: float, state: VehicleState, lane_id: str) -> bool:
        """Track whether the vehicle is off the road; True once it has been for ``offroad_after``."""
        h = self._health.get(vid) or self._health.setdefault(vid, _Health())
        if not self.is_off_road(state, lane_id):
            h.off_since = None
            return False
        if h.off_since is None:
            h.off_since = t
        return t - h.off_since > self.sim.offroad_after - 1e-9

    def is_off_road(self, state: VehicleState, lane_id: str) -> bool:
        """No lane centreline within ``offroad_distance`` of the centre (SUMO's lane first)."""
        if lane_id:
            return False
        return self.nearest_lane(state) is None

    def nearest_lane(self, state: VehicleState):
        """The sumolib lane nearest to the vehicle's centre within ``offroad_distance``, or None."""
        lanes = read_net(self.net_file).getNeighboringLanes(state.x, state.y, self.sim.offroad_distance,
                                                             includeJunctions=True)
        return min(lanes, key=lambda ld: (ld[1], ld[0].getID()))[0] if lanes else None

    def forget(self, vid: str) -> None:
        self._health.pop(vid, None)


class Supervision:
    """The loop's guard, recovery and hand-back actions on the :class:`Supervisor`'s decisions."""

    def __init__(self, cfg: ScenarioConfig, net_file: Path, p: PlannerParams, sumo: SumoSession,
                 fleet: Fleet, coord: RoundPlanner, supervisor: Supervisor,
                 bounds: ExecutedBounds | None, stats: RunStats,
                 selector: ControlSelector | None) -> None:
        self.cfg, self.net_file, self.p, self.sumo = cfg, net_file, p, sumo
        self.fleet, self.coord, self.supervisor, self.bounds = fleet, coord, supervisor, bounds
        self.stats, self.selector = stats, selector

    def guard(self, t: float, previous: dict, stops: dict | None,
              events: list) -> Callable[[str, PlanResult], PlanResult]:
        """The guard on a new plan of round ``t`` (``previous``: the plans before it), appending a
        ``plan_rejected`` event to ``events`` for each plan it replaces by the fallback."""
        sim, sup = self.cfg.sim, self.supervisor

        def check(vid: str, res: PlanResult) -> PlanResult:
            taken = vid in self.fleet.taken_over
            if not sim.guard or not (taken or sim.guard_configured):
                return res
            st, pl = self.fleet.states[vid], self.coord.planners[vid]
            lane_speed = sup.lane_speed(self.sumo.lane_id(vid) if taken else "")
            steps = taken and sup.bounded
            limits = sup.limits(pl.v_des, lane_speed, self.fleet.own_max_speed.get(vid, math.inf),
                                steps and sup.along_route(st, pl.route), steps)
            checked = sup.check(res, previous[vid], t, st, limits, pl.route,
                                (stops or {}).get(vid))
            if checked is not res:
                pl.plan = checked.plan  # broadcast the fallback, not the rejected plan
                self.stats.rejected += 1
                events.append((t, "plan_rejected", vid, "", checked.status))
            return checked

        return check

    def supervise(self, t: float, results: dict, previous: dict,
                   stops: dict | None = None, checked: bool = False) -> tuple[dict, dict, list]:
        """The guard on each new plan (unless the round has ``checked`` them already, see
        :meth:`guard`), then recovery and hand-back decisions.

        Returns the results (rejected plans replaced by their fallback), the vehicles to hand back
        with the reason, and the events."""
        sim, sup, events, hand_back = self.cfg.sim, self.supervisor, [], {}
        guard = None if checked else self.guard(t, previous, stops, events)
        for vid, res in results.items():
            st = self.fleet.states[vid]
            taken = vid in self.fleet.taken_over
            lane = self.sumo.lane_id(vid) if taken else ""
            if guard is not None:
                results[vid] = res = guard(vid, res)
            action = sup.after_replanning(vid, res.fallback)
            if taken and sup.off_road_too_long(vid, t, st, lane):
                hand_back[vid] = f"off the road for {sim.offroad_after:g} s"
            elif action == HAND_BACK and taken:
                hand_back[vid] = f"{2 * sim.recovery_after} fallbacks"
            elif action is not None:
                why = self._recover(vid, t, lane)
                if why is None:
                    events.append((t, "recovered", vid, "", f"after {sim.recovery_after} fallbacks"))
                else:
                    hand_back[vid] = why
        return results, hand_back, events

    def _recover(self, vid: str, t: float, lane: str) -> str | None:
        """Re-plan ``vid`` from its current state along its lane: a fresh planner whose previous
        plan runs along the lane centreline. A taken-over vehicle gets a new reference from its
        lane along its take-over route, from its centre if it is beside the lane, heads along
        its route and its steps are bounded (:func:`~sumo_cfs.planning.rejoin.rejoin`); returns
        why it must be handed back instead, if it must."""
        st, spec = self.fleet.states[vid], self.fleet.spec[vid]
        if vid in self.fleet.taken_over:
            near = read_net(self.net_file).getLane(lane) if lane else self.supervisor.nearest_lane(st)
            if near is None:
                return "off every lane"
            index = spec.target_lane if near.getEdge().isSpecial() else near.getIndex()
            sel = self.selector
            try:
                spec = take_over_spec(vid, st, list(spec.edges), index, spec.v_des, self.cfg,
                                      self.net_file, sel, vclass=spec.vclass)
            except ScenarioError as exc:
                return f"no lane to recover on: {exc}"
            sim, sup = self.cfg.sim, self.supervisor
            if sup.bounded:  # beside its lane: back into it over a lane change's length, if it
                # heads that way (turned across it, as after a collision, it is a fault still)
                back = rejoin(spec.route, (st.x, st.y),
                              max(sim.lane_change_min, st.v * sim.lane_change_time),
                              sim.guard_road_margin)
                if back is not spec.route and sup.along_route(st, back):
                    spec = replace(spec, route=back)
            self.fleet.spec[vid] = spec
        p = self.p
        self.fleet.replan(self.coord, vid, spec, st, t, lane_plan(spec.route.path, st, t, p.T_s, p.H))
        self.stats.recoveries += 1
        return None

    def hand_back(self, t: float, vid: str, why: str) -> list[tuple]:
        """Give a taken-over vehicle back to SUMO on a lane of its route (or, if no lane of its
        route continues it, remove it)."""
        st = self.fleet.states[vid]
        try:
            lane = self.sumo.release(vid, speed=st.v)
            event = (t, "handed_back", vid, "", f"{why}; lane={lane}")
        except SumoError as exc:
            self.sumo.remove(vid)
            event = (t, "removed", vid, "", f"{why}; {exc.detail}")
        self.fleet.taken_over.discard(vid)
        self.fleet.handed_back.add(vid)
        self.coord.remove(vid)
        self.supervisor.forget(vid)
        if self.bounds is not None:
            self.bounds.forget(vid)
        self.fleet.commands.pop(vid, None)
        self.fleet.arrived.append(vid)
        return [event]

