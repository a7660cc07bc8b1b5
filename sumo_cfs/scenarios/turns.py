"""Movements a controlled car cannot steer: a turnaround narrower than its turning circle. Turning
by more than :data:`TURNAROUND` between two lanes ``d`` apart across the entry's direction needs a
radius of at most ``d / (1 - cos turn)`` (a straight piece before or after the arc adds little or
nothing across), about half a lane width for a turnaround at a junction; a car's smallest radius
is its wheelbase over the tangent of its largest steering angle. The same holds for a turn by
more than :data:`TURNAROUND` anywhere along the movement's path (the incoming lane's last
segment, its internal lanes, the outgoing lane's first segment): a run of vertices turning one
way by that much over a length ``l`` is an arc of radius about ``l / turn``, one vertex a radius
of 0 (joined OpenStreetMap junctions give internal lanes that start 137 degrees off the lane
before them, then turn back: net, a 64 degree turn). A taken-over car's controlled
route ends before the first such movement of its SUMO route; SUMO's driver, which has no steering
limit, drives it from there (the car is released as at its route's end)."""

from __future__ import annotations

import math

TURNAROUND = math.radians(135.0)


def movement_radius(conn, via: list | None = None) -> float:
    """The largest radius [m] that drives a connection from its lane's end into the next lane's
    start where it turns by more than :data:`TURNAROUND` (between the lanes, or along its path
    through ``via``, the internal lanes' shapes); ``inf`` where it turns less."""
    src, dst = conn.getFromLane().getShape(), conn.getToLane().getShape()
    h_in = math.atan2(src[-1][1] - src[-2][1], src[-1][0] - src[-2][0])
    h_out = math.atan2(dst[1][1] - dst[0][1], dst[1][0] - dst[0][0])
    turn = abs(math.remainder(h_out - h_in, 2 * math.pi))
    along = _tightest_run([src[-2], src[-1], *(p for shape in via or [] for p in shape),
                           dst[0], dst[1]])
    if turn <= TURNAROUND:
        return along
    dx, dy = dst[0][0] - src[-1][0], dst[0][1] - src[-1][1]
    across = abs(math.cos(h_in) * dy - math.sin(h_in) * dx)
    return min(across / (1.0 - math.cos(turn)), along)


def _tightest_run(points: list) -> float:
    """The smallest radius [m] of a run of consecutive vertices of the polyline turning one way by
    more than :data:`TURNAROUND` in all (the length between its first and last vertex over its
    turn; 0 for one vertex), ``inf`` if none turns that far."""
    pts = [p for k, p in enumerate(points) if k == 0 or math.dist(p, points[k - 1]) > 1e-6]
    heads = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    lengths = [math.dist(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    turns = [math.remainder(b - a, 2 * math.pi) for a, b in zip(heads[:-1], heads[1:], strict=True)]
    best = math.inf
    for k in range(len(turns)):
        total, inner = 0.0, 0.0
        for j in range(k, len(turns)):
            if turns[j] * turns[k] < 0:
                break
            total += turns[j]
            inner += lengths[j] if j > k else 0.0
            if abs(total) > TURNAROUND:
                best = min(best, inner / abs(total))
                break
    return best


def steerable(chain: list, min_radius: float, net=None) -> list:
    """The edges of ``chain`` up to the first movement between two of them that every connection
    turns round tighter than ``min_radius`` [m] (along its internal lanes too, given ``net``, the
    sumolib network they are in)."""
    for k, (a, b) in enumerate(zip(chain[:-1], chain[1:], strict=True)):
        conns = a.getOutgoing().get(b, [])
        if conns and max(movement_radius(c, _via_shapes(net, c)) for c in conns) < min_radius:
            return chain[:k + 1]
    return chain


def _via_shapes(net, conn) -> list:
    """The shapes of the internal lanes a connection drives through, in order (none without
    ``net``)."""
    shapes, lane = [], conn.getViaLaneID() if net is not None else ""
    while lane:
        internal = net.getLane(lane)
        shapes.append(internal.getShape())
        nxt = [c for c in internal.getOutgoing() if c.getToLane() is conn.getToLane()]
        lane = nxt[0].getViaLaneID() if nxt else ""
    return shapes
