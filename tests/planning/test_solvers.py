"""``planner.solver``: OSQP and DAQP on the planners' QPs give the same answers, DAQP exactly (rows
to 1e-9 m), warm-started from the previous active set; both planners run on either."""

import numpy as np
import pytest
import scipy.sparse as sp

from sumo_cfs.bench import cases
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.qp import VehicleQP
from sumo_cfs.planning.rollout import rollout
from sumo_cfs.planning.solvers import make_solver

from .checks import overlapping_pairs
from .test_cfs_dmpc import GOLDEN_OBJECTIVE


def _qp(H: int = 10) -> tuple[VehicleQP, dict]:
    """A vehicle QP (two neighbour slots, a corridor) with numbers that make rows active: the
    reference 3 m to the left, a neighbour row holding y <= 1, the corridor |y| <= 2.5."""
    qp = VehicleQP(H, 2.0, 11.0, 50.0, capacity=2, road=True)
    x_ref = np.column_stack([np.arange(H) * 2.0, np.full(H, 3.0)])
    grad = np.zeros((2, H, 2))
    grad[0, :, 1] = -1.0  # -y >= -1
    bound = np.zeros((2, H))
    bound[0] = -1.0
    normal = np.tile([0.0, 1.0], (H, 1))
    args = dict(x_ref=x_ref, grad=grad, bound=bound, active=np.array([True, False]),
                road_normal=normal, road_lo=np.full(H, -2.5), road_hi=np.full(H, 2.5),
                warm_x=np.column_stack([np.arange(H) * 2.0, np.zeros(H)]), warm_y=None)
    return qp, args


def _violation(qp: VehicleQP, z: np.ndarray) -> float:
    """The worst bound violation of the last solve's rows at ``z``."""
    Az = sp.csc_matrix((qp._Ax, qp._A.indices, qp._A.indptr), shape=qp._A.shape) @ z
    return float(np.max(np.maximum(qp.l - Az, Az - qp.u)))


def test_both_solvers_agree_on_the_vehicle_qp_and_daqp_holds_its_rows_exactly():
    sols = {}
    for name in ("osqp", "daqp"):
        qp, args = _qp()
        qp.solver = make_solver(name, qp.P, qp._A, qp.q, qp.l, qp.u)
        sol = qp.solve(**args)
        assert sol.status == "solved", name
        sols[name] = (qp, sol)
    (_, s_o), (q_d, s_d) = sols["osqp"], sols["daqp"]
    assert np.max(np.abs(s_o.x - s_d.x)) < 1e-4
    assert np.all(s_d.x[1:, 1] < 1.0 + 1e-9)  # the neighbour row, active from the third step
    z = np.concatenate([s_d.x.ravel(), s_d.s])
    assert _violation(q_d, z) < 1e-9
    # duals in OSQP's convention for both: the held neighbour rows are lower-bound active (< 0)
    rows = slice(q_d.row_collision + 2, q_d.row_collision + q_d.H)
    assert np.all(s_d.y[rows] < 0) and np.all(s_o.y[rows] < 0)
    assert np.max(np.abs(s_o.y - s_d.y)) < 1e-2 * np.max(np.abs(s_d.y))


def test_daqp_warm_start_from_the_previous_active_set_needs_no_more_active_set_changes():
    qp, args = _qp()
    qp.solver = make_solver("daqp", qp.P, qp._A, qp.q, qp.l, qp.u)
    cold = qp.solve(**args)
    warm = qp.solve(**{**args, "warm_y": cold.y})
    assert cold.iterations > 5 and warm.iterations <= 1  # one: the optimality check
    assert np.max(np.abs(warm.x - cold.x)) < 1e-9
    # a warm active set no point satisfies (every row at its lower bound): DAQP drops what it
    # cannot hold and still ends at the optimum
    bad = qp.solve(**{**args, "warm_y": -np.ones(qp.m)})
    assert bad.status == "solved" and np.max(np.abs(bad.x - cold.x)) < 1e-9


def test_infeasible_rows_are_reported_infeasible_by_both():
    for name in ("osqp", "daqp"):
        P = sp.triu(sp.identity(2, format="csc"), format="csc")
        A = sp.csc_matrix(np.array([[1.0, 0.0], [1.0, 0.0]]))
        solver = make_solver(name, P, A, np.zeros(2), np.full(2, -np.inf), np.full(2, np.inf))
        res = solver.solve(np.zeros(2), np.array([1.0, -np.inf]), np.array([np.inf, 0.0]),
                           A.data.copy(), np.zeros(2), None)
        assert "infeasible" in res.status, (name, res.status)


def test_an_unknown_solver_is_refused():
    with pytest.raises(ValueError, match="solver"):
        PlannerParams(solver="cvxopt")
    qp, _ = _qp()
    with pytest.raises(ValueError, match="unknown solver"):
        make_solver("cvxopt", qp.P, qp._A, qp.q, qp.l, qp.u)


def test_canonical_platoon_under_daqp_matches_the_published_objective_and_osqp():
    runs = {}
    for name in ("osqp", "daqp"):
        case = cases.platoon(5, solver=name)
        runs[name] = rollout(case.coordinator, case.states, case.steps)
    run = runs["daqp"]
    obj0 = run.rounds[0].results["0"].objective
    assert abs(obj0 - GOLDEN_OBJECTIVE) <= 1e-3 * abs(GOLDEN_OBJECTIVE)
    assert all(r.status == "solved" for rnd in run.rounds for r in rnd.results.values())
    assert overlapping_pairs(run) == []
    gap = max(abs(a.y - b.y) + abs(a.x - b.x)
              for sa, sb in zip(runs["osqp"].states, run.states, strict=True)
              for a, b in zip(sa.values(), sb.values(), strict=True))
    assert gap < 1e-3


def test_mccfs_pair_rows_hold_exactly_under_daqp_where_osqp_leaves_a_residual():
    """The circle swap's nearly parallel pair rows: OSQP's polishing fails on some and they hold
    only to ~1e-4 m; DAQP's solves hold every row to 1e-9 m."""
    worst = {}
    for name in ("osqp", "daqp"):
        case = cases.circle_swap(4, steps=20, centralized=True, solver=name)
        run = rollout(case.coordinator, case.states, case.steps)
        res = [r for rnd in run.rounds for r in rnd.results.values()]
        assert not any(r.fallback for r in res), name
        worst[name] = -min(min(r.clearance.values()) for r in res)
        assert overlapping_pairs(run) == [], name
    assert worst["osqp"] > 1e-5
    assert worst["daqp"] < 1e-9
