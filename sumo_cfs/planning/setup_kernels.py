"""Compiled (numba) kernels for one replanning's work before its first linearisation: the
neighbours' plans resampled at ``t`` with their headings, the slots' arrays, the time gap's
footprints and the straight reference (about 30 small numpy calls per replanning).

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


@njit(cache=True)
def path_tangents(x: Array, first: Array, start: Array, tangent: Array, lo: Array, hi: Array,
                  s: Array, points: Array, clamp: Array, length: Array, out: Array) -> None:
    """Per point ``x[i]`` (n, 2) the unit tangent of its own path at its projection
    (``Path.project``, then ``Path.at``: ``kernels.project``, ``kernels.path_at``) into ``out[i]``.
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
    """``batch.neighbour_rows``' choice for the controlled rows i < n of the road users'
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
def pairwise_sum(a: Array) -> float:
    """numpy's float sum of ``a`` (1-D, as ``np.add.reduce``: its pairwise summation, blocks of
    up to 128 in eight partial sums, added to the identity 0.0)."""
    return 0.0 + _pairwise(a)


@njit(cache=True)
def _pairwise(a: Array) -> float:
    n = len(a)
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[i]
        return res
    if n <= 128:
        r = a[:8].copy()
        i = 8
        while i < n - n % 8:
            for j in range(8):
                r[j] += a[i + j]
            i += 8
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        while i < n:
            res += a[i]
            i += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return _pairwise(a[:n2]) + _pairwise(a[n2:])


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
