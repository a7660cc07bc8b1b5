"""The per-vehicle QP of problem (Eq_DCFS_opt), built once and updated every replanning.

Variables ``z = [x^1; ...; x^H; s]`` (2H + 2), in a frame translated to the vehicle's current
position ``x^c`` (OSQP's relative tolerance scales with |x|, so world coordinates of kilometres
would loosen it). The objective is

    J = 1/2 c_o ||x - x_ref||^2 + 1/2 c_a ||A x||^2 + c_s ||s||^2

with ``A`` the raw second difference ``x^{h+1} - 2 x^h + x^{h-1}`` over h = 2..H-1. The rows are

    x^1 - s = x^c                                   (2 rows, the start constraint)
    grad(phi)^T x^h >= grad(phi)^T x^h(k) - phi     (one per neighbour slot and step: Eq_DCFS_constraint)
    lo_h <= n_h^T x^h <= hi_h                        (one per step, optional road corridor)
    n^T x^h <= b_stop                                (one per step, optional stop line, see
                                                     ``stopline.py``; +inf bound while inactive)
    |t_h^T (x^{h+1} - 2 x^h + x^{h-1}) + e_h| <= a T_s^2
                                                    (optional, softened along-track acceleration
                                                     bound, one per step h = 2..H-1, and h = 1
                                                     with x^0 = x^c - v T_s u_theta)

With the acceleration rows the variables grow by one slack ``e_h`` per row, penalised by
``w_a / T_s^4 e_h^2`` (``w_a`` per (m/s^2)^2 of excess acceleration at one step). The rows are
in metres (the second difference itself, not divided by ``T_s^2``), so their coefficients are
``t_h``, ``-2 t_h``, ``t_h`` and 1, all O(1), and OSQP's equilibration has little to undo.

The sparsity pattern is fixed by H and the neighbour capacity; unused neighbour slots keep a
placeholder coefficient and infinite bounds. Each replanning only updates ``q``, ``l``, ``u`` and
``Ax``, solved by the ``planner.solver`` of :mod:`~sumo_cfs.planning.solvers` (OSQP or DAQP).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from . import compiled
from .free_optimum import FreeFirst
from .geometry import Array
from .plans import shift_rows
from .solvers import make_solver

_NO_STOP = np.array([1.0, 0.0])  # the stop-line rows' coefficients while inactive (no bound)
_NONE, _NONE_2 = np.empty(0), np.empty((0, 2))  # no road rows
_ORIGIN = np.zeros(2)  # numbers given in the local frame already (x - 0.0 is x)


def second_difference(H: int) -> sp.csc_matrix:
    """``A``: (2(H-2), 2H) raw second differences of a stacked 2-D trajectory."""
    D = sp.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(H - 2, H))
    return sp.kron(D, sp.identity(2), format="csc")


@dataclass(slots=True)
class QPSolution:
    """What one solve returned, in the QP's local frame (not frozen: its ``__init__`` is on
    every replanning's path; nothing changes one)."""

    status: str
    x: Array  # (H, 2) plan, local frame
    s: Array  # (2,) start slack
    y: Array  # duals
    iterations: int
    solve_seconds: float  # wall time of update + solve (update refactorises the KKT matrix)


