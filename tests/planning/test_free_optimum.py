"""``planner.free_first``: the QP's minimiser over its start rows alone is its exact optimum when
it holds every row (no solve), and the solver answers otherwise."""

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from sumo_cfs.bench import cases
from sumo_cfs.planning.cfs_dmpc import VehiclePlanner
from sumo_cfs.planning.fallback import straight_plan
from sumo_cfs.planning.free_optimum import FreeFirst
from sumo_cfs.planning.qp import AccelRows, VehicleQP
from sumo_cfs.planning.rollout import rollout
from sumo_cfs.scenarios.files import load


def _qp(solver: str, free_first: bool, accel: bool = False, H: int = 10) -> tuple[VehicleQP, dict]:
    """A vehicle QP (two neighbour slots, a corridor, optionally acceleration rows) whose
    reference lies 1 m left of the x axis: the corridor |y| <= 2.5 and a neighbour row y <= 2
    do not bind it."""
    rows = AccelRows(5.0, 10.0, 0.1, start=True) if accel else None
    qp = VehicleQP(H, 2.0, 11.0, 50.0, capacity=2, road=True, accel=rows, solver=solver,
                   free_first=free_first)
    x_ref = np.column_stack([np.arange(H) * 2.0, np.full(H, 1.0)])
    grad = np.zeros((2, H, 2))
    grad[0, :, 1] = -1.0  # -y >= -2
    bound = np.zeros((2, H))
    bound[0] = -2.0
    args = dict(x_ref=x_ref, grad=grad, bound=bound, active=np.array([True, False]),
                road_normal=np.tile([0.0, 1.0], (H, 1)), road_lo=np.full(H, -2.5),
                road_hi=np.full(H, 2.5), warm_x=np.column_stack([np.arange(H) * 2.0, np.zeros(H)]),
                warm_y=None)
    if accel:
        args["accel"] = (np.tile([1.0, 0.0], (H, 1)), 2.0)  # v T_s at 20 m/s, the reference
    return qp, args


def _kkt_residual(qp: VehicleQP, z: np.ndarray, y: np.ndarray) -> float:
    """``|P z + q + A' y|``: stationarity of the returned point and duals."""
    Pu = qp.P.toarray()
    P = Pu + Pu.T - np.diag(np.diag(Pu))
    A = sp.csc_matrix((qp._Ax, qp._A.indices, qp._A.indptr), shape=qp._A.shape)
    return float(np.max(np.abs(P @ z + qp.q + A.T @ y)))


@pytest.mark.parametrize("accel", [False, True])
def test_the_free_optimum_is_daqps_exact_optimum_without_a_solve(accel):
    """No row binds: the free optimum is returned (0 iterations), stationary with duals only on
    the start rows, and DAQP's exact answer to 1e-9; the solver is not called."""
    free, args = _qp("daqp", True, accel)
    assert isinstance(free.solver, FreeFirst)
    calls = []
    inner = free.solver.inner.solve
    free.solver.inner.solve = lambda *a: calls.append(1) or inner(*a)
    sol = free.solve(**args)
    exact, args_e = _qp("daqp", False, accel)
    want = exact.solve(**args_e)
    assert sol.status == want.status == "solved" and sol.iterations == 0 and not calls
    full = (free.solver._K @ free.q)[: len(free.q)]  # with the acceleration slacks
    assert np.array_equal(full[: 2 * free.H], sol.x.ravel())
    assert _kkt_residual(free, full, sol.y) < 1e-9
    assert np.all(sol.y[2:] == 0.0) and np.any(sol.y[:2] != 0.0)
    assert np.max(np.abs(sol.x - want.x)) < 1e-9
    assert np.max(np.abs(sol.y - want.y)) < 1e-7


def test_a_binding_row_goes_to_the_solver():
    """The neighbour row tightened to y <= 0.5 binds: the free point breaks it, so the answer is
    the solver's own, bit for bit, with the row held."""
    free, args = _qp("osqp", True)
    plain, args_p = _qp("osqp", False)
    for a in (args, args_p):
        a["bound"][0] = -0.5
    sol, want = free.solve(**args), plain.solve(**args_p)
    assert sol.iterations > 0 and np.array_equal(sol.x, want.x) and np.array_equal(sol.y, want.y)
    assert np.all(sol.x[:, 1] <= 0.5 + 1e-6)


@pytest.mark.parametrize("case", ["crossing", "merge", "platoon"])
def test_the_paper_cases_plan_the_same_with_and_without(case):
    """The paper's crossing, merge and canonical platoon rolled out with free_first on and off:
    the same states to 1e-6 m (OSQP's polished optimum against the exact one), every QP solved,
    and the free optimum answering some of the QPs (so the switch is exercised)."""
    runs = {}
    for on in (True, False):
        c = cases.platoon(5, free_first=on) if case == "platoon" else \
            getattr(cases, case)(free_first=on)
        runs[on] = rollout(c.coordinator, c.states, c.steps)
    a, b = runs[True], runs[False]
    assert len(a.states) == len(b.states)
    gap = max(abs(p.x - q.x) + abs(p.y - q.y) for sa, sb in zip(a.states, b.states, strict=True)
              for p, q in zip(sa.values(), sb.values(), strict=True))
    assert gap < 1e-6
    results = [r for rnd in a.rounds for r in rnd.results.values()]
    assert all(r.status == "solved" for r in results)
    assert any(r.osqp_iterations == 0 for r in results)


def test_the_config_switch_reaches_the_vehicle_qps():
    """``planner.free_first`` in a config (default on; the paper's scenario configs set it off)
    decides whether a vehicle's QP tries the free optimum first."""
    configs = Path(__file__).resolve().parents[2] / "configs"
    for name, over, want in (("traffic_highway", {}, True), ("merge", {}, False),
                             ("merge", {"planner.free_first": True}, True)):
        cfg, _ = load(configs / f"{name}.yaml", over)
        p = cfg.planner.params(cfg.sim.T_r)
        assert p.free_first is want
        plan = straight_plan(np.zeros(2), 0.0, 10.0, 0.0, p.T_s, p.H)
        vp = VehiclePlanner("a", p, cases.lane(0.0), 10.0, plan, capacity=2)
        assert isinstance(vp._qp.solver, FreeFirst) is want


def test_a_zero_width_corridor_is_a_row_the_free_point_must_hold():
    """Lane keeping's corridor rows have ``lo == hi``: equalities the free point was not computed
    on. A reference 1 m off the lane breaks them, so the solver answers and keeps the lane."""
    free, args = _qp("osqp", True)
    args["road_lo"] = args["road_hi"] = np.zeros(free.H)
    sol = free.solve(**args)
    assert sol.status == "solved" and sol.iterations > 0
    assert np.all(np.abs(sol.x[:, 1]) < 1e-6)
