"""MCCFS: the centralized baseline, problem (Eq_CMPC_opt) solved by CFS (ref. MCCFS2020).

One QP over all N controlled vehicles, variables ``z = [x_1 (2H); s_1 (2); ...; x_N; s_N]``, with
the objective ``sum_i J_i`` of :mod:`~sumo_cfs.planning.qp` (``c_o`` deviation from ``x_i^ref``,
``c_a`` on raw second differences, ``c_s`` slack) and the rows

    x_i^1 - s_i = x_i^c                                  (2 per vehicle)
    g . (x_i^h - x_j^h) >= g . (x_i^k - x_j^k) - (sd - r)  (every ordered pair i != j, every h)
    g . x_i^h >= g . x_i^k - (sd - r)                     (non-communicating obstacles, ego only)
    lo_h <= n_h . x_i^h <= hi_h                           (road corridor, as the distributed QP)

``phi_ij = sd - r`` is the signed distance from ``x_i^h`` to the rectangle of ``j`` (its own half
sizes, default the planner's ``l``, ``w``) centred at ``x_j^h``. The rectangle moves with ``x_j``,
so with its heading held fixed ``d phi / d x_i = g`` and ``d phi / d x_j = -g``: the row is
linearized in both vehicles at the iterate ``x^k``. It is the distributed planner's constraint
family (the ego's circle of radius ``r`` outside the other's rectangle), in both directions, so the
two are compared like for like.
Pairs farther apart than ``sensing_radius`` (centre to centre, now) keep their rows with infinite
bounds, so the structure stays fixed. ``time_gap`` lengthens the rectangles backwards as in the
distributed planner; ``mutual_margin`` only adds the reverse rows for the obstacles, the pairs
having both directions already.

Headings: by default (``headings="previous"``) each rectangle is headed along its vehicle's
previous plan shifted to now (:func:`~sumo_cfs.planning.geometry.directions_along`), for the whole
replanning, as the distributed planner heads a neighbour along its broadcast plan. The problem then
stays fixed while CFS iterates and, ``sd`` being convex in the relative position, each linearized
row is a lower bound of ``phi``: every iterate is feasible for it and ``sum J`` decreases
monotonically (slowly where many vehicles press on each other: the circle swap takes tens of
iterations per round).
``headings="iterate"`` re-heads the rectangles along every iterate; that ignores the heading's
derivative, loses the descent property and in dense scenes (the circle swap) CFS then oscillates
at ~0.1-1 m per iteration up to ``max_iter``.

CFS runs to convergence at every replanning, as the paper runs MCCFS: linearize around the
iterate, solve, repeat until ``max |x^{k+1} - x^k| < tol`` or ``max_iter`` QPs. The first iterate
is the previous plans shifted to now; if that QP fails, it is linearized once more around every
vehicle standing still where it is; if that fails too, every vehicle gets
:func:`~sumo_cfs.planning.fallback.fallback_plan`. A failure after a solved iterate keeps that
iterate (each is feasible). There is no deadlock breaking (MCCFS has none): desired speeds never
change.

The QP is solved in coordinates centred on the mean current position, with the OSQP settings of
the distributed QP. Its sparsity structure is built once per vehicle set (and obstacle capacity);
each iteration only updates ``q``, ``l``, ``u`` and ``Ax``, warm-started from the iterate and the
last duals (shifted to now). The rows (i, j) and (j, i) of two vehicles side by side are nearly
parallel, which often defeats OSQP's polishing: the rows then hold to OSQP's tolerance (~1e-3 m)
rather than exactly.

Time accounting: the round is one computation for all vehicles, so each vehicle's
``planning_seconds`` (and ``solver_seconds``) is the round's wall time (OSQP time) divided by N;
the sum over the vehicles is the round's time, comparable to the sum of the distributed
planners' times.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..vehicle.model import VehicleState
from .cfs_dmpc import objective
from .coordinator import RoundResult
from .fallback import fallback_plan, straight_plan
from .geometry import Array, directions_along, trail, unit
from .mccfs_qp import JointQP, JointRows
from .mccfs_rows import Externals, linearize
from .params import PlannerParams
from .plans import Obstacle, Plan, PlanResult, resample, shift_rows
from .reference import Route


@dataclass
class CentralizedVehicle:
    """One vehicle as the central planner keeps it (the fields the simulation loop reads)."""

    id: str
    route: Route
    v_des: float
    v_des_original: float
    plan: Plan
    l: float  # half-length [m]
    w: float  # half-width [m]
    last_clearance: dict[str, float] = field(default_factory=dict)


class CentralizedCoordinator:
    """MCCFS behind the :class:`~sumo_cfs.planning.coordinator.Coordinator` interface."""

    def __init__(self, params: PlannerParams, tol: float = 1e-3, max_iter: int = 50,
                 headings: Literal["previous", "iterate"] = "previous") -> None:
        if tol <= 0 or max_iter < 1 or headings not in ("previous", "iterate"):
            raise ValueError("MCCFS needs tol > 0, max_iter >= 1, headings previous or iterate")
        self.p = params
        self.tol, self.max_iter, self.headings = tol, max_iter, headings
        self.planners: dict[str, CentralizedVehicle] = {}
        self.setups = 0  # OSQP set-ups so far: one per vehicle set (and obstacle capacity)
        self.last_converged = True  # whether the last round's CFS met ``tol`` within ``max_iter``
        self.last_iterations = 0  # the last round's CFS iterations (QPs, without retries)
        self._qp: JointQP | None = None
        self._key: tuple | None = None
        self._capacity = 0  # obstacles per vehicle the QP has rows for
        self._y: Array | None = None
        self._y_t0 = 0.0
        self._ext_ids: list[tuple[str, ...]] = []

    # -- the Coordinator interface ------------------------------------------------------------

    def add(self, vid: str, route: Route, v_des: float, state: VehicleState, t: float,
            initial_plan: Plan | None = None, capacity: int | None = None,
            size: tuple[float, float] | None = None, geometry: str | None = None) -> None:
        """Take a vehicle under control; its first plan is a straight constant-speed one.
        ``size``: its half-length and half-width (default: the planner's ``l``, ``w``). (``capacity``
        is accepted for the interface: the joint QP always has every pair. Only the paper's
        geometry is built here.)"""
        p = self.p
        if (geometry or p.geometry) != "paper":
            raise ValueError("MCCFS has the paper's collision geometry only")
        plan = initial_plan or straight_plan(state.position, state.theta, state.v, t, p.T_s, p.H)
        l, w = size or (p.l, p.w)
        self.planners[vid] = CentralizedVehicle(vid, route, v_des, v_des, plan, l, w)

    def remove(self, vid: str) -> None:
        self.planners.pop(vid, None)

    def plans(self) -> dict[str, Plan]:
        return {vid: v.plan for vid, v in self.planners.items()}

    def round(self, t: float, states: dict[str, VehicleState],
              external: list[Obstacle] | None = None) -> RoundResult:
        """Replan all controlled vehicles jointly at ``t`` [s] from their measured ``states``.

        ``external``: obstacles that do not communicate; each vehicle keeps clear of the nearest
        ``max_neighbours`` within the sensing radius, with rows on its own plan only.
        """
        start = time.perf_counter()
        p, H = self.p, self.p.H
        vids = list(self.planners)
        N = len(vids)
        if N == 0:
            return RoundResult(t, {}, [], True)
        veh = [self.planners[v] for v in vids]
        st = [states[v] for v in vids]
        x_c = np.array([s.position for s in st], dtype=float)
        theta = np.array([s.theta for s in st], dtype=float)
        origin = x_c.mean(axis=0)
        ext = self._externals(t, x_c, external or [])
        qp, fresh = self._structure(vids, ext.idx.shape[1])
        x_ref = np.stack([v.route.path.reference(x_c[k], v.v_des, p.T_s, H)
                          for k, v in enumerate(veh)])
        in_range = np.hypot(*(x_c[qp.I] - x_c[qp.J]).T) <= p.sensing_radius  # (P,) pairs with rows
        linked = np.zeros((N, N), dtype=bool)
        linked[qp.I, qp.J] = in_range
        ext_active = self._slot_mask(ext.active)
        prev = self._shifted(t, veh)
        fp_prev = self._footprints(prev, theta)
        warm_y = None if fresh else self._shifted_duals(t)
        if warm_y is not None and qp.S:
            for k, ids in enumerate(ext.ids):  # obstacle slots that changed hands: cold duals
                if k >= len(self._ext_ids) or ids != self._ext_ids[k]:
                    r = qp.row_ext + k * qp.S * H
                    warm_y[r : r + qp.S * H] = 0.0
        self._ext_ids = ext.ids
        osqp_iters, solver_s = 0, 0.0

        def solve_at(x_k: Array, warm_y: Array | None, retry: bool):
            """Linearize around ``x_k`` and solve; with ``retry`` a failure OSQP does not certify
            as infeasible is solved once more from cold duals (as the distributed planner)."""
            nonlocal osqp_iters, solver_s
            fp = self._footprints(x_k, theta) if self.headings == "iterate" else fp_prev
            rows = linearize(qp, p, x_k, fp, origin, ext, list(self.planners.values()),
                             self._capacity)
            qp.set_rows(rows, x_c - origin, x_ref - origin, in_range, ext_active)
            warm_z = np.concatenate([(x_k - origin).reshape(N, 2 * H), x_k[:, 0] - x_c],
                                    axis=1).ravel()
            res, secs = qp.solve(warm_z, warm_y)
            if retry and res.status != "solved" and "infeasible" not in res.status:
                osqp_iters += res.iterations
                solver_s += secs
                res, secs = qp.solve(warm_z, None)
            osqp_iters += res.iterations
            solver_s += secs
            return res, rows

        x_k, y_k = prev, warm_y
        solved = None  # (slack (N, 2), duals, rows) of the last solved iterate
        status, cfs_iters, restarted, converged = "", 0, False, False
        for it in range(1, self.max_iter + 1):
            cfs_iters = it
            res, rows = solve_at(x_k, y_k, retry=True)
            status = res.status
            if status != "solved" and solved is None and not restarted:
                # the convex feasible set around the shifted plans is empty: linearize once more
                # around every vehicle standing still where it is
                restarted = True
                x_k = np.repeat(x_c[:, None], H, axis=1)
                res, rows = solve_at(x_k, None, retry=False)
                status = res.status
            if status != "solved":
                break  # a failure after a solved iterate keeps that (feasible) iterate
            z = res.x.reshape(N, qp.nb)
            x_new = z[:, : 2 * H].reshape(N, H, 2) + origin
            solved = (z[:, 2 * H :].copy(), res.y.copy(), rows)
            moved = float(np.max(np.abs(x_new - x_k)))
            x_k, y_k = x_new, solved[1]
            if moved < self.tol:
                converged = True
                break
        self.last_converged, self.last_iterations = converged, cfs_iters
        fell_back = solved is None
        if fell_back:
            plans = [fallback_plan(v.plan, t, H, x_c[k], st[k].v) for k, v in enumerate(veh)]
            slack = np.zeros((N, 2))
            self._y = None
            status = f"fallback: {status}"
            clearance, n_active = [{} for _ in range(N)], [0] * N
        else:
            plans = [Plan(x_k[k], t, p.T_s) for k in range(N)]
            slack, self._y, rows = solved
            self._y_t0 = t
            status = "solved"
            clearance, n_active = self._clearance(vids, x_k - origin, rows, linked, ext)
        fields = []
        for k, v in enumerate(veh):
            fields.append(dict(
                plan=plans[k], status=status, fallback=fell_back, cfs_iterations=cfs_iters,
                osqp_iterations=osqp_iters, solver_seconds=solver_s / N,
                objective=objective(plans[k].points, slack[k], x_ref[k], p),
                active_constraints=int(n_active[k]),
                neighbours=tuple(sorted([vids[j] for j in np.flatnonzero(linked[k])]
                                        + list(ext.ids[k]))),
                plan_change=float(np.max(np.abs(plans[k].points[:-1] - prev[k, :-1]))),
                clearance=clearance[k]))
            v.plan = plans[k]
            v.last_clearance = clearance[k]
        consensus = not fell_back and all(
            v.route.reached(v.plan.points[-p.n :], p.epsilon_2)
            and min(v.last_clearance.values(), default=0.0) >= -1e-6 for v in veh)
        share = (time.perf_counter() - start) / N  # the round's wall time, shared out
        results = {vid: PlanResult(planning_seconds=share, **fields[k]) for k, vid in enumerate(vids)}
        return RoundResult(t, results, [], consensus)

    # -- internals ----------------------------------------------------------------------------

    def _structure(self, vids: list[str], needed: int) -> tuple[JointQP, bool]:
        """The QP of this vehicle set; rebuilt (``fresh``) when the set changes or more obstacle
        slots are needed than it has."""
        p = self.p
        if needed > self._capacity:
            self._capacity = min(p.max_neighbours, max(needed, 2 * self._capacity))
        road = tuple(k for k, v in enumerate(vids)
                     if self.planners[v].route.lateral_bounds is not None)
        key = (tuple(vids), self._capacity, road)
        if self._qp is not None and key == self._key:
            return self._qp, False
        self._qp = JointQP(p, len(vids), self._capacity * (2 if p.mutual_margin else 1),
                              np.array(road, dtype=int))
        self._key = key
        self._y, self._ext_ids = None, []
        self.setups += 1
        return self._qp, True

    def _slot_mask(self, active: Array) -> Array:
        """(N, S) used obstacle rows from (N, M) used obstacles (twice with ``mutual_margin``)."""
        N, M = active.shape
        mask = np.zeros((N, self._capacity), dtype=bool)
        mask[:, :M] = active
        return np.concatenate([mask, mask], axis=1) if self.p.mutual_margin else mask

    def _shifted(self, t: float, veh: list[CentralizedVehicle]) -> Array:
        """The previous plans resampled at ``t + (h - 1) T_s``: (N, H, 2)."""
        H = self.p.H
        if all(len(v.plan.points) == H for v in veh):
            shifts = np.array([(t - v.plan.t0) / v.plan.T_s for v in veh])
            return resample(np.stack([v.plan.points for v in veh]), shifts, H)
        return np.stack([v.plan.at(t, H) for v in veh])

    def _shifted_duals(self, t: float) -> Array | None:
        """The last round's duals moved forward by the steps elapsed since."""
        if self._y is None:
            return None
        qp, H = self._qp, self.p.H
        k = int(round((t - self._y_t0) / self.p.T_s))
        y = self._y.copy()
        body = y[qp.row_pair :].reshape(-1, H).T  # every block after the start rows is per step
        y[qp.row_pair :] = shift_rows(body, k).T.ravel()
        return y

    def _externals(self, t: float, x_c: Array, external: list[Obstacle]) -> Externals:
        """The obstacles resampled at ``t`` and, per vehicle, the nearest ``max_neighbours``
        within the sensing radius (in id order, as the distributed planner selects them)."""
        p, H, N = self.p, self.p.H, len(x_c)
        if not external:
            return Externals(np.zeros((0, H, 2)), np.zeros((0, H, 2)), np.zeros((0, H)),
                              np.zeros(0), np.zeros((N, 0), dtype=int), [()] * N)
        shifts = np.array([(t - o.plan.t0) / o.plan.T_s for o in external])
        if all(len(o.plan.points) == H for o in external):
            obs = resample(np.stack([o.plan.points for o in external]), shifts, H)
        else:
            obs = np.stack([o.plan.at(t, H) for o in external])
        heading = directions_along(obs, unit([o.heading for o in external]))
        half_l = np.array([[p.l if o.l is None else o.l] for o in external])
        half_w = np.array([p.w if o.w is None else o.w for o in external])
        back, heading, extra = self._time_gap(obs, heading)
        obs, half_l = obs - back, half_l + extra
        pos = np.array([o.position for o in external], dtype=float)
        d = np.hypot(*(x_c[:, None] - pos[None]).transpose(2, 0, 1))  # (N, E)
        order = np.argsort(d, axis=1, kind="stable")[:, : p.max_neighbours]
        names = [o.id for o in external]
        sel = [sorted((e for e in order[k] if d[k, e] <= p.sensing_radius), key=names.__getitem__)
               for k in range(N)]
        idx = np.full((N, max(len(s) for s in sel)), -1, dtype=int)
        for k, s in enumerate(sel):
            idx[k, : len(s)] = s
        return Externals(obs, heading, half_l, half_w, idx,
                          [tuple(names[e] for e in s) for s in sel])

    def _time_gap(self, plans: Array, heading: Array) -> tuple[Array, Array, Array]:
        """``time_gap``: the rectangles' centres move back (..., H, 2) along the plan, their
        headings (..., H, 2) and added half-lengths (..., H): ``time_gap`` seconds of the planned
        speed, as in the distributed planner (:func:`~.geometry.trail`)."""
        p = self.p
        if p.time_gap <= 0:
            return np.zeros_like(plans), heading, np.zeros(plans.shape[:-1])
        step = np.diff(plans, axis=-2, append=2 * plans[..., -1:, :] - plans[..., -2:-1, :])
        reach = np.hypot(step[..., 0], step[..., 1]) / p.T_s * p.time_gap
        return trail(plans, heading, reach)

    def _footprints(self, plans: Array, theta: Array) -> tuple[Array, Array, Array]:
        """The controlled vehicles' rectangles along ``plans`` (N, H, 2): headings (N, H, 2),
        centre offsets from the plan points (N, H, 2) and half-lengths (N, H)."""
        heading = directions_along(plans, unit(theta))
        back, heading, extra = self._time_gap(plans, heading)
        half_l = np.array([v.l for v in self.planners.values()])[:, None]
        return heading, back, half_l + extra

    def _clearance(self, vids: list[str], x: Array, rows: JointRows, linked: Array,
                   ext: Externals) -> tuple[list[dict[str, float]], Array]:
        """Per vehicle, at the plan ``x`` (local frame): the min over h of the linearized phi
        against every other vehicle in range (both rows of the pair: each one's circle outside
        the other's rectangle) and every obstacle; and the number of its active rows (a pair row
        counted for the vehicle whose circle it keeps out)."""
        qp, N = self._qp, len(vids)
        I, J = qp.I, qp.J
        phi = np.einsum("phd,phd->ph", rows.pair_grad, x[I] - x[J]) - rows.pair_bound
        C = np.full((N, N), np.inf)
        C[I, J] = phi.min(axis=1)
        C = np.minimum(C, C.T)
        in_range = linked[I, J]
        n_active = np.zeros(N, dtype=int)
        np.add.at(n_active, I[in_range], np.count_nonzero(phi[in_range] < 1e-6, axis=1))
        clearance = [{vids[j]: float(C[i, j]) for j in np.flatnonzero(linked[i])} for i in range(N)]
        M = ext.idx.shape[1]
        if M:
            phi_e = np.einsum("nshd,nhd->nsh", rows.ext_grad, x) - rows.ext_bound
            blocks = [phi_e[:, :M]]
            if self.p.mutual_margin:
                blocks.append(phi_e[:, self._capacity : self._capacity + M])
            phi_m = np.min(blocks, axis=0)  # (N, M, H)
            for k in range(N):
                for m, oid in enumerate(ext.ids[k]):
                    clearance[k][oid] = float(phi_m[k, m].min())
            n_active += np.count_nonzero((np.stack(blocks) < 1e-6) & ext.active[None, ..., None],
                                         axis=(0, 2, 3))
        return clearance, n_active
