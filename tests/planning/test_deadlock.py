"""Deadlock detection and breaking in the paper's crossing and merge (ideal tracking, no SUMO)."""

import numpy as np

from sumo_cfs.bench import cases
from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.deadlock import Candidate, is_deadlocked, priority_order
from sumo_cfs.planning.fallback import straight_plan
from sumo_cfs.planning.reference import Path
from sumo_cfs.planning.rollout import rollout
from sumo_cfs.vehicle.model import VehicleState

from .checks import overlapping_pairs


def events(run):
    return [(k, e.vehicle, e.kind, e.v_des) for k, r in enumerate(run.rounds)
            for e in r.deadlock_events]


def first(pred, seq):
    return next(k for k, x in enumerate(seq) if pred(x))


def test_criterion():
    assert is_deadlocked(np.array([2.0, 2.005, 2.0]), 0.01, 0.2)
    assert not is_deadlocked(np.array([2.0, 2.05, 2.0]), 0.01, 0.2)  # still moving sideways
    assert not is_deadlocked(np.array([0.1, 0.1, 0.1]), 0.01, 0.2)  # on the reference
    assert is_deadlocked(np.array([-3.0, -3.0]), 0.01, 0.2)  # either side


def test_priority_rules():
    t = np.array([1.0, 0.0])
    front = Candidate("a", np.array([10.0, 0.0]), t, 4.0, frozenset())
    back = Candidate("b", np.array([0.0, 0.0]), t, 1.0, frozenset())
    assert priority_order([back, front], 3.8, 0.2) == ["a", "b"]  # the front vehicle first
    near = Candidate("c", np.array([0.0, 4.0]), t, 2.0, frozenset())
    far = Candidate("d", np.array([1.0, -4.0]), t, -6.0, frozenset())
    assert priority_order([far, near], 3.8, 0.2) == ["c", "d"]  # side by side: smaller |d|
    right = Candidate("e", np.array([0.0, -2.0]), t, -6.0, frozenset())
    left = Candidate("f", np.array([0.0, 2.0]), t, 6.0, frozenset())
    assert priority_order([right, left], 3.8, 0.2) == ["f", "e"]  # symmetric: from the left


def test_crossing_deadlock_is_broken_and_vehicle_2_crosses_first():
    """Paper: both plan into Lane 1, the deadlock is detected, vehicle 2 speeds up and crosses
    first; consensus in 4 T_r."""
    case = cases.crossing()
    run = rollout(case.coordinator, case.states, case.steps)
    ev = events(run)
    detected = [(k, v, speed) for k, v, kind, speed in ev if kind == "detected"]
    assert detected and max(k for k, _, _ in detected) <= 1  # within the first two replannings
    speeds = {v: s for _, v, s in detected}
    assert speeds["2"] > 10.0 and speeds.get("1", 10.0) == 10.0  # 2 speeds up, 1 keeps 10 m/s
    # both plans end in their target lanes collision-free by the 5th replanning (paper: 4 T_r)
    consensus = first(lambda r: r.consensus, run.rounds)
    assert consensus <= 4
    for rnd in run.rounds[consensus:]:
        assert abs(rnd.results["1"].plan.points[-5:, 1].mean() - 4.0) < 0.2
        assert abs(rnd.results["2"].plan.points[-5:, 1].mean() + 4.0) < 0.2
    # vehicle 2 crosses the middle of the road first, and ahead of vehicle 1
    cross = {v: first(lambda s, v=v: (s[v].y < 0) if v == "2" else (s[v].y > 0), run.states)
             for v in ("1", "2")}
    assert cross["2"] <= cross["1"]
    assert run.states[cross["1"]]["2"].x > run.states[cross["1"]]["1"].x + 3.8
    assert overlapping_pairs(run) == []
    assert all(not r.fallback for rnd in run.rounds for r in rnd.results.values())
    final = run.states[-1]
    assert abs(final["1"].y - 4.0) < 0.05 and abs(final["2"].y + 4.0) < 0.05
    # the speed change is undone once vehicle 2 is back on its reference
    assert any(kind == "restored" and v == "2" for _, v, kind, _ in ev)


