"""Compiled :mod:`~sumo_cfs.planning.plans`: the one resampling of broadcast plans.

A plan of K points resampled at the fractional indices ``shift + 0..H-1`` by one of three
formulas: one point is repeated; a plan of the horizon's length at a whole shift ``k`` is its
points from ``k`` on, then ``p[-1] + j (p[-1] - p[-2])``; otherwise linear interpolation,
``p[lo] + (i - lo) (p[lo + 1] - p[lo])`` with ``lo = clip(floor(i), 0, K - 2)``, which extrapolates
with the end segments' velocities. The two differ in their last bits past the plan's end, so which
one a plan takes is part of the result: a set of plans resampled together takes one formula for
all when all have the horizon's length (whole steps when all shifts are the same whole number,
else interpolation), and each its own otherwise.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .geometry import directions_along
from .numeric import Array

REPEAT, WHOLE, INTERP = 0, 1, 2  # the three formulas


@njit(cache=True)
def _whole(shift: float, H: int) -> bool:
    """Whether ``shift`` is a whole number of steps ``0 <= shift < H``."""
    return shift == np.floor(shift) and 0.0 <= shift < H


@njit(cache=True)
def _own_mode(K: int, shift: float, H: int) -> int:
    """The formula of a plan of ``K`` points resampled on its own."""
    if K == 1:
        return REPEAT
    return WHOLE if K == H and _whole(shift, H) else INTERP


@njit(cache=True)
def _resample(pts: Array, K: int, shift: float, mode: int, H: int, out: Array) -> None:
    """``pts[:K]`` (K, 2) at ``shift + 0..H-1`` by the formula ``mode`` into ``out`` (H, 2)."""
    if mode == REPEAT:
        for h in range(H):
            out[h, 0], out[h, 1] = pts[0, 0], pts[0, 1]
    elif mode == WHOLE:
        k = int(shift)
        for h in range(H - k):
            out[h, 0], out[h, 1] = pts[h + k, 0], pts[h + k, 1]
        for d in range(2):
            last = pts[H - 1, d]
            step = last - pts[H - 2, d]
            for j in range(1, k + 1):
                out[H - k + j - 1, d] = last + step * float(j)
    else:
        for h in range(H):
            idx = shift + float(h)
            lo = int(min(max(np.floor(idx), 0.0), float(K - 2)))
            frac = idx - float(lo)
            for d in range(2):
                p0 = pts[lo, d]
                out[h, d] = p0 + frac * (pts[lo + 1, d] - p0)


@njit(cache=True)
def resample(points: Array, K: Array, shift: Array, rows: Array, H: int, out: Array) -> None:
    """The plans ``rows`` of a table resampled as one set into ``out`` (len(rows), H, 2): row c
    has ``K[c]`` points ``points[c, :K[c]]`` and the shift ``shift[c]`` [steps]."""
    M = len(rows)
    full = M > 0
    for m in range(M):
        if K[rows[m]] != H:
            full = False
    mode = INTERP
    if full:
        s0 = shift[rows[0]]
        mode = WHOLE if _whole(s0, H) else INTERP
        for m in range(M):
            if shift[rows[m]] != s0:
                mode = INTERP
    for m in range(M):
        c = rows[m]
        k = K[c]
        own = mode if full and k > 1 else _own_mode(k, shift[c], H)
        _resample(points[c], k, shift[c], own, H, out[m])


@njit(cache=True)
def resample_one(pts: Array, shift: float, H: int, out: Array) -> None:
    """One plan ``pts`` (K, 2) at a scalar ``shift`` into ``out`` (H, 2): :func:`resample` of a
    table of one plan, without the table's arrays."""
    K = pts.shape[0]
    _resample(pts, K, shift, _own_mode(K, shift, H), H, out)


@njit(cache=True)
def resample_headed(points: Array, K: Array, shift: Array, rows: Array, fallback: Array, H: int,
                    eps: float, out: Array, heading: Array) -> None:
    """:func:`resample` of the ``rows``, then their unit headings along them
    (:func:`~.geometry.directions_along` with ``eps``, ``fallback`` (rows of the table, 2) before
    a moving segment) into ``heading``: a neighbour set's arrays in one call."""
    resample(points, K, shift, rows, H, out)
    fb = np.empty((len(rows), 2))
    for m in range(len(rows)):
        fb[m, 0], fb[m, 1] = fallback[rows[m], 0], fallback[rows[m], 1]
    directions_along(out, fb, eps, heading)
