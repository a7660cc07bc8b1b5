"""The bundled SUMO networks: geometry, reproducible rebuild, and a real SUMO run on each."""

from __future__ import annotations

import contextlib
import math
import re
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

sumolib = pytest.importorskip("sumolib")
libsumo = pytest.importorskip("libsumo")

from sumo_cfs.scenarios import networks  # noqa: E402

# sumolib warns once per lookup that the optional 'rtree' index is missing.
pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

HALF_LENGTH = 1.9  # the paper's l: SUMO's position is the front bumper, centre + l ahead
TOL = 1e-6

# The paper's start points (vehicle centres), the approach lane each lies on, and its heading
# (SUMO angle: degrees clockwise from north).
HIGHWAY_STARTS = [  # overtaking scenario
    ((0.0, 0.0), "highway_1", 90.0),
    ((15.0, 0.0), "highway_1", 90.0),
    ((20.0, -4.0), "highway_0", 90.0),
    ((25.0, 0.0), "highway_1", 90.0),
]
INTERSECTION_STARTS = [
    ((2.0, 0.0), "S2C_0", 0.0),
    ((-2.0, 50.0), "N2C_0", 180.0),
    ((-25.0, 23.0), "W2C_0", 90.0),
    ((25.0, 27.0), "E2C_0", 270.0),
]
# Straight-through routes from each approach.
INTERSECTION_ROUTES = {"S2C": "C2N", "N2C": "C2S", "W2C": "C2E", "E2C": "C2W"}


@pytest.fixture(scope="module")
def rebuilt(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out_dir = tmp_path_factory.mktemp("nets")
    return {name: networks.build_network(name, out_dir) for name in networks.NETWORK_NAMES}


def _read(path: Path):
    return sumolib.net.readNet(str(path), withInternal=True)


def _nets(rebuilt: dict[str, Path], name: str) -> list[tuple[str, object]]:
    return [("rebuilt", _read(rebuilt[name])), ("committed", _read(networks.bundled_net(name)))]


def _front(centre: tuple[float, float], angle_deg: float) -> tuple[float, float]:
    a = math.radians(angle_deg)
    return centre[0] + HALF_LENGTH * math.sin(a), centre[1] + HALF_LENGTH * math.cos(a)


# ---------------------------------------------------------------------------- build machinery


def test_bundled_dir_and_sources_exist() -> None:
    repo_networks = Path(__file__).resolve().parents[2] / "networks"  # tests/scenarios/ -> repo
    assert repo_networks == networks.BUNDLED_NETWORKS_DIR
    assert (networks.BUNDLED_NETWORKS_DIR / "README.md").is_file()
    for name in networks.NETWORK_NAMES:
        src = networks.source_dir(name)
        for suffix in ("nod.xml", "edg.xml", "net.xml"):
            assert (src / f"{name}.{suffix}").is_file()
    with pytest.raises(KeyError):
        networks.source_dir("roundabout")


def test_netconvert_command(tmp_path: Path) -> None:
    out = tmp_path / "x.net.xml"
    argv = networks.netconvert_command("intersection", out)
    assert Path(argv[0]).name.startswith("netconvert")
    assert Path(argv[0]).is_file()
    opts = dict(zip(argv[1::2], argv[2::2], strict=True))
    assert opts["--offset.disable-normalization"] == "true"
    assert opts["--no-turnarounds"] == "true"
    assert opts["--no-internal-links"] == "false"
    assert opts["--output-file"] == str(out)
    assert Path(opts["--node-files"]).is_file() and Path(opts["--edge-files"]).is_file()


def test_rebuild_is_reproducible(rebuilt: dict[str, Path], tmp_path: Path) -> None:
    """Two rebuilds give the same bytes; the header has no timestamp and no directories."""
    for name, first in rebuilt.items():
        second = networks.build_network(name, tmp_path)
        text = first.read_text(encoding="utf-8")
        assert second.read_bytes() == first.read_bytes()
        header = text[: text.index("<net ")]
        assert "generated on" not in header
        assert re.search(r"\d{4}-\d\d-\d\dT\d\d:\d\d", header) is None
        assert f'<output-file value="{name}.net.xml"/>' in header
        assert str(tmp_path) not in text and str(networks.BUNDLED_NETWORKS_DIR) not in text
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        f"{n}.net.xml" for n in rebuilt
    ), "temporary files left behind"


