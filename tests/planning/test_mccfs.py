"""The centralized baseline MCCFS: the paper's cases, optimality against CFS-DMPC, KKT conditions
of the joint problem, QP structure, obstacles, corridor and failure handling."""

import numpy as np
from scipy.optimize import nnls

from sumo_cfs.bench import cases
from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.fallback import straight_plan
from sumo_cfs.planning.geometry import directions_along, signed_distance, unit
from sumo_cfs.planning.mccfs import CentralizedCoordinator
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Obstacle
from sumo_cfs.planning.rollout import rollout
from sumo_cfs.vehicle.model import VehicleState

from .checks import overlapping_pairs

GOLDEN_OBJECTIVE = -9854.5628  # vehicle 0, first replanning, canonical platoon, published code


def _all_solved(run) -> bool:
    return all(r.status == "solved" for rnd in run.rounds for r in rnd.results.values())


def test_canonical_platoon_converges_without_overlap_and_forms_on_the_middle_lane():
    case = cases.platoon(5, centralized=True)
    coord = case.coordinator
    run = rollout(coord, case.states, case.steps)
    # no pair constraint binds at the platoon's optimum: it is each vehicle's own, with the
    # published code's first objective
    obj0 = run.rounds[0].results["0"].objective
    assert abs(obj0 - GOLDEN_OBJECTIVE) <= 1e-3 * abs(GOLDEN_OBJECTIVE)
    assert all(r.cfs_iterations < coord.max_iter for rnd in run.rounds for r in rnd.results.values())
    assert _all_solved(run) and overlapping_pairs(run) == []
    for vid, s in run.states[-1].items():
        assert abs(s.y) < 0.1, (vid, s.y)
    assert run.rounds[-1].consensus
    # time accounting: every vehicle carries the same share of the round
    shares = {r.planning_seconds for r in run.rounds[3].results.values()}
    assert len(shares) == 1


def _same_start(make):
    """A case planned by CFS-DMPC and by MCCFS from the same vehicles and initial plans."""
    dist = make()
    cent = make(centralized=True)
    for vid, pl in dist.coordinator.planners.items():
        assert np.allclose(cent.coordinator.planners[vid].plan.points, pl.plan.points)
    return dist, cent


def test_centralized_round_costs_less_than_the_distributed_round_from_the_same_states():
    """Table II's trend: planning all vehicles jointly finds a lower total cost than each vehicle
    planning against the others' broadcast plans."""
    for make in (cases.merge, cases.crossing):
        dist, cent = _same_start(make)
        rd = dist.coordinator.round(0.0, dist.states)
        rc = cent.coordinator.round(0.0, cent.states)
        assert rd.deadlock_events == []  # same desired speeds, so the same references
        assert cent.coordinator.last_converged
        j_dist = sum(r.objective for r in rd.results.values())
        j_cent = sum(r.objective for r in rc.results.values())
        assert j_cent < j_dist - 10.0, (make.__name__, j_cent, j_dist)
        assert all(min(r.clearance.values()) >= -1e-6 for r in rc.results.values())