class VehicleQP:
    """One vehicle's QP: fixed structure, numbers updated each replanning."""

    def __init__(self, H: int, c_o: float, c_a: float, c_s: float, capacity: int, road: bool,
                 stop: bool = False, accel: AccelRows | None = None, solver: str = "osqp",
                 free_first: bool = False):
        self.H, self.capacity, self.road, self.stop = H, capacity, road, stop
        self.accel = accel
        nx = 2 * H
        # acceleration rows, centred at plan index i (0-based): 1..H-2, and 0 with ``start``
        self._acc_centres = np.arange(0 if accel and accel.start else 1, H - 1) if accel \
            else np.arange(0)
        na = len(self._acc_centres)
        A2 = second_difference(H)
        blocks = [c_o * sp.identity(nx) + c_a * (A2.T @ A2), 2.0 * c_s * sp.identity(2)]
        if accel:
            blocks.append(2.0 * accel.weight / accel.T_s**4 * sp.identity(na))
        P = sp.block_diag(blocks, format="csc")
        self.P = sp.triu(P, format="csc")
        self.c_o = c_o
        # rows: 2 start, capacity * H collision (slot-major), H road, H stop line
        self.row_collision = 2
        self.row_road = 2 + capacity * H
        self.row_stop = self.row_road + (H if road else 0)
        self.row_accel = self.row_stop + (H if stop else 0)
        self.m = self.row_accel + na
        rows, cols = [0, 1, 0, 1], [0, 1, nx, nx + 1]
        h = np.arange(H)
        for j in range(capacity):
            r = self.row_collision + j * H + h
            rows += list(r) + list(r)
            cols += list(2 * h) + list(2 * h + 1)
        if road:
            r = self.row_road + h
            rows += list(r) + list(r)
            cols += list(2 * h) + list(2 * h + 1)
        if stop:
            r = self.row_stop + h
            rows += list(r) + list(r)
            cols += list(2 * h) + list(2 * h + 1)
        n_before_accel = len(rows)
        for k, i in enumerate(self._acc_centres):  # x^{i-1} (if any), x^i, x^{i+1}, e_k
            pts = [j for j in (i - 1, i, i + 1) if j >= 0]
            rows += [self.row_accel + k] * (2 * len(pts) + 1)
            cols += [c for j in pts for c in (2 * j, 2 * j + 1)] + [nx + 2 + k]
        nnz = len(rows)
        ids = sp.csc_matrix(
            (np.arange(1, nnz + 1, dtype=float), (rows, cols)), shape=(self.m, nx + 2 + na)
        )
        # position in CSC data of each entry in the order listed above
        self._perm = np.empty(nnz, dtype=int)
        self._perm[ids.data.astype(int) - 1] = np.arange(nnz)
        values = np.ones(nnz)
        values[2:4] = -1.0  # -s in the start rows
        self._A = sp.csc_matrix(
            (values[np.argsort(self._perm)], ids.indices.copy(), ids.indptr.copy()),
            shape=ids.shape,
        )
        self.l = np.full(self.m, -np.inf)
        self.u = np.full(self.m, np.inf)
        self.l[:2] = self.u[:2] = 0.0  # x^1 - s = x^c = 0 in the local frame
        self.q = np.zeros(nx + 2 + na)
        # ``planner.solver`` (solvers.py)
        self.solver = make_solver(solver, self.P, self._A, self.q, self.l, self.u)
        if free_first:  # the optimum over the start rows alone, if it holds every row
            self.solver = FreeFirst(self.solver, self.P, self._A, np.arange(2))
        n_col = capacity * H * 2
        self._col_slice = slice(4, 4 + n_col)
        self._road_slice = slice(4 + n_col, 4 + n_col + (2 * H if road else 0))
        self._stop_slice = slice(self._road_slice.stop, self._road_slice.stop + (2 * H if stop else 0))
        self._accel_slice = slice(n_before_accel, nnz)
        # the matrix's CSC data, updated in place: positions of the collision (slot, x/y, step),
        # road and stop-line (x/y, step) and acceleration coefficients in it
        self._Ax = np.empty(nnz)
        self._Ax[self._perm] = values
        self._pos_col = self._perm[self._col_slice].reshape(capacity, 2, H)
        self._pos_road = self._perm[self._road_slice].reshape(-1, H)
        self._pos_stop = self._perm[self._stop_slice].reshape(-1, H)
        self._pos_accel = self._perm[self._accel_slice]
        self._warm_z = np.zeros(nx + 2 + na)
        self._accel_lim = accel.a_max * accel.T_s**2 if accel else 0.0
        self._shifts: dict[int, Array] = {}

    def dual_shift(self, k: int) -> Array:
        """The row order that moves duals forward by ``k`` plan steps (``y[dual_shift(k)]``): each
        per-step block (collision rows per slot, road, stop line, acceleration) shifted towards
        its start, repeating its last row (:func:`~sumo_cfs.planning.plans.shift_rows`); the start
        rows stay."""
        idx = self._shifts.get(k)
        if idx is None:
            H = self.H
            idx = np.arange(self.m)
            col = idx[self.row_collision : self.row_road].reshape(self.capacity, H).T
            idx[self.row_collision : self.row_road] = shift_rows(col, k).T.ravel()
            for lo, hi in ((self.row_road, self.row_stop), (self.row_stop, self.row_accel),
                           (self.row_accel, self.m)):
                if hi > lo:
                    idx[lo:hi] = shift_rows(idx[lo:hi], k)
            self._shifts[k] = idx
        return idx

    def solve(
        self,
        x_ref: Array,
        grad: Array,
        bound: Array,
        active: Array,
        road_normal: Array | None,
        road_lo: Array | None,
        road_hi: Array | None,
        warm_x: Array,
        warm_y: Array | None,
        stop: tuple[Array, float] | None = None,
        accel: tuple[Array, float] | None = None,
        origin: Array | None = None,
    ) -> QPSolution:
        """Solve with the given numbers, all in the local frame but ``x_ref`` and ``warm_x``,
        which are translated by ``-origin`` (2,) here (default: none, already local).

        ``grad`` (capacity, H, 2) and ``bound`` (capacity, H) give the rows ``grad . x^h >= bound``
        of the used slots ``active`` (capacity,) bool; ``road_*`` (H, 2) / (H,) the corridor rows;
        ``warm_x`` (H, 2) and ``warm_y`` (m,) or None the warm start; ``stop`` (normal (2,),
        bound) the stop-line rows ``normal . x^h <= bound`` (only if built with ``stop``; None:
        inactive, infinite bounds); ``accel`` (tangents (H, 2), start offset) the acceleration
        rows' unit reference tangents and ``t_1 . (x^c - x^0)`` of the virtual point behind the
        start (only if built with ``accel``; required then).
        """
        H = self.H
        if stop is not None and not self.stop:
            raise ValueError("this QP was built without stop-line rows")
        normal, b = (_NO_STOP, np.inf) if stop is None else stop
        if self.accel:
            if accel is None:
                raise ValueError("this QP was built with acceleration rows: give their tangents")
        elif accel is not None:
            raise ValueError("this QP was built without acceleration rows")
        if not self.road:
            road_normal, road_lo, road_hi = _NONE_2, _NONE, _NONE
        Ax = self._Ax  # unused slots: a placeholder coefficient, no bound
        compiled.qp_rows.fill_qp(self.c_o, x_ref, warm_x, _ORIGIN if origin is None else origin, grad,
                                 bound, active, self._pos_col, road_normal, road_lo, road_hi,
                                 self._pos_road, np.asarray(normal, dtype=float), float(b),
                                 self._pos_stop, self.q, Ax, self.l, self.u, self._warm_z)
        if self.accel:
            self._accel_rows(*accel)
        warm_z = self._warm_z  # s = x^1 - x^c, x^c = 0; the acceleration slacks stay 0
        t = time.perf_counter()
        res = self.solver.solve(self.q, self.l, self.u, Ax, warm_z, warm_y)
        elapsed = time.perf_counter() - t
        z = res.x
        return QPSolution(res.status, z[: 2 * H].reshape(H, 2), z[2 * H : 2 * H + 2], res.y,
                          res.iterations, elapsed)

    def _accel_rows(self, tangents: Array, start_offset: float) -> None:
        """Fill the acceleration rows: coefficients ``t_i, -2 t_i, t_i, 1`` and bounds
        ``+-a T_s^2`` (the start row's shifted by the virtual point's ``start_offset``)."""
        acc = self.accel
        assert acc is not None
        compiled.qp_rows.fill_accel(tangents, self._acc_centres, self._pos_accel, self._accel_lim,
                                    acc.start, start_offset, self.row_accel, self._Ax, self.l, self.u)


@dataclass(frozen=True)
class AccelRows:
    """The softened along-track acceleration rows: bound ``a_max`` [m/s^2], slack weight
    ``weight`` [per (m/s^2)^2 and step], plan step ``T_s`` [s], and whether the first step ties to
    the measured speed (``start``)."""

    a_max: float
    weight: float
    T_s: float
    start: bool = False
