"""The pursuit controller on the kinematic bicycle model."""

import math

import numpy as np

from sumo_cfs.vehicle.model import VehicleState, bicycle_step
from sumo_cfs.vehicle.pursuit import PursuitController

L, T_R, T_S = 2.7, 0.02, 0.1


def drive(plan_at, state, seconds, ctrl=None):
    """Replan every T_r with ``plan_at(t, state)`` and step the bicycle under the controller."""
    ctrl = ctrl or PursuitController(wheelbase=L)
    out, inputs = [state], []
    for k in range(int(round(seconds / T_R))):
        t = k * T_R
        a, delta = ctrl.control(state, plan_at(t, state), t, t, T_S)
        inputs.append((a, delta))
        state = bicycle_step(state, a, delta, T_R, L)
        out.append(state)
    return out, np.array(inputs)


def straight(v, y=0.0):
    def plan_at(t, state):
        # a plan that starts at the vehicle's current x on the line y, as a replanning would
        return np.stack([state.x + v * T_S * np.arange(20), np.full(20, y)], axis=1)
    return plan_at


def test_follows_a_constant_speed_straight_plan_exactly():
    states, inputs = drive(straight(20.0), VehicleState(0, 0, 0, 20.0), 2.0)
    assert np.allclose(inputs, 0.0, atol=1e-9)
    assert abs(states[-1].x - 40.0) < 1e-6 and abs(states[-1].y) < 1e-9


def test_converges_to_the_plan_from_a_lateral_offset_within_limits():
    states, inputs = drive(straight(20.0), VehicleState(0, 0.5, 0, 20.0), 3.0)
    assert max(abs(s.y) for s in states[100:]) < 0.05  # within 2 s
    assert np.all(np.abs(inputs[:, 0]) <= 5.0) and np.all(np.abs(inputs[:, 1]) <= math.radians(45))


def test_tracks_a_timed_lane_change():
    """A 4 m lane change over 1.5 s at 20 m/s, sampled in time: position error stays small."""
    def y_of(x):
        u = np.clip(x / 30.0, 0.0, 1.0)
        return 4.0 * (10 * u**3 - 15 * u**4 + 6 * u**5)

    def plan_at(t, state):
        xs = 20.0 * (t + T_S * np.arange(20))
        return np.stack([xs, y_of(xs)], axis=1)

    states, _ = drive(plan_at, VehicleState(0, 0, 0, 20.0), 3.0)
    err = [abs(s.y - y_of(s.x)) for s in states]
    assert max(err) < 0.2 and np.mean(err) < 0.05
    assert abs(states[-1].y - 4.0) < 0.05


def test_speed_change_within_the_acceleration_limit():
    def plan_at(t, state):  # the plan asks for 15 m/s at once
        return np.stack([state.x + 15.0 * T_S * np.arange(20), np.zeros(20)], axis=1)

    states, inputs = drive(plan_at, VehicleState(0, 0, 0, 10.0), 2.0)
    assert np.all(inputs[:, 0] <= 5.0 + 1e-12)
    assert abs(states[-1].v - 15.0) < 0.5


def test_stops_on_a_standing_plan():
    def plan_at(t, state):
        return np.repeat([[state.x, state.y]], 20, axis=0)

    states, _ = drive(plan_at, VehicleState(0, 0, 0, 10.0), 3.0)
    assert states[-1].v < 1e-9 and states[-1].x < 10.01  # braked at 5 m/s^2: 10 m
