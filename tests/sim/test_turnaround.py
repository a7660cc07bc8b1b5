"""A taken-over car whose SUMO route turns round at a dead end (a turn about a lane width across,
tighter than any car can steer) is released before the turn, as at its route's end, and SUMO's
driver turns it: through real SUMO on a netconvert street, it arrives instead of standing turned
in the junction."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pandas as pd
import pytest

from sumo_cfs.scenarios.routes import read_net
from sumo_cfs.scenarios.turns import movement_radius, steerable
from tests.sim.roads import drive, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

NODES = """<nodes><node id="a" x="0" y="0"/><node id="b" x="200" y="0"/>
<node id="c" x="200" y="-150"/></nodes>"""
EDGES = """<edges><edge id="in" from="a" to="b" numLanes="1" speed="13.9"/>
<edge id="back" from="b" to="a" numLanes="1" speed="13.9"/>
<edge id="down" from="b" to="c" numLanes="1" speed="13.9"/></edges>"""
CONNECTIONS = """<connections><connection from="in" to="back"/><connection from="in" to="down"/>
</connections>"""  # the turnaround, which netconvert leaves out here by default
DEMAND = """<routes>
    <vType id="av" length="5" width="1.8" sigma="0"/>
    <route id="turn" edges="in back"/>
    <vehicle id="av0" type="av" route="turn" depart="0" departPos="20" departSpeed="10"/>
</routes>
"""


def build(folder: Path) -> Path:
    return write_road(folder, NODES, EDGES, CONNECTIONS, DEMAND, name="street")


def test_a_turnaround_is_no_movement_a_car_can_steer(tmp_path):
    net = read_net(build(tmp_path))
    e_in, back, down = (net.getEdge(e) for e in ("in", "back", "down"))
    radius = 2.7 / math.tan(math.radians(45.0))  # the wheelbase over the steering limit's tangent
    assert max(movement_radius(c) for c in e_in.getOutgoing()[back]) < radius
    assert movement_radius(e_in.getOutgoing()[down][0]) == math.inf  # a right turn
    assert steerable([e_in, back], radius) == [e_in]
    assert steerable([e_in, down], radius) == [e_in, down]


def test_a_car_taken_over_before_a_turnaround_is_released_and_arrives(tmp_path):
    build(tmp_path)
    out = drive(tmp_path, "street.sumocfg", {"vtypes": ["av"]}, 60.0).path
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    released = events[(events.kind == "released") & (events.vehicle_id == "av0")]
    assert len(released) == 1 and released.detail.iloc[0] == "lane=in_0"
    assert not events.kind.isin(["handed_back", "removed", "collision_own"]).any()
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    ctrl = traj[(traj.vehicle_id == "av0") & (traj.controlled == 1)]
    assert (ctrl.lane_id == "in_0").all() and (ctrl.heading.abs() < math.radians(60)).all()
    arrived = [el.get("id") for el in ET.parse(out / "tripinfo.xml").getroot().iter("tripinfo")]
    assert "av0" in arrived  # SUMO turned it round and drove it home
