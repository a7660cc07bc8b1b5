"""Lane permissions on a city road (``nets.permissions``: a sidewalk, a bike lane, a bus lane, a
tram lane and lane changes the network forbids): the lanes planned for a car, and a short
co-simulation with controlled cars among pedestrians, bicycles, a bus, a truck, a trailer and a
tram, under ``planner: sumo`` and ``cfs-dmpc``."""

from __future__ import annotations

import gzip

import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from sumo_cfs.cli import main
from sumo_cfs.scenarios import lanes
from sumo_cfs.scenarios.changes import may_change
from sumo_cfs.scenarios.routes import read_net
from tests.sim.roads import route_file, write_sumocfg

from . import nets

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")


@pytest.fixture(scope="module")
def net_file(tmp_path_factory):
    return nets.permissions(tmp_path_factory.mktemp("permissions"))


def test_changes_only_where_the_network_allows(net_file):
    net = read_net(net_file)
    ab, bc, cd, ce = (net.getEdge(e) for e in ("AB", "BC", "CD", "CE"))
    assert not may_change(ab.getLane(4), False, "passenger") and may_change(ab.getLane(4), False,
                                                                             "bus")
    assert lanes.usable(ab, "passenger") == {3, 4} and lanes.usable(ab, "tram") == {3, 4, 5}
    assert lanes.reachable(ab, 3, "passenger") == {3, 4}
    assert lanes.reachable(ab, 4, "passenger") == {4}  # no change right from AB_4
    assert lanes.reachable(bc, 0, "passenger") == {0} and lanes.reachable(bc, 0, "bus") == {0, 1}
    # BC_0 does not lead to CD for a car, so the change is made on AB, where it is allowed
    assert [s for s, _ in lanes.lane_sequence([ab, bc, cd], 3, None)] == [[3, 4], [1], [0]]
    assert [s for s, _ in lanes.lane_sequence([ab, bc, cd], 4, 3)] == [[4], [1], [0]]
    assert [s for s, _ in lanes.lane_sequence([ab, bc, ce], 4, None)] == [[4], [1, 0], [0]]
    with pytest.raises(lanes.NotConnectedError, match="where the network forbids it"):
        lanes.lane_sequence([bc, cd], 0, None)
    assert [s for s, _ in lanes.lane_sequence([bc, cd], 0, None, "bus")] == [[0, 1], [0]]


DEMAND = route_file(
    {"car": {"vClass": "passenger"}, "cav": {"vClass": "passenger"}, "bus": {"vClass": "bus"},
     "bike": {"vClass": "bicycle"}, "truck": {"vClass": "truck", "length": 12},
     "trailer": {"vClass": "trailer", "length": 16.5}, "tram": {"vClass": "tram", "length": 30}},
    {"bus0": ("AB BC CD", "bus", 0, 2, 5), "bike0": ("AB BC CE", "bike", 0, 1, 5),
     "tram0": ("AB", "tram", 0, 5, 40), "cav0": ("AB BC CD", "cav", 0, 3, 20),
     "cav1": ("AB BC CE", "cav", 0, 4, 50), "car0": ("AB BC CD", "car", 1, 4, 10),
     "cav2": ("AB BC CE", "cav", 2, 3, 10), "truck0": ("AB BC CE", "truck", 4, 3, 15),
     "trailer0": ("AB BC CD", "trailer", 5, 4, 15), "cav3": ("AB BC CD", "cav", 7, 3, 10)},
    {"p0": (0, 5, "AB BC CE"), "p1": (1, 20, "AB BC CD")}, departSpeed="max")


ROUTES = {"cav0": ("AB", "BC", "CD"), "cav1": ("AB", "BC", "CE"), "cav2": ("AB", "BC", "CE"),
          "cav3": ("AB", "BC", "CD")}


@pytest.mark.parametrize("planner", ["sumo", "cfs-dmpc"])
def test_controlled_cars_among_multimodal_traffic_keep_to_their_lanes(net_file, tmp_path,
                                                                      planner):
    write_sumocfg(tmp_path, "p", net_file, DEMAND)
    config = tmp_path / "p.yaml"
    config.write_text(yaml.safe_dump({
        "sumocfg": "p.sumocfg", "controlled": {"vtypes": ["cav"]},
        "planner": {"kind": planner}, "sim": {"duration": 60.0}}))
    checked = CliRunner().invoke(main, ["validate", str(config)])
    assert checked.exit_code == 0, checked.output
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["run", str(config), "--out", str(out), "--quiet"])
    assert result.exit_code == 0 and result.exception is None, f"{result.exception!r}\n{result.output}"
    summary = pd.read_csv(out / "summary.csv").iloc[0]
    assert summary.vehicles_controlled == 4
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    assert set(traj[traj.controlled == 1].vehicle_id) == {"cav0", "cav1", "cav2", "cav3"}
    assert {"bus0", "bike0", "tram0", "truck0", "trailer0"} <= set(traj.vehicle_id)
    net = read_net(net_file)
    for vid, rows in traj[traj.controlled == 1].groupby("vehicle_id"):
        seq = [ln for ln in rows.sort_values("time").lane_id.dropna() if not ln.startswith(":")]
        assert all(net.getLane(ln).allows("passenger") for ln in seq), f"{vid}: {set(seq)}"
        for a, b in zip(seq, seq[1:], strict=False):
            la, lb = net.getLane(a), net.getLane(b)
            if la.getEdge() is lb.getEdge() and la is not lb:  # a lane change, one lane at a time
                assert abs(la.getIndex() - lb.getIndex()) == 1, f"{vid}: {a} -> {b}"
                assert may_change(la, lb.getIndex() > la.getIndex(), "passenger"), f"{vid}: {a} -> {b}"
        route = ROUTES[vid]
        assert {net.getLane(ln).getEdge().getID() for ln in seq} <= set(route), f"{vid}: {seq}"
        assert seq[-1] == f"{route[-1]}_0", f"{vid} ends on {seq[-1]}"
    if planner == "sumo":
        assert summary.collisions_own == 0 and summary.collisions_sumo_controlled == 0


def test_lane_change_permissions_are_read_from_a_gzipped_network(net_file, tmp_path):
    packed = tmp_path / "permissions.net.xml.gz"
    packed.write_bytes(gzip.compress(net_file.read_bytes()))
    ab = read_net(packed).getEdge("AB")
    assert lanes.reachable(ab, 4, "passenger") == {4} and lanes.reachable(ab, 3, "passenger") == {3, 4}


def test_the_corridor_spans_only_lanes_the_car_may_use(net_file):
    net = read_net(net_file)
    edges = [net.getEdge(e) for e in ("AB", "BC", "CD")]
    plan = lanes.lane_sequence(edges, 4, None)
    w = 0.9
    # from AB_4's centre: lanes 0-3 to its right and the tram lane to its left only without a
    # vClass; with one, not even lane 3 (a car may not change back from it into AB_4)
    for vclass, right, left in (("passenger", 1.6, 1.6),
                                (None, 3.2 + 3.2 + 1.5 + 2.0 + 1.6, 1.6 + 3.2)):
        geo = lanes.build(net, edges, plan, w, lambda _: 30.0, 10.0, vclass=vclass)
        assert (geo.lo[0], geo.hi[0]) == pytest.approx((-right + w, left - w))
    bc = net.getEdge("BC")  # BC_1 and BC_0: a car changes right freely, and not back
    assert lanes._bounds(bc, 1, w, "passenger") == pytest.approx((-1.6 + w, 1.6 - w))
    grid = net.getEdge("CD")
    assert lanes._bounds(grid, 0, w, "passenger") == lanes._bounds(grid, 0, w)
