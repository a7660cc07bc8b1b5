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

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import kernels
from .geometry import Array, directions_along, unit

if TYPE_CHECKING:
    from .cfs_dmpc import Obstacle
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
    """``points`` (..., K, 2) evaluated at fractional indices ``shift + 0..H-1``, extrapolated linearly.

    ``shift`` is a scalar or one per leading index. Indices before 0 extrapolate with the first
    segment's velocity, past K-1 with the last one's.
    """
    K = points.shape[-2]
    if K == 1:
        return np.repeat(points, H, axis=-2).astype(float)
    if isinstance(shift, float | int):  # one shift: no array tests
        k = int(round(shift))
        whole = K == H and 0 <= k < H and shift == k
    else:
        shift = np.asarray(shift, dtype=float)
        k = int(round(float(shift.flat[0]))) if shift.size else 0
        whole = K == H and 0 <= k < H and bool(np.all(shift == k))
    if whole:  # whole steps (T_r a multiple of T_s): the points from k on, then p[-1] + j step
        out = np.empty(points.shape[:-2] + (H, 2))
        kernels.resample_whole(np.asarray(points, dtype=float).reshape(-1, K, 2), k,
                               out.reshape(-1, H, 2))
        return out
    return resample_interp(points, shift, H)


def resample_interp(points: Array, shift: float | Array, H: int) -> Array:
    """:func:`resample` by linear interpolation alone (also at whole-step shifts), K >= 2: at
    index ``i``, ``p[lo] + (i - lo) (p[lo + 1] - p[lo])`` with ``lo = clip(floor(i), 0, K - 2)``
    (compiled, :func:`~sumo_cfs.planning.kernels.resample_interp`)."""
    lead, K = points.shape[:-2], points.shape[-2]
    pts = np.asarray(points, dtype=float).reshape(-1, K, 2)
    shifts = np.asarray(shift, dtype=float)
    shifts = (shifts if shifts.shape == lead else np.broadcast_to(shifts, lead)).reshape(-1)
    out = np.empty((len(pts), H, 2))
    kernels.resample_interp(pts, shifts, H, out)
    return out.reshape(lead + (H, 2))


def shift_rows(values: Array, steps: int) -> Array:
    """Shift per-step rows ``values`` (H, ...) by ``steps`` towards the start, repeating the last."""
    if steps <= 0:
        return values.copy()
    steps = min(steps, len(values) - 1)
    return np.concatenate([values[steps:], np.repeat(values[-1:], steps, axis=0)], axis=0)


def neighbour_arrays(t: float, neigh: list[Obstacle],
                     p: PlannerParams) -> tuple[Array, Array, Array, Array]:
    """The chosen neighbours' plans resampled at ``t`` (M, H, 2), their unit headings along them
    (M, H, 2) and half-lengths and half-widths (M,): what :meth:`VehiclePlanner.replan_with` takes.

    Plans of the horizon's length are resampled together (one formula for all of them, see
    :func:`~sumo_cfs.planning.plans.resample`), others one by one."""
    H, M = p.H, len(neigh)
    if not M:
        return np.zeros((0, H, 2)), np.zeros((0, H, 2)), np.zeros(0), np.zeros(0)
    if all(len(o.plan.points) == H for o in neigh):
        shifts = np.array([(t - o.plan.t0) / o.plan.T_s for o in neigh])
        obs = resample(np.stack([o.plan.points for o in neigh]), shifts, H)
    else:
        obs = np.stack([o.plan.at(t, H) for o in neigh])
    heading = directions_along(obs, unit([o.heading for o in neigh]))
    half_l = np.array([p.l if o.l is None else o.l for o in neigh], dtype=float)
    half_w = np.array([p.w if o.w is None else o.w for o in neigh], dtype=float)
    return obs, heading, half_l, half_w
