"""The QP's optimum when none of its inequality rows binds, tried before the solver
(``planner.free_first``; off by default).

The distributed planner's QP (:mod:`~sumo_cfs.planning.qp`) is ``min 1/2 z' P z + q' z`` with
equality rows ``E z = 0`` (the start constraint ``x^1 - s = x^c``, 0 in the local frame) and
inequality rows ``l <= A z <= u``. ``P`` and ``E`` never change, so the minimiser over the
equality rows alone is one fixed linear map of ``q``: ``[z; nu] = -K [q; 0]`` with ``K`` the inverse
of the KKT matrix ``[[P, E'], [E, 0]]``, computed once. ``P`` is positive definite (``c_o > 0``),
so when that point satisfies every inequality row it *is* the QP's optimum, exactly (the
inequalities' multipliers are zero, ``nu`` the equalities'), and the solver is not called: a
matrix-vector product and one pass over the rows instead of a factorisation (OSQP refactorises
its KKT matrix on every update of ``A``). Otherwise the solver runs as before.

Why: in ``bench sim``'s grid (250 + 500 vehicles) 75 % of the replannings end with no active row,
and the median solve (OSQP, 5 iterations) is 0.16 ms of a 0.9 ms replanning; at 1000 + 2000
vehicles the solves alone took 0.4 s per step. The result is the exact optimum where OSQP returns
its polished approximation (within its tolerances), so runs differ from ``free_first: false``
runs in the last digits, and chaotic traffic then diverges: hence a switch.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit

from .geometry import Array
from .solvers import QPSolver, SolverResult


@njit(cache=True)
def rows_hold(indptr: Array, indices: Array, Ax: Array, z: Array, l: Array, u: Array,
              free: Array, r: Array) -> bool:
    """``l <= A z <= u`` on every row but the ``free`` ones (bool (m,): the equality rows the
    point was computed on), ``A`` in CSC form with values ``Ax``; ``r`` is scratch (m,). A row
    with ``l == u`` that is not ``free`` (a zero-width corridor) must hold exactly."""
    r[:] = 0.0
    for j in range(len(indptr) - 1):
        zj = z[j]
        for k in range(indptr[j], indptr[j + 1]):
            r[indices[k]] += Ax[k] * zj
    for i in range(len(r)):  # noqa: SIM110 (a loop numba compiles)
        if not free[i] and not (l[i] <= r[i] <= u[i]):
            return False
    return True


class FreeFirst:
    """A :class:`~sumo_cfs.planning.solvers.QPSolver` that returns the minimiser over the
    equality rows ``eq`` (their coefficients fixed at set-up) when it holds every other row, and
    asks ``inner`` otherwise."""

    def __init__(self, inner: QPSolver, P: sp.csc_matrix, A: sp.csc_matrix, eq: Array) -> None:
        self.inner = inner
        Pu = P.toarray()  # the upper triangle
        n, k = A.shape[1], len(eq)
        kkt = np.zeros((n + k, n + k))
        kkt[:n, :n] = Pu + Pu.T - np.diag(np.diag(Pu))
        kkt[n:, :n] = A[eq].toarray()
        kkt[:n, n:] = kkt[n:, :n].T
        self._K = -np.linalg.inv(kkt)[:, :n]  # [z; nu] = K q
        self._n, self._m, self._eq = n, A.shape[0], np.asarray(eq)
        self._free = np.zeros(self._m, dtype=np.bool_)
        self._free[self._eq] = True
        self._indptr, self._indices = A.indptr.copy(), A.indices.copy()
        self._r = np.empty(self._m)

    def solve(self, q: Array, l: Array, u: Array, Ax: Array, warm_x: Array,
              warm_y: Array | None) -> SolverResult:
        sol = self._K @ q
        z = sol[: self._n]
        if rows_hold(self._indptr, self._indices, Ax, z, l, u, self._free, self._r):
            y = np.zeros(self._m)
            y[self._eq] = sol[self._n :]
            return SolverResult("solved", z, y, 0)
        return self.inner.solve(q, l, u, Ax, warm_x, warm_y)
