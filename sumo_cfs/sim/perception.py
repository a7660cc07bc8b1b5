"""How the controlled vehicles see SUMO's own: the vehicles within the perception radius of any
of them, each predicted over the horizon as an obstacle that does not communicate."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from ..planning import kernels
from ..planning.cfs_dmpc import Obstacle
from ..planning.plans import Plan
from ..planning.reference import Path
from .sumo_api import Traffic


class LaneTable:
    """The lane centrelines (:class:`~sumo_cfs.planning.reference.Path`) the prediction has met,
    stacked for :func:`predict_along`: each path's segments and vertices once, found by the path
    object itself (the caller's ``lane_path`` caches them, one per lane)."""

    def __init__(self) -> None:
        self._index: dict[int, int] = {}
        self._paths: list[Path] = []  # kept: their ids stay theirs
        self.arrays: tuple = ()

    def rows(self, paths: list[Path]) -> np.ndarray:
        """The table's index of each of ``paths``, adding the new ones."""
        index, fresh = self._index, False
        for path in paths:
            if id(path) not in index:
                index[id(path)] = len(self._paths)
                self._paths.append(path)
                fresh = True
        if fresh:
            self._stack()
        return np.fromiter((index[id(p)] for p in paths), dtype=np.int64, count=len(paths))

    def _stack(self) -> None:
        ps = self._paths
        seg = np.concatenate([[0], np.cumsum([len(p._tangent) for p in ps])])
        vert = np.concatenate([[0], np.cumsum([len(p.points) for p in ps])])
        self.arrays = (seg, vert, np.concatenate([p._start for p in ps]),
                       np.concatenate([p._tangent for p in ps]),
                       np.concatenate([p._along_lo for p in ps]),
                       np.concatenate([p._along_hi for p in ps]),
                       np.concatenate([p.s for p in ps]), np.concatenate([p.points for p in ps]),
                       np.array([not p.extend for p in ps]), np.array([p.length for p in ps]))


@njit(cache=True)
def predict_along(pos: np.ndarray, speed: np.ndarray, lane: np.ndarray, tau: np.ndarray,
                  seg: np.ndarray, vert: np.ndarray, start: np.ndarray, tangent: np.ndarray,
                  lo: np.ndarray, hi: np.ndarray, s: np.ndarray, points: np.ndarray,
                  clamp: np.ndarray, length: np.ndarray, out: np.ndarray) -> None:
    """Into ``out`` (M, H, 2): each vehicle at ``pos`` (M, 2) predicted at its ``speed`` over
    ``tau`` (H,) along the path ``lane`` of a :class:`LaneTable`'s ``arrays``, from its own
    position (keeping its lateral offset): ``Path.project`` of the position, ``Path.at`` of
    ``s0 + speed tau``, moved to start at the position (the kernels those methods call)."""
    s0, lateral = np.empty(1), np.empty(1)
    ahead, heading = np.empty((len(tau), 2)), np.empty((len(tau), 2))
    for m in range(len(pos)):
        i = lane[m]
        a, b, va, vb = seg[i], seg[i + 1], vert[i], vert[i + 1]
        kernels.project(pos[m:m + 1], start[a:b], tangent[a:b], s[va:vb], lo[a:b], hi[a:b], s0,
                        lateral)
        kernels.path_at(s0[0] + speed[m] * tau, points[va:vb], tangent[a:b], s[va:vb], clamp[i],
                        length[i], ahead, heading)
        for h in range(len(tau)):
            for d in range(2):
                out[m, h, d] = ahead[h, d] - ahead[0, d] + pos[m, d]


def perceive(bg: Traffic, ego: np.ndarray, radius: float, lane_path: Callable[[str], Path | None],
             t: float, T_s: float, H: int, lanes: LaneTable | None = None) -> list[Obstacle]:
    """SUMO's vehicles ``bg`` within ``radius`` of any of the controlled vehicles at ``ego``
    (N, 2), in ``bg``'s order, each predicted at its current speed along its lane's centreline
    (``lane_path``; from its own position, keeping its lateral offset; straight on past the
    lane's end or off the road, where ``lane_path`` gives None).

    One KD-tree query finds them for all controlled vehicles (not a loop over pairs); the
    predictions along lanes in one compiled pass (:func:`predict_along`, on ``lanes``: a run's
    table of the paths met so far, or a new one), with the same arithmetic as one by one."""
    if not bg.ids or radius <= 0 or not len(ego):
        return []
    pos = np.column_stack([bg.x, bg.y])
    ego = ego[np.isfinite(ego).all(axis=1)]
    if not len(ego):
        return []
    # only those in the box around the controlled vehicles, padded (a superset of the pairs within
    # the radius, whatever the rounding): usually few, and the KD-tree is built on them alone
    pad = radius * (1 + 1e-9) + 1e-9
    lo, hi = ego.min(axis=0) - pad, ego.max(axis=0) + pad
    placed = np.flatnonzero(((pos >= lo) & (pos <= hi)).all(axis=1))  # NaN: not placed, never near
    if not len(placed):
        return []
    hits = cKDTree(pos[placed]).query_ball_point(ego, radius, return_sorted=False)
    near = placed[np.unique(np.fromiter(itertools.chain.from_iterable(hits), dtype=np.intp))].tolist()
    tau = T_s * np.arange(H)
    paths = [lane_path(bg.lanes[k]) for k in near]
    along = [m for m, path in enumerate(paths) if path is not None]
    pts = np.empty((len(near), H, 2))
    if along:
        table = lanes if lanes is not None else LaneTable()
        ks = [near[m] for m in along]
        rows = table.rows([paths[m] for m in along])
        predicted = np.empty((len(ks), H, 2))
        predict_along(pos[ks], bg.speed[ks], rows, tau, *table.arrays, predicted)
        pts[along] = predicted
    theta = bg.theta[near].tolist()
    for m, path in enumerate(paths):
        if path is None:  # straight on
            th, k = theta[m], near[m]
            pts[m] = pos[k] + np.outer(float(bg.speed[k]) * tau, (math.cos(th), math.sin(th)))
    ids, at = bg.ids, pos[near]
    return [Obstacle(ids[k], Plan(p, t, T_s), q, th, hl, hw) for k, p, q, th, hl, hw
            in zip(near, pts, at, theta, (bg.length[near] / 2).tolist(), (bg.width[near] / 2).tolist(),
                   strict=True)]
