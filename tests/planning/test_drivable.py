"""The extensions that make plans drivable: the softened along-track acceleration rows,
the ramped restore of a deadlock speed and the keep-clear fallback. Off, they change nothing."""

import hashlib

import numpy as np

from sumo_cfs.bench import cases
from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.cfs_dmpc import VehiclePlanner
from sumo_cfs.planning.fallback import A_BRAKE, keep_clear_decel, straight_plan
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Obstacle
from sumo_cfs.planning.reference import Path
from sumo_cfs.planning.rollout import rollout
from sumo_cfs.planning.stopline import StopLine

P = PlannerParams(H=20)


def along_track_accel(points: np.ndarray, T_s: float) -> np.ndarray:
    """Second differences of a plan along +x (the reference's tangent here) / T_s^2 [m/s^2]."""
    return (points[2:, 0] - 2 * points[1:-1, 0] + points[:-2, 0]) / T_s**2


def slow_down(p: PlannerParams, rounds: int = 1) -> list[np.ndarray]:
    """A vehicle at 20 m/s whose route's speed drops to 2 m/s 25 m ahead, at once: the
    reference brakes without limit there, and the paper's QP follows it far beyond 5 m/s^2."""
    route = lane(0.0)
    grid = np.arange(0.0, 500.0, 1.0)  # arc length; the lane starts at x = -100
    route.path.profile = (grid, np.where(grid < 125.0, 20.0, 2.0))
    init = straight_plan(np.zeros(2), 0.0, 20.0, 0.0, p.T_s, p.H)
    planner = VehiclePlanner("ego", p, route, 20.0, init, capacity=1)
    x, v, plans = np.zeros(2), 20.0, []
    for k in range(rounds):
        res = planner.replan(k * p.T_r, x, v, [])
        assert not res.fallback
        plans.append(res.plan.points)
        nxt = res.plan.points[1]
        v, x = float(np.hypot(*(nxt - x))) / p.T_s, nxt
    return plans


def speed_up(p: PlannerParams) -> np.ndarray:
    """The first plan of a vehicle at 10 m/s whose desired speed is 30 m/s: the paper's QP has no
    velocity state, so its plan starts at about 30 m/s."""
    init = straight_plan(np.zeros(2), 0.0, 10.0, 0.0, p.T_s, p.H)
    planner = VehiclePlanner("ego", p, lane(0.0), 30.0, init, capacity=1)
    return planner.replan(0.0, np.zeros(2), 10.0, []).plan.points


def test_without_the_rows_the_plan_asks_for_more_than_the_controller_can_do():
    assert np.abs(along_track_accel(slow_down(P)[0], P.T_s)).max() > 10.0


def test_the_acceleration_bound_holds_within_the_slack_tolerance():
    p = P.model_copy(update=dict(accel_bound=True))
    for plan in slow_down(p, rounds=10):
        acc = along_track_accel(plan, p.T_s)
        assert np.abs(acc).max() <= p.a_max + 0.1, np.abs(acc).max()
    # and the plan does use what is allowed: it brakes at about the bound
    assert along_track_accel(slow_down(p)[0], p.T_s).min() < -(p.a_max - 0.5)


def test_the_start_row_ties_the_first_step_to_the_measured_speed():
    free = speed_up(P)
    assert (free[1, 0] - free[0, 0]) / P.T_s > 25.0  # 30 m/s from the first step
    p = P.model_copy(update=dict(accel_bound=True, accel_start=True))
    plan = speed_up(p)
    x0 = 0.0 - 10.0 * p.T_s  # the virtual point behind x^c = 0 at the measured 10 m/s
    first = (plan[1, 0] - 2 * plan[0, 0] + x0) / p.T_s**2
    assert abs(first) <= p.a_max + 1.0  # softened: 5.5 here, against ~200 m/s^2 without


def test_a_heavier_slack_weight_holds_the_bound_tighter():
    excess = []
    for w in (0.01, 10.0):
        p = P.model_copy(update=dict(accel_bound=True, accel_weight=w))
        excess.append(np.abs(along_track_accel(slow_down(p)[0], p.T_s)).max() - p.a_max)
    assert excess[0] > 1.0 > 0.1 > excess[1]


def test_the_rows_live_beside_an_active_stop_line():
    p = P.model_copy(update=dict(accel_bound=True))
    init = straight_plan(np.zeros(2), 0.0, 10.0, 0.0, p.T_s, p.H)
    planner = VehiclePlanner("ego", p, lane(0.0), 10.0, init, capacity=1)
    line = StopLine(np.array([30.0, 0.0]), np.array([1.0, 0.0]))
    x, v = np.zeros(2), 10.0
    for k in range(30):
        res = planner.replan(k * p.T_r, x, v, [], stop=line)
        assert not res.fallback
        assert res.plan.points[:, 0].max() <= 29.5 + 1e-6
        assert np.abs(along_track_accel(res.plan.points, p.T_s)).max() <= p.a_max + 0.1
        nxt = res.plan.points[1]
        v, x = float(np.hypot(*(nxt - x))) / p.T_s, nxt


def _digest(**kw) -> str:
    h = hashlib.sha256()
    for make in (cases.merge, cases.crossing):
        c = make(steps=30, **kw)
        run = rollout(c.coordinator, c.states, c.steps, tracking=c.tracking)
        for rnd in run.rounds:
            for vid in sorted(rnd.results):
                h.update(np.ascontiguousarray(rnd.results[vid].plan.points, np.float64).tobytes())
    return h.hexdigest()


