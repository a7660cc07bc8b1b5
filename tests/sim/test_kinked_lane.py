"""A lane whose polyline turns at a vertex, as OpenStreetMap imports' lanes do: SUMO's own cars turn
there at once, a controlled car with bounded lateral acceleration cannot and leaves the centreline
for a moment. Its bounded steps bring it back; its plans are not rejected for the offset, it is never handed
back."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tests.sim.roads import drive, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

NODES = """<nodes><node id="a" x="0" y="0"/><node id="b" x="130" y="84"/>
<node id="c" x="330" y="84"/></nodes>"""
# a 40 degree kink 30 m after the start, then a straight edge on
EDGES = """<edges><edge id="E1" from="a" to="b" numLanes="1" speed="13.89" shape="0,0 30,0 130,84"/>
<edge id="E2" from="b" to="c" numLanes="1" speed="13.89"/></edges>"""
# a two-way road turning right by 80 degrees 5 m after the start: a car departing at 8 m/s
# overshoots onto the opposite lane and stands there, beside its own
SHARP = """<nodes><node id="a" x="0" y="0"/><node id="b" x="22.4" y="-98.5"/>
<node id="c" x="22.4" y="-298.5"/></nodes>""", """<edges>
<edge id="E1" from="a" to="b" numLanes="1" speed="13.89" shape="0,0 5,0 22.4,-98.5"/>
<edge id="-E1" from="b" to="a" numLanes="1" speed="13.89" shape="22.4,-98.5 5,0 0,0"/>
<edge id="E2" from="b" to="c" numLanes="1" speed="13.89"/></edges>"""
DEMAND = """<routes>
    <vType id="cav" length="5" width="1.8" sigma="0" accel="2.6" decel="4.5"/>
    <route id="r" edges="E1 E2"/>
    <vehicle id="k0" type="cav" route="r" depart="0" departSpeed="{v}"/>
    <vehicle id="k1" type="cav" route="r" depart="4" departSpeed="{v}"/>
</routes>
"""


@pytest.mark.parametrize("net, v, plausible", [((NODES, EDGES), 13, True),
                                               (SHARP, 8, False)])
def test_a_car_past_a_kink_keeps_its_plans_and_its_route(tmp_path: Path, net, v,
                                                          plausible) -> None:
    """``plausible``: the kink is one its plans follow; past the sharp one the car stands beside
    its lane and recovers from there (it was handed back)."""
    write_road(tmp_path, *net, "<connections/>", DEMAND.format(v=v))
    out = drive(tmp_path, "road.sumocfg", {"vtypes": ["cav"]}, 30.0, "controlled",
                guard_from_plan_start=True).path
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "detail": str})
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    kinds = set(events.kind)
    assert "taken_over" in kinds
    assert not kinds & {"handed_back", "removed"}, events[events.kind != "plan_rejected"]
    if plausible:
        assert "recovered" not in kinds
        rejected = events.detail[events.kind == "plan_rejected"]
        assert not rejected.str.match("rejected: (speed|heading)").any(), rejected
    # both cars drove past the kink onto the next edge
    assert set(traj.vehicle_id[traj.lane_id.fillna("").str.startswith("E2")]) == {"k0", "k1"}
