"""The controller and the bicycle model over many vehicles at once give bit for bit what the scalar
code (kept here as the reference: the package has only the column version) gives one at a time."""

import math

import numpy as np
import pytest

from sumo_cfs.vehicle.model import VehicleState, bicycle_steps
from sumo_cfs.vehicle.pursuit import PursuitController

L, T_R, T_S = 2.7, 0.1, 0.1
LIMITS = (-5.0, 5.0, math.radians(45.0))


def scalar_sinc(u: float) -> float:
    if abs(u) < 1e-4:
        u2 = u * u
        return 1.0 - u2 / 6.0 + u2 * u2 / 120.0
    return math.sin(u) / u


def scalar_bicycle(st: VehicleState, a: float, delta: float, T_r: float, wb: float) -> VehicleState:
    v0 = max(st.v, 0.0)
    v1 = v0 + a * T_r
    if v1 < 0.0:
        L_r = -v0 * v0 / (2.0 * a) if v0 > 0.0 else 0.0
        v1 = 0.0
    else:
        L_r = v0 * T_r + 0.5 * a * T_r * T_r
    L_r = max(L_r, 0.0)
    kappa = math.tan(delta) / wb
    phi = kappa * L_r
    mid = st.theta + 0.5 * phi
    chord = L_r * scalar_sinc(0.5 * phi)
    return VehicleState(st.x + chord * math.cos(mid), st.y + chord * math.sin(mid),
                        math.remainder(st.theta + phi, 2.0 * math.pi), v1)


def scalar_pursuit(st: VehicleState, p: np.ndarray, plan_t0: float, t: float, T_s: float,
                   wb: float, la: float) -> tuple[float, float]:
    a_min, a_max, d_max = LIMITS
    tau = (t - plan_t0 + la) / T_s
    k = min(max(int(math.floor(tau)), 0), len(p) - 2)
    target = p[k] + (tau - k) * (p[k + 1] - p[k])
    dx, dy = target[0] - st.x, target[1] - st.y
    D = math.hypot(dx, dy)
    if D < 1e-9:
        return min(max(-st.v / la, a_min), a_max), 0.0
    alpha = math.remainder(math.atan2(dy, dx) - st.theta, math.tau)
    delta = math.atan(wb * 2.0 * math.sin(alpha) / D)
    a = 2.0 * (D * math.cos(alpha) - st.v * la) / la**2
    return min(max(a, a_min), a_max), min(max(delta, -d_max), d_max)


def fleet(rng: np.random.Generator, n: int):
    """Vehicles anywhere, at any heading and speed (some standing, some reversing in the input),
    with plans of a few lengths around them, some starting earlier than now, some standing."""
    x, y = rng.uniform(-500, 500, n), rng.uniform(-500, 500, n)
    theta = rng.uniform(-math.pi, math.pi, n)
    theta[:3] = (math.pi, -math.pi, 0.0)
    v = rng.choice([0.0, -1.0, 0.3, 8.0, 25.0], n) + rng.uniform(0, 1, n) * (rng.uniform(0, 1, n) < 0.5)
    plans, t0 = [], rng.choice([0.0, -0.1, -0.35, -5.0], n)
    for i in range(n):
        h = int(rng.choice([2, 5, 30]))
        step = rng.normal(0, 3, (h, 2)) * (rng.uniform() < 0.8)  # 20 %: a standing plan
        plans.append(np.array([x[i], y[i]]) + rng.normal(0, 0.5, 2) * (i % 4 != 0)
                     + np.cumsum(step, axis=0))
    return x, y, theta, v, plans, t0


@pytest.mark.parametrize("seed", range(5))
def test_pursuit_and_bicycle_over_columns_equal_the_scalar_code_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    n = 400
    x, y, theta, v, plans, t0 = fleet(rng, n)
    la = 2 * T_R
    ctrl = PursuitController(wheelbase=L, lookahead=la)
    a, delta = ctrl.control_all(x, y, theta, v, plans, t0, 0.0, T_S)
    nx, ny, nth, nv = bicycle_steps(x, y, theta, v, a, delta, T_R, L)
    for i in range(n):
        st = VehicleState(float(x[i]), float(y[i]), float(theta[i]), float(v[i]))
        ref_a, ref_d = scalar_pursuit(st, plans[i], float(t0[i]), 0.0, T_S, L, la)
        assert (a[i], delta[i]) == (ref_a, ref_d), i
        assert ctrl.control(st, plans[i], float(t0[i]), 0.0, T_S) == (ref_a, ref_d)
        ref = scalar_bicycle(st, ref_a, ref_d, T_R, L)
        assert (nx[i], ny[i], nth[i], nv[i]) == (ref.x, ref.y, ref.theta, ref.v), i


def test_bicycle_edge_cases_equal_the_scalar_code():
    """Stopping inside the step, no acceleration, tiny and large curvature, -0.0 and NaN."""
    a = np.array([-5.0, -50.0, 0.0, 0.0, 2.0, 1.0, -0.0, 3.0, 0.0])
    delta = np.array([0.0, 0.3, 1e-9, -1e-6, 0.7, -1.5, 0.0, -0.0, 0.2])
    v = np.array([0.2, 3.0, 10.0, 0.0, -2.0, 30.0, -0.0, 0.0, math.nan])
    x, y = np.linspace(-3, 3, len(a)), np.linspace(5, -5, len(a))
    theta = np.array([math.pi, -math.pi, 3.1, -3.1, 0.0, 1.0, -0.0, 2.0, 0.5])
    for T_r in (0.0, 0.02, 1.0):
        got = bicycle_steps(x, y, theta, v, a, delta, T_r, L)
        for i in range(len(a)):
            ref = scalar_bicycle(VehicleState(x[i], y[i], theta[i], v[i]), a[i], delta[i], T_r, L)
            want = (ref.x, ref.y, ref.theta, ref.v)
            assert all((g[i] == w and math.copysign(1, g[i]) == math.copysign(1, w))
                       or (math.isnan(g[i]) and math.isnan(w))
                       for g, w in zip(got, want, strict=True)), (i, T_r)


def test_one_bad_steering_angle_is_refused():
    ones = np.ones(3)
    with pytest.raises(ValueError, match="delta"):
        bicycle_steps(ones, ones, ones, ones, ones, np.array([0.1, math.pi / 2, 0.2]), T_R, L)


def test_no_vehicle_left_to_track_gives_empty_columns():
    """A step in which every controlled vehicle was handed back (a netgenerate spider run crashed
    on the empty float index before this)."""
    empty = np.zeros(0)
    a, delta = PursuitController(wheelbase=2.7).control_all(empty, empty, empty, empty, [], empty,
                                                            1.0, 0.1)
    assert a.shape == delta.shape == (0,)