def _kkt(coord: CentralizedCoordinator, t: float, states: dict[str, VehicleState]):
    """Plan one round; return the smallest true phi over all ordered pairs and steps (rectangles
    headed along the previous plans, as MCCFS heads them), the number of active pair constraints
    (|phi| < 5 mm) and the relative residual of the KKT stationarity of sum J with multipliers
    >= 0 on them."""
    p, H = coord.p, coord.p.H
    vids = list(coord.planners)
    N = len(vids)
    prev = np.stack([coord.planners[v].plan.at(t, H) for v in vids])
    theta = np.array([states[v].theta for v in vids])
    heading = directions_along(prev, unit(theta))
    rnd = coord.round(t, states)
    X = np.stack([rnd.results[v].plan.points for v in vids])
    x_c = np.array([states[v].position for v in vids])
    x_ref = np.stack([coord.planners[v].route.path.reference(x_c[k], coord.planners[v].v_des,
                                                             p.T_s, H) for k, v in enumerate(vids)])
    # gradient of sum_i J_i with the slack eliminated (s_i = x_i^1 - x_i^c)
    acc = X[:, 2:] - 2 * X[:, 1:-1] + X[:, :-2]
    g_acc = np.zeros_like(X)
    g_acc[:, 2:] += acc
    g_acc[:, 1:-1] -= 2 * acc
    g_acc[:, :-2] += acc
    grad = p.c_o * (X - x_ref) + p.c_a * g_acc
    grad[:, 0] += 2 * p.c_s * (X[:, 0] - x_c)
    I, J = np.nonzero(~np.eye(N, dtype=bool))
    sd, g = signed_distance(X[I], X[J], heading[J], p.l, p.w)
    phi = sd - p.r
    pair, h = np.nonzero(np.abs(phi) < 5e-3)
    G = np.zeros((len(pair), N, H, 2))
    k = np.arange(len(pair))
    G[k, I[pair], h] = g[pair, h]
    G[k, J[pair], h] = -g[pair, h]
    _, residual = nnls(G.reshape(len(pair), -1).T, grad.ravel())
    return float(phi.min()), len(pair), residual / np.linalg.norm(grad)


def test_a_converged_solution_is_a_kkt_point_of_the_joint_problem():
    """At convergence every pairwise constraint phi_ij >= 0 holds on the true (non-convex) signed
    distance, and grad sum J = sum lambda grad phi with lambda >= 0 on the active ones: the first
    merge round, and a circle-swap round that takes CFS many iterations (a single QP would not be
    stationary there)."""
    case = cases.merge(centralized=True)
    phi_min, n_active, rel = _kkt(case.coordinator, 0.0, case.states)
    assert case.coordinator.last_converged and case.coordinator.last_iterations >= 2
    assert phi_min >= -1e-6
    assert n_active >= 20  # the merge presses the vehicles together: far from the free optimum
    assert rel < 1e-4
    case = cases.circle_swap(8, centralized=True)
    coord = case.coordinator
    run = rollout(coord, case.states, 20)
    phi_min, n_active, rel = _kkt(coord, 2.0, run.states[-1])
    assert coord.last_converged and coord.last_iterations > 5
    # OSQP's tolerance when polishing fails (duplicate-like rows (i, j), (j, i) of vehicles side by
    # side often defeat it): rows hold to ~1e-3 m
    assert phi_min >= -5e-3 and n_active >= 20 and rel < 1e-3


def test_crossing_and_merge_run_without_overlap():
    for make in (cases.crossing, cases.merge):
        case = make(centralized=True)
        coord = case.coordinator
        run = rollout(coord, case.states, case.steps)
        assert overlapping_pairs(run) == [], make.__name__
        assert _all_solved(run)
        assert all(rnd.deadlock_events == [] for rnd in run.rounds)  # no deadlock breaking
        assert all(pl.v_des == pl.v_des_original for pl in coord.planners.values())
        assert all(r.cfs_iterations < coord.max_iter for rnd in run.rounds
                   for r in rnd.results.values())


def test_qp_structure_is_built_once_per_vehicle_set_and_rebuilt_after_remove():
    case = cases.platoon(3, centralized=True)
    coord = case.coordinator
    run = rollout(coord, case.states, 6)
    assert coord.setups == 1
    qp = coord._qp
    solver = qp.solver
    run2 = rollout(coord, run.states[-1], 4, t0=0.6)
    assert coord.setups == 1 and coord._qp is qp and qp.solver is solver
    # only the numbers changed: the duals of the last round warm-started this one
    assert max(r.osqp_iterations for r in run2.rounds[1].results.values()) <= 100
    coord.remove("1")
    states = {v: s for v, s in run2.states[-1].items() if v != "1"}
    rnd = coord.round(1.0, states)
    assert coord.setups == 2 and coord._qp is not qp and coord._qp.N == 2
    assert set(rnd.results) == {"0", "2"} and all(r.status == "solved" for r in rnd.results.values())
    rollout(coord, states, 3, t0=1.1)
    assert coord.setups == 2


