"""The plug-in on a user's own SUMO scenario: a .sumocfg with its own demand, of which the vehicles
of one vType are taken over when they depart, follow their SUMO route, and are handed back near
its end; SUMO's other vehicles stay SUMO's. (SUMO's car drives the opposite lane: perceiving SUMO's traffic
as obstacles is the mixed-traffic feature, not this one.)"""

from pathlib import Path

import pandas as pd
import yaml

from sumo_cfs.config import load, resolve_files
from sumo_cfs.scenarios.networks import bundled_net
from sumo_cfs.sim.cosim import run

DEMAND = """<routes>
    <vType id="car" length="4.5" width="1.8" maxSpeed="15"/>
    <vType id="av" length="3.8" width="2.0" maxSpeed="15"/>
    <route id="north" edges="S2C C2N"/>
    <route id="south" edges="N2C C2S"/>
    <vehicle id="av0" type="av" route="north" depart="0" departSpeed="10" departPos="20"/>
    <vehicle id="car0" type="car" route="south" depart="2" departSpeed="10" departPos="5"/>
    <vehicle id="av1" type="av" route="north" depart="4" departSpeed="10" departPos="5"/>
</routes>
"""


def make_scenario(tmp_path: Path) -> Path:
    (tmp_path / "demand.rou.xml").write_text(DEMAND)
    (tmp_path / "user.sumocfg").write_text(
        f'<configuration><input><net-file value="{bundled_net("intersection")}"/>'
        '<route-files value="demand.rou.xml"/></input></configuration>')
    cfg = {"sumocfg": "user.sumocfg", "planner": {"H": 10, "T_s": 0.1, "r": 2.5},
           "sim": {"T_r": 0.1, "tracking": "ideal", "duration": 45.0, "road_bounds": False,
                   "lane_keeping": True},
           "controlled": {"vtypes": ["av"], "v_des": 10.0}}
    path = tmp_path / "user.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_selected_vehicles_are_taken_over_follow_their_route_and_are_handed_back(tmp_path):
    config = make_scenario(tmp_path)
    cfg, net = load(config)
    sumocfg, routes = resolve_files(cfg, config)
    out = tmp_path / "out"
    summary = run(cfg, net, out, sumocfg=sumocfg, route_files=routes).values
    assert summary["vehicles_controlled"] == 2
    assert summary["collisions_sumo"] == 0 and summary["collisions_own"] == 0
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str})
    assert set(events[events.kind == "taken_over"].vehicle_id) == {"av0", "av1"}
    assert set(events[events.kind == "released"].vehicle_id) == {"av0", "av1"}
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    ctrl = traj[traj.controlled == 1]
    assert set(ctrl.vehicle_id) == {"av0", "av1"}
    assert set(traj[traj.vehicle_id == "car0"].controlled) == {0}  # SUMO's car stays SUMO's
    # it follows its SUMO route north on the lane centre x = +2, through the junction
    av0 = ctrl[ctrl.vehicle_id == "av0"]
    assert (av0.x - 2.0).abs().max() < 1e-3 and av0.y.max() > 150.0
    # handed back, SUMO drives it to its arrival and records its trip
    tripinfo = (out / "tripinfo.xml").read_text()
    assert 'id="av0"' in tripinfo and 'id="av1"' in tripinfo


def test_a_user_scenario_config_with_a_missing_sumocfg_fails_on_load(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("sumocfg: nope.sumocfg\ncontrolled: {vtypes: [av]}\n")
    try:
        load(path)
    except Exception as exc:  # noqa: BLE001 - the type is checked below
        assert type(exc).__name__ == "ConfigError" and "sumocfg: no such file" in str(exc)
    else:
        raise AssertionError("a missing sumocfg must fail")
