"""How the controlled vehicles see SUMO's own: the vehicles within the perception radius of any
of them, each predicted over the horizon as an obstacle that does not communicate."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from os import PathLike

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from ..planning import compiled
from ..planning.plans import Obstacle, Plan
from ..planning.reference import Path
from ..scenarios.routes import read_net
from ..scenarios.shapes import lane_path
from .sumo.sumo_api import Traffic


class LaneTable:
    """The lane centrelines (:class:`~sumo_cfs.planning.reference.Path`) the prediction has met,
    stacked for :func:`predict_along`: each path's segments and vertices once, found by the path
    object itself (the caller's ``lane_path`` caches them, one per lane). New paths are written
    into the free tail of the columns, whose room doubles when it runs out."""

    _SEG = ("start", "tangent", "lo", "hi")  # the columns per segment

    def __init__(self) -> None:
        self._index: dict[int, int] = {}
        self._paths: list[Path] = []  # kept: their ids stay theirs
        self._col: dict[str, np.ndarray] = {
            "seg": np.zeros(1, dtype=np.int64), "vert": np.zeros(1, dtype=np.int64),
            "start": np.empty((0, 2)), "tangent": np.empty((0, 2)), "lo": np.empty(0),
            "hi": np.empty(0), "s": np.empty(0), "points": np.empty((0, 2)),
            "clamp": np.empty(0, dtype=bool), "length": np.empty(0)}

    @property
    def arrays(self) -> tuple[np.ndarray, ...]:
        """:func:`predict_along`'s table arguments (the columns with their free tails)."""
        c = self._col
        return (c["seg"], c["vert"], c["start"], c["tangent"], c["lo"], c["hi"], c["s"],
                c["points"], c["clamp"], c["length"])

    def rows(self, paths: list[Path]) -> np.ndarray:
        """The table's index of each of ``paths``, adding the new ones."""
        index = self._index
        for path in paths:
            if id(path) not in index:
                index[id(path)] = len(self._paths)
                self._add(path)
        return np.fromiter((index[id(p)] for p in paths), dtype=np.int64, count=len(paths))

    def _add(self, path: Path) -> None:
        n, c = len(self._paths), self._col
        self._paths.append(path)
        k, v = int(c["seg"][n]), int(c["vert"][n])
        nk, nv = k + len(path.segments[0]), v + len(path.points)
        self._put("seg", n + 1, nk)
        self._put("vert", n + 1, nv)
        for name, value in zip(self._SEG, path.segments, strict=True):
            self._put(name, slice(k, nk), value)
        self._put("s", slice(v, nv), path.s)
        self._put("points", slice(v, nv), path.points)
        self._put("clamp", n, not path.extend)
        self._put("length", n, path.length)

    def _put(self, name: str, at: int | slice, value) -> None:
        col = self._col[name]
        end = at.stop if isinstance(at, slice) else at + 1
        if end > len(col):
            grown = np.zeros((max(end, 2 * len(col)), *col.shape[1:]), dtype=col.dtype)
            grown[:len(col)] = col
            col = self._col[name] = grown
        col[at] = value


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
        compiled.reference.project(pos[m:m + 1], start[a:b], tangent[a:b], s[va:vb], lo[a:b], hi[a:b], s0,
                                   lateral)
        compiled.reference.path_at(s0[0] + speed[m] * tau, points[va:vb], tangent[a:b], s[va:vb], clamp[i],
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
    on = [bg.lanes[k] for k in near]
    path_of = {lane: lane_path(lane) for lane in dict.fromkeys(on)}  # once per lane
    paths = [path_of[lane] for lane in on]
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


class Perceiver:
    """A run's perception of SUMO's vehicles (:func:`perceive`), with the lanes' centrelines it
    has met cached and stacked."""

    def __init__(self, net_file: PathLike, radius: float, T_s: float, H: int) -> None:
        self.net_file, self.radius, self.T_s, self.H = net_file, radius, T_s, H
        self._lanes: dict[str, Path] = {}
        self._table = LaneTable()  # those of _lanes the perception has stacked

    def obstacles(self, bg: Traffic, ego: np.ndarray, t: float) -> list[Obstacle]:
        """SUMO's vehicles ``bg`` within the perception radius of a controlled one at ``ego``."""
        return perceive(bg, ego, self.radius, self._lane_path, t, self.T_s, self.H, self._table)

    def _lane_path(self, lane_id: str) -> Path | None:
        """A lane's centreline (cached), or None off the road."""
        if not lane_id:
            return None
        path = self._lanes.get(lane_id)
        if path is None:
            path = self._lanes[lane_id] = lane_path(read_net(self.net_file).getLane(lane_id))
        return path
