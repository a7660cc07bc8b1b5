"""The plug-in on a user's own SUMO scenario: a .sumocfg with its own demand, of which the vehicles
of one vType are taken over when they depart, follow their SUMO route, and are handed back near
its end; SUMO's other vehicles stay SUMO's. (SUMO's car drives the opposite lane: perceiving SUMO's traffic
as obstacles is the mixed-traffic feature, not this one.)"""

import xml.etree.ElementTree as ET
from pathlib import Path

import pandas as pd
import pytest
import yaml

from sumo_cfs.scenarios import foreign
from sumo_cfs.scenarios.files import load, resolve_files
from sumo_cfs.scenarios.networks import bundled_net
from sumo_cfs.scenarios.routes import ScenarioError
from sumo_cfs.scenarios.sumocfg import read_sumocfg
from sumo_cfs.sim.cosim import RunSummary, run
from sumo_cfs.sim.sumo.options import SumoOptions, build_command
from tests.sim.roads import write_sumocfg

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
    write_sumocfg(tmp_path, "user", bundled_net("intersection"), DEMAND)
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


EXTRA = """<routes>
    <vType id="extra" vClass="passenger"/>
    <vehicle id="extra0" type="extra" depart="1" departSpeed="max">
        <route edges="inE ringEN ringNW outW"/>
    </vehicle>
</routes>
"""


def foreign_config(tmp_path: Path, planner: str, sim: dict, **keys) -> Path:
    """A user config on the foreign roundabout (randomTrips demand, 50 % cav), the documented settings."""
    sumocfg = foreign.build("roundabout", tmp_path, penetration=0.5, end=60.0)
    cfg = {"sumocfg": sumocfg.name, "planner": {"kind": planner, "H": 20, "T_s": 0.1, "r": 2.5,
                                                "time_gap": 1.0, "sensing_radius": 60},
           "sim": {"T_r": 0.1, "tracking": "controller", "lane_keeping": True,
                   "road_bounds": False, **sim},
           "controlled": {"vtypes": [foreign.CAV]}, "outputs": {"plans": False}, **keys}
    path = tmp_path / f"user_{planner}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def run_config(path: Path, out: Path) -> dict:
    cfg, net = load(path)
    sumocfg, routes = resolve_files(cfg, path)
    return run(cfg, net, out, sumocfg=sumocfg, route_files=routes).values


def test_route_files_add_to_the_sumocfgs_own_and_min_distance_is_blank_without_a_pair(tmp_path):
    (tmp_path / "extra.rou.xml").write_text(EXTRA)
    path = foreign_config(tmp_path, "sumo", {"duration": 60.0}, route_files=["extra.rou.xml"],
                          controlled={"ids": ["extra0"]})
    out = tmp_path / "out"
    s = run_config(path, out)
    trips = {el.get("id") for el in ET.parse(out / "tripinfo.xml").getroot().iter("tripinfo")}
    assert "extra0" in trips  # the extra file's vehicle
    assert {"c0", "c1"} <= trips  # and the sumocfg's own demand, not replaced by it
    command = (out / "sumo_command.txt").read_text().split()
    files = command[command.index("-r") + 1].split(",")
    assert [Path(f).name for f in files] == ["roundabout.rou.xml", "extra.rou.xml"]
    # one controlled vehicle: never a pair, so no minimum distance (blank, not inf)
    assert s["vehicles_controlled"] == 1 and s["min_distance"] == ""
    assert "min distance n/a" in RunSummary(s).line()
    summary = pd.read_csv(out / "summary.csv").iloc[0]
    assert pd.isna(summary.min_distance)


def test_a_user_scenario_summary_has_the_traffic_metrics_and_warns_of_its_step_length(tmp_path,
                                                                                     capfd):
    path = foreign_config(tmp_path, "cfs-dmpc", {"duration": 60.0})
    sumocfg = tmp_path / "roundabout.sumocfg"
    foreign.write_sumocfg(sumocfg, tmp_path / "roundabout.net.xml", [tmp_path / "roundabout.rou.xml"],
                          step_length=0.5)
    out = tmp_path / "out"
    s = run_config(path, out)
    assert "the sumocfg's step-length 0.5 s is replaced by sim.T_r = 0.1 s" in capfd.readouterr().err
    assert s["sumocfg_step_length_s"] == 0.5
    events = pd.read_csv(out / "events.csv")
    assert (events.kind == "step_length_replaced").sum() == 1
    assert s["vehicles_controlled"] >= 3 and s["vehicles_background"] >= 3
    summary = pd.read_csv(out / "summary.csv").iloc[0]
    for key in ("mean_speed", "mean_speed_controlled", "throughput_veh_h", "mean_travel_time_s",
                "time_loss_s", "vehicles_stuck", "vehicles_stuck_at_end", "trips"):
        assert pd.notna(summary[key]), key
    assert 0 < summary.mean_speed_controlled < 20 and summary.throughput_veh_h > 0
    arrived = sum(1 for _ in ET.parse(out / "tripinfo.xml").getroot().iter("tripinfo"))
    assert summary.trips == arrived and summary.mean_travel_time_s > 10
    # no count_edges: the throughput counts the arrivals, per hour of the run
    assert pd.isna(summary.count_edges)
    assert summary.throughput_veh_h == pytest.approx(arrived * 3600 / summary.sim_time_s, rel=0.01)


def test_count_edges_names_the_throughput_edges_and_a_wrong_one_is_refused(tmp_path):
    path = foreign_config(tmp_path, "sumo", {"duration": 40.0, "count_edges": ["inN"]})
    s = run_config(path, tmp_path / "out")
    assert s["count_edges"] == "inN" and s["throughput_veh_h"] == 0  # no one enters an entry arm
    bad = foreign_config(tmp_path, "sumo", {"duration": 5.0, "count_edges": ["nowhere"]})
    with pytest.raises(ScenarioError, match="sim.count_edges: no edge 'nowhere'"):
        run_config(bad, tmp_path / "bad")


def test_the_command_passes_the_sumocfgs_own_files_before_the_extra_ones(tmp_path):
    (tmp_path / "s.sumocfg").write_text(
        '<configuration><input><net-file value="n.net.xml"/>'
        '<route-files value="a.rou.xml b.rou.xml"/><additional-files value="t.add.xml"/></input>'
        '<time><step-length value="1"/></time></configuration>')
    cfg = tmp_path / "s.sumocfg"
    argv = build_command(SumoOptions(sumocfg=cfg, route_files=[tmp_path / "x" / "e.rou.xml"],
                                     additional_files=["f.add.xml"], step_length=0.1, seed=0))
    r, a = argv[argv.index("-r") + 1].split(","), argv[argv.index("-a") + 1].split(",")
    assert r == [str(tmp_path / "a.rou.xml"), str(tmp_path / "b.rou.xml"),
                 str(tmp_path / "x" / "e.rou.xml")]
    assert a == [str(tmp_path / "t.add.xml"), str(Path("f.add.xml").resolve())]
    assert read_sumocfg(cfg).step_length() == 1.0
    # without extra files the sumocfg's own lists stand untouched
    argv = build_command(SumoOptions(sumocfg=cfg, step_length=0.1, seed=0))
    assert "-r" not in argv and "-a" not in argv
