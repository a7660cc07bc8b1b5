"""One vehicle's CFS-DMPC planner: lines 4-7 of Algorithm 1 for vehicle i.

Each replanning resamples the neighbours' broadcast plans at the current time, convexifies the
collision constraints around the previous plan (``Eq_DCFS_constraint``, the convex feasible set),
solves the QP and broadcasts the result. Collision rows, per neighbour and step, in one of two
geometries:

- ``paper`` (``Eq_DCFS_constraint``): ``sd(x^h, O_j^h) >= r``, the ego's centre circle of radius
  ``r`` outside the neighbour's rectangle ``O_j^h``;
- ``rectangles``: ``gap(R_i^h(x^h), O_j^h) >= margin``, the ego's own rectangle ``R_i^h`` (its own
  half sizes, centred at ``x^h``, headed along its previous plan and held there for the replanning)
  and the neighbour's rectangle at least ``margin`` apart along a separating axis
  (:func:`~sumo_cfs.planning.geometry.separation`). The gap is convex in ``x^h`` at fixed headings,
  so its linearisation is a lower bound and each iterate stays feasible, as with
  ``Eq_DCFS_constraint``; a positive margin makes overlapping footprints impossible at the planned
  headings, and the gap is the same seen from either vehicle. A car keeping the centre of a 3.2 m
  lane has 1.4 m to a 1.8 m wide car (1.05 m to a 2.5 m wide truck) keeping the next lane, so
  neither constrains the other, where the paper's ``r = 3`` (or 2.5) from the centre is violated
  by 0.7 (0.2) m.

One CFS iteration per replanning by default, as in the paper: each iterate
satisfies the original non-convex constraints, so stopping early is safe. A QP that OSQP does not
report ``solved`` never reaches the vehicle: the previous plan, shifted and braked along, is used
instead and the status is recorded.
"""

from __future__ import annotations

import time

import numpy as np

from . import compiled
from .fallback import A_BRAKE, fallback_plan, keep_clear_decel
from .following import eased_reach, follow_cap, reach_cap
from .geometry import MAX_TURN, Array, directions_along, unit
from .params import PlannerParams
from .plans import Obstacle, Plan, PlanResult, neighbour_arrays, resample
from .qp import AccelRows, QPSolution, VehicleQP
from .reference import Path, Route
from .replanning import Setup
from .stopline import StopLine, cap_reference

STAND_TOL = 1e-4  # standstill_rows: a row may ask this much less clearance than standing has [m]
COS_MAX_TURN = float(np.cos(MAX_TURN))  # geometry.trail's turn limit, its cosine


def objective(x: Array, s: Array, x_ref: Array, p: PlannerParams) -> float:
    """J of problem (Eq_DCFS_opt) without the constant 1/2 c_o x_ref' x_ref, world coordinates."""
    return compiled.qp_rows.objective(x, s, x_ref, float(p.c_o), float(p.c_a), float(p.c_s))


