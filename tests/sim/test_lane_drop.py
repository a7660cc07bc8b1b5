"""The bench's motorway (``scenarios/foreign.py``: on-ramp, acceleration lane, zipper lane drop),
half of the cars controlled: the controlled vehicles leave the dropping lane before the zipper
(``sim.avoid_lane_drops``, on for taken-over vehicles) instead of merging inside it, where they
slowed and stopped and the main line's vehicles ran into them."""

from __future__ import annotations

import pandas as pd
import pytest

from sumo_cfs.scenarios import foreign
from sumo_cfs.scenarios.routes import read_net
from tests.sim.roads import drive

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")


@pytest.mark.parametrize("avoid", [None])
def test_controlled_vehicles_do_not_merge_inside_the_zipper(tmp_path, avoid):
    sumocfg = foreign.build("motorway", tmp_path, penetration=0.5, end=25.0)
    net = read_net(sumocfg.parent / "motorway.net.xml")
    drop_lane = next(c.getViaLaneID() for c in net.getLane("main_mid_0").getOutgoing())
    drive(tmp_path, sumocfg.name, {"vtypes": [foreign.CAV]}, 55.0, avoid_lane_drops=avoid)
    traj = pd.read_csv(tmp_path / "out" / "trajectories.csv")
    ctrl = traj[traj.controlled == 1]
    passed = set(ctrl[ctrl.lane_id.str.startswith("main_out")].vehicle_id)
    assert len(passed) >= 3  # controlled vehicles went through the lane drop
    inside = set(ctrl[ctrl.lane_id == drop_lane].vehicle_id)
    assert not inside, f"merged inside the zipper ({drop_lane}): {sorted(inside)}"
