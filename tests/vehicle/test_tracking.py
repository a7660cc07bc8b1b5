"""Closed-loop tests of the low-level tracking controller and of ideal tracking."""

import math

import numpy as np
import pytest

from sumo_cfs.vehicle import (
    TrackingController,
    TrackingLimits,
    VehicleState,
    bicycle_step,
    ideal_tracking,
)

L = 2.7
T_R = 0.02
T_S = 0.1
LIM = TrackingLimits()


def simulate(plan, state, duration, plan_t0=0.0, ctl=None):
    """Bicycle + controller at T_r, no replanning; rows (t, x, y, theta, v, a, delta)."""
    ctl = ctl or TrackingController(wheelbase=L)
    rows, t = [], 0.0
    for _ in range(int(round(duration / T_R))):
        a, delta = ctl.control(state, plan, plan_t0, t, T_S)
        rows.append((t, state.x, state.y, state.theta, state.v, a, delta))
        state = bicycle_step(state, a, delta, T_R, L)
        t += T_R
    return np.array(rows)


def assert_within_limits(log):
    assert np.all(log[:, 5] >= LIM.a_min) and np.all(log[:, 5] <= LIM.a_max)
    assert np.all(np.abs(log[:, 6]) <= LIM.delta_max)


def test_limits_defaults():
    assert (LIM.a_min, LIM.a_max) == (-5.0, 5.0)
    assert LIM.delta_max == pytest.approx(math.pi / 4)


def test_straight_plan_lateral_offset_converges():
    tk = np.arange(80) * T_S
    plan = np.c_[20.0 * tk, np.zeros_like(tk)]
    log = simulate(plan, VehicleState(0.0, 0.5, 0.0, 20.0), 5.0)
    after = log[:, 0] >= 3.0
    assert np.max(np.abs(log[after, 2])) < 0.05
    assert np.all(np.abs(log[:, 2]) <= 0.5 + 1e-9)  # critically damped: no overshoot growth
    assert np.all(log[:, 2] > -0.01)  # no overshoot to the other side
    assert np.max(np.abs(log[after, 4] - 20.0)) < 0.05
    assert_within_limits(log)


def _lane_change_y(x):
    """Cosine 4 m lane change between x = 20 m and x = 80 m (3 s at 20 m/s)."""
    xi = np.clip((x - 20.0) / 60.0, 0.0, 1.0)
    return 2.0 * (1.0 - np.cos(np.pi * xi))


def _cross_track(log, xd, yd):
    return np.array([np.min(np.hypot(xd - px, yd - py)) for px, py in log[:, 1:3]])


def test_lane_change_tracking():
    tk = np.arange(80) * T_S
    x = 20.0 * tk
    plan = np.c_[x, _lane_change_y(x)]
    log = simulate(plan, VehicleState(0.0, 0.0, 0.0, 20.0), 6.0)
    xd = np.linspace(-10.0, 170.0, 180001)  # 1 mm resolution reference curve
    err = _cross_track(log, xd, _lane_change_y(xd))
    assert err.max() < 0.3
    assert err.mean() < 0.1
    # Measured with the default gains: max ~2.7e-3 m, mean ~4e-4 m; guard against regressions.
    assert err.max() < 0.02
    assert log[-1, 2] == pytest.approx(4.0, abs=0.02)
    assert_within_limits(log)


def test_lane_change_from_offset_start_with_heading_error():
    tk = np.arange(80) * T_S
    x = 20.0 * tk
    plan = np.c_[x, _lane_change_y(x)]
    log = simulate(plan, VehicleState(0.0, -0.3, math.radians(3.0), 18.0), 6.0)
    xd = np.linspace(-10.0, 170.0, 180001)
    err = _cross_track(log, xd, _lane_change_y(xd))
    assert err[log[:, 0] >= 3.0].max() < 0.05
    assert err.max() < 0.4
    assert_within_limits(log)