class VehiclePlanner:
    """The planner of one vehicle; it keeps its previous plan, duals and desired speed."""

    def __init__(self, vid: str, params: PlannerParams, route: Route, v_des: float,
                 initial_plan: Plan, capacity: int, size: tuple[float, float] | None = None,
                 geometry: str | None = None) -> None:
        self.id = vid
        self.p = params
        # its own half-length and half-width [m] (default: the planner's l, w) and row geometry
        self.l, self.w = size or (params.l, params.w)
        self.geometry = geometry or params.geometry
        if self.geometry not in ("paper", "rectangles"):
            raise ValueError(f"unknown geometry {self.geometry!r}")
        self._mutual = params.mutual_margin and self.geometry == "paper"
        self._weights = (float(params.c_o), float(params.c_a), float(params.c_s))  # objective's
        # the collision rows' threshold and the own half sizes as the kernels take them (2-D)
        self._threshold = float(params.margin if self.geometry == "rectangles" else params.r)
        self._own_l, self._own_w = np.full((1, 1), float(self.l)), np.full((1, 1), float(self.w))
        self.route = route
        self.v_des_original = v_des
        self.v_des = v_des
        self.plan = initial_plan
        self._capacity = max(1, min(capacity, params.max_neighbours))
        self._stop_rows = False  # the QP gets stop-line rows the first time a stop line comes
        self._qp = self._build_qp()
        self._slots: tuple[str, ...] = ()
        self._y: Array | None = None
        self._y_t0 = initial_plan.t0
        self.replannings = 0
        self.last_clearance: dict[str, float] = {}
        self._buf_cap: int | None = None
        self._buf: tuple[Array, ...] = ()
        self._rows_buf: tuple[Array, Array, Array] = (np.empty((0, 0)),) * 3

    def _buffers(self) -> tuple[Array, ...]:
        """Per-slot neighbour arrays, allocated once per capacity: the slots' centres, headings,
        half sizes (cap, 1) and use, then the time gap's trailed centres, headings and
        half-lengths (cap, H) and its reach (cap, H)."""
        p, cap = self.p, self._capacity
        if self._buf_cap != cap:
            self._buf_cap = cap
            self._buf = (np.zeros((cap, p.H, 2)), np.zeros((cap, p.H, 2)),
                         np.empty((cap, 1)), np.empty((cap, 1)), np.empty(cap, dtype=bool),
                         np.empty((cap, p.H, 2)), np.empty((cap, p.H, 2)), np.empty((cap, p.H)),
                         np.empty((cap, p.H)))
        return self._buf

    def _build_qp(self) -> VehicleQP:
        p = self.p
        slots = self._capacity * (2 if self._mutual else 1)
        accel = AccelRows(p.a_max, p.accel_weight, p.T_s, p.accel_start) if p.accel_bound \
            else None
        return VehicleQP(p.H, p.c_o, p.c_a, p.c_s, slots,
                         road=self.route.lateral_bounds is not None, stop=self._stop_rows,
                         accel=accel, solver=p.solver, free_first=p.free_first)

    def select_neighbours(self, x_c: Array, others: list[Obstacle]) -> list[Obstacle]:
        """The nearest ``max_neighbours`` within the sensing radius, in a stable (id) order; with
        ``ignore_behind``, none whose centre is behind the ego's rear along its reference."""
        if not others:
            return []
        rel = np.array([o.position for o in others]) - x_c
        d = np.hypot(rel[:, 0], rel[:, 1])
        seen = d <= self.p.sensing_radius
        if self.p.ignore_behind:
            _, tangent = self.route.path.at(self.route.path.project(x_c[None])[0])
            seen &= rel @ tangent[0] >= -self.l
        order = np.argsort(d, kind="stable")
        near = [others[k] for k in order[seen[order]][: self.p.max_neighbours].tolist()]
        return sorted(near, key=lambda o: o.id)

    def replan(self, t: float, x_c: Array, v: float, others: list[Obstacle],
               theta: float | None = None, stop: StopLine | None = None) -> PlanResult:
        """Plan from ``x_c`` [m] at time ``t`` [s] against the ``others``' plans; ``theta`` [rad],
        the current heading, heads the own rectangle where the previous plan does not move (default:
        along the reference); with a ``stop`` line, the plan stays behind it (``stopline.py``: its
        row, reference cap and fallback)."""
        start = time.perf_counter()
        x_c = np.asarray(x_c, dtype=float)
        neigh = self.select_neighbours(x_c, others)
        ids = tuple(o.id for o in neigh)
        return self.replan_with(t, x_c, v, ids, *neighbour_arrays(t, neigh, self.p), theta,
                                stop, start)

    def replan_with(self, t: float, x_c: Array, v: float, ids: tuple[str, ...], obs_m: Array,
                    heading_m: Array, half_l_m: Array, half_w_m: Array,
                    theta: float | None = None, stop: StopLine | None = None,
                    start: float | None = None) -> PlanResult:
        """:meth:`replan` with the neighbours already chosen (``ids``) and resampled at ``t``:
        centres ``obs_m`` and unit headings ``heading_m`` (M, H, 2), half sizes (M,) (see
        :func:`neighbour_arrays`); ``start`` is when the replanning began (default: now)."""
        return self.finish(self.setup(t, x_c, v, ids, obs_m, heading_m, half_l_m, half_w_m, theta,
                                      stop, start))

    def setup(self, t: float, x_c: Array, v: float, ids: tuple[str, ...], obs_m: Array,
              heading_m: Array, half_l_m: Array, half_w_m: Array, theta: float | None = None,
              stop: StopLine | None = None, start: float | None = None,
              x_k: Array | None = None) -> Setup:
        """:meth:`replan_with` up to its first linearisation; ``x_k``: the previous plan already
        resampled at ``t`` (default: resampled here)."""
        start = time.perf_counter() if start is None else start
        p, H = self.p, self.p.H
        if stop is not None and not self._stop_rows:  # built once, inactive (inf) from then on
            self._stop_rows = True
            self._qp, self._y = self._build_qp(), None
        M = len(ids)
        if self._capacity < M:
            self._capacity = min(p.max_neighbours, max(M, 2 * self._capacity))
            self._qp, self._y = self._build_qp(), None
        cap = self._capacity
        x_ref = self.route.path.reference(x_c, self.v_des, p.T_s, H)
        # neighbours at the ego's plan times, with their headings and footprints (unused slots
        # keep a harmless placeholder: their rows have infinite bounds); compiled
        obs, heading, half_l, half_w, active, obs_t, heading_t, half_l_t, reach = self._buffers()
        compiled.neighbours.load_slots(obs_m, heading_m, half_l_m, half_w_m, p.l, p.w, obs, heading,
                                       half_l, half_w, active)
        if p.time_gap > 0:
            # each neighbour's footprint reaches time_gap seconds of its planned speed further
            # back, along its own plan (geometry.trail); a standing placeholder's is none
            reach = reach[:M]
            compiled.neighbours.time_gap_reach(obs[:M], p.T_s, p.time_gap, reach)
            if p.gap_recovery > 0 and M:  # never over the ego's centre, growing (following.py)
                cap_now = reach_cap(x_c, obs[:M, 0], heading[:M, 0], half_l[:M, 0],
                                    half_w[:M, 0], *self._clearance())
                reach = eased_reach(reach, cap_now, p.gap_recovery, p.T_s)
            compiled.neighbours.trail_slots(obs, heading, half_l, M, reach, COS_MAX_TURN, obs_t,
                                            heading_t, half_l_t)
            obs, heading, half_l = obs_t, heading_t, half_l_t
        if p.follow_profile and M:  # braking room behind the leaders on the path (following.py)
            x_ref = follow_cap(x_ref, self.route.path, obs[:M], np.broadcast_to(half_l[:M], (M, H)),
                               half_w[:M], self.w, self._clearance()[1], p.T_s, p.follow_decel)
        stop_row = None
        if stop is not None:  # applied last: the stop-line profile only ever lowers the speed
            x_ref = cap_reference(x_ref, stop, p.T_s)
            stop_row = (stop.normal, stop.bound(x_c) - float(stop.normal @ x_c))
        # warm start: the previous plan shifted to now, duals shifted too (reset on a new set)
        if x_k is None:
            x_k = resample(self.plan.points, (t - self.plan.t0) / p.T_s, H)
        # the ego's own heading along its previous plan, held for this replanning; where that
        # plan stands still, its current heading (the reverse rows of mutual_margin: its
        # reference's); only the rectangles' rows and mutual_margin's reverse rows use it
        own = None
        if self.geometry == "rectangles" or self._mutual:
            own = directions_along(x_k[None], unit([_ref_theta(x_ref) if theta is None
                                                     or self._mutual else theta]))
        if self._mutual:
            assert own is not None
            # the reverse rows: the ego's own rectangle kept r away from each neighbour's centre,
            # i.e. the ego's point outside a rectangle of the ego's orientation centred on the
            # neighbour
            obs = np.concatenate([obs, obs])
            heading = np.concatenate([heading, np.broadcast_to(own, heading.shape)])
            half_l = np.concatenate([np.broadcast_to(half_l, (cap, H)),
                                     np.full((cap, H), self.l)])
            half_w = np.concatenate([half_w, np.full((cap, 1), self.w)])
            active = np.concatenate([active, active])
        accel_rows = self._accel_rows(x_ref, v, theta)
        warm_y = self._shifted_duals(t) if ids == self._slots else None
        self._slots = ids
        return Setup(t, x_c, v, stop, start, ids, x_ref, stop_row, obs, heading, half_l, half_w,
                     active, x_k, own, accel_rows, warm_y)

    def finish(self, su: Setup, first: tuple[Array, Array] | None = None) -> PlanResult:
        """The rest of :meth:`replan_with`: CFS iterations, QP solves, the result; ``first``: the
        rows' distances and gradients at ``su.x_k`` (:func:`linearise`), if computed already."""
        p, H = self.p, self.p.H
        x_c, ids, x_k, warm_y = su.x_c, su.ids, su.x_k, su.warm_y
        M, x_prev = len(ids), x_k
        solved: QPSolution | None = None
        status, iters, solver_s, cfs_iters, restarted = "", 0, 0.0, 0, False
        for it in range(1, p.max_cfs_iter + 1):
            cfs_iters = it
            sol, grad, bound, n, sec = self._solve_at(su, x_k, warm_y, True,
                                                      first if it == 1 else None)
            iters, solver_s, status = iters + n, solver_s + sec, sol.status
            if status != "solved" and solved is None and not restarted:
                # the convex feasible set around the previous plan is empty (the neighbours moved
                # into it): linearise once more around standing still here, which is inside its own
                # convex feasible set whenever stopping is safe
                restarted = True
                x_k, warm_y = np.repeat(x_c[None], H, axis=0), None
                sol, grad, bound, n, sec = self._solve_at(su, x_k, None, False, None, True)
                iters, solver_s, status = iters + n, solver_s + sec, sol.status
            if status != "solved":
                break
            solved, x_new = sol, np.empty((H, 2))
            moved = compiled.qp_rows.take_iterate(sol.x, x_c, x_k, x_new)
            x_k, warm_y = x_new, sol.y
            if moved < p.cfs_tol:
                break
        self.replannings += 1
        clearance, n_active = {}, 0
        if solved is not None:  # a failed later CFS iteration keeps the last feasible iterate
            plan = Plan(x_k, su.t, p.T_s)
            self._y, self._y_t0 = solved.y, su.t
            fell_back, status = False, "solved"
            # phi linearised at the last iterate: the QP's own rows, and (sd being convex) a lower
            # bound on the true clearance of the new plan; per neighbour min over h of
            # grad . (x - origin) - bound
            low = np.empty(M)
            J, n_active, change = compiled.qp_rows.plan_numbers(
                x_k, solved.s, su.x_ref, *self._weights, grad, bound, x_c,
                self._capacity if self._mutual else 0, M, 1e-6, x_prev, low)
            if M:
                clearance = dict(zip(ids, low.tolist(), strict=True))
        else:
            plan, status = self._fallback(su, status)
            fell_back = True
            J = objective(plan.points, np.zeros(2), su.x_ref, p)
            change = compiled.qp_rows.max_abs_diff(plan.points, x_prev, H - 1)
        self.plan = plan
        self.last_clearance = clearance
        return PlanResult(plan, status, fell_back, cfs_iters, iters,
                          time.perf_counter() - su.start, solver_s, J, n_active, ids, change,
                          clearance)

    def _solve_at(self, su: Setup, x_k: Array, warm_y: Array | None, retry: bool,
                  first: tuple[Array, Array] | None, standing: bool = False
                  ) -> tuple[QPSolution, Array, Array, int, float]:
        """``Eq_DCFS_constraint`` around ``x_k`` (``first``: its distances and gradients, given), then the QP:
        the solution, the rows' gradients and bounds, the solver's iterations and seconds. With
        ``retry`` a failure the solver does not certify as infeasible (iteration limit,
        inaccurate) is solved once more from cold duals; ``standing``: ``x_k`` is standing still
        at ``x_c``, and with ``standstill_rows`` no row asks for more clearance than standing
        still there has, less :data:`STAND_TOL`."""
        origin = su.x_c
        # grad . (x_k - origin) - (sd - threshold); standing, with standstill_rows: no row asks
        # for more than standing has
        standing = bool(standing and self.p.standstill_rows)
        if first is None:
            grad, bound = self._rows(x_k, su, standing)
        else:
            sd, grad = first
            bound = np.empty(sd.shape)
            compiled.qp_rows.collision_bounds(grad, sd, x_k, origin, self._threshold, STAND_TOL,
                                              standing, bound)
        road = self.route.corridor_rows(x_k, origin)
        sol = self._qp.solve(su.x_ref, grad, bound, su.active, *road, x_k, warm_y,
                             su.stop_row, su.accel_rows, origin)
        if retry and sol.status != "solved" and "infeasible" not in sol.status:
            n, sec = sol.iterations, sol.solve_seconds
            sol = self._qp.solve(su.x_ref, grad, bound, su.active, *road, x_k, None,
                                 su.stop_row, su.accel_rows, origin)
            return sol, grad, bound, n + sol.iterations, sec + sol.solve_seconds
        return sol, grad, bound, sol.iterations, sol.solve_seconds

    def _fallback(self, su: Setup, status: str) -> tuple[Plan, str]:
        """The previous plan, shifted and braked along, and the status recorded with it."""
        M, p = len(su.ids), self.p
        brake = A_BRAKE
        if p.fallback_keep_clear and M:
            brake = self._keep_clear(su.t, su.x_c, su.v, su.obs[:M], su.half_l[:M],
                                     su.half_w[:M])
            status = f"{status} (brake {brake:.2f} m/s2)"
        plan = fallback_plan(self.plan, su.t, p.H, su.x_c, su.v, brake, stop=su.stop)
        self._y, self._slots = None, ()
        return plan, f"fallback: {status}"

    def _rows(self, x_k: Array, su: Setup, standing: bool) -> tuple[Array, Array]:
        """:meth:`linearise` at ``x_k`` and the rows' bounds (:meth:`_solve_at`) in one compiled
        call: the gradients (rows, H, 2) and bounds (rows, H), in the planner's buffers (valid
        until its next CFS step; the QP and the result's numbers take copies)."""
        S, H = su.obs.shape[:2]
        if self._rows_buf[0].shape != (S, H):  # once per row count: each CFS step overwrites
            self._rows_buf = (np.empty((S, H)), np.empty((S, H, 2)), np.empty((S, H)))
        sd, grad, bound = self._rows_buf
        if self.geometry == "rectangles":
            assert su.own is not None
            compiled.qp_rows.rectangle_rows(x_k[None], su.own, self._own_l, self._own_w, su.obs,
                                            su.heading, su.half_l, su.half_w, su.x_c,
                                            self._threshold, STAND_TOL, standing, sd, grad, bound)
        else:
            compiled.qp_rows.paper_rows(x_k[None], su.obs, su.heading, su.half_l, su.half_w, su.x_c,
                                        self._threshold, STAND_TOL, standing, sd, grad, bound)
        return grad, bound

    def linearise(self, x_k: Array, su: Setup) -> tuple[Array, Array]:
        """The collision rows' distances (rows, H) and gradients (rows, H, 2) at ``x_k``: the
        compiled kernels of :func:`~sumo_cfs.planning.geometry.separation` /
        :func:`~sumo_cfs.planning.geometry.signed_distance` called directly on the setup's
        (rows, H, 2) arrays and 2-D half sizes (the functions' own shape checks cost more than
        the kernels)."""
        S, H = su.obs.shape[:2]
        sd, grad = np.empty((S, H)), np.empty((S, H, 2))
        if self.geometry == "rectangles":
            assert su.own is not None
            compiled.geometry.separation_grid(x_k[None], su.own, self._own_l, self._own_w, su.obs,
                                              su.heading, su.half_l, su.half_w, sd, grad)
        else:
            compiled.geometry.signed_distance_grid(x_k[None], su.obs, su.heading, su.half_l, su.half_w,
                                                   sd, grad)
        return sd, grad

    def _clearance(self) -> tuple[float, float, bool]:
        """What a row keeps between the ego's centre and a footprint ahead in its lane: laterally
        beyond the footprint's side, behind its rear, and whether the corners are rounded."""
        if self.geometry == "rectangles":
            return self.w + self.p.margin, self.l + self.p.margin, False
        return self.p.r, self.p.r, True

    def _keep_clear(self, t: float, x_c: Array, v: float, ahead: Array, half_l: Array,
                    half_w: Array) -> float:
        """The fallback's deceleration under ``fallback_keep_clear``: enough to stay behind the
        neighbours' predicted footprints along the previous plan, between the controller's 5 and
        ``a_emergency`` m/s^2."""
        p = self.p
        pts = self.plan.at(t, p.H)
        pts = pts - pts[0] + x_c
        if np.hypot(*(pts[-1] - pts[0])) < 1e-6:
            return A_BRAKE
        return keep_clear_decel(Path(pts, extend=True), v, p.T_s, p.H, ahead, half_l, half_w,
                                self.l, self.w, A_BRAKE, max(A_BRAKE, p.a_emergency))

    def _shifted_duals(self, t: float) -> Array | None:
        """The last duals moved forward by the steps elapsed since they were computed."""
        if self._y is None:
            return None
        return self._y[self._qp.dual_shift(int(round((t - self._y_t0) / self.p.T_s)))]

    def _accel_rows(self, x_ref: Array, v: float, theta: float | None
                    ) -> tuple[Array, float] | None:
        """The acceleration rows' numbers (``accel_bound``): the reference's unit tangent at each
        plan step, and ``t_1 . (x^c - x^0) = v T_s t_1 . u_theta`` for the start row (``theta``
        None: the reference's heading)."""
        if not self.p.accel_bound:
            return None
        if theta is None:
            theta = _ref_theta(x_ref)
        path = self.route.path
        tangents = path.at(path.project(x_ref)[0])[1]
        u = np.array([np.cos(theta), np.sin(theta)])
        return tangents, float(v * self.p.T_s * tangents[0] @ u)


def _ref_theta(x_ref: Array) -> float:
    """The heading [rad] of the reference from its first point to its last."""
    ref_dir = x_ref[-1] - x_ref[0]
    return float(np.arctan2(ref_dir[1], ref_dir[0]))
