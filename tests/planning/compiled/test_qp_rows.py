"""The compiled QP rows (planning/compiled/qp_rows.py) against the numpy code they replace, bit for
bit: the references below are the planner's code before the kernels."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from sumo_cfs.planning import compiled
from sumo_cfs.planning.cfs_dmpc import STAND_TOL, VehiclePlanner, objective
from sumo_cfs.planning.geometry import separation, signed_distance, unit
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Plan
from sumo_cfs.planning.qp import AccelRows, VehicleQP
from sumo_cfs.planning.reference import Path, Route


def _objective_numpy(x, s, x_ref, p):
    xf = x.ravel()
    acc = (x[2:] - 2 * x[1:-1] + x[:-2]).ravel()
    return float(p.c_o * (0.5 * xf @ xf - xf @ x_ref.ravel()) + 0.5 * p.c_a * acc @ acc
                 + p.c_s * s @ s)


def _bounds_numpy(grad, sd, x_k, origin, thr, standing):
    threshold = np.full(sd.shape, thr)
    if standing:
        np.minimum(threshold, sd - STAND_TOL, out=threshold)
    return np.einsum("mhd,hd->mh", grad, x_k - origin) - (sd - threshold)


def _fill_numpy(qp, x_ref, grad, bound, active, road_normal, road_lo, road_hi, warm_x, stop,
                accel):
    """VehicleQP.solve's filling of q, Ax, l, u and the warm primal before the kernels."""
    H = qp.H
    q, Ax, l, u, wz = qp.q.copy(), qp._Ax.copy(), qp.l.copy(), qp.u.copy(), qp._warm_z.copy()
    q[: 2 * H] = -qp.c_o * x_ref.ravel()
    pos = qp._pos_col
    for s, used in enumerate(active):
        rows = qp.row_collision + s * H + np.arange(H)
        if used:
            Ax[pos[s, 0]], Ax[pos[s, 1]], l[rows] = grad[s, :, 0], grad[s, :, 1], bound[s]
        else:  # an unused slot's placeholder row
            Ax[pos[s, 0]], Ax[pos[s, 1]], l[rows] = 1.0, 0.0, -np.inf
    if qp.road:
        Ax[qp._pos_road[0]], Ax[qp._pos_road[1]] = road_normal[:, 0], road_normal[:, 1]
        l[qp.row_road : qp.row_stop] = road_lo
        u[qp.row_road : qp.row_stop] = road_hi
    if qp.stop:
        normal, b = (np.array([1.0, 0.0]), np.inf) if stop is None else stop
        Ax[qp._pos_stop[0]], Ax[qp._pos_stop[1]] = float(normal[0]), float(normal[1])
        u[qp.row_stop :] = b
    if qp.accel:
        tangents, start_offset = accel
        acc, c = qp.accel, qp._acc_centres
        t = tangents[c[c > 0]]
        rows = np.concatenate([t, -2.0 * t, t, np.ones((len(t), 1))], axis=1).ravel()
        if len(c) and c[0] == 0:
            t0 = tangents[0]
            rows = np.concatenate([-2.0 * t0, t0, [1.0], rows])
        Ax[qp._pos_accel] = rows
        lim = acc.a_max * acc.T_s**2
        l[qp.row_accel :] = -lim
        u[qp.row_accel :] = lim
        if acc.start:
            l[qp.row_accel] += start_offset
            u[qp.row_accel] += start_offset
    wz[: 2 * H] = warm_x.ravel()
    wz[2 * H : 2 * H + 2] = warm_x[0]
    return q, Ax, l, u, wz


def test_objective_is_the_numpy_objective_bit_for_bit():
    rng = np.random.default_rng(7)
    for k in range(300):
        H = int(rng.integers(2, 31))
        p = SimpleNamespace(c_o=float(rng.uniform(0.1, 5)), c_a=float(rng.uniform(0.1, 50)),
                            c_s=float(rng.uniform(1, 1e4)))
        scale = 10 ** rng.uniform(-1, 4)
        x = rng.normal(size=(H, 2)) * scale
        x_ref = x + rng.normal(size=(H, 2))
        s = rng.normal(size=2) * 0.01
        if k % 4 == 0:  # a slice of a longer vector, as QPSolution.s is
            s = np.concatenate([x.ravel(), s])[2 * H:]
        assert objective(x, s, x_ref, p) == _objective_numpy(x, s, x_ref, p)


