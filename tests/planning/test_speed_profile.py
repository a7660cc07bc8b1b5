"""The speed profile along a reference path: lane limits, the curvature cap, braking ahead, and
``x_ref`` spaced by the profile's speed (capped by the current, possibly raised, ``v_des``)."""

import math

import numpy as np
import pytest

from sumo_cfs.planning.reference import Path, Route, speed_profile


def bend(radius: float = 20.0) -> tuple[np.ndarray, np.ndarray]:
    """300 m straight, a quarter circle of ``radius`` to the left, 300 m straight north; the arc's
    points are 1 m apart."""
    n = int(math.ceil(radius * math.pi / 2))
    arc = [(radius * math.sin(a), radius - radius * math.cos(a))
           for a in np.linspace(0, math.pi / 2, n + 1)]
    pts = np.array([(-300.0, 0.0), *arc, (radius, radius + 300.0)])
    return pts, np.full(len(pts) - 1, 30.0)


def test_the_profile_caps_lateral_acceleration_in_a_bend_and_brakes_before_it():
    pts, limits = bend(20.0)
    path = Path(pts)
    grid, v = speed_profile(path, limits, a_lat_max=3.0, decel=2.0)
    assert grid[0] == 0.0 and grid[-1] == pytest.approx(path.length)
    assert np.all(np.diff(grid) <= 1.0 + 1e-9)
    mid = 300.0 + 20.0 * math.pi / 4
    assert np.interp(mid, grid, v) == pytest.approx(math.sqrt(3.0 * 20.0), rel=0.02)
    assert v[0] == pytest.approx(30.0) and v[-1] == pytest.approx(30.0)
    # the ramp down: never more than 2 m/s^2 at the profile's speed
    assert np.min(np.diff(v**2) / np.diff(grid)) >= -2 * 2.0 - 1e-9
    # braking from 30 to sqrt(60) m/s at 2 m/s^2 takes (900 - 60) / 4 = 210 m
    assert np.interp(300.0 - 215.0, grid, v) == pytest.approx(30.0)
    assert np.interp(300.0 - 150.0, grid, v) == pytest.approx(math.sqrt(60 + 4 * 150), abs=0.5)


def test_the_profile_respects_each_segments_lane_limit():
    pts = np.array([[0.0, 0.0], [100.0, 0.0], [200.0, 0.0], [300.0, 0.0]])
    grid, v = speed_profile(Path(pts), np.array([30.0, 10.0, 20.0]), a_lat_max=3.0, decel=2.0)
    assert np.all(v[(grid >= 100) & (grid <= 200)] <= 10.0 + 1e-9)
    assert np.all(v <= 30.0) and v[-1] == pytest.approx(20.0)
    # reaching 10 m/s at s = 100 from 30 m/s at 2 m/s^2 takes (900 - 100) / 4 = 200 m: all of it
    assert v[0] == pytest.approx(math.sqrt(100.0 + 4 * 100.0))


def test_reference_spacing_follows_the_profile_capped_by_v_des():
    pts = np.array([[0.0, 0.0], [100.0, 0.0], [300.0, 0.0]])
    path = Path(pts)
    path.profile = speed_profile(path, np.array([20.0, 10.0]), a_lat_max=3.0, decel=2.0)
    x = np.array([0.0, 0.0])
    free = path.reference(x, v_des=5.0, T_s=0.1, H=10)  # below the profile: v_des T_s
    assert np.allclose(np.diff(free[:, 0]), 0.5)
    ref = path.reference(np.array([150.0, 1.0]), v_des=25.0, T_s=0.1, H=10)  # on the 10 m/s part
    assert np.allclose(np.diff(ref[:, 0]), 1.0) and np.allclose(ref[:, 1], 0.0)
    fast = path.reference(np.array([10.0, 0.0]), v_des=40.0, T_s=0.1, H=50)
    step = np.diff(fast[:, 0]) / 0.1
    s_mid = (fast[1:, 0] + fast[:-1, 0]) / 2
    assert np.all(step <= np.interp(s_mid, *path.profile) + 0.05)  # never above the profile
    assert np.all(np.diff(step) <= 1e-9)  # slowing down towards the slower section
    # beyond the path's end it continues straight at the last speed; behind its start too
    end = path.reference(np.array([310.0, 0.0]), v_des=25.0, T_s=0.1, H=3)
    assert np.allclose(end[:, 0], [310.0, 311.0, 312.0])
    back = path.reference(np.array([-10.0, 0.0]), v_des=40.0, T_s=0.1, H=2)
    assert back[0, 0] == pytest.approx(-10.0) and back[1, 0] > -10.0
    assert path.speed_at(150.0, 25.0) == pytest.approx(10.0)
    assert path.speed_at(150.0, 8.0) == 8.0


def test_without_a_profile_the_reference_is_the_paper_spacing():
    path = Path(np.array([[0.0, 0.0], [100.0, 0.0]]))
    ref = path.reference(np.array([10.3, -4.0]), v_des=20.0, T_s=0.1, H=20)
    assert np.array_equal(ref[:, 0], 10.3 + 20.0 * 0.1 * np.arange(20))
    assert path.speed_at(3.0, 20.0) == 20.0


def test_a_varying_corridor_is_interpolated_and_a_constant_one_stays_scalar():
    path = Path(np.array([[0.0, 0.0], [100.0, 0.0]]))
    const = Route(path, lateral_bounds=(-1.0, 2.0))
    assert const.bounds_at(np.array([5.0, 50.0])) == (-1.0, 2.0)
    prof = Route(path, lateral_bounds=(-1.0, 2.0),
                 bounds_profile=(np.array([0.0, 50.0, 50.0, 100.0]), np.array([-1.0, -1.0, -4.0, -4.0]),
                                 np.array([2.0, 2.0, 2.0, 2.0])))
    lo, hi = prof.bounds_at(np.array([10.0, 49.0, 51.0, 200.0]))
    assert np.allclose(lo, [-1.0, -1.0, -4.0, -4.0]) and np.allclose(hi, 2.0)
