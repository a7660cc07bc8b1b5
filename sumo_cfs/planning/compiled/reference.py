"""Compiled :mod:`~sumo_cfs.planning.reference`: projections on a path and points along it, the
straight reference, the road corridor's rows, the paths' tangents and the deadlock test's numbers
of a plan's end."""

from __future__ import annotations

import numpy as np
from numba import njit

from .numeric import Array, interp, pairwise_sum


@njit(cache=True)
def project(points: Array, start: Array, tangent: Array, s: Array, lo: Array, hi: Array,
            out_s: Array, out_lateral: Array) -> None:
    """:meth:`~sumo_cfs.planning.reference.Path.project` of ``points`` (P, 2) on the polyline of
    segments from ``start`` (K, 2) along unit ``tangent`` (K, 2) with arc lengths ``s`` (K + 1,)
    and along-segment limits ``lo``/``hi`` (K,): per point the first nearest segment's arc length
    (on a single segment: the clipped along-track offset alone) and lateral offset."""
    K = len(start)
    for p in range(len(points)):
        best, s_best, lat_best = np.inf, 0.0, 0.0
        for k in range(K):
            rx, ry = points[p, 0] - start[k, 0], points[p, 1] - start[k, 1]
            along = rx * tangent[k, 0] + ry * tangent[k, 1]
            lateral = ry * tangent[k, 0] - rx * tangent[k, 1]
            along_c = min(max(along, lo[k]), hi[k])
            if K == 1:
                s_best, lat_best = along_c, lateral
                break
            d = (along - along_c) * (along - along_c) + lateral * lateral
            if d < best or k == 0:
                best, s_best, lat_best = d, s[k] + along_c, lateral
        out_s[p], out_lateral[p] = s_best, lat_best


@njit(cache=True)
def path_at(s_in: Array, points: Array, tangent: Array, s: Array, clamp: bool, length: float,
            out_points: Array, out_tangent: Array) -> None:
    """:meth:`~sumo_cfs.planning.reference.Path.at` for arc lengths ``s_in`` (n,) on the polyline
    of vertices ``points`` (K + 1, 2), unit segment ``tangent`` (K, 2) and vertex arc lengths
    ``s`` (K + 1,); ``clamp``: ``s_in`` first clipped to [0, ``length``]."""
    K = len(tangent)
    for i in range(len(s_in)):
        x = s_in[i]
        if clamp:
            x = min(max(x, 0.0), length)
        k = 0
        if K > 1:
            k = min(max(np.searchsorted(s, x, side="right") - 1, 0), K - 1)
        ds = x - s[k]
        for d in range(2):
            out_tangent[i, d] = tangent[k, d]
            out_points[i, d] = points[k, d] + ds * tangent[k, d]


@njit(cache=True)
def reference_line(x_c: Array, start: Array, tangent: Array, s: Array, lo: Array, hi: Array,
                   points: Array, clamp: bool, length: float, spacing: float, out: Array) -> None:
    """``Path.reference`` without a speed profile: the first point of ``x_c`` (P, 2) projected on
    the path (``project``), then the path at ``s0 + spacing * h`` (``path_at``)
    into ``out`` (H, 2)."""
    H = out.shape[0]
    s0, lateral = np.empty(1), np.empty(1)
    project(x_c[:1], start, tangent, s, lo, hi, s0, lateral)
    at = np.empty(H)
    for h in range(H):
        at[h] = s0[0] + spacing * float(h)
    path_at(at, points, tangent, s, clamp, length, out, np.empty((H, 2)))


@njit(cache=True)
def road_rows(x_k: Array, origin: Array, start: Array, tangent: Array, knots: Array,
              along_lo: Array, along_hi: Array, vertices: Array, clamp: bool, length: float,
              lo: float, hi: float, grid: Array, lo_grid: Array, hi_grid: Array, normal: Array,
              out_lo: Array, out_hi: Array) -> None:
    """The corridor rows ``lo_h <= n_h . (x^h - origin) <= hi_h`` at the projection of ``x_k``
    (H, 2) on a path (its ``project`` and ``at`` arrays, :mod:`~sumo_cfs.planning.reference`):
    the left normals ``n_h`` into ``normal`` (H, 2) and ``n_h . (foot_h - origin)`` plus the
    corridor into ``out_lo``/``out_hi`` (H,); the corridor is ``lo``/``hi`` where ``grid`` is
    empty, else interpolated on it (``Route.bounds_profile``)."""
    H = len(x_k)
    s, lateral = np.empty(H), np.empty(H)
    project(x_k, start, tangent, knots, along_lo, along_hi, s, lateral)
    foot, tan = np.empty((H, 2)), np.empty((H, 2))
    path_at(s, vertices, tangent, knots, clamp, length, foot, tan)
    for h in range(H):
        nx, ny = -tan[h, 1], tan[h, 0]
        normal[h, 0], normal[h, 1] = nx, ny
        c = nx * (foot[h, 0] - origin[0]) + ny * (foot[h, 1] - origin[1])
        if len(grid):
            out_lo[h] = c + interp(s[h], grid, lo_grid)
            out_hi[h] = c + interp(s[h], grid, hi_grid)
        else:
            out_lo[h], out_hi[h] = c + lo, c + hi


