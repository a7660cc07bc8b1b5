"""Reference paths and trajectories: where each vehicle wants to be.

A :class:`Path` is a polyline (a lane centreline, a chain of them through a junction, or a straight
line to a goal in free space). The reference trajectory ``x_ref`` samples it at ``H`` points spaced
``v_des T_s`` in arc length, starting from the projection of the vehicle's current position; with a
speed profile (:func:`speed_profile`) the spacing is ``min(v_des, v(s)) T_s``, integrated forward.
A :class:`Route` adds what the planner needs besides the path: the road corridor (linear QP rows)
and the deadlock measure of ``Eq_Deadlock``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import compiled
from .geometry import Array

_NONE = np.empty(0)  # no corridor profile

class Path:
    """A polyline with arc length; past its end it continues straight (``extend``) or stops."""

    def __init__(self, points: Array, extend: bool = True) -> None:
        pts = np.asarray(points, dtype=float)
        keep = np.concatenate([[True], np.hypot(*np.diff(pts, axis=0).T) > 1e-9])
        pts = pts[keep]
        if len(pts) < 2:
            raise ValueError("a path needs two distinct points")
        self.points = pts
        self.extend = extend
        seg = np.diff(pts, axis=0)
        self._seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self._tangent = seg / self._seg_len[:, None]
        self.s = np.concatenate([[0.0], np.cumsum(self._seg_len)])
        self.length = float(self.s[-1])
        self._along_lo = np.zeros(len(seg))
        self._along_hi = self._seg_len.copy()
        self._start = np.ascontiguousarray(pts[:-1])
        if extend:
            self._along_lo[0], self._along_hi[-1] = -np.inf, np.inf
        self.profile: tuple[Array, Array] | None = None  # (s grid, v) [m, m/s]; None: v_des only
        self.limits: Array | None = None  # the lanes' speed limit per segment [m/s], if known
        self._clock: dict[float, Array] = {}  # per desired speed: time to reach each grid s [s]

    @property
    def segments(self) -> tuple[Array, Array, Array, Array]:
        """The segments' starts and unit tangents (K, 2) and the along-segment limits of a
        projection (K,): with ``s``, the arrays the compiled projection takes
        (:func:`~sumo_cfs.planning.compiled.reference.project`)."""
        return self._start, self._tangent, self._along_lo, self._along_hi

    def project(self, points: Array) -> tuple[Array, Array]:
        """Arc length ``s`` of the nearest path point and signed lateral offset (left positive).

        ``points`` is (P, 2). Beyond the ends (with ``extend``) the end segments are prolonged,
        so a vehicle ahead of the path's end still gets a meaningful projection. Per point the
        first nearest segment (compiled, :func:`~sumo_cfs.planning.compiled.reference.project`).
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        out_s, out_lateral = np.empty(len(pts)), np.empty(len(pts))
        start, tangent, lo, hi = self.segments
        compiled.reference.project(pts, start, tangent, self.s, lo, hi, out_s, out_lateral)
        return out_s, out_lateral

    def at(self, s: Array) -> tuple[Array, Array]:
        """Points (.., 2) and unit tangents (.., 2) at arc lengths ``s``."""
        s = np.asarray(s, dtype=float)
        points, tangent = np.empty(s.shape + (2,)), np.empty(s.shape + (2,))
        compiled.reference.path_at(s.reshape(-1), self.points, self._tangent, self.s, not self.extend,
                                   self.length, points.reshape(-1, 2), tangent.reshape(-1, 2))
        return points, tangent

    def reference(self, x_c: Array, v_des: float, T_s: float, H: int) -> Array:
        """``x_ref`` (H, 2): H points spaced ``v_des T_s`` from the projection of ``x_c``; with a
        speed profile, the points reached at ``h T_s`` driving at ``min(v_des, v(s))``."""
        if self.profile is None or v_des <= 0:  # compiled: project, then at (the same numbers)
            out = np.empty((H, 2))
            start, tangent, lo, hi = self.segments
            compiled.reference.reference_line(np.asarray(x_c, dtype=float).reshape(-1, 2), start,
                                              tangent, self.s, lo, hi, self.points, not self.extend,
                                              self.length, v_des * T_s, out)
            return out
        s0, _ = self.project(x_c)
        grid, v = self.profile
        clock = self._clock.get(v_des)
        if clock is None:  # once per route and desired speed (it changes on deadlock events only)
            if len(self._clock) > 16:
                self._clock.clear()
            u = np.minimum(v, v_des)
            clock = np.concatenate([[0.0], np.cumsum(2 * np.diff(grid) / (u[1:] + u[:-1]))])
            self._clock[v_des] = clock
        u0, u1 = min(v[0], v_des), min(v[-1], v_des)
        s_0 = float(s0[0])
        t0 = s_0 / u0 if s_0 < grid[0] else (
            clock[-1] + (s_0 - grid[-1]) / u1 if s_0 > grid[-1] else np.interp(s_0, grid, clock))
        t = t0 + T_s * np.arange(H)
        s = np.interp(t, clock, grid)
        s = np.where(t < 0, t * u0, np.where(t > clock[-1], grid[-1] + (t - clock[-1]) * u1, s))
        return self.at(s)[0]

    def limit_at(self, s: float) -> float:
        """The lane's speed limit at arc length ``s`` [m/s] (``limits``; inf when unknown)."""
        if self.limits is None:
            return math.inf
        k = int(np.searchsorted(self.s, s, side="right")) - 1
        return float(self.limits[min(max(k, 0), len(self.limits) - 1)])

    def speed_at(self, s: float, v_des: float) -> float:
        """``v_des`` capped by the speed profile at arc length ``s`` (``v_des`` without one)."""
        if self.profile is None:
            return v_des
        return min(v_des, float(np.interp(s, *self.profile)))