def test_external_obstacles_constrain_only_the_ego():
    """A non-communicating vehicle in the target lane: the controlled one plans around it."""
    p = PlannerParams(H=20)
    coord = CentralizedCoordinator(p)
    coord.add("ego", lane(0.0), 10.0, VehicleState(0.0, -4.0, 0.0, 10.0), 0.0)
    other = Obstacle("sumo", straight_plan(np.array([2.0, 0.0]), 0.0, 10.0, 0.0, p.T_s, p.H),
                     np.array([2.0, 0.0]), 0.0)
    rnd = coord.round(0.0, {"ego": VehicleState(0.0, -4.0, 0.0, 10.0)}, external=[other])
    res = rnd.results["ego"]
    assert res.status == "solved" and res.neighbours == ("sumo",)
    assert res.clearance["sumo"] >= -1e-6 and res.active_constraints > 0
    sd, _ = signed_distance(res.plan.points, other.plan.points, unit(np.zeros(p.H)), p.l, p.w,
                            with_grad=False)
    assert sd.min() >= p.r - 1e-4
    free = CentralizedCoordinator(p)
    free.add("ego", lane(0.0), 10.0, VehicleState(0.0, -4.0, 0.0, 10.0), 0.0)
    plan_free = free.round(0.0, {"ego": VehicleState(0.0, -4.0, 0.0, 10.0)}).results["ego"].plan
    sd_free, _ = signed_distance(plan_free.points, other.plan.points, unit(np.zeros(p.H)), p.l,
                                 p.w, with_grad=False)
    assert sd_free.min() < p.r - 1.0  # without the rows it would have driven into it


def test_sensing_radius_road_corridor_and_fallback():
    # far apart beyond the sensing radius: no pair rows, no neighbours
    p = PlannerParams(H=10, sensing_radius=20.0)
    coord = CentralizedCoordinator(p)
    st = {"a": VehicleState(0.0, 0.0, 0.0, 10.0), "b": VehicleState(50.0, 0.0, 0.0, 10.0)}
    for v, s in st.items():
        coord.add(v, lane(0.0), 10.0, s, 0.0)
    rnd = coord.round(0.0, st)
    assert all(r.neighbours == () and r.clearance == {} for r in rnd.results.values())
    # a corridor [-1, 1] around y = 0 holds against a target far to the right
    p = PlannerParams(H=20)
    coord = CentralizedCoordinator(p)
    coord.add("ego", lane(-8.0, (7.0, 9.0)), 10.0, VehicleState(0.0, 4.0, 0.0, 10.0), 0.0)
    res = coord.round(0.0, {"ego": VehicleState(0.0, 4.0, 0.0, 10.0)}).results["ego"]
    assert res.status == "solved" and np.all(res.plan.points[1:, 1] >= -1.0 - 1e-6)
    # squeezed between two obstacles 3.5 m to each side: infeasible even standing still
    p = PlannerParams(H=10)
    coord = CentralizedCoordinator(p)
    coord.add("ego", lane(0.0), 10.0, VehicleState(0.0, 0.0, 0.0, 10.0), 0.0)
    others = [Obstacle(n, straight_plan(np.array([0.0, y]), 0.0, 10.0, 0.0, p.T_s, p.H),
                       np.array([0.0, y]), 0.0) for n, y in (("left", 3.5), ("right", -3.5))]
    res = coord.round(0.1, {"ego": VehicleState(1.0, 0.0, 0.0, 10.0)}, external=others).results["ego"]
    assert res.fallback and res.status.startswith("fallback: primal infeasible")
    assert np.allclose(res.plan.points[0], [1.0, 0.0]) and np.all(np.abs(res.plan.points) < 1e3)
