"""Compiled :mod:`~sumo_cfs.planning.geometry`: signed distances and separating-axis gaps on the
planner's ``(S, H)`` grids, headings along plans and the trails of footprints along them.

Broadcasting: a 2-D argument ``(A, B)`` of a kernel over a ``(S, H)`` grid may have ``A`` in
``{1, S}`` and ``B`` in ``{1, H}``; a ``(P, H, 2)`` point array may have ``P`` in ``{1, S}``."""

from __future__ import annotations

import numpy as np
from numba import njit

from .numeric import Array, lerp


@njit(cache=True)
def _at(a: Array, s: int, h: int) -> float:
    """``a[s, h]`` with numpy broadcasting of length-1 axes."""
    return a[s if a.shape[0] > 1 else 0, h if a.shape[1] > 1 else 0]


@njit(cache=True)
def signed_distance_grid(points: Array, centres: Array, heading: Array, l: Array, w: Array,
                         sd: Array, grad: Array) -> None:
    """:func:`~sumo_cfs.planning.geometry.signed_distance` on an ``(S, H)`` grid: ``points``
    (P, H, 2), ``centres`` and ``heading`` (S, H, 2), ``l``/``w`` 2-D; fills ``sd`` (S, H) and
    ``grad`` (S, H, 2)."""
    S, H = centres.shape[0], centres.shape[1]
    for s in range(S):
        p = s if points.shape[0] > 1 else 0
        for h in range(H):
            cos, sin = heading[s, h, 0], heading[s, h, 1]
            rx = points[p, h, 0] - centres[s, h, 0]
            ry = points[p, h, 1] - centres[s, h, 1]
            u = cos * rx + sin * ry
            v = cos * ry - sin * rx
            du = abs(u) - _at(l, s, h)
            dv = abs(v) - _at(w, s, h)
            ou = du if du > 0.0 else 0.0
            ov = dv if dv > 0.0 else 0.0
            outside = np.sqrt(ou * ou + ov * ov)
            inner = du if du > dv else dv
            sd[s, h] = outside + (inner if inner < 0.0 else 0.0)
            su = 1.0 if u >= 0.0 else -1.0
            sv = 1.0 if v >= 0.0 else -1.0
            if outside > 0.0:
                inv = 1.0 / outside
                gu, gv = su * (ou * inv), sv * (ov * inv)
            elif du >= dv:
                gu, gv = su * 1.0, sv * 0.0
            else:
                gu, gv = su * 0.0, sv * 1.0
            grad[s, h, 0] = cos * gu - sin * gv
            grad[s, h, 1] = sin * gu + cos * gv


@njit(cache=True)
def separation_grid(c1: Array, u1: Array, l1: Array, w1: Array, c2: Array, u2: Array, l2: Array,
                    w2: Array, gap: Array, grad: Array) -> None:
    """:func:`~sumo_cfs.planning.geometry.separation` on an ``(S, H)`` grid: ``c1``/``u1``
    (P, H, 2), ``c2``/``u2`` (S, H, 2), half sizes 2-D; fills ``gap`` (S, H), ``grad`` (S, H, 2)."""
    S, H = c2.shape[0], c2.shape[1]
    for s in range(S):
        p = s if c1.shape[0] > 1 else 0
        q = s if u1.shape[0] > 1 else 0
        for h in range(H):
            dx, dy = c1[p, h, 0] - c2[s, h, 0], c1[p, h, 1] - c2[s, h, 1]
            ux1, uy1, ux2, uy2 = u1[q, h, 0], u1[q, h, 1], u2[s, h, 0], u2[s, h, 1]
            L1, W1, L2, W2 = _at(l1, s, h), _at(w1, s, h), _at(l2, s, h), _at(w2, s, h)
            c = abs(ux1 * ux2 + uy1 * uy2)
            sn = abs(ux1 * uy2 - uy1 * ux2)
            a0, a1 = dx * ux1 + dy * uy1, dy * ux1 - dx * uy1
            a2, a3 = dx * ux2 + dy * uy2, dy * ux2 - dx * uy2
            g = abs(a0) - L1 - L2 * c - W2 * sn
            sign = 1.0 if a0 >= 0.0 else -1.0
            gx, gy = sign * ux1, sign * uy1
            gk = abs(a1) - W1 - L2 * sn - W2 * c
            if gk > g:
                sign = 1.0 if a1 >= 0.0 else -1.0
                g, gx, gy = gk, sign * -uy1, sign * ux1
            gk = abs(a2) - L2 - L1 * c - W1 * sn
            if gk > g:
                sign = 1.0 if a2 >= 0.0 else -1.0
                g, gx, gy = gk, sign * ux2, sign * uy2
            gk = abs(a3) - W2 - L1 * sn - W1 * c
            if gk > g:
                sign = 1.0 if a3 >= 0.0 else -1.0
                g, gx, gy = gk, sign * -uy2, sign * ux2
            gap[s, h] = g
            grad[s, h, 0] = gx
            grad[s, h, 1] = gy


