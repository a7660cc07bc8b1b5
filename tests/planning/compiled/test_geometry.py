"""The compiled geometry (planning/compiled/geometry.py) against the numpy code it replaces, bit
for bit: the signed distance's and separation's numpy paths (which still run for other shapes),
and below the numpy references of the headings along plans and of the trail."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from sumo_cfs.planning.geometry import (
    MAX_TURN,
    directions_along,
    separation,
    signed_distance,
    trail,
    unit,
)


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
def test_directions_along_is_the_numpy_formula_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    M, H = int(rng.integers(1, 7)), int(rng.integers(3, 25))
    steps = rng.normal(size=(M, H, 2)) * (rng.uniform(size=(M, H, 1)) > 0.4)  # stops
    plans = np.cumsum(steps, axis=1)
    fb = unit(rng.uniform(-3, 3, size=M))
    assert np.array_equal(directions_along(plans, fb), _directions_numpy(plans, fb))


def _trail_numpy(plans, heading, reach, max_turn=MAX_TURN):
    """:func:`~sumo_cfs.planning.geometry.trail` in numpy, the reference of its kernel."""
    lead, H = plans.shape[:-2], plans.shape[-2]
    pts = plans.reshape(-1, H, 2)
    n = len(pts)
    hd = heading.reshape(pts.shape)
    first = hd[:, 0]
    r = np.broadcast_to(reach, plans.shape[:-1]).reshape(n, H)
    step = pts[:, 1:] - pts[:, :-1]
    seg = np.hypot(step[..., 0], step[..., 1])
    far = r.max(axis=1) + 1.0  # a point far enough back: the interpolation extrapolates linearly
    sk = np.empty((n, H + 1))  # arc length along the plan from its first point, one point before
    sk[:, 0], sk[:, 1] = -far, 0.0
    np.cumsum(seg, axis=1, out=sk[:, 2:])
    s = sk[:, 1:]
    fp = np.empty((n, H + 1, 2))
    fp[:, 0], fp[:, 1:] = pts[:, 0] - far[:, None] * first, pts
    b = s - np.minimum(r, _straight_behind(step, hd, first, s, seg, max_turn))
    back = _interp_rows(b, sk, fp)
    chord = pts - back
    length = np.hypot(chord[..., 0], chord[..., 1])
    ok = length > 1e-9
    direction = np.where(ok[..., None], chord / np.where(ok, length, 1.0)[..., None],
                         heading.reshape(pts.shape))
    return ((chord / 2).reshape(lead + plans.shape[-2:]), direction.reshape(lead + plans.shape[-2:]),
            (length / 2).reshape(lead + plans.shape[-2:-1]))


def _interp_rows(x, xp, fp):
    """``np.interp(x[k], xp[k], fp[k, :, d])`` for every row k and coordinate d at once, with
    np.interp's own arithmetic (the same numbers to the bit): ``x`` (n, H), ``xp`` (n, K)
    non-decreasing, ``fp`` (n, K, 2)."""
    K = xp.shape[1]
    j = np.count_nonzero(xp[:, None, :] <= x[:, :, None], axis=2) - 1  # xp[j] <= x < xp[j + 1]
    at = np.minimum(np.maximum(j, 0), K - 1)
    lo = np.minimum(at, K - 2)
    rows = np.arange(len(x))[:, None]
    x0, x1, y0, y1 = xp[rows, lo], xp[rows, lo + 1], fp[rows, lo], fp[rows, lo + 1]
    inside = (j >= 0) & (j < K - 1) & (x0 != x)
    slope = (y1 - y0) / np.where(inside, x1 - x0, 1.0)[..., None]
    val = slope * (x - x0)[..., None] + y0
    if np.isnan(val).any():  # np.interp's second try, from the segment's other end
        alt = slope * (x - x1)[..., None] + y1
        alt = np.where(np.isnan(alt) & (y0 == y1), y0, alt)
        val = np.where(np.isnan(val), alt, val)
    out = np.where(inside[..., None], val, fp[rows, at])  # before xp[0], at a knot, from xp[-1] on
    return np.where(np.isnan(x)[..., None], x[..., None], out) if np.isnan(x).any() else out


def _straight_behind(step, hd, first, s, seg, max_turn):
    """Per point of each plan (n, H) with segments ``step`` (n, H - 1, 2) of lengths ``seg``,
    arc lengths ``s`` and headings ``hd``, the arc length [m] behind it over which the plan (and,
    before its first point, ``first`` (n, 2)) stays within ``max_turn`` of its heading; inf where
    it does all the way."""
    ok = seg > 1e-9
    d = np.where(ok[..., None], step / np.where(ok, seg, 1.0)[..., None], 0.0)
    c = np.cos(max_turn)
    index, earlier = _behind(hd.shape[1])
    bad = ((hd @ d.transpose(0, 2, 1)) < c) & ok[:, None, :] & earlier
    last = np.where(bad, index, -1).max(axis=2)  # (n, H) last turning segment
    limit = np.where(last >= 0, s - s[np.arange(len(s))[:, None], np.maximum(last, 0) + 1], s)
    return np.where((last < 0) & ((hd @ first[:, :, None])[..., 0] >= c), np.inf, limit)


@lru_cache(maxsize=8)
def _behind(n: int):
    """The segment indices 0..n-2 of a plan of ``n`` points and, per point (n, n-1), whether
    each segment lies behind it."""
    index = np.arange(n - 1)
    return index, index[None, :] < np.arange(n)[:, None]


def test_trail_kernel_is_the_numpy_trail_bit_for_bit():
    """Straight, curved, turning and standing plans (zero-length segments), reach 0 to past the
    plan's start: the compiled trail gives numpy's numbers to the bit."""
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
    want = _trail_numpy(plans.reshape(4, 10, H, 2), heading.reshape(4, 10, H, 2),
                       reach.reshape(4, 10, H))
    for g, w in zip(got, want, strict=True):
        assert g.shape == w.shape and np.array_equal(g, w)
    one = trail(plans[:1], heading[:1], np.float64(3.0))  # a scalar reach, broadcast
    assert all(np.array_equal(g, w) for g, w in
               zip(one, _trail_numpy(plans[:1], heading[:1], np.float64(3.0)), strict=True))
