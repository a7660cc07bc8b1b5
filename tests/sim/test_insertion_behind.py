"""SUMO's drivers behind a taken-over car: inserted behind it as they would be behind SUMO's own
driver of it, and a ramp car is not held at a junction by a SUMO car on the neighbouring lane
beside it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import sumo_cfs
from sumo_cfs.planning.side_by_side import side_by_side
from tests.sim.roads import PLANNER, drive, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

STRAIGHT = ('<nodes><node id="a" x="0" y="0"/><node id="b" x="1500" y="0"/></nodes>',
            '<edges><edge id="E" from="a" to="b" numLanes="1" speed="22.22"/></edges>')
# a one-lane ramp joining a one-lane main road: the ramp's lane becomes the right lane of a
# two-lane edge, the main road's its left lane (the two internal lanes run side by side)
RAMP = ("""<nodes><node id="m" x="0" y="0"/><node id="r" x="150" y="-60"/>
<node id="j" x="400" y="0"/><node id="e" x="900" y="0"/></nodes>""",
        """<edges><edge id="main" from="m" to="j" numLanes="1" speed="22.22" priority="3"/>
<edge id="ramp" from="r" to="j" numLanes="1" speed="22.22" priority="1"
      shape="150,-60 250,-4 400,-4"/>
<edge id="on" from="j" to="e" numLanes="2" speed="22.22" priority="3"/></edges>""",
        """<connections><connection from="ramp" to="on" fromLane="0" toLane="0"/>
<connection from="main" to="on" fromLane="0" toLane="1"/></connections>""")
VTYPES = """<vType id="cav" length="5" width="1.8" sigma="0" accel="2.6" decel="4.5" speedFactor="1"/>
    <vType id="car" length="5" width="1.8" sigma="0" accel="2.6" decel="4.5" speedFactor="1"/>"""


def _first_speeds(out: Path) -> dict[str, float]:
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    return traj.groupby("vehicle_id").speed.first().to_dict()


@pytest.mark.sumo
def test_a_car_departs_behind_a_taken_over_car_at_the_speed_it_would_behind_sumos(tmp_path):
    """A SUMO car departing 1 s behind a taken-over one, at ``departSpeed="max"``: SUMO inserts
    it at the speed that is safe behind its leader, taking the leader's ``decel`` for what it can
    brake. At 1000 m/s^2 (what the take-over had set) it was inserted at 8 m/s behind a car at
    22 m/s, and every insertion behind it came later (a ramp's controlled insertions at 88 % of
    SUMO's drivers')."""
    demand = f"""<routes>{VTYPES}<route id="r" edges="E"/>
    <vehicle id="k0" type="cav" route="r" depart="0" departSpeed="max"/>
    <vehicle id="f" type="car" route="r" depart="1" departSpeed="max"/></routes>"""
    speeds = {}
    for planner in ("cfs-dmpc", "sumo"):
        folder = tmp_path / planner
        folder.mkdir()
        write_road(folder, *STRAIGHT, "<connections/>", demand)
        speeds[planner] = _first_speeds(_drive(folder, 8.0, planner))
    assert speeds["sumo"]["f"] > 15.0  # SUMO's driver ahead: inserted near the limit
    assert speeds["cfs-dmpc"]["f"] >= 0.9 * speeds["sumo"]["f"], speeds


def _drive(folder: Path, duration: float, planner: str) -> Path:
    """The road of ``folder`` with the ``cav`` cars under ``planner`` (as :func:`drive` runs it)."""
    cfg = {"sumocfg": "road.sumocfg", "controlled": {"vtypes": ["cav"]},
           "planner": {**PLANNER, "kind": planner},
           "sim": {"T_r": 0.1, "tracking": "controller", "lane_keeping": True,
                   "road_bounds": False, "duration": duration, "seed": 0},
           "outputs": {"plans": False, "trajectories": "all"}}
    path = folder / "run.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return sumo_cfs.run(path, out=folder / "out").path


def test_neighbouring_lanes_run_side_by_side_crossing_paths_do_not():
    """The junction protocol's near movements leave out paths side by side."""
    straight = np.array([[0.0, 0.0], [4.0, 0.0]])
    assert side_by_side(straight, straight + [0.0, 3.2])  # neighbouring lanes
    assert side_by_side(np.array([[0.0, -3.7], [1.0, -3.4], [4.0, -3.2]]), straight)  # a ramp's
    assert not side_by_side(straight, straight + [0.0, 2.2])  # too close for two cars
    assert not side_by_side(straight, straight[::-1] + [0.0, 3.2])  # opposite ways
    assert not side_by_side(straight, np.array([[2.0, 3.0], [2.0, -3.0]]))  # crossing


@pytest.mark.sumo
def test_a_ramp_car_is_not_held_for_the_main_roads_car_beside_it(tmp_path):
    """The ramp's lane and the main road's run side by side through the junction; SUMO's rows
    make them no foes. A SUMO car on the main road's lane beside the controlled ramp car held
    it at the ramp's end (a near movement), where SUMO's driver drives on (on a motorway's ramp
    from 22 to 7 m/s)."""
    cars = [(k * 1.5, f'<vehicle id="m{k}" type="car" route="m" depart="{k * 1.5:.1f}" '
                       'departSpeed="max"/>') for k in range(8)]
    cars.append((3.2, '<vehicle id="k0" type="cav" route="r" depart="3.2" departSpeed="max"/>'))
    demand = (f'<routes>{VTYPES}<route id="m" edges="main on"/><route id="r" edges="ramp on"/>'
              + "".join(v for _, v in sorted(cars)) + "</routes>")
    write_road(tmp_path, *RAMP, demand)
    out = drive(tmp_path, "road.sumocfg", {"vtypes": ["cav"]}, 30.0).path
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "detail": str})
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    assert "taken_over" in set(events.kind)
    assert "junction_hold" not in set(events.kind), events[events.kind == "junction_hold"]
    k0 = traj[traj.vehicle_id == "k0"]
    assert set(k0.lane_id.fillna("")) >= {"ramp_0", "on_0"}  # it drove through the junction