def test_rebuild_equals_committed_bytes(rebuilt: dict[str, Path]) -> None:
    """With the netconvert that built the committed files, a rebuild is byte-identical."""
    version = subprocess.run(
        [networks.sumo_binary("netconvert"), "--version"], capture_output=True, text=True
    ).stdout.splitlines()[0]
    for name, path in rebuilt.items():
        committed = networks.bundled_net(name).read_text(encoding="utf-8")
        if f"by {version}" not in committed.split("\n", 4)[2]:
            pytest.skip(f"committed nets were built by another netconvert than {version!r}")
        assert path.read_text(encoding="utf-8") == committed, f"{name}.net.xml is stale"


def _geometry(net) -> dict:
    lanes = {}
    connections = set()
    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            lanes[lane.getID()] = (
                lane.getIndex(),
                lane.getWidth(),
                round(lane.getLength(), 6),
                lane.getSpeed(),
                tuple((round(x, 6), round(y, 6)) for x, y in lane.getShape()),
            )
        for to_edge, conns in edge.getOutgoing().items():
            for c in conns:
                connections.add((edge.getID(), to_edge.getID(), c.getViaLaneID(), c.getDirection()))
    nodes = {
        n.getID(): (n.getType(), n.getCoord(), tuple(map(tuple, n.getShape())))
        for n in net.getNodes()
    }
    return {"lanes": lanes, "nodes": nodes, "connections": connections}


def test_rebuilt_geometry_equals_committed(rebuilt: dict[str, Path]) -> None:
    for name, path in rebuilt.items():
        assert _geometry(_read(path)) == _geometry(_read(networks.bundled_net(name))), name


# ---------------------------------------------------------------------------- highway


def test_highway_geometry(rebuilt: dict[str, Path]) -> None:
    for label, net in _nets(rebuilt, "highway"):
        normal = [e for e in net.getEdges(withInternal=True) if e.getFunction() != "internal"]
        assert [e.getID() for e in normal] == ["highway"], label
        lanes = normal[0].getLanes()
        assert [(lane.getID(), lane.getIndex()) for lane in lanes] == [
            ("highway_0", 0),
            ("highway_1", 1),
            ("highway_2", 2),
        ]
        for lane, y in zip(lanes, (-4.0, 0.0, 4.0), strict=True):
            shape = lane.getShape()
            assert lane.getWidth() == pytest.approx(4.0)
            assert all(abs(py - y) < TOL for _, py in shape), (label, lane.getID(), shape)
            assert shape[0][0] == pytest.approx(-100.0) and shape[-1][0] == pytest.approx(3000.0)
            assert lane.getLength() >= 2000.0
            assert lane.getSpeed() >= 55.0  # the paper's 50 m/s overtaker is never capped


# ---------------------------------------------------------------------------- intersection

APPROACH_AXES = {  # lane -> (coordinate index that is constant, its value)
    "S2C_0": (0, 2.0), "C2N_0": (0, 2.0),
    "N2C_0": (0, -2.0), "C2S_0": (0, -2.0),
    "W2C_0": (1, 23.0), "C2E_0": (1, 23.0),
    "E2C_0": (1, 27.0), "C2W_0": (1, 27.0),
}  # fmt: skip


def test_intersection_geometry(rebuilt: dict[str, Path]) -> None:
    for label, net in _nets(rebuilt, "intersection"):
        centre = net.getNode("C")
        assert centre.getType() == "allway_stop", label
        assert centre.getCoord()[:2] == pytest.approx((0.0, 25.0))
        normal = {
            lane.getID(): lane
            for e in net.getEdges(withInternal=True)
            if e.getFunction() != "internal"
            for lane in e.getLanes()
        }
        assert set(normal) == set(APPROACH_AXES), label
        for lane_id, (axis, value) in APPROACH_AXES.items():
            lane = normal[lane_id]
            assert lane.getWidth() == pytest.approx(4.0)
            shape = lane.getShape()
            assert all(abs(p[axis] - value) < TOL for p in shape), (label, lane_id, shape)
            far = max(math.dist(p, (0.0, 25.0)) for p in shape)
            near = min(math.dist(p, (0.0, 25.0)) for p in shape)
            assert far >= 150.0, (lane_id, far)  # arm length from the junction centre
            assert near <= 10.0, (lane_id, near)  # and it reaches the junction


def test_intersection_internal_layout(rebuilt: dict[str, Path]) -> None:
    for label, net in _nets(rebuilt, "intersection"):
        internal = [e for e in net.getEdges(withInternal=True) if e.getFunction() == "internal"]
        assert len(internal) == 12, label  # 4 approaches x (right, straight, left)
        assert all(len(e.getLanes()) == 1 for e in internal)
        dirs = sorted(
            c.getDirection()
            for src in ("S2C", "N2C", "W2C", "E2C")
            for conns in net.getEdge(src).getOutgoing().values()
            for c in conns
        )
        assert dirs == ["l"] * 4 + ["r"] * 4 + ["s"] * 4, (label, dirs)  # no U-turns ("t")
        vias = {
            c.getViaLaneID()
            for src in ("S2C", "N2C", "W2C", "E2C")
            for conns in net.getEdge(src).getOutgoing().values()
            for c in conns
        }
        assert vias == {e.getLanes()[0].getID() for e in internal}
        # An all-way stop has no internal junctions: left turns are not split.
        assert all(n.getType() != "internal" for n in net.getNodes())


