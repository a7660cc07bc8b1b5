"""A movement whose internal lane turns back on itself at a vertex, though the lanes it joins
differ by a gentle turn (joined OpenStreetMap junctions give such shapes): no car with a
steering limit can drive it. A taken-over car is released before it, as before a turnaround,
and SUMO's driver, which has none, drives it on; it is not handed back."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import pandas as pd
import pytest

from sumo_cfs.scenarios.routes import read_net
from sumo_cfs.scenarios.turns import _via_shapes, movement_radius, steerable
from tests.sim.roads import drive, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

NODES = """<nodes><node id="a" x="0" y="0"/><node id="j" x="200" y="0"/>
<node id="c" x="288" y="180"/></nodes>"""
EDGES = """<edges><edge id="in" from="a" to="j" numLanes="1" speed="13.89"/>
<edge id="out" from="j" to="c" numLanes="1" speed="13.89"/></edges>"""
# heading east, the internal lane starts 145 degrees to the left, then swings round towards the
# outgoing lane, which heads 64 degrees left of the incoming one
CONNECTIONS = """<connections><connection from="in" to="out" fromLane="0" toLane="0"
shape="200,-1.6 192,4 199,6"/></connections>"""
DEMAND = """<routes>
    <vType id="cav" length="5" width="1.8" sigma="0" accel="2.6" decel="4.5"/>
    <route id="r" edges="in out"/>
    <vehicle id="k0" type="cav" route="r" depart="0" departPos="20" departSpeed="10"/>
</routes>
"""
MIN_RADIUS = 2.7 / math.tan(math.radians(45.0))  # the wheelbase over the steering limit's tangent


def test_a_kink_inside_the_junction_is_no_movement_a_car_can_steer(tmp_path):
    net = read_net(write_road(tmp_path, NODES, EDGES, CONNECTIONS, DEMAND))
    e_in, out = net.getEdge("in"), net.getEdge("out")
    conn = e_in.getOutgoing()[out][0]
    assert movement_radius(conn, _via_shapes(net, conn)) == 0.0  # one vertex: no radius
    assert steerable([e_in, out], MIN_RADIUS, net) == [e_in]


@pytest.mark.sumo
def test_a_car_before_a_kink_no_car_can_steer_is_released_not_handed_back(tmp_path):
    write_road(tmp_path, NODES, EDGES, CONNECTIONS, DEMAND)
    out = drive(tmp_path, "road.sumocfg", {"vtypes": ["cav"]}, 40.0).path
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "detail": str})
    assert not events.kind.isin(["handed_back", "removed", "recovered"]).any(), \
        events[events.kind != "plan_rejected"]
    # its plans along the kink turned it by 94-165 degrees a step: rejected, it stood in the
    # junction (40 such fallbacks in a row hand a car back)
    rejected = events.detail[events.kind == "plan_rejected"].fillna("")
    assert not rejected.str.contains("heading change").any(), rejected
    released = events[(events.kind == "released") & (events.vehicle_id == "k0")]
    assert len(released) == 1 and released.detail.iloc[0] == "lane=in_0"
    arrived = [el.get("id") for el in ET.parse(out / "tripinfo.xml").getroot().iter("tripinfo")]
    assert "k0" in arrived  # SUMO's driver took it through the junction
