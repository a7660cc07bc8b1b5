"""MCCFS's non-communicating obstacles (:mod:`~sumo_cfs.planning.mccfs`): their plans resampled
with their footprints, each vehicle's nearest ones, and the time gap's footprints of any plans."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import Array, directions_along, trail, unit
from .params import PlannerParams
from .plans import Obstacle, resample_plans


@dataclass(frozen=True)
class Externals:
    """The non-communicating obstacles of a round: ``obs`` (E, H, 2) rectangle centres (their
    plans resampled at ``t``), ``heading`` (E, H, 2), half sizes ``half_l`` (E, H) and ``half_w``
    (E,); per vehicle ``idx`` (N, M) the obstacles it keeps clear of (-1: none), ``ids`` theirs."""

    obs: Array
    heading: Array
    half_l: Array
    half_w: Array
    idx: Array
    ids: list[tuple[str, ...]]

    @property
    def active(self) -> Array:
        return self.idx >= 0


def externals(t: float, x_c: Array, external: list[Obstacle], p: PlannerParams) -> Externals:
    """The obstacles resampled at ``t`` and, per vehicle at ``x_c`` (N, 2), the nearest
    ``max_neighbours`` within the sensing radius (in id order, as the distributed planner selects
    them)."""
    H, N = p.H, len(x_c)
    if not external:
        return Externals(np.zeros((0, H, 2)), np.zeros((0, H, 2)), np.zeros((0, H)),
                         np.zeros(0), np.zeros((N, 0), dtype=int), [()] * N)
    obs = resample_plans([o.plan for o in external], t, H)
    heading = directions_along(obs, unit([o.heading for o in external]))
    half_l = np.array([[p.l if o.l is None else o.l] for o in external])
    half_w = np.array([p.w if o.w is None else o.w for o in external])
    back, heading, extra = time_gap(obs, heading, p)
    obs, half_l = obs - back, half_l + extra
    pos = np.array([o.position for o in external], dtype=float)
    d = np.hypot(*(x_c[:, None] - pos[None]).transpose(2, 0, 1))  # (N, E)
    order = np.argsort(d, axis=1, kind="stable")[:, : p.max_neighbours]
    names = [o.id for o in external]
    sel = [sorted((e for e in order[k] if d[k, e] <= p.sensing_radius), key=names.__getitem__)
           for k in range(N)]
    idx = np.full((N, max(len(s) for s in sel)), -1, dtype=int)
    for k, s in enumerate(sel):
        idx[k, : len(s)] = s
    return Externals(obs, heading, half_l, half_w, idx, [tuple(names[e] for e in s) for s in sel])


def time_gap(plans: Array, heading: Array, p: PlannerParams) -> tuple[Array, Array, Array]:
    """``time_gap``: the rectangles' centres move back (..., H, 2) along the plan, their
    headings (..., H, 2) and added half-lengths (..., H): ``time_gap`` seconds of the planned
    speed, as in the distributed planner (:func:`~.geometry.trail`)."""
    if p.time_gap <= 0:
        return np.zeros_like(plans), heading, np.zeros(plans.shape[:-1])
    step = np.diff(plans, axis=-2, append=2 * plans[..., -1:, :] - plans[..., -2:-1, :])
    reach = np.hypot(step[..., 0], step[..., 1]) / p.T_s * p.time_gap
    return trail(plans, heading, reach)
