"""The compiled neighbours (planning/compiled/neighbours.py) against the numpy code they replace,
kept here as the reference, bit for bit.

The round's neighbour choice (``layered.neighbour_rows``: grid cells, the cheap ``ignore_behind``
test with numpy's matmul near its limit): the same rows on random scenes, an infinite radius, ties
at the K-th distance and road users exactly at the radius and at the ``ignore_behind`` limit. The
neighbours in the planner's slots: their arrays, the time gap's reach and trail."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from sumo_cfs.planning import compiled
from sumo_cfs.planning.cfs_dmpc import COS_MAX_TURN
from sumo_cfs.planning.geometry import directions_along, unit
from sumo_cfs.planning.layered import neighbour_rows
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.reference import Path, Route

from .test_geometry import _trail_numpy
from .test_plans import H, _plans


def _by_path(planners):
    out = {}
    for i, pl in enumerate(planners):
        out.setdefault(pl.route.path, []).append(i)
    return out


def _reference(position, ids, planners, p):
    """``layered.neighbour_rows`` before the kernel: one (n, T) distance matrix."""
    n, T = len(planners), len(ids)
    if not T or not n:
        return [np.zeros(0, dtype=int) for _ in range(n)]
    x_c = position[:n]
    rel = position[None, :, :] - x_c[:, None, :]
    d = np.hypot(rel[..., 0], rel[..., 1])
    seen = d <= p.sensing_radius
    seen[np.arange(n), np.arange(n)] = False
    if p.ignore_behind:
        along = np.empty((n, T))
        for path, rows in _by_path(planners).items():
            _, tangent = path.at(path.project(x_c[rows])[0])
            for i, t_i in zip(rows, tangent, strict=True):
                np.matmul(rel[i], t_i, out=along[i])
        seen &= along >= -np.array([pl.l for pl in planners], dtype=float)[:, None]
    K = p.max_neighbours
    out, count = np.empty((n, min(K, T)), dtype=np.int64), np.empty(n, dtype=np.int64)
    compiled.neighbours.nearest_rows(np.where(seen, d, np.inf), seen, K, np.argsort(np.array(ids)),
                                     out, count)
    return [out[i, : count[i]] for i in range(n)]


def _planner(path, l):
    return SimpleNamespace(l=l, route=Route(path))


def _paths(rng, k):
    """``k`` paths: straight along x (exact tangents (1, 0)), skewed lines and curving
    polylines."""
    out = [Path([[-1e4, 0.0], [1e4, 0.0]]), Path([[0.0, -1e4], [0.0, 1e4]])]
    while len(out) < k:
        a = rng.uniform(-np.pi, np.pi)
        pts = np.cumsum(rng.uniform(5, 50, (6, 1)) * np.stack(
            [np.cos(a + rng.normal(0, 0.4, 6)), np.sin(a + rng.normal(0, 0.4, 6))], axis=1), axis=0)
        out.append(Path(pts + rng.normal(0, 100, 2)))
    return out


def _same(position, ids, planners, p):
    got = neighbour_rows(position, ids, planners, p)
    ref = _reference(position, ids, planners, p)
    assert len(got) == len(ref)
    for g, r in zip(got, ref, strict=True):
        assert np.array_equal(g, r)
    return sum(len(g) for g in got)


@pytest.mark.parametrize("behind", [False, True])
def test_random_scenes(behind):
    rng = np.random.default_rng(1)
    chosen = 0
    for trial in range(60):
        n = int(rng.integers(1, 40))
        T = n + int(rng.integers(0, 60))
        spread = float(rng.choice([5.0, 50.0, 300.0, 3000.0]))
        radius = float(rng.choice([1.0, 20.0, 60.0, 500.0, np.inf]))
        p = PlannerParams(ignore_behind=behind, sensing_radius=radius,
                          max_neighbours=int(rng.integers(1, 10)))
        position = rng.uniform(-spread, spread, (T, 2))
        if trial % 3 == 0:  # lanes: many equal y, many equal distances
            position[:, 1] = np.round(position[:, 1] / 4) * 4
            position[:, 0] = np.round(position[:, 0])
        paths = _paths(rng, 4)
        planners = [_planner(paths[int(rng.integers(0, 4))], float(rng.choice([2.0, 2.5])))
                    for _ in range(n)]
        ids = [f"v{int(k)}" for k in rng.permutation(T)]
        chosen += _same(position, ids, planners, p)
    assert chosen > 500


@pytest.mark.parametrize("radius", [10.0, np.inf])
def test_ties_at_the_kth_distance(radius):
    """Vehicles on a regular grid: many at the K-th distance, taken in column order."""
    xs, ys = np.meshgrid(np.arange(12) * 5.0, np.arange(3) * 5.0)
    position = np.stack([xs.ravel(), ys.ravel()], axis=1)
    path = Path([[-1e4, 0.0], [1e4, 0.0]])
    rng = np.random.default_rng(2)
    for K in (1, 2, 3, 5, 8):
        for behind in (False, True):
            p = PlannerParams(ignore_behind=behind, sensing_radius=radius, max_neighbours=K)
            ids = [f"v{int(k):02d}" for k in rng.permutation(len(position))]
            _same(position, ids, [_planner(path, 2.5)] * 20, p)


def test_exactly_at_the_radius_and_at_the_behind_limit():
    """Road users exactly ``sensing_radius`` away (3-4-5 triangles) and exactly ``l`` behind the
    ego along an exact tangent: the limits are inclusive, and the second one is decided by numpy's
    matmul (the kernel marks those rows unsure)."""
    path = Path([[-1e4, 0.0], [1e4, 0.0]])
    ego = np.array([[0.0, 0.0], [100.0, 7.0]])
    others = []
    for e in ego:
        others += [e + [30.0, 40.0], e + [-30.0, 40.0], e + [-2.5, 0.0], e + [-2.5, 3.0],
                   e + [-2.5 - 1e-13, 1.0], e + [50.0, 0.0], e + [0.0, -50.0]]
    position = np.concatenate([ego, np.array(others)])
    ids = [f"v{k}" for k in range(len(position))]
    planners = [_planner(path, 2.5), _planner(path, 2.5)]
    unsure = np.empty(2, dtype=np.bool_)
    for behind in (False, True):
        p = PlannerParams(ignore_behind=behind, sensing_radius=50.0, max_neighbours=8)
        assert _same(position, ids, planners, p) >= 8
        rank = np.arange(len(position))
        out, count = np.empty((2, 8), dtype=np.int64), np.empty(2, dtype=np.int64)
        tangent = np.array([[1.0, 0.0], [1.0, 0.0]])
        compiled.neighbours.neighbour_choice(position, 2, 50.0, 8, rank, behind, tangent,
                                             np.array([2.5, 2.5]), True, out, count, unsure)
        assert unsure.all() == behind


def test_the_grid_is_skipped_where_positions_do_not_fit_one():
    """A road user at an infinite or NaN position, or far away: all columns tested."""
    path = Path([[-1e4, 0.0], [1e4, 0.0]])
    rng = np.random.default_rng(3)
    for far in (np.inf, np.nan, 1e300):
        position = rng.uniform(-50, 50, (30, 2))
        position[-1, 0] = far
        p = PlannerParams(ignore_behind=False, sensing_radius=30.0, max_neighbours=4)
        _same(position, [f"v{k}" for k in range(30)], [_planner(path, 2.5)] * 10, p)


def test_np_hypot_and_matmul_of_a_subset_are_the_full_arrays():
    """What the kernel relies on: ``np.hypot`` is elementwise (a compiled one, or one of a
    subset, gives the full array's numbers), and numpy's matmul of a whole row is the same
    whatever the array's alignment."""
    rng = np.random.default_rng(4)
    rel = rng.normal(0, 100, (3000, 2)) * rng.choice([1.0, 1e-9, 1e6], (3000, 1))
    d = np.hypot(rel[:, 0], rel[:, 1])
    idx = rng.choice(3000, 100)
    assert np.array_equal(np.hypot(rel[idx, 0], rel[idx, 1]), d[idx])
    t = np.array([np.cos(0.3), np.sin(0.3)])
    full = rel @ t
    for off in range(1, 4):
        buf = np.empty(2 * 3000 + 4)
        view = buf[off:off + 6000].reshape(3000, 2)
        view[:] = rel
        assert np.array_equal(np.matmul(view, t), full)


def _reach_numpy(ahead, T_s, time_gap):
    step = np.diff(ahead, axis=1, append=2 * ahead[:, -1:] - ahead[:, -2:-1])
    return np.hypot(step[..., 0], step[..., 1]) / T_s * time_gap


def _slots_numpy(obs_m, heading_m, half_l_m, half_w_m, l, w, obs, heading, half_l, half_w, active,
                 time_gap, T_s):
    """The old ``_buffers`` reset, the slots' copy and the time gap's footprints of ``setup``."""
    M = len(obs_m)
    heading[..., 0], heading[..., 1] = 1.0, 0.0
    half_l.fill(l)
    half_w.fill(w)
    active.fill(False)
    active[:M] = True
    if M:
        obs[:M], heading[:M], half_l[:M, 0], half_w[:M, 0] = obs_m, heading_m, half_l_m, half_w_m
    if time_gap > 0:
        ahead = obs[:M]
        back, trailed, extra = _trail_numpy(ahead, heading[:M], _reach_numpy(ahead, T_s, time_gap))
        obs = np.concatenate([ahead - back, obs[M:]])
        heading = np.concatenate([trailed, heading[M:]])
        half_l = np.concatenate([half_l[:M] + extra, np.repeat(half_l[M:], H, axis=1)])
    return obs, heading, half_l, half_w, active


def test_time_gap_reach_is_numpys_diff_and_hypot():
    rng = np.random.default_rng(0)
    for scale in (1e-6, 1.0, 1e3, 1e6):
        ahead = rng.normal(0, scale, (50, H, 2)) + rng.normal(0, 1e4, (50, 1, 2))
        out = np.empty((50, H))
        compiled.neighbours.time_gap_reach(ahead, 0.1, 1.3, out)
        assert np.array_equal(out, _reach_numpy(ahead, 0.1, 1.3))


def test_slots_and_trail_are_setups_numpy():
    rng = np.random.default_rng(1)
    p = PlannerParams()
    cap = 6
    obs, heading = np.zeros((cap, H, 2)), np.zeros((cap, H, 2))
    half_l, half_w, active = np.empty((cap, 1)), np.empty((cap, 1)), np.empty(cap, dtype=bool)
    ref = [np.zeros((cap, H, 2)), np.zeros((cap, H, 2)), np.empty((cap, 1)), np.empty((cap, 1)),
           np.empty(cap, dtype=bool)]
    outs = np.empty((cap, H, 2)), np.empty((cap, H, 2)), np.empty((cap, H))
    turned = 0
    for trial in range(60):
        M = int(rng.integers(0, cap + 1))
        obs_m = _plans(rng, M, curved=trial % 2 == 1)
        heading_m = directions_along(obs_m, unit(rng.uniform(-np.pi, np.pi, M)))
        half_l_m, half_w_m = rng.uniform(1, 8, M), rng.uniform(0.5, 1.5, M)
        for time_gap in (0.0, 1.0):
            want = _slots_numpy(obs_m, heading_m, half_l_m, half_w_m, p.l, p.w, *ref, time_gap,
                                0.1)
            compiled.neighbours.load_slots(obs_m, heading_m, half_l_m, half_w_m, p.l, p.w, obs,
                                           heading, half_l, half_w, active)
            got = obs, heading, half_l, half_w, active
            if time_gap > 0:
                reach = np.empty((M, H))
                compiled.neighbours.time_gap_reach(obs[:M], 0.1, time_gap, reach)
                compiled.neighbours.trail_slots(obs, heading, half_l, M, reach, COS_MAX_TURN, *outs)
                got = *outs, half_w, active
                straight = outs[0][:M] - (obs[:M] - reach[..., None] / 2 * heading[:M])
                turned += int((np.abs(straight) > 1e-6).any())
            for a, b in zip(got, want, strict=True):
                assert np.array_equal(a, b)
    assert turned  # some trails bent along their plans


def _nearest_numpy(dm, seen, K, ids):
    """The old tail of ``layered.neighbour_rows``."""
    n, T = dm.shape
    if T > K:
        kth = np.partition(dm, K - 1, axis=1)[:, K - 1 : K]
        less = dm < kth
        tie = (dm == kth) & seen
        member = less | (tie & (np.cumsum(tie, axis=1) <= K - less.sum(axis=1, keepdims=True)))
    else:
        member = seen
    rank = np.empty(T, dtype=int)
    rank[np.argsort(np.array(ids))] = np.arange(T)
    out = []
    for i in range(n):
        cols = np.flatnonzero(member[i])
        out.append(cols[np.argsort(rank[cols])])
    return out


def test_nearest_rows_is_partition_and_ties():
    rng = np.random.default_rng(5)
    tied = 0
    for trial in range(60):
        T = int(rng.integers(1, 40))
        n = int(rng.integers(1, T + 1))
        K = int(rng.integers(1, 10))
        pos = rng.integers(0, 6, (T, 2)).astype(float) if trial % 2 else rng.normal(0, 30, (T, 2))
        d = np.hypot(*(pos[None] - pos[:n, None]).transpose(2, 0, 1))
        seen = d <= rng.choice([np.inf, 3.0, 40.0])
        seen[np.arange(n), np.arange(n)] = False
        seen &= rng.random((n, T)) < 0.9
        dm = np.where(seen, d, np.inf)
        ids = [f"v{k}" for k in rng.permutation(T)]
        out, count = np.empty((n, min(K, T)), dtype=np.int64), np.empty(n, dtype=np.int64)
        compiled.neighbours.nearest_rows(dm, seen, K, np.argsort(np.array(ids)), out, count)
        want = _nearest_numpy(dm, seen, K, ids)
        for i in range(n):
            assert np.array_equal(out[i, : count[i]], want[i])
            if T > K:
                row = np.sort(dm[i])
                tied += int(np.isfinite(row[K - 1]) and K < T and row[K - 1] == row[K])
    assert tied  # the K-th distance shared, the list order deciding
