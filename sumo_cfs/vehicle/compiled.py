"""Compiled kernels of the pursuit controller and the bicycle step over all vehicles at once.

The same floating-point operations in the same order as the numpy column code they replace (kept
as the tests' reference in ``tests/vehicle/test_compiled.py``), one vehicle at a time: the ``math``
functions they call are libm's, as Python's ``math`` module's are. ``math.hypot`` is not (Python
has its own algorithm), so the distance to the pursuit target stays outside
(:func:`~sumo_cfs.vehicle.model.each`); ``math.remainder`` is CPython's ``m_remainder``
(:func:`remainder`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


@njit(cache=True)
def remainder(x: float, y: float) -> float:
    """``math.remainder(x, y)`` for finite ``y != 0`` (CPython's ``m_remainder``, exact); NaN for a
    non-finite ``x`` (where Python returns NaN for NaN and raises for an infinity)."""
    if not math.isfinite(x):
        return math.nan
    absx, absy = abs(x), abs(y)
    m = np.fmod(absx, absy)
    c = absy - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:  # half-way: the even multiple
        r = m - 2.0 * np.fmod(0.5 * (absx - m), absy)
    return math.copysign(1.0, x) * r


@njit(cache=True)
def pursuit_targets(x: Array, y: Array, pts: Array, size: NDArray[np.int64], tau: Array,
                    dx: Array, dy: Array) -> None:
    """Into ``dx, dy``: from each vehicle to its plan's point at ``tau`` [T_s] (the plans stacked in
    ``pts``, ``size`` points each; between the two points around ``tau``, the first or last pair
    beyond the plan's ends)."""
    row0 = 0
    for i in range(len(x)):
        k = int(min(max(np.floor(tau[i]), 0.0), size[i] - 2))
        r = row0 + k
        f = tau[i] - k
        dx[i] = pts[r, 0] + f * (pts[r + 1, 0] - pts[r, 0]) - x[i]
        dy[i] = pts[r, 1] + f * (pts[r + 1, 1] - pts[r, 1]) - y[i]
        row0 += size[i]


@njit(cache=True)
def _clip(u: float, lo: float, hi: float) -> float:
    """:func:`~sumo_cfs.vehicle.model.clip` of one value."""
    if lo > u:
        u = lo
    if hi < u:
        u = hi
    return u


@njit(cache=True)
def pursuit_controls(dx: Array, dy: Array, D: Array, theta: Array, v: Array, wb2: float, la: float,
                     la2: float, a_min: float, a_max: float, delta_max: float, a: Array,
                     delta: Array) -> None:
    """Into ``a, delta``: the pursuit's inputs towards the targets at ``dx, dy`` (distance ``D``);
    ``wb2`` = 2 x wheelbase, ``la2`` = lookahead squared."""
    for i in range(len(D)):
        if D[i] < 1e-9:  # stay: stop here, wheels straight
            a[i] = _clip(-v[i] / la, a_min, a_max)
            delta[i] = 0.0
            continue
        alpha = remainder(math.atan2(dy[i], dx[i]) - theta[i], 2.0 * math.pi)
        delta[i] = _clip(math.atan(wb2 * math.sin(alpha) / D[i]), -delta_max, delta_max)
        a[i] = _clip(2.0 * (D[i] * math.cos(alpha) - v[i] * la) / la2, a_min, a_max)


@njit(cache=True)
def _sinc(u: float) -> float:
    """:func:`~sumo_cfs.vehicle.model._sinc` of one value."""
    u2 = u * u
    if abs(u) < 1e-4:
        return 1.0 - u2 / 6.0 + u2 * u2 / 120.0
    return math.sin(u) / u


@njit(cache=True)
def bicycle(x: Array, y: Array, theta: Array, v: Array, a: Array, delta: Array, T_r: float,
            L: float, x1: Array, y1: Array, theta1: Array, v1: Array) -> int:
    """:func:`~sumo_cfs.vehicle.model.bicycle_steps` into ``x1 .. v1``; returns the index of the
    first ``|delta| >= pi/2`` (nothing written then), or -1."""
    for i in range(len(x)):
        if not abs(delta[i]) < 0.5 * math.pi:
            return i
    for i in range(len(x)):
        v0 = 0.0 if v[i] < 0.0 else v[i]
        vn = v0 + a[i] * T_r
        if vn < 0.0:  # stops inside the step (a < 0 there)
            L_r = -v0 * v0 / (2.0 * a[i]) if v0 > 0.0 else 0.0
            vn = 0.0
        else:
            L_r = v0 * T_r + 0.5 * a[i] * T_r * T_r
        if L_r < 0.0:
            L_r = 0.0
        phi = math.tan(delta[i]) / L * L_r
        mid = theta[i] + 0.5 * phi
        chord = L_r * _sinc(0.5 * phi)
        x1[i] = x[i] + chord * math.cos(mid)
        y1[i] = y[i] + chord * math.sin(mid)
        theta1[i] = remainder(theta[i] + phi, 2.0 * math.pi)
        v1[i] = vn
    return -1


@njit(cache=True)
def sumo_poses(x: Array, y: Array, theta: Array, half: Array, xf: Array, yf: Array,
               angle: Array) -> None:
    """Into ``xf, yf, angle``: the front bumpers (centre + ``half`` length along ``theta``) and the
    SUMO angles (degrees clockwise from north, in [0, 360)) that ``moveToXY`` takes, as the
    session's per-vehicle ``_move`` computes them (numba's ``%`` of floats is Python's)."""
    for i in range(len(x)):
        th = theta[i]
        a = (90.0 - math.degrees(th)) % 360.0
        angle[i] = 0.0 if a >= 360.0 else a
        xf[i] = x[i] + half[i] * math.cos(th)
        yf[i] = y[i] + half[i] * math.sin(th)
