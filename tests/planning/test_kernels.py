"""The compiled kernels (planning/kernels.py) against the numpy code they replace, bit for bit.

The references below are the numpy implementations the planner ran before the kernels (the
separation's and signed distance's numpy paths still run for other shapes)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from sumo_cfs.planning import kernels, row_kernels
from sumo_cfs.planning.geometry import (
    directions_along,
    separation,
    signed_distance,
    unit,
)
from sumo_cfs.planning.plans import resample, resample_interp
from sumo_cfs.planning.reference import Path
from sumo_cfs.planning.solvers import DaqpSolver


def _directions_numpy(plans, fallback, eps=1e-6):
    seg = np.empty_like(plans)
    np.subtract(plans[:, 1:], plans[:, :-1], out=seg[:, :-1])
    seg[:, -1] = seg[:, -2]
    sq = seg * seg
    norm = np.sqrt(sq[..., 0] + sq[..., 1])
    moving = norm > eps
    if moving.all():
        return seg / norm[..., None]
    M, H = moving.shape
    direction = seg / np.where(moving, norm, 1.0)[..., None]
    last = np.maximum.accumulate(np.where(moving, np.arange(H), -1), axis=1)
    ff = direction[np.arange(M)[:, None], np.maximum(last, 0)]
    return np.where((last >= 0)[..., None], ff, fallback[:, None, :])


def _resample_numpy(points, shift, H):
    K = points.shape[-2]
    shift = np.asarray(shift, dtype=float)
    idx = shift[..., None] + np.arange(H, dtype=float)
    lo = np.minimum(np.maximum(np.floor(idx), 0), K - 2).astype(int)
    frac = (idx - lo)[..., None]
    flat = points.reshape(-1, 2)
    base = (np.arange(flat.shape[0] // K) * K).reshape(lo.shape[:-1] + (1,))
    p0 = flat[base + lo]
    return p0 + frac * (flat[base + lo + 1] - p0)


def _project_numpy(path, points):
    if len(path._seg_len) == 1:
        rel = np.atleast_2d(points) - path.points[0]
        t = path._tangent[0]
        along = rel[:, 0] * t[0] + rel[:, 1] * t[1]
        lateral = rel[:, 1] * t[0] - rel[:, 0] * t[1]
        return np.minimum(np.maximum(along, path._along_lo[0]), path._along_hi[0]), lateral
    rel = np.atleast_2d(points)[:, None, :] - path.points[None, :-1]
    t = path._tangent
    along = rel[..., 0] * t[:, 0] + rel[..., 1] * t[:, 1]
    lateral = rel[..., 1] * t[:, 0] - rel[..., 0] * t[:, 1]
    along_c = np.minimum(np.maximum(along, path._along_lo), path._along_hi)
    k = np.argmin((along - along_c) ** 2 + lateral**2, axis=1)
    rows = np.arange(len(k))
    return path.s[k] + along_c[rows, k], lateral[rows, k]


def _at_numpy(path, s):
    s = np.asarray(s, dtype=float)
    if not path.extend:
        s = np.minimum(np.maximum(s, 0.0), path.length)
    if len(path._seg_len) == 1:
        k = np.zeros(s.shape, dtype=int)
    else:
        k = np.minimum(np.maximum(np.searchsorted(path.s, s, side="right") - 1, 0),
                       len(path._seg_len) - 1)
    tangent = path._tangent[k]
    return path.points[k] + (s - path.s[k])[..., None] * tangent, tangent


def _grids(rng, S, H):
    pts = rng.normal(size=(1, H, 2)) * 4
    c = rng.normal(size=(S, H, 2)) * 4
    c[:, :3] = pts[:, :3]  # at the centre
    c[:, 3:6] = pts[:, 3:6] + np.array([2.0, 0.0])  # on an axis, ties between sides
    hd = unit(rng.choice([0.0, np.pi / 2, rng.uniform(-4, 4)], size=(S, H)))
    return pts, c, hd


@pytest.mark.parametrize("seed", range(20))
def test_signed_distance_and_separation_kernels_are_the_numpy_formulas_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    S, H = int(rng.integers(1, 9)), int(rng.integers(6, 25))
    pts, c, hd = _grids(rng, S, H)
    l, w = rng.uniform(0.5, 3, size=(S, 1)), rng.uniform(0.5, 2, size=(S, H))
    sd, g = signed_distance(pts, c, hd, l, w)
    # the numpy path: the same arrays as 2-D points (H, 2), which the grid kernel does not take
    sd_np, g_np = signed_distance(np.broadcast_to(pts, c.shape).reshape(-1, 2), c.reshape(-1, 2),
                                  hd.reshape(-1, 2), np.broadcast_to(l, (S, H)).ravel(),
                                  w.ravel())
    assert np.array_equal(sd, sd_np.reshape(S, H)) and np.array_equal(g, g_np.reshape(S, H, 2))
    u1 = unit(rng.uniform(-4, 4, size=(1, H)))
    gap, gg = separation(pts, u1, 1.9, 1.0, c, hd, l, w)
    gap_np, gg_np = separation(np.broadcast_to(pts, c.shape).reshape(-1, 2),
                               np.broadcast_to(u1, c.shape).reshape(-1, 2), 1.9, 1.0,
                               c.reshape(-1, 2), hd.reshape(-1, 2),
                               np.broadcast_to(l, (S, H)).ravel(), w.ravel())
    assert np.array_equal(gap, gap_np.reshape(S, H))
    assert np.array_equal(gg, gg_np.reshape(S, H, 2))


@pytest.mark.parametrize("seed", range(10))
def test_plan_kernels_are_the_numpy_formulas_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    M, H = int(rng.integers(1, 7)), int(rng.integers(3, 25))
    steps = rng.normal(size=(M, H, 2)) * (rng.uniform(size=(M, H, 1)) > 0.4)  # stops
    plans = np.cumsum(steps, axis=1)
    fb = unit(rng.uniform(-3, 3, size=M))
    assert np.array_equal(directions_along(plans, fb), _directions_numpy(plans, fb))
    shifts = rng.uniform(-2.0, H + 3.0, size=M)
    assert np.array_equal(resample_interp(plans, shifts, H + 2),
                          _resample_numpy(plans, shifts, H + 2))
    assert np.array_equal(resample_interp(plans[0], 1.37, H), _resample_numpy(plans[0], 1.37, H))


@pytest.mark.parametrize("seed", range(10))
def test_path_kernels_are_the_numpy_formulas_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 12))
    pts = np.cumsum(rng.normal(size=(n, 2)) * 5, axis=0)
    pts[n // 2] = pts[n // 2 - 1] + (pts[n // 2 - 1] - pts[n // 2 - 2 if n > 2 else 0])
    q = np.concatenate([rng.normal(size=(30, 2)) * 20, pts, (pts[1:] + pts[:-1]) / 2])
    for extend in (True, False):
        path = Path(pts, extend=extend)
        for a, b in zip(path.project(q), _project_numpy(path, q), strict=True):
            assert np.array_equal(a, b)
        s = rng.uniform(-10, path.length + 10, size=(3, 7))
        s[0, :len(path.s[:7])] = path.s[:7]  # on the vertices
        for a, b in zip(path.at(s), _at_numpy(path, s), strict=True):
            assert np.array_equal(a, b)


def test_daqp_rows_product_is_scipys_bit_for_bit():
    rng = np.random.default_rng(3)
    A = sp.random(120, 30, density=0.08, format="csc", random_state=4)
    R = np.triu(rng.normal(size=(30, 30)))
    lead = np.arange(30)
    out = np.empty((120, 30))
    kernels.csc_times_dense(A.indptr, A.indices, A.data, R, lead, out)
    assert np.array_equal(out, A @ R)
    P = sp.csc_matrix(np.eye(30) * 2.0)
    solver = DaqpSolver(P, A)
    assert np.array_equal(solver._lead, lead)


@pytest.mark.parametrize("mutual", [False, True])
def test_row_kernels_are_the_einsum_formulas_bit_for_bit(mutual):
    rng = np.random.default_rng(5)
    S, H, M = 6, 20, 2
    grad, sd = rng.normal(size=(S, H, 2)), rng.normal(size=(S, H))
    x_k, plan, origin = (rng.normal(size=(H, 2)) * 50 for _ in range(3))
    origin = origin[0]
    bound = np.empty((S, H))
    row_kernels.collision_bounds(grad, sd, x_k, origin, 3.0, 1e-4, False, bound)
    assert np.array_equal(bound, np.einsum("mhd,hd->mh", grad, x_k - origin) - (sd - 3.0))
    standing = np.minimum(3.0, sd - 1e-4)  # standstill_rows: no more than standing has
    row_kernels.collision_bounds(grad, sd, x_k, origin, 3.0, 1e-4, True, bound)
    assert np.array_equal(bound, np.einsum("mhd,hd->mh", grad, x_k - origin) - (sd - standing))
    bound[0, 4] = np.einsum("d,d->", grad[0, 4], plan[4] - origin)  # an active row
    phi = np.einsum("mhd,hd->mh", grad, plan - origin) - bound
    if mutual:
        phi = np.minimum(phi[:S // 2], phi[S // 2:])
    phi = phi[:M]
    low = np.empty(M)
    n = kernels.linearised_clearance(grad, bound, plan, origin, S // 2 if mutual else 0, M, 1e-6,
                                     low)
    assert np.array_equal(low, phi.min(axis=1)) and n == np.count_nonzero(phi < 1e-6) >= 1
    assert kernels.max_abs_diff(plan, x_k, H - 1) == np.max(np.abs(plan[:-1] - x_k[:-1]))


def _resample_whole_numpy(points, k, H):
    out = np.empty(points.shape[:-2] + (H, 2))
    out[..., : H - k, :] = points[..., k:, :]
    step = points[..., -1:, :] - points[..., -2:-1, :]
    out[..., H - k :, :] = points[..., -1:, :] + step * np.arange(1, k + 1)[:, None]
    return out


@pytest.mark.parametrize("k", [0, 1, 3, 19])
def test_whole_step_resampling_is_the_numpy_formula_bit_for_bit(k):
    plans = np.cumsum(np.random.default_rng(k).normal(size=(4, 20, 2)) * 7, axis=1)
    assert np.array_equal(resample(plans, np.full(4, float(k)), 20),
                          _resample_whole_numpy(plans, k, 20))
    assert np.array_equal(resample(plans[1], k, 20), _resample_whole_numpy(plans[1], k, 20))



def test_warm_up_loads_the_kernels_the_planners_use():
    """After :func:`warm_up` no kernel gets a new compiled signature in the paper's platoon and
    crossing (either solver) nor in a rectangles case with a time gap: every kernel the
    planners call is loaded before the first timed replanning."""
    from sumo_cfs.bench import cases
    from sumo_cfs.planning import kernels
    from sumo_cfs.planning.preload import warm_up
    from sumo_cfs.planning.rollout import rollout

    def signatures() -> dict[str, set[str]]:
        return {name: {str(sig) for sig in f.signatures} for name, f in vars(kernels).items()
                if hasattr(f, "signatures")}

    warm_up()
    before = signatures()
    for solver in ("osqp", "daqp"):
        for case in (cases.platoon(3, steps=3, solver=solver),
                     cases.crossing(steps=3, solver=solver),
                     cases.platoon(3, steps=3, solver=solver, geometry="rectangles", margin=0.4,
                                   time_gap=1.0)):
            rollout(case.coordinator, case.states, case.steps)
    assert signatures() == before


def test_trail_kernel_is_the_numpy_trail_bit_for_bit():
    """Straight, curved, turning and standing plans (zero-length segments), reach 0 to past the
    plan's start: the compiled trail gives numpy's numbers to the bit."""
    from sumo_cfs.planning.geometry import trail, trail_numpy

    rng = np.random.default_rng(11)
    n, H = 40, 20
    turn = np.cumsum(rng.normal(scale=rng.choice([0.0, 0.05, 0.4], size=(n, 1)), size=(n, H)),
                     axis=1)
    speed = rng.choice([0.0, 0.5, 10.0, 30.0], size=(n, 1)) * rng.uniform(0, 1, size=(n, H))
    speed[::7, 5:12] = 0.0  # standing for a while
    step = np.stack([np.cos(turn), np.sin(turn)], axis=-1) * speed[..., None] * 0.1
    plans = rng.normal(size=(n, 1, 2)) * 100 + np.cumsum(step, axis=1)
    heading = np.stack([np.cos(turn), np.sin(turn)], axis=-1)
    reach = rng.choice([0.0, 2.0, 15.0, 80.0], size=(n, 1)) * rng.uniform(0.5, 1, size=(n, H))
    got = trail(plans.reshape(4, 10, H, 2), heading.reshape(4, 10, H, 2), reach.reshape(4, 10, H))
    want = trail_numpy(plans.reshape(4, 10, H, 2), heading.reshape(4, 10, H, 2),
                       reach.reshape(4, 10, H))
    for g, w in zip(got, want, strict=True):
        assert g.shape == w.shape and np.array_equal(g, w)
    one = trail(plans[:1], heading[:1], np.float64(3.0))  # a scalar reach, broadcast
    assert all(np.array_equal(g, w) for g, w in
               zip(one, trail_numpy(plans[:1], heading[:1], np.float64(3.0)), strict=True))
