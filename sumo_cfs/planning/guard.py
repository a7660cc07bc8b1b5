"""The plausibility guard: a new plan is checked before a vehicle follows it.

OSQP can report ``solved`` for a plan no car can drive (a 113 m jump in one step after 6885
iterations was seen), and the QP itself bounds neither speed nor acceleration. A plan is rejected
(the bridge then uses the fallback plan, :func:`~sumo_cfs.planning.fallback.fallback_plan`) when
it holds a non-finite number, or its next step

* from the vehicle's position now to the plan's point ``T_s`` later needs a speed above
  ``max_speed``, or turns more than ``max_heading_change`` from the vehicle's heading now;
* accelerates by more than ``max_accel``: the plan's own change of speed from its first segment
  to its second. Not against the vehicle's speed now: the paper's QP has no velocity state (only
  ``x^1 = x^c + s``), so every plan starts at the speed it prefers and the tracking controller
  takes it up at its own 5 m/s^2;
* or (when the route has a corridor) one of the first ``road_points`` plan points, the part the
  vehicle drives before it replans, lies more than ``road_margin`` outside it. Not the whole
  horizon: the corridor rows are linearised at the previous plan's projection, so a vehicle
  standing before a tight turn plans its far points along the incoming lane's extension (1.6 m
  off a netgenerate grid's right turn), which the next replanning re-linearises once it moves;
  rejecting those plans held it there for good.

Braking is never a reason: a plan that brakes harder than a car can is still the plan that stops
where the vehicle must (the tracking controller brakes it at its own limit), while the fallback
would continue the previous plan and brake less. Rejecting such plans caused collisions (a
follower released into a junction queue; a car closing on a truck), which keeping them avoided.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .geometry import Array
from .reference import Route

MIN_STEP = 0.1  # [m] a shorter next step has no usable direction: its heading is not checked


@dataclass(frozen=True)
class GuardLimits:
    """What a plan's next step may ask of a vehicle."""

    max_speed: float  # [m/s]
    max_accel: float  # [m/s^2]
    max_heading_change: float  # [rad] per T_s
    road_margin: float  # [m] beyond the route's corridor
    road_points: int = 3  # the first plan points checked against the corridor
    # the next step measured from the plan's first point, not the vehicle's centre, when that
    # lies within this of the centre [m]: where the vehicle's executed steps are bounded they
    # bring it back to a plan that lane keeping anchors on the centreline (an offset after a
    # polyline's kink, which SUMO's cars take at once, is no fault; one beyond a lane is)
    plan_start_within: float = 0.0


def check_plan(points: Array, T_s: float, x_c: Array, theta: float,
               limits: GuardLimits, route: Route | None = None) -> str | None:
    """Why the plan ``points`` (H >= 2, 2), made at the vehicle's centre ``x_c`` (x, y) [m] and
    heading ``theta`` [rad], is implausible (e.g. ``"speed 560.0 m/s"``), or None. The next step's
    figures in Python floats (numpy's calls cost more than their arithmetic on three points)."""
    pts = np.asarray(points, dtype=float)
    # a finite sum has no NaN or infinity among its terms; an infinite one may be an overflow
    if not math.isfinite(pts.sum()) and not np.all(np.isfinite(pts)):
        return "non-finite plan"
    head = pts[:3].tolist()  # Python floats: the same arithmetic as numpy's on these few
    (x0, y0), (x1, y1) = head[0], head[1]
    cx, cy = x_c
    if limits.plan_start_within > 0 and math.hypot(x0 - cx, y0 - cy) <= limits.plan_start_within:
        cx, cy = x0, y0
    sx, sy = x1 - cx, y1 - cy
    dist = math.hypot(sx, sy)
    speed = dist / T_s
    if speed > limits.max_speed:
        return f"speed {speed:.1f} m/s"
    a = 0.0
    if len(head) == 3:
        x2, y2 = head[2]
        a = (math.hypot(x2 - x1, y2 - y1) - math.hypot(x1 - x0, y1 - y0)) / T_s**2
    if a > limits.max_accel:
        return f"acceleration {a:.1f} m/s^2"
    if dist >= MIN_STEP:
        turn = abs(math.remainder(math.atan2(sy, sx) - theta, 2 * math.pi))
        if turn > limits.max_heading_change:
            return f"heading change {math.degrees(turn):.0f} deg"
    if route is not None and route.lateral_bounds is not None:
        along, offsets = route.path.project(pts[: limits.road_points])
        lo, hi = route.bounds_at(along)
        outside = float(np.max(np.maximum(lo - offsets, offsets - hi)))
        if outside > limits.road_margin:
            return f"off road {outside:.1f} m"
    return None
