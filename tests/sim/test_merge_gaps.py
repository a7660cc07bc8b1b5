"""Gap acceptance off an acceleration lane (``sim.merge_gaps``, ``sim/merge_reader.py``), on a short
on-ramp built with SUMO's netconvert: a 1-lane main line carrying a car every 3 s at 25 m/s, a
ramp whose lane continues as a 250 m acceleration lane that ends, and one controlled car on the
ramp timed to arrive beside a main-line car. Without gap acceptance its reference changes lanes
as it enters the acceleration lane, into or just in front of that car; with it, it slows to fall
in behind the car, accepts the gap and enters the main line with room to both neighbours."""

from __future__ import annotations

import pytest
import yaml

import sumo_cfs
from sumo_cfs.planning.merge import GapRule, LaneVehicle, decide, required_gap
from sumo_cfs.scenarios import foreign
from sumo_cfs.scenarios.plain_net import PlainNet
from tests.sim.roads import drive

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")


def ramp(speed: float = 25, ramp_speed: float = 25) -> PlainNet:
    """The on-ramp: main line and acceleration lane at ``speed``, the ramp at ``ramp_speed``."""
    return PlainNet(
        nodes={"in": (0, 0), "ramp_in": (0, -20), "merge": (300, 0), "end": (550, 0), "out": (750, 0)},
        edges={"main_in": ("in", "merge", 1, speed, 3),
               "ramp": ("ramp_in", "merge", 1, ramp_speed, 1, {"shape": "0,-20 200,-3.2 300,-3.2"}),
               "accel": ("merge", "end", 2, speed, 3), "main_out": ("end", "out", 1, speed, 3)},
        connections={("main_in", "accel"): {0: 1}, ("ramp", "accel"): {0: 0},
                     ("accel", "main_out"): {1: 0}})


ROUTES = """<routes>
    <vType id="car" vClass="passenger" sigma="0"/>
    <route id="main" edges="main_in accel main_out"/>
    <route id="onramp" edges="ramp accel main_out"/>
    <flow id="m" type="car" route="main" begin="0" end="40" period="3" departSpeed="25"
          departLane="0"/>
    <vehicle id="av" type="car" route="onramp" depart="2.2" departSpeed="25" departLane="0"/>
</routes>
"""
MAIN_LANES = ("accel_1", ":end_0_0", "main_out_0")


def _merge(tmp_path, gaps: bool | None) -> tuple[dict, float, float]:
    """Run the on-ramp; the summary and the controlled car's bumper-to-bumper gaps to the cars
    ahead of and behind it when it first is on the main line (SUMO's lane)."""
    tmp_path.mkdir()
    net = foreign.netconvert(tmp_path / "ramp.net.xml", *ramp().texts())
    (tmp_path / "ramp.rou.xml").write_text(ROUTES)
    foreign.write_sumocfg(tmp_path / "ramp.sumocfg", net, [tmp_path / "ramp.rou.xml"])
    res = drive(tmp_path, "ramp.sumocfg", {"ids": ["av"]}, 26.0, merge_gaps=gaps)
    traj = res.trajectories
    av = traj[traj.vehicle_id == "av"]
    on = av[av.lane_id.isin(MAIN_LANES)]
    assert not on.empty, "the controlled car never reached the main line"
    t0, x = on.time.iloc[0], on.x.iloc[0]
    main = traj[(traj.time == t0) & (traj.vehicle_id != "av") & traj.lane_id.isin(MAIN_LANES)]
    ahead = main[main.x > x].x.min() - x - 5.0  # all cars are 5 m long
    behind = x - main[main.x < x].x.max() - 5.0
    return res.summary, ahead, behind


def test_the_ramp_car_merges_into_a_gap_only_with_gap_acceptance(tmp_path):
    summary, ahead, behind = _merge(tmp_path / "on", None)  # default: on for taken-over vehicles
    assert summary["collisions_own"] == 0 and summary["collisions_sumo"] == 0
    assert ahead > 10.0 and behind > 10.0, (ahead, behind)
    # the scenario discriminates: without gap acceptance the car changes in front of a main-line
    # car (into it, or 5 m ahead of it at 25 m/s since the turn-speed bound is the network's:
    # SUMO's driver brakes at 9 m/s^2)
    summary, ahead, behind = _merge(tmp_path / "off", False)
    assert summary["collisions_own"] > 0 or min(ahead, behind) < 10.0, (summary, ahead, behind)


