"""Tests of the closed-form kinematic bicycle step."""

import dataclasses
import math

import numpy as np
import pytest

from sumo_cfs.vehicle import VehicleState, bicycle_step
from sumo_cfs.vehicle.model import states_of

L = 2.7


def test_state_is_frozen():
    s = VehicleState(0.0, 0.0, 0.0, 1.0)
    with pytest.raises(AttributeError):
        s.x = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("theta", [0.0, 0.3, -2.0, math.pi])
def test_straight_line_exact(theta):
    s0 = VehicleState(1.0, -2.0, theta, 10.0)
    a, T = 1.5, 0.5
    s1 = bicycle_step(s0, a, 0.0, T, L)
    dist = 10.0 * T + 0.5 * a * T * T
    assert s1.x == pytest.approx(1.0 + dist * math.cos(theta), abs=1e-12)
    assert s1.y == pytest.approx(-2.0 + dist * math.sin(theta), abs=1e-12)
    assert math.remainder(s1.theta - theta, 2 * math.pi) == pytest.approx(0.0, abs=1e-15)
    assert s1.v == pytest.approx(10.0 + a * T, abs=1e-12)


def test_matches_paper_formula_for_finite_curvature():
    s0 = VehicleState(3.0, 4.0, 0.7, 8.0)
    a, delta, T = -1.0, 0.2, 0.3
    s1 = bicycle_step(s0, a, delta, T, L)
    L_r = 8.0 * T + 0.5 * a * T * T
    k = math.tan(delta) / L
    assert s1.x == pytest.approx(3.0 + (math.sin(0.7 + k * L_r) - math.sin(0.7)) / k, abs=1e-12)
    assert s1.y == pytest.approx(4.0 + (math.cos(0.7) - math.cos(0.7 + k * L_r)) / k, abs=1e-12)
    assert s1.theta == pytest.approx(0.7 + k * L_r, abs=1e-12)
    assert s1.v == pytest.approx(8.0 + a * T, abs=1e-12)


@pytest.mark.parametrize("delta", [0.3, -0.5, 0.7])
def test_constant_curvature_stays_on_circle(delta):
    R = L / math.tan(delta)  # signed: > 0 turns left
    s = VehicleState(5.0, -1.0, 0.4, 6.0)
    cx, cy = s.x - R * math.sin(s.theta), s.y + R * math.cos(s.theta)
    travelled, theta0 = 0.0, s.theta
    rng = np.random.default_rng(0)
    for _ in range(2000):
        a = float(rng.uniform(-1.0, 1.0)) if s.v > 2.0 else 1.0
        v_prev = s.v
        s = bicycle_step(s, a, delta, 0.02, L)
        travelled += 0.5 * (v_prev + s.v) * 0.02
        assert math.hypot(s.x - cx, s.y - cy) == pytest.approx(abs(R), abs=1e-9)
    expected = math.remainder(theta0 + travelled / R - s.theta, 2 * math.pi)
    assert expected == pytest.approx(0.0, abs=1e-9)
    assert -math.pi <= s.theta <= math.pi


@pytest.mark.parametrize("theta", [0.0, 1.0, -2.5])
def test_tiny_curvature_continuous_with_straight(theta):
    s0 = VehicleState(100.0, 50.0, theta, 30.0)
    for T in (0.02, 0.1, 1.0):
        s_straight = bicycle_step(s0, 2.0, 0.0, T, L)
        for d in (1e-12, -1e-12):
            s_tiny = bicycle_step(s0, 2.0, d, T, L)
            assert abs(s_tiny.x - s_straight.x) < 1e-9
            assert abs(s_tiny.y - s_straight.y) < 1e-9
            assert abs(s_tiny.theta - s_straight.theta) < 1e-9
            assert s_tiny.v == s_straight.v