def test_switched_off_the_plans_are_bit_identical_to_the_papers_qp():
    """Digest of every plan of the merge and crossing cases (30 rounds each), computed with the
    code before the extensions existed (the first integration), every QP solved by OSQP
    (``free_first`` off)."""
    assert PlannerParams().accel_bound is False and PlannerParams().restore_decel == 0.0
    assert PlannerParams().fallback_keep_clear is False
    assert _digest(free_first=False) == \
        "f43a45bd6c7f104a7420c6d8057ec0db812bbb6122129d3bb032eb7ef553486c"


def test_with_the_free_optimum_the_plans_are_pinned_too():
    """The same digest with ``free_first`` (the default: the exact optimum
    wherever no row binds, OSQP elsewhere), computed when it was introduced: its plans
    differ from OSQP's by its tolerance only (tests/planning/test_free_optimum.py), and this pins
    them bit for bit."""
    assert PlannerParams().free_first is True
    assert _digest() == "03e3fafce7406613758996b52e03e2136460efa225ae9b20388b198da001c756"


def test_a_restored_speed_ramps_down_at_restore_decel():
    """The merge breaks its deadlock (4: 25 m/s, 3: 20 m/s) and later restores 10 m/s: with
    ``restore_decel`` the desired speed comes down by at most ``restore_decel T_r`` a round."""
    c = cases.merge(steps=60, restore_decel=3.0)
    coord, states = c.coordinator, c.states
    v_des: dict[str, list[float]] = {"3": [], "4": []}
    restored = set()
    for k in range(c.steps):
        run = rollout(coord, states, 1, t0=k * coord.p.T_r)
        states = run.states[-1]
        restored |= {e.vehicle for e in run.rounds[0].deadlock_events if e.kind == "restored"}
        for vid, series in v_des.items():
            series.append(coord.planners[vid].v_des)
    assert restored == {"3", "4"}
    for vid, series in v_des.items():
        drops = -np.diff(series)
        assert drops.max() <= 3.0 * coord.p.T_r + 1e-9, (vid, drops.max())  # never at once
        assert (drops > 0).sum() >= 3


def test_keep_clear_brakes_harder_behind_a_braking_leader_and_not_without_one():
    path = Path(np.array([[0.0, 0.0], [500.0, 0.0]]))
    H, T_s, v = 20, 0.1, 25.0
    tau = T_s * np.arange(H)
    # a leader 20 m ahead at 15 m/s, braking at 5 m/s^2
    lead_x = 20.0 + np.where(tau < 3.0, 15.0 * tau - 2.5 * tau**2, 22.5)
    ahead = np.stack([lead_x, np.zeros(H)], axis=1)[None]
    hl, hw = np.full((1, 1), 1.9), np.full((1, 1), 1.0)
    a = keep_clear_decel(path, v, T_s, H, ahead, hl, hw, 1.9, 1.0, A_BRAKE, 8.0)
    assert A_BRAKE < a <= 8.0
    travelled = np.where(tau < v / a, v * tau - 0.5 * a * tau**2, v**2 / (2 * a))
    assert np.all(travelled <= lead_x - 2 * 1.9 - 0.5 + 1e-6)
    # the same leader in the next lane, or behind, asks for nothing beyond 5 m/s^2
    beside = ahead + np.array([0.0, 4.0])
    assert keep_clear_decel(path, v, T_s, H, beside, hl, hw, 1.9, 1.0, A_BRAKE, 8.0) == A_BRAKE
    behind = ahead - np.array([40.0, 0.0])
    assert keep_clear_decel(path, v, T_s, H, behind, hl, hw, 1.9, 1.0, A_BRAKE, 8.0) == A_BRAKE


def test_a_keep_clear_fallback_stays_behind_the_leader_and_records_its_deceleration():
    """Squeezed between two neighbours (an infeasible QP) with a car standing 12 m ahead: the
    paper's fallback brakes at 5 m/s^2 into it; the keep-clear one brakes enough not to."""
    def fall_back(p: PlannerParams):
        init = straight_plan(np.zeros(2), 0.0, 10.0, 0.0, p.T_s, p.H)
        planner = VehiclePlanner("ego", p, lane(0.0), 10.0, init, capacity=3)
        others = [Obstacle(n, straight_plan(np.array([0.0, y]), 0.0, 10.0, 0.0, p.T_s, p.H),
                           np.array([0.0, y]), 0.0) for n, y in (("left", 3.5), ("right", -3.5))]
        stand = np.array([13.0, 0.0])
        others.append(Obstacle("ahead", straight_plan(stand, 0.0, 0.0, 0.0, p.T_s, p.H), stand,
                               0.0))
        return planner.replan(0.1, np.array([1.0, 0.0]), 10.0, others)

    clear_of = 13.0 - 2 * 1.9 - 0.5  # the ego's centre behind the standing car's rear, gap 0.5
    plain = fall_back(P)
    assert plain.fallback and plain.plan.points[-1, 0] > clear_of + 0.5
    res = fall_back(P.model_copy(update=dict(fallback_keep_clear=True)))
    assert res.fallback and res.plan.points[-1, 0] <= clear_of + 1e-6
    a = 10.0**2 / (2 * (clear_of - 1.0))
    assert f"(brake {a:.2f} m/s2)" in res.status, res.status
