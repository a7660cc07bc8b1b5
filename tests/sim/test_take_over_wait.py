"""Through real SUMO on a netconvert road: a car that departs at speed a few metres before the end
of a lane it must leave, a SUMO stream in the lane beside, stays SUMO's until it is on a lane that
leads on (``sim.take_over_wait``); taken over there, its change squeezed into what is left of the
lane took it into the stream."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tests.sim.roads import drive, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

NODES = """<nodes><node id="a" x="0" y="0"/><node id="b" x="300" y="0"/>
<node id="c" x="700" y="0"/></nodes>"""
EDGES = """<edges><edge id="E1" from="a" to="b" numLanes="2" speed="13.9"/>
<edge id="E2" from="b" to="c" numLanes="2" speed="13.9"/></edges>"""
CONNECTIONS = """<connections><connection from="E1" to="E2" fromLane="0" toLane="0"/>
</connections>"""
# a SUMO stream in the lane that continues, then the car beside it, 12 m before its lane's end at
# 10 m/s: it can stop at the lane's end (SUMO inserts it), not at the merge's hold points
STREAM = "\n".join(
    f'    <vehicle id="s{k}" type="bg" route="r" depart="0" departPos="{294 - 12 * k}" '
    f'departLane="0" departSpeed="10"/>' for k in range(8))
DEMAND = f"""<routes>
    <vType id="av" length="5" width="1.8" sigma="0"/>
    <vType id="bg" length="5" width="1.8" sigma="0"/>
    <route id="r" edges="E1 E2"/>
{STREAM}
    <vehicle id="av0" type="av" route="r" depart="1" departPos="284" departLane="1"
             departSpeed="10"/>
</routes>
"""


def run(folder: Path, **sim) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    write_road(folder, NODES, EDGES, CONNECTIONS, DEMAND)
    out = drive(folder, "road.sumocfg", {"vtypes": ["av"]}, 25.0, **sim).path
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    return traj, events, pd.read_csv(out / "summary.csv").iloc[0].to_dict()


def test_a_car_that_cannot_stop_before_its_change_is_taken_over_once_it_leads_on(tmp_path):
    traj, events, summary = run(tmp_path)
    mine = events[events.vehicle_id == "av0"]
    kinds = list(mine.kind)
    assert "merge_forced" not in kinds
    assert kinds[0] == "take_over_deferred" and "taken_over" in kinds
    taken = float(mine[mine.kind == "taken_over"].time.iloc[0])
    av = traj[(traj.vehicle_id == "av0") & (traj.controlled == 1)]
    assert av.time.min() == pytest.approx(taken)
    assert not av.lane_id.eq("E1_1").any()  # SUMO changed it; it was taken over on a lane on
    assert summary["collisions_own"] == 0 and summary["collisions_sumo"] == 0
    assert summary["vehicles_handed_back"] == 0 and "E2_0" in set(av.lane_id)  # it drove on


def test_without_the_wait_it_drifts_into_the_stream(tmp_path):
    """The behaviour the switch replaces (``take_over_wait: false``): taken over at once, its
    change squeezed into the 13.5 m left before the hold point, it runs into the stream."""
    _, events, summary = run(tmp_path, take_over_wait=False)
    mine = events[events.vehicle_id == "av0"]
    assert mine.kind.iloc[0] == "taken_over"
    assert summary["collisions_own"] >= 1
