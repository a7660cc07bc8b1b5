"""The baselines with each vehicle's own size: MCCFS's pair rows use the other's rectangle, ORCA's
discs grow with the vehicle; neither builds the ``rectangles`` geometry."""

import numpy as np
import pytest

from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.geometry import signed_distance, unit
from sumo_cfs.planning.mccfs import CentralizedCoordinator
from sumo_cfs.planning.orca_planner import OrcaCoordinator
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.rollout import rollout
from sumo_cfs.vehicle.model import VehicleState

TRUCK = (6.0, 1.25)


def test_mccfs_keeps_a_car_behind_a_long_truck_by_the_trucks_own_rectangle():
    p = PlannerParams(H=20)
    coord = CentralizedCoordinator(p)
    states = {"car": VehicleState(0.0, 0.0, 0.0, 15.0), "truck": VehicleState(16.0, 0.0, 0.0, 5.0)}
    corridor = lane(0.0, (-0.2, 0.2))
    coord.add("car", corridor, 15.0, states["car"], 0.0)
    coord.add("truck", corridor, 5.0, states["truck"], 0.0, size=TRUCK)
    run = rollout(coord, states, 30)
    # the car's centre stays r from the truck's true rectangle, so it closed in no further
    sd = [float(signed_distance(np.array(s["car"].position), np.array(s["truck"].position),
                                unit(s["truck"].theta), *TRUCK, with_grad=False)[0])
          for s in run.states]
    assert min(sd) > p.r - 0.05 and min(sd) < p.r + 1.0


def test_orca_discs_cover_each_vehicles_own_footprint():
    p = PlannerParams()
    orca = OrcaCoordinator(p)
    R = np.hypot(*TRUCK)
    assert orca.disc(None, None) == pytest.approx((p.r + np.hypot(p.l, p.w)) / 2)
    assert orca.disc(*TRUCK) == pytest.approx(R)  # a long vehicle: its circumscribed disc
    orca.add("truck", lane(0.0), 10.0, VehicleState(0.0, 0.0, 0.0, 10.0), 0.0, size=TRUCK)
    assert orca.planners["truck"].radius == pytest.approx(R)


@pytest.mark.parametrize("coord", [CentralizedCoordinator, OrcaCoordinator])
def test_the_baselines_refuse_the_rectangles_geometry(coord):
    with pytest.raises(ValueError, match="geometry"):
        coord(PlannerParams()).add("a", lane(0.0), 10.0, VehicleState(0.0, 0.0, 0.0, 10.0), 0.0,
                                   geometry="rectangles")
