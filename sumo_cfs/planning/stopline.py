"""A stop line: a half-plane the plan must stay behind, and the speed profile that approaches it.

The QP row (one per plan step h = 1..H) is ``n . x^h <= bound``, ``n`` the unit normal along the
path at the line, ``bound = n . point - margin`` (``point`` is where the vehicle's *centre* is when
its front bumper touches the line). It is linear in the plan, so it enters the QP exactly, not as a
fake obstacle. The row is hard. It can never make the QP infeasible from the start point, because
the bound is never put behind the vehicle's current centre (``max(bound, n . x^c)``: a vehicle
already inside the margin holds where it is instead of being pulled back). The QP has no dynamics
bound, though, so a row switched on too late would ask for a deceleration the vehicle cannot make.
Whoever switches the row on (the signal rules in ``sim/signals.py``, later the junction protocol)
does so only when the vehicle can stop before the line (:func:`can_stop`). Otherwise the row stays
off and the vehicle goes.

The reference is capped by ``sqrt(2 b d)`` (``d`` the distance left to the row, ``b``
:data:`B_COMFORT`), so the reference never pulls the plan against the row and the vehicle arrives
at the line at a comfortable deceleration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import compiled
from .geometry import Array

B_COMFORT = 3.0  # comfortable deceleration of the stop-line speed profile [m/s^2]
STOP_MARGIN = 0.5  # the plan's centre stays this far behind the stop point [m]


@dataclass(frozen=True)
class StopLine:
    """Where a vehicle's centre must stop (``point`` [m], (2,)) and the unit ``normal`` (2,)
    pointing in the direction of travel across the line."""

    point: Array
    normal: Array
    margin: float = STOP_MARGIN

    def bound(self, x_c: Array) -> float:
        """The row's right-hand side: ``n . point - margin``, never behind ``n . x_c``."""
        n = self.normal
        return max(float(n @ self.point) - self.margin, float(n @ np.asarray(x_c, dtype=float)))

    def distance(self, x: Array) -> Array:
        """Distance left along the normal from centre positions ``x`` (.., 2) to the row [m]."""
        return float(self.normal @ self.point) - self.margin - np.asarray(x) @ self.normal


def can_stop(v: float, d: float, b: float) -> bool:
    """Whether a vehicle at speed ``v`` [m/s] stops within ``d`` [m] decelerating at ``b``."""
    return v * v <= 2.0 * b * max(d, 0.0) + 1e-9


def cap_reference(x_ref: Array, stop: StopLine, T_s: float, b: float = B_COMFORT) -> Array:
    """``x_ref`` (H, 2) slowed down along its own polyline so that its speed is at most
    ``sqrt(2 b d)``, ``d`` the distance left to the stop row; it reaches the row and stays there.

    Applied after any other speed profile (it only ever lowers the reference's speed). The
    recurrence along the horizon is compiled (:func:`.compiled.profiles.stop_profile`).
    """
    steps = np.hypot(*np.diff(x_ref, axis=0).T)
    if not np.any(steps > 1e-9):
        return x_ref
    s_ref = np.concatenate([[0.0], np.cumsum(steps)])  # the reference's own arc length
    out = np.empty_like(x_ref)
    compiled.profiles.stop_profile(np.ascontiguousarray(x_ref, dtype=float), steps, s_ref,
                                   np.ascontiguousarray(stop.normal, dtype=float),
                                   float(stop.normal @ stop.point) - stop.margin, T_s, b, out)
    return out
