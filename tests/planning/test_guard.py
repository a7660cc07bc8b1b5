"""The plausibility guard alone: each rule, plans of ordinary driving, and the paper's plans."""

import math
from dataclasses import replace

import numpy as np
import pytest

from sumo_cfs.bench.cases import crossing, lane
from sumo_cfs.config import SimConfig
from sumo_cfs.planning.coordinator import Coordinator
from sumo_cfs.planning.guard import MIN_STEP, GuardLimits, check_plan
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.rollout import rollout
from sumo_cfs.vehicle.model import VehicleState

T_S = 0.1
LIMITS = GuardLimits(max_speed=24.0, max_accel=8.0,
                     max_heading_change=math.radians(30.0), road_margin=0.5)


def straight(v: float, a: float = 0.0, H: int = 20, start=(0.0, 0.0), heading: float = 0.0):
    """A plan from ``start`` along ``heading`` at speed ``v`` changing by ``a`` per second."""
    tau = T_S * np.arange(H)
    s = v * tau + 0.5 * a * tau**2
    return np.asarray(start) + np.outer(s, (math.cos(heading), math.sin(heading)))


def test_a_constant_speed_plan_along_the_heading_is_accepted():
    assert check_plan(straight(20.0), T_S, np.zeros(2), 0.0, LIMITS) is None


def test_a_jump_is_rejected_by_the_speed_rule():
    pts = straight(20.0)
    pts[1:] += (111.0, 0.0)  # the reported 113 m in one step
    assert check_plan(pts, T_S, np.zeros(2), 0.0, LIMITS) == "speed 1130.0 m/s"


@pytest.mark.parametrize("v, ok", [(23.9, True), (24.1, False)])
def test_the_speed_limit(v, ok):
    assert (check_plan(straight(v), T_S, np.zeros(2), 0.0, LIMITS) is None) is ok


@pytest.mark.parametrize("a, why", [(7.0, None), (12.0, "acceleration 12.0 m/s^2"),
                                    (-9.0, None), (-30.0, None)])
def test_the_plans_own_acceleration_and_never_its_braking(a, why):
    assert check_plan(straight(15.0, a), T_S, np.zeros(2), 0.0, LIMITS) == why


def test_the_acceleration_is_the_plans_own_not_against_the_speed_now():
    """The paper's QP has no velocity state: a plan at 20 m/s for a vehicle at 15 m/s is the
    normal case (the controller takes the speed up at 5 m/s^2), not an implausible one."""
    assert check_plan(straight(20.0), T_S, np.zeros(2), 0.0, LIMITS) is None


@pytest.mark.parametrize("heading_deg, ok", [(25.0, True), (35.0, False), (180.0, False)])
def test_the_heading_change_per_step(heading_deg, ok):
    pts = straight(10.0, heading=math.radians(heading_deg))
    assert (check_plan(pts, T_S, np.zeros(2), 0.0, LIMITS) is None) is ok


def test_a_step_shorter_than_min_step_has_no_heading_to_check():
    v = 0.9 * MIN_STEP / T_S
    pts = straight(v, heading=math.pi / 2)
    assert check_plan(pts, T_S, np.zeros(2), 0.0, LIMITS) is None


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_a_non_finite_plan_is_rejected(bad):
    pts = straight(10.0)
    pts[7, 1] = bad
    assert check_plan(pts, T_S, np.zeros(2), 0.0, LIMITS) == "non-finite plan"


def test_points_off_the_corridor_are_rejected_only_where_the_route_has_one():
    pts = straight(10.0)
    pts[10:, 1] = 2.2  # 1.2 m beyond a corridor of +-1 m
    whole = replace(LIMITS, road_points=len(pts))
    assert check_plan(pts, T_S, np.zeros(2), 0.0, whole, lane(0.0, (-1.0, 1.0))) == "off road 1.2 m"
    assert check_plan(pts, T_S, np.zeros(2), 0.0, whole, lane(0.0, (-1.0, 2.0))) is None
    assert check_plan(pts, T_S, np.zeros(2), 0.0, whole, lane(0.0)) is None


def test_only_the_points_driven_before_the_next_replanning_are_held_to_the_corridor():
    """The far points of a plan linearised at a standing vehicle's projection run along the
    incoming lane past a turn; the next replanning re-linearises them."""
    pts = straight(10.0)
    pts[LIMITS.road_points:, 1] = 2.2
    assert check_plan(pts, T_S, np.zeros(2), 0.0, LIMITS, lane(0.0, (-1.0, 1.0))) is None


def test_a_vehicle_keeping_its_lane_is_never_rejected():
    """CFS-DMPC on one vehicle catching up its lane's desired speed in its corridor: every plan
    passes the default limits."""
    p = PlannerParams(H=20, T_s=T_S, T_r=T_S)
    coord, route = Coordinator(p), lane(0.0, (-1.0, 1.0))
    coord.add("a", route, 20.0, VehicleState(0.0, 0.3, 0.0, 16.0), 0.0)
    run = rollout(coord, {"a": VehicleState(0.0, 0.3, 0.0, 16.0)}, 40)
    why = [check_plan(r.results["a"].plan.points, T_S, s["a"].position, s["a"].theta, LIMITS, route)
           for r, s in zip(run.rounds, run.states, strict=False)]
    assert why == [None] * 40


