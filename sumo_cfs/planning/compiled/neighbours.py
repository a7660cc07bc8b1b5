"""Compiled neighbours: the round's choice of each vehicle's neighbours
(:func:`~sumo_cfs.planning.layered.neighbour_rows`) and their footprints in the planner's slots
(:meth:`~sumo_cfs.planning.cfs_dmpc.VehiclePlanner.setup`: the slots' arrays, the time gap's reach
and trail)."""

from __future__ import annotations

import numpy as np
from numba import njit

from .geometry import trail_rows
from .numeric import Array


@njit(cache=True)
def nearest_rows(dm: Array, seen: Array, K: int, by_id: Array, out: Array, count: Array) -> None:
    """``layered.neighbour_rows``' choice from the distances ``dm`` (n, T) (inf where not
    ``seen``): per row the nearest ``K``, those at the K-th distance in column order, then sorted
    by id (``by_id``: the columns in id order); row i's are ``out[i, :count[i]]``
    (:func:`_choose` on each row's seen columns)."""
    n, T = dm.shape
    rank = np.empty(T, np.int64)
    rank[by_id] = np.arange(T)
    col, dist, near = np.empty(T, np.int64), np.empty(T), np.empty(T)
    member = np.empty(min(K, T), np.int64)
    for i in range(n):
        m = 0
        for c in range(T):
            if seen[i, c]:
                col[m], dist[m] = c, dm[i, c]
                m += 1
        m = _choose(col, dist, m, T, K, rank, near, member)
        out[i, :m] = member[:m]
        count[i] = m


@njit(cache=True)
def _choose(col: Array, dist: Array, seen: int, T: int, K: int, rank: Array, near: Array,
            member: Array) -> int:
    """Of the ``seen`` road users ``col[:seen]`` (in column order) at distances ``dist[:seen]``,
    the nearest ``K`` when there are more than ``K`` road users ``T`` (those at the K-th distance
    in column order), into ``member`` sorted by ``rank`` (each column's place in id order); their
    number."""
    m = 0
    if T > K:
        kth = np.inf
        if seen >= K:
            near[:seen] = dist[:seen]
            near[:seen].sort()
            kth = near[K - 1]
        room = K
        for q in range(seen):
            if dist[q] < kth:
                room -= 1
        ties = 0
        for q in range(seen):
            if dist[q] < kth:
                member[m] = col[q]
                m += 1
            elif dist[q] == kth:
                ties += 1
                if ties <= room:
                    member[m] = col[q]
                    m += 1
    else:
        for q in range(seen):
            member[m] = col[q]
            m += 1
    for a in range(1, m):  # insertion sort by id
        c, b = member[a], a - 1
        while b >= 0 and rank[member[b]] > rank[c]:
            member[b + 1] = member[b]
            b -= 1
        member[b + 1] = c
    return m


BEHIND_MARGIN = 1e-9  # relative: an ``along`` this close to ``-l`` is recomputed as numpy does


@njit(cache=True)
def _grid(position: Array, cell: float) -> tuple[bool, Array, Array, int, Array, Array]:
    """The road users' centres ``position`` (T, 2) in square cells of side ``cell``: each one's
    cell (x, y + 1), the number of cell keys per x column, the columns in key order and their
    keys. False when the positions do not fit a grid (not finite, or spread over more than 1e9
    cells)."""
    T = position.shape[0]
    cx, cy = np.empty(T, np.int64), np.empty(T, np.int64)
    none = np.empty(0, np.int64)
    x0, y0, x1, y1 = np.inf, np.inf, -np.inf, -np.inf
    for c in range(T):
        x, y = position[c, 0], position[c, 1]
        if not (np.isfinite(x) and np.isfinite(y)):
            return False, cx, cy, 0, none, none
        x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x), max(y1, y)
    if not (cell > 0.0 and (x1 - x0) / cell < 1e9 and (y1 - y0) / cell < 1e9):
        return False, cx, cy, 0, none, none
    for c in range(T):
        cx[c] = int(np.floor((position[c, 0] - x0) / cell))
        cy[c] = int(np.floor((position[c, 1] - y0) / cell)) + 1
    ny = cy.max() + 2
    key = cx * ny + cy
    order = np.argsort(key)
    return True, cx, cy, ny, order, key[order]


@njit(cache=True)
def neighbour_choice(position: Array, n: int, radius: float, K: int, rank: Array, behind: bool,
                     tangent: Array, half_l: Array, use_grid: bool, out: Array, count: Array,
                     unsure: Array) -> None:
    """``layered.neighbour_rows``' choice for the controlled rows i < n of the road users'
    centres ``position`` (T, 2): the columns c != i with ``d = np.hypot(*(position[c] -
    position[i]))`` within ``radius``, with ``behind`` also ``(position[c] - position[i]) @
    tangent[i] >= -half_l[i]``; of those the nearest ``K`` (when T > K), ties at the K-th distance
    in column order; sorted by ``rank`` (each column's place in id order). Row i's are ``out[i,
    :count[i]]``.

    With ``use_grid`` (and centres that fit a grid) only the columns in the 3 x 3 cells of side
    ``radius`` (inflated by 1e-6) around row i are tested, a superset of those within it. The
    ``along`` test is ``a0 t0 + a1 t1``, which may differ from numpy's matmul in the last bits: a
    row with one within :data:`BEHIND_MARGIN` of ``-half_l[i]`` (relative to ``|a0| + |a1| +
    half_l``) is marked ``unsure``, to be chosen the numpy way."""
    T = position.shape[0]
    grid, cx, cy, ny, order, skey = _grid(position, radius * (1.0 + 1e-6)) if use_grid else \
        (False, np.empty(0, np.int64), np.empty(0, np.int64), 0, np.empty(0, np.int64),
         np.empty(0, np.int64))
    cand, col, dist, near = np.arange(T), np.empty(T, np.int64), np.empty(T), np.empty(T)
    member = np.empty(min(K, T), np.int64)
    for i in range(n):
        xi, yi, lim = position[i, 0], position[i, 1], -half_l[i]
        unsure[i] = False
        m = T
        if grid:  # the 3 x 3 cells around row i's, sorted by column
            m = 0
            for dx in range(-1, 2):
                a = np.searchsorted(skey, (cx[i] + dx) * ny + cy[i] - 1, side="left")
                b = np.searchsorted(skey, (cx[i] + dx) * ny + cy[i] + 1, side="right")
                for q in range(a, b):
                    cand[m] = order[q]
                    m += 1
            cand[:m].sort()
        seen = 0
        for q in range(m):
            c = cand[q]
            if c == i:
                continue
            rx, ry = position[c, 0] - xi, position[c, 1] - yi
            d = np.hypot(rx, ry)
            if not d <= radius:
                continue
            if behind:
                a = rx * tangent[i, 0] + ry * tangent[i, 1]
                if not abs(a - lim) > BEHIND_MARGIN * (abs(rx) + abs(ry) + abs(lim)):
                    unsure[i] = True
                if not a >= lim:
                    continue
            col[seen], dist[seen] = c, d
            seen += 1
        m = _choose(col, dist, seen, T, K, rank, near, member)
        out[i, :m] = member[:m]
        count[i] = m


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