def test_a_gap_is_accepted_when_both_neighbours_keep_their_headway():
    rule = GapRule(headway=1.0, min_gap=2.5, decel=2.0)
    lead, foll = LaneVehicle("L", 60.0, 25.0, 2.5), LaneVehicle("F", -50.0, 25.0, 2.5)
    d = decide(0.0, 25.0, 2.5, [lead, foll], rule)
    assert d.accept and d.leader == "L" and d.follower == "F"
    assert d.gap_leader == pytest.approx(55.0) and d.gap_follower == pytest.approx(45.0)
    # a faster follower needs its braking distance more; too close a leader is followed
    fast = LaneVehicle("F", -50.0, 35.0, 2.5)
    assert required_gap(35.0, 25.0, rule) == pytest.approx(2.5 + 35.0 + 25.0)
    assert not decide(0.0, 25.0, 2.5, [lead, fast], rule).accept
    near = LaneVehicle("L", 20.0, 25.0, 2.5)
    d = decide(0.0, 25.0, 2.5, [near, foll], rule)
    assert not d.accept and d.follow == near
    assert decide(0.0, 25.0, 2.5, [], rule).accept


def test_a_car_beside_the_follower_falls_behind_it_unless_it_can_get_ahead():
    """The stream's cars every 75 m at 25 m/s, the merging car 5 m ahead of one of them: at the
    speed limit it cannot get ahead, so it slows for the gap behind, less the nearer it is; with
    room to go faster it keeps going."""
    rule = GapRule(headway=1.0, min_gap=2.5, decel=2.0)
    stream = [LaneVehicle(f"m{k}", 75.0 * k, 25.0, 2.5) for k in range(-3, 3)]
    d = decide(5.0, 25.0, 2.5, stream, rule, room=150.0, v_max=25.0)
    assert not d.accept and d.follower == "m0" and d.follow is None
    # the gap behind m0: its window's front 32.5 m behind m0's centre, the target SLACK inside
    assert d.v_target == pytest.approx(25.0 - (2.0 * 2.0 * (5.0 + 32.5 + 5.0)) ** 0.5)
    nearer = decide(-30.0, 25.0, 2.5, stream, rule, room=150.0, v_max=25.0)
    assert d.v_target < nearer.v_target < 25.0
    assert decide(-40.0, 25.0, 2.5, stream, rule, room=150.0, v_max=25.0).accept
    ahead = decide(5.0, 25.0, 2.5, stream, rule, room=150.0, v_max=33.0)
    assert not ahead.accept and ahead.v_target is None  # 8 m/s faster: 36 m gained in 150 m
    assert decide(5.0, 25.0, 2.5, stream, rule).v_target is None  # no speed limit: gets ahead


FAST_ROUTES = """<routes>
    <vType id="car" vClass="passenger" sigma="0"/>
    <vType id="slow" vClass="passenger" sigma="0" maxSpeed="22"/>
    <route id="main" edges="main_in accel main_out"/>
    <route id="onramp" edges="ramp accel main_out"/>
    <vehicle id="av" type="slow" route="onramp" depart="0" departSpeed="22" departLane="0"/>
    <vehicle id="fast" type="car" route="main" depart="7.3" departSpeed="33.3" departLane="0"/>
</routes>
"""


def _fast_follower(tmp_path, stopping: bool | None) -> tuple[dict, list[str]]:
    """A controlled car limited to 22 m/s enters the acceleration lane with a controlled car at
    33.3 m/s about 83 m behind it on the main line; the summary and the merge's events."""
    tmp_path.mkdir()
    net = foreign.netconvert(tmp_path / "ramp.net.xml", *ramp(33.3, 22).texts())
    (tmp_path / "ramp.rou.xml").write_text(FAST_ROUTES)
    foreign.write_sumocfg(tmp_path / "ramp.sumocfg", net, [tmp_path / "ramp.rou.xml"])
    cfg = {"sumocfg": "ramp.sumocfg", "controlled": {"ids": ["av", "fast"]},
           "planner": {"H": 20, "T_s": 0.1, "r": 2.5, "time_gap": 1.0, "ignore_behind": True,
                       "sensing_radius": 60},
           "sim": {"T_r": 0.1, "tracking": "controller", "lane_keeping": True,
                   "road_bounds": False, "duration": 24.0, "merge_stopping": stopping},
           "outputs": {"plans": False, "trajectories": "all"}}
    (tmp_path / "run.yaml").write_text(yaml.safe_dump(cfg))
    res = sumo_cfs.run(tmp_path / "run.yaml", out=tmp_path / "out")
    ev = res.events
    return res.summary, [f"{r.kind} {r.vehicle_id} {r.other_id}" for r in ev.itertuples()
                         if r.kind in ("merge_accepted", "merge_forced", "emergency_brake")]


def test_a_fast_follower_never_needs_an_emergency_brake_for_a_merging_car(tmp_path):
    """The headway rule accepts the 83 m in front of the fast car, which then brakes beyond its
    decel; with the follower's stopping distance (the default in controlled: scenarios) the ramp
    car lets it pass and merges behind it."""
    summary, events = _fast_follower(tmp_path / "on", None)
    assert summary["collisions_own"] == 0 and summary["collisions_sumo"] == 0
    assert summary["emergency_brakes"] == 0 and summary["bound_violations"] == 0, events
    assert "merge_accepted av fast" in events, events  # behind it, as its new leader
    summary, events = _fast_follower(tmp_path / "off", False)
    assert summary["emergency_brakes"] > 0 and "emergency_brake fast av" in events, events
