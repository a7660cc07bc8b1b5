"""Signed distance from points to oriented rectangles, the separating-axis gap between two
rectangles, and their (sub)gradients.

A rectangle is its centre ``c``, heading ``theta`` [rad, counter-clockwise from +x], half-length
``l`` along the heading and half-width ``w`` across it. Distances are negative inside (overlap).
All functions broadcast over leading axes, so one call covers a horizon x neighbours grid. On
the planner's ``(S, H)`` grids (points ``(1 or S, H, 2)``, rectangles ``(S, H, 2)``, half sizes
scalars or 2-D) :func:`signed_distance` and :func:`separation` run the compiled kernels of
:mod:`~sumo_cfs.planning.compiled.geometry`, bit for bit this numpy code, which runs for other shapes.
"""

from __future__ import annotations

import numpy as np

from . import compiled
from .compiled.numeric import Array


def _grid_size(a: float | Array, S: int, H: int) -> Array | None:
    """A half size as a 2-D float array broadcasting against ``(S, H)`` (None: it does not)."""
    if isinstance(a, float | int):
        return np.full((1, 1), float(a))
    if a.ndim == 2 and a.dtype == np.float64 and a.shape[0] in (1, S) and a.shape[1] in (1, H):
        return a
    return None


def _grid_points(a: Array, S: int, H: int) -> bool:
    """Whether ``a`` is a ``(1 or S, H, 2)`` float array."""
    return a.ndim == 3 and a.dtype == np.float64 and a.shape[0] in (1, S) and a.shape[1:] == (H, 2)


def signed_distance(
    points: Array, centres: Array, heading: Array, l: float | Array, w: float | Array,
    with_grad: bool = True,
) -> tuple[Array, Array | None]:
    """Signed distance ``sd`` [m] and its gradient w.r.t. the point (unit vectors).

    ``points`` and ``centres`` are (..., 2); ``heading`` is the rectangles' unit direction
    (cos theta, sin theta), (..., 2) (see :func:`directions_along`). Outside the rectangle the gradient
    points from the nearest boundary point to the point; inside (and on the boundary) it is the
    outward normal of the nearest side, a subgradient where sides tie. At the exact centre the
    +heading side is chosen, so the gradient is never zero. ``with_grad=False`` skips it.
    """
    if centres.ndim == 3 and _grid_points(centres, len(centres), centres.shape[1]):
        S, H = centres.shape[:2]
        lg, wg = _grid_size(l, S, H), _grid_size(w, S, H)
        if _grid_points(points, S, H) and _grid_points(heading, S, H) and len(heading) == S \
                and lg is not None and wg is not None:
            sd, grad = np.empty((S, H)), np.empty((S, H, 2))
            compiled.geometry.signed_distance_grid(points, centres, heading, lg, wg, sd, grad)
            return sd, grad if with_grad else None
    cos, sin = heading[..., 0], heading[..., 1]
    rx = points[..., 0] - centres[..., 0]
    ry = points[..., 1] - centres[..., 1]
    # local frame: u along the heading, v to its left
    u = cos * rx + sin * ry
    v = cos * ry - sin * rx
    du = np.abs(u) - l
    dv = np.abs(v) - w
    ou, ov = np.maximum(du, 0.0), np.maximum(dv, 0.0)
    outside = np.sqrt(ou * ou + ov * ov)
    sd = outside + np.minimum(np.maximum(du, dv), 0.0)
    if not with_grad:
        return sd, None
    su = np.where(u >= 0.0, 1.0, -1.0)
    sv = np.where(v >= 0.0, 1.0, -1.0)
    is_out = outside > 0.0
    inv = 1.0 / np.where(is_out, outside, 1.0)
    along_u = du >= dv  # nearest side when inside or on the boundary
    gu = su * np.where(is_out, ou * inv, along_u)
    gv = sv * np.where(is_out, ov * inv, ~along_u)
    grad = np.empty(gu.shape + (2,))
    grad[..., 0] = cos * gu - sin * gv
    grad[..., 1] = sin * gu + cos * gv
    return sd, grad


