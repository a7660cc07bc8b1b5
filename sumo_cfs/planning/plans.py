"""Broadcast plans: a trajectory with the time stamp of its first point, and its resampling.

A plan ``points`` (H, 2) holds the planned centre positions at times ``t0 + (h - 1) T_s``. A plan
received at time ``t`` is resampled at ``t + (h - 1) T_s``: it is shifted by ``(t - t0) / T_s`` steps,
which is the ``ceil(T_r / T_s)``-step shift of the published code whenever ``T_r`` is a multiple of
``T_s`` and a linear interpolation otherwise (a plan made ``T_r = 0.02 s`` ago moves 0.02 s on,
not a whole ``T_s``). Past its end the plan is extended with its last velocity, never with its last
point: padding with the last point would zero the neighbour's velocity at the horizon's end and
turn its rectangle sideways.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from . import compiled
from .geometry import Array, unit

if TYPE_CHECKING:
    from .params import PlannerParams


@dataclass(frozen=True)
class Plan:
    """A vehicle's broadcast trajectory: ``points`` [m] (H, 2) from time ``t0`` [s], spaced ``T_s``."""

    points: Array
    t0: float
    T_s: float

    def at(self, t: float, H: int | None = None) -> Array:
        """The plan resampled at ``t + (h - 1) T_s`` for h = 1..H (default: its own length)."""
        return resample(self.points, (t - self.t0) / self.T_s, H or len(self.points))


def resample(points: Array, shift: float | Array, H: int) -> Array:
    """``points`` (..., K, 2) evaluated at fractional indices ``shift + 0..H-1``, extrapolated
    linearly, as one set (:func:`~sumo_cfs.planning.compiled.plans.resample`).

    ``shift`` is a scalar or one per leading index. Indices before 0 extrapolate with the first
    segment's velocity, past K-1 with the last one's.
    """
    if points.ndim == 2 and np.ndim(shift) == 0:  # one plan: no table
        out = np.empty((H, 2))
        compiled.plans.resample_one(np.ascontiguousarray(points, dtype=float), float(shift), H,
                                    out)
        return out
    lead, K = points.shape[:-2], points.shape[-2]
    pts = np.ascontiguousarray(points, dtype=float).reshape(-1, K, 2)
    B = len(pts)
    shifts = np.empty(lead)
    shifts[...] = shift  # a scalar or one per leading index
    out = np.empty((B, H, 2))
    compiled.plans.resample(pts, np.full(B, K), shifts.reshape(B), np.arange(B), H, out)
    return out.reshape(lead + (H, 2))


def resample_plans(plans: Sequence[Plan], t: float, H: int) -> Array:
    """The ``plans`` resampled at ``t`` as one set (n, H, 2), as :func:`resample` resamples
    them stacked; plans of other lengths than ``H`` each alone, as :meth:`Plan.at`."""
    points, K = _stacked(plans, H)
    shift = np.array([(t - pl.t0) / pl.T_s for pl in plans], dtype=float)
    out = np.empty((len(plans), H, 2))
    compiled.plans.resample(points, K, shift, np.arange(len(plans)), H, out)
    return out


def _stacked(plans: Sequence[Plan], H: int) -> tuple[Array, Array]:
    """The ``plans``' points in one array (n, K_max, 2), each from row 0 on, and their counts."""
    K = np.array([len(pl.points) for pl in plans], dtype=np.int64)
    width = int(K.max(initial=H))
    if len(plans) and (width == K).all():
        return np.stack([pl.points for pl in plans]).astype(float, copy=False), K
    points = np.zeros((len(plans), width, 2))
    for i, pl in enumerate(plans):
        points[i, : len(pl.points)] = pl.points
    return points, K


def shift_rows(values: Array, steps: int) -> Array:
    """Shift per-step rows ``values`` (H, ...) by ``steps`` towards the start, repeating the last."""
    if steps <= 0:
        return values.copy()
    steps = min(steps, len(values) - 1)
    return np.concatenate([values[steps:], np.repeat(values[-1:], steps, axis=0)], axis=0)


