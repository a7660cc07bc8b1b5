"""Where the bodies of SUMO's vehicles are on a curve, for the own footprint check
(``sim.sumo_bodies``).

SUMO reports a vehicle's front bumper and an angle from its back to its front; the bridge places
the vehicle as a rectangle of its full length behind its front along that angle. In a turn the
back is nearer than that: SUMO keeps it on the lanes the front came along, one length back along
them, so the chord is shorter than the vehicle. A 12 m truck turning right through a 9 m internal
lane had a chord of 8 m, and its rectangle reached 4 m past its back into the opposite lane, where
it overlapped a controlled car standing in the junction that SUMO's truck never touched: an own
collision that was none. The planner keeps the full-length rectangle (larger, so on the safe
side); the own check measures the body SUMO moves.

Each vehicle's front is followed from step to step (its trail); its back is the point of the trail
one vehicle length back along it, and its rectangle runs from there to the front (centre halfway,
heading and length along the chord). A vehicle whose trail is shorter than its length (just
inserted) keeps the full-length rectangle, and a trail is started anew where the vehicle changes
lanes within its edge (SUMO moves it sideways in one step) or its front moves too far for a step
(a teleport).
"""

from __future__ import annotations

import math

import numpy as np

from .sumo.sumo_api import Traffic

JUMP = 100.0  # [m] a front moving this far in one step was moved, not driven


class Bodies:
    """The trails of SUMO's vehicles' fronts, newest point last (module doc)."""

    def __init__(self) -> None:
        self._trails: dict[str, list[tuple[float, float]]] = {}
        self._lanes: dict[str, str] = {}

    def place(self, bg: Traffic) -> Traffic:
        """``bg`` with each vehicle's centre, heading and length from its trail; the trails moved
        on."""
        if not bg.ids:
            self._trails, self._lanes = {}, {}
            return bg
        x, y, theta, length = bg.x.copy(), bg.y.copy(), bg.theta.copy(), bg.length.copy()
        fx = (bg.x + 0.5 * bg.length * np.cos(bg.theta)).tolist()
        fy = (bg.y + 0.5 * bg.length * np.sin(bg.theta)).tolist()
        lengths = bg.length.tolist()
        trails: dict[str, list[tuple[float, float]]] = {}
        for k, (vid, lane) in enumerate(zip(bg.ids, bg.lanes, strict=True)):
            f = (fx[k], fy[k])
            if not math.isfinite(f[0]):
                continue
            trail, was = self._trails.get(vid), self._lanes.get(vid, lane)
            if trail is None or (was != lane and was.rsplit("_", 1)[0] == lane.rsplit("_", 1)[0]) \
                    or math.hypot(f[0] - trail[-1][0], f[1] - trail[-1][1]) > JUMP:
                trail = [f]
            elif math.hypot(f[0] - trail[-1][0], f[1] - trail[-1][1]) > 1e-3:
                trail.append(f)
            trails[vid] = trail
            back = _back(trail, lengths[k])
            if back is not None:
                x[k], y[k] = (f[0] + back[0]) / 2.0, (f[1] + back[1]) / 2.0
                theta[k] = math.atan2(f[1] - back[1], f[0] - back[0])
                length[k] = math.hypot(f[0] - back[0], f[1] - back[1])
        self._trails, self._lanes = trails, dict(zip(bg.ids, bg.lanes, strict=True))
        return Traffic(bg.ids, x, y, theta, bg.speed, bg.lanes, length, bg.width)


def _back(trail: list[tuple[float, float]], length: float) -> tuple[float, float] | None:
    """The point ``length`` [m] back along ``trail`` from its newest point, dropping the points
    behind it but one; None while the trail is shorter."""
    left = length
    for j in range(len(trail) - 1, 0, -1):
        (ax, ay), (bx, by) = trail[j], trail[j - 1]
        d = math.hypot(ax - bx, ay - by)
        if d >= left:
            del trail[: j - 1]
            u = left / d
            return ax + u * (bx - ax), ay + u * (by - ay)
        left -= d
    return None
