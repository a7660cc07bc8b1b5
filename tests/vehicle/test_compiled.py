"""The compiled pursuit and bicycle kernels give bit for bit what the numpy column code they
replaced gives (kept here as the reference), on varied fleets and on the edge cases."""

import math

import numpy as np
import pytest

from sumo_cfs.vehicle.compiled import remainder, sumo_poses
from sumo_cfs.vehicle.model import bicycle_steps, each
from sumo_cfs.vehicle.pursuit import PursuitController

from .test_batch import fleet

L, T_R, T_S = 2.7, 0.1, 0.1


def _clip(u, lo, hi):
    u = np.where(lo > u, lo, u)
    return np.where(hi < u, hi, u)


def _sinc(u):
    u2 = u * u
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(u) < 1e-4, 1.0 - u2 / 6.0 + u2 * u2 / 120.0, each(math.sin, u) / u)


def control_all_numpy(ctrl: PursuitController, x, y, theta, v, plans, plan_t0, t, T_s):
    la, lim = ctrl.lookahead, ctrl.limits
    tau = (t - plan_t0 + la) / T_s
    size = np.array([len(p) for p in plans], dtype=int)
    k = np.minimum(np.maximum(np.floor(tau), 0), size - 2).astype(int)
    pts = np.concatenate(plans) if len(plans) else np.zeros((0, 2))
    row = np.cumsum(size) - size + k
    target = pts[row] + (tau - k)[:, None] * (pts[row + 1] - pts[row])
    dx, dy = target[:, 0] - x, target[:, 1] - y
    D = each(math.hypot, dx, dy)
    alpha = each(math.remainder, each(math.atan2, dy, dx) - theta, np.full(len(D), math.tau))
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = each(math.atan, ctrl.wheelbase * 2.0 * each(math.sin, alpha) / D)
    a = 2.0 * (D * each(math.cos, alpha) - v * la) / la**2
    here = D < 1e-9
    a = np.where(here, -v / la, a)
    delta = np.where(here, 0.0, _clip(delta, -lim.delta_max, lim.delta_max))
    return _clip(a, lim.a_min, lim.a_max), delta


def bicycle_steps_numpy(x, y, theta, v, a, delta, T_r, L):
    v0 = np.where(v < 0.0, 0.0, v)
    v1 = v0 + a * T_r
    stops = v1 < 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        L_stop = np.where(v0 > 0.0, -v0 * v0 / (2.0 * a), 0.0)
    L_r = np.where(stops, L_stop, v0 * T_r + 0.5 * a * T_r * T_r)
    v1 = np.where(stops, 0.0, v1)
    L_r = np.where(L_r < 0.0, 0.0, L_r)
    kappa = each(math.tan, delta) / L
    phi = kappa * L_r
    mid = theta + 0.5 * phi
    chord = L_r * _sinc(0.5 * phi)
    return (x + chord * each(math.cos, mid), y + chord * each(math.sin, mid),
            each(math.remainder, theta + phi, np.full(len(phi), 2.0 * math.pi)), v1)