def test_crossing_under_synchronous_update_plans_both_into_the_middle_lane():
    """Jacobi rounds: in round 0 both vehicles plan against the other's straight initial plan, so
    both head for Lane 1 at once; their footprints then overlap before detection can act."""
    case = cases.crossing(update_order="synchronous")
    run = rollout(case.coordinator, case.states, case.steps)
    r0 = run.rounds[0].results
    assert abs(r0["1"].plan.points[-1, 1]) < 0.5 and abs(r0["2"].plan.points[-1, 1]) < 0.5
    assert overlapping_pairs(run) != []


def test_merge_vehicles_4_and_3_speed_up_and_merge_in_front():
    """Paper: vehicle 4 goes to 25 m/s, vehicle 3 to 20 m/s, 1 and 2 keep 10 m/s; 4 and 3 merge
    into Lane 1 in front of 1 and 2, 4 first; consensus in 3 T_r."""
    case = cases.merge()
    run = rollout(case.coordinator, case.states, case.steps)
    detected = {v: s for _, v, kind, s in events(run) if kind == "detected"}
    assert detected == {"4": 25.0, "3": 20.0}
    assert first(lambda r: r.consensus, run.rounds) <= 4
    merged = {v: first(lambda s, v=v: abs(s[v].y) < 0.2, run.states) for v in ("3", "4")}
    assert merged["4"] < merged["3"]
    end = run.states[-1]
    assert end["4"].x > end["3"].x > end["2"].x > end["1"].x
    assert all(abs(s.y) < 0.05 for s in end.values())
    assert overlapping_pairs(run) == []


def test_deadlock_breaking_can_fire_again_after_recovery():
    case = cases.crossing()
    coord = case.coordinator
    run = rollout(coord, case.states, 30)
    assert [e[1:3] for e in events(run)].count(("2", "restored")) == 1
    assert all(pl.v_des == pl.v_des_original for pl in coord.planners.values())
    # later they meet side by side again and swap back: the same planners deadlock again and
    # break it again
    x, t = max(s.x for s in run.states[-1].values()), 3.0
    states = {"1": VehicleState(x, 4.0, 0.0, 10.0), "2": VehicleState(x, -4.0, 0.0, 10.0)}
    for vid, y in (("1", -4.0), ("2", 4.0)):
        coord.planners[vid].route = lane(y)
        coord.planners[vid].plan = straight_plan(states[vid].position, 0.0, 10.0, t, 0.1, 20)
    again = rollout(coord, states, 30, t0=t)
    assert any(kind == "detected" and speed > 10.0 for _, _, kind, speed in events(again))
    assert overlapping_pairs(again) == []
    end = again.states[-1]
    assert abs(end["1"].y + 4.0) < 0.1 and abs(end["2"].y - 4.0) < 0.1


def test_deadlock_breaking_with_the_cap_raises_no_desired_speed_above_the_lane_limit():
    """With ``deadlock_cap`` the paper's merge speeds vehicles 4 and 3 up to the lane limit only
    (13.9 m/s, not 25 and 20); on a lane whose limit is below the desired speed nobody speeds up."""
    for limit, expected in ((13.9, {"4": 13.9, "3": 13.9}), (8.0, {})):
        case = cases.merge(deadlock_cap=True)
        for pl in case.coordinator.planners.values():
            pl.route.path.limits = np.full(len(pl.route.path.points) - 1, limit)
        run = rollout(case.coordinator, case.states, case.steps)
        detected = {v: s for _, v, kind, s in events(run) if kind == "detected"}
        assert detected == expected
        assert max((s for _, _, _, s in events(run)), default=10.0) <= max(limit, 10.0)


def test_lane_limit_along_a_path():
    path = lane(0.0).path
    assert path.limit_at(5.0) == float("inf")  # unknown: no cap
    path = Path(np.array([[0.0, 0.0], [10.0, 0.0], [30.0, 0.0]]))
    path.limits = np.array([13.9, 27.8])
    assert [path.limit_at(s) for s in (-3.0, 4.0, 10.0, 29.0, 80.0)] == [13.9, 13.9, 27.8, 27.8, 27.8]