@njit(cache=True)
def directions_along(plans: Array, fallback: Array, eps: float, out: Array) -> None:
    """:func:`~sumo_cfs.planning.geometry.directions_along`: ``plans`` (M, H, 2), ``fallback``
    (M, 2), into ``out`` (M, H, 2)."""
    M, H = plans.shape[0], plans.shape[1]
    for m in range(M):
        fx, fy = fallback[m, 0], fallback[m, 1]
        for h in range(H):
            k = h if h < H - 1 else H - 2
            sx = plans[m, k + 1, 0] - plans[m, k, 0]
            sy = plans[m, k + 1, 1] - plans[m, k, 1]
            norm = np.sqrt(sx * sx + sy * sy)
            if norm > eps:
                fx, fy = sx / norm, sy / norm
            out[m, h, 0], out[m, h, 1] = fx, fy


@njit(cache=True)
def trail_rows(pts: Array, hd: Array, r: Array, c: float, offset: Array, direction: Array,
               half: Array) -> None:
    """:func:`~sumo_cfs.planning.geometry.trail` on ``(n, H)`` plans: ``pts`` and ``hd`` (n, H,
    2), ``r`` (n, H), ``c`` the cosine of its ``max_turn``; fills ``offset`` and ``direction``
    (n, H, 2) and ``half`` (n, H)."""
    n, H = r.shape
    sk = np.empty((n, H + 1))
    fp = np.empty((n, H + 1, 2))
    dx, dy, ok = np.empty(H - 1), np.empty(H - 1), np.empty(H - 1, np.bool_)
    for k in range(n):
        f0, f1 = hd[k, 0, 0], hd[k, 0, 1]
        far = r[k, 0]
        for h in range(1, H):
            far = max(far, r[k, h])
        far += 1.0
        sk[k, 0], sk[k, 1] = -far, 0.0
        acc = 0.0
        for i in range(H - 1):
            sx, sy = pts[k, i + 1, 0] - pts[k, i, 0], pts[k, i + 1, 1] - pts[k, i, 1]
            seg = np.hypot(sx, sy)
            acc += seg
            sk[k, i + 2] = acc
            ok[i] = seg > 1e-9
            dx[i], dy[i] = (sx / seg, sy / seg) if ok[i] else (0.0, 0.0)
        fp[k, 0, 0], fp[k, 0, 1] = pts[k, 0, 0] - far * f0, pts[k, 0, 1] - far * f1
        fp[k, 1:] = pts[k]
        for h in range(H):
            last = -1
            for i in range(h):
                if ok[i] and hd[k, h, 0] * dx[i] + hd[k, h, 1] * dy[i] < c:
                    last = i
            s = sk[k, h + 1]
            if last >= 0:
                straight = s - sk[k, last + 2]
            elif hd[k, h, 0] * f0 + hd[k, h, 1] * f1 >= c:
                straight = np.inf
            else:
                straight = s
            b = s - min(r[k, h], straight)
            bx, by = _interp_at(b, sk, fp, k)
            cx, cy = pts[k, h, 0] - bx, pts[k, h, 1] - by
            length = np.hypot(cx, cy)
            offset[k, h, 0], offset[k, h, 1] = cx / 2, cy / 2
            if length > 1e-9:
                direction[k, h, 0], direction[k, h, 1] = cx / length, cy / length
            else:
                direction[k, h, 0], direction[k, h, 1] = hd[k, h, 0], hd[k, h, 1]
            half[k, h] = length / 2


@njit(cache=True)
def _interp_at(x: float, xp: Array, fp: Array, k: int) -> tuple[float, float]:
    """``np.interp(x, xp[k], fp[k, :, d])`` for d = 0, 1 (the knot found once), with
    np.interp's arithmetic."""
    K = xp.shape[1]
    if np.isnan(x):
        return x, x
    j = -1
    for i in range(K):
        if xp[k, i] <= x:
            j += 1
    at = min(max(j, 0), K - 1)
    lo = min(at, K - 2)
    x0, x1 = xp[k, lo], xp[k, lo + 1]
    if not (j >= 0 and j < K - 1 and x0 != x):
        return fp[k, at, 0], fp[k, at, 1]
    return (lerp(x, x0, x1, fp[k, lo, 0], fp[k, lo + 1, 0]),
            lerp(x, x0, x1, fp[k, lo, 1], fp[k, lo + 1, 1]))
