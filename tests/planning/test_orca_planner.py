"""ORCA behind the coordinators' interface: what it takes from non-communicating obstacles."""

import numpy as np

from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.fallback import straight_plan
from sumo_cfs.planning.orca_planner import OrcaCoordinator, velocity_at
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Obstacle
from sumo_cfs.vehicle.model import VehicleState


def test_an_obstacles_velocity_is_read_from_its_plan_at_the_current_time():
    plan = straight_plan((5.0, 1.0), 0.0, 10.0, t0=2.0, T_s=0.1, H=20)
    assert np.allclose(velocity_at(plan, 2.35), (10.0, 0.0))


def test_orca_steers_around_an_oncoming_obstacle_that_does_not_reciprocate():
    p = PlannerParams(H=10, T_s=0.1, T_r=0.1)
    orca = OrcaCoordinator(p)
    ego = VehicleState(0.0, 0.0, 0.0, 10.0)
    orca.add("ego", lane(0.0), 10.0, ego, 0.0)
    oncoming = Obstacle("car", straight_plan((30.0, 0.0), np.pi, 10.0, 0.0, 0.1, 10),
                        np.array([30.0, 0.0]), np.pi)
    alone = orca.round(0.0, {"ego": ego}).results["ego"].plan.points
    dodge = orca.round(0.0, {"ego": ego}, [oncoming]).results["ego"].plan.points
    assert abs(alone[-1, 1]) < 1e-9
    assert abs(dodge[-1, 1]) > 0.1  # it leaves the line, the whole avoidance being its own
