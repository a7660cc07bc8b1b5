"""Which controlled vehicles have reached their route's end, without projecting every vehicle onto
its route in every step.

A vehicle is done when its projection onto its route's path (the nearest path point) lies within
``margin`` of the path's end: ``length - s < margin``. The nearest point can jump along a curved
path, so ``s`` bounds nothing between steps; a clearance does. With ``T`` the path's last ``margin``
metres (and the ray beyond them, on an extended path) and ``H`` the rest, the vehicle is not done
while ``h(x) = dist(x, T) - dist(x, H) > 0``. Both distances move by at most the distance the vehicle
moves, so ``h`` by at most twice that: after a projection that finds the vehicle not done, it is
projected again only once it has moved ``h / 2`` (less :data:`EPS`) from where it was. The decisions
are those of projecting every step, at a few projections per vehicle and route.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..planning.reference import Path

EPS = 1e-6  # [m] kept from h: far above the rounding of the distances (~1e-11 m at 1e5 m)


def _distance(points: NDArray[np.float64], xy: NDArray[np.float64], ray: bool) -> float:
    """Distance from ``xy`` to the polyline ``points``, its last segment a ray if ``ray`` (a few
    segments, the end of a route: in plain floats, cheaper than array calls)."""
    px, py = float(xy[0]), float(xy[1])
    if not (math.isfinite(px) and math.isfinite(py)):
        return math.nan
    pts = points.tolist()
    last, best = len(pts) - 2, math.inf
    for i, ((x0, y0), (x1, y1)) in enumerate(zip(pts[:-1], pts[1:], strict=True)):
        dx, dy, rx, ry = x1 - x0, y1 - y0, px - x0, py - y0
        seg2 = dx * dx + dy * dy
        u = max((rx * dx + ry * dy) / seg2 if seg2 > 0.0 else 0.0, 0.0)
        if not (ray and i == last):
            u = min(u, 1.0)
        best = min(best, math.hypot(rx - u * dx, ry - u * dy))
    return best


def clearance(path: Path, margin: float, xy: NDArray[np.float64], s: float) -> float:
    """``h`` at ``xy`` whose projection ``s`` is not within ``margin`` of the end (module doc)."""
    c = path.length - margin
    if c <= 0.0:
        return 0.0
    tail = np.concatenate([path.at(np.array([c]))[0], path.points[path.s > c]])
    if len(tail) < 2:  # the end itself, exactly at c
        tail = np.concatenate([tail, tail])
    foot = path.at(np.array([s]))[0][0]
    return _distance(tail, xy, path.extend) - float(np.hypot(*(xy - foot)))


class EndWatch:
    """The vehicles at their route's end, step by step (module doc)."""

    def __init__(self) -> None:
        # per vehicle of the last call, in its order: its path, where it was last projected and
        # how far it may move from there before it is projected again (h / 2 - EPS)
        self._ids: list[str] = []
        self._paths: list[Path] = []
        self._x = self._y = self._room = np.zeros(0)

    def _known(self, ids: Sequence[str], paths: Sequence[Path]
               ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Where each of ``ids`` was last projected on its path and its room (``-inf`` and the
        origin for a vehicle not seen on that path yet); the same vehicles and paths as the last
        call without a lookup (every step but those in which the fleet changed)."""
        if ids == self._ids and all(map(operator.is_, paths, self._paths)):
            return self._x.copy(), self._y.copy(), self._room.copy()
        at = {vid: i for i, vid in enumerate(self._ids)}
        k = [at.get(vid, -1) for vid in ids]
        seen = [i >= 0 and self._paths[i] is p for i, p in zip(k, paths, strict=True)]
        x0 = np.array([self._x[i] if s else 0.0 for i, s in zip(k, seen, strict=True)], dtype=float)
        y0 = np.array([self._y[i] if s else 0.0 for i, s in zip(k, seen, strict=True)], dtype=float)
        room = np.array([self._room[i] if s else -np.inf for i, s in zip(k, seen, strict=True)],
                        dtype=float)
        return x0, y0, room

    def done(self, ids: Sequence[str], x: NDArray[np.float64], y: NDArray[np.float64],
             paths: Sequence[Path], margins: Sequence[float]) -> list[str]:
        """Of the vehicles ``ids`` at ``(x, y)`` on ``paths``, those within their ``margins`` of
        the end (as ``length - s < margin`` of the projection says)."""
        ids, paths = list(ids), list(paths)
        x0, y0, room = self._known(ids, paths)
        moved = np.hypot(x - x0, y - y0)
        out, gone = [], []
        for i in np.flatnonzero(~(moved < room)).tolist():
            path, margin = paths[i], margins[i]
            xy = np.array([x[i], y[i]])
            s = float(path.project(xy[None])[0][0])
            if path.length - s < margin:
                out.append(ids[i])
                gone.append(i)
            else:
                x0[i], y0[i], room[i] = x[i], y[i], clearance(path, margin, xy, s) / 2 - EPS
        if gone:
            keep = np.ones(len(ids), dtype=bool)
            keep[gone] = False
            ids = [vid for vid, k in zip(ids, keep.tolist(), strict=True) if k]
            paths = [p for p, k in zip(paths, keep.tolist(), strict=True) if k]
            x0, y0, room = x0[keep], y0[keep], room[keep]
        self._ids, self._paths, self._x, self._y, self._room = ids, paths, x0, y0, room
        return out
