"""Car following in dense traffic (``planning/following.py``): the time gap's reach cap and the
reference's braking profile behind leaders."""

import numpy as np

from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.cfs_dmpc import VehiclePlanner
from sumo_cfs.planning.fallback import straight_plan
from sumo_cfs.planning.following import eased_reach, follow_cap, reach_cap
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Obstacle, Plan

H, T_S = 20, 0.1


def car(vid: str, x: float, v: float, y: float = 0.0) -> Obstacle:
    return Obstacle(vid, straight_plan((x, y), 0.0, v, 0.0, T_S, H), np.array([x, y]), 0.0,
                    l=2.25, w=0.9)


def test_reach_cap_keeps_the_ego_centre_out_of_a_leaders_time_gap_only_behind_it():
    centres = np.array([[20.0, 0.0], [20.0, 4.0], [-20.0, 0.0], [20.0, 2.4]])
    heading = np.tile([1.0, 0.0], (4, 1))
    half_l, half_w = np.full(4, 2.25), np.full(4, 0.9)
    cap = reach_cap(np.zeros(2), centres, heading, half_l, half_w, 2.5, 2.5, rounded=True)
    # the leader: 20 - 2.25 - 2.5; the next lane (3.1 m beside its side) and behind: no cap;
    # 1.5 m beside its side: the circle around the rear corner, sqrt(2.5^2 - 1.5^2) = 2
    assert np.allclose(cap, [15.25, np.inf, np.inf, 20 - 2.25 - 2.0])
    square = reach_cap(np.zeros(2), centres, heading, half_l, half_w, 1.4, 2.3, rounded=False)
    # the rectangles' geometry: 2.3 m behind its rear, within 1.4 m of its side only
    assert np.isclose(square[0], 20 - 2.25 - 2.3) and np.isinf(square[1:]).all()


def plan_behind_a_close_leader(gap: float = 20.0, **kw):
    """The ego at 30 m/s ``gap`` m behind a leader at 30 m/s in its lane (lane keeping), 1 s
    gap."""
    p = PlannerParams(H=H, T_s=T_S, T_r=T_S, r=2.5, time_gap=1.0, ignore_behind=True, **kw)
    ego = VehiclePlanner("ego", p, lane(0.0, (0.0, 0.0)), 30.0,
                         straight_plan((0.0, 0.0), 0.0, 30.0, 0.0, T_S, H), 2)
    return ego.replan(0.0, np.zeros(2), 30.0, [car("lead", gap, 30.0)], theta=0.0)


def test_a_vehicle_inserted_inside_the_time_gap_opens_it_instead_of_falling_back():
    res = plan_behind_a_close_leader()
    assert res.fallback and "infeasible" in res.status  # the paper's rows push it sideways
    res = plan_behind_a_close_leader(gap_recovery=2.0)
    assert res.status == "solved"
    pts = res.plan.points
    assert np.allclose(pts[:, 1], 0.0, atol=1e-6)
    # the gap to the leader opens by about 2 m/s x 1.9 s over the horizon, no more
    gap_end = 20.0 + 30.0 * T_S * (H - 1) - pts[-1, 0]
    assert 20.0 + 3.0 < gap_end < 20.0 + 4.5, gap_end


def test_follow_cap_brakes_the_reference_early_behind_a_slow_leader_only():
    route = lane(0.0)
    x_ref = route.path.reference(np.zeros(2), 30.0, T_S, H)
    slow = np.stack([straight_plan((60.0, 0.0), 0.0, 10.0, 0.0, T_S, H).points])
    half_l, half_w = np.full((1, H), 2.25 + 5.0), np.full((1, 1), 0.9)
    capped = follow_cap(x_ref, route.path, slow - [5.0, 0.0], half_l, half_w, 1.0, 2.5, T_S, 3.0)
    v = np.diff(capped[:, 0]) / T_S
    # 60 - 5 - 7.25 - 2.5 = 45.25 m of room: at most 10 + sqrt(2 * 3 * 45.25) = 26.5 m/s, slowing
    assert v[0] <= 10 + np.sqrt(6 * 45.25) + 1e-9 and np.all(np.diff(v) <= 1e-9) and v[-1] < 25
    assert np.allclose(capped[:, 1], 0.0)
    beside = slow + [0.0, 4.0]
    assert np.array_equal(follow_cap(x_ref, route.path, beside, half_l, half_w, 1.0, 2.5, T_S, 3.0),
                          x_ref)
    behind = slow - [120.0, 0.0]
    assert np.array_equal(follow_cap(x_ref, route.path, behind, half_l, half_w, 1.0, 2.5, T_S, 3.0),
                          x_ref)


