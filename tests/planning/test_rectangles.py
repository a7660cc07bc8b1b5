"""The ``rectangles`` collision geometry: the separating-axis gap between two footprints, its
exactness against the overlap test, its convexity (what CFS needs), and what it does on 3.2 m
lanes where the paper's centre circle flags the next lane."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.cfs_dmpc import VehiclePlanner
from sumo_cfs.planning.coordinator import Coordinator
from sumo_cfs.planning.fallback import straight_plan
from sumo_cfs.planning.geometry import rectangles_overlap, separation, signed_distance, unit
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Obstacle
from sumo_cfs.planning.rollout import rollout
from sumo_cfs.vehicle.model import VehicleState

coord = st.floats(-10, 10, allow_nan=False)
angle = st.floats(-np.pi, np.pi, allow_nan=False)
half = st.floats(0.3, 8.0, allow_nan=False)
CAR, TRUCK = (2.25, 0.9), (6.0, 1.25)  # half sizes of a 4.5 x 1.8 m car and a 12 x 2.5 m truck
LANE = 3.2  # SUMO's default lane width [m]
MARGIN = PlannerParams().margin


def corners(c, theta, l, w):
    a = np.array([np.cos(theta), np.sin(theta)])
    b = np.array([-np.sin(theta), np.cos(theta)])
    return [c + l * a + w * b, c - l * a + w * b, c - l * a - w * b, c + l * a - w * b]


def _point_segment(p, a, b):
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1)
    return float(np.hypot(*(p - (a + t * (b - a)))))


def brute_distance(k1, k2):
    """Euclidean distance between two disjoint convex polygons: vertices against edges."""
    return min(_point_segment(p, q[i], q[(i + 1) % 4])
               for ps, q in ((k1, k2), (k2, k1)) for p in ps for i in range(4))


def gap(c1, t1, s1, c2, t2, s2):
    return separation(np.asarray(c1, float), unit(t1), *s1, np.asarray(c2, float), unit(t2), *s2)


@settings(max_examples=400, deadline=None)
@given(coord, coord, angle, half, half, coord, coord, angle, half, half)
def test_the_gap_is_positive_exactly_when_footprints_are_disjoint(x1, y1, t1, l1, w1,
                                                                   x2, y2, t2, l2, w2):
    c1, c2 = np.array([x1, y1]), np.array([x2, y2])
    g, grad = gap(c1, t1, (l1, w1), c2, t2, (l2, w2))
    g_back, _ = gap(c2, t2, (l2, w2), c1, t1, (l1, w1))
    assert abs(g - g_back) < 1e-9  # the same gap seen from either vehicle
    assert abs(np.hypot(*grad) - 1) < 1e-12
    if abs(g) < 1e-9:
        return  # touching: either answer is right
    overlap = bool(rectangles_overlap(c1, np.array(t1), c2, np.array(t2), l1, w1, l2, w2))
    assert overlap == (g < 0)
    if g > 0:  # a lower bound on the Euclidean distance, so gap >= margin > 0 keeps them apart
        assert g <= brute_distance(corners(c1, t1, l1, w1), corners(c2, t2, l2, w2)) + 1e-9


@settings(max_examples=400, deadline=None)
@given(coord, coord, coord, coord, angle, half, half, coord, coord, angle, half, half)
def test_a_satisfied_linearised_row_implies_disjoint_footprints(xk, yk, x1, y1, t1, l1, w1,
                                                               x2, y2, t2, l2, w2):
    """CFS's row at any iterate x^k is a lower bound of the gap (convex at fixed headings): a
    plan point meeting ``g(x^k) + grad . (x - x^k) >= margin`` has footprints at least the margin
    apart, whatever the iterate."""
    ck, c1, c2 = np.array([xk, yk]), np.array([x1, y1]), np.array([x2, y2])
    gk, grad = gap(ck, t1, (l1, w1), c2, t2, (l2, w2))
    g1, _ = gap(c1, t1, (l1, w1), c2, t2, (l2, w2))
    row = gk + grad @ (c1 - ck)
    assert g1 >= row - 1e-9
    if row >= MARGIN:
        assert not rectangles_overlap(c1, np.array(t1), c2, np.array(t2), l1, w1, l2, w2)


@pytest.mark.parametrize(("other", "expected"), [(CAR, 1.4), (TRUCK, 1.05)])
def test_a_vehicle_keeping_the_next_32_m_lane_leaves_positive_slack(other, expected):
    """A car keeping the centre of a 3.2 m lane, a car or a truck keeping the next one, at any
    offset along the lane: the gap is the lateral one and exceeds the margin, while the paper's
    centre circle (r = 3, or the traffic configs' 2.5) to the other's rectangle is violated."""
    for dx in np.linspace(-20.0, 20.0, 81):
        g, grad = gap((0.0, 0.0), 0.0, CAR, (dx, LANE), 0.0, other)
        assert g >= expected - 1e-9 and g - MARGIN > 0.6
        if abs(dx) < CAR[0] + other[0]:  # side by side: the lateral gap
            assert g == pytest.approx(expected) and np.allclose(grad, [0.0, -1.0])
    sd, _ = signed_distance(np.zeros(2), np.array([0.0, LANE]), unit(0.0), *other)
    assert sd < 2.5 < 3.0


def _side_by_side(geometry: str, r: float, other: tuple[float, float]) -> tuple:
    p = PlannerParams(H=20, r=r, geometry=geometry)
    init = straight_plan(np.zeros(2), 0.0, 20.0, 0.0, p.T_s, p.H)
    ego = VehiclePlanner("ego", p, lane(0.0), 20.0, init, capacity=1, size=CAR)
    nb = Obstacle("nb", straight_plan(np.array([3.0, LANE]), 0.0, 20.0, 0.0, p.T_s, p.H),
                  np.array([3.0, LANE]), 0.0, *other)
    res = ego.replan(0.1, np.array([2.0, 0.0]), 20.0, [nb], theta=0.0)
    return p, res


@pytest.mark.parametrize("other", [CAR, TRUCK])
def test_the_next_lane_does_not_constrain_the_planner_under_rectangles(other):
    p, res = _side_by_side("rectangles", 3.0, other)
    assert res.status == "solved" and res.active_constraints == 0
    assert res.clearance["nb"] > 0.6  # no violated row, positive slack to it
    assert np.abs(res.plan.points[:, 1]).max() < 1e-3  # it keeps its lane centre
    # under the paper's geometry (r = 3) the same neighbour pushes it off its lane centre
    _, paper = _side_by_side("paper", 3.0, other)
    assert paper.active_constraints > 0 and np.abs(paper.plan.points[:, 1]).max() > 0.1


def test_own_sizes_keep_a_car_behind_a_long_truck():
    """A controlled car closing on a controlled 12 m truck in its lane: the truck is planned and
    broadcast with its own size, the car keeps the margin to the truck's true rear."""
    p = PlannerParams(H=20, geometry="rectangles")
    coord = Coordinator(p)
    states = {"car": VehicleState(0.0, 0.0, 0.0, 15.0), "truck": VehicleState(14.0, 0.0, 0.0, 5.0)}
    corridor = lane(0.0, (-0.2, 0.2))  # no room to pass
    coord.add("car", corridor, 15.0, states["car"], 0.0, capacity=1, size=CAR)
    coord.add("truck", corridor, 5.0, states["truck"], 0.0, capacity=1, size=TRUCK)
    run = rollout(coord, states, 40)
    gaps = [float(gap(s["car"].position, s["car"].theta, CAR, s["truck"].position,
                      s["truck"].theta, TRUCK)[0]) for s in run.states]
    assert min(gaps) > MARGIN - 1e-3
    assert min(gaps) < 3.0  # it did close in (the truck's size is what held it back)
    assert run.states[-1]["car"].x > 10.0
