"""Each vehicle's own size, on a road with SUMO's default 3.2 m lanes: taken-over vehicles are
planned, broadcast and checked with their vType's length and width, configured vehicles with
their configured ones (also in SUMO), and in a user's scenario the ``rectangles`` geometry lets a
car keep its lane beside a truck in the next one."""

import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from sumo_cfs.planning.geometry import separation, unit
from sumo_cfs.results.writer import RunWriter
from sumo_cfs.scenarios.files import load, resolve_files
from sumo_cfs.scenarios.routes import build_vehicles
from sumo_cfs.sim.cosim import run
from sumo_cfs.sim.loop import Loop
from sumo_cfs.sim.sumo.options import SumoOptions
from sumo_cfs.sim.sumo.session import SumoSession

DEMAND = """<routes>
    <vType id="car" length="4.5" width="1.8" maxSpeed="14"/>
    <vType id="truck" vClass="truck" length="12" width="2.5" maxSpeed="10"/>
    <route id="r" edges="E"/>
    <vehicle id="av_truck" type="truck" route="r" depart="0" departLane="0" departPos="40"
             departSpeed="3"/>
    <vehicle id="av_car" type="car" route="r" depart="0" departLane="0" departPos="22"
             departSpeed="8" insertionChecks="none"/>
    <vehicle id="bg_truck" type="truck" route="r" depart="0" departLane="1" departPos="30"
             departSpeed="10"/>
</routes>
"""


def two_lane_road(folder: Path) -> Path:
    """A straight 600 m road of two lanes of SUMO's default width (3.2 m), built by netconvert."""
    (folder / "r.nod.xml").write_text('<nodes><node id="a" x="0" y="0"/>'
                                      '<node id="b" x="600" y="0"/></nodes>')
    (folder / "r.edg.xml").write_text('<edges><edge id="E" from="a" to="b" numLanes="2" '
                                      'speed="13.89"/></edges>')
    net = folder / "r.net.xml"
    subprocess.run(["netconvert", "-n", "r.nod.xml", "-e", "r.edg.xml", "-o", net.name,
                    "--no-turnarounds", "true"], cwd=folder, check=True, capture_output=True)
    return net


def test_taken_over_vehicles_keep_their_sizes_and_lanes(tmp_path):
    net = two_lane_road(tmp_path)
    (tmp_path / "demand.rou.xml").write_text(DEMAND)
    cfg = {"network": net.name, "route_files": ["demand.rou.xml"],
           "planner": {"H": 20, "T_s": 0.1},
           "sim": {"T_r": 0.1, "tracking": "ideal", "duration": 12.0},
           "controlled": {"id_prefix": "av_", "v_des": 10.0}}
    path = tmp_path / "sizes.yaml"
    path.write_text(yaml.safe_dump(cfg))
    cfg, net_file = load(path)
    _, routes = resolve_files(cfg, path)
    out = tmp_path / "out"
    s = run(cfg, net_file, out, route_files=routes).values
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str})
    taken = events[events.kind == "taken_over"].set_index("vehicle_id").detail
    assert taken["av_truck"] == "type=truck size=12x2.5 geometry=rectangles"
    assert taken["av_car"] == "type=car size=4.5x1.8 geometry=rectangles"
    assert s["collisions_own"] == 0 and s["collisions_sumo"] == 0
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    wide = traj.pivot_table(index="time", columns="vehicle_id", values=["x", "y", "heading"])
    both = wide.dropna(subset=[("x", "av_car"), ("x", "av_truck")])

    def pose(v):
        return both[("x", v)].to_numpy(), both[("y", v)].to_numpy(), both[("heading", v)].to_numpy()

    (xc, yc, tc), (xt, yt, tt) = pose("av_car"), pose("av_truck")
    gap, _ = separation(np.stack([xc, yc], 1), unit(tc), 2.25, 0.9,
                        np.stack([xt, yt], 1), unit(tt), 6.0, 1.25)
    # the car, inserted 6 m behind the truck's true rear at 8 m/s against 3 (a stop within a
    # car's braking: at 14 m/s it would need 10 m/s^2, which the guard refuses), kept clear of it
    assert gap.min() > 0.3
    # the truck's first plan, against the car's straight one, falls back; the car's first plan
    # (its start slack pulls the first point) is the guard's one rejection
    assert s["fallback_plans"] - s["plans_rejected"] <= 1 and s["plans_rejected"] <= 1
    # SUMO's truck in the next 3.2 m lane did not push the car off its lane centre (y = -4.8)
    lane_y = float(traj[(traj.vehicle_id == "bg_truck")].y.iloc[0]) - 3.2
    assert np.abs(yc - lane_y).max() < 0.05


