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
import yaml

import sumo_cfs
from sumo_cfs.scenarios import foreign
from sumo_cfs.scenarios.routes import read_net
from sumo_cfs.scenarios.turns import movement_radius, steerable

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
    net = foreign.netconvert(folder / "street.net.xml", NODES, EDGES, CONNECTIONS)
    (folder / "demand.rou.xml").write_text(DEMAND)
    (folder / "street.sumocfg").write_text(
        '<configuration><input><net-file value="street.net.xml"/>'
        '<route-files value="demand.rou.xml"/></input></configuration>')
    return net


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
    cfg = {"sumocfg": "street.sumocfg", "controlled": {"vtypes": ["av"]},
           "planner": {"H": 20, "T_s": 0.1, "r": 2.5, "time_gap": 1.0, "ignore_behind": True,
                       "sensing_radius": 60},
           "sim": {"T_r": 0.1, "tracking": "controller", "lane_keeping": True,
                   "road_bounds": False, "duration": 60.0, "seed": 0},
           "outputs": {"plans": False, "trajectories": "all"}}
    (tmp_path / "run.yaml").write_text(yaml.safe_dump(cfg))
    out = tmp_path / "out"
    sumo_cfs.run(tmp_path / "run.yaml", out=out)
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    released = events[(events.kind == "released") & (events.vehicle_id == "av0")]
    assert len(released) == 1 and released.detail.iloc[0] == "lane=in_0"
    assert not events.kind.isin(["handed_back", "removed", "collision_own"]).any()
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    ctrl = traj[(traj.vehicle_id == "av0") & (traj.controlled == 1)]
    assert (ctrl.lane_id == "in_0").all() and (ctrl.heading.abs() < math.radians(60)).all()
    arrived = [el.get("id") for el in ET.parse(out / "tripinfo.xml").getroot().iter("tripinfo")]
    assert "av0" in arrived  # SUMO turned it round and drove it home