def separation(
    c1: Array, u1: Array, l1: float | Array, w1: float | Array,
    c2: Array, u2: Array, l2: float | Array, w2: float | Array,
) -> tuple[Array, Array]:
    """Separating-axis gap ``g`` [m] between rectangle 1 and rectangle 2, and its gradient w.r.t.
    ``c1`` with both headings held fixed.

    ``c*`` are centres and ``u*`` unit headings (..., 2); ``l*``/``w*`` half sizes, broadcast
    against the leading axes. ``g`` is the largest gap between the two rectangles' projections on
    the four axes (both headings and their normals): positive exactly when they are disjoint (the
    separating-axis theorem for rectangles), never more than their Euclidean distance, negative
    (minus the smallest push-out along an axis) when they overlap. With the headings fixed it is a
    maximum of functions ``|a . (c1 - c2)| - const``, so it is convex in ``c1`` (and in ``c2``,
    and symmetric: rectangle 2 sees the same gap), and its linearisation ``g(c^k) + grad . (c1 -
    c^k)`` is a lower bound: a CFS row on it keeps every iterate feasible. The gradient is the
    unit axis of the largest gap, signed from 2 towards 1 (+ on a tie at 0); the first axis wins
    a tie between axes.
    """
    if c2.ndim == 3 and _grid_points(c2, len(c2), c2.shape[1]):
        S, H = c2.shape[:2]
        sizes = [_grid_size(a, S, H) for a in (l1, w1, l2, w2)]
        if _grid_points(c1, S, H) and _grid_points(u1, S, H) and _grid_points(u2, S, H) \
                and len(u2) == S and all(a is not None for a in sizes):
            gap, grad = np.empty((S, H)), np.empty((S, H, 2))
            compiled.geometry.separation_grid(c1, u1, sizes[0], sizes[1], c2, u2, sizes[2], sizes[3], gap,
                                              grad)
            return gap, grad
    dx, dy = c1[..., 0] - c2[..., 0], c1[..., 1] - c2[..., 1]
    ux1, uy1, ux2, uy2 = u1[..., 0], u1[..., 1], u2[..., 0], u2[..., 1]
    c = np.abs(ux1 * ux2 + uy1 * uy2)  # |u1 . u2| = |b1 . b2|
    s = np.abs(ux1 * uy2 - uy1 * ux2)  # |u1 . b2| = |b1 . u2|
    # projections of c1 - c2 on u1, b1, u2, b2 (b = u turned left), and the gaps along them
    along = (dx * ux1 + dy * uy1, dy * ux1 - dx * uy1, dx * ux2 + dy * uy2, dy * ux2 - dx * uy2)
    gaps = (np.abs(along[0]) - l1 - l2 * c - w2 * s, np.abs(along[1]) - w1 - l2 * s - w2 * c,
            np.abs(along[2]) - l2 - l1 * c - w1 * s, np.abs(along[3]) - w2 - l1 * s - w1 * c)
    axes = ((ux1, uy1), (-uy1, ux1), (ux2, uy2), (-uy2, ux2))
    sign = np.where(along[0] >= 0.0, 1.0, -1.0)
    gap, gx, gy = gaps[0], sign * ux1, sign * uy1
    for k in (1, 2, 3):
        better = gaps[k] > gap
        sign = np.where(along[k] >= 0.0, 1.0, -1.0)
        gap = np.where(better, gaps[k], gap)
        gx = np.where(better, sign * axes[k][0], gx)
        gy = np.where(better, sign * axes[k][1], gy)
    shape = np.broadcast_shapes(np.shape(gap), np.shape(gx), np.shape(gy))
    return np.broadcast_to(gap, shape), np.stack(np.broadcast_arrays(gx, gy), axis=-1)


def unit(theta: Array) -> Array:
    """Unit direction vectors (..., 2) of headings ``theta`` [rad]."""
    theta = np.asarray(theta, dtype=float)
    out = np.empty(theta.shape + (2,))
    out[..., 0], out[..., 1] = np.cos(theta), np.sin(theta)
    return out


