"""Compiled QP rows: the linearised collision rows at an iterate (``Eq_DCFS_constraint``), the
filling of :class:`~sumo_cfs.planning.qp.VehicleQP`'s numbers, the objective, and after the solve
the new iterate and the result's numbers. Few calls with their work folded together: a call's
dispatch costs ~0.2 us per array argument."""

from __future__ import annotations

import numpy as np
from numba import njit

from .geometry import separation_grid, signed_distance_grid
from .numeric import Array, np_min


@njit(cache=True)
def collision_bounds(grad: Array, sd: Array, x_k: Array, origin: Array, threshold: float,
                     standing_tol: float, standing: bool, bound: Array) -> None:
    """The rows' bounds of ``Eq_DCFS_constraint``, ``grad . (x_k - origin) - (sd - threshold)``,
    into ``bound`` (S, H); ``grad`` (S, H, 2), ``x_k`` (H, 2), one ``threshold`` for all rows, under
    ``standing`` lowered per row to ``sd - standing_tol`` as ``np.minimum`` does."""
    S, H = sd.shape
    for h in range(H):
        d0, d1 = x_k[h, 0] - origin[0], x_k[h, 1] - origin[1]
        for s in range(S):
            t = threshold
            if standing:
                b = sd[s, h] - standing_tol
                t = np_min(t, b)
            bound[s, h] = (grad[s, h, 0] * d0 + grad[s, h, 1] * d1) - (sd[s, h] - t)


@njit(cache=True)
def paper_rows(x_k: Array, obs: Array, heading: Array, half_l: Array, half_w: Array,
               origin: Array, threshold: float, standing_tol: float, standing: bool, sd: Array,
               grad: Array, bound: Array) -> None:
    """The paper's rows at the iterate ``x_k`` (1, H, 2) in one call: the signed distances and
    gradients (:func:`~.geometry.signed_distance_grid`) into ``sd``/``grad``,
    then their :func:`collision_bounds` into ``bound``."""
    signed_distance_grid(x_k, obs, heading, half_l, half_w, sd, grad)
    collision_bounds(grad, sd, x_k[0], origin, threshold, standing_tol, standing, bound)


@njit(cache=True)
def rectangle_rows(x_k: Array, own: Array, l: Array, w: Array, obs: Array, heading: Array,
                   half_l: Array, half_w: Array, origin: Array, threshold: float,
                   standing_tol: float, standing: bool, sd: Array, grad: Array,
                   bound: Array) -> None:
    """:func:`paper_rows` for the rectangles' rows: the ego's rectangle (``own`` headings (1, H,
    2), half sizes ``l``/``w`` 2-D) against the others' by
    :func:`~.geometry.separation_grid`."""
    separation_grid(x_k, own, l, w, obs, heading, half_l, half_w, sd, grad)
    collision_bounds(grad, sd, x_k[0], origin, threshold, standing_tol, standing, bound)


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
def fill_qp(c_o: float, x_ref: Array, warm_x: Array, origin: Array, grad: Array, bound: Array,
            active: Array, pos_col: Array, road_normal: Array, road_lo: Array, road_hi: Array,
            pos_road: Array, stop_normal: Array, stop_b: float, pos_stop: Array, q: Array,
            Ax: Array, l: Array, u: Array, warm_z: Array) -> None:
    """One solve's numbers of :class:`~sumo_cfs.planning.qp.VehicleQP` but the acceleration
    rows: ``q = -c_o (x_ref - origin)``, the collision rows
    (:func:`fill_collision_rows`), the road rows (if ``pos_road`` has
    rows), the stop-line rows (if ``pos_stop`` has rows: ``stop_normal``, upper bound
    ``stop_b``) and the warm primal ``[w; w^1]``, ``w = warm_x - origin``. The rows are in the
    QP's order (2 start rows, then per slot H collision rows, H road, H stop-line rows), their
    positions in ``Ax`` given by ``pos_*``."""
    H = x_ref.shape[0]
    cq = -c_o
    for h in range(H):
        for d in range(2):
            q[2 * h + d] = cq * (x_ref[h, d] - origin[d])
            warm_z[2 * h + d] = warm_x[h, d] - origin[d]
    warm_z[2 * H], warm_z[2 * H + 1] = warm_z[0], warm_z[1]
    fill_collision_rows(grad, bound, active, pos_col, 2, Ax, l)
    row_road = 2 + pos_col.shape[0] * H
    if pos_road.shape[0]:
        for h in range(H):
            Ax[pos_road[0, h]], Ax[pos_road[1, h]] = road_normal[h, 0], road_normal[h, 1]
            l[row_road + h], u[row_road + h] = road_lo[h], road_hi[h]
    if pos_stop.shape[0]:
        row_stop = row_road + (H if pos_road.shape[0] else 0)
        for h in range(H):
            Ax[pos_stop[0, h]], Ax[pos_stop[1, h]] = stop_normal[0], stop_normal[1]
            u[row_stop + h] = stop_b


