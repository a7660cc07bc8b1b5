"""Kinematic bicycle model of the paper ("Vehicle Model" paragraph).

Units throughout: metres, seconds, radians; angles counter-clockwise from +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["VehicleState", "bicycle_step"]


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


def _sinc(u: float) -> float:
    """sin(u)/u, evaluated without 0/0 and without cancellation near u = 0."""
    if abs(u) < 1e-4:
        u2 = u * u
        return 1.0 - u2 / 6.0 + u2 * u2 / 120.0  # truncation error < 1e-21
    return math.sin(u) / u


def bicycle_step(state: VehicleState, a: float, delta: float, T_r: float, L: float) -> VehicleState:
    """Advance the kinematic bicycle by ``T_r`` [s] with ``a`` [m/s^2] and ``delta`` held constant.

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

    Raises ``ValueError`` for ``T_r < 0``, ``L <= 0`` or ``|delta| >= pi/2``.
    """
    if T_r < 0.0:
        raise ValueError(f"T_r must be >= 0, got {T_r}")
    if L <= 0.0:
        raise ValueError(f"wheelbase L must be > 0, got {L}")
    if not abs(delta) < 0.5 * math.pi:
        raise ValueError(f"|delta| must be < pi/2, got {delta}")

    v0 = max(state.v, 0.0)
    v1 = v0 + a * T_r
    if v1 < 0.0:  # stops inside the step (a < 0 here)
        L_r = -v0 * v0 / (2.0 * a) if v0 > 0.0 else 0.0
        v1 = 0.0
    else:
        L_r = v0 * T_r + 0.5 * a * T_r * T_r
    L_r = max(L_r, 0.0)

    kappa = math.tan(delta) / L
    phi = kappa * L_r
    mid = state.theta + 0.5 * phi
    chord = L_r * _sinc(0.5 * phi)
    return VehicleState(
        x=state.x + chord * math.cos(mid),
        y=state.y + chord * math.sin(mid),
        theta=math.remainder(state.theta + phi, 2.0 * math.pi),
        v=v1,
    )
