"""Through real SUMO on netconvert roads, a car taken over in an awkward place: just past a lane's
start (SUMO reports its angle some 20 degrees off the lane there), it drives off along its lane and
not into the car beside it; past the point where its change off a lane that does not continue
should have started, it waits at the lane's end for a gap rather than merging into the stream."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from sumo_cfs.scenarios.plain_net import PlainNet
from tests.sim.roads import drive, lane_end, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

VTYPES = """<vType id="av" length="5" width="1.8" sigma="0"/>
    <vType id="bg" length="5" width="1.8" sigma="0"/>"""


def run(folder: Path, road: PlainNet, demand: str, duration: float
        ) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    write_road(folder, *road.texts(), f"<routes>\n    {VTYPES}\n{demand}</routes>\n")
    out = drive(folder, "road.sumocfg", {"vtypes": ["av"]}, duration).path
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    return traj, events, pd.read_csv(out / "summary.csv").iloc[0].to_dict()


def test_a_car_taken_over_at_a_lane_start_drives_along_its_lane(tmp_path):
    road = PlainNet(nodes={"a": (-200, -120), "b": (0, 0), "c": (300, 0)},
                    edges={"E0": ("a", "b", 2, 13.9), "E1": ("b", "c", 2, 13.9)})
    demand = """    <route id="r" edges="E1"/>
    <vehicle id="av0" type="av" route="r" depart="0" departPos="1" departLane="0" departSpeed="12"/>
    <vehicle id="beside" type="bg" route="r" depart="0" departPos="3" departLane="1"
             departSpeed="12"/>
"""
    traj, events, summary = run(tmp_path, road, demand, 8.0)
    av = traj[(traj.vehicle_id == "av0") & (traj.controlled == 1)].sort_values("time")
    assert len(av) > 50
    assert (av.lane_id == "E1_0").all()  # it never moves over into the lane beside
    moved = av[av.time > av.time.min()]  # the first row is SUMO's pose as it was taken over
    assert (moved.heading.abs() < math.radians(12)).all()  # about along the lane (east)
    assert summary["collisions_own"] == 0 and summary["collisions_sumo"] == 0


def test_a_car_taken_over_past_its_change_point_waits_for_a_gap(tmp_path):
    # a SUMO stream in the lane that continues, the car beside it past its change point
    stream = "\n".join(
        f'    <vehicle id="s{k}" type="bg" route="r" depart="0" departPos="{280 - 14 * k}" '
        f'departLane="0" departSpeed="10"/>' for k in range(8))
    demand = f"""    <route id="r" edges="E1 E2"/>
{stream}
    <vehicle id="av0" type="av" route="r" depart="0" departPos="268" departLane="1"
             departSpeed="6"/>
"""
    traj, events, summary = run(tmp_path, lane_end(300, 400, 13.9), demand, 30.0)
    mine = events[events.vehicle_id == "av0"]
    assert "merge_forced" not in set(mine.kind)
    accepted = mine[mine.kind == "merge_accepted"]
    assert len(accepted) == 1  # it waited, then took a gap behind the stream
    assert summary["collisions_own"] == 0 and summary["collisions_sumo"] == 0
    av = traj[(traj.vehicle_id == "av0") & (traj.controlled == 1)]
    assert "E2_0" in set(av.lane_id)  # and drove on