CORNER = 5.0  # a polyline vertex's heading change is spread over up to this on either side [m]


def heading_along(path: Path, s: Array) -> Array:
    """The path's heading [rad, unwrapped] at ``s`` as the smooth curve its vertices sample: each
    segment's heading holds on its middle and blends linearly into the next across the vertex,
    over half of each segment but at most ``CORNER`` into it."""
    theta = np.unwrap(np.arctan2(path._tangent[:, 1], path._tangent[:, 0]))
    c = np.minimum(path._seg_len / 2, CORNER)
    knots = np.stack([path.s[:-1] + c, path.s[1:] - c], axis=1).ravel()
    return np.interp(s, knots, np.repeat(theta, 2))


def speed_profile(path: Path, seg_limits: Array, a_lat_max: float, decel: float,
                  ds: float = 1.0, window: float = 5.0, from_start: bool = False
                  ) -> tuple[Array, Array]:
    """The desired-speed cap along ``path`` on a grid of ``ds`` [m]: ``min(lane limit,
    sqrt(a_lat_max / kappa))``, ramped down before every slower section at ``decel`` [m/s^2].

    ``seg_limits`` (one per path segment) are the lanes' speed limits [m/s]. ``kappa`` is the
    mean curvature over ``window`` [m] of :func:`heading_along`. Backward pass: ``v(s) <=
    sqrt(v(s')^2 + 2 decel (s' - s))``, so a vehicle at the profile's speed reaches a lower limit
    braking at ``decel``. ``from_start``: a segment's limit also holds at the grid point before
    its start, so that the cap is nowhere above a lane's limit inside the lane (a bound, not a
    wish).
    """
    n = max(int(np.ceil(path.length / ds)), 1)
    grid = np.linspace(0.0, path.length, n + 1)
    seg = np.minimum(np.searchsorted(path.s, grid, side="right") - 1, len(seg_limits) - 1)
    limit = np.asarray(seg_limits, dtype=float)[seg]
    limit[1:] = np.minimum(limit[1:], limit[:-1])  # a grid point within the cells on both sides
    if from_start:
        k = np.searchsorted(grid, path.s[:len(seg_limits)], side="right") - 1
        np.minimum.at(limit, np.clip(k, 0, n), np.asarray(seg_limits, dtype=float))
    kappa = np.abs(heading_along(path, grid + window / 2)
                   - heading_along(path, grid - window / 2)) / window
    v = np.minimum(limit, np.sqrt(a_lat_max / np.maximum(kappa, 1e-9)))
    # v(s)^2 <= min over s' >= s of (v(s')^2 + 2 decel s') - 2 decel s: a reversed running minimum
    reach = np.minimum.accumulate((v**2 + 2 * decel * grid)[::-1])[::-1]
    return grid, np.sqrt(np.maximum(reach - 2 * decel * grid, 0.0))


