"""A recovering vehicle beside its lane gets a route from where it is back into the lane."""

import numpy as np

from sumo_cfs.planning.reference import Path, Route, speed_profile
from sumo_cfs.planning.rejoin import rejoin


def lane_route() -> Route:
    """A lane along x for 100 m, then a left bend to y, with per-segment limits and a profile."""
    pts = np.array([[0.0, 0.0], [20.0, 0.0], [40.0, 0.0], [60.0, 0.0], [100.0, 0.0],
                    [110.0, 10.0], [110.0, 60.0]])
    path = Path(pts)
    path.limits = np.array([14.0, 14.0, 14.0, 10.0, 8.0, 8.0])
    path.profile = speed_profile(path, path.limits, 4.0, 2.0)
    return Route(path, lateral_bounds=(0.0, 0.0))


def test_a_vehicle_beside_its_lane_rejoins_it_over_the_given_length():
    route = lane_route()
    new = rejoin(route, (10.0, 3.3), 15.0, 0.5)
    assert np.allclose(new.path.points[0], (10.0, 3.3))  # the plan starts at the vehicle
    assert np.allclose(new.path.points[1], (40.0, 0.0))  # the first vertex past 10 + 15 m
    assert np.allclose(new.path.points[1:], route.path.points[2:])
    assert new.lateral_bounds == route.lateral_bounds
    # from the vertex on, the same limits and the same speed profile at the same places
    assert np.allclose(new.path.limits, route.path.limits[1:])
    for x in (50.0, 80.0, 105.0):
        s_new = new.path.project(np.array([[x, 0.0 if x <= 100 else x - 100]]))[0][0]
        s_old = route.path.project(np.array([[x, 0.0 if x <= 100 else x - 100]]))[0][0]
        assert np.isclose(new.path.speed_at(s_new, 30.0), route.path.speed_at(s_old, 30.0))


def test_a_vehicle_in_its_lane_or_near_the_end_keeps_its_route():
    route = lane_route()
    assert rejoin(route, (10.0, 0.4), 15.0, 0.5) is route
    assert rejoin(route, (108.0, 50.0), 15.0, 0.5) is route  # no vertex past 15 m ahead
