"""The executed-step bounds in the bridge (:mod:`sumo_cfs.vehicle.bounds` on every step of a
taken-over vehicle, after its tracking and before ``moveToXY``), and what the executed steps did.

Per vehicle and step it finds what the pure bounds need: the speed bound (the lane limits ahead on
its path, ``executed_speed_factor`` x min(limit, vType ``maxSpeed``), ramped down before slower
lanes and curves at its vType's ``decel``), its leader (the nearest-binding vehicle ahead on its
path, controlled or SUMO's, whatever its heading, also one whose footprint reaches into its lane
while it changes lanes), and the route's direction. Its metrics (lateral acceleration, speed
over the limit) are measured whether the bounds are on or not, so that runs without them can be
compared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config import SimConfig
from ..planning.following import SIDE_GAP
from ..planning.reference import Path as RefPath
from ..planning.reference import speed_profile
from ..vehicle.bounds import STANDING, Dynamics, StepBounds, accepts, bound_step, safe_accel
from ..vehicle.model import VehicleState, bicycle_step
from .levels import Levels
from .sumo.session import SumoSession
from .sumo.sumo_api import Traffic

PASSENGER = Dynamics(2.6, 4.5, 9.0, 55.55)  # SUMO's passenger vType: a configured vehicle as leader
_TOL = 1e-6


@dataclass(frozen=True)
class Leader:
    """The vehicle that binds an ego's safe following: id, gap [m], speed along the path [m/s],
    the deceleration it is assumed to brake at [m/s^2]."""

    id: str
    gap: float
    speed: float
    decel: float


NO_LEADER = Leader("", math.inf, 0.0, 1.0)


class ExecutedBounds:
    """The bounds of the taken-over vehicles' steps (``enabled``) and the executed steps' metrics."""

    def __init__(self, sim: SimConfig, T_r: float, delta_max: float,
                 sumo: SumoSession, enabled: bool, levels: Levels | None = None) -> None:
        self.sim, self.T_r, self.enabled = sim, T_r, enabled
        self.levels = levels  # sim.grade_separation: no leader on a road crossing without a junction
        self.L = sim.wheelbase
        self.kappa_max = math.tan(delta_max) / self.L
        self.a_lat = sim.executed_lateral_accel()
        self.heading_dev = math.radians(sim.executed_heading_deg)
        self._sumo = sumo
        self.dyn: dict[str, Dynamics] = {}
        self._profiles: dict[str, tuple[RefPath, np.ndarray, np.ndarray]] = {}
        self._sumo_decel: dict[str, float] = {}
        self._sumo_own: dict[str, float] = {}  # SUMO's vehicles' own decel
        self._braking: set[str] = set()  # in an emergency brake now
        self._front: dict[str, tuple[RefPath, float]] = {}  # path, its front's arc length (step start)
        self.emergency_brakes = self.violations = self.cut_steps = 0
        self.max_lateral = self.max_speed_ratio = 0.0
        self.min_gap = math.inf  # [m] bumper to bumper to a leader along the path

    def add(self, vid: str, dyn: Dynamics) -> None:
        self.dyn[vid] = dyn

    def forget(self, vid: str) -> None:
        self.dyn.pop(vid, None)
        self._profiles.pop(vid, None)
        self._front.pop(vid, None)
        self._braking.discard(vid)

    def _profile(self, vid: str, path: RefPath) -> tuple[np.ndarray, np.ndarray] | None:
        """The vehicle's speed bound along ``path`` (a new path after a recovery: made anew)."""
        hit = self._profiles.get(vid)
        if hit is None or hit[0] is not path:
            if path.limits is None:
                return None
            dyn = self.dyn[vid]
            seg = np.minimum(path.limits, dyn.max_speed) * self.sim.executed_speed_factor
            grid, v = speed_profile(path, seg, self.a_lat, dyn.decel, from_start=True)
            hit = self._profiles[vid] = (path, grid, v)
        return hit[1], hit[2]

    def _v_max(self, vid: str, path: RefPath, s_front: float, v: float) -> float:
        """The speed bound at the step's end: from the farthest the step can reach, ``s1``, every
        profile speed ahead within braking at ``decel`` (``v1^2 <= v(s)^2 + 2 decel (s - s1)``,
        kept exactly by braking at ``decel``)."""
        dyn = self.dyn[vid]
        cap = dyn.max_speed * self.sim.executed_speed_factor
        prof = self._profile(vid, path)
        if prof is None:
            return cap
        grid, speed = prof
        s1 = s_front + self.T_r * v + dyn.accel * self.T_r**2 / 2
        i0, i1 = np.searchsorted(grid, [s_front, s1 + cap * cap / (2 * dyn.decel)], side="right")
        i0 = min(max(i0 - 1, 0), len(grid) - 1)
        i1 = min(max(i1 + 1, i0 + 1), len(grid))
        g, u = grid[i0:i1], speed[i0:i1]
        return min(cap, float(np.sqrt(u * u + 2 * dyn.decel * np.maximum(g - s1, 0.0)).min()))

    def _decel_of(self, vid: str) -> float:
        """A leader's assumed deceleration: its vType's ``decel`` (``emergencyDecel`` with
        ``leader_decel: emergency``); SUMO's vehicles' read once."""
        emergency = self.sim.leader_decel == "emergency"
        dyn = self.dyn.get(vid)
        if dyn is not None:
            return dyn.emergency if emergency else dyn.decel
        b = self._sumo_decel.get(vid)
        if b is None:
            try:
                b = self._sumo.decel(vid, emergency)
            except Exception:  # noqa: BLE001 - a configured vehicle SUMO does not drive
                b = PASSENGER.emergency if emergency else PASSENGER.decel
            self._sumo_decel[vid] = b
        return b

    def decels(self, vid: str) -> tuple[float, float]:
        """A vehicle's own ``decel`` and the deceleration a follower assumes it brakes at
        (:meth:`_decel_of`) [m/s^2]; SUMO's read once."""
        dyn = self.dyn.get(vid)
        if dyn is not None:
            return dyn.decel, self._decel_of(vid)
        own = self._sumo_own.get(vid)
        if own is None:
            try:
                own = self._sumo_own[vid] = self._sumo.decel(vid)
            except Exception:  # noqa: BLE001 - a configured vehicle SUMO does not drive
                own = PASSENGER.decel
        return own, self._decel_of(vid)

    def leaders(self, ids: list[str], states: dict[str, VehicleState],
                sizes: dict[str, tuple[float, float]], paths: dict[str, RefPath],
                bg: Traffic) -> dict[str, tuple[Leader, float, float]]:
        """Per vehicle of ``ids``: its binding leader, its path's direction [rad] and the arc
        length of its front on the path."""
        ctrl = list(states)
        all_ids = ctrl + list(bg.ids)
        X = np.concatenate([[states[v].x for v in ctrl], bg.x])
        Y = np.concatenate([[states[v].y for v in ctrl], bg.y])
        TH = np.concatenate([[states[v].theta for v in ctrl], bg.theta])
        SP = np.concatenate([[states[v].v for v in ctrl], bg.speed])
        HL = np.concatenate([[sizes[v][0] for v in ctrl], bg.length / 2])
        HW = np.concatenate([[sizes[v][1] for v in ctrl], bg.width / 2])
        index = {v: k for k, v in enumerate(ctrl)}
        lanes = [*self._sumo.lane_ids(ctrl), *bg.lanes] if self.levels is not None else []
        out: dict[str, tuple[Leader, float, float]] = {}
        self._front = {}
        tau, min_gap = self.T_r, self.sim.follow_min_gap
        for vid in ids:
            st, path, dyn = states[vid], paths[vid], self.dyn[vid]
            hl, hw = sizes[vid]
            (s_e,), (off_e,) = path.project(np.array([[st.x, st.y]]))
            t = path.at(np.array([s_e]))[1][0]
            heading = math.atan2(t[1], t[0])
            # its own extents along and across the path, turned as it is against the path
            ce, se = abs(math.cos(st.theta - heading)), abs(math.sin(st.theta - heading))
            front, side = hl * ce + hw * se, hw * ce + hl * se
            reach = st.v * st.v / (2 * min(dyn.decel, 2.0)) + 2 * st.v * tau + 30.0 + hl
            near = (X - st.x) ** 2 + (Y - st.y) ** 2 < reach * reach
            near[index[vid]] = False
            cand = np.flatnonzero(near)
            best, best_a = NO_LEADER, math.inf
            if len(cand):
                s, off = path.project(np.column_stack([X[cand], Y[cand]]))
                tan = path.at(s)[1]
                c = tan[:, 0] * np.cos(TH[cand]) + tan[:, 1] * np.sin(TH[cand])
                sn = np.abs(tan[:, 0] * np.sin(TH[cand]) - tan[:, 1] * np.cos(TH[cand]))
                ext_lat = HW[cand] * np.abs(c) + HL[cand] * sn
                ext_long = HL[cand] * np.abs(c) + HW[cand] * sn
                # any heading: a car standing turned across the lane (stuck in a turn) blocks it
                # as much as one along it; its speed along the path counts, none when oncoming.
                # One moving against the path leads only if its footprint reaches into the ego's
                # own width, not its side gap: oncoming traffic passing in the next lane, taken
                # for a standing leader, stopped a turning car inside a junction
                margin = np.where((c < 0.0) & (SP[cand] >= STANDING), 0.0, SIDE_GAP)
                lo, hi = min(0.0, off_e) - side - margin, max(0.0, off_e) + side + margin
                ok = (s > s_e) & (off + ext_lat > lo) & (off - ext_lat < hi)
                for k in np.flatnonzero(ok).tolist():
                    j = int(cand[k])
                    # on another level (a bridge): the farther of its distance in the plane and
                    # along the path, so that a leader round a bend of the path stays one
                    if lanes and self.levels.apart(lanes[index[vid]], lanes[j], max(float(
                            math.hypot(X[j] - st.x, Y[j] - st.y)), float(s[k] - s_e))):
                        continue
                    gap = float(s[k] - ext_long[k] - s_e - front) - min_gap
                    v_l = float(SP[j] * max(c[k], 0.0))
                    b_l = self._decel_of(all_ids[j])
                    a = safe_accel(gap, v_l, b_l, st.v, dyn.decel, tau)
                    if a < best_a:
                        best, best_a = Leader(all_ids[j], gap, v_l, b_l), a
            out[vid] = (best, heading, float(s_e) + front)
            self._front[vid] = (path, float(s_e) + front)
            self.min_gap = min(self.min_gap, best.gap + min_gap)
        return out

    def _limits(self, vid: str, v: float, path: RefPath, lead: tuple[Leader, float, float]
                ) -> StepBounds:
        leader, heading, s_front = lead
        return StepBounds(self.dyn[vid], self._v_max(vid, path, s_front, v), leader.gap,
                          leader.speed, leader.decel, self.a_lat, heading, self.heading_dev,
                          self.kappa_max)

    def _note(self, t: float, vid: str, step_emergency: bool, v: float, a: float,
              lead: Leader, events: list[tuple]) -> None:
        """An ``emergency_brake`` event as one starts (with the gap), and its count."""
        if not step_emergency:
            self._braking.discard(vid)
            return
        if vid not in self._braking:
            self._braking.add(vid)
            self.emergency_brakes += 1
            events.append((t, "emergency_brake", vid, lead.id,
                           f"gap={lead.gap:.2f}m v={v:.2f} v_leader={lead.speed:.2f} a={a:.2f}"))

    def bound_controls(self, t: float, ids: list[str], v: np.ndarray, theta: np.ndarray,
                       a: np.ndarray, delta: np.ndarray, lead: dict, paths: dict,
                       events: list[tuple]) -> tuple[np.ndarray, np.ndarray]:
        """The controller's ``a``, ``delta`` columns with each vehicle in ``lead`` bounded."""
        a, delta = a.copy(), delta.copy()
        for k, vid in enumerate(ids):
            if vid not in lead:
                continue
            lim = self._limits(vid, float(v[k]), paths[vid], lead[vid])
            step = bound_step(float(v[k]), float(theta[k]), float(a[k]),
                              math.tan(float(delta[k])) / self.L, self.T_r, lim)
            self.cut_steps += step.cut
            self._note(t, vid, step.emergency, float(v[k]), step.a, lead[vid][0], events)
            a[k], delta[k] = step.a, math.atan(step.kappa * self.L)
        return a, delta

    def bound_states(self, t: float, ids: list[str], sts: list[VehicleState],
                     nxt: list[VehicleState], lead: dict, paths: dict,
                     events: list[tuple]) -> list[VehicleState]:
        """Ideal tracking's next states, each vehicle in ``lead`` bounded: kept where it keeps
        every bound, else the bounded bicycle step from its state towards it."""
        out = list(nxt)
        tau = self.T_r
        for k, vid in enumerate(ids):
            if vid not in lead:
                continue
            st, n = sts[k], nxt[k]
            dx, dy = n.x - st.x, n.y - st.y
            dist = math.hypot(dx, dy)
            forward = dx * math.cos(st.theta) + dy * math.sin(st.theta) >= 0.0
            turn = math.remainder(n.theta - st.theta, 2 * math.pi)
            lim = self._limits(vid, st.v, paths[vid], lead[vid])
            if accepts(st.v, st.theta, n.v, dist if forward else -dist, turn, tau, lim):
                self._note(t, vid, False, st.v, 0.0, lead[vid][0], events)
                continue
            a_cmd = (n.v - st.v) / tau if forward else -st.v / tau
            kappa = turn / dist if forward and dist > 1e-9 else 0.0
            step = bound_step(st.v, st.theta, a_cmd, kappa, tau, lim)
            self.cut_steps += 1
            self._note(t, vid, step.emergency, st.v, step.a, lead[vid][0], events)
            out[k] = bicycle_step(st, step.a, math.atan(step.kappa * self.L), tau, self.L)
        return out

    def _lane_limit(self, vid: str, sumo_limit: float) -> float:
        """The limit of the lane a bounded vehicle drives at its front, its route's (SUMO puts a
        moved car on any internal lane that starts where its route's does, a slower turn's among
        them), with its vType's maxSpeed; ``sumo_limit`` (SUMO's lane's) where it has no route's."""
        hit = self._front.get(vid)
        if hit is None or hit[0].limits is None:
            return sumo_limit
        return min(hit[0].limit_at(hit[1]), self.dyn[vid].max_speed)

    def observe(self, ids: list[str], before: list[VehicleState], after: list[VehicleState],
                limits: list[float]) -> None:
        """The executed steps' metrics, bounds on or off: lateral acceleration (heading change x
        distance / T_r^2), speed over the limit before the step (:meth:`_lane_limit`, else
        ``limits``: min(SUMO's lane limit, vType maxSpeed); NaN: unknown), and the steps outside
        the bounds (speed over ``executed_speed_factor`` x limit unless braking at ``decel`` to it,
        as a car taken over faster does; lateral acceleration over ``a_lat``; acceleration beyond
        ``accel`` or ``emergencyDecel``)."""
        tau = self.T_r
        for vid, st, n, sumo_lim in zip(ids, before, after, limits, strict=True):
            lim = self._lane_limit(vid, sumo_lim)
            turn = abs(math.remainder(n.theta - st.theta, 2 * math.pi))
            lat = turn * math.hypot(n.x - st.x, n.y - st.y) / tau**2
            self.max_lateral = max(self.max_lateral, lat)
            a, dyn = (n.v - st.v) / tau, self.dyn[vid]
            fast = lim > 0 and n.v > lim * self.sim.executed_speed_factor + _TOL \
                and a > -dyn.decel + _TOL
            if lim > 0:
                self.max_speed_ratio = max(self.max_speed_ratio, n.v / lim)
            self.violations += bool(fast or lat > self.a_lat + 1e-3 or a > dyn.accel + _TOL
                                    or a < -dyn.emergency - _TOL)

    def values(self) -> dict:
        """The summary's columns."""
        return {"executed_bounds": int(self.enabled), "emergency_brakes": self.emergency_brakes,
                "bound_violations": self.violations, "steps_bounded": self.cut_steps,
                "max_lateral_accel": round(self.max_lateral, 4),
                "min_leader_gap": round(self.min_gap, 4) if math.isfinite(self.min_gap) else "",
                "max_speed_ratio": round(self.max_speed_ratio, 4)}