def test_intersection_start_points_on_approach_lanes(rebuilt: dict[str, Path]) -> None:
    from sumolib.geomhelper import distancePointToPolygon

    for label, net in _nets(rebuilt, "intersection"):
        for centre, lane_id, angle in INTERSECTION_STARTS:
            lane = net.getLane(lane_id)
            for point in (centre, _front(centre, angle)):
                assert distancePointToPolygon(point, lane.getShape()) < 0.01, (label, point)
                near = net.getNeighboringLanes(point[0], point[1], 0.5, includeJunctions=True)
                assert [ln.getID() for ln, d in near if d < 0.01] == [lane_id], (label, point)


def test_highway_start_points_on_lanes(rebuilt: dict[str, Path]) -> None:
    from sumolib.geomhelper import distancePointToPolygon

    for label, net in _nets(rebuilt, "highway"):
        for centre, lane_id, _ in HIGHWAY_STARTS:
            lane = net.getLane(lane_id)
            assert distancePointToPolygon(centre, lane.getShape()) < 0.01, (label, centre)
            assert abs(lane.getShape()[0][0]) >= 10.0  # room behind a vehicle centred at x = 0


# ---------------------------------------------------------------------------- real SUMO


@contextlib.contextmanager
def _sumo(net: Path) -> Iterator[None]:
    """One libsumo simulation (one per process: a second start would replace it)."""
    libsumo.start(
        [
            networks.sumo_binary("sumo"),
            "-n", str(net),
            "--step-length", "0.1",
            "--no-step-log", "true",
            "--collision.action", "warn",
        ]
    )  # fmt: skip
    try:
        yield
        libsumo.simulation.getTime()  # still alive
    finally:
        libsumo.close()


def _add_cfs_type() -> None:
    libsumo.vehicletype.copy("DEFAULT_VEHTYPE", "cfs")
    libsumo.vehicletype.setLength("cfs", 2 * HALF_LENGTH)
    libsumo.vehicletype.setWidth("cfs", 2.0)
    libsumo.vehicletype.setMaxSpeed("cfs", 100.0)


def _place_and_check(starts, routes: dict[str, list[str]], net) -> None:
    _add_cfs_type()
    for i, (centre, lane_id, angle) in enumerate(starts):
        vid = f"v{i}"
        edge = lane_id.rsplit("_", 1)[0]
        if edge not in libsumo.route.getIDList():
            libsumo.route.add(edge, routes[edge])
        libsumo.vehicle.add(vid, edge, typeID="cfs", departSpeed="10")
        x, y = _front(centre, angle)
        libsumo.vehicle.moveToXY(vid, "", -1, x, y, angle, keepRoute=2)
    libsumo.simulationStep()
    assert libsumo.simulation.getCollidingVehiclesIDList() == ()
    for i, (centre, lane_id, angle) in enumerate(starts):
        vid = f"v{i}"
        front = _front(centre, angle)
        assert libsumo.vehicle.getPosition(vid) == pytest.approx(front, abs=1e-6)
        assert libsumo.vehicle.getAngle(vid) == pytest.approx(angle)
        assert libsumo.vehicle.getLaneID(vid) == lane_id
        assert libsumo.vehicle.getLateralLanePosition(vid) == pytest.approx(0.0, abs=1e-6)
        lane_start = net.getLane(lane_id).getShape()[0]
        expected_pos = math.dist(lane_start, front)
        assert libsumo.vehicle.getLanePosition(vid) == pytest.approx(expected_pos, abs=1e-6)


def test_sumo_runs_highway() -> None:
    path = networks.bundled_net("highway")
    with _sumo(path):
        assert set(libsumo.lane.getIDList()) >= {"highway_0", "highway_1", "highway_2"}
        _place_and_check(HIGHWAY_STARTS, {"highway": ["highway"]}, _read(path))


def test_sumo_runs_intersection() -> None:
    path = networks.bundled_net("intersection")
    with _sumo(path):
        assert libsumo.junction.getPosition("C") == pytest.approx((0.0, 25.0))
        assert any(lane.startswith(":C_") for lane in libsumo.lane.getIDList())
        routes = {src: [src, dst] for src, dst in INTERSECTION_ROUTES.items()}
        _place_and_check(INTERSECTION_STARTS, routes, _read(path))
