"""A car standing turned across the ego's lane (stuck halfway through a turn) is the ego's leader:
the executed-step bounds keep the ego able to stop behind it, whatever its heading."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sumo_cfs.config import SimConfig
from sumo_cfs.planning.reference import Path as RefPath
from sumo_cfs.sim.executed import ExecutedBounds
from sumo_cfs.sim.sumo.sumo_api import Traffic
from sumo_cfs.vehicle.bounds import Dynamics, bound_step
from sumo_cfs.vehicle.model import VehicleState

CAR = Dynamics(2.6, 4.5, 9.0, 55.55)
SIZE = (2.5, 0.9)  # half-length, half-width [m]
NO_TRAFFIC = Traffic([], *(np.zeros(0),) * 4, [], np.zeros(0), np.zeros(0))


def bounds() -> ExecutedBounds:
    sim = SimConfig(T_r=0.1, executed_a_lat=4.0)
    b = ExecutedBounds(sim, 0.1, 0.785, None, enabled=True)
    for vid in ("ego", "stuck"):
        b.add(vid, CAR)
    return b


@pytest.mark.parametrize("turned_deg", [0.0, 80.0, 100.0, 180.0])
def test_a_car_standing_turned_in_the_lane_leads(turned_deg):
    path = RefPath(np.array([[0.0, 0.0], [300.0, 0.0]]))
    states = {"ego": VehicleState(50.0, 0.0, 0.0, 12.0),
              "stuck": VehicleState(80.0, 0.3, math.radians(turned_deg), 0.0)}
    b = bounds()
    lead, heading, s_front = b.leaders(["ego"], states, {v: SIZE for v in states},
                                       {"ego": path}, NO_TRAFFIC)["ego"]
    assert lead.id == "stuck" and lead.speed == 0.0
    # its footprint along the path: half its length turned by its heading, half its width across
    ext = SIZE[0] * abs(math.cos(math.radians(turned_deg))) \
        + SIZE[1] * abs(math.sin(math.radians(turned_deg)))
    assert lead.gap == pytest.approx(80.0 - ext - s_front - 1.0, abs=1e-6)
    # driving on at the planner's wish, the bounded steps stop it before the stuck car
    st, tau = states["ego"], 0.1
    for _ in range(200):
        if st.v < 1e-3:  # it stands
            break
        lead = b.leaders(["ego"], {**states, "ego": st}, {v: SIZE for v in states},
                         {"ego": path}, NO_TRAFFIC)["ego"]
        step = bound_step(st.v, st.theta, CAR.accel, 0.0, tau, b._limits("ego", st.v, path, lead))
        assert step.a >= -CAR.decel - 1e-9  # seen in time: no emergency brake
        st = VehicleState(st.x + step.distance, 0.0, 0.0, step.v1)
    assert st.v < 1e-3 and st.x + SIZE[0] < 80.0 - ext


@pytest.mark.parametrize("truck_speed, leads", [(6.0, False), (0.0, True)])
def test_oncoming_traffic_in_the_next_lane_does_not_lead(truck_speed, leads):
    """A 12 m truck in the opposite lane (3.3 m beside the ego's path, 0.5 degrees off its
    reverse), the ego turned 16 degrees against its path (at a kink of a junction's internal
    lane): passing, the truck is not a leader, and a car stopped by it inside the junction was run
    into; standing, turned into the side gap, it still leads."""
    path = RefPath(np.array([[0.0, 0.0], [300.0, 0.0]]))
    states = {"ego": VehicleState(50.0, 0.0, math.radians(16.0), 4.0)}
    truck = Traffic(["truck"], np.array([60.0]), np.array([3.34]),
                    np.array([math.pi - math.radians(0.5)]), np.array([truck_speed]), ["L_0"],
                    np.array([12.0]), np.array([2.5]))

    class Sumo:
        def decel(self, vid, emergency=False):
            return 9.0 if emergency else 4.0

    b = ExecutedBounds(SimConfig(T_r=0.1, executed_a_lat=4.0), 0.1, 0.785, Sumo(), True)
    b.add("ego", CAR)
    lead = b.leaders(["ego"], states, {"ego": SIZE}, {"ego": path}, truck)["ego"][0]
    assert (lead.id == "truck") is leads
