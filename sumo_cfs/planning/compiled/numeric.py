"""numpy's and Python's scalar arithmetic as compiled functions, for the kernels to make the
numpy code's operations exactly: ``np.minimum``/``np.maximum`` and Python's ``min``/``max`` (which
differ on ties and NaN), ``np.interp``'s interpolation and numpy's pairwise float sum."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


@njit(cache=True)
def np_min(a: float, b: float) -> float:
    """``np.minimum`` of two floats (the first on ties and NaN)."""
    return a if a <= b or a != a else b


@njit(cache=True)
def np_max(a: float, b: float) -> float:
    """``np.maximum`` of two floats (the first on ties and NaN)."""
    return a if a >= b or a != a else b


@njit(cache=True)
def py_min(a: float, b: float) -> float:
    """Python's ``min`` of two floats (the first unless the second is smaller)."""
    return b if b < a else a


@njit(cache=True)
def py_max(a: float, b: float) -> float:
    """Python's ``max`` of two floats (the first unless the second is larger)."""
    return b if b > a else a


@njit(cache=True)
def lerp(x: float, x0: float, x1: float, y0: float, y1: float) -> float:
    """np.interp's value between knots (x0, y0) and (x1, y1), its NaN retry included."""
    slope = (y1 - y0) / (x1 - x0)
    val = slope * (x - x0) + y0
    if np.isnan(val):
        val = slope * (x - x1) + y1
        if np.isnan(val) and y0 == y1:
            val = y0
    return val


@njit(cache=True)
def interp(x: float, xp: Array, fp: Array) -> float:
    """``np.interp(x, xp, fp)`` for sorted ``xp`` (at least two knots), with its arithmetic: the
    rightmost knot at or below ``x``, the end values outside, the knot's value on a knot."""
    K = len(xp)
    if np.isnan(x):
        return x
    lo, hi = 0, K  # first index with xp > x, by bisection
    while lo < hi:
        mid = lo + (hi - lo) // 2
        if x >= xp[mid]:
            lo = mid + 1
        else:
            hi = mid
    j = lo - 1
    if j < 0:
        return fp[0]
    if j >= K - 1:
        return fp[K - 1]
    if xp[j] == x:
        return fp[j]
    return lerp(x, xp[j], xp[j + 1], fp[j], fp[j + 1])


@njit(cache=True)
def pairwise_sum(a: Array) -> float:
    """numpy's float sum of ``a`` (1-D, as ``np.add.reduce``: its pairwise summation, blocks of
    up to 128 in eight partial sums, added to the identity 0.0)."""
    return 0.0 + _pairwise(a)


@njit(cache=True)
def _pairwise(a: Array) -> float:
    n = len(a)
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[i]
        return res
    if n <= 128:
        r = a[:8].copy()
        i = 8
        while i < n - n % 8:
            for j in range(8):
                r[j] += a[i + j]
            i += 8
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        while i < n:
            res += a[i]
            i += 1
        return res
    n2 = n // 2
    n2 -= n2 % 8
    return _pairwise(a[:n2]) + _pairwise(a[n2:])
