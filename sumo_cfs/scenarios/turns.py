"""Movements a controlled car cannot steer: a turnaround narrower than its turning circle. Turning
by more than :data:`TURNAROUND` between two lanes ``d`` apart across the entry's direction needs a
radius of at most ``d / (1 - cos turn)`` (a straight piece before or after the arc adds little or
nothing across), about half a lane width for a turnaround at a junction; a car's smallest radius
is its wheelbase over the tangent of its largest steering angle. A taken-over car's controlled
route ends before the first such movement of its SUMO route; SUMO's driver, which has no steering
limit, drives it from there (the car is released as at its route's end)."""

from __future__ import annotations

import math

TURNAROUND = math.radians(135.0)


def movement_radius(conn) -> float:
    """The largest radius [m] that drives a connection from its lane's end into the next lane's
    start when it turns by more than :data:`TURNAROUND`; ``inf`` for a smaller turn."""
    src, dst = conn.getFromLane().getShape(), conn.getToLane().getShape()
    h_in = math.atan2(src[-1][1] - src[-2][1], src[-1][0] - src[-2][0])
    h_out = math.atan2(dst[1][1] - dst[0][1], dst[1][0] - dst[0][0])
    turn = abs(math.remainder(h_out - h_in, 2 * math.pi))
    if turn <= TURNAROUND:
        return math.inf
    dx, dy = dst[0][0] - src[-1][0], dst[0][1] - src[-1][1]
    across = abs(math.cos(h_in) * dy - math.sin(h_in) * dx)
    return across / (1.0 - math.cos(turn))


def steerable(chain: list, min_radius: float) -> list:
    """The edges of ``chain`` up to the first movement between two of them that every connection
    turns round tighter than ``min_radius`` [m]."""
    for k, (a, b) in enumerate(zip(chain[:-1], chain[1:], strict=True)):
        conns = a.getOutgoing().get(b, [])
        if conns and max(movement_radius(c) for c in conns) < min_radius:
            return chain[:k + 1]
    return chain
