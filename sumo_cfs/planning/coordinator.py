"""One replanning round for a set of vehicles: the V2V exchange of Algorithm 1.

Update orders:
- ``sequential`` (default, Gauss-Seidel): in a fixed order each vehicle plans against the plans its
  neighbours have broadcast so far, including those broadcast earlier in this round. The published
  simulation runs this way and the paper's outcomes depend on it. Whoever plans first takes the
  contested space, so the order is priority, read from the paper: the higher desired speed first
  (breaking a deadlock raises the speed of the vehicles that are to go first; a fast vehicle coming
  from behind, as in the overtake, plans its way around the slower ones rather than pushing them
  aside), then the paper's priority rules on the vehicles' offsets from their references when they
  are taken over (:func:`~sumo_cfs.planning.deadlock.priority_order`: the front vehicle, then the
  one nearer its reference, then the one left of it). A sweep by vehicle number would let the
  numbering decide; in this order the crossing's vehicle 2 (merging from the left) plans first and
  crosses first, as in the paper, whatever the vehicles are called.
- ``synchronous`` (Jacobi, Algorithm 1 read literally): every vehicle plans against the plans of the
  previous round, as parallel vehicles with stale messages would. In the crossing both vehicles
  then plan into the middle lane in the same round; see the tests for what follows.

**Consensus** (the paper: "all vehicles plan trajectories to reach their reference trajectories
without inter-vehicle collision") holds in a round when every plan's last ``n`` points reach the
reference (|mean d| < epsilon_2; at a junction: past its exit), no plan is a fallback and no
planned collision row is violated (beyond :data:`CLEARANCE_TOL`). The consensus time
(:func:`~sumo_cfs.results.metrics.consensus_rounds`) counts the rounds from the first round without
consensus to the next one with it.

**Junction tickets** (the junction protocol, ``planning/junction.py``): the vehicles holding a
ticket plan in ticket order, earlier tickets first, in the places of the sequential order that
they occupy; the others keep theirs. The order at the junction is the protocol's: the deadlock
rule does not raise the desired speed of a vehicle the protocol orders (``held``), and withdraws
one it had (a held vehicle launched at a doubled speed when its hold ended and ran into a vehicle
inside).

This is what the SUMO bridge calls every ``T_r``, and what the tests and benchmarks call alone.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..vehicle.model import VehicleState
from .cfs_dmpc import VehiclePlanner
from .deadlock import Candidate, deadlocked, priority_order, speed_factors
from .fallback import straight_plan
from .junction import order_by_tickets
from .layered import Apart, batched_round, neighbour_rows, same_level
from .params import PlannerParams
from .plans import Obstacle, Plan, PlanResult, PlanTable
from .reference import Route, end_tests
from .replanning import Check
from .stopline import StopLine

# a linearised collision row counts as violated beyond this [m]: OSQP's accuracy (eps 1e-4) when
# polishing fails, which the acceleration rows make happen now and then (by 0.2-1.6 mm)
CLEARANCE_TOL = 2e-3


@dataclass(frozen=True)
class DeadlockEvent:
    """A desired-speed change: ``detected`` (deadlock broken by a new speed) or ``restored``."""

    vehicle: str
    kind: str
    v_des: float
    mean_d: float


@dataclass(frozen=True)
class RoundResult:
    t: float
    results: dict[str, PlanResult]
    deadlock_events: list[DeadlockEvent]
    consensus: bool  # every plan reaches its reference without a planned collision


class RoundPlanner(Protocol):
    """What the simulation loop needs of a planner: CFS-DMPC's :class:`Coordinator`, the
    centralized MCCFS and ORCA all satisfy it. ``planners`` maps each vehicle to an object with its
    ``plan``, ``route``, ``v_des`` and ``v_des_original``. ``add``'s ``size`` is the vehicle's
    half-length and half-width (default: the planner's ``l``, ``w``), ``geometry`` its collision
    rows (default: the parameters'; only CFS-DMPC has ``rectangles``)."""

    planners: dict

    def add(self, vid: str, route: Route, v_des: float, state: VehicleState, t: float,
            initial_plan: Plan | None = None, capacity: int | None = None,
            size: tuple[float, float] | None = None, geometry: str | None = None) -> None: ...

    def remove(self, vid: str) -> None: ...

    def round(self, t: float, states: dict[str, VehicleState],
              external: list[Obstacle] | None = None) -> RoundResult: ...


class Coordinator:
    """Holds every controlled vehicle's planner and its last broadcast plan."""

    def __init__(self, params: PlannerParams) -> None:
        self.p = params
        self.planners: dict[str, VehiclePlanner] = {}  # in sweep (priority) order
        self._rank_keys: dict[str, Candidate] = {}
        self._ramping: set[str] = set()  # restoring their speed gradually (``restore_decel``)
        # per vehicle: its plan and route of the last end test, and the test (:meth:`_end_test`)
        self._ends: dict[str, tuple[Plan, Route, tuple[float, float, bool]]] = {}

    def add(self, vid: str, route: Route, v_des: float, state: VehicleState, t: float,
            initial_plan: Plan | None = None, capacity: int | None = None,
            size: tuple[float, float] | None = None, geometry: str | None = None) -> None:
        """Take a vehicle under control; its first broadcast is a straight constant-speed plan.
        ``size``: its half-length and half-width [m] (default: the planner's ``l``, ``w``), in its
        own rows and as the others' obstacle; ``geometry``: its rows (default: the parameters')."""
        p = self.p
        plan = initial_plan or straight_plan(state.position, state.theta, state.v, t, p.T_s, p.H)
        cap = capacity if capacity is not None else max(1, len(self.planners))
        self.planners[vid] = VehiclePlanner(vid, p, route, v_des, plan, cap, size, geometry)
        pos = np.asarray(state.position, dtype=float)
        s, offset = route.path.project(pos[None])
        self._rank_keys[vid] = Candidate(vid, pos, route.path.at(s)[1][0], float(offset[0]),
                                         frozenset())
        order = priority_order(list(self._rank_keys.values()), 2 * p.l, p.epsilon_2)
        self.planners = {v: self.planners[v] for v in order}

    def remove(self, vid: str) -> None:
        self.planners.pop(vid, None)
        self._rank_keys.pop(vid, None)
        self._ramping.discard(vid)
        self._ends.pop(vid, None)

    def plans(self) -> dict[str, Plan]:
        return {vid: pl.plan for vid, pl in self.planners.items()}

    def round(self, t: float, states: dict[str, VehicleState],
              external: list[Obstacle] | None = None,
              stops: dict[str, StopLine] | None = None, tickets: dict[str, int] | None = None,
              held: frozenset[str] = frozenset(), check: Check | None = None,
              apart: Apart | None = None) -> RoundResult:
        """Replan every controlled vehicle at time ``t`` [s] from its measured ``states``.

        ``external``: obstacles that do not communicate (e.g. SUMO's own vehicles, with predicted
        plans); they enter each QP exactly like a neighbour's broadcast plan. ``stops``: the
        vehicles that must stay behind a stop line (a red light, a junction hold) this round;
        ``tickets``: the junction protocol's tickets (planning order); ``held``: the vehicles
        whose order it decides (no deadlock speed-up for them); ``check``: applied to each new plan
        before the vehicles planned after it see it (the bridge's plausibility guard: a rejected
        plan was a prediction for the later ones while the vehicle followed its fallback);
        ``apart``: pairs of road users that are no neighbours (roads crossing on a bridge).
        """
        events = self._deadlocks(t, states, held)
        external = external or []
        results: dict[str, PlanResult] = {}
        order = self.sweep_order()
        order = order_by_tickets(order, tickets) if tickets else order
        if self.p.batched:  # the same results, layer by layer
            snapshot = [self._as_obstacle(vid, states) for vid in self.planners]
            results = batched_round(t, self.planners, snapshot, external, order, states, stops,
                                    self.p, check, apart)
            order = []
        if order:  # every vehicle's neighbours chosen at once (the positions do not change)
            pls = list(self.planners.values())
            ids = [*self.planners, *(o.id for o in external)]
            row = {vid: k for k, vid in enumerate(self.planners)}
            table = self._table(t, states, external)
            position = np.array([*((states[vid].x, states[vid].y) for vid in self.planners),
                                 *(o.position for o in external)], dtype=float).reshape(-1, 2)
            rows = same_level(neighbour_rows(position, ids, pls, self.p), ids, apart)
            stops, sequential = stops or {}, self.p.update_order == "sequential"
        for vid in order:
            start = time.perf_counter()
            r, st = row[vid], states[vid]
            planner, cols = pls[r], rows[r]
            # the broadcast plans as they are now, the ones of this round included
            res = planner.replan_with(t, position[r], st.v, tuple(map(ids.__getitem__, cols.tolist())),
                                      *table.arrays(cols), st.theta, stops.get(vid), start)
            results[vid] = res if check is None else check(vid, res)
            if sequential:
                table.set(r, planner.plan)
        self._end_tests()
        consensus = all(
            self._end_test(v, pl)[2]
            and not results[v].fallback
            and min(results[v].clearance.values(), default=0.0) >= -CLEARANCE_TOL
            for v, pl in self.planners.items()
        )
        return RoundResult(t, results, events, consensus)

    def _as_obstacle(self, vid: str, states: dict[str, VehicleState]) -> Obstacle:
        st, pl = states[vid], self.planners[vid]
        return Obstacle(vid, pl.plan, st.position, st.theta, pl.l, pl.w)

    def _table(self, t: float, states: dict[str, VehicleState], external: list[Obstacle]
               ) -> PlanTable:
        """The round's broadcast plans: the controlled vehicles' (as :meth:`_as_obstacle` has
        them), then the ``external`` obstacles'."""
        p, pls = self.p, self.planners
        return PlanTable(
            t, [*(pl.plan for pl in pls.values()), *(o.plan for o in external)],
            [*(states[vid].theta for vid in pls), *(o.heading for o in external)],
            np.array([*(pl.l for pl in pls.values()),
                      *(p.l if o.l is None else o.l for o in external)], dtype=float),
            np.array([*(pl.w for pl in pls.values()),
                      *(p.w if o.w is None else o.w for o in external)], dtype=float), p.H)

    def _deadlocks(self, t: float, states: dict[str, VehicleState],
                   held: frozenset[str] = frozenset()) -> list[DeadlockEvent]:
        """Line 4 of Algorithm 1: restore speeds of recovered vehicles, break new deadlocks
        (not for the ``held`` vehicles, which wait at a junction by design or hold a ticket there;
        a speed-up of theirs is withdrawn at once).

        With ``restore_decel`` > 0 (an extension) a restored speed is not taken at once: the
        desired speed drops to the vehicle's measured speed (if lower) and then ramps down to the
        original at ``restore_decel`` per second, so a vehicle that sped up to break a deadlock
        does not brake at the controller's limit in front of the others that sped up behind it.
        """
        p = self.p
        events: list[DeadlockEvent] = []
        cands: list[Candidate] = []
        for vid, pl in self.planners.items():
            if pl.replannings == 0:  # the initial straight plan would pass the test trivially
                continue
            if vid in self._ramping:
                pl.v_des = max(pl.v_des_original, pl.v_des - p.restore_decel * p.T_r)
                if pl.v_des == pl.v_des_original:
                    self._ramping.discard(vid)
                continue
            mean_d, spread, reached = self._end_test(vid, pl)
            if vid in held and pl.v_des > pl.v_des_original:  # the junction decides: no speed-up
                pl.v_des = pl.v_des_original
                events.append(DeadlockEvent(vid, "restored", pl.v_des, mean_d))
                continue
            if pl.v_des != pl.v_des_original:
                x_c = np.asarray(states[vid].position)[None]
                on_ref = abs(pl.route.deadlock_distances(x_c)[0]) < p.epsilon_2 \
                    if pl.route.deadlock_point is None else True
                if on_ref and reached:
                    if p.restore_decel > 0:
                        pl.v_des = max(pl.v_des_original, min(pl.v_des, states[vid].v))
                        if pl.v_des > pl.v_des_original:
                            self._ramping.add(vid)
                    else:
                        pl.v_des = pl.v_des_original
                    events.append(DeadlockEvent(vid, "restored", pl.v_des_original, mean_d))
                continue
            if vid not in held and deadlocked(spread, mean_d, p.epsilon_1, p.epsilon_2):
                pos = np.asarray(states[vid].position, dtype=float)
                s, _ = pl.route.path.project(pos[None])
                _, tangent = pl.route.path.at(s)
                cands.append(Candidate(
                    vid, pos, tangent[0], mean_d,
                    frozenset(j for j, c in pl.last_clearance.items() if c < p.deadlock_margin),
                ))
        resolving = frozenset(v for v, pl in self.planners.items()
                              if pl.v_des != pl.v_des_original)
        factors = speed_factors(cands, p.deadlock_gain, 2 * p.l, p.epsilon_2, resolving)
        for c in cands:
            pl = self.planners[c.id]
            v_des = pl.v_des_original * factors[c.id]
            if p.deadlock_cap:  # never above the lane limit where it is
                s = float(pl.route.path.project(c.position[None])[0][0])
                v_des = min(v_des, max(pl.v_des_original, pl.route.path.limit_at(s)))
            if v_des == pl.v_des_original:  # everything it waits for has precedence, or capped
                continue
            pl.v_des = v_des
            events.append(DeadlockEvent(c.id, "detected", pl.v_des, c.mean_d))
        return events

    def _end_tests(self) -> None:
        """:meth:`_end_test` of every vehicle's plan, in one compiled call for all."""
        pls = self.planners.values()
        plans, routes = [pl.plan for pl in pls], [pl.route for pl in pls]
        mean, spread, reached = end_tests(routes, [plan.points for plan in plans], self.p.n,
                                          self.p.epsilon_2)
        tests = zip(mean, spread, reached, strict=True)
        self._ends = {vid: (plan, route, test) for vid, plan, route, test
                      in zip(self.planners, plans, routes, tests, strict=True)}

    def _end_test(self, vid: str, pl: VehiclePlanner) -> tuple[float, float, bool]:
        """``Route.end_test`` of the vehicle's plan (mean and spread of its end's distances to the
        reference, reached), kept per plan object: a round's consensus and the next round's
        deadlock test look at the same plans."""
        hit = self._ends.get(vid)
        if hit is None or hit[0] is not pl.plan or hit[1] is not pl.route:
            hit = pl.plan, pl.route, pl.route.end_test(pl.plan.points, self.p.n, self.p.epsilon_2)
            self._ends[vid] = hit
        return hit[2]

    def sweep_order(self) -> list[str]:
        """The sequential order of a round: by desired speed, fastest first, then in the priority
        order fixed at take-over (see the module docstring)."""
        return sorted(self.planners, key=lambda v: -self.planners[v].v_des)
