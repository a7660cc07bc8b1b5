"""Reference paths and trajectories: where each vehicle wants to be.

A :class:`Path` is a polyline (a lane centreline, a chain of them through a junction, or a straight
line to a goal in free space). The reference trajectory ``x_ref`` samples it at ``H`` points spaced
``v_des T_s`` in arc length, starting from the projection of the vehicle's current position.
A :class:`Route` adds what the planner needs besides the path: the road corridor (linear QP rows)
and the deadlock measure of eq. (Eq_Deadlock).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import Array


class Path:
    """A polyline with arc length; past its end it continues straight (``extend``) or stops."""

    def __init__(self, points: Array, extend: bool = True) -> None:
        pts = np.asarray(points, dtype=float)
        keep = np.concatenate([[True], np.hypot(*np.diff(pts, axis=0).T) > 1e-9])
        pts = pts[keep]
        if len(pts) < 2:
            raise ValueError("a path needs two distinct points")
        self.points = pts
        self.extend = extend
        seg = np.diff(pts, axis=0)
        self._seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self._tangent = seg / self._seg_len[:, None]
        self.s = np.concatenate([[0.0], np.cumsum(self._seg_len)])
        self.length = float(self.s[-1])
        self._along_lo = np.zeros(len(seg))
        self._along_hi = self._seg_len.copy()
        if extend:
            self._along_lo[0], self._along_hi[-1] = -np.inf, np.inf

    def project(self, points: Array) -> tuple[Array, Array]:
        """Arc length ``s`` of the nearest path point and signed lateral offset (left positive).

        ``points`` is (P, 2). Beyond the ends (with ``extend``) the end segments are prolonged,
        so a vehicle ahead of the path's end still gets a meaningful projection.
        """
        if len(self._seg_len) == 1:  # a straight path: no search
            rel = np.atleast_2d(points) - self.points[0]
            t = self._tangent[0]
            along = rel[:, 0] * t[0] + rel[:, 1] * t[1]
            lateral = rel[:, 1] * t[0] - rel[:, 0] * t[1]
            return np.minimum(np.maximum(along, self._along_lo[0]), self._along_hi[0]), lateral
        rel = np.atleast_2d(points)[:, None, :] - self.points[None, :-1]  # (P, K, 2)
        t = self._tangent
        along = rel[..., 0] * t[:, 0] + rel[..., 1] * t[:, 1]
        lateral = rel[..., 1] * t[:, 0] - rel[..., 0] * t[:, 1]
        along_c = np.minimum(np.maximum(along, self._along_lo), self._along_hi)
        k = np.argmin((along - along_c) ** 2 + lateral**2, axis=1)
        rows = np.arange(len(k))
        return self.s[k] + along_c[rows, k], lateral[rows, k]

    def at(self, s: Array) -> tuple[Array, Array]:
        """Points (.., 2) and unit tangents (.., 2) at arc lengths ``s``."""
        s = np.asarray(s, dtype=float)
        if not self.extend:
            s = np.minimum(np.maximum(s, 0.0), self.length)
        if len(self._seg_len) == 1:
            k = np.zeros(s.shape, dtype=int)
        else:
            k = np.minimum(np.maximum(np.searchsorted(self.s, s, side="right") - 1, 0),
                           len(self._seg_len) - 1)
        tangent = self._tangent[k]
        return self.points[k] + (s - self.s[k])[..., None] * tangent, tangent

    def reference(self, x_c: Array, v_des: float, T_s: float, H: int) -> Array:
        """``x_ref`` (H, 2): H points spaced ``v_des T_s`` from the projection of ``x_c``."""
        s0, _ = self.project(x_c)
        return self.at(s0[0] + v_des * T_s * np.arange(H))[0]


@dataclass(frozen=True)
class Route:
    """A vehicle's reference path with its corridor and deadlock measure.

    ``lateral_bounds`` (lo, hi) [m], offsets from the path (left positive) that the plan's points
    must keep, as linear QP rows; ``(0, 0)`` is the intersection scenario's "do not deviate from the
    lane centreline", ``None`` leaves the plan free. ``deadlock_point``: the intersection variant of
    eq. (Eq_Deadlock), which measures the distance to the point where the outgoing lane leaves the
    junction instead of the distance to the reference path.
    """

    path: Path
    lateral_bounds: tuple[float, float] | None = None
    deadlock_point: tuple[float, float] | None = None

    def deadlock_distances(self, points: Array) -> Array:
        """``d(x^{-n}, x_ref)`` of eq. (Eq_Deadlock): signed (left positive) lateral offsets, or
        distances to ``deadlock_point``."""
        if self.deadlock_point is None:
            return self.path.project(points)[1]
        return np.hypot(*(np.atleast_2d(points) - np.asarray(self.deadlock_point)).T)

    def reached(self, plan_end: Array, epsilon_2: float) -> bool:
        """Whether a plan ending in ``plan_end`` (n, 2) has converged to the reference.

        On a lane: its mean offset is below ``epsilon_2``. With a deadlock point: its last point
        has passed that point along the path.
        """
        if self.deadlock_point is None:
            return bool(abs(np.mean(self.deadlock_distances(plan_end))) < epsilon_2)
        s_end = self.path.project(plan_end[-1:])[0][0]
        s_point = self.path.project(np.asarray([self.deadlock_point]))[0][0]
        return bool(s_end >= s_point)
