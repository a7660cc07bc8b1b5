"""Recovery and hand-back through real SUMO, on a motorway on-ramp built here with netconvert from
plain XML (SUMO's default 3.2 m lanes): the acceleration lane ``acc_0`` ends at x = 396 with no
onward connection, as in the failure it pins, where a vehicle 1.5 m past its end fell back at every
replanning for 255 s. Here such a vehicle must recover or be handed back to SUMO on a lane within
``2 * recovery_after`` replannings, and get a trip in tripinfo.xml."""

import math
from pathlib import Path

import pandas as pd
import yaml

from sumo_cfs.results.writer import RunWriter
from sumo_cfs.scenarios import foreign
from sumo_cfs.scenarios.files import load, resolve_files
from sumo_cfs.scenarios.plain_net import PlainNet
from sumo_cfs.sim.control import trip_ids
from sumo_cfs.sim.loop import Loop
from sumo_cfs.sim.sumo.options import SumoOptions
from sumo_cfs.sim.sumo.session import SumoSession
from sumo_cfs.vehicle.model import VehicleState

RAMP = PlainNet(
    nodes={"A": (0, 0), "R": (100, -40), "B": (200, 0, "priority"), "C": (400, 0, "priority"),
           "D": (700, 0)},
    edges={"main": ("A", "B", 2, 33.33, 3), "ramp": ("R", "B", 1, 22.22, 1),
           "acc": ("B", "C", 3, 33.33, 3), "out": ("C", "D", 2, 33.33, 3)},
    connections={("main", "acc"): {0: 1, 1: 2}, ("ramp", "acc"): {0: 0}, ("acc", "out"): {1: 0, 2: 1}})
DEMAND = """<routes>
  <vType id="av" length="4.5" width="1.8" maxSpeed="30"/>
  <route id="r" edges="ramp acc out"/>
  <vehicle id="av0" type="av" route="r" depart="0" departSpeed="10"/>
</routes>"""
# standing, centre 1.5 m past acc_0's end, turned against its route: every plan along the route
# needs a heading change no car makes in one step (a vehicle merely standing past the end now
# plans its own way onto acc_1 along its lane-true reference)
PAST_THE_END = VehicleState(397.5, -8.0, math.pi, 0.0)


def on_ramp(tmp_path: Path, sim: dict) -> Path:
    (tmp_path / "ramp.rou.xml").write_text(DEMAND)
    foreign.netconvert(tmp_path / "ramp.net.xml", *RAMP.texts(), "--offset.disable-normalization",
                       "true")
    cfg = {"network": "ramp.net.xml", "route_files": ["ramp.rou.xml"],
           "controlled": {"id_prefix": "av"}, "planner": {"H": 20, "T_s": 0.1, "r": 2.5},
           "sim": {"T_r": 0.1, "tracking": "ideal", "duration": 60.0, **sim}}
    path = tmp_path / "ramp.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def run_placed(config: Path, out: Path, place_at: int, state: VehicleState) -> dict:
    """``sumo_cfs run``'s loop, with av0 put at ``state`` at step ``place_at``."""
    cfg, net = load(config)
    _, routes = resolve_files(cfg, config)
    p = cfg.planner.params(cfg.sim.T_r)
    with RunWriter(out, plans=False) as w:
        opts = SumoOptions(net_file=net, route_files=routes, step_length=cfg.sim.T_r, seed=0,
                           collision_output=w.tmp / "sumo_collisions.xml",
                           tripinfo_output=w.tmp / "tripinfo.xml")
        with SumoSession.start(opts) as sumo:
            loop = Loop(cfg, net, [], sumo, w, p)
            loop.start()
            for k in range(int(cfg.sim.duration / cfg.sim.T_r)):
                if k == place_at:
                    assert "av0" in loop.fleet.states
                    loop.fleet.states["av0"] = state
                    sumo.move("av0", state.x, state.y, state.theta)
                loop.step()
            sumo.close()
            summary = loop.summary(1.0).values
        w.commit(summary)
    return summary


def test_a_vehicle_past_the_end_of_an_acceleration_lane_recovers_and_leaves_on_a_lane(tmp_path):
    # the failure needs the lane change of the time (sim.merge_gaps merges it off at
    # once) and a 3 m/s^2 turn bound (with the network's 5.5 it is handed back on
    # the junction's internal lane :C_0_0, with a trip)
    config = on_ramp(tmp_path, {"recovery_after": 10, "merge_gaps": False, "a_lat_max": 3.0})
    out = tmp_path / "out"
    summary = run_placed(config, out, 5, PAST_THE_END)
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "detail": str})
    av0 = events[events.vehicle_id == "av0"]
    placed = 0.6  # placed during step 5, replanned from t = 0.6 s on
    # its plans are rejected from there; it recovers after 10 (re-planned along its lane) ...
    recovered = av0[av0.kind == "recovered"]
    assert len(recovered) >= 1 and recovered.time.iloc[0] - placed <= 10 * 0.1 + 0.15
    # ... and leaves control on a lane of its route that continues it, not acc_0: released near
    # its route's end, or handed back if the recovery had failed too (with the executed bounds it
    # turns round forwards, not backwards, and may come out on either lane of out)
    left = av0[av0.kind.isin(["released", "handed_back"])]
    assert len(left) == 1
    lane = left.detail.iloc[0].split("lane=")[1]
    assert lane in ("acc_1", "acc_2", "out_0", "out_1")
    # SUMO keeps it, drives it to the end of its route and records its trip
    assert "av0" in trip_ids(out / "tripinfo.xml")
    assert summary["vehicles_without_trip"] == 0 and summary["vehicles_arrived"] == 1


def test_without_recovery_it_stays_stuck_and_never_gets_a_trip(tmp_path):
    """The same placement with recovery pushed past the run: no trip (the failure)."""
    config = on_ramp(tmp_path, {"recovery_after": 10000, "offroad_after": 1000.0, "duration": 20.0,
                                "merge_gaps": False})
    out = tmp_path / "out"
    summary = run_placed(config, out, 5, PAST_THE_END)
    assert summary["vehicles_handed_back"] == 0 and summary["vehicles_without_trip"] == 1
    planner = pd.read_csv(out / "planner.csv", dtype={"vehicle_id": str})
    late = planner[(planner.vehicle_id == "av0") & (planner.time > 1.0)]
    assert late.fallback.all()


def test_a_vehicle_off_the_road_is_handed_back_after_offroad_after(tmp_path):
    """12 m beside the acceleration lane, with recovery out of reach: the off-road rule hands it
    back after 1 s, on acc_1 (acc_0 does not continue its route), and it gets its trip."""
    config = on_ramp(tmp_path, {"recovery_after": 10000, "offroad_after": 1.0, "duration": 40.0})
    out = tmp_path / "out"
    summary = run_placed(config, out, 5, VehicleState(300.0, -20.0, 0.0, 0.0))
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "detail": str})
    back = events[(events.vehicle_id == "av0") & (events.kind == "handed_back")]
    assert len(back) == 1 and back.detail.iloc[0] == "off the road for 1 s; lane=acc_1"
    assert back.time.iloc[0] <= 0.6 + 1.0 + 0.15
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    after = traj[(traj.vehicle_id == "av0") & (traj.time > back.time.iloc[0])]
    assert after.lane_id.notna().all() and (after.lane_id != "").all()
    assert "av0" in trip_ids(out / "tripinfo.xml") and summary["vehicles_without_trip"] == 0
