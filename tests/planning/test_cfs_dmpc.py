"""The per-vehicle QP and planner: conformance with the published implementation, structure,
failure handling."""

import numpy as np

from sumo_cfs.bench import cases
from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.cfs_dmpc import VehiclePlanner
from sumo_cfs.planning.fallback import straight_plan
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Obstacle, Plan
from sumo_cfs.planning.reference import Path, Route
from sumo_cfs.planning.rollout import rollout

from .checks import overlapping_pairs

GOLDEN_OBJECTIVE = -9854.5628  # vehicle 0, first replanning, canonical platoon, published code


def test_canonical_platoon_matches_the_published_objective_and_converges():
    case = cases.platoon(5)
    run = rollout(case.coordinator, case.states, case.steps)
    obj0 = run.rounds[0].results["0"].objective
    assert abs(obj0 - GOLDEN_OBJECTIVE) <= 1e-3 * abs(GOLDEN_OBJECTIVE)
    # every vehicle within 0.1 m of y = 0 from MPC step 7 on
    for k, states in enumerate(run.states[7:], start=7):
        for vid, s in states.items():
            assert abs(s.y) < 0.1, (k, vid, s.y)
    assert overlapping_pairs(run) == []
    assert all(r.status == "solved" for rnd in run.rounds for r in rnd.results.values())


def test_qp_structure_is_built_once_and_only_its_numbers_change():
    case = cases.platoon(3)
    planner = case.coordinator.planners["0"]
    qp = planner._qp
    solver, A_setup = qp.solver, qp._A.copy()
    indices, indptr = qp._A.indices.copy(), qp._A.indptr.copy()
    rollout(case.coordinator, case.states, 10)
    assert planner._qp is qp and qp.solver is solver
    # the matrix we keep was never handed to OSQP, so OSQP's in-place update left it alone
    assert np.array_equal(qp._A.data, A_setup.data)
    assert np.array_equal(qp._A.indices, indices) and np.array_equal(qp._A.indptr, indptr)


def _squeezed(p: PlannerParams) -> tuple[VehiclePlanner, list[Obstacle]]:
    """A vehicle between two neighbours 4 m to each side: no point is 3 m clear of both."""
    init = straight_plan(np.zeros(2), 0.0, 10.0, 0.0, p.T_s, p.H)
    planner = VehiclePlanner("ego", p, lane(0.0), 10.0, init, capacity=2)
    others = [Obstacle(n, straight_plan(np.array([0.0, y]), 0.0, 10.0, 0.0, p.T_s, p.H),
                       np.array([0.0, y]), 0.0) for n, y in (("left", 3.5), ("right", -3.5))]
    return planner, others


def test_an_infeasible_qp_never_reaches_the_vehicle():
    p = PlannerParams(H=10)
    planner, others = _squeezed(p)
    before = planner.plan
    res = planner.replan(0.1, np.array([1.0, 0.0]), 10.0, others)
    assert res.fallback and res.status.startswith("fallback: primal infeasible")
    pts = res.plan.points
    assert np.all(np.abs(pts) < 1e3)  # never OSQP's garbage (about 2e9)
    assert np.allclose(pts[0], [1.0, 0.0])
    # braking along the previous plan: forward, slowing down, never backwards
    step = np.diff(pts[:, 0])
    assert np.all(step >= -1e-12) and np.all(np.diff(step) <= 1e-12) and step[0] < 1.0
    assert np.allclose(pts[:, 1], before.points[0, 1])
    # and the loop goes on: the next replanning with the neighbours gone succeeds
    assert planner.replan(0.2, pts[1], 9.5, []).status == "solved"


def test_sensing_radius_and_nearest_neighbours():
    p = PlannerParams(H=10, sensing_radius=20.0, max_neighbours=2)
    init = straight_plan(np.zeros(2), 0.0, 10.0, 0.0, p.T_s, p.H)
    planner = VehiclePlanner("ego", p, lane(0.0), 10.0, init, capacity=2)
    others = [Obstacle(str(k), straight_plan(np.array([x, 4.0]), 0.0, 10.0, 0.0, p.T_s, p.H),
                       np.array([x, 4.0]), 0.0) for k, x in enumerate([30.0, 5.0, -10.0, 9.0])]
    res = planner.replan(0.1, np.array([1.0, 0.0]), 10.0, others)
    assert res.neighbours == ("1", "3")  # the two nearest within 20 m, in id order


def test_capacity_grows_when_more_neighbours_arrive():
    p = PlannerParams(H=10)
    init = straight_plan(np.zeros(2), 0.0, 10.0, 0.0, p.T_s, p.H)
    planner = VehiclePlanner("ego", p, lane(0.0), 10.0, init, capacity=1)
    others = [Obstacle(str(k), straight_plan(np.array([x, 4.0]), 0.0, 10.0, 0.0, p.T_s, p.H),
                       np.array([x, 4.0]), 0.0) for k, x in enumerate([10.0, -10.0, 20.0])]
    res = planner.replan(0.1, np.array([1.0, 0.0]), 10.0, others)
    assert res.status == "solved" and len(res.neighbours) == 3 and planner._capacity >= 3


