"""Plan resampling (time stamps, extension by velocity) and reference paths."""

import numpy as np
import pytest

from sumo_cfs.planning.plans import Plan, resample
from sumo_cfs.planning.reference import Path, Route


def test_received_plan_is_shifted_by_elapsed_steps_and_extended_by_last_velocity():
    pts = np.stack([np.arange(5.0), np.zeros(5)], axis=1) * [2.0, 0.0]  # 2 m per step along x
    plan = Plan(pts, t0=0.0, T_s=0.1)
    shifted = plan.at(0.2)  # two steps old: ceil(T_r / T_s) = 2 for T_r = 0.2
    assert np.allclose(shifted[:, 0], [4, 6, 8, 10, 12])  # extended with the last velocity
    # padding with the last point would have given [4, 6, 8, 8, 8]: a stopped obstacle
    assert np.allclose(np.diff(shifted[:, 0]), 2.0)


def test_fractional_shift_interpolates_for_replanning_faster_than_sampling():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 1.0]])
    out = resample(pts, 0.2, 3)
    assert np.allclose(out, [[0.2, 0.0], [1.2, 0.2], [2.2, 1.2]])


def test_resample_many_plans_with_own_shifts():
    pts = np.stack([np.stack([np.arange(4.0), np.full(4, j)], axis=1) for j in range(3)])
    out = resample(pts, np.array([0.0, 1.0, 2.5]), 4)
    assert np.allclose(out[0, :, 0], [0, 1, 2, 3])
    assert np.allclose(out[1, :, 0], [1, 2, 3, 4])
    assert np.allclose(out[2, :, 0], [2.5, 3.5, 4.5, 5.5])
    assert np.allclose(out[:, :, 1], np.arange(3)[:, None])


def test_reference_starts_at_projection_with_speed_spacing():
    path = Path(np.array([[0.0, 0.0], [100.0, 0.0]]))
    ref = path.reference(np.array([10.3, -4.0]), v_des=20.0, T_s=0.1, H=20)
    assert np.allclose(ref[:, 0], 10.3 + 2.0 * np.arange(20))
    assert np.allclose(ref[:, 1], 0.0)


def test_reference_follows_a_curved_chain_of_lanes():
    # straight, then a quarter circle of radius 10 to the left, then straight north
    arc = [(10 * np.sin(a), 10 - 10 * np.cos(a)) for a in np.linspace(0, np.pi / 2, 30)]
    pts = np.array([(-50.0, 0.0)] + [(x, y) for x, y in arc] + [(10.0, 60.0)])
    path = Path(pts)
    ref = path.reference(np.array([-5.0, 0.5]), v_des=10.0, T_s=0.1, H=40)
    step = np.hypot(*np.diff(ref, axis=0).T)
    assert np.all(step <= 1.0 + 1e-9) and np.all(step > 0.97)  # chords of 1 m of arc length
    s, lat = path.project(ref)
    assert np.allclose(s - s[0], np.arange(40) * 1.0, atol=1e-6)
    assert np.allclose(lat, 0.0, atol=1e-9)
    assert ref[-1, 1] > 10  # it went round the bend


def test_lateral_offset_is_signed_left_positive():
    path = Path(np.array([[0.0, 0.0], [10.0, 0.0]]))
    _, lat = path.project(np.array([[5.0, 2.0], [5.0, -3.0]]))
    assert np.allclose(lat, [2.0, -3.0])


def test_goal_path_stops_at_the_goal():
    path = Path(np.array([[0.0, 0.0], [5.0, 0.0]]), extend=False)
    ref = path.reference(np.array([3.0, 0.0]), v_des=10.0, T_s=0.1, H=5)
    assert np.allclose(ref[:, 0], [3, 4, 5, 5, 5])


def test_route_reached_and_deadlock_point():
    path = Path(np.array([[2.0, -100.0], [2.0, 200.0]]))
    lane = Route(path)
    assert lane.reached(np.array([[2.1, 10.0], [2.1, 11.0]]), epsilon_2=0.2)
    assert not lane.reached(np.array([[2.5, 10.0], [2.5, 11.0]]), epsilon_2=0.2)
    junction = Route(path, lateral_bounds=(0.0, 0.0), deadlock_point=(2.0, 33.0))
    assert np.allclose(junction.deadlock_distances(np.array([[2.0, 20.0]])), 13.0)
    assert not junction.reached(np.array([[2.0, 20.0]]), 2.0)
    assert junction.reached(np.array([[2.0, 40.0]]), 2.0)