@njit(cache=True)
def fill_accel(tangents: Array, centres: Array, pos: Array, lim: float, start: bool,
               start_offset: float, row0: int, Ax: Array, l: Array, u: Array) -> None:
    """The acceleration rows of :class:`~sumo_cfs.planning.qp.VehicleQP`, centred at plan
    indices ``centres``: coefficients ``t_i, -2 t_i, t_i, 1`` of the tangent ``t_i`` at the
    centre (the start row, centre 0, without the first) at CSC positions ``pos``, bounds
    ``+-lim`` from row ``row0``, the first row's shifted by ``start_offset`` under ``start``."""
    k = 0
    for i in centres:
        tx, ty = tangents[i, 0], tangents[i, 1]
        if i > 0:
            Ax[pos[k]], Ax[pos[k + 1]] = tx, ty
            k += 2
        Ax[pos[k]], Ax[pos[k + 1]] = -2.0 * tx, -2.0 * ty
        Ax[pos[k + 2]], Ax[pos[k + 3]] = tx, ty
        Ax[pos[k + 4]] = 1.0
        k += 5
    for r in range(row0, len(l)):
        l[r], u[r] = -lim, lim
    if start:
        l[row0] += start_offset
        u[row0] += start_offset


@njit(cache=True)
def objective(x: Array, s: Array, x_ref: Array, c_o: float, c_a: float, c_s: float) -> float:
    """``c_o (0.5 x . x - x . x_ref) + 0.5 c_a |A x|^2 + c_s s . s`` as
    :func:`~sumo_cfs.planning.cfs_dmpc.objective` evaluates it (``(0.5 x) . x``, the products by
    BLAS ``ddot`` as numpy's)."""
    H = x.shape[0]
    xf, half, ref = np.empty(2 * H), np.empty(2 * H), np.empty(2 * H)
    for h in range(H):
        for d in range(2):
            xf[2 * h + d] = x[h, d]
            half[2 * h + d] = 0.5 * x[h, d]
            ref[2 * h + d] = x_ref[h, d]
    n = max(H - 2, 0)
    acc, acc_w = np.empty(2 * n), np.empty(2 * n)
    w = 0.5 * c_a
    for h in range(n):
        for d in range(2):
            a = (x[h + 2, d] - 2 * x[h + 1, d]) + x[h, d]
            acc[2 * h + d] = a
            acc_w[2 * h + d] = w * a
    sv, sw = np.empty(2), np.empty(2)
    for d in range(2):
        sv[d] = s[d]
        sw[d] = c_s * s[d]
    return c_o * (np.dot(half, xf) - np.dot(xf, ref)) + np.dot(acc_w, acc) + np.dot(sw, sv)


@njit(cache=True)
def take_iterate(x: Array, origin: Array, x_k: Array, x_new: Array) -> float:
    """The QP's plan ``x`` (H, 2, local frame) in world coordinates, ``x + origin``, into
    ``x_new``, and how far it moved from the iterate ``x_k``: ``max |x_new - x_k|``
    (:func:`max_abs_diff`)."""
    H = x.shape[0]
    for h in range(H):
        for d in range(2):
            x_new[h, d] = x[h, d] + origin[d]
    return max_abs_diff(x_new, x_k, H)


@njit(cache=True)
def plan_numbers(x: Array, s: Array, x_ref: Array, c_o: float, c_a: float, c_s: float,
                 grad: Array, bound: Array, origin: Array, half: int, M: int, tol: float,
                 x_prev: Array, low: Array) -> tuple[float, int, float]:
    """A solved replanning's numbers of its new plan ``x`` (H, 2) with start slack ``s``: the
    :func:`objective`, the first ``M`` slots' linearised clearances into ``low`` and how many
    rows are active (:func:`linearised_clearance`; none without
    neighbours), and the plan's change against ``x_prev`` over its first H - 1 points. One call
    instead of three."""
    n_active = linearised_clearance(grad, bound, x, origin, half, M, tol, low) if M else 0
    return (objective(x, s, x_ref, c_o, c_a, c_s), n_active,
            max_abs_diff(x, x_prev, x.shape[0] - 1))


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
