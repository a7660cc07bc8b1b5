"""Kinematic bicycle model of the paper ("Vehicle Model" paragraph).

Units throughout: metres, seconds, radians; angles counter-clockwise from +x.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["VehicleState", "bicycle_step", "bicycle_steps"]


@dataclass(frozen=True)
class VehicleState:
    """Vehicle state: reference point (x, y) [m], heading theta [rad], speed v [m/s] (v >= 0)."""

    x: float
    y: float
    theta: float
    v: float

    @property
    def position(self) -> np.ndarray:
        """The centre as a (2,) array, as the planner takes it."""
        return np.array([self.x, self.y])


def each(f: Callable[..., float], *cols: NDArray[np.float64]) -> NDArray[np.float64]:
    """``f`` (a ``math`` function) on every element: numpy's own tan, arctan, arctan2 and hypot
    differ from libm's in the last bit on some machines, so the columns take ``math``'s, and a
    batch gives bit for bit what one vehicle at a time gives."""
    return np.fromiter(map(f, *(c.tolist() for c in cols)), dtype=float, count=len(cols[0]))


def clip(u: NDArray[np.float64], lo: float, hi: float) -> NDArray[np.float64]:
    """``min(max(u, lo), hi)`` element by element, with Python's rules for ties and NaN."""
    u = np.where(lo > u, lo, u)
    return np.where(hi < u, hi, u)


def _sinc(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """sin(u)/u, evaluated without 0/0 and without cancellation near u = 0."""
    u2 = u * u
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(u) < 1e-4, 1.0 - u2 / 6.0 + u2 * u2 / 120.0,  # error < 1e-21
                        each(math.sin, u) / u)


def bicycle_step(state: VehicleState, a: float, delta: float, T_r: float, L: float) -> VehicleState:
    """:func:`bicycle_steps` for one vehicle."""
    x, y, theta, v = bicycle_steps(np.array([state.x]), np.array([state.y]),
                                   np.array([state.theta]), np.array([state.v]), np.array([a]),
                                   np.array([delta]), T_r, L)
    return VehicleState(float(x[0]), float(y[0]), float(theta[0]), float(v[0]))


def bicycle_steps(x: NDArray[np.float64], y: NDArray[np.float64], theta: NDArray[np.float64],
                  v: NDArray[np.float64], a: NDArray[np.float64], delta: NDArray[np.float64],
                  T_r: float, L: float) -> tuple[NDArray[np.float64], ...]:
    """Advance kinematic bicycles (columns, one element per vehicle) by ``T_r`` [s] with ``a``
    [m/s^2] and ``delta`` held constant; returns the new ``(x, y, theta, v)``.

    Closed-form update of the paper: distance ``L_r = v T_r + a T_r^2 / 2`` travelled along an
    arc of curvature ``kappa = tan(delta) / L`` (``L`` = wheelbase [m]).  The paper writes
    ``tan(delta) / L_r``, which is a typo: the curvature of a kinematic bicycle depends on the
    wheelbase, not on the travelled distance.  Then ``theta1 = theta + kappa L_r`` and

        x1 = x + (sin(theta + kappa L_r) - sin(theta)) / kappa
        y1 = y + (cos(theta) - cos(theta + kappa L_r)) / kappa.

    These are evaluated in the equivalent form ``x1 = x + L_r cos(theta + phi/2) sinc(phi/2)``,
    ``y1 = y + L_r sin(theta + phi/2) sinc(phi/2)`` with ``phi = kappa L_r``, which is exact, has
    no 0/0 and keeps full accuracy as kappa -> 0 (straight line in the limit).

    The vehicle does not reverse: if braking would stop it within the step (``v + a T_r < 0``)
    it stops at ``t_stop = -v / a``, i.e. ``L_r = v^2 / (2 |a|)`` and ``v1 = 0``.  A negative
    input speed is treated as 0.  The returned heading is wrapped to [-pi, pi].

    Raises ``ValueError`` for ``T_r < 0``, ``L <= 0`` or any ``|delta| >= pi/2``.
    """
    if T_r < 0.0:
        raise ValueError(f"T_r must be >= 0, got {T_r}")
    if L <= 0.0:
        raise ValueError(f"wheelbase L must be > 0, got {L}")
    bad = ~(np.abs(delta) < 0.5 * math.pi)
    if bad.any():
        raise ValueError(f"|delta| must be < pi/2, got {delta[bad][0]}")

    v0 = np.where(v < 0.0, 0.0, v)
    v1 = v0 + a * T_r
    stops = v1 < 0.0  # stops inside the step (a < 0 there)
    with np.errstate(divide="ignore", invalid="ignore"):
        L_stop = np.where(v0 > 0.0, -v0 * v0 / (2.0 * a), 0.0)
    L_r = np.where(stops, L_stop, v0 * T_r + 0.5 * a * T_r * T_r)
    v1 = np.where(stops, 0.0, v1)
    L_r = np.where(L_r < 0.0, 0.0, L_r)

    kappa = each(math.tan, delta) / L
    phi = kappa * L_r
    mid = theta + 0.5 * phi
    chord = L_r * _sinc(0.5 * phi)
    return (x + chord * each(math.cos, mid), y + chord * each(math.sin, mid),
            each(math.remainder, theta + phi, np.full(len(phi), 2.0 * math.pi)), v1)
