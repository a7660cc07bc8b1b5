"""The QP solvers behind ``planner.solver``: one interface, set up once, numbers updated per solve.

Both planners' QPs have the form ``min 1/2 z' P z + q' z  s.t.  l <= A z <= u`` with a sparsity
structure fixed at set-up (``P`` upper triangular CSC, ``A`` CSC); each solve gives new ``q``,
``l``, ``u`` and the values ``Ax`` of ``A`` in its CSC data order, a warm start and returns the
solution, the duals and the status. Rows with ``l == u`` are equalities, infinite bounds mean no
bound. The slacks of the QPs (the start slack ``s``, the acceleration rows' ``e``) are ordinary
variables of ``z`` with their own weights in ``P``, so every solver sees the identical problem.

- ``osqp`` (ADMM, sparse): warm-started from the previous primal and duals; polishing recovers the
  exact active-set solution, except where it fails (nearly parallel rows, as the centralized
  planner's pair rows), which then hold only to OSQP's tolerance (~1e-4 to 1e-3 m).
- ``daqp`` (dual active-set, dense; Arnstrom, Bemporad, Axehill 2022): exact to its primal
  tolerance (1e-9 m here) on every solve, warm-started from the previous active set (the rows
  whose warm duals are nonzero). Dense rows: right for the distributed planner's QP (about 44
  variables and 60-200 rows), slower than OSQP on the centralized one's (all vehicles' pairs)
  from N = 4.

Duals follow OSQP's sign convention for both (negative: the lower bound is active, positive: the
upper), so the planners shift and reuse them the same way. A SIGINT during an OSQP solve is caught
by OSQP's own handler and raised again by :func:`~sumo_cfs.interrupt.check_solver`; DAQP installs
no handler, so Python's runs as soon as its solve returns.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import daqp
import numpy as np
import osqp
import scipy.sparse as sp

from ..interrupt import check_solver
from . import compiled
from .geometry import Array

SOLVERS: tuple[str, ...] = ("osqp", "daqp")

# OSQP settings, chosen deliberately:
# - eps 1e-4 with polishing: polishing recovers the exact active-set solution, so the linearised
#   collision rows hold to ~1e-9 m instead of OSQP's ~1e-3 residual, for ~20 us per solve, cheaper
#   than tightening eps further;
# - check_termination 5: the default 25 rounds iteration counts up to multiples of 25, wasting
#   iterations on these small warm-started problems;
# - max_iter 4000 (the default) bounds a bad solve; any status but "solved" triggers the fallback.
OSQP_SETTINGS = dict(
    eps_abs=1e-4,
    eps_rel=1e-4,
    polishing=True,
    check_termination=5,
    max_iter=4000,
    warm_starting=True,
    verbose=False,
)

# DAQP settings, chosen deliberately:
# - primal_tol 1e-9 (default 1e-6): with 1e-6 the centralized planner's nearly parallel pair rows
#   ended up to 9.6e-7 m violated; at 1e-9 every row holds to 1e-9 m, as OSQP's successful polish;
# - iter_limit 1000 (default 10000): a warm-started solve here takes 0-50 active-set changes, and
#   the limit bounds a bad solve as OSQP's max_iter does (its status triggers the fallback).
DAQP_SETTINGS = dict(iter_limit=1000, primal_tol=1e-9)

# DAQP's constraint flags (its include/constants.h): active, active at the lower bound, immutable
_ACTIVE, _LOWER, _EQUALITY = 1, 2, 5
_DAQP_STATUS = {1: "solved", -1: "primal infeasible", -2: "cycling", -3: "dual infeasible",
                -4: "maximum iterations reached", -5: "non convex",
                -6: "overdetermined equality rows"}


@dataclass(slots=True)
class SolverResult:
    """One solve: status (``solved`` on success), primal ``x`` (n,), duals ``y`` (m,), iterations
    (not frozen: its ``__init__`` is on every replanning's path; nothing changes one)."""

    status: str
    x: Array
    y: Array
    iterations: int


class QPSolver(Protocol):
    """A QP of fixed structure; :meth:`solve` takes this solve's numbers."""

    def solve(self, q: Array, l: Array, u: Array, Ax: Array, warm_x: Array,
              warm_y: Array | None) -> SolverResult: ...


def make_solver(name: str, P: sp.csc_matrix, A: sp.csc_matrix, q: Array, l: Array,
                u: Array) -> QPSolver:
    """The solver ``name`` set up for objective ``P`` (upper triangle, CSC) and rows of ``A``'s
    sparsity (CSC), with initial numbers ``q``, ``l``, ``u`` (each solve gives its own; OSQP
    picks its per-row step sizes from the first bounds)."""
    if name == "osqp":
        return OsqpSolver(P, A, q, l, u)
    if name == "daqp":
        return DaqpSolver(P, A)
    raise ValueError(f"unknown solver {name!r} (one of {', '.join(SOLVERS)})")


class OsqpSolver:
    """OSQP on the sparse structure, warm-started from the previous primal and duals."""

    def __init__(self, P: sp.csc_matrix, A: sp.csc_matrix, q: Array, l: Array, u: Array) -> None:
        self.m = A.shape[0]
        self._osqp = osqp.OSQP()
        # OSQP's update(Ax=) writes into the data of the matrix given to setup: hand it copies
        self._osqp.setup(P.copy(), q.copy(), A.copy(), l.copy(), u.copy(), **OSQP_SETTINGS)
        # the wrapper's update / solve call these with the bounds clipped to OSQP's infinity, and
        # keep copies for derivatives (unused here): called directly, ~30 us less per solve
        self._solver = self._osqp._solver
        self._inf = float(self._osqp.constant("OSQP_INFTY"))
        # the bounds clipped to OSQP's infinity, and the cold duals (OSQP copies what it is given)
        self._l, self._u, self._cold_y = np.empty(self.m), np.empty(self.m), np.zeros(self.m)

    def solve(self, q: Array, l: Array, u: Array, Ax: Array, warm_x: Array,
              warm_y: Array | None) -> SolverResult:
        s = self._solver
        compiled.solvers.clip_bounds(l, u, self._inf, self._l, self._u)
        s.update_data_vec(q=q, l=self._l, u=self._u)
        s.update_data_mat(P_x=None, P_i=None, A_x=Ax, A_i=None)
        s.warm_start(warm_x, self._cold_y if warm_y is None else warm_y)
        s.solve()
        info = s.info
        status = info.status
        check_solver(status)  # OSQP catches a SIGINT during the solve: re-raise it
        sol = s.solution
        return SolverResult(status, np.asarray(sol.x), np.asarray(sol.y), int(info.iter))


class DaqpSolver:
    """DAQP on the problem in the variables ``w = R z`` (``P = R'R``): objective ``1/2 w'w +
    (R^-T q)' w``, rows ``A R^-1 w``. DAQP works on that form anyway; handing it an identity
    Hessian lets it skip its own dense triangular product per update (~100 us at 182 x 42, against
    ~10 us for the sparse ``A`` times ``R^-1``, compiled here: scipy's product took ~40 us with its
    checks). Warm-started from the warm duals' active set; the warm primal is not used (a dual
    method starts from an active set)."""

    def __init__(self, P: sp.csc_matrix, A: sp.csc_matrix) -> None:
        Pu = sp.triu(P).toarray()
        H = Pu + Pu.T - np.diag(np.diag(Pu))
        self._Rinv = np.linalg.inv(np.linalg.cholesky(H).T)  # upper triangular, P = R'R
        self._indptr, self._indices = A.indptr.copy(), A.indices.copy()
        n = A.shape[1]
        # leading zeros of each row of R^-1 (upper triangular: j), skipped in the product
        nonzero = self._Rinv != 0.0
        self._lead = np.where(nonzero.any(axis=1), nonzero.argmax(axis=1), n)
        self._M = np.empty(A.shape)
        self._sense = np.empty(A.shape[0], dtype=np.int32)
        self._model = daqp.Model()
        self._model.settings = DAQP_SETTINGS
        self._identity: Array | None = np.eye(n)  # the Hessian, until set up

    def solve(self, q: Array, l: Array, u: Array, Ax: Array, warm_x: Array,
              warm_y: Array | None) -> SolverResult:
        M = self._M  # A R^-1, bit for bit scipy's sparse product (compiled.solvers.csc_times_dense)
        compiled.solvers.csc_times_dense(self._indptr, self._indices, Ax, self._Rinv, self._lead, M)
        f = self._Rinv.T @ q
        # equalities, and the warm active set; rows DAQP cannot activate together (dependent)
        # it drops itself
        sense = self._sense
        compiled.solvers.daqp_sense(l, u, l if warm_y is None else warm_y, warm_y is not None, _EQUALITY,
                                    _ACTIVE, _LOWER, sense)
        if self._identity is not None:
            self._model.setup(self._identity, f, M, u, l, sense)
            self._identity = None
        else:
            self._model.update(f=f, A=M, bupper=u, blower=l, sense=sense)
        w, _, flag, info = self._model.solve()
        status = _DAQP_STATUS.get(int(flag), f"daqp exit flag {flag}")
        return SolverResult(status, self._Rinv @ np.asarray(w), np.asarray(info["lam"]),
                            int(info["iterations"]))
