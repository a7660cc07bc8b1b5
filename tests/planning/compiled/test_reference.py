"""The compiled reference paths (planning/compiled/reference.py) against the numpy code they replace,
bit for bit: projections on a path and points along it, the straight reference and the road
corridor's rows (the deadlock test's numbers: ``tests/planning/test_plans_reference.py``)."""

from __future__ import annotations

import numpy as np
import pytest

from sumo_cfs.planning.reference import Path, Route

H = 20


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


def _reference_numpy(path, x_c, v_des, T_s, H):
    s0, _ = _project_numpy(path, x_c)
    return _at_numpy(path, s0[0] + v_des * T_s * np.arange(H))[0]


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


def _road_rows_numpy(route, x_k, origin):
    s, _ = _project_numpy(route.path, x_k)
    lo, hi = route.bounds_at(s)
    foot, tangent = _at_numpy(route.path, s)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    c = np.einsum("hd,hd->h", normal, foot - origin)
    return normal, c + lo, c + hi


def _route(rng, profile):
    """A winding polyline with a corridor, constant or varying along it (with a step: a repeated
    arc length)."""
    turn = np.cumsum(rng.normal(scale=0.4, size=8))
    pts = np.concatenate([[[0.0, 0.0]], np.cumsum(
        np.stack([np.cos(turn), np.sin(turn)], axis=1) * rng.uniform(2, 30, size=(8, 1)), axis=0)])
    path = Path(pts, extend=bool(rng.integers(2)))
    lo, hi = -rng.uniform(0, 3), rng.uniform(0, 3)
    if not profile:
        return Route(path, lateral_bounds=(lo, hi))
    grid = np.sort(rng.uniform(0, path.length, size=6))
    grid[3] = grid[2]
    return Route(path, lateral_bounds=(lo, hi), bounds_profile=(
        grid, -rng.uniform(0, 3, size=6), rng.uniform(0, 3, size=6)))


def test_road_rows_are_the_numpy_rows_bit_for_bit():
    """Corridors constant and interpolated, points on, beside, before and past the path."""
    rng = np.random.default_rng(5)
    seen = {"profile": 0, "before": 0, "past": 0}
    for k in range(300):
        route = _route(rng, profile=k % 2 == 1)
        length = route.path.length
        s = rng.uniform(-0.3, 1.3) * length + np.cumsum(rng.uniform(0, 3, size=20))
        foot, tangent = route.path.at(np.clip(s, 0, length))
        x_k = foot + rng.normal(scale=2.0, size=(20, 2))
        if k % 7 == 0:  # some points exactly on knots of the corridor profile
            x_k = route.path.at(np.full(20, length / 2))[0]
        origin = x_k[0] + rng.normal(size=2)
        got, want = route.corridor_rows(x_k, origin), _road_rows_numpy(route, x_k, origin)
        for a, b in zip(got, want, strict=True):
            assert np.array_equal(a, b)
        seen["profile"] += route.bounds_profile is not None
        seen["before"] += bool(np.any(s < 0))
        seen["past"] += bool(np.any(s > length))
    assert all(v > 20 for v in seen.values()), seen
