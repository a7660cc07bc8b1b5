"""A taken-over car driving into a slower lane is at most ``executed_speed_factor`` x that lane's
limit from the step its front enters it, wherever the lane's start falls on the speed bound's
1 m grid (before, the bound reached the lower limit only at the first grid point inside it); and
a step is judged by the limit of the lane its route drives, not by an internal lane of another
turn that SUMO reports for the moved car."""

from __future__ import annotations

import numpy as np
import pytest

from sumo_cfs.config import SimConfig
from sumo_cfs.planning.reference import Path as RefPath
from sumo_cfs.planning.reference import speed_profile
from sumo_cfs.sim.executed import NO_LEADER, ExecutedBounds
from sumo_cfs.sim.sumo.sumo_api import Traffic
from sumo_cfs.vehicle.bounds import Dynamics, bound_step
from sumo_cfs.vehicle.model import VehicleState

CAR = Dynamics(2.6, 4.5, 9.0, 55.55)
FAST, SLOW = 13.9, 5.0  # [m/s]
HALF = 2.5  # the car's half-length [m]
NO_TRAFFIC = Traffic([], *(np.zeros(0),) * 4, [], np.zeros(0), np.zeros(0))


def test_the_profile_holds_a_lanes_limit_from_the_grid_point_before_it_starts():
    path = RefPath(np.array([[0.0, 0.0], [10.3, 0.0], [40.0, 0.0]]))
    grid, v = speed_profile(path, np.array([FAST, SLOW]), 4.0, 4.5, from_start=True)
    assert v[grid <= 10.3].min() >= SLOW and np.all(v[grid >= 10.0] <= SLOW + 1e-9)
    _, wish = speed_profile(path, np.array([FAST, SLOW]), 4.0, 4.5)
    assert wish[10] > SLOW  # the planner's wish: the lower limit from the first point inside


@pytest.mark.parametrize("start", [60.1, 60.37, 60.5, 60.73, 60.95])
@pytest.mark.parametrize("v0", [5.6, 6.0, 6.5])
def test_a_car_bounded_into_a_slower_lane_keeps_its_limit(start, v0):
    sim = SimConfig(T_r=0.1, executed_a_lat=4.0)
    b = ExecutedBounds(sim, 0.1, 0.785, None, enabled=True)
    b.add("ego", CAR)
    path = RefPath(np.array([[0.0, 0.0], [start, 0.0], [200.0, 0.0]]))
    path.limits = np.array([FAST, SLOW])
    x, v, tau = 0.0, v0, 0.1
    entered = 0
    while x + HALF < start + 20.0:  # the planner wants to keep its speed all the way
        lim = b._limits("ego", v, path, (NO_LEADER, 0.0, x + HALF))
        step = bound_step(v, 0.0, (v0 - v) / tau, 0.0, tau, lim)
        x, v_before, v = x + step.distance, v, step.v1
        if x + HALF - step.distance >= start:  # its front was on the slower lane before the step
            entered += 1
            assert v <= sim.executed_speed_factor * SLOW + 1e-9 or v - v_before <= -CAR.decel * tau
    assert entered > 10


def test_a_step_is_judged_by_its_routes_lane_not_an_internal_lane_sharing_its_start():
    """SUMO put a moved car turning right (10.35 m/s) on the left turn from the same lane start
    (8.81 m/s): its step at 9.7 m/s, braking gently, keeps its own lane's limit."""
    sim = SimConfig(T_r=0.1, executed_a_lat=4.0)
    b = ExecutedBounds(sim, 0.1, 0.785, None, enabled=True)
    b.add("ego", CAR)
    path = RefPath(np.array([[0.0, 0.0], [50.0, 0.0], [80.0, 0.0]]))
    path.limits = np.array([13.89, 10.35])
    states = {"ego": VehicleState(50.0, 0.0, 0.0, 9.9)}
    b.leaders(["ego"], states, {"ego": (HALF, 0.9)}, {"ego": path}, NO_TRAFFIC)
    b.observe(["ego"], [states["ego"]], [VehicleState(50.98, 0.0, 0.0, 9.7)], [8.81])
    assert b.violations == 0
    path.limits = np.array([13.89, 8.81])  # its own lane that slow: outside the bound
    b.leaders(["ego"], states, {"ego": (HALF, 0.9)}, {"ego": path}, NO_TRAFFIC)
    b.observe(["ego"], [states["ego"]], [VehicleState(50.98, 0.0, 0.0, 9.7)], [8.81])
    assert b.violations == 1