def same(a, b) -> bool:
    """Equal bit for bit (the sign of zero too, NaN where NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and bool(np.all((a.view(np.int64) == b.view(np.int64))
                                              | (np.isnan(a) & np.isnan(b))))


@pytest.mark.parametrize("seed", range(6))
def test_pursuit_and_bicycle_kernels_equal_the_numpy_columns(seed):
    rng = np.random.default_rng(seed)
    n = 500
    x, y, theta, v, plans, t0 = fleet(rng, n)
    for la, t in ((2 * T_R, 0.0), (0.04, 0.3), (0.5, -1.0)):
        ctrl = PursuitController(wheelbase=L, lookahead=la)
        a, delta = ctrl.control_all(x, y, theta, v, plans, t0, t, T_S)
        ra, rd = control_all_numpy(ctrl, x, y, theta, v, plans, t0, t, T_S)
        assert same(a, ra) and same(delta, rd)
        # the branches: standing on the target, both saturations, inside the limits
        assert (a == -5.0).any() and (a == 5.0).any() and (abs(a) < 5.0).any()
        assert (abs(delta) == ctrl.limits.delta_max).any() and (delta == 0.0).any()
        for T_r in (0.0, T_R, 1.0):
            got = bicycle_steps(x, y, theta, v, a, delta, T_r, L)
            want = bicycle_steps_numpy(x, y, theta, v, a, delta, T_r, L)
            assert all(same(g, w) for g, w in zip(got, want, strict=True))
        assert (got[3] == 0.0).any() and (got[3] > 0.0).any()  # stopping inside the step, not


def test_bicycle_kernel_edge_cases_equal_the_numpy_columns():
    """Stopping inside the step, no acceleration, tiny and large curvature, -0.0 and NaN."""
    a = np.array([-5.0, -50.0, 0.0, 0.0, 2.0, 1.0, -0.0, 3.0, 0.0, -1.0])
    delta = np.array([0.0, 0.3, 1e-9, -1e-6, 0.7, -1.5, 0.0, -0.0, 0.2, 1e-5])
    v = np.array([0.2, 3.0, 10.0, 0.0, -2.0, 30.0, -0.0, 0.0, math.nan, -0.0])
    x, y = np.linspace(-3, 3, len(a)), np.linspace(5, -5, len(a))
    theta = np.array([math.pi, -math.pi, 3.1, -3.1, 0.0, 1.0, -0.0, 2.0, 0.5, -2.0])
    for T_r in (0.0, 0.02, 1.0):
        got = bicycle_steps(x, y, theta, v, a, delta, T_r, L)
        want = bicycle_steps_numpy(x, y, theta, v, a, delta, T_r, L)
        assert all(same(g, w) for g, w in zip(got, want, strict=True)), T_r


def test_remainder_is_pythons():
    rng = np.random.default_rng(3)
    xs = np.concatenate([rng.normal(0, 1, 20000) * 10.0 ** rng.integers(-8, 8, 20000),
                         np.arange(-20, 21) * math.pi, [0.0, -0.0, 5e-324, 1e300, math.nan]])
    for y in (2.0 * math.pi, 1.0, 0.3):
        got = np.array([remainder(x, y) for x in xs.tolist()])
        want = np.array([math.remainder(x, y) for x in xs.tolist()])
        assert same(got, want), y
    assert math.isnan(remainder(math.inf, 1.0))


def sumo_poses_python(x, y, theta, half):
    """The session's per-vehicle ``_move`` arithmetic (the reference of :func:`sumo_poses`)."""
    out = []
    for xc, yc, th, h in zip(x.tolist(), y.tolist(), theta.tolist(), half.tolist(), strict=True):
        angle = (90.0 - math.degrees(th)) % 360.0
        out.append((xc + h * math.cos(th), yc + h * math.sin(th), 0.0 if angle >= 360.0 else angle))
    return tuple(np.array(c, dtype=float) for c in zip(*out, strict=True))


def test_sumo_poses_equal_python_per_vehicle() -> None:
    """Front bumpers and SUMO angles bit for bit as Python's math and float % give them, on random
    headings of any sign and size and on the edges: a heading whose angle wraps to exactly 360
    (then 0), 90 degrees, +-0, +-pi, NaN (an infinite heading: Python's math.cos raises)."""
    rng = np.random.default_rng(11)
    wrap = math.radians(90.0) * (1.0 + 1e-16)
    edge = [0.0, -0.0, math.pi / 2, np.nextafter(math.pi / 2, 4.0), wrap, math.pi, -math.pi,
            2 * math.pi, -2 * math.pi, 1e-300, -1e-300, 1e6, -1e6, math.nan]
    theta = np.concatenate([edge, rng.uniform(-10.0, 10.0, 3000), rng.normal(0.0, 1e-12, 200),
                            math.pi / 2 + rng.normal(0.0, 1e-15, 200)])
    n = len(theta)
    x, y = rng.uniform(-1e4, 1e4, n), rng.uniform(-1e4, 1e4, n)
    half = rng.choice([1.9, 2.5, 0.5 * 4.6, 6.0], n)
    ref = sumo_poses_python(x, y, theta, half)
    assert np.any((90.0 - np.degrees(theta)) % 360.0 >= 360.0)  # the wrap to 0 is exercised
    for cols in ((x, y, theta), tuple(np.column_stack([x, y, theta]).T)):  # contiguous, strided
        out = np.empty(n), np.empty(n), np.empty(n)
        sumo_poses(*cols, half, *out)
        for got, want in zip(out, ref, strict=True):
            assert np.array_equal(got, want, equal_nan=True)
            assert np.array_equal(np.signbit(got), np.signbit(want))
