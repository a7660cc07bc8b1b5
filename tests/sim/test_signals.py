"""Traffic signals on a network this project did not design: SUMO's netgenerate grid with traffic
lights at every junction (its default lane width, 3.2 m), a few controlled vehicles (vType ``cav``)
among SUMO's cars. The controlled vehicles stop at red, go on green, and never enter on red; the
same departures driven by SUMO (``planner: sumo``) are measured the same way."""

import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml

from sumo_cfs.scenarios.files import load, resolve_files
from sumo_cfs.sim.cosim import run
from sumo_cfs.sim.signals import stop_active
from sumo_cfs.sim.sumo.options import SumoOptions
from sumo_cfs.sim.sumo.session import SumoSession
from tests.sim.roads import write_sumocfg

# B1 is the centre junction; in its first 42 s the west-east approaches are red
DEMAND = """<routes>
    <vType id="cav" length="4.5" width="1.8" maxSpeed="20"/>
    <vType id="car" length="4.5" width="1.8" maxSpeed="20"/>
    <vehicle id="w0" type="cav" depart="0" departSpeed="10"><route edges="A1B1 B1C1 C1C2"/></vehicle>
    <vehicle id="e0" type="cav" depart="1" departSpeed="10"><route edges="C1B1 B1B2 B2A2"/></vehicle>
    <vehicle id="w1" type="cav" depart="3" departSpeed="10"><route edges="A1B1 B1C1 C1C0"/></vehicle>
    <vehicle id="n0" type="car" depart="5" departSpeed="10"><route edges="B2B1 B1B0 B0A0"/></vehicle>
    <vehicle id="w2" type="cav" depart="6" departSpeed="10"><route edges="A1B1 B1C1 C1C2"/></vehicle>
    <vehicle id="w3" type="car" depart="10" departSpeed="10"><route edges="A1B1 B1C1 C1C2"/></vehicle>
    <vehicle id="s0" type="cav" depart="27" departSpeed="10"><route edges="B0B1 B1B2 B2C2"/></vehicle>
    <vehicle id="s1" type="cav" depart="30" departSpeed="10"><route edges="B0B1 B1B2 B2C2"/></vehicle>
    <vehicle id="s2" type="cav" depart="33" departSpeed="10"><route edges="B0B1 B1B2 B2C2"/></vehicle>
</routes>
"""
CONTROLLED = {"w0", "e0", "w1", "w2", "s0", "s1", "s2"}


@pytest.fixture(scope="session")
def grid(tmp_path_factory) -> Path:
    """The grid network and demand; returns the scenario config (planner kind set per test)."""
    d = tmp_path_factory.mktemp("grid")
    # --tls.guess leaves these 4-arm 50 km/h junctions unsignalised (below its threshold)
    subprocess.run(["netgenerate", "--grid", "--grid.number", "3", "--grid.length", "200", "-L",
                    "1", "--default-junction-type", "traffic_light", "-o", str(d / "grid.net.xml")],
                   check=True, capture_output=True)
    write_sumocfg(d, "grid", "grid.net.xml", DEMAND)
    cfg = {"sumocfg": "grid.sumocfg", "controlled": {"vtypes": ["cav"]},
           "planner": {"H": 20, "T_s": 0.1, "r": 2.5, "time_gap": 1.0, "ignore_behind": True},
           "sim": {"T_r": 0.1, "tracking": "controller", "duration": 100.0,
                   "road_bounds": False, "lane_keeping": True}}
    (d / "grid.yaml").write_text(yaml.safe_dump(cfg))
    return d / "grid.yaml"


def _run(config: Path, out: Path, **overrides) -> tuple[dict, pd.DataFrame]:
    cfg, net = load(config)
    cfg = cfg.model_copy(update=overrides)
    sumocfg, routes = resolve_files(cfg, config)
    summary = run(cfg, net, out, sumocfg=sumocfg, route_files=routes).values
    return summary, pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})


def _link_states(detail: pd.Series) -> pd.Series:
    return detail.str.extract(r"state=(\S)")[0]


@pytest.fixture(scope="session")
def planned(grid, tmp_path_factory):
    return _run(grid, tmp_path_factory.mktemp("planned") / "out")