def test_the_own_check_sees_a_taken_over_trucks_true_footprint(tmp_path):
    """A car inserted 6.25 m behind a 12 m truck's centre: apart as 3.8 m boxes, overlapping as
    they are. The own check reports it."""
    net = two_lane_road(tmp_path)
    (tmp_path / "d.rou.xml").write_text(
        DEMAND.replace('departPos="40"', 'departPos="32"').replace('departSpeed="3"',
                                                                   'departSpeed="10"'))
    cfg = {"network": net.name, "route_files": ["d.rou.xml"], "planner": {"H": 10},
           "sim": {"T_r": 0.1, "duration": 0.3}, "controlled": {"id_prefix": "av_"}}
    path = tmp_path / "overlap.yaml"
    path.write_text(yaml.safe_dump(cfg))
    cfg, net_file = load(path)
    _, routes = resolve_files(cfg, path)
    out = tmp_path / "out"
    run(cfg, net_file, out, route_files=routes)
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    own = events[events.kind == "collision_own"]
    assert {frozenset(p) for p in zip(own.vehicle_id, own.other_id, strict=True)} == \
        {frozenset({"av_car", "av_truck"})}


def test_configured_vehicles_have_their_own_length_and_width_in_sumo_and_the_planner(tmp_path):
    cfg = {"network": "highway", "planner": {"H": 10},
           "vehicles": [{"id": "small", "x": 0.0, "y": 0.0, "speed": 10.0},
                        {"id": "long", "x": 30.0, "y": 0.0, "speed": 10.0, "length": 12.0,
                         "width": 2.5}]}
    path = tmp_path / "own.yaml"
    path.write_text(yaml.safe_dump(cfg))
    cfg, net_file = load(path)
    p = cfg.planner.params(cfg.sim.T_r)
    opts = SumoOptions(net_file=net_file, step_length=cfg.sim.T_r, seed=0)
    with RunWriter(tmp_path / "out") as writer, SumoSession.start(opts) as sumo:
        loop = Loop(cfg, net_file, build_vehicles(cfg, net_file), sumo, writer, p)
        loop.start()
        vehicle = sumo.api.vehicle
        assert (vehicle.getLength("small"), vehicle.getWidth("small")) == (3.8, 2.0)
        assert (vehicle.getLength("long"), vehicle.getWidth("long")) == (12.0, 2.5)
        planners = loop.coord.planners
        assert (planners["small"].l, planners["small"].w) == (1.9, 1.0)
        assert (planners["long"].l, planners["long"].w) == (6.0, 1.25)
        # the long vehicle's centre is where it was configured (SUMO's front bumper 6 m ahead)
        st = sumo.states(["long"])["long"]
        assert abs(st.x - 30.0) < 1e-6 and abs(st.y) < 1e-6
        loop.step()
        assert loop.coord.planners["small"].geometry == "paper"


def test_the_rectangles_geometry_is_refused_where_it_is_not_built(tmp_path):
    from sumo_cfs.config import ConfigError

    for planner, key in (({"kind": "mccfs", "geometry": "rectangles"}, "cfs-dmpc only"),
                         ({"geometry": "rectangles", "mutual_margin": True}, "mutual_margin")):
        path = tmp_path / "bad.yaml"
        path.write_text(yaml.safe_dump({"planner": planner,
                                        "vehicles": [{"id": "a", "x": 0.0, "y": 0.0}]}))
        try:
            load(path)
        except ConfigError as exc:
            assert str(exc).startswith(f"{path}: planner.") and key in str(exc)
        else:
            raise AssertionError(f"{planner} must be refused")
