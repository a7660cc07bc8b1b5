"""Compiled (numba) kernels for one replanning's work before its first linearisation: the
neighbours' plans resampled at ``t`` with their headings, the slots' arrays, the time gap's
footprints and the straight reference (issue 11: about 30 small numpy calls per replanning).

As in :mod:`~sumo_cfs.planning.kernels`, each kernel makes the numpy code's floating-point
operations in the same order (no ``fastmath``), so the numbers are the same to the bit; the numpy
code stays the reference (``plans.neighbour_arrays``, ``plans.resample``, ``geometry.trail``) and
``tests/planning/test_setup_kernels.py`` compares the two.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernels import Array, directions_along, path_at, project, trail_rows

REPEAT, WHOLE, INTERP = 0, 1, 2  # plans.resample's three formulas


@njit(cache=True)
def _whole(shift: float, H: int) -> bool:
    """``plans.resample``'s test for whole steps, ``0 <= round(shift) < H and shift ==
    round(shift)``."""
    return shift == np.floor(shift) and 0.0 <= shift < H


@njit(cache=True)
def _resample(pts: Array, K: int, shift: float, mode: int, H: int, out: Array) -> None:
    """``pts[:K]`` (K, 2) at ``shift + 0..H-1`` by ``mode`` (:data:`REPEAT`: the one point;
    :data:`WHOLE`: ``kernels.resample_whole``, K = H; :data:`INTERP`: ``kernels.resample_interp``)
    into ``out`` (H, 2)."""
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
def resample_plan(pts: Array, shift: float, H: int, out: Array) -> None:
    """``plans.resample(pts, shift, H)`` of one plan (K, 2) at a scalar ``shift``, into ``out``."""
    K = pts.shape[0]
    mode = REPEAT if K == 1 else (WHOLE if K == H and _whole(shift, H) else INTERP)
    _resample(pts, K, shift, mode, H, out)


@njit(cache=True)
def resample_rows(pts: Array, K: Array, shift: Array, cols: Array, fallback: Array, H: int,
                  eps: float, obs: Array, heading: Array) -> None:
    """``plans.neighbour_arrays``' centres and headings of the plans ``cols`` of a table: row c
    has ``K[c]`` points ``pts[c, :K[c]]`` and the shift ``shift[c]`` [steps], its fallback heading
    ``fallback[c]`` (2,). All of the horizon's length: one formula for all (whole steps when all
    shifts are the same whole number, else interpolation), otherwise plan by plan; then
    ``kernels.directions_along`` with ``eps``. Fills ``obs``/``heading`` (len(cols), H, 2)."""
    M = len(cols)
    full = True
    for m in range(M):
        if K[cols[m]] != H:
            full = False
    together = INTERP
    if full and M > 0:
        s0 = shift[cols[0]]
        together = WHOLE if _whole(s0, H) else INTERP
        for m in range(M):
            if shift[cols[m]] != s0:
                together = INTERP
    fb = np.empty((M, 2))
    for m in range(M):
        c = cols[m]
        k = K[c]
        if k == 1:
            mode = REPEAT
        elif full:
            mode = together
        else:
            mode = WHOLE if k == H and _whole(shift[c], H) else INTERP
        _resample(pts[c], k, shift[c], mode, H, obs[m])
        fb[m, 0], fb[m, 1] = fallback[c, 0], fallback[c, 1]
    directions_along(obs, fb, eps, heading)


@njit(cache=True)
def load_slots(obs_m: Array, heading_m: Array, half_l_m: Array, half_w_m: Array, l: float,
               w: float, obs: Array, heading: Array, half_l: Array, half_w: Array,
               active: Array) -> None:
    """The slots' arrays (capacity, ...) of one replanning: the M neighbours' first, the unused
    slots' placeholders after them (heading (1, 0), the planner's ``l``/``w``, inactive; their
    centres keep what they held)."""
    M, H = obs_m.shape[0], obs.shape[1]
    for m in range(len(active)):
        used = m < M
        active[m] = used
        half_l[m, 0] = half_l_m[m] if used else l
        half_w[m, 0] = half_w_m[m] if used else w
        for h in range(H):
            if used:
                obs[m, h, 0], obs[m, h, 1] = obs_m[m, h, 0], obs_m[m, h, 1]
                heading[m, h, 0], heading[m, h, 1] = heading_m[m, h, 0], heading_m[m, h, 1]
            else:
                heading[m, h, 0], heading[m, h, 1] = 1.0, 0.0


@njit(cache=True)
def time_gap_reach(ahead: Array, T_s: float, time_gap: float, out: Array) -> None:
    """The time gap's reach (M, H) [m] of plans ``ahead`` (M, H, 2): the step to the next point
    (the last one's: to ``2 p[-1] - p[-2]``, as ``np.diff(..., append=)``), its ``np.hypot`` per
    ``T_s``, times ``time_gap``."""
    M, H = ahead.shape[0], ahead.shape[1]
    for m in range(M):
        for h in range(H):
            if h < H - 1:
                sx = ahead[m, h + 1, 0] - ahead[m, h, 0]
                sy = ahead[m, h + 1, 1] - ahead[m, h, 1]
            else:
                sx = (2.0 * ahead[m, H - 1, 0] - ahead[m, H - 2, 0]) - ahead[m, H - 1, 0]
                sy = (2.0 * ahead[m, H - 1, 1] - ahead[m, H - 2, 1]) - ahead[m, H - 1, 1]
            out[m, h] = np.hypot(sx, sy) / T_s * time_gap


@njit(cache=True)
def trail_slots(obs: Array, heading: Array, half_l: Array, M: int, reach: Array, c: float,
                obs_out: Array, heading_out: Array, half_l_out: Array) -> None:
    """The slots with the neighbours' footprints stretched back by ``reach`` (M, H)
    (``geometry.trail``, ``c`` the cosine of its ``max_turn``): centres ``obs - offset``, the
    trail's headings, half-lengths ``half_l + added`` (capacity, H); the unused slots' copied."""
    cap, H = obs.shape[0], obs.shape[1]
    offset, added = np.empty((M, H, 2)), np.empty((M, H))
    trail_rows(obs[:M], heading[:M], reach, c, offset, heading_out[:M], added)
    for m in range(cap):
        for h in range(H):
            if m < M:
                obs_out[m, h, 0] = obs[m, h, 0] - offset[m, h, 0]
                obs_out[m, h, 1] = obs[m, h, 1] - offset[m, h, 1]
                half_l_out[m, h] = half_l[m, 0] + added[m, h]
            else:
                obs_out[m, h, 0], obs_out[m, h, 1] = obs[m, h, 0], obs[m, h, 1]
                heading_out[m, h, 0], heading_out[m, h, 1] = heading[m, h, 0], heading[m, h, 1]
                half_l_out[m, h] = half_l[m, 0]


@njit(cache=True)
def reference_line(x_c: Array, start: Array, tangent: Array, s: Array, lo: Array, hi: Array,
                   points: Array, clamp: bool, length: float, spacing: float, out: Array) -> None:
    """``Path.reference`` without a speed profile: the first point of ``x_c`` (P, 2) projected on
    the path (``kernels.project``), then the path at ``s0 + spacing * h`` (``kernels.path_at``)
    into ``out`` (H, 2)."""
    H = out.shape[0]
    s0, lateral = np.empty(1), np.empty(1)
    project(x_c[:1], start, tangent, s, lo, hi, s0, lateral)
    at = np.empty(H)
    for h in range(H):
        at[h] = s0[0] + spacing * float(h)
    path_at(at, points, tangent, s, clamp, length, out, np.empty((H, 2)))


@njit(cache=True)
def nearest_rows(dm: Array, seen: Array, K: int, by_id: Array, out: Array, count: Array) -> None:
    """``batch.neighbour_rows``' choice from the distances ``dm`` (n, T) (inf where not
    ``seen``): per row the nearest ``K``, those at the K-th distance in column order, then sorted
    by id (``by_id``: the columns in id order); row i's are ``out[i, :count[i]]``."""
    n, T = dm.shape
    member = np.empty(T, np.bool_)
    for i in range(n):
        if T > K:
            kth = np.sort(dm[i])[K - 1]
            room = K
            for c in range(T):
                if dm[i, c] < kth:
                    room -= 1
            ties = 0
            for c in range(T):
                member[c] = dm[i, c] < kth
                if dm[i, c] == kth and seen[i, c]:
                    ties += 1
                    member[c] = member[c] or ties <= room
        else:
            for c in range(T):
                member[c] = seen[i, c]
        m = 0
        for j in range(T):
            if member[by_id[j]]:
                out[i, m] = by_id[j]
                m += 1
        count[i] = m