def test_collision_bounds_are_the_numpy_bounds_bit_for_bit():
    """Standing rows lowered below the threshold and not, NaN distances."""
    rng = np.random.default_rng(8)
    lowered = 0
    for k in range(200):
        S, H = int(rng.integers(1, 6)), int(rng.integers(2, 21))
        grad = rng.normal(size=(S, H, 2))
        sd = rng.uniform(-2, 6, size=(S, H))
        if k % 10 == 0:
            sd[0, 0] = np.nan
        x_k, origin = rng.normal(size=(H, 2)) * 50, rng.normal(size=2) * 50
        thr, standing = float(rng.uniform(0.1, 3)), k % 2 == 0
        bound = np.empty((S, H))
        compiled.qp_rows.collision_bounds(grad, sd, x_k, origin, thr, STAND_TOL, standing, bound)
        want = _bounds_numpy(grad, sd, x_k, origin, thr, standing)
        assert np.array_equal(bound, want, equal_nan=True)
        lowered += standing and bool(np.any(sd - STAND_TOL < thr))
    assert lowered > 20


def test_qp_fill_is_the_numpy_fill_bit_for_bit():
    """Every combination of road, stop-line (active and inactive) and acceleration rows (with and
    without the start row), some slots unused."""
    rng = np.random.default_rng(9)
    for k in range(64):
        H, cap = int(rng.integers(3, 21)), int(rng.integers(1, 5))
        road, stop, has_accel, start = (bool(k >> i & 1) for i in range(4))
        accel = AccelRows(3.0, 10.0, 0.1, start) if has_accel else None
        qp = VehicleQP(H, 1.0, 10.0, 1e3, cap, road=road, stop=stop, accel=accel)
        x_ref, warm_x = rng.normal(size=(H, 2)) * 30, rng.normal(size=(H, 2)) * 30
        grad, bound = rng.normal(size=(cap, H, 2)), rng.normal(size=(cap, H))
        active = rng.integers(2, size=cap).astype(bool)
        normal = rng.normal(size=(H, 2))
        lo, hi = rng.normal(size=H), rng.normal(size=H)
        stop_row = (rng.normal(size=2), float(rng.normal())) if stop and k % 3 else None
        acc = (rng.normal(size=(H, 2)), float(rng.normal())) if has_accel else None
        want = _fill_numpy(qp, x_ref, grad, bound, active, normal, lo, hi, warm_x, stop_row, acc)
        qp.solve(x_ref, grad, bound, active, normal, lo, hi, warm_x, None, stop=stop_row,
                 accel=acc)
        for a, b in zip((qp.q, qp._Ax, qp.l, qp.u, qp._warm_z), want, strict=True):
            assert np.array_equal(a, b)


def test_linearise_is_the_geometry_functions_bit_for_bit():
    """The kernels called directly on setups of both geometries, with time gaps (per-step half
    lengths) and mutual_margin's reverse rows, against signed_distance / separation."""
    rng = np.random.default_rng(11)
    for k in range(40):
        geometry = ("paper", "rectangles")[k % 2]
        p = PlannerParams(H=20, T_s=0.1, geometry=geometry, time_gap=float(k % 4 >= 2),
                          mutual_margin=k % 8 >= 4)
        route = Route(Path(np.array([[-100.0, 0.0], [400.0, 0.0]])))
        pl = VehiclePlanner("a", p, route, 10.0, Plan(np.zeros((20, 2)), 0.0, 0.1), 3)
        M = int(rng.integers(1, 4))
        start = rng.normal(size=(M, 1, 2)) * 10
        obs = start + np.arange(20)[None, :, None] * np.array([1.0, 0.1]) * rng.uniform(0, 2)
        heading = np.broadcast_to(np.array([1.0, 0.0]), (M, 20, 2)).copy()
        su = pl.setup(0.0, np.array([0.0, 0.5]), 10.0, tuple("bcd"[:M]), obs, heading,
                      rng.uniform(1, 3, size=M), rng.uniform(0.5, 1.5, size=M))
        x_k = su.x_k + rng.normal(size=(20, 2))
        want = separation(x_k[None], su.own, pl.l, pl.w, su.obs, su.heading, su.half_l,
                          su.half_w) if geometry == "rectangles" else \
            signed_distance(x_k[None], su.obs, su.heading, su.half_l, su.half_w)
        for a, b in zip(pl.linearise(x_k, su), want, strict=True):
            assert np.array_equal(a, b)