@dataclass(frozen=True)
class Route:
    """A vehicle's reference path with its corridor and deadlock measure.

    ``lateral_bounds`` (lo, hi) [m], offsets from the path (left positive) that the plan's points
    must keep, as linear QP rows; ``(0, 0)`` is the intersection scenario's "do not deviate from the
    lane centreline", ``None`` leaves the plan free. ``bounds_profile`` (s, lo, hi), where the
    corridor changes along the route (lanes changed, edges of other widths), overrides them
    (``lateral_bounds`` then holds those at the start). ``deadlock_point``: the intersection variant
    of ``Eq_Deadlock``, which measures the distance to the point where the outgoing lane leaves
    the junction instead of the distance to the reference path.
    """

    path: Path
    lateral_bounds: tuple[float, float] | None = None
    deadlock_point: tuple[float, float] | None = None
    bounds_profile: tuple[Array, Array, Array] | None = None

    def bounds_at(self, s: Array) -> tuple[Array | float, Array | float]:
        """The corridor (lo, hi) at arc lengths ``s``: scalars when it is constant."""
        if self.bounds_profile is None:
            assert self.lateral_bounds is not None
            return self.lateral_bounds
        grid, lo, hi = self.bounds_profile
        return np.interp(s, grid, lo), np.interp(s, grid, hi)

    def corridor_rows(self, x_k: Array, origin: Array) -> tuple[Array | None, ...]:
        """The corridor's QP rows ``lo_h <= n_h . (x^h - origin) <= hi_h`` linearised at the
        projection of the iterate ``x_k`` (H, 2): the left normals ``n_h`` (H, 2) and both bounds
        (H,), compiled (:func:`~sumo_cfs.planning.compiled.reference.road_rows`); Nones without a
        corridor."""
        if self.lateral_bounds is None:
            return None, None, None
        if self.bounds_profile is None:
            (lo, hi), grid, lo_grid, hi_grid = self.lateral_bounds, _NONE, _NONE, _NONE
        else:
            lo, hi = 0.0, 0.0
            grid, lo_grid, hi_grid = (np.asarray(a, dtype=float) for a in self.bounds_profile)
        path, H = self.path, len(x_k)
        normal, row_lo, row_hi = np.empty((H, 2)), np.empty(H), np.empty(H)
        compiled.reference.road_rows(x_k, origin, *path.segments[:2], path.s, *path.segments[2:],
                                     path.points, not path.extend, path.length, float(lo), float(hi),
                                     grid, lo_grid, hi_grid, normal, row_lo, row_hi)
        return normal, row_lo, row_hi

    def deadlock_distances(self, points: Array) -> Array:
        """``d(x^{-n}, x_ref)`` of ``Eq_Deadlock``: signed (left positive) lateral offsets, or
        distances to ``deadlock_point``."""
        if self.deadlock_point is None:
            return self.path.project(points)[1]
        return np.hypot(*(np.atleast_2d(points) - np.asarray(self.deadlock_point)).T)

    def end_test(self, points: Array, n: int, epsilon_2: float) -> tuple[float, float, bool]:
        """The deadlock test's numbers of a plan ``points`` (K, 2) in one compiled call
        (:func:`~sumo_cfs.planning.compiled.reference.plan_end`): of :meth:`deadlock_distances` of its
        last ``n`` points the mean and the spread (max - min), and :meth:`reached`."""
        start, tangent, lo, hi = self.path.segments
        to_point = self.deadlock_point is not None
        mean, spread, s_end = compiled.reference.plan_end(
            points, n, start, tangent, self.path.s, lo, hi, self._point, to_point)
        return mean, spread, bool(s_end >= self._point_s) if to_point else \
            bool(abs(mean) < epsilon_2)

    @cached_property
    def _arrays(self) -> tuple:
        """This route's part of :func:`route_arrays`: its path's number of segments, the
        segments' arrays, the vertices' arc lengths and points, clamp and length, then the
        deadlock point, whether there is one and its arc length."""
        path, to_point = self.path, self.deadlock_point is not None
        return (len(path.s) - 1, *path.segments, path.s, path.points, not path.extend,
                path.length, self._point, to_point, self._point_s if to_point else 0.0)

    @cached_property
    def _point(self) -> Array:
        """``deadlock_point`` as an array ((0, 0) without one)."""
        return np.asarray(self.deadlock_point or (0.0, 0.0), dtype=float)

    @cached_property
    def _point_s(self) -> float:
        """The arc length of the projection of ``deadlock_point`` (:meth:`reached`)."""
        return float(self.path.project(self._point[None])[0][0])

    def reached(self, plan_end: Array, epsilon_2: float) -> bool:
        """Whether a plan ending in ``plan_end`` (n, 2) has converged to the reference.

        On a lane: its mean offset is below ``epsilon_2``. With a deadlock point: its last point
        has passed that point along the path (:meth:`end_test`'s third number).
        """
        return self.end_test(plan_end, len(plan_end), epsilon_2)[2]


