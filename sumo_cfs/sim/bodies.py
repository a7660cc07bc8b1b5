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
lanes within its edge (SUMO moves it sideways in one step) or its front moves farther or
backwards than it can drive in a step (a teleport, or a user's ``moveTo``).
"""

from __future__ import annotations

import math

import numpy as np

from .sumo.sumo_api import Traffic

SLACK = 2.0  # [m] a front's step may exceed 1.5 times the speed's reach by this much


class Bodies:
    """The trails of SUMO's vehicles' fronts, newest point last (module doc); ``T`` [s] is the
    step length."""

    def __init__(self, T: float) -> None:
        self.T = T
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
        lengths, speeds = bg.length.tolist(), bg.speed.tolist()
        trails: dict[str, list[tuple[float, float]]] = {}
        for k, (vid, lane) in enumerate(zip(bg.ids, bg.lanes, strict=True)):
            f = (fx[k], fy[k])
            if not math.isfinite(f[0]):
                continue
            trail, was = self._trails.get(vid), self._lanes.get(vid, lane)
            if trail is None or (was != lane and was.rsplit("_", 1)[0] == lane.rsplit("_", 1)[0]) \
                    or self._moved(trail[-1], f, float(bg.theta[k]), speeds[k]):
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

    def _moved(self, last: tuple[float, float], front: tuple[float, float], theta: float,
               speed: float) -> bool:
        """Whether the front went from ``last`` to ``front`` other than by driving one step: farther
        than 1.5 times its speed's reach (at least 1 m/s) plus :data:`SLACK`, or backwards."""
        dx, dy = front[0] - last[0], front[1] - last[1]
        backwards = dx * math.cos(theta) + dy * math.sin(theta) < -SLACK
        return backwards or math.hypot(dx, dy) > 1.5 * self.T * max(speed, 1.0) + SLACK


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
