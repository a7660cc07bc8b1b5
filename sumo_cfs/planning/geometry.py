"""Signed distance from points to oriented rectangles, and its (sub)gradient.

A rectangle is its centre ``c``, heading ``theta`` [rad, counter-clockwise from +x], half-length
``l`` along the heading and half-width ``w`` across it. The distance is negative inside. All
functions broadcast over leading axes, so one call covers a horizon x neighbours grid.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def signed_distance(
    points: Array, centres: Array, theta: Array, l: float, w: float
) -> tuple[Array, Array]:
    """Signed distance ``sd`` [m] and its gradient w.r.t. the point (unit vectors).

    ``points`` and ``centres`` are (..., 2), ``theta`` is (...). Outside the rectangle the gradient
    points from the nearest boundary point to the point; inside (and on the boundary) it is the
    outward normal of the nearest side, a subgradient where sides tie. At the exact centre the
    +heading side is chosen, so the gradient is never zero.
    """
    cos, sin = np.cos(theta), np.sin(theta)
    rel = points - centres
    # local frame: u along the heading, v to its left
    u = cos * rel[..., 0] + sin * rel[..., 1]
    v = -sin * rel[..., 0] + cos * rel[..., 1]
    su = np.where(u >= 0.0, 1.0, -1.0)
    sv = np.where(v >= 0.0, 1.0, -1.0)
    du = np.abs(u) - l
    dv = np.abs(v) - w
    ou, ov = np.maximum(du, 0.0), np.maximum(dv, 0.0)
    outside = np.hypot(ou, ov)
    is_out = outside > 0.0
    inside = np.minimum(np.maximum(du, dv), 0.0)
    sd = outside + inside
    safe = np.where(is_out, outside, 1.0)
    along_u = du >= dv  # nearest side when inside or on the boundary
    gu = np.where(is_out, su * ou / safe, np.where(along_u, su, 0.0))
    gv = np.where(is_out, sv * ov / safe, np.where(along_u, 0.0, sv))
    grad = np.stack([cos * gu - sin * gv, sin * gu + cos * gv], axis=-1)
    return sd, grad


def headings_along(plans: Array, fallback: Array, eps: float = 1e-6) -> Array:
    """Heading [rad] of each point of each plan, from its velocity along the plan.

    ``plans`` is (M, H, 2); point h takes the direction of the segment h -> h+1 (the last point
    that of the segment before it). A segment shorter than ``eps`` [m] (a stopped vehicle) keeps the
    last known heading; before any moving segment that is ``fallback`` (M,), the vehicle's own
    reported heading. The rectangle therefore never silently turns axis-aligned.
    """
    seg = np.diff(plans, axis=1)  # (M, H-1, 2)
    seg = np.concatenate([seg, seg[:, -1:]], axis=1)
    moving = np.hypot(seg[..., 0], seg[..., 1]) > eps
    ang = np.arctan2(seg[..., 1], seg[..., 0])
    M, H = moving.shape
    idx = np.where(moving, np.arange(H)[None, :], -1)
    last = np.maximum.accumulate(idx, axis=1)
    known = last >= 0
    ang_ff = np.take_along_axis(ang, np.maximum(last, 0), axis=1)
    return np.where(known, ang_ff, np.broadcast_to(np.asarray(fallback)[:, None], (M, H)))