@pytest.mark.parametrize("ramp", [False, True])
def test_speed_change_tracked(ramp):
    tk = np.arange(80) * T_S
    if ramp:  # feasible plan: 2.5 m/s^2 ramp from 10 to 15 m/s
        v_plan = np.clip(10.0 + 2.5 * tk, 10.0, 15.0)
        x = np.concatenate(([0.0], np.cumsum(0.5 * (v_plan[:-1] + v_plan[1:]) * T_S)))
    else:  # step: the plan moves at 15 m/s right away
        v_plan = np.full_like(tk, 15.0)
        x = 15.0 * tk
    plan = np.c_[x, np.zeros_like(x)]
    log = simulate(plan, VehicleState(0.0, 0.0, 0.0, 10.0), 6.0)
    after = log[:, 0] >= 2.0
    assert np.max(np.abs(log[after, 4] - np.interp(log[after, 0], tk, v_plan))) < 0.5
    assert np.max(np.abs(log[:, 2])) < 1e-9
    assert_within_limits(log)


def test_circle_plan_tracked():
    R, v = 40.0, 12.0
    tk = np.arange(120) * T_S
    ang = v * tk / R
    plan = np.c_[R * np.sin(ang), R * (1.0 - np.cos(ang))]  # left turn from (0,0) heading +x
    log = simulate(plan, VehicleState(0.0, 0.0, 0.0, v), 10.0)
    radius_err = np.abs(np.hypot(log[:, 1], log[:, 2] - R) - R)
    assert radius_err.max() < 0.02
    assert np.max(np.abs(log[:, 4] - v)) < 0.05
    assert_within_limits(log)


def test_large_disturbance_saturates_within_limits_and_recovers():
    tk = np.arange(150) * T_S
    plan = np.c_[10.0 * tk, np.zeros_like(tk)]
    log = simulate(plan, VehicleState(0.0, 3.0, math.radians(40.0), 2.0), 12.0)
    assert_within_limits(log)
    assert np.max(np.abs(log[:, 6])) == pytest.approx(LIM.delta_max)  # steering saturated
    assert np.max(log[:, 5]) == pytest.approx(LIM.a_max)  # acceleration saturated
    assert np.max(np.abs(log[log[:, 0] >= 8.0, 2])) < 0.05
    assert np.max(np.abs(log[log[:, 0] >= 10.0, 4] - 10.0)) < 0.5


def test_standing_plan_brakes_with_straight_wheels():
    plan = np.tile([[5.0, 1.0]], (10, 1))
    ctl = TrackingController(wheelbase=L)
    a, delta = ctl(VehicleState(4.0, 1.0, 0.0, 3.0), plan, 0.0, 0.0, T_S)
    assert a == LIM.a_min and delta == 0.0
    a, delta = ctl.control(VehicleState(5.0, 1.0, 0.0, 0.0), plan, 0.0, 0.3, T_S)
    assert a == 0.0 and delta == 0.0


def test_steering_sign_and_bad_inputs():
    tk = np.arange(10) * T_S
    plan = np.c_[10.0 * tk, np.zeros_like(tk)]
    ctl = TrackingController(wheelbase=L)
    _, d_right_of_path = ctl(VehicleState(0.0, -1.0, 0.0, 10.0), plan, 0.0, 0.0, T_S)
    _, d_left_of_path = ctl(VehicleState(0.0, 1.0, 0.0, 10.0), plan, 0.0, 0.0, T_S)
    assert d_right_of_path > 0.0 > d_left_of_path
    assert d_right_of_path == pytest.approx(-d_left_of_path)
    with pytest.raises(ValueError):
        ctl(VehicleState(0.0, 0.0, 0.0, 1.0), np.zeros((1, 2)), 0.0, 0.0, T_S)
    with pytest.raises(ValueError):
        TrackingController(wheelbase=0.0)


# ----------------------------------------------------------------------------- ideal tracking


