"""How the controlled vehicles see SUMO's own: the vehicles within the perception radius of any
of them, each predicted over the horizon as an obstacle that does not communicate."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np
from scipy.spatial import cKDTree

from ..planning.cfs_dmpc import Obstacle
from ..planning.plans import Plan
from ..planning.reference import Path
from .sumo_api import Traffic


def perceive(bg: Traffic, ego: np.ndarray, radius: float, lane_path: Callable[[str], Path | None],
             t: float, T_s: float, H: int) -> list[Obstacle]:
    """SUMO's vehicles ``bg`` within ``radius`` of any of the controlled vehicles at ``ego``
    (N, 2), in ``bg``'s order, each predicted at its current speed along its lane's centreline
    (``lane_path``; from its own position, keeping its lateral offset; straight on past the
    lane's end or off the road, where ``lane_path`` gives None).

    One KD-tree query finds them for all controlled vehicles (not a loop over pairs); the
    predictions are made per lane, all of its obstacles at once, with the same arithmetic as one
    by one (so the same values)."""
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
    by_lane: dict[str, list[int]] = {}
    for k in near:
        by_lane.setdefault(bg.lanes[k], []).append(k)
    pts: dict[int, np.ndarray] = {}
    for lane, ks in by_lane.items():
        path = lane_path(lane)
        if path is None:
            for k in ks:
                th = float(bg.theta[k])
                pts[k] = pos[k] + np.outer(float(bg.speed[k]) * tau, (math.cos(th), math.sin(th)))
            continue
        s0 = path.project(pos[ks])[0]
        ahead = path.at(s0[:, None] + bg.speed[ks][:, None] * tau[None, :])[0]
        pts.update(zip(ks, ahead - ahead[:, :1] + pos[ks][:, None], strict=True))
    return [Obstacle(bg.ids[k], Plan(pts[k], t, T_s), pos[k], float(bg.theta[k]),
                     float(bg.length[k]) / 2, float(bg.width[k]) / 2) for k in near]
