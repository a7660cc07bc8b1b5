"""Kinematic bicycle model of the paper ("Vehicle Model" paragraph).

Units throughout: metres, seconds, radians; angles counter-clockwise from +x.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from sumo_cfs.vehicle import compiled

__all__ = ["VehicleState", "bicycle_step", "bicycle_steps", "states_of"]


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


_new = object.__new__


def _state(x: float, y: float, theta: float, v: float) -> VehicleState:
    state = _new(VehicleState)
    d = state.__dict__
    d["x"], d["y"], d["theta"], d["v"] = x, y, theta, v
    return state


def states_of(x: Sequence[float], y: Sequence[float], theta: Sequence[float],
              v: Sequence[float]) -> list[VehicleState]:
    """``list(map(VehicleState, x, y, theta, v))`` (columns of Python floats): the same objects,
    their fields set straight into their ``__dict__`` (the frozen dataclass's ``__init__`` sets
    each through ``object.__setattr__``, twice the cost at 200 vehicles per step)."""
    return list(map(_state, x, y, theta, v))


def each(f: Callable[..., float], *cols: NDArray[np.float64]) -> NDArray[np.float64]:
    """``f`` (a ``math`` function) on every element: numpy's own tan, arctan, arctan2 and hypot
    differ from libm's in the last bit on some machines, so the columns take ``math``'s, and a
    batch gives bit for bit what one vehicle at a time gives."""
    return np.fromiter(map(f, *(c.tolist() for c in cols)), dtype=float, count=len(cols[0]))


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

    Raises ``ValueError`` for ``T_r < 0``, ``L <= 0`` or any ``|delta| >= pi/2``. Compiled
    (:func:`~sumo_cfs.vehicle.compiled.bicycle`): the numpy columns it replaced cost 2 us per
    vehicle at 100 vehicles.
    """
    if T_r < 0.0:
        raise ValueError(f"T_r must be >= 0, got {T_r}")
    if L <= 0.0:
        raise ValueError(f"wheelbase L must be > 0, got {L}")
    n = len(x)
    out = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    bad = compiled.bicycle(x, y, theta, v, a, delta, T_r, L, *out)
    if bad >= 0:
        raise ValueError(f"|delta| must be < pi/2, got {delta[bad]}")
    return out
