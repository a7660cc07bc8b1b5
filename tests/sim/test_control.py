"""The supervisor's decisions alone (no SUMO): the rejected plan's fallback, and when a vehicle
recovers or is handed back."""

import math
from pathlib import Path

import numpy as np

from sumo_cfs.config import SimConfig
from sumo_cfs.planning.fallback import straight_plan
from sumo_cfs.planning.plans import PlanResult
from sumo_cfs.planning.reference import Path as RefPath
from sumo_cfs.planning.reference import Route
from sumo_cfs.sim.control import HAND_BACK, RECOVER, Supervisor, lane_plan
from sumo_cfs.vehicle.model import VehicleState

STATE = VehicleState(0.0, 0.0, 0.0, 10.0)
ROUTE = Route(RefPath(np.array([[-10.0, 0.0], [500.0, 0.0]])))


def supervisor(**sim) -> Supervisor:
    return Supervisor(SimConfig(**sim), Path("unused.net.xml"), 0.1, 0.1)


def result(points: np.ndarray) -> PlanResult:
    from sumo_cfs.planning.plans import Plan

    return PlanResult(Plan(points, 0.0, 0.1), "solved", False, 1, 25, 0.0, 0.0, 0.0, 0, (), 0.0,
                      {"x": 1.0})


def test_a_rejected_plan_is_replaced_by_braking_along_the_previous_one_and_says_why():
    sup = supervisor()
    previous = straight_plan(np.zeros(2), 0.0, 10.0, -0.1, 0.1, 20)
    jump = straight_plan(np.array([113.0, 0.0]), 0.0, 10.0, 0.0, 0.1, 20).points
    limits = sup.limits(10.0, 13.89, 30.0)
    out = sup.check(result(jump), previous, 0.0, STATE, limits, ROUTE)
    assert out.status == "rejected: speed 1140.0 m/s" and out.fallback and out.clearance == {}
    steps = np.hypot(*np.diff(out.plan.points, axis=0).T)
    assert np.allclose(out.plan.points[0], 0.0)
    assert np.all(np.diff(steps) <= 1e-9) and steps[0] < 1.0  # braking, from where it is


def test_a_plan_braking_harder_than_a_car_can_is_kept():
    """It still stops where the vehicle must; the fallback would brake less along the old plan."""
    sup = supervisor()
    previous = straight_plan(np.zeros(2), 0.0, 10.0, -0.1, 0.1, 20)
    steps = np.r_[0.0, 1.0, np.full(18, 0.7)]  # 10 m/s, then 7 m/s: -30 m/s^2
    hard = np.stack([np.cumsum(steps), np.zeros(20)], axis=1)
    res = result(hard)
    assert sup.check(res, previous, 0.0, STATE, sup.limits(10.0, 13.89, 30.0), ROUTE) is res


def test_the_speed_limit_follows_the_desired_speed_and_the_lane_within_the_vtype():
    sup = supervisor(guard_speed_factor=1.2)
    assert math.isclose(sup.limits(10.0, 13.89, 30.0).max_speed, 1.2 * 13.89)
    assert math.isclose(sup.limits(15.0, 13.89, 10.0).max_speed, 1.2 * 15.0)  # deadlock speed
    assert math.isclose(sup.limits(10.0, 33.33, 25.0).max_speed, 1.2 * 25.0)  # a truck's vType
    assert math.isclose(sup.limits(10.0, math.nan, 25.0).max_speed, 1.2 * 10.0)  # off the road


def test_recover_after_n_fallbacks_hand_back_after_n_more_without_a_plan_between():
    sup = supervisor(recovery_after=3)
    seq = [sup.after_replanning("a", True) for _ in range(3)]
    assert seq == [None, None, RECOVER]
    assert [sup.after_replanning("a", True) for _ in range(3)] == [None, None, HAND_BACK]
    sup.forget("a")
    assert [sup.after_replanning("a", True) for _ in range(3)] == [None, None, RECOVER]
    sup.after_replanning("a", False)  # a plan in between: it may recover again
    assert [sup.after_replanning("a", True) for _ in range(3)] == [None, None, RECOVER]


def test_the_recovery_plan_runs_along_the_lane_from_the_projection():
    plan = lane_plan(ROUTE.path, VehicleState(5.0, 1.2, 0.4, 10.0), 2.0, 0.1, 20)
    assert plan.t0 == 2.0 and np.allclose(plan.points[:, 1], 0.0)
    assert np.allclose(plan.points[:, 0], 5.0 + np.arange(20))