def _straight_plan(H=10, p0=(1.0, 2.0), vel=(3.0, -4.0)):
    k = np.arange(H)[:, None]
    return np.asarray(p0) + k * T_S * np.asarray(vel)


@pytest.mark.parametrize("frac", [0.0, 0.37, 1.0, 2.5, 8.99, 9.0, 12.25, -0.5])
def test_ideal_tracking_interpolation_and_extrapolation_exact(frac):
    plan = _straight_plan()
    t0 = 5.0
    s = ideal_tracking(plan, t0, t0 + frac * T_S, T_S, prev_theta=1.0)
    assert s.x == pytest.approx(1.0 + 3.0 * frac * T_S, abs=1e-12)
    assert s.y == pytest.approx(2.0 - 4.0 * frac * T_S, abs=1e-12)
    assert s.theta == pytest.approx(math.atan2(-4.0, 3.0), abs=1e-12)
    assert s.v == pytest.approx(5.0, abs=1e-12)


def test_ideal_tracking_keeps_heading_when_standing():
    plan = np.tile([[7.0, -3.0]], (10, 1))
    s = ideal_tracking(plan, 0.0, 0.35, T_S, prev_theta=2.2)
    assert (s.x, s.y, s.theta, s.v) == (7.0, -3.0, 2.2, 0.0)
    # Plan that comes to rest: beyond its end the vehicle stays put with the old heading.
    plan = np.vstack([_straight_plan(H=5, vel=(2.0, 0.0)), np.tile([[1.8, 2.0]], (3, 1))])
    s = ideal_tracking(plan, 0.0, 1.5, T_S, prev_theta=0.1)
    assert (s.x, s.y, s.theta, s.v) == pytest.approx((1.8, 2.0, 0.1, 0.0))


def test_ideal_tracking_creeping_backwards_keeps_heading():
    """Micro-steps backwards (2e-5 m/s, a plan held at a stop line) keep the heading; a plan
    really driving backwards (1 m/s) turns it, as before."""
    creep = np.array([[0.0, 10.0 - 2e-6 * h] for h in range(10)])
    assert ideal_tracking(creep, 0.0, 0.1, T_S, prev_theta=math.pi / 2).theta == math.pi / 2
    back = np.array([[0.0, 10.0 - 0.1 * h] for h in range(10)])
    assert ideal_tracking(back, 0.0, 0.1, T_S, prev_theta=math.pi / 2).theta \
        == pytest.approx(-math.pi / 2)
    # creep_speed inf (sim.reverse_keeps_heading): a car reverses at 1 m/s without turning round
    rev = ideal_tracking(back, 0.0, 0.1, T_S, prev_theta=math.pi / 2, creep_speed=math.inf)
    assert rev.theta == math.pi / 2 and rev.y == pytest.approx(9.9)


def test_ideal_tracking_curved_plan_heading_and_speed():
    R, v = 30.0, 10.0
    ang = v * np.arange(20) * T_S / R
    plan = np.c_[R * np.sin(ang), R * (1.0 - np.cos(ang))]
    s = ideal_tracking(plan, 0.0, 0.5, T_S)
    assert (s.x, s.y) == pytest.approx((plan[5, 0], plan[5, 1]), abs=1e-12)
    assert s.theta == pytest.approx(v * 0.5 / R, abs=1e-12)  # central difference is exact here
    assert s.v == pytest.approx(v, rel=1e-3)  # chord speed of a 1 m / 30 m arc
    # Half-way between samples: heading interpolates smoothly.
    s = ideal_tracking(plan, 0.0, 0.55, T_S)
    assert s.theta == pytest.approx(v * 0.55 / R, abs=1e-4)


def test_ideal_tracking_bad_plan():
    with pytest.raises(ValueError):
        ideal_tracking(np.zeros((1, 2)), 0.0, 0.1, T_S)
    with pytest.raises(ValueError):
        ideal_tracking(np.zeros((5, 3)), 0.0, 0.1, T_S)