def test_fused_rows_are_the_distances_and_bounds_bit_for_bit():
    """paper_rows / rectangle_rows (one call for the rows at an iterate) against the geometry
    functions and the numpy bounds, standing and not."""
    rng = np.random.default_rng(12)
    lowered = 0
    for k in range(100):
        S, H = int(rng.integers(1, 7)), int(rng.integers(3, 21))
        x_k = np.cumsum(rng.normal(size=(H, 2)), axis=0) * 3
        obs = x_k[None] + rng.normal(size=(S, H, 2)) * 4
        heading = unit(rng.uniform(-np.pi, np.pi, size=(S, H))).reshape(S, H, 2)
        half_l = rng.uniform(1, 3, size=(S, 1 if k % 2 else H))
        half_w = rng.uniform(0.5, 1.5, size=(S, 1))
        origin, thr, standing = x_k[0] + rng.normal(size=2), float(rng.uniform(0.2, 3)), k % 3 == 0
        sd, grad, bound = np.empty((S, H)), np.empty((S, H, 2)), np.empty((S, H))
        if k % 4 < 2:
            compiled.qp_rows.paper_rows(x_k[None], obs, heading, half_l, half_w, origin, thr, STAND_TOL,
                                        standing, sd, grad, bound)
            want_sd, want_grad = signed_distance(x_k[None], obs, heading, half_l, half_w)
        else:
            own = unit(rng.uniform(-np.pi, np.pi, size=(1, H))).reshape(1, H, 2)
            l, w = np.full((1, 1), 2.4), np.full((1, 1), 0.9)
            compiled.qp_rows.rectangle_rows(x_k[None], own, l, w, obs, heading, half_l, half_w, origin,
                                            thr, STAND_TOL, standing, sd, grad, bound)
            want_sd, want_grad = separation(x_k[None], own, 2.4, 0.9, obs, heading, half_l, half_w)
        assert np.array_equal(sd, want_sd) and np.array_equal(grad, want_grad)
        assert np.array_equal(bound, _bounds_numpy(grad, sd, x_k, origin, thr, standing))
        lowered += standing and bool(np.any(sd - STAND_TOL < thr))
    assert lowered > 5


def test_iterate_and_plan_numbers_are_the_numpy_numbers_bit_for_bit():
    """take_iterate (``x + origin`` and its move) and plan_numbers (objective, clearances,
    active rows, plan change) against the calls they fold, with and without neighbours and
    mutual_margin's reverse rows."""
    rng = np.random.default_rng(13)
    active_seen = 0
    for k in range(100):
        H, cap = int(rng.integers(3, 21)), int(rng.integers(1, 5))
        M, half = int(rng.integers(0, cap + 1)), cap if k % 2 else 0
        z = rng.normal(size=2 * H + 2 + int(rng.integers(0, 4))) * 20
        x, s = z[: 2 * H].reshape(H, 2), z[2 * H : 2 * H + 2]
        origin, x_k = rng.normal(size=2) * 100, rng.normal(size=(H, 2)) * 100
        x_new = np.empty((H, 2))
        moved = compiled.qp_rows.take_iterate(x, origin, x_k, x_new)
        assert np.array_equal(x_new, x + origin)
        assert moved == compiled.qp_rows.max_abs_diff(x + origin, x_k, H)
        grad = rng.normal(size=(2 * cap, H, 2))
        bound = np.einsum("mhd,hd->mh", grad, x_new - origin) - rng.uniform(-0.5, 2, (2 * cap, H))
        bound[0, 0] = grad[0, 0] @ (x_new[0] - origin)  # an active row
        x_ref, x_prev, p = rng.normal(size=(H, 2)) * 100, rng.normal(size=(H, 2)) * 100, \
            SimpleNamespace(c_o=2.0, c_a=11.0, c_s=50.0)
        low, want_low = np.empty(M), np.empty(M)
        J, n, change = compiled.qp_rows.plan_numbers(x_new, s, x_ref, p.c_o, p.c_a, p.c_s, grad, bound,
                                                     origin, half, M, 1e-6, x_prev, low)
        want_n = compiled.qp_rows.linearised_clearance(grad, bound, x_new, origin, half, M, 1e-6,
                                                       want_low) if M else 0
        want_change = compiled.qp_rows.max_abs_diff(x_new, x_prev, H - 1)
        assert (J, n, change) == (objective(x_new, s, x_ref, p), want_n, want_change)
        assert np.array_equal(low, want_low)
        active_seen += n > 0
    assert active_seen > 20