def test_the_paper_crossing_asks_more_than_a_car_can_so_configured_vehicles_are_unguarded():
    """The paper's crossing (v_des 10 m/s, limit 12 m/s as the bridge sets it) changes lanes with
    first steps of up to 28 m/s (its QP has no velocity state and the slack moves the first point
    sideways) and 79 m/s^2: checked, its outcome would change. So the guard is off for configured
    vehicles by default (``sim.guard_configured``)."""
    case = crossing()
    run = rollout(case.coordinator, case.states, case.steps)
    limits = GuardLimits(1.2 * 10.0, 8.0, math.radians(30.0), 0.5)
    why = [check_plan(r.results[v].plan.points, T_S, s[v].position, s[v].theta, limits)
           for r, s in zip(run.rounds, run.states, strict=False) for v in r.results]
    assert sum(w is not None and w.startswith("speed") for w in why) >= 5
    assert SimConfig().guard and not SimConfig().guard_configured


def check_plan_numpy(points, T_s, x_c, theta, limits, route=None):
    """The numpy version :func:`check_plan` replaced (its next-step figures now in Python floats)."""
    pts = np.asarray(points, dtype=float)
    if not np.all(np.isfinite(pts)):
        return "non-finite plan"
    step = pts[1] - np.asarray(x_c, dtype=float)
    dist = math.hypot(step[0], step[1])
    speed = dist / T_s
    if speed > limits.max_speed:
        return f"speed {speed:.1f} m/s"
    seg = np.diff(pts[:3], axis=0)
    a = (math.hypot(*seg[1]) - math.hypot(*seg[0])) / T_s**2 if len(seg) == 2 else 0.0
    if a > limits.max_accel:
        return f"acceleration {a:.1f} m/s^2"
    if dist >= MIN_STEP:
        turn = abs(math.remainder(math.atan2(step[1], step[0]) - theta, 2 * math.pi))
        if turn > limits.max_heading_change:
            return f"heading change {math.degrees(turn):.0f} deg"
    return None


def test_check_plan_gives_what_its_numpy_version_gave():
    """Random plans near each limit (and huge, non-finite, two-point ones): the same verdict."""
    rng = np.random.default_rng(7)
    seen = set()
    for i in range(4000):
        H = int(rng.choice([2, 3, 20]))
        v, a = rng.uniform(0, 30), rng.uniform(-20, 12)
        heading = rng.uniform(-math.pi, math.pi)
        pts = straight(v, a, H, start=rng.uniform(-1e3, 1e3, 2), heading=heading)
        pts += rng.normal(0, rng.choice([0.0, 0.01, 0.3]), pts.shape)
        if i % 50 == 0:
            pts[int(rng.integers(H)), int(rng.integers(2))] = rng.choice([np.nan, np.inf, -np.inf])
        if i % 77 == 0:
            pts[-1] = (1e308, 1e308)  # finite, but its sum overflows
        x_c = pts[0] + rng.normal(0, 0.05, 2)
        theta = heading + rng.normal(0, 0.4)
        for x in (x_c, tuple(x_c.tolist())):
            with np.errstate(over="ignore"):  # the overflowing sum (numpy warns of it)
                got = check_plan(pts, T_S, x, theta, LIMITS)
            assert got == check_plan_numpy(pts, T_S, x_c, theta, LIMITS), i
        seen.add(None if got is None else got.split()[0])
    assert seen == {None, "speed", "acceleration", "heading", "non-finite"}


def test_a_bounded_cars_step_is_measured_from_its_plans_start():
    """A lane-kept plan starts on the centreline; a car 1.4 m beside it (past a kink its bounded
    steps could not turn at) is no fault once its steps are bounded; 2.4 m off, or a jump, is."""
    pts = straight(10.0, start=(0.0, 1.4))
    assert check_plan(pts, T_S, np.zeros(2), 0.0, LIMITS) == "heading change 54 deg"
    anchored = replace(LIMITS, max_speed=15.0, plan_start_within=2.0)
    assert check_plan(pts, T_S, np.zeros(2), 0.0, replace(anchored, plan_start_within=0.0)) \
        == "speed 17.2 m/s"
    assert check_plan(pts, T_S, np.zeros(2), 0.0, anchored) is None
    # beside the lane, not in it: measured from the car again
    assert check_plan(pts + (0.0, 1.0), T_S, np.zeros(2), 0.0, anchored) == "speed 26.0 m/s"
    pts[1:] += (111.0, 0.0)
    assert check_plan(pts, T_S, np.zeros(2), 0.0, anchored) == "speed 1120.0 m/s"