_ROUTES: list = [[], ()]  # the routes of the last route_arrays call and their arrays


def route_arrays(routes: Sequence[Route]) -> tuple[Array, ...]:
    """The ``routes``' paths concatenated for the compiled kernels over many vehicles
    (:func:`~sumo_cfs.planning.compiled.reference.path_tangents`,
    :func:`~sumo_cfs.planning.compiled.reference.plan_ends`): each path's first segment row (n + 1,),
    the segments' starts, tangents and along limits, the vertices' arc lengths and points (one row
    more per path), the clamps (not ``extend``) and lengths; then the deadlock points (n, 2),
    whether each route has one and their arc lengths. Kept while the routes are the same objects
    (round to round), each route's own part while it lives (vehicles come and go)."""
    last = _ROUTES[0]
    if len(last) != len(routes) or any(a is not b for a, b in zip(last, routes, strict=True)):
        cols = list(zip(*(r._arrays for r in routes), strict=True))
        first = np.zeros(len(routes) + 1, dtype=np.int64)
        np.cumsum(cols[0], out=first[1:])
        _ROUTES[:] = [list(routes), (
            first, *(np.concatenate(c) for c in cols[1:7]), np.array(cols[7], dtype=np.bool_),
            np.array(cols[8], dtype=float), np.array(cols[9], dtype=float).reshape(-1, 2),
            np.array(cols[10], dtype=np.bool_), np.array(cols[11], dtype=float))]
    return _ROUTES[1]


def end_tests(routes: Sequence[Route], plans: Sequence[Array], n: int,
              epsilon_2: float) -> tuple[list[float], list[float], list[bool]]:
    """:meth:`Route.end_test` of each route's plan ``plans[i]`` (K_i, 2), in one compiled call
    (:func:`~sumo_cfs.planning.compiled.reference.plan_ends`), the same numbers."""
    k = len(routes)
    first = np.zeros(k + 1, dtype=np.int64)
    np.cumsum([len(pts) for pts in plans], out=first[1:])
    mean, spread, reached = np.empty(k), np.empty(k), np.empty(k, dtype=np.bool_)
    if k:
        arrays = route_arrays(routes)
        compiled.reference.plan_ends(np.concatenate(plans), first, n, *arrays[:6], *arrays[9:],
                                     epsilon_2, mean, spread, reached)
    return mean.tolist(), spread.tolist(), reached.tolist()
