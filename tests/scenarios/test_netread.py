"""Reading the artefacts of real-world networks (``nets.artefacts``): netconvert's one-point
internal lanes, a junction without ``<request>`` rows, a lane whose ``length`` is not its shape's,
and lanes a car may not use; then a short co-simulation on it under both planners."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import sumolib

from sumo_cfs.config import JunctionConfig, ScenarioConfig
from sumo_cfs.scenarios import foreign, lanes, shapes
from sumo_cfs.scenarios.conflicts import movements
from sumo_cfs.scenarios.routes import lane_route, read_net
from sumo_cfs.sim.junction_reader import JunctionReader
from sumo_cfs.sim.sumo.options import SumoOptions
from sumo_cfs.sim.sumo.session import SumoSession
from tests.sim.roads import run_yaml, write_sumocfg

from . import nets

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")
CFG = ScenarioConfig.model_validate({"controlled": {"id_prefix": "x"}, "route_files": ["x.rou.xml"]})


@pytest.fixture(scope="module")
def net_file(tmp_path_factory):
    return nets.artefacts(tmp_path_factory.mktemp("artefacts"))


def test_one_point_internal_lanes_become_paths_along_the_road(net_file):
    net = read_net(net_file)
    lane = net.getLane(":B_0_2")
    assert len({tuple(p) for p in lane.getShape()}) == 1  # netconvert's artefact
    pts = shapes.lane_points(lane)
    assert len(pts) == 2 and np.allclose(pts[1] - pts[0], [shapes.MIN_LENGTH, 0.0])
    # what failed at the start of every run on such a network: the protocol's movement paths,
    # and a route through the junction
    JunctionReader(None, movements(net_file), JunctionConfig())
    edges = [net.getEdge(e) for e in ("AB", "BC", "CD")]
    route = lane_route(net, edges, 3, None, CFG, 13.0, True)
    assert route.path.length > 290.0


def test_a_junction_without_request_rows_gets_conservative_foes(net_file):
    moves = movements(net_file)  # sumolib's areFoes raised KeyError on the unregulated C
    through_ns, through_we = moves[":C_0_0"], moves[":C_5_0"]
    assert through_we.key in through_ns.foes and through_ns.key in through_we.foes
    assert through_we.key in through_ns.yields_to and through_ns.key in through_we.yields_to
    left, merge = moves[":C_1_0"], moves[":C_5_1"]  # both into CD_1
    assert merge.key in left.foes
    assert moves[":C_5_1"].key not in moves[":C_5_0"].foes  # side by side, CD_0 and CD_1


def test_lane_positions_scale_as_sumo_scales_them(net_file):
    net = read_net(net_file)
    lane = net.getLane("BC_3")
    f = shapes.geometry_factor(lane)
    assert f == pytest.approx(95.3 / 80.0)
    assert shapes.geometry_factor(net.getLane("AB_3")) == 1.0
    with SumoSession.start(SumoOptions(net_file=net_file, step_length=0.1, seed=0)) as sumo:
        api = sumo.api
        api.route.add("r", ["AB", "BC", "CD"])
        api.vehicle.add("v", "r", departLane="3", departPos="10")
        sumo.step()
        api.vehicle.moveToXY("v", "BC", 3, 150.0, -4.8, 90.0, 2)
        sumo.step()
        assert api.vehicle.getLaneID("v") == "BC_3"
        pos = api.vehicle.getLanePosition("v")
        assert pos * f == pytest.approx(50.0, abs=0.01)  # 41.97 m of lane position
        bg = sumo.background()
        k = bg.ids.index("v")
        assert bg.length[k] == pytest.approx(5.0 * f)  # the arc length SUMO's car covers
        front = np.array([150.0, -4.8])
        assert np.hypot(bg.x[k] - (front[0] - 2.5 * f), bg.y[k] - front[1]) < 1e-6


def test_cars_keep_to_lanes_they_may_use(net_file):
    net = read_net(net_file)
    ab = net.getEdge("AB")
    assert lanes.usable(ab, "passenger") == {3, 4}
    assert lanes.reachable(ab, 4, "passenger") == {3, 4}
    assert lanes.reachable(ab, 1, "bicycle") == {1}  # the bus lane lies between
    edges = [net.getEdge(e) for e in ("AB", "BC", "CS")]
    for start in (3, 4):
        for preferred in (None, 0, 1, 2, 4):
            plan = lanes.lane_sequence(edges, start, preferred)
            assert all(i in (3, 4) for seq, _ in plan[:2] for i in seq)
    bike = lanes.lane_sequence([net.getEdge(e) for e in ("AB", "BC", "CD")], 1, 4, "bicycle")
    assert [seq for seq, _ in bike] == [[1], [1], [0]]


def test_no_change_is_planned_across_a_lane_the_car_may_not_use(tmp_path):
    net_file = foreign.netconvert(
        tmp_path / "bus.net.xml", '<nodes><node id="a" x="0" y="0"/><node id="b" x="200" y="0"/>'
        '<node id="c" x="400" y="0"/></nodes>',
        '<edges><edge id="E" from="a" to="b" numLanes="3"><lane index="1" allow="bus"/></edge>'
        '<edge id="F" from="b" to="c" numLanes="1"/></edges>',
        '<connections><connection from="E" to="F" fromLane="2" toLane="0"/></connections>')
    net = read_net(net_file)
    edges = [net.getEdge("E"), net.getEdge("F")]
    assert [seq for seq, _ in lanes.lane_sequence(edges, 2, 0)] == [[2], [0]]
    with pytest.raises(lanes.NotConnectedError, match="crossing a lane it may not use"):
        lanes.lane_sequence(edges, 0, None)  # lane 2 only across the bus lane
    assert [seq for seq, _ in lanes.lane_sequence(edges, 0, None, "bus")] == [[0, 1, 2], [0]]


DEMAND = """<routes>
    <vType id="car" vClass="passenger"/>
    <vType id="cav" vClass="passenger"/>
    <route id="east" edges="AB BC CD"/>
    <route id="south" edges="AB BC CS"/>
    <route id="cross" edges="NC CS"/>
    <route id="left" edges="NC CD"/>
    <vehicle id="c0" type="cav" route="east" depart="0" departLane="best" departSpeed="max"/>
    <vehicle id="c1" type="cav" route="south" depart="1" departLane="best" departSpeed="max"/>
    <vehicle id="s0" type="car" route="east" depart="2" departLane="best" departSpeed="max"/>
    <vehicle id="c2" type="cav" route="cross" depart="3" departLane="best" departSpeed="max"/>
    <vehicle id="s1" type="car" route="left" depart="4" departLane="best" departSpeed="max"/>
    <vehicle id="c3" type="cav" route="east" depart="5" departLane="best" departSpeed="max"/>
