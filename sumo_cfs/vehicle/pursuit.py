"""Pursuit of the planned trajectory in time: the default low-level controller.

Every replanning (``T_r``) the planner hands over a new plan made from the vehicle's current state,
so the controller only has to execute its beginning. It aims at the plan's position a short
``lookahead`` [s] ahead in time, ``P = plan(t + lookahead)``, with constant inputs over ``T_r``:

- steering: the arc of the kinematic bicycle from the current pose through ``P``, curvature
  ``kappa = 2 sin(alpha) / D`` (``D`` the distance to ``P``, ``alpha`` its bearing from the
  heading), ``delta = atan(L kappa)``;
- acceleration: the constant ``a`` that covers the along-track distance ``D cos(alpha)`` in the
  lookahead time, ``a = 2 (D cos(alpha) - v lookahead) / lookahead^2``;
both saturated to the paper's limits (a in [-5, 5] m/s^2, delta in [-45, 45] deg). With a lookahead
of 2 T_r (what the co-simulation uses) the vehicle follows the plan's timing closely; the
path-tracking controller of :mod:`sumo_cfs.vehicle.tracking` follows its geometry instead, and
lags the CFS-DMPC plans (which change lane within a few tenths of a second) far enough for
footprints to overlap in the merge and the overtake.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from sumo_cfs.vehicle.model import VehicleState
from sumo_cfs.vehicle.tracking import TrackingLimits

__all__ = ["PursuitController"]


@dataclass(frozen=True)
class PursuitController:
    """Aims at the plan ``lookahead`` [s] ahead in time; stateless, one instance serves all."""

    wheelbase: float  # [m]
    lookahead: float = 0.04  # [s]
    limits: TrackingLimits = field(default_factory=TrackingLimits)

    def __post_init__(self) -> None:
        if self.wheelbase <= 0.0 or self.lookahead <= 0.0:
            raise ValueError("wheelbase and lookahead must be > 0")

    def control(self, state: VehicleState, plan: ArrayLike, plan_t0: float, t: float,
                T_s: float) -> tuple[float, float]:
        """Return ``(a, delta)`` [m/s^2, rad] to follow ``plan`` (H, 2) from ``state`` at ``t``."""
        p = np.asarray(plan, dtype=float)
        tau = (t - plan_t0 + self.lookahead) / T_s
        k = min(max(int(math.floor(tau)), 0), len(p) - 2)
        target = p[k] + (tau - k) * (p[k + 1] - p[k])
        dx, dy = target[0] - state.x, target[1] - state.y
        D = math.hypot(dx, dy)
        lim = self.limits
        if D < 1e-9:
            a = -state.v / self.lookahead  # stay: stop here
            return min(max(a, lim.a_min), lim.a_max), 0.0
        alpha = math.remainder(math.atan2(dy, dx) - state.theta, math.tau)
        delta = math.atan(self.wheelbase * 2.0 * math.sin(alpha) / D)
        la = self.lookahead
        a = 2.0 * (D * math.cos(alpha) - state.v * la) / la**2
        return (min(max(a, lim.a_min), lim.a_max),
                min(max(delta, -lim.delta_max), lim.delta_max))