def _reached_numpy(route: Route, plan_end: np.ndarray, epsilon_2: float) -> bool:
    """``Route.reached`` as it was before :meth:`Route.end_test` (the reference)."""
    if route.deadlock_point is None:
        return bool(abs(np.mean(route.deadlock_distances(plan_end))) < epsilon_2)
    s_end = route.path.project(plan_end[-1:])[0][0]
    s_point = route.path.project(np.asarray([route.deadlock_point]))[0][0]
    return bool(s_end >= s_point)


def test_end_test_is_the_numpy_deadlock_test_and_reached():
    """``Route.end_test`` (one compiled call) against what it replaces, bit for bit: the mean
    (``np.mean``) and spread (``np.max - np.min``) of ``deadlock_distances`` of the plan's last
    ``n`` points and ``reached``, on lanes and with a deadlock point, plans shorter than ``n``,
    near-zero and NaN offsets."""
    from sumo_cfs.planning.deadlock import deadlocked, is_deadlocked

    rng = np.random.default_rng(5)
    bends = np.cumsum(rng.uniform(5, 40, (8, 2)) * [1.0, 0.3], axis=0)
    paths = [Path(np.array([[2.0, -100.0], [2.0, 200.0]])), Path(bends),
             Path(bends, extend=False)]
    hits, stuck = {True: 0, False: 0}, 0
    for k in range(600):
        path = paths[k % 3]
        route = Route(path, deadlock_point=(30.0, 12.0) if k % 2 else None)
        K, n = int(rng.integers(1, 21)), int(rng.integers(1, 21))
        scale = float(rng.choice([1e-9, 0.05, 1.0, 30.0]))
        x = rng.uniform(-20, 200, 2) + np.cumsum(rng.normal(0, 2, (K, 2)), axis=0)
        points = x + rng.normal(0, scale, (K, 2)) * rng.choice([0.0, 1.0], (K, 1))
        if k % 50 == 7:
            points[-1, 0] = np.nan
        end = points[-n:]
        d = route.deadlock_distances(end)
        mean, spread, reached = route.end_test(points, n, 0.2)
        assert np.array_equal(mean, np.mean(d), equal_nan=True)
        assert np.signbit(mean) == np.signbit(np.mean(d))
        assert np.array_equal(spread, np.max(d) - np.min(d), equal_nan=True)
        assert reached == route.reached(end, 0.2) == _reached_numpy(route, end, 0.2)
        assert deadlocked(spread, mean, 0.01, 0.2) == is_deadlocked(d, 0.01, 0.2)
        hits[reached] += 1
        stuck += is_deadlocked(d, 0.01, 0.2)
    assert min(hits.values()) > 50 and stuck > 20


def test_path_needs_two_points():
    with pytest.raises(ValueError):
        Path(np.array([[1.0, 1.0], [1.0, 1.0]]))


def test_end_tests_of_many_routes_are_each_routes_own():
    """``reference.end_tests`` (one compiled call for many routes and plans) equals
    ``Route.end_test`` of each, bit for bit, and keeps up with routes that change."""
    from sumo_cfs.planning.reference import end_tests

    rng = np.random.default_rng(6)
    paths = [Path(np.cumsum(rng.uniform(5, 40, (int(rng.integers(2, 9)), 2)), axis=0),
                  extend=bool(k % 2)) for k in range(7)]
    for _ in range(20):
        routes = [Route(paths[int(rng.integers(0, 7))],
                        deadlock_point=tuple(rng.uniform(0, 100, 2)) if rng.random() < 0.4 else None)
                  for _ in range(int(rng.integers(1, 30)))]
        plans = [rng.uniform(0, 150, 2) + np.cumsum(rng.normal(0, 1, (int(rng.integers(1, 21)), 2)),
                                                    axis=0) for _ in routes]
        n = int(rng.integers(1, 21))
        for _again in range(2):  # the second time from the kept arrays
            mean, spread, reached = end_tests(routes, plans, n, 0.5)
            for k, (route, pts) in enumerate(zip(routes, plans, strict=True)):
                assert (mean[k], spread[k], reached[k]) == route.end_test(pts, n, 0.5)
                assert type(mean[k]) is float and type(reached[k]) is bool
