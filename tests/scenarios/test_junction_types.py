"""Each junction type SUMO runs, on a netconvert-built crossing (``nets.crossing``): ``validate``
accepts it, and a short co-simulation with controlled cars through it runs under ``planner: sumo``
and ``cfs-dmpc``: no traceback, every car of the ``cav`` vType taken over, and the controlled cars
through the junction's internal lanes (under ``planner: sumo`` with no collision: how the planner
drives through a junction is judged elsewhere, here only that the network is read)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from sumo_cfs.cli import main
from tests.sim.roads import write_sumocfg

from . import nets

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

# per type: the routes through C (each driven by a controlled car and, 3 s later, a SUMO car)
# and whether netconvert writes <request> rows for C
ROAD = ["WC CE", "EC CW", "WC CS", "EC CS", "NC CE", "NC CW"]
KINDS = {
    "unregulated": (ROAD, False),
    "traffic_light_unregulated": (ROAD, False),
    "zipper": (ROAD, True),
    "allway_stop": (ROAD, True),
    "priority": (ROAD, True),  # its left turns wait at "internal" junctions
    "rail_crossing": (["WC CE", "EC CW"], True),
}


def _demand(routes: list[str], rail: bool) -> str:
    rows = ['<vType id="car" vClass="passenger"/>', '<vType id="cav" vClass="passenger"/>',
            '<vType id="train" vClass="rail" length="40"/>']
    for k, edges in enumerate(routes):
        for j, vtype in enumerate(("cav", "car")):
            rows.append(f'<vehicle id="{vtype}{k}" type="{vtype}" depart="{k + 3 * j}" '
                        f'departPos="120" departLane="best" departSpeed="max">'
                        f'<route edges="{edges}"/></vehicle>')
    if rail:
        rows.append('<vehicle id="t" type="train" depart="0" departPos="100" departSpeed="max">'
                    '<route edges="NC CS"/></vehicle>')
    rows.sort(key=lambda r: float(r.split('depart="')[1].split('"')[0]) if "depart=" in r else -1)
    return "<routes>\n  " + "\n  ".join(rows) + "\n</routes>\n"


@pytest.mark.parametrize("kind", KINDS)
def test_a_junction_type_validates_and_runs(tmp_path, kind):
    routes, rows = KINDS[kind]
    net = nets.crossing(tmp_path, kind)
    root = ET.parse(net).getroot()
    c = next(j for j in root.iter("junction") if j.get("id") == "C")
    assert c.get("type") == kind and (c.find("request") is not None) == rows
    if kind == "priority":
        assert any(j.get("type") == "internal" for j in root.iter("junction"))
    write_sumocfg(tmp_path, "c", net.name, _demand(routes, kind == "rail_crossing"))
    for planner in ("sumo", "cfs-dmpc"):
        config = tmp_path / f"{planner}.yaml"
        config.write_text(yaml.safe_dump({
            "sumocfg": "c.sumocfg", "controlled": {"vtypes": ["cav"]},
            "planner": {"kind": planner}, "sim": {"duration": 24.0}}))
        if planner == "sumo":
            checked = CliRunner().invoke(main, ["validate", str(config)])
            assert checked.exit_code == 0, checked.output
        out = tmp_path / f"out_{planner}"
        result = CliRunner().invoke(main, ["run", str(config), "--out", str(out), "--quiet"])
        assert result.exit_code == 0 and result.exception is None, \
            f"{planner}: {result.exception!r}\n{result.output}"
        summary = pd.read_csv(out / "summary.csv").iloc[0]
        assert summary.vehicles_controlled == len(routes)
        if planner == "sumo":
            assert summary.collisions_own == 0 and summary.collisions_sumo_controlled == 0
        traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
        ctrl = traj[traj.controlled == 1]
        crossed = ctrl[ctrl.lane_id.fillna("").str.startswith(":C_")].vehicle_id.nunique()
        assert crossed >= len(routes) - 1, f"{planner}: {crossed} controlled cars through C"
