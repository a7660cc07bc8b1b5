"""Compiled (numba) kernels behind the planner's small per-replanning array work.

Each kernel computes exactly what the numpy expression it replaces computes, operation for
operation (no ``fastmath``, so no reassociation and no fused multiply-adds): the results are bit
for bit those of the numpy code, which is kept where a kernel does not apply (other shapes) and
which the tests compare against. Why: one replanning of the canonical platoon made about 150 numpy
calls on arrays of 20 to 200 elements, 1-2 us each, three times the QP solve itself.
Compiled once per argument type and cached on disk (``cache=True``).

Broadcasting: a 2-D argument ``(A, B)`` of a kernel over a ``(S, H)`` grid may have ``A`` in
``{1, S}`` and ``B`` in ``{1, H}``; a ``(P, H, 2)`` point array may have ``P`` in ``{1, S}``.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


@njit(cache=True)
def np_min(a: float, b: float) -> float:
    """``np.minimum`` of two floats (the first on ties and NaN)."""
    return a if a <= b or a != a else b


@njit(cache=True)
def np_max(a: float, b: float) -> float:
    """``np.maximum`` of two floats (the first on ties and NaN)."""
    return a if a >= b or a != a else b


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
def resample_interp(points: Array, shift: Array, H: int, out: Array) -> None:
    """:func:`~sumo_cfs.planning.plans.resample_interp` over flattened leading axes: ``points``
    (B, K, 2), ``shift`` (B,), into ``out`` (B, H, 2)."""
    B, K = points.shape[0], points.shape[1]
    for b in range(B):
        for h in range(H):
            idx = shift[b] + float(h)
            lo = int(min(max(np.floor(idx), 0.0), float(K - 2)))
            frac = idx - float(lo)
            for d in range(2):
                p0 = points[b, lo, d]
                out[b, h, d] = p0 + frac * (points[b, lo + 1, d] - p0)


@njit(cache=True)
def csc_times_dense(indptr: Array, indices: Array, data: Array, B: Array, lead: Array,
                    out: Array) -> None:
    """``out = A @ B`` for ``A`` in CSC form and dense ``B``, accumulated in scipy's order
    (column by column of ``A``, from zero), so bit for bit scipy's product. ``lead[j]``: the
    number of leading zeros of row ``j`` of ``B``, skipped (adding ``a * 0`` to a sum started at
    +0 leaves it unchanged, so the result is the same)."""
    out[:] = 0.0
    n = B.shape[1]
    for j in range(len(indptr) - 1):
        for ii in range(indptr[j], indptr[j + 1]):
            i, a = indices[ii], data[ii]
            for k in range(lead[j], n):
                out[i, k] += a * B[j, k]


@njit(cache=True)
def linearised_clearance(grad: Array, bound: Array, plan: Array, origin: Array, half: int,
                         M: int, tol: float, out: Array) -> int:
    """Each of the first ``M`` slots' smallest row value ``grad . (plan - origin) - bound`` over
    the horizon into ``out`` (M,), the slot's rows and (``half`` > 0, the reverse rows of
    ``mutual_margin``) those ``half`` slots further on taken together; returns how many of these
    (slot, step) values (the smaller of a pair) are below ``tol``."""
    H = bound.shape[1]
    n = 0
    for s in range(M):
        low = np.inf
        for h in range(H):
            d0, d1 = plan[h, 0] - origin[0], plan[h, 1] - origin[1]
            phi = (grad[s, h, 0] * d0 + grad[s, h, 1] * d1) - bound[s, h]
            if half > 0:
                r = s + half
                phi_r = (grad[r, h, 0] * d0 + grad[r, h, 1] * d1) - bound[r, h]
                phi = phi if phi <= phi_r else phi_r
            if phi < tol:
                n += 1
            low = phi if phi < low else low
        out[s] = low
    return n


@njit(cache=True)
def max_abs_diff(a: Array, b: Array, rows: int) -> float:
    """``max |a - b|`` over the first ``rows`` rows of two (n, 2) arrays."""
    m = 0.0
    for i in range(rows):
        for d in range(a.shape[1]):
            x = abs(a[i, d] - b[i, d])
            m = x if x > m else m
    return m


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
def resample_whole(points: Array, k: int, out: Array) -> None:
    """:func:`~sumo_cfs.planning.plans.resample` at a whole shift ``0 <= k < H`` of ``points``
    (B, H, 2) into ``out`` (B, H, 2): ``p[k:]``, then ``p[-1] + j (p[-1] - p[-2])``, j = 1..k."""
    B, H = points.shape[0], points.shape[1]
    for b in range(B):
        for h in range(H - k):
            out[b, h, 0], out[b, h, 1] = points[b, h + k, 0], points[b, h + k, 1]
        for d in range(2):
            last = points[b, H - 1, d]
            step = last - points[b, H - 2, d]
            for j in range(1, k + 1):
                out[b, H - k + j - 1, d] = last + step * float(j)


@njit(cache=True)
def fill_collision_rows(grad: Array, bound: Array, active: Array, pos: Array, row0: int,
                        Ax: Array, l: Array) -> None:
    """The QP's collision rows (:meth:`~sumo_cfs.planning.qp.VehicleQP.solve`): coefficients
    ``grad`` (S, H, 2) at CSC positions ``pos`` (S, 2, H) of ``Ax``, lower bounds ``bound``
    (S, H) from row ``row0`` of ``l``; slots not ``active`` get the placeholder (1, 0), -inf."""
    S, H = bound.shape
    for s in range(S):
        for h in range(H):
            r = row0 + s * H + h
            if active[s]:
                Ax[pos[s, 0, h]], Ax[pos[s, 1, h]] = grad[s, h, 0], grad[s, h, 1]
                l[r] = bound[s, h]
            else:
                Ax[pos[s, 0, h]], Ax[pos[s, 1, h]] = 1.0, 0.0
                l[r] = -np.inf


@njit(cache=True)
def daqp_sense(l: Array, u: Array, warm_y: Array, warm: bool, equality: int, active: int,
               lower: int, sense: Array) -> None:
    """DAQP's constraint flags: ``equality`` where ``l == u``; with a ``warm`` start, ``active``
    where the warm dual is positive and ``u`` finite, ``active | lower`` where it is negative and
    ``l`` finite; 0 elsewhere."""
    for i in range(len(l)):
        if l[i] == u[i]:
            sense[i] = equality
        elif warm and warm_y[i] > 0 and np.isfinite(u[i]):
            sense[i] = active
        elif warm and warm_y[i] < 0 and np.isfinite(l[i]):
            sense[i] = active | lower
        else:
            sense[i] = 0


@njit(cache=True)
def _interp_at(x: float, xp: Array, fp: Array, k: int) -> tuple[float, float]:
    """``np.interp(x, xp[k], fp[k, :, d])`` for d = 0, 1 (the knot found once), with
    np.interp's arithmetic, as :func:`~sumo_cfs.planning.geometry._interp_rows` writes it out."""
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
    return (_lerp(x, x0, x1, fp[k, lo, 0], fp[k, lo + 1, 0]),
            _lerp(x, x0, x1, fp[k, lo, 1], fp[k, lo + 1, 1]))


@njit(cache=True)
def _lerp(x: float, x0: float, x1: float, y0: float, y1: float) -> float:
    """np.interp's value between knots (x0, y0) and (x1, y1), its NaN retry included."""
    slope = (y1 - y0) / (x1 - x0)
    val = slope * (x - x0) + y0
    if np.isnan(val):
        val = slope * (x - x1) + y1
        if np.isnan(val) and y0 == y1:
            val = y0
    return val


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
