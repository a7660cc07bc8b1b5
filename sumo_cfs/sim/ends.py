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

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..planning.reference import Path

EPS = 1e-6  # [m] kept from h: far above the rounding of the distances (~1e-11 m at 1e5 m)


def _distance(points: NDArray[np.float64], xy: NDArray[np.float64], ray: bool) -> float:
    """Distance from ``xy`` to the polyline ``points``, its last segment a ray if ``ray``."""
    d = np.diff(points, axis=0)
    rel = xy - points[:-1]
    seg2 = np.einsum("ij,ij->i", d, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(seg2 > 0.0, np.einsum("ij,ij->i", rel, d) / seg2, 0.0)
    hi = np.ones(len(d))
    if ray:
        hi[-1] = np.inf
    u = np.clip(u, 0.0, hi)
    return float(np.min(np.hypot(*(rel - u[:, None] * d).T)))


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
        self._clear: dict[str, tuple[Path, float, float, float]] = {}  # path, x, y, h/2 - EPS

    def done(self, ids: Sequence[str], x: NDArray[np.float64], y: NDArray[np.float64],
             paths: Sequence[Path], margins: Sequence[float]) -> list[str]:
        """Of the vehicles ``ids`` at ``(x, y)`` on ``paths``, those within their ``margins`` of
        the end (as ``length - s < margin`` of the projection says)."""
        none = (None, 0.0, 0.0, -np.inf)
        known = [self._clear.get(vid, none) for vid in ids]
        room = np.array([k[3] if k[0] is p else -np.inf for k, p in zip(known, paths, strict=True)])
        moved = np.hypot(x - np.array([k[1] for k in known]), y - np.array([k[2] for k in known]))
        keep = dict(zip(ids, known, strict=True))
        out = []
        for i in np.flatnonzero(~(moved < room)).tolist():
            vid, path, margin = ids[i], paths[i], margins[i]
            xy = np.array([x[i], y[i]])
            s = float(path.project(xy[None])[0][0])
            if path.length - s < margin:
                out.append(vid)
                del keep[vid]
            else:
                keep[vid] = (path, x[i], y[i], clearance(path, margin, xy, s) / 2 - EPS)
        self._clear = keep
        return out
