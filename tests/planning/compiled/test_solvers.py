"""The solvers' compiled numbers (planning/compiled/solvers.py) against numpy's and scipy's, bit for
bit, and the OSQP wrapper's buffers."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from sumo_cfs.planning import compiled
from sumo_cfs.planning.solvers import DaqpSolver, OsqpSolver


def test_daqp_rows_product_is_scipys_bit_for_bit():
    rng = np.random.default_rng(3)
    A = sp.random(120, 30, density=0.08, format="csc", random_state=4)
    R = np.triu(rng.normal(size=(30, 30)))
    lead = np.arange(30)
    out = np.empty((120, 30))
    compiled.solvers.csc_times_dense(A.indptr, A.indices, A.data, R, lead, out)
    assert np.array_equal(out, A @ R)
    P = sp.csc_matrix(np.eye(30) * 2.0)
    solver = DaqpSolver(P, A)
    assert np.array_equal(solver._lead, lead)


def test_osqp_bounds_clipped_as_numpy_clips_them():
    rng = np.random.default_rng(10)
    l = np.concatenate([rng.normal(size=50) * 1e31, [-np.inf, np.inf, np.nan, -1e30, 1e30]])
    u = l[::-1].copy()
    inf = 1e30
    lo, hi = np.empty_like(l), np.empty_like(u)
    compiled.solvers.clip_bounds(l, u, inf, lo, hi)
    assert np.array_equal(lo, np.maximum(l, -inf), equal_nan=True)
    assert np.array_equal(hi, np.minimum(u, inf), equal_nan=True)


def test_osqp_solver_reuses_its_buffers_without_sharing_results():
    """Two solves' results are separate arrays (the buffers are OSQP's inputs only)."""
    P = sp.csc_matrix(np.eye(2))
    A = sp.csc_matrix(np.eye(2))
    q, l, u = np.zeros(2), np.array([-np.inf, 1.0]), np.array([np.inf, 2.0])
    solver = OsqpSolver(sp.triu(P, format="csc"), A, q, l, u)
    first = solver.solve(np.array([-1.0, 0.0]), l, u, A.data.copy(), np.zeros(2), None)
    x_first = first.x.copy()
    second = solver.solve(np.array([-3.0, 0.0]), l, u, A.data.copy(), first.x, first.y)
    assert np.array_equal(first.x, x_first) and not np.array_equal(second.x, first.x)
    assert first.status == second.status == "solved"