def test_controlled_vehicles_stop_at_red_and_cross_on_green(planned):
    summary, ev = planned
    assert summary["vehicles_controlled"] == len(CONTROLLED)
    assert summary["red_light_entries"] == 0
    assert (ev.kind == "red_light_entry").sum() == 0
    assert summary["collisions_own"] == 0
    stopped = ev[ev.kind == "stopped_at_signal"]
    # the west approach is red when w0..w2 arrive, the east one when e0 does
    assert {"w0", "w1", "w2", "e0"} <= set(stopped.vehicle_id)
    assert set(_link_states(stopped.detail)) <= set("rRuyY")
    d = stopped.detail.str.extract(r"d=(\S+)")[0].astype(float)
    assert (d >= 0).all()  # SUMO's own distance: the front bumper stood before the line
    passed = ev[ev.kind == "signal_passed"]
    for _, s in stopped.iterrows():  # then it crossed that signal, on green
        later = passed[(passed.vehicle_id == s.vehicle_id) & (passed.other_id == s.other_id)
                       & (passed.time > s.time)]
        assert len(later) == 1, s.vehicle_id
        assert _link_states(later.detail).iloc[0] in set("Gg"), s.vehicle_id
    # nothing else was crossed on red; at the yellow onset s1 was too close to stop at 3 m/s^2
    # and went, s2 could and stopped (it crosses when the south approach is green again)
    assert set(_link_states(passed.detail)) <= set("Ggy")
    yellow = passed[_link_states(passed.detail) == "y"]
    assert list(yellow.vehicle_id) == ["s1"]
    assert "s2" in set(stopped.vehicle_id) and "s1" not in set(stopped.vehicle_id)


def test_sumo_drivers_on_the_same_departures_enter_on_red_zero_times(grid, tmp_path):
    cfg, _ = load(grid)
    summary, ev = _run(grid, tmp_path / "out",
                       planner=cfg.planner.model_copy(update={"kind": "sumo"}))
    assert summary["planner"] == "sumo" and summary["red_light_entries"] == 0
    passed = ev[ev.kind == "signal_passed"]
    assert set(passed.vehicle_id) >= CONTROLLED  # the same measurement saw them cross


def test_without_traffic_lights_the_planner_runs_the_red(grid, tmp_path):
    """The switch works, and the count can fail: the west vehicles arrive on red."""
    cfg, _ = load(grid)
    summary, ev = _run(grid, tmp_path / "out", sim=cfg.sim.model_copy(update={"traffic_lights": False}))
    assert summary["red_light_entries"] >= 3
    assert {"w0", "w1", "w2"} <= set(ev[ev.kind == "red_light_entry"].vehicle_id)


def test_next_tls_works_for_a_vehicle_moved_with_move_to_xy(grid):
    """``getNextTLS`` of a moved vehicle (keepRoute 2) counts down to the end of its lane."""
    d = grid.parent
    with SumoSession.start(SumoOptions(net_file=d / "grid.net.xml", step_length=0.1, seed=0)) as sumo:
        api = sumo.api
        api.route.add("r", ["A1B1", "B1C1"])
        api.vehicle.add("v", "r", departSpeed="5")
        sumo.step()
        sumo.take_over("v")
        end = api.lane.getShape("A1B1_0")[-1]
        seen = []
        for k in range(8):
            x = end[0] - 10.0 + 2.0 * k  # centre positions; the front is 2.5 m ahead
            sumo.move("v", x, end[1], 0.0)
            sumo.step()
            seen.append(api.vehicle.getNextTLS("v"))
        dists = [s[0][2] for s in seen if s]
        assert seen[0][0][0] == "B1" and abs(dists[0] - 7.5) < 1e-6
        assert all(abs(a - b - 2.0) < 1e-6 for a, b in zip(dists, dists[1:], strict=False))
        assert not seen[-1]  # past the line (on the junction's internal lane): no signal ahead


@pytest.mark.parametrize(("state", "v", "d", "holding", "active"), [
    ("r", 10.0, 20.0, False, True),    # 2.5 m/s^2 needed
    ("r", 14.0, 15.0, False, False),   # 6.5 m/s^2: cannot stop, goes (an entry)
    ("u", 0.0, 0.3, False, True),      # red-yellow is red
    ("y", 10.0, 20.0, False, True),    # 2.5 <= 3: stops
    ("y", 10.0, 12.0, False, False),   # 4.2 > 3: goes
    ("y", 10.0, 12.0, True, True),     # already stopping for it: keeps stopping (<= 5)
    ("G", 0.0, 1.0, True, False), ("g", 5.0, 10.0, False, False),
    ("s", 5.0, 10.0, False, False), ("o", 5.0, 10.0, False, False),
])
def test_signal_rules(state, v, d, holding, active):
    assert stop_active(state, v, d, holding) is active
