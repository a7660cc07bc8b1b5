"""A signalised city grid as netgenerate builds it with sidewalks, bike lanes, pedestrian crossings
and walking areas (internal edges that are not roads): ``validate`` accepts it, and a short run
with controlled cars among cars, trucks and pedestrians keeps the controlled cars on lanes a
passenger car may use, under ``planner: sumo`` and ``cfs-dmpc``."""

from __future__ import annotations

import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from sumo_cfs.cli import main
from sumo_cfs.scenarios import foreign
from sumo_cfs.scenarios.routes import read_net

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

WALKS = ("A0A1 A2B2", "C0B0 A1A2", "B1C1 C2B2", "A2A1 B0C0")


@pytest.fixture(scope="module")
def city(tmp_path_factory):
    folder = tmp_path_factory.mktemp("city")
    net = foreign.netgenerate(folder / "city.net.xml", "--grid", "--grid.number", "3",
                              "--grid.length", "120", "-L", "2", "--tls.guess", "true",
                              "--sidewalks.guess", "true", "--bikelanes.guess", "true",
                              "--crossings.guess", "true", "--walkingareas", "true", "--seed", "0")
    sumocfg = foreign.build("grid", folder, penetration=0.3, end=40.0, net=net)
    walks = "".join(f'<person id="p{k}" depart="{k}"><walk from="{a}" to="{b}"/></person>'
                    for k, (a, b) in enumerate(w.split() for w in WALKS))
    (folder / "walks.rou.xml").write_text(f"<routes>{walks}</routes>")
    text = sumocfg.read_text().replace('.rou.xml"', '.rou.xml,walks.rou.xml"')
    sumocfg.write_text(text)
    return sumocfg


def test_the_network_has_what_city_imports_have(city):
    net = read_net(city.parent / "city.net.xml")
    functions = {e.getFunction() for e in net.getEdges(withInternal=True)}
    assert {"crossing", "walkingarea"} <= functions
    classes = {frozenset(ln.getPermissions()) for e in net.getEdges() for ln in e.getLanes()}
    assert frozenset({"pedestrian"}) in classes and frozenset({"bicycle"}) in classes


@pytest.mark.parametrize("planner", ["sumo", "cfs-dmpc"])
def test_controlled_cars_keep_off_sidewalks_bike_lanes_and_crossings(city, planner):
    config = city.parent / f"{planner}.yaml"
    config.write_text(yaml.safe_dump({
        "sumocfg": city.name, "controlled": {"vtypes": [foreign.CAV]},
        "planner": {"kind": planner}, "sim": {"duration": 40.0}}))
    if planner == "sumo":
        checked = CliRunner().invoke(main, ["validate", str(config)])
        assert checked.exit_code == 0, checked.output
    out = city.parent / f"out_{planner}"
    result = CliRunner().invoke(main, ["run", str(config), "--out", str(out), "--quiet"])
    assert result.exit_code == 0 and result.exception is None, f"{result.exception!r}\n{result.output}"
    summary = pd.read_csv(out / "summary.csv").iloc[0]
    assert summary.vehicles_controlled >= 3
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    ctrl = traj[traj.controlled == 1]
    net = read_net(city.parent / "city.net.xml")
    used = set(ctrl.lane_id.dropna())
    assert used and all(net.getLane(ln).allows("passenger") for ln in used), used
    if planner == "sumo":
        assert summary.collisions_own == 0 and summary.collisions_sumo_controlled == 0