def test_qp_fill_translates_by_the_origin_as_numpy_does():
    """VehicleQP.solve given world coordinates and the origin fills the numbers it fills given
    the local frame (``x_ref - origin``, ``warm_x - origin``)."""
    rng = np.random.default_rng(14)
    for k in range(16):
        H, cap = int(rng.integers(3, 21)), int(rng.integers(1, 4))
        road, stop = bool(k & 1), bool(k & 2)
        qp = VehicleQP(H, 2.0, 11.0, 50.0, cap, road=road, stop=stop)
        origin = rng.normal(size=2) * 1e3
        x_ref, warm_x = origin + rng.normal(size=(H, 2)) * 30, origin + rng.normal(size=(H, 2))
        grad, bound = rng.normal(size=(cap, H, 2)), rng.normal(size=(cap, H))
        active = np.arange(cap) < max(1, cap - 1)
        road_rows = (rng.normal(size=(H, 2)), -rng.uniform(1, 2, H), rng.uniform(1, 2, H)) \
            if road else (None, None, None)
        stop_row = (np.array([1.0, 0.0]), float(origin[0] + 50)) if stop else None
        want = _fill_numpy(qp, x_ref - origin, grad, bound, active, *road_rows, warm_x - origin,
                           stop_row, None)
        qp.solve(x_ref, grad, bound, active, *road_rows, warm_x, None, stop=stop_row,
                 origin=origin)
        for a, b in zip((qp.q, qp._Ax, qp.l, qp.u, qp._warm_z), want, strict=True):
            assert np.array_equal(a, b)


@pytest.mark.parametrize("mutual", [False, True])
def test_collision_rows_and_clearances_are_the_einsum_formulas_bit_for_bit(mutual):
    rng = np.random.default_rng(5)
    S, H, M = 6, 20, 2
    grad, sd = rng.normal(size=(S, H, 2)), rng.normal(size=(S, H))
    x_k, plan, origin = (rng.normal(size=(H, 2)) * 50 for _ in range(3))
    origin = origin[0]
    bound = np.empty((S, H))
    compiled.qp_rows.collision_bounds(grad, sd, x_k, origin, 3.0, 1e-4, False, bound)
    assert np.array_equal(bound, np.einsum("mhd,hd->mh", grad, x_k - origin) - (sd - 3.0))
    standing = np.minimum(3.0, sd - 1e-4)  # standstill_rows: no more than standing has
    compiled.qp_rows.collision_bounds(grad, sd, x_k, origin, 3.0, 1e-4, True, bound)
    assert np.array_equal(bound, np.einsum("mhd,hd->mh", grad, x_k - origin) - (sd - standing))
    bound[0, 4] = np.einsum("d,d->", grad[0, 4], plan[4] - origin)  # an active row
    phi = np.einsum("mhd,hd->mh", grad, plan - origin) - bound
    if mutual:
        phi = np.minimum(phi[:S // 2], phi[S // 2:])
    phi = phi[:M]
    low = np.empty(M)
    n = compiled.qp_rows.linearised_clearance(grad, bound, plan, origin, S // 2 if mutual else 0, M, 1e-6,
                                              low)
    assert np.array_equal(low, phi.min(axis=1)) and n == np.count_nonzero(phi < 1e-6) >= 1
    assert compiled.qp_rows.max_abs_diff(plan, x_k, H - 1) == np.max(np.abs(plan[:-1] - x_k[:-1]))
