"""A SUMO driver turning left off a priority road (or on a permissive green) stands at its internal
stop inside the junction, wholly beside the oncoming lane, waiting for the controlled car coming
along it. With ``planner.junction.waiting_inside`` (on in ``controlled:`` scenarios) the controlled
car goes, as its right of way says, and SUMO's driver follows; without it each waits for the other
for good. Real SUMO on a netconvert T junction, unsignalised and signalised."""

from __future__ import annotations

import pandas as pd
import pytest

from tests.sim.roads import drive, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

NODES = """<nodes><node id="w" x="0" y="0"/><node id="j" x="200" y="0" type="{}"/>
<node id="e" x="400" y="0"/><node id="s" x="200" y="-200"/></nodes>"""
EDGES = "<edges>" + "".join(
    f'<edge id="{k}" from="{k[0]}" to="{k[1]}" numLanes="1" speed="13.9" priority="{p}"/>'
    for k, p in (("wj", 2), ("je", 2), ("ej", 2), ("jw", 2), ("sj", 1), ("js", 1))) + "</edges>"
DEMAND = """<routes><vType id="av" length="5" width="1.8" sigma="0" speedDev="0"/>
<vType id="car" length="5" width="1.8" sigma="0" speedDev="0"/>
<vehicle id="left" type="car" depart="0" departSpeed="max"><route edges="ej js"/></vehicle>
<vehicle id="av0" type="av" depart="2.5" departSpeed="max"><route edges="wj je"/></vehicle>
</routes>"""


@pytest.mark.parametrize("junction", ["priority", "traffic_light"])
@pytest.mark.parametrize("waiting_inside", [True, False])
def test_a_left_turn_waiting_inside_lets_the_controlled_car_go(tmp_path, waiting_inside, junction):
    write_road(tmp_path, NODES.format(junction), EDGES, "", DEMAND)
    res = drive(tmp_path, "road.sumocfg", {"vtypes": ["av"]}, 40.0,
                planner={"junction": {"waiting_inside": waiting_inside}})
    traj = pd.read_csv(res.path / "trajectories.csv", dtype={"vehicle_id": str})
    events = pd.read_csv(res.path / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    av, left = traj[traj.vehicle_id == "av0"], traj[traj.vehicle_id == "left"]
    # the SUMO driver stood inside, at its internal stop, while the controlled car came
    held = events[(events.kind == "junction_hold") & (events.vehicle_id == "av0")]
    assert list(held.other_id) == ["left"]
    stood_inside = left[(left.lane_id == ":j_1_0") & (left.speed < 0.1)]
    assert len(stood_inside) > 0
    if waiting_inside:
        t_av, t_left = av[av.lane_id == "je_0"].time.min(), left[left.lane_id == "js_0"].time.min()
        assert t_av < 20.0 and t_av < t_left < 25.0  # the car first, then SUMO's driver
        assert (av.speed < 0.1).sum() == 0  # it slowed for the junction, never stood
        assert int(res.summary["collisions_own"]) == 0 and int(res.summary["collisions_sumo"]) == 0
    else:
        assert "je_0" not in set(av.lane_id) and "js_0" not in set(left.lane_id)
        assert (av.speed < 0.1).sum() > 200  # 20 s and more at its line