@pytest.mark.parametrize("delta", [1e-12, -1e-9, 1e-7, 1e-5])
def test_tiny_curvature_keeps_relative_accuracy(delta):
    # Lateral offset of an arc is kappa L_r^2 / 2 (1 - (kappa L_r)^2 / 12 + ...): no cancellation.
    s1 = bicycle_step(VehicleState(0.0, 0.0, 0.0, 10.0), 0.0, delta, 1.0, L)
    k = math.tan(delta) / L
    assert s1.y == pytest.approx(k * 100.0 / 2 * (1 - (k * 10.0) ** 2 / 12), rel=1e-12)
    assert s1.x == pytest.approx(10.0 * (1 - (k * 10.0) ** 2 / 6), rel=1e-15)


def test_stopping_inside_step():
    s0 = VehicleState(0.0, 0.0, 0.0, 1.0)
    s1 = bicycle_step(s0, -5.0, 0.0, 1.0, L)
    assert s1.v == 0.0
    assert s1.x == pytest.approx(1.0**2 / (2 * 5.0), abs=1e-12)
    s2 = bicycle_step(s1, -5.0, 0.3, 1.0, L)
    assert (s2.x, s2.y, s2.v) == (s1.x, s1.y, 0.0)


@pytest.mark.parametrize("T", [0.02, 0.3, 2.0])
def test_braking_straight_stops_at_stopping_distance(T):
    rng = np.random.default_rng(1)
    for _ in range(300):
        theta = float(rng.uniform(-math.pi, math.pi))
        v0, a = float(rng.uniform(0.0, 20.0)), float(rng.uniform(-5.0, -0.1))
        s = VehicleState(0.0, 0.0, theta, v0)
        for _ in range(int(np.ceil(v0 / -a / T)) + 3):
            s_new = bicycle_step(s, a, 0.0, T, L)
            assert 0.0 <= s_new.v <= s.v
            step_along = (s_new.x - s.x) * math.cos(theta) + (s_new.y - s.y) * math.sin(theta)
            assert step_along >= -1e-12  # never backwards
            s = s_new
        assert s.v == 0.0
        assert math.hypot(s.x, s.y) == pytest.approx(v0**2 / (2 * -a), rel=1e-9, abs=1e-12)


def test_braking_while_turning_never_reverses():
    rng = np.random.default_rng(2)
    for _ in range(300):
        s = VehicleState(0.0, 0.0, float(rng.uniform(-3, 3)), float(rng.uniform(0.0, 10.0)))
        a, delta = float(rng.uniform(-5.0, 0.0)), float(rng.uniform(-0.7, 0.7))
        for _ in range(200):
            s_new = bicycle_step(s, a, delta, 0.02, L)
            assert 0.0 <= s_new.v <= s.v
            # Each small step moves forward along the current heading (or not at all).
            step_along = (s_new.x - s.x) * math.cos(s.theta) + (s_new.y - s.y) * math.sin(s.theta)
            assert step_along >= -1e-12
            s = s_new


def test_negative_input_speed_is_treated_as_zero():
    s1 = bicycle_step(VehicleState(0.0, 0.0, 0.0, -3.0), -1.0, 0.0, 1.0, L)
    assert (s1.x, s1.y, s1.v) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("kwargs", [{"T_r": -0.1}, {"L": 0.0}, {"delta": math.pi / 2}, {"delta": -2.0}])
def test_invalid_arguments(kwargs):
    args = {"a": 0.0, "delta": 0.0, "T_r": 0.1, "L": L} | kwargs
    with pytest.raises(ValueError):
        bicycle_step(VehicleState(0.0, 0.0, 0.0, 1.0), **args)


def test_states_of_makes_the_constructors_objects():
    """states_of's fast objects equal, hash, print, replace and stay frozen like VehicleState's."""
    cols = ([0.5, -1.0], [2.0, 3.25], [0.1, -math.pi], [4.0, 0.0])
    fast, ref = states_of(*cols), list(map(VehicleState, *cols))
    assert fast == ref and [hash(s) for s in fast] == [hash(s) for s in ref]
    assert [repr(s) for s in fast] == [repr(s) for s in ref]
    assert [vars(s) for s in fast] == [vars(s) for s in ref] and type(fast[0]) is VehicleState
    assert dataclasses.replace(fast[0], x=9.0) == VehicleState(9.0, 2.0, 0.1, 4.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fast[0].x = 1.0  # type: ignore[misc]