def test_road_corridor_rows_keep_the_plan_on_the_road():
    p = PlannerParams(H=20)
    init = straight_plan(np.array([0.0, 4.0]), 0.0, 10.0, 0.0, p.T_s, p.H)
    # target far to the right of the road: the corridor [-1, 1] around y = 0 must hold
    route = lane(-8.0, (7.0, 9.0))
    planner = VehiclePlanner("ego", p, route, 10.0, init, capacity=1)
    res = planner.replan(0.0, np.array([0.0, 4.0]), 10.0, [])
    assert res.status == "solved"
    assert np.all(res.plan.points[1:, 1] >= -1.0 - 1e-6)  # x^1 is tied to x^c by the slack only
    free = VehiclePlanner("ego", p, lane(-8.0), 10.0, init, capacity=1).replan(
        0.0, np.array([0.0, 4.0]), 10.0, [])
    assert free.plan.points[-1, 1] < -5.0  # without the rows it would leave the road


def test_lane_keeping_equality_rows():
    p = PlannerParams(H=10)
    init = straight_plan(np.array([0.0, 0.3]), 0.0, 10.0, 0.0, p.T_s, p.H)
    planner = VehiclePlanner("ego", p, lane(0.0, (0.0, 0.0)), 10.0, init, capacity=1)
    res = planner.replan(0.0, np.array([0.0, 0.3]), 10.0, [])
    assert np.allclose(res.plan.points[1:, 1], 0.0, atol=1e-6)


def test_warm_start_shift_keeps_a_converged_plan_converged():
    """Replanning a settled vehicle with its shifted plan as warm start reproduces it."""
    case = cases.platoon(2)
    run = rollout(case.coordinator, case.states, 25)
    last = run.rounds[-1].results["0"]
    assert last.osqp_iterations <= 50
    pts = last.plan.points
    assert np.allclose(np.diff(pts[:, 0]), 2.0, atol=1e-3) and np.allclose(pts[:, 1], 0, atol=1e-3)


def test_plan_timestamps():
    case = cases.platoon(2)
    run = rollout(case.coordinator, case.states, 3)
    assert [rnd.results["0"].plan.t0 for rnd in run.rounds] == [0.0, 0.1, 0.2]
    assert isinstance(run.rounds[0].results["1"].plan, Plan)


def test_time_gap_and_ignore_behind_shape_who_constrains_a_follower():
    """In one lane: the ego at 20 m/s, a leader 30 m ahead at 10 m/s, a follower 8 m behind. Over
    the 2 s horizon the paper's margin (r + l = 4.9 m) leaves the ego free; a 1 s time gap (10 m
    behind the leader's footprint) holds it back; the follower constrains it only without
    ``ignore_behind``."""
    def car(vid, x, v):
        return Obstacle(vid, straight_plan((x, 0.0), 0.0, v, 0.0, 0.1, 20), np.array([x, 0.0]), 0.0)

    def plan_with(**kw):
        p = PlannerParams(H=20, T_s=0.1, T_r=0.1, **kw)
        ego = VehiclePlanner("ego", p, lane(0.0), 20.0, car("ego", 0.0, 20.0).plan, 2)
        others = [car("lead", 30.0, 10.0), car("back", -8.0, 20.0)]
        return ego.select_neighbours(np.zeros(2), others), ego.replan(0.0, np.zeros(2), 20.0, others)

    near, res = plan_with()
    assert [o.id for o in near] == ["back", "lead"] and res.status == "solved"
    assert res.plan.points[-1, 0] > 37.5  # the paper's margin: it keeps going at 20 m/s
    near, res = plan_with(time_gap=1.0, ignore_behind=True)
    assert [o.id for o in near] == ["lead"] and res.status == "solved"
    # the leader's footprint at the horizon's end reaches back to 49 - 1.9 - 10 = 37.1 m
    assert res.plan.points[-1, 0] <= 37.1 - 3.0 + 1e-3


def test_time_gap_follows_a_turning_neighbour_and_spares_the_lane_beside_it():
    """The roundabout of ``bench networks`` (node rE, 120 s, 20 %, t = 105.8 s): the ego leaves
    the ring on ``:rE_1_0`` into ``outE``, a SUMO car enters beside it from ``inE`` on ``:rE_0_0``
    (3.2 m to the north, not foes), predicted along its lane. Stretched straight back along its
    turning heading, the car's 1 s time gap reached 3 m into the exit lane: the QP moved the plan
    metres, the guard rejected it and the ego stopped in the car's way. Along the car's own plan
    the ego keeps its lane."""
    exit_lane = Path(np.array([[200.63, 167.92], [201.86, 170.32], [203.27, 172.03],
                               [204.86, 173.06], [206.64, 173.40], [260.0, 173.40]]))
    entry = Path(np.array([[206.64, 176.60], [204.86, 176.94], [203.27, 177.97],
                           [201.86, 179.68], [200.63, 182.08]]))
    pos = np.array([208.999, 176.613])
    s0 = entry.project(pos[None])[0]
    ahead = entry.at(s0 + 7.54 * 0.1 * np.arange(20))[0]
    car = Obstacle("c18", Plan(ahead - ahead[0] + pos, 0.0, 0.1), pos, 3.136, 2.5, 0.9)
    p = PlannerParams(H=20, T_s=0.1, T_r=0.1, geometry="rectangles", margin=0.4, time_gap=1.0,
                      ignore_behind=True, r=2.5)
    x0 = np.array([201.670, 169.928])
    route = Route(exit_lane)
    ego = VehiclePlanner("c16", p, route, 6.76, Plan(route.path.reference(x0, 6.76, 0.1, 20), 0.0, 0.1),
                         2, size=(2.5, 0.9))
    res = ego.replan(0.0, x0, 6.76, [car], theta=1.056)
    assert res.status == "solved"
    s, off = exit_lane.project(res.plan.points)
    assert np.all(np.abs(off) < 0.2), off  # in its lane (before: a plan moved by metres)
    assert np.all(np.diff(s) > 0.0)  # and forward along it
