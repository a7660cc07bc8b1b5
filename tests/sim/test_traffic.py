"""Mixed traffic: SUMO's vehicles as predicted obstacles, flows with a penetration rate, and the
traffic metrics of the run summary."""

import pandas as pd

from sumo_cfs.scenarios.files import load
from sumo_cfs.sim.cosim import run
from tests.sim.roads import route_file, run_yaml


def sumo_car(vtype: str, pos: float, speed: float) -> str:
    """A route file of one SUMO car of ``vtype`` (at most 8 m/s), ``<vtype>0``, departing at
    ``pos`` [m] in the highway's rightmost lane at ``speed`` [m/s]."""
    return route_file({vtype: {"length": 4.5, "width": 1.8, "maxSpeed": 8, "sigma": 0}},
                      {f"{vtype}0": ("highway", vtype, 0, 0, pos, {"departSpeed": speed})})


def follow(tmp_path, perception_radius: float):
    """A controlled vehicle at 20 m/s, kept in the rightmost lane, behind SUMO's car at 8 m/s."""
    (tmp_path / "slow.rou.xml").write_text(sumo_car("slow", 160, 8))
    cfg = {"network": "highway", "route_files": ["slow.rou.xml"],
           "planner": {"H": 20, "T_s": 0.1, "r": 2.5},
           "sim": {"T_r": 0.1, "tracking": "ideal", "duration": 12.0, "lane_keeping": True,
                   "road_bounds": False, "perception_radius": perception_radius},
           "vehicles": [{"id": "ego", "x": 0.0, "y": -4.0, "speed": 20.0, "target_lane": 0}]}
    out = tmp_path / f"follow{perception_radius:g}"
    summary = run_yaml(out.with_suffix(".yaml"), cfg, out)
    traj = pd.read_csv(out / "trajectories.csv")
    wide = traj.pivot_table(index="time", columns="vehicle_id", values=["x", "speed"])
    return summary, wide


def test_a_controlled_vehicle_perceives_a_slower_sumo_vehicle_and_follows_it(tmp_path):
    summary, wide = follow(tmp_path, perception_radius=60.0)
    assert summary["collisions_own"] == 0 and summary["collisions_sumo"] == 0
    gap = wide["x"]["slow0"] - wide["x"]["ego"]  # centre to centre, same lane
    assert gap.min() >= 2.5 + 2.25 - 1e-3  # its circle r stays out of the car's rectangle
    assert abs(wide["speed"]["ego"].iloc[-1] - 8.0) < 1.0  # it settled to the leader's speed


def test_without_perception_it_runs_into_the_sumo_vehicle(tmp_path):
    """The same scene with SUMO's vehicles ignored: the contrast that shows perception at work."""
    summary, _ = follow(tmp_path, perception_radius=0.0)
    assert summary["collisions_own"] >= 1


def test_traffic_flows_take_over_the_cav_share_and_report_traffic_metrics(tmp_path):
    cfg, net = load("configs/traffic_highway.yaml",
                    {"sim.duration": 40.0, "traffic.warmup": 5.0, "traffic.demand": 1500,
                     "traffic.penetration": 0.3})
    out = tmp_path / "hw"
    s = run(cfg, net, out).values
    assert s["vehicles_controlled"] >= 5 and s["vehicles_background"] >= 10
    share = s["vehicles_controlled"] / (s["vehicles_controlled"] + s["vehicles_background"])
    assert 0.1 < share < 0.5  # SUMO drew the vTypes with penetration 0.3
    assert s["collisions_own_cc"] == 0 and s["collisions_own_cb"] == 0
    assert s["collisions_sumo_controlled"] == 0
    assert s["vehicles_stuck"] == 0
    assert 25.0 < s["mean_speed"] < 35.0
    for key in ("throughput_veh_h", "near_misses", "mean_travel_time_s", "time_loss_s",
                "planning_ms_p95", "deadlocks_resolved", "teleports"):
        assert key in s
    events = pd.read_csv(out / "events.csv")
    taken = events[events.kind == "taken_over"]
    assert (taken.detail == "type=cav size=3.8x2 geometry=paper").all()
    assert len(taken) == s["vehicles_controlled"]
    demand = (out / "demand.rou.xml").read_text()
    assert 'vehsPerHour="1500.0"' in demand and 'id="cav"' in demand


def back_off(tmp_path, keep: bool) -> pd.DataFrame:
    """A controlled car at 0.5 m/s just behind a SUMO car (centre x = 9.75 m) that moves off: the
    leader's time gap grows (``gap_recovery``: at up to 2 m/s) and the plan backs off in front of it."""
    (tmp_path / "parked.rou.xml").write_text(sumo_car("parked", 112, 0))
    cfg = {"network": "highway", "route_files": ["parked.rou.xml"],
           "planner": {"H": 20, "T_s": 0.1, "r": 2.5, "time_gap": 1.0, "gap_recovery": 2.0},
           "sim": {"T_r": 0.1, "tracking": "ideal", "duration": 2.0, "lane_keeping": True,
                   "road_bounds": False, "reverse_keeps_heading": keep},
           "vehicles": [{"id": "ego", "x": 4.95, "y": -4.0, "speed": 0.5, "target_lane": 0}]}
    out = tmp_path / f"back{keep:d}"
    run_yaml(out.with_suffix(".yaml"), cfg, out)
    traj = pd.read_csv(out / "trajectories.csv")
    return traj[traj.vehicle_id == "ego"]


def test_a_car_backing_off_keeps_its_heading_with_reverse_keeps_heading(tmp_path):
    """``sim.reverse_keeps_heading``: the plan backs away from the SUMO car and the car reverses,
    facing it; without, the point vehicle of the paper's ideal tracking turns round."""
    kept, turned = back_off(tmp_path, True), back_off(tmp_path, False)
    assert kept.x.min() < 4.95 - 0.05 and turned.x.min() < 4.95 - 0.05  # both backed off
    assert (kept.heading.abs() < 1e-6).all()
    assert (turned.heading.abs() > 3.0).any()
