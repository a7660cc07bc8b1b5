"""Through real SUMO on a netconvert motorway with a road crossing it on a bridge (two edges whose
shapes cross where no junction joins them): a taken-over car drives under a stream of SUMO's cars
on the bridge at its speed (``sim.grade_separation``); without the rule it takes them for cars in
its lane, brakes hard and its footprint check counts the bridge's cars as collisions."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from sumo_cfs.sim.levels import Levels
from tests.sim.roads import drive, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

NODES = """<nodes><node id="a" x="0" y="0"/><node id="b" x="700" y="0"/>
<node id="c" x="300" y="-300"/><node id="d" x="300" y="300"/></nodes>"""
EDGES = """<edges><edge id="M" from="a" to="b" numLanes="1" speed="20"/>
<edge id="B" from="c" to="d" numLanes="1" speed="15"/></edges>"""
# the bridge's stream crosses the motorway (300 m from each end of both) from 20 s on, every 1.5 s
# (the car departs at 5 s at 20 m/s: it reaches the bridge at 20 s)
STREAM = "\n".join(f'    <vehicle id="s{k}" type="bg" route="rb" depart="{1.5 * k}" departSpeed="15"/>'
                   + ('\n    <vehicle id="av0" type="av" route="rm" depart="5" departSpeed="20"/>'
                      if k == 3 else "") for k in range(10))
DEMAND = f"""<routes>
    <vType id="av" length="5" width="1.8" sigma="0" speedFactor="1" maxSpeed="20"/>
    <vType id="bg" length="5" width="1.8" sigma="0" speedFactor="1"/>
    <route id="rm" edges="M"/>
    <route id="rb" edges="B"/>
{STREAM}
</routes>
"""


def run(folder: Path, **sim) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    write_road(folder, NODES, EDGES, "", DEMAND)
    out = drive(folder, "road.sumocfg", {"vtypes": ["av"]}, 32.0, **sim).path
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    return traj, events, pd.read_csv(out / "summary.csv").iloc[0].to_dict()


def test_the_bridge_is_another_level_and_the_road_itself_is_not(tmp_path):
    net = write_road(tmp_path, NODES, EDGES, "", DEMAND)
    levels = Levels(net)
    assert levels.road_distance("M_0", "B_0") == float("inf")  # no way between them
    assert levels.apart("M_0", "B_0", 3.0)
    assert not levels.apart("M_0", "M_0", 3.0) and not levels.apart("M_0", ":b_0_0", 3.0)


def test_a_ramp_between_the_levels_is_a_long_way_round_and_a_junction_is_one_level(tmp_path):
    """The bridge joined to the motorway by a ramp from the motorway's end: the two roads are
    connected, but far further along the roads than in the plane; two roads crossing at a
    junction share it."""
    nodes = NODES.replace("</nodes>", '<node id="j" x="1000" y="0"/><node id="e" x="1000" y="-200"/>'
                          '<node id="f" x="1000" y="200"/></nodes>')
    edges = EDGES.replace("</edges>", '<edge id="R" from="b" to="d" numLanes="1" speed="15"/>'
                          '<edge id="M2" from="b" to="j" numLanes="1" speed="20"/>'
                          '<edge id="C" from="e" to="j" numLanes="1" speed="15"/>'
                          '<edge id="C2" from="j" to="f" numLanes="1" speed="15"/></edges>')
    levels = Levels(write_road(tmp_path, nodes, edges, "", DEMAND))
    assert 400 < levels.road_distance("M_0", "B_0") < 600  # over the ramp
    assert levels.apart("M_0", "B_0", 3.0) and not levels.apart("M_0", "B_0", 300.0)
    assert levels.road_distance("M2_0", "C_0") == 0.0 and not levels.apart("M2_0", "C_0", 0.0)
    assert not levels.apart("M2_0", "C2_0", 0.0)


def test_a_car_drives_under_the_bridge_at_its_speed(tmp_path):
    traj, events, summary = run(tmp_path)
    av = traj[(traj.vehicle_id == "av0") & (traj.controlled == 1)]
    assert av.x.max() > 400  # it passed under the bridge
    assert av.speed.min() > 19.0
    assert "emergency_brake" not in set(events.kind)
    assert summary["collisions_own"] == 0
    # SUMO itself maps the moved car onto the bridge's lane while its front crosses that lane's
    # centreline (moveToXY's nearest lane; a lane hint does not change it) and reports the car
    # there: left open, at most those two steps
    on_bridge = av[av.lane_id == "B_0"]
    assert len(on_bridge) <= 2 and summary["collisions_sumo"] <= 1


def test_without_the_rule_the_bridge_stops_it(tmp_path):
    """The behaviour the switch replaces (``grade_separation: false``)."""
    traj, events, summary = run(tmp_path, grade_separation=False)
    av = traj[(traj.vehicle_id == "av0") & (traj.controlled == 1)]
    assert "emergency_brake" in set(events.kind) and summary["collisions_own"] >= 1
    assert av.speed.min() < 17.0