def test_the_reach_grows_at_the_recovery_rate_and_eases_into_the_full_time_gap():
    full = np.full((3, H), 30.0)
    reach = eased_reach(full, np.array([29.0, 10.0, np.inf]), 2.0, T_S)
    growth = np.diff(reach, axis=1) / T_S
    assert reach[0, 0] == 29.0 and reach[0, -1] == 30.0 and np.allclose(growth[1], 2.0)
    assert np.array_equal(reach[2], full[2])  # no cap: the full reach from the first step
    # the plan's speed relative to the leader changes by at most 2 m/s^2 (the guard allows 8)
    assert np.all(np.abs(np.diff(growth, axis=1)) / T_S <= 2.0 + 1e-9)


def plan_in_a_standing_queue(a_lead: float, **kw):
    """The ego standing in its lane (lane keeping) 0.45 m behind a leader that drives off at
    ``a_lead`` [m/s^2] and 0.45 m in front of a standing follower: the rectangles' geometry with
    its 0.4 m margin, a 1 s time gap and the acceleration rows, as at the intersection."""
    h, half_l, half_w, gap = 10, 2.25, 0.9, 0.45
    p = PlannerParams(H=h, T_s=T_S, T_r=T_S, geometry="rectangles", margin=0.4, time_gap=1.0,
                      accel_bound=True, gap_recovery=2.0, follow_profile=True, **kw)
    ego = VehiclePlanner("ego", p, lane(0.0, (0.0, 0.0)), 10.0,
                         straight_plan((0.0, 0.0), 0.0, 0.0, 0.0, T_S, h), 2,
                         size=(half_l, half_w))
    tau = T_S * np.arange(h)
    x_lead = 2 * half_l + gap
    lead = Obstacle("lead", Plan(np.stack([x_lead + 0.5 * a_lead * tau**2, 0 * tau], 1), 0.0, T_S),
                    np.array([x_lead, 0.0]), 0.0, l=half_l, w=half_w)
    follower = Obstacle("follower", straight_plan((-x_lead, 0.0), 0.0, 0.0, 0.0, T_S, h),
                        np.array([-x_lead, 0.0]), 0.0, l=half_l, w=half_w)
    return ego.replan(0.0, np.zeros(2), 0.0, [lead, follower], theta=0.0)


def test_a_car_packed_in_a_standing_queue_stands_instead_of_falling_back():
    # the leader's time gap regrows faster than it drives off: standing still is 0.04-0.05 m
    # inside it, the follower leaves no room behind, both QPs are infeasible
    for a_lead in (0.5, 2.0):
        assert plan_in_a_standing_queue(a_lead).fallback
        res = plan_in_a_standing_queue(a_lead, standstill_rows=True)
        assert res.status == "solved", a_lead
        # it holds its place: never towards the follower, never into the leader's footprint
        assert np.all(np.abs(res.plan.points[:, 0]) < 0.05) and np.allclose(res.plan.points[:, 1], 0)


def test_standstill_rows_change_only_the_restart_around_standing_still():
    # 40 m behind: the rows around the previous plan are feasible, no restart, the same plan
    a, b = (plan_behind_a_close_leader(40.0, standstill_rows=on) for on in (False, True))
    assert a.status == b.status == "solved" and np.array_equal(a.plan.points, b.plan.points)
    # 20 m behind (inside the time gap): the restart, where standing still keeps its clearance
    a, b = (plan_behind_a_close_leader(gap_recovery=2.0, standstill_rows=on) for on in (False, True))
    assert a.status == b.status == "solved" and np.allclose(a.plan.points, b.plan.points, atol=1e-3)
