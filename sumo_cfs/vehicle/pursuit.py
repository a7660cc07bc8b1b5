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
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sumo_cfs.vehicle import compiled
from sumo_cfs.vehicle.model import VehicleState, each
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
        """Return ``(a, delta)`` [m/s^2, rad] to follow ``plan`` (H, 2) from ``state`` at ``t``
        (:meth:`control_all` for one vehicle)."""
        a, delta = self.control_all(np.array([state.x]), np.array([state.y]),
                                    np.array([state.theta]), np.array([state.v]),
                                    [np.asarray(plan, dtype=float)], np.array([plan_t0]), t, T_s)
        return float(a[0]), float(delta[0])

    def control_all(self, x: NDArray[np.float64], y: NDArray[np.float64],
                    theta: NDArray[np.float64], v: NDArray[np.float64],
                    plans: Sequence[NDArray[np.float64]], plan_t0: NDArray[np.float64], t: float,
                    T_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(a, delta)`` columns for vehicles in columns ``x, y, theta, v`` following ``plans``
        (each (H, 2), first point at ``plan_t0``) at time ``t``: one pass over all of them, compiled
        (:mod:`sumo_cfs.vehicle.compiled`; the numpy columns it replaced cost 3.5 us per vehicle at
        100 vehicles)."""
        la, lim = self.lookahead, self.limits
        n = len(plans)
        size = np.fromiter(map(len, plans), dtype=np.int64, count=n)
        pts = np.concatenate(plans) if n else np.zeros((0, 2))
        dx, dy = np.empty(n), np.empty(n)
        compiled.pursuit_targets(x, y, pts, size, (t - plan_t0 + la) / T_s, dx, dy)
        a, delta = np.empty(n), np.empty(n)
        compiled.pursuit_controls(dx, dy, each(math.hypot, dx, dy), theta, v, self.wheelbase * 2.0, la,
                                 la**2, lim.a_min, lim.a_max, lim.delta_max, a, delta)
        return a, delta
