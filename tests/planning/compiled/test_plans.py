"""The one resampling of broadcast plans (planning/compiled/plans.py) against its numpy reference,
bit for bit: the three formulas, and which one each plan of a set takes (one formula for all when
all have the horizon's length, each its own otherwise)."""

from __future__ import annotations

import numpy as np
import pytest

from sumo_cfs.planning.geometry import unit
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import (
    Obstacle,
    Plan,
    PlanTable,
    neighbour_arrays,
    resample,
    resample_plans,
)

from .test_geometry import _directions_numpy

H = 20


def _interp_numpy(points, shift, H):
    K = points.shape[-2]
    shift = np.asarray(shift, dtype=float)
    idx = shift[..., None] + np.arange(H, dtype=float)
    lo = np.minimum(np.maximum(np.floor(idx), 0), K - 2).astype(int)
    frac = (idx - lo)[..., None]
    flat = points.reshape(-1, 2)
    base = (np.arange(flat.shape[0] // K) * K).reshape(lo.shape[:-1] + (1,))
    p0 = flat[base + lo]
    return p0 + frac * (flat[base + lo + 1] - p0)


def _whole_numpy(points, k, H):
    out = np.empty(points.shape[:-2] + (H, 2))
    out[..., : H - k, :] = points[..., k:, :]
    step = points[..., -1:, :] - points[..., -2:-1, :]
    out[..., H - k :, :] = points[..., -1:, :] + step * np.arange(1, k + 1)[:, None]
    return out


def _whole_shift(shift, H):
    return 0 <= round(shift) < H and shift == round(shift)


def _alone_numpy(points, shift, H):
    """One plan by its own formula: one point repeated, whole steps at the horizon's length and a
    whole shift, else interpolation."""
    if len(points) == 1:
        return np.repeat(points, H, axis=0)
    if len(points) == H and _whole_shift(shift, H):
        return _whole_numpy(points, int(round(shift)), H)
    return _interp_numpy(points, shift, H)


def _set_numpy(plans, t, H):
    """Plans resampled as one set: all of the horizon's length, whole steps when all shifts are
    the same whole number, else interpolation for all; otherwise each by its own formula."""
    shifts = [(t - pl.t0) / pl.T_s for pl in plans]
    if plans and all(len(pl.points) == H for pl in plans):
        if len(set(shifts)) == 1 and _whole_shift(shifts[0], H):
            return np.stack([_whole_numpy(pl.points, int(round(shifts[0])), H) for pl in plans])
        return np.stack([_interp_numpy(pl.points, s, H) for pl, s in zip(plans, shifts, strict=True)])
    return np.stack([_alone_numpy(pl.points, s, H) for pl, s in zip(plans, shifts, strict=True)]) \
        if plans else np.zeros((0, H, 2))


@pytest.mark.parametrize("seed", range(10))
def test_interpolation_is_the_numpy_formula_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    M, K = int(rng.integers(1, 7)), int(rng.integers(3, 25))
    plans = np.cumsum(rng.normal(size=(M, K, 2)), axis=1)
    shifts = rng.uniform(-2.0, K + 3.0, size=M)
    assert np.array_equal(resample(plans, shifts, K + 2), _interp_numpy(plans, shifts, K + 2))
    assert np.array_equal(resample(plans[0], 1.37, K), _interp_numpy(plans[0], 1.37, K))


@pytest.mark.parametrize("k", [0, 1, 3, 19])
def test_whole_step_resampling_is_the_numpy_formula_bit_for_bit(k):
    plans = np.cumsum(np.random.default_rng(k).normal(size=(4, 20, 2)) * 7, axis=1)
    assert np.array_equal(resample(plans, np.full(4, float(k)), 20), _whole_numpy(plans, k, 20))
    assert np.array_equal(resample(plans[1], k, 20), _whole_numpy(plans[1], k, 20))
    shifts = np.full(4, float(k))
    shifts[1] += 0.5  # one shift not the others': interpolation for all
    assert np.array_equal(resample(plans, shifts, 20), _interp_numpy(plans, shifts, 20))


def test_a_plan_alone_is_the_numpy_formula():
    rng = np.random.default_rng(3)
    for K in (1, 2, 7, H, H + 4):
        pts = rng.normal(0, 50, (K, 2))
        for shift in (0.0, 1.0, 3.0, float(H - 1), float(H), -1.0, 0.5, 2.3, -0.7, 25.2, 1e-17):
            want = _alone_numpy(pts, shift, H)
            assert np.array_equal(resample(pts, shift, H), want)
            assert np.array_equal(Plan(pts, 0.0, 1.0).at(shift, H), want)
            assert np.array_equal(resample(pts[None], np.array([shift]), H)[0], want)  # a table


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


def _obstacle(rng, k, length, t):
    pts = _plans(rng, 1, curved=True)[0][:length]
    t0 = t - rng.choice([0.0, 0.1, 0.2, 0.05, 0.3, -0.1, 2.5])
    return Obstacle(f"o{k}", Plan(pts, t0, 0.1), pts[0], float(rng.uniform(-3, 3)),
                    *([None, None] if k % 3 else [float(rng.uniform(1, 9)), 1.0]))


def test_a_set_of_plans_takes_one_formula():
    """resample_plans, the plan table's neighbour sets (with their headings, before and after a
    row's plan is replaced) and neighbour_arrays against the numpy reference."""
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
        half_l = np.array([p.l if o.l is None else o.l for o in obstacles])
        half_w = np.array([p.w if o.w is None else o.w for o in obstacles])
        table = PlanTable(t, [o.plan for o in obstacles], [o.heading for o in obstacles],
                          half_l, half_w, H)
        for _ in range(5):
            cols = np.sort(rng.choice(8, int(rng.integers(0, 9)), replace=False))
            neigh = [obstacles[c] for c in cols]
            obs = _set_numpy([o.plan for o in neigh], t, H)
            want = (obs, _directions_numpy(obs, unit([o.heading for o in neigh])) if len(neigh)
                    else obs, half_l[cols], half_w[cols])
            assert np.array_equal(resample_plans([o.plan for o in neigh], t, H), obs)
            for got in (table.arrays(cols), neighbour_arrays(t, neigh, p)):
                for a, b in zip(got, want, strict=True):
                    assert a.shape == b.shape and np.array_equal(a, b)
            shifts = {(t - o.plan.t0) / 0.1 for o in neigh}
            kinds.add(("full" if all(len(o.plan.points) == H for o in neigh) else "mixed",
                       len(shifts) == 1))
        row = int(rng.integers(0, 8))  # a plan broadcast during the round
        new = Plan(_plans(rng, 1, True)[0][: int(rng.choice([H, H + 5]))], t, 0.1)
        table.set(row, new)
        obstacles[row] = Obstacle(obstacles[row].id, new, obstacles[row].position,
                                  obstacles[row].heading, obstacles[row].l, obstacles[row].w)
        obs = _set_numpy([o.plan for o in obstacles], t, H)
        assert np.array_equal(table.arrays(np.arange(8))[0], obs)
    assert kinds == {("full", True), ("full", False), ("mixed", True), ("mixed", False)}
