"""ORCA as a round planner: the RVO baseline of the paper's Table III, behind the coordinators'
interface so the simulation loop runs it like CFS-DMPC.

Every round each agent gets a new velocity from :func:`~sumo_cfs.planning.orca.orca_velocities`
(all agents from the same snapshot, as in RVO2) and "plans" a straight line at that velocity over
the horizon; under ideal tracking the vehicle moves by ``v T_r`` along it, which is ORCA's own
holonomic update. Choices, stated once:

- preferred velocity: ``v_des`` towards the point of the vehicle's reference ``lookahead`` [s]
  ahead (on a lane: back onto and along the lane; in free space: straight to the goal, landing on
  it); in free space with a small deterministic keep-right bias against ORCA's symmetric
  deadlocks (on a lane the bias would hold the vehicle off the centreline);
- safety: CFS-DMPC keeps each vehicle's circle of radius ``r`` out of the others' rectangles;
  ORCA works on discs, so the rectangle is replaced by its circumscribed disc (radius
  ``R = sqrt(l^2 + w^2)``) and two agents' centres keep ``r + R`` apart: every disc has half that
  radius, and discs apart means footprints apart. With each vehicle's own size (and the obstacles'
  own sizes) an agent's disc is ``max(R_i, (r + R_i) / 2)``, the same for the planner's rectangle
  and never smaller than the circumscribed disc of a long vehicle;
- the speed limit of the velocity disc is each agent's desired speed.

Non-communicating obstacles (``external``) are ORCA agents that keep their current velocity: the
ego then takes the whole avoidance instead of half, as RVO2 does for non-reciprocating agents.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from ..vehicle.model import VehicleState
from .cfs_dmpc import objective
from .coordinator import RoundResult
from .orca import OrcaParams, agent_orca_lines, neighbours
from .orca_lp import linear_program2, linear_program3
from .params import PlannerParams
from .plans import Obstacle, Plan, PlanResult
from .reference import Route

BIAS_ANGLE = 0.05  # keep-right turn of the cruising preferred velocity [rad]


@dataclass
class OrcaAgent:
    """One ORCA vehicle: its reference, desired speed and last plan."""

    route: Route
    v_des: float
    plan: Plan
    v_des_original: float = 0.0
    radius: float = 0.0  # its disc [m]


class OrcaCoordinator:
    """Reciprocal velocity obstacles for the controlled vehicles (see the module docstring)."""

    def __init__(self, params: PlannerParams, time_horizon: float = 2.0,
                 lookahead: float = 1.0) -> None:
        self.p = params
        self.time_horizon = time_horizon  # ORCA's tau [s]
        self.lookahead = lookahead  # [s]
        self.planners: dict[str, OrcaAgent] = {}

    def disc(self, l: float | None, w: float | None) -> float:
        """The disc radius [m] of a vehicle of half sizes ``l``, ``w`` (default: the planner's)."""
        R = math.hypot(self.p.l if l is None else l, self.p.w if w is None else w)
        return max(R, (self.p.r + R) / 2)

    def add(self, vid: str, route: Route, v_des: float, state: VehicleState, t: float,
            initial_plan: Plan | None = None, capacity: int | None = None,
            size: tuple[float, float] | None = None, geometry: str | None = None) -> None:
        if (geometry or self.p.geometry) != "paper":
            raise ValueError("ORCA has the paper's collision geometry (discs) only")
        self.planners[vid] = OrcaAgent(route, v_des, initial_plan or self._line(
            state.position, state.v * np.array([math.cos(state.theta), math.sin(state.theta)]), t),
            v_des_original=v_des, radius=self.disc(*(size or (None, None))))

    def remove(self, vid: str) -> None:
        self.planners.pop(vid, None)

    def plans(self) -> dict[str, Plan]:
        return {vid: a.plan for vid, a in self.planners.items()}

    def _line(self, x_c, velocity, t: float) -> Plan:
        p = self.p
        return Plan(np.asarray(x_c, dtype=float) + np.arange(p.H)[:, None] * p.T_s
                    * np.asarray(velocity, dtype=float), t, p.T_s)

    def preferred_velocity(self, agent: OrcaAgent, x_c: np.ndarray) -> np.ndarray:
        """``v_des`` towards the reference point ``lookahead`` ahead; landing on a free-space goal."""
        path = agent.route.path
        s0 = float(path.project(x_c[None])[0][0])
        speed = path.speed_at(s0, agent.v_des)  # v_des, capped by the route's speed profile
        target = path.at(np.array(s0 + speed * self.lookahead))[0]
        to = target - x_c
        dist = float(np.hypot(*to))
        if dist < 1e-9:
            return np.zeros(2)
        if not path.extend and path.length - s0 <= speed * self.lookahead:
            speed = min(speed, dist / self.p.T_r)  # the last steps land exactly on the goal
        elif not path.extend:
            c, s = math.cos(BIAS_ANGLE), math.sin(BIAS_ANGLE)
            to = np.array([c * to[0] + s * to[1], c * to[1] - s * to[0]])
        return to / dist * speed

    def round(self, t: float, states: dict[str, VehicleState],
              external: list[Obstacle] | None = None) -> RoundResult:
        """New velocities for every agent at time ``t`` [s], each as a straight-line plan."""
        start = time.perf_counter()
        p = self.p
        ids = list(self.planners)
        ext = external or []
        pos = np.array([states[v].position for v in ids] + [o.position for o in ext], dtype=float)
        vel = [states[v].v * np.array([math.cos(states[v].theta), math.sin(states[v].theta)])
               for v in ids]
        vel += [velocity_at(o.plan, t) for o in ext]
        vel = np.array(vel, dtype=float).reshape(-1, 2)
        v_max = max(a.v_des for a in self.planners.values())
        radii = [self.planners[v].radius for v in ids] + [self.disc(o.l, o.w) for o in ext]
        big = max(radii)  # the neighbour range covers the largest discs
        orca = OrcaParams(radius=big, time_horizon=self.time_horizon,
                          neighbour_dist=min(p.sensing_radius,
                                             2 * v_max * self.time_horizon + 2 * big),
                          max_neighbours=p.max_neighbours, max_speed=v_max)
        lines = agent_orca_lines(pos, vel, orca, p.T_r, radii)
        near = neighbours(pos, orca)  # the order agent_orca_lines gives each agent's lines in
        names = ids + [o.id for o in ext]
        results: dict[str, PlanResult] = {}
        for k, vid in enumerate(ids):
            agent = self.planners[vid]
            # a non-reciprocating obstacle leaves the whole avoidance to the ego: its half-plane is
            # moved from v_A + u/2 to v_A + u
            own = [ln if j < len(ids) else ln._replace(point=tuple(2 * np.asarray(ln.point) - vel[k]))
                   for ln, j in zip(lines[k], near[k], strict=True)]
            pref = self.preferred_velocity(agent, pos[k])
            n_ok, v_new = linear_program2(own, agent.v_des, pref)
            if n_ok < len(own):
                v_new = linear_program3(own, 0, n_ok, agent.v_des, v_new)
            plan = self._line(pos[k], v_new, t)
            agent.plan = plan
            x_ref = agent.route.path.reference(pos[k], agent.v_des, p.T_s, p.H)
            results[vid] = PlanResult(
                plan=plan, status="orca", fallback=False, cfs_iterations=0, osqp_iterations=0,
                planning_seconds=0.0, solver_seconds=0.0,
                objective=objective(plan.points, np.zeros(2), x_ref, p),
                active_constraints=len(own), neighbours=tuple(names[j] for j in near[k]),
                plan_change=0.0)
        share = (time.perf_counter() - start) / max(1, len(ids))  # the round's time, shared
        results = {v: replace(r, planning_seconds=share) for v, r in results.items()}
        consensus = all(a.route.reached(a.plan.points[-p.n:], p.epsilon_2)
                        for a in self.planners.values())
        return RoundResult(t, results, [], consensus)


def velocity_at(plan: Plan, t: float) -> np.ndarray:
    """A plan's velocity [m/s] at time ``t``: its first resampled step."""
    pts = plan.at(t, 2)
    return (pts[1] - pts[0]) / plan.T_s
