"""MCCFS's joint QP over all N vehicles (:mod:`~sumo_cfs.planning.mccfs` has the problem): its
sparsity pattern built once per vehicle set and obstacle capacity, each iteration's numbers
written into it, the solve."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .geometry import Array
from .params import PlannerParams
from .qp import second_difference
from .solvers import SolverResult, make_solver


@dataclass(frozen=True)
class JointRows:
    """The linearized rows of one CFS iteration, in the local frame."""

    pair_grad: Array  # (P, H, 2): g of row (i, j) at step h
    pair_bound: Array  # (P, H)
    ext_grad: Array  # (N, S, H, 2): coefficient on x_i^h
    ext_bound: Array  # (N, S, H)
    road: tuple[Array, Array, Array] | None  # normals (R, H, 2), lo (R, H), hi (R, H)



class JointQP:
    """The joint QP's fixed sparsity pattern for N vehicles, S obstacle slots each, R road rows.

    Entries are listed block by block (start, pairs, obstacles, road); ``perm`` maps that order
    to the positions in the CSC data, as in :class:`~sumo_cfs.planning.qp.VehicleQP`.
    """

    def __init__(self, p: PlannerParams, N: int, slots: int, road: Array) -> None:
        H = p.H
        self.N, self.S, self.H, self.c_o = N, slots, H, p.c_o
        self.nb = nb = 2 * H + 2
        self.n = N * nb
        I, J = np.nonzero(~np.eye(N, dtype=bool))  # ordered pairs, i-major
        self.I, self.J, self.P = I, J, len(I)
        self.road = road  # (R,) indices of the vehicles with a corridor
        R = len(road)
        self.row_pair = 2 * N
        self.row_ext = self.row_pair + self.P * H
        self.row_road = self.row_ext + N * slots * H
        self.m = self.row_road + R * H
        h = np.arange(H)
        xcol = lambda veh: veh[..., None] * nb + 2 * h  # noqa: E731  (.., H) x-column of x^h
        # start rows: x_i^1 (coefficient 1) and s_i (-1)
        v = np.arange(N)
        r0 = 2 * v[:, None] + np.arange(2)  # (N, 2)
        rows = [np.stack([r0, r0], axis=-1).ravel()]
        cols = [np.stack([v[:, None] * nb + np.arange(2), v[:, None] * nb + 2 * H + np.arange(2)],
                         axis=-1).ravel()]
        # pair rows: (P, H, 4) entries g_x, g_y on x_i^h, -g_x, -g_y on x_j^h
        rp = self.row_pair + np.arange(self.P)[:, None] * H + h  # (P, H)
        ci, cj = xcol(I), xcol(J)
        rows.append(np.repeat(rp[..., None], 4, axis=-1).ravel())
        cols.append(np.stack([ci, ci + 1, cj, cj + 1], axis=-1).ravel())
        # obstacle rows: (N, S, H, 2) on x_i^h
        re = self.row_ext + (v[:, None] * slots + np.arange(slots))[..., None] * H + h  # (N, S, H)
        ce = np.broadcast_to(xcol(v)[:, None, :], re.shape)
        rows.append(np.repeat(re[..., None], 2, axis=-1).ravel())
        cols.append(np.stack([ce, ce + 1], axis=-1).ravel())
        # road rows: (R, H, 2) on x_i^h
        rr = self.row_road + np.arange(R)[:, None] * H + h
        cr = xcol(road)
        rows.append(np.repeat(rr[..., None], 2, axis=-1).ravel())
        cols.append(np.stack([cr, cr + 1], axis=-1).ravel())
        rows, cols = np.concatenate(rows), np.concatenate(cols)
        nnz = len(rows)
        ids = sp.csc_matrix((np.arange(1, nnz + 1, dtype=float), (rows, cols)), shape=(self.m, self.n))
        self.perm = np.empty(nnz, dtype=int)
        self.perm[ids.data.astype(int) - 1] = np.arange(nnz)
        self.values = np.ones(nnz)
        self.values[1 : 4 * N : 2] = -1.0  # -s_i in the start rows (entries alternate x, s)
        self._sl_pair = slice(4 * N, 4 * N + 4 * self.P * H)
        self._sl_ext = slice(self._sl_pair.stop, self._sl_pair.stop + 2 * N * slots * H)
        self._sl_road = slice(self._sl_ext.stop, self._sl_ext.stop + 2 * R * H)
        A = sp.csc_matrix((self.values[np.argsort(self.perm)], ids.indices.copy(), ids.indptr.copy()),
                          shape=ids.shape)
        A2 = second_difference(H)
        Pi = sp.block_diag([p.c_o * sp.identity(2 * H) + p.c_a * (A2.T @ A2),
                            2.0 * p.c_s * sp.identity(2)], format="csc")
        P = sp.triu(sp.kron(sp.identity(N), Pi, format="csc"), format="csc")
        self.l = np.full(self.m, -np.inf)
        self.u = np.full(self.m, np.inf)
        self.q = np.zeros(self.n)
        self.solver = make_solver(p.solver, P, A, self.q, self.l, self.u)

    def set_rows(self, rows: JointRows, x_c: Array, x_ref: Array, in_range: Array,
                 ext_active: Array) -> None:
        """Numbers of one QP (local frame): ``x_c`` (N, 2), ``x_ref`` (N, H, 2), ``in_range`` (P,)
        pairs with rows, ``ext_active`` (N, S) used obstacle slots."""
        H, nb = self.H, self.nb
        q = self.q.reshape(self.N, nb)
        q[:, : 2 * H] = -self.c_o * x_ref.reshape(self.N, 2 * H)
        self.l[: self.row_pair] = self.u[: self.row_pair] = x_c.ravel()
        g = rows.pair_grad
        self.values[self._sl_pair] = np.concatenate([g, -g], axis=-1).ravel()
        self.l[self.row_pair : self.row_ext] = np.where(in_range[:, None], rows.pair_bound,
                                                        -np.inf).ravel()
        self.values[self._sl_ext] = rows.ext_grad.ravel()
        self.l[self.row_ext : self.row_road] = np.where(ext_active[..., None], rows.ext_bound,
                                                        -np.inf).ravel()
        if rows.road is not None:
            normal, lo, hi = rows.road
            self.values[self._sl_road] = normal.ravel()
            self.l[self.row_road :], self.u[self.row_road :] = lo.ravel(), hi.ravel()

    def solve(self, warm_z: Array, warm_y: Array | None) -> tuple[SolverResult, float]:
        """The solver's result and the wall time of update + solve [s]."""
        Ax = np.empty_like(self.values)
        Ax[self.perm] = self.values
        t = time.perf_counter()
        res = self.solver.solve(self.q, self.l, self.u, Ax, warm_z, warm_y)
        return res, time.perf_counter() - t