@dataclass(frozen=True)
class Obstacle:
    """Another road user as the ego sees it: a broadcast (or predicted) plan and its footprint.

    ``heading`` [rad] is its reported heading, used where its plan does not move. ``l``/``w``
    default to the planner's rectangle.
    """

    id: str
    plan: Plan
    position: Array
    heading: float
    l: float | None = None
    w: float | None = None


@dataclass(slots=True)
class PlanResult:
    """The outcome of one replanning of one vehicle (not frozen: a frozen dataclass's ``__init__``
    of its 13 fields took 3 us per replanning; nothing changes one, :func:`dataclasses.replace`
    makes a new one)."""

    plan: Plan
    status: str  # OSQP's status; "fallback: <status>" when the fallback plan was used
    fallback: bool
    cfs_iterations: int
    osqp_iterations: int
    planning_seconds: float  # everything from receiving plans to returning the new plan
    solver_seconds: float  # wall time of OSQP's update + solve
    objective: float  # J in world coordinates without its constant term
    active_constraints: int
    neighbours: tuple[str, ...]
    plan_change: float  # largest move of a plan point against the previous plan shifted to now [m]
    # min over the horizon of each neighbour's linearised phi at the new plan (a lower bound on its
    # true clearance) [m]; empty after a fallback
    clearance: dict[str, float] = field(default_factory=dict)


def neighbour_arrays(t: float, neigh: list[Obstacle],
                     p: PlannerParams) -> tuple[Array, Array, Array, Array]:
    """The chosen neighbours' plans resampled at ``t`` together (M, H, 2), their unit headings
    along them (M, H, 2) and half-lengths and half-widths (M,): what
    :meth:`VehiclePlanner.replan_with` takes."""
    table = PlanTable(t, [o.plan for o in neigh], [o.heading for o in neigh],
                      np.array([p.l if o.l is None else o.l for o in neigh], dtype=float),
                      np.array([p.w if o.w is None else o.w for o in neigh], dtype=float), p.H)
    return table.arrays(np.arange(len(neigh)))


class PlanTable:
    """A round's broadcast plans, one row per road user, for :meth:`arrays`: each vehicle's
    :func:`neighbour_arrays` in one compiled call
    (:func:`~sumo_cfs.planning.compiled.plans.resample_headed`), the same numbers.

    ``plans``, ``headings`` [rad] and half sizes per row; :meth:`set` replaces a row's plan (a
    plan broadcast during the round)."""

    def __init__(self, t: float, plans: Sequence[Plan], headings: Sequence[float],
                 half_l: Array, half_w: Array, H: int) -> None:
        self.t, self.H = t, H
        self.points, self.K = _stacked(plans, H)
        self.shift = np.array([(t - pl.t0) / pl.T_s for pl in plans], dtype=float)
        self.fallback = unit(np.array(headings, dtype=float)).reshape(-1, 2)
        self.half_l, self.half_w = half_l, half_w

    def set(self, row: int, plan: Plan) -> None:
        """Row ``row``'s plan is now ``plan``."""
        K = len(plan.points)
        if self.points.shape[1] < K:
            wider = np.zeros((len(self.points), K, 2))
            wider[:, : self.points.shape[1]] = self.points
            self.points = wider
        self.points[row, :K] = plan.points
        self.K[row] = K
        self.shift[row] = (self.t - plan.t0) / plan.T_s

    def arrays(self, cols: Array) -> tuple[Array, Array, Array, Array]:
        """:func:`neighbour_arrays` for the neighbours in rows ``cols``."""
        M, H = len(cols), self.H
        obs, heading = np.empty((M, H, 2)), np.empty((M, H, 2))
        if M:
            compiled.plans.resample_headed(self.points, self.K, self.shift, cols, self.fallback,
                                           H, 1e-6, obs, heading)
        return obs, heading, self.half_l[cols], self.half_w[cols]
