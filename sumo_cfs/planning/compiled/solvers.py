"""Compiled :mod:`~sumo_cfs.planning.solvers`: OSQP's clipped bounds, DAQP's constraint flags and
its rows' product in scipy's order."""

from __future__ import annotations

import numpy as np
from numba import njit

from .numeric import Array, np_max, np_min


@njit(cache=True)
def csc_times_dense(indptr: Array, indices: Array, data: Array, B: Array, lead: Array,
                    out: Array) -> None:
    """``out = A @ B`` for ``A`` in CSC form and dense ``B``, accumulated in scipy's order
    (column by column of ``A``, from zero), so bit for bit scipy's product. ``lead[j]``: the
    number of leading zeros of row ``j`` of ``B``, skipped (adding ``a * 0`` to a sum started at
    +0 leaves it unchanged, so the result is the same)."""
    out[:] = 0.0
    n = B.shape[1]
    for j in range(len(indptr) - 1):
        for ii in range(indptr[j], indptr[j + 1]):
            i, a = indices[ii], data[ii]
            for k in range(lead[j], n):
                out[i, k] += a * B[j, k]


@njit(cache=True)
def daqp_sense(l: Array, u: Array, warm_y: Array, warm: bool, equality: int, active: int,
               lower: int, sense: Array) -> None:
    """DAQP's constraint flags: ``equality`` where ``l == u``; with a ``warm`` start, ``active``
    where the warm dual is positive and ``u`` finite, ``active | lower`` where it is negative and
    ``l`` finite; 0 elsewhere."""
    for i in range(len(l)):
        if l[i] == u[i]:
            sense[i] = equality
        elif warm and warm_y[i] > 0 and np.isfinite(u[i]):
            sense[i] = active
        elif warm and warm_y[i] < 0 and np.isfinite(l[i]):
            sense[i] = active | lower
        else:
            sense[i] = 0


@njit(cache=True)
def clip_bounds(l: Array, u: Array, inf: float, l_out: Array, u_out: Array) -> None:
    """``np.maximum(l, -inf)`` and ``np.minimum(u, inf)`` into ``l_out``/``u_out``."""
    neg = -inf
    for i in range(len(l)):
        l_out[i] = np_max(l[i], neg)
        u_out[i] = np_min(u[i], inf)