@njit(cache=True)
def path_tangents(x: Array, first: Array, start: Array, tangent: Array, lo: Array, hi: Array,
                  s: Array, points: Array, clamp: Array, length: Array, out: Array) -> None:
    """Per point ``x[i]`` (n, 2) the unit tangent of its own path at its projection
    (``Path.project``, then ``Path.at``: ``project``, ``path_at``) into ``out[i]``.
    The paths' arrays are concatenated: path i's segments are rows ``first[i]:first[i + 1]`` of
    ``start``, ``tangent``, ``lo``, ``hi``, its vertices (one more) rows ``first[i] + i :
    first[i + 1] + i + 1`` of ``s`` and ``points``."""
    s0, lateral = np.empty(1), np.empty(1)
    at, tan = np.empty((1, 2)), np.empty((1, 2))
    for i in range(len(x)):
        a, b = first[i], first[i + 1]
        project(x[i:i + 1], start[a:b], tangent[a:b], s[a + i:b + i + 1], lo[a:b], hi[a:b], s0,
                lateral)
        path_at(s0, points[a + i:b + i + 1], tangent[a:b], s[a + i:b + i + 1], clamp[i],
                length[i], at, tan)
        out[i, 0], out[i, 1] = tan[0, 0], tan[0, 1]


@njit(cache=True)
def plan_end(points: Array, n: int, start: Array, tangent: Array, s: Array, lo: Array, hi: Array,
             point: Array, to_point: bool) -> tuple[float, float, float]:
    """The deadlock test's numbers of a plan's last ``n`` points (of ``points`` (K, 2)): the mean
    (``np.mean``) and spread (``np.max - np.min``, NaN if any is) of their distances to the
    reference (``Route.deadlock_distances``: lateral offsets from the path's projection, or with
    ``to_point`` ``np.hypot`` to ``point`` (2,)), and the last point's arc length on the path."""
    end = points[max(len(points) - n, 0):]
    m = len(end)
    s_out, d = np.empty(m), np.empty(m)
    project(end, start, tangent, s, lo, hi, s_out, d)
    if to_point:
        for k in range(m):
            d[k] = np.hypot(end[k, 0] - point[0], end[k, 1] - point[1])
    hi_d, lo_d = d[0], d[0]
    for k in range(1, m):
        if hi_d == hi_d and not d[k] <= hi_d:
            hi_d = d[k]
        if lo_d == lo_d and not d[k] >= lo_d:
            lo_d = d[k]
    return pairwise_sum(d) / m, hi_d - lo_d, s_out[m - 1]


@njit(cache=True)
def plan_ends(points: Array, pfirst: Array, n: int, first: Array, start: Array, tangent: Array,
              lo: Array, hi: Array, s: Array, point: Array, to_point: Array, point_s: Array,
              epsilon_2: float, mean: Array, spread: Array, reached: Array) -> None:
    """:func:`plan_end` of many plans, plan i rows ``pfirst[i]:pfirst[i + 1]`` of ``points``, on
    its own route (the arrays of ``reference.route_arrays``), and ``Route.reached``: the last
    point past the deadlock point's arc length ``point_s[i]``, else ``|mean| < epsilon_2``."""
    for i in range(len(pfirst) - 1):
        a, b = first[i], first[i + 1]
        m, sp, s_end = plan_end(points[pfirst[i]:pfirst[i + 1]], n, start[a:b], tangent[a:b],
                                s[a + i:b + i + 1], lo[a:b], hi[a:b], point[i], to_point[i])
        mean[i], spread[i] = m, sp
        reached[i] = s_end >= point_s[i] if to_point[i] else abs(m) < epsilon_2
