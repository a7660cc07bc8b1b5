"""The compiled work before a replanning's first linearisation (planning/setup_kernels.py) against
the numpy code it replaces, bit for bit: the references below are the planner's code before the
kernels (``VehiclePlanner.setup``, ``Path.reference``, ``plans.neighbour_arrays``)."""

from __future__ import annotations

import numpy as np

from sumo_cfs.planning import setup_kernels
from sumo_cfs.planning.cfs_dmpc import COS_MAX_TURN
from sumo_cfs.planning.geometry import directions_along, trail, unit
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Obstacle, Plan, PlanTable, neighbour_arrays, resample
from sumo_cfs.planning.reference import Path

H = 20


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
        back, trailed, extra = trail(ahead, heading[:M], _reach_numpy(ahead, T_s, time_gap))
        obs = np.concatenate([ahead - back, obs[M:]])
        heading = np.concatenate([trailed, heading[M:]])
        half_l = np.concatenate([half_l[:M] + extra, np.repeat(half_l[M:], H, axis=1)])
    return obs, heading, half_l, half_w, active


def _plans(rng, M, curved):
    """M plans of H points: straight, curving, standing still or crawling, of varied scales."""
    out = np.empty((M, H, 2))
    for m in range(M):
        v = rng.choice([0.0, 1e-8, 0.3, 30.0]) * rng.uniform(0.5, 1.5)
        turn = rng.normal(0.0, 0.15) if curved else 0.0
        theta = rng.uniform(-np.pi, np.pi) + turn * np.arange(H)
        step = 0.1 * v * np.stack([np.cos(theta), np.sin(theta)], axis=1)
        out[m] = rng.normal(0, 10 ** rng.integers(0, 4), 2) + np.cumsum(step, axis=0)
    return out


def test_time_gap_reach_is_numpys_diff_and_hypot():
    rng = np.random.default_rng(0)
    for scale in (1e-6, 1.0, 1e3, 1e6):
        ahead = rng.normal(0, scale, (50, H, 2)) + rng.normal(0, 1e4, (50, 1, 2))
        out = np.empty((50, H))
        setup_kernels.time_gap_reach(ahead, 0.1, 1.3, out)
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
            setup_kernels.load_slots(obs_m, heading_m, half_l_m, half_w_m, p.l, p.w, obs,
                                     heading, half_l, half_w, active)
            got = obs, heading, half_l, half_w, active
            if time_gap > 0:
                reach = np.empty((M, H))
                setup_kernels.time_gap_reach(obs[:M], 0.1, time_gap, reach)
                setup_kernels.trail_slots(obs, heading, half_l, M, reach, COS_MAX_TURN, *outs)
                got = *outs, half_w, active
                straight = outs[0][:M] - (obs[:M] - reach[..., None] / 2 * heading[:M])
                turned += int((np.abs(straight) > 1e-6).any())
            for a, b in zip(got, want, strict=True):
                assert np.array_equal(a, b)
    assert turned  # some trails bent along their plans


def _obstacle(rng, k, length, t):
    pts = _plans(rng, 1, curved=True)[0][:length]
    t0 = t - rng.choice([0.0, 0.1, 0.2, 0.05, 0.3, -0.1, 2.5])
    return Obstacle(f"o{k}", Plan(pts, t0, 0.1), pts[0], float(rng.uniform(-3, 3)),
                    *([None, None] if k % 3 else [float(rng.uniform(1, 9)), 1.0]))


def test_plan_table_is_neighbour_arrays():
    rng = np.random.default_rng(2)
    p = PlannerParams(H=H)
    t = 12.3
    kinds = set()
    for trial in range(80):
        lengths = [H] * 8 if trial % 2 else list(rng.choice([1, 2, 5, H, H + 3], 8))
        obstacles = [_obstacle(rng, k, int(n), t) for k, n in enumerate(lengths)]
        if trial % 4 == 1:  # all the same whole shift: the whole-step formula for all
            obstacles = [Obstacle(o.id, Plan(o.plan.points, t - 0.2, 0.1), o.position, o.heading,
                                  o.l, o.w) for o in obstacles]
        table = PlanTable(t, [o.plan for o in obstacles], [o.heading for o in obstacles],
                          np.array([p.l if o.l is None else o.l for o in obstacles]),
                          np.array([p.w if o.w is None else o.w for o in obstacles]), H)
        for _ in range(5):
            cols = np.sort(rng.choice(8, int(rng.integers(0, 9)), replace=False))
            neigh = [obstacles[c] for c in cols]
            want = neighbour_arrays(t, neigh, p)
            for a, b in zip(table.arrays(cols), want, strict=True):
                assert a.shape == b.shape and np.array_equal(a, b)
            shifts = {(t - o.plan.t0) / 0.1 for o in neigh}
            kinds.add(("full" if all(len(o.plan.points) == H for o in neigh) else "mixed",
                       len(shifts) == 1))
        row = int(rng.integers(0, 8))  # a plan broadcast during the round
        new = Plan(_plans(rng, 1, True)[0][: int(rng.choice([H, H + 5]))], t, 0.1)
        table.set(row, new)
        obstacles[row] = Obstacle(obstacles[row].id, new, obstacles[row].position,
                                  obstacles[row].heading, obstacles[row].l, obstacles[row].w)
        cols = np.arange(8)
        for a, b in zip(table.arrays(cols), neighbour_arrays(t, obstacles, p), strict=True):
            assert np.array_equal(a, b)
    assert kinds == {("full", True), ("full", False), ("mixed", True), ("mixed", False)}


def test_resample_plan_is_resample():
    rng = np.random.default_rng(3)
    for K in (1, 2, 7, H, H + 4):
        pts = rng.normal(0, 50, (K, 2))
        for shift in (0.0, 1.0, 3.0, float(H - 1), float(H), -1.0, 0.5, 2.3, -0.7, 25.2, 1e-17):
            out = np.empty((H, 2))
            setup_kernels.resample_plan(pts, shift, H, out)
            assert np.array_equal(out, resample(pts, shift, H))


def _reference_numpy(path, x_c, v_des, T_s, H):
    s0, _ = path.project(x_c)
    return path.at(s0[0] + v_des * T_s * np.arange(H))[0]


def test_reference_line_is_project_then_at():
    rng = np.random.default_rng(4)
    for extend in (True, False):
        for n in (2, 3, 12):
            pts = np.cumsum(rng.normal(0, 20, (n, 2)), axis=0)
            path = Path(pts, extend=extend)
            for _ in range(30):
                x_c = pts[int(rng.integers(0, n))] + rng.normal(0, 30, 2)
                v = float(rng.choice([0.0, 5.0, 29.7, 300.0]))
                assert np.array_equal(path.reference(x_c, v, 0.1, H),
                                      _reference_numpy(path, x_c, v, 0.1, H))


def _nearest_numpy(dm, seen, K, ids):
    """The old tail of ``batch.neighbour_rows``."""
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
        setup_kernels.nearest_rows(dm, seen, K, np.argsort(np.array(ids)), out, count)
        want = _nearest_numpy(dm, seen, K, ids)
        for i in range(n):
            assert np.array_equal(out[i, : count[i]], want[i])
            if T > K:
                row = np.sort(dm[i])
                tied += int(np.isfinite(row[K - 1]) and K < T and row[K - 1] == row[K])
    assert tied  # the K-th distance shared, the list order deciding