def directions_along(plans: Array, fallback: Array, eps: float = 1e-6) -> Array:
    """Unit heading (cos, sin) of each point of each plan, from its velocity along the plan.

    ``plans`` is (M, H, 2); point h takes the direction of the segment h -> h+1 (the last point
    that of the segment before it). A segment shorter than ``eps`` [m] (a stopped vehicle) keeps the
    last known heading; before any moving segment that is ``fallback`` (M, 2), the vehicle's own
    reported heading. The rectangle therefore never silently turns axis-aligned.
    """
    plans = np.asarray(plans, dtype=float)
    fallback = np.asarray(fallback, dtype=float)
    if fallback.shape != (len(plans), 2):
        fallback = np.broadcast_to(fallback, (len(plans), 2))
    out = np.empty(plans.shape)
    compiled.geometry.directions_along(plans, fallback, eps, out)  # compiled
    return out


def rectangles_overlap(
    c1: Array, theta1: Array, c2: Array, theta2: Array, l1: float, w1: float, l2: float, w2: float
) -> Array:
    """Whether oriented rectangles overlap (separating-axis test), broadcast over leading axes.

    Touching rectangles do not overlap. This is the footprint check behind "no collision", and is
    independent of the planner's circle-to-rectangle model.
    """
    d = c2 - c1
    a1 = np.stack([np.cos(theta1), np.sin(theta1)], axis=-1)
    b1 = np.stack([-np.sin(theta1), np.cos(theta1)], axis=-1)
    a2 = np.stack([np.cos(theta2), np.sin(theta2)], axis=-1)
    b2 = np.stack([-np.sin(theta2), np.cos(theta2)], axis=-1)

    def dot(u: Array, v: Array) -> Array:
        return np.abs(np.sum(u * v, axis=-1))

    separated = np.zeros(np.broadcast_shapes(d.shape[:-1], a1.shape[:-1], a2.shape[:-1]), bool)
    for axis in (a1, b1, a2, b2):
        r1 = l1 * dot(axis, a1) + w1 * dot(axis, b1)
        r2 = l2 * dot(axis, a2) + w2 * dot(axis, b2)
        separated |= dot(d, axis) >= r1 + r2
    return ~separated


MAX_TURN = float(np.radians(10.0))  # trail: a plan's stretch behind a point within this turn [rad]


def trail(plans: Array, heading: Array, reach: Array, max_turn: float = MAX_TURN
          ) -> tuple[Array, Array, Array]:
    """Rectangles stretched back over the last ``reach`` metres of each plan's own polyline.

    ``plans`` (..., H, 2) are the plan points, ``heading`` their unit headings (..., H, 2) and
    ``reach`` (..., H) the stretch [m]. The stretch runs along the chord from the plan point to
    the point ``reach`` of arc length behind it on the plan (before its first point, straight
    back along its first heading), not straight back along the point's heading: on a curve the
    latter swings the tail sideways across the neighbouring lane (a SUMO car turning into a
    roundabout reached 3 m into the exiting lane beside it). The stretch ends where the plan
    behind turns more than ``max_turn`` [rad] from the point's heading: a long chord across a
    curve still tilts into the next lane (0.07 m inside the margin there, and a separating-axis
    row along a long rectangle pushes the plan metres along it). Returns the offset from each plan
    point to its rectangle's centre (..., H, 2), the rectangle's unit heading (..., H, 2) and its
    added half-length (..., H); on a straight plan: ``reach / 2 * heading``, ``heading``,
    ``reach / 2``."""
    lead, H = plans.shape[:-2], plans.shape[-2]
    pts = plans.reshape(-1, H, 2)
    n = len(pts)
    hd = heading.reshape(pts.shape)
    r = np.ascontiguousarray(np.broadcast_to(reach, plans.shape[:-1]).reshape(n, H), dtype=float)
    offset, direction, half = np.empty((n, H, 2)), np.empty((n, H, 2)), np.empty((n, H))
    compiled.geometry.trail_rows(np.ascontiguousarray(pts, dtype=float),
                                 np.ascontiguousarray(hd, dtype=float), r, float(np.cos(max_turn)),
                                 offset, direction, half)  # compiled, same numbers
    return offset.reshape(lead + (H, 2)), direction.reshape(lead + (H, 2)), half.reshape(lead + (H,))