</routes>
"""


@pytest.mark.parametrize("planner", ["sumo", "cfs-dmpc"])
def test_a_run_on_the_artefacts(net_file, tmp_path, planner):
    write_sumocfg(tmp_path, "a", net_file, DEMAND)
    cfg = {"sumocfg": "a.sumocfg", "controlled": {"vtypes": ["cav"]},
           "planner": {"kind": planner}, "sim": {"duration": 25.0}}
    out = tmp_path / "out"
    summary = run_yaml(tmp_path / "a.yaml", cfg, out)
    assert summary["vehicles_controlled"] == 4
    # SUMO's own drivers do not yield to each other at an unregulated junction: only the
    # collisions with a controlled vehicle count here
    assert summary["collisions_own"] == 0 and summary["collisions_sumo_controlled"] == 0
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    ctrl = traj[traj.controlled == 1]
    used = set(ctrl.lane_id.dropna())
    assert used & {f"{e}_{i}" for e in ("AB", "BC") for i in range(3)} == set()
    assert {"BC_3", ":C_0_0"} <= used  # through the mismatched edge and the unregulated junction


def test_positions_on_a_curved_edge_convert_as_sumo_converts_them(tmp_path):
    """A quarter circle of radius 100 m with ``length="100"``: its two lanes share that length
    against 164.3 m and 159.5 m of shape, so each lane has its own factor."""
    arc = " ".join(f"{100 * np.sin(a):.3f},{100 - 100 * np.cos(a):.3f}"
                   for a in np.linspace(0.0, np.pi / 2, 31))
    net_file = foreign.netconvert(
        tmp_path / "curve.net.xml", '<nodes><node id="a" x="0" y="0"/><node id="b" x="100" '
        'y="100"/></nodes>', f'<edges><edge id="K" from="a" to="b" numLanes="2" length="100" '
        f'shape="{arc}"/></edges>', "", "--offset.disable-normalization", "true")
    net = read_net(net_file)
    factors = [shapes.geometry_factor(net.getLane(f"K_{i}")) for i in (0, 1)]
    assert factors[0] == pytest.approx(1.643, abs=0.01) and factors[1] == pytest.approx(1.595, abs=0.01)
    with SumoSession.start(SumoOptions(net_file=net_file, step_length=0.1, seed=0)) as sumo:
        api = sumo.api
        api.route.add("r", ["K"])
        api.vehicle.add("v", "r", departLane="0", departPos="10")
        sumo.step()
        for i, f in enumerate(factors):
            shape = net.getLane(f"K_{i}").getShape()
            for p in (10.0, 35.0, 60.0, 85.0):  # lane positions: at arc length p x f
                x, y = sumolib.geomhelper.positionAtShapeOffset(shape, p * f)
                api.vehicle.moveToXY("v", "K", i, x, y, keepRoute=2)
                sumo.step()
                assert api.vehicle.getLaneID("v") == f"K_{i}"
                assert api.vehicle.getLanePosition("v") == pytest.approx(p, abs=0.05)
