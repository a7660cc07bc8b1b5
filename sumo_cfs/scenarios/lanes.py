"""The lanes a vehicle drives along its SUMO edge route, and the reference polyline through them.

SUMO's "best lanes" idea, read from the network's connections (sumolib only, nothing runs SUMO):
only lanes the vehicle's vClass may use count (:func:`usable`: not a sidewalk, a bike or bus lane
for a car), and a change never crosses a lane it may not use nor goes where the network's
``changeLeft``/``changeRight`` forbid it (:func:`reachable`); on every edge the vehicle keeps its
lane while a connection leads from it to a lane of the route's next edge from which the route goes
on, else it changes, one lane at a time, to the nearest lane that has one; a preferred lane (a
``target_lane``) is taken wherever it connects. Of a lane's connections to the next edge the one
landing on a lane that itself connects onward is taken, else one from which such a lane is
reachable. Between edges the path follows the connection's internal (via)
lanes. A lane change is a cosine blend of the lateral offset between the two lanes' centrelines
(zero slope at both ends), sampled every metre; it starts where the vehicle enters the edge and is
``max(L_min, v t_lc)`` long, compressed to fit before the lane's end (keeping a margin of up to 5
m), down to ``L_min``, and on an edge too short for that into what is left of it: never a step.
With ``defer`` a change the vehicle must make because its lane has no connection onward (an
acceleration lane) is put at the lane's end instead (its nominal length, so the speed profile does
not slow down for it): the merge's gap acceptance (``sim/merge_reader.py``) holds the vehicle before it
and rebuilds the reference from where the vehicle is once it accepts a gap.

With ``avoid_drops`` a lane that ends in a lane drop (its only connections onward lead into a lane
that another lane of the edge continues into more directly: a zipper) does not count as leading
onward where another lane does, so the vehicle changes off it as it enters the edge instead of
merging inside the zipper junction (measured on the motorway of ``scenarios/foreign.py``: the
controlled vehicles that kept the dropping lane slowed and stopped inside the junction, and the
main line's vehicles, at 33 m/s, ran into them).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .changes import may_change
from .shapes import lane_path, lane_points

END_MARGIN = 5.0  # a lane change completes this far before its lane ends, where there is room [m]
SAMPLE = 1.0  # spacing of the points of a lane change [m]


class NotConnectedError(Exception):
    """Two consecutive edges of a route with no connection between them."""


@dataclass
class LaneGeometry:
    """The reference polyline along a lane sequence, with per-point data.

    ``speed`` is the speed limit of the segment ending at each point. ``lo``/``hi`` are the road's
    right and left edges as offsets from the path (left positive) at arc lengths ``bound_s``: per
    piece, so where pieces meet an arc length appears twice (the corridor changes there, not
    across the next segment). ``exits``: the first point of every edge after the first.
    ``pieces`` (kind, lane id, start, end) in arc length: ``lane`` on a lane's centreline,
    ``change`` a lane change from that lane, ``internal`` a junction's internal lane.
    """

    points: list[tuple[float, float]] = field(default_factory=list)
    lo: list[float] = field(default_factory=list)
    hi: list[float] = field(default_factory=list)
    speed: list[float] = field(default_factory=list)
    bound_s: list[float] = field(default_factory=list)
    exits: list[tuple[float, float]] = field(default_factory=list)
    pieces: list[tuple[str, str, float, float]] = field(default_factory=list)
    _s: list[float] = field(default_factory=lambda: [0.0])

    def add(self, pts, lo, hi, speed) -> None:
        """Append points (each a new vertex unless it repeats the last one) with their data."""
        for k, p in enumerate(pts):
            p = (float(p[0]), float(p[1]))
            new = True
            if self.points:
                d = math.hypot(p[0] - self.points[-1][0], p[1] - self.points[-1][1])
                new = d > 1e-9
                if new:
                    self._s.append(self._s[-1] + d)
            if new:
                self.points.append(p)
                self.speed.append(speed)
            self.bound_s.append(self._s[-1])
            self.lo.append(lo[k] if isinstance(lo, list) else lo)
            self.hi.append(hi[k] if isinstance(hi, list) else hi)

    @property
    def s(self) -> float:
        return self._s[-1]

    def piece(self, kind: str, lane: str, start: float) -> None:
        self.pieces.append((kind, lane, start, self.s))


def _allowed(lane, vclass: str) -> bool:
    return lane.allows(vclass)


def usable(edge, vclass: str) -> set[int]:
    """Indices of ``edge``'s lanes that ``vclass`` may use (all, if it may use none)."""
    return {ln.getIndex() for ln in edge.getLanes() if _allowed(ln, vclass)} \
        or set(range(edge.getLaneNumber()))


def reachable(edge, index: int, vclass: str) -> set[int]:
    """The lanes of ``edge`` a ``vclass`` vehicle on lane ``index`` can change to without
    crossing a lane it may not use or a change the network forbids (``changeLeft`` and
    ``changeRight``): the unbroken run of such lanes around ``index``."""
    ok = usable(edge, vclass)
    if index not in ok:
        return {index}
    lo, hi = index, index
    while lo - 1 in ok and may_change(edge.getLane(lo), False, vclass):
        lo -= 1
    while hi + 1 in ok and may_change(edge.getLane(hi), True, vclass):
        hi += 1
    return set(range(lo, hi + 1))


def _onward(edge, nxt, vclass: str) -> set[int]:
    """Indices of ``edge``'s lanes from which a connection leads to ``nxt`` (all with no ``nxt``)."""
    ok = usable(edge, vclass)
    lanes = [ln for ln in edge.getLanes() if ln.getIndex() in ok]
    if nxt is None:
        return {ln.getIndex() for ln in lanes}
    return {ln.getIndex() for ln in lanes
            if any(c.getTo() == nxt and _allowed(c.getToLane(), vclass) for c in ln.getOutgoing())}


def _leads(conn, nxt, vclass: str, ahead: set[int]) -> bool:
    """Whether connection ``conn`` lands on a lane of ``nxt`` from which a lane of ``ahead`` is
    reachable."""
    to = conn.getToLane()
    return conn.getTo() == nxt and _allowed(to, vclass) and bool(
        reachable(nxt, to.getIndex(), vclass) & ahead)


def drops(edge, nxt, vclass: str = "passenger") -> set[int]:
    """Indices of ``edge``'s lanes whose every connection to ``nxt`` is a lane drop: into a lane
    that another of ``edge``'s lanes also connects to, from an end nearer that lane's start."""
    into: dict[str, list] = {}
    for ln in edge.getLanes():
        for c in ln.getOutgoing():
            if c.getTo() == nxt and _allowed(c.getToLane(), vclass):
                into.setdefault(c.getToLane().getID(), []).append(c)

    def gap(c) -> float:
        (x0, y0), (x1, y1) = c.getFromLane().getShape()[-1], c.getToLane().getShape()[0]
        return math.hypot(x1 - x0, y1 - y0)

    def drop(c) -> bool:
        rivals = [o for o in into[c.getToLane().getID()] if o.getFromLane() != c.getFromLane()]
        return bool(rivals) and gap(c) > min(gap(o) for o in rivals) + 0.1

    out = set()
    for ln in edge.getLanes():
        conns = [c for c in ln.getOutgoing() if c.getTo() == nxt and _allowed(c.getToLane(), vclass)]
        if conns and all(drop(c) for c in conns):
            out.add(ln.getIndex())
    return out


def lane_sequence(edges: list, start: int, preferred: int | None, vclass: str = "passenger",
                  avoid_drops: bool = False,
                  drops_first_only: bool = False) -> list[tuple[list[int], object | None]]:
    """Per edge: the lane indices driven on it in order, and the connection taken to the next;
    with ``avoid_drops`` a lane ending in a lane drop counts as onward only if no other lane is
    (with ``drops_first_only`` on the first edge only: the vehicle leaves a dropping lane it is on
    now, and keeps the ones ahead, to merge in the zipper or to accept a gap before it)."""
    onward = [_onward(e, edges[k + 1] if k + 1 < len(edges) else None, vclass)
              for k, e in enumerate(edges)]
    if avoid_drops:
        for k in range(min(1, len(edges) - 1) if drops_first_only else len(edges) - 1):
            onward[k] = (onward[k] - drops(edges[k], edges[k + 1], vclass)) or onward[k]
    for k in range(len(edges) - 2, -1, -1):  # lanes landing where the route's next lanes are reachable
        fine = {i for i in onward[k] if any(_leads(c, edges[k + 1], vclass, onward[k + 1])
                                            for c in edges[k].getLane(i).getOutgoing())}
        onward[k] = fine or onward[k]
    out = []
    cur = min(max(start, 0), edges[0].getLaneNumber() - 1)
    if cur not in (ok := usable(edges[0], vclass)):  # e.g. placed on a sidewalk: the nearest lane
        cur = min(ok, key=lambda i: (abs(i - cur), i))
    for k, e in enumerate(edges):
        if not onward[k]:
            raise NotConnectedError(f"edges {e.getID()} and {edges[k + 1].getID()} are not connected")
        good = onward[k] & reachable(e, cur, vclass)  # never across a lane it may not use
        if not good:
            raise NotConnectedError(f"edge {e.getID()}: from lane {cur} a {vclass} vehicle reaches "
                                    f"no lane that continues to {edges[k + 1].getID()} without "
                                    "crossing a lane it may not use or changing lanes where "
                                    "the network forbids it")
        if preferred is not None and preferred in good:
            want = preferred
        elif cur in good:
            want = cur
        else:
            want = min(good, key=lambda i: (abs(i - cur), abs(i - preferred) if preferred is not None
                                            else 0, i))
        step = 1 if want > cur else -1
        seq = list(range(cur, want, step)) + [want]
        conn = None
        if k + 1 < len(edges):
            nxt, ahead = edges[k + 1], onward[k + 1]
            cands = [c for c in e.getLane(want).getOutgoing()
                     if c.getTo() == nxt and _allowed(c.getToLane(), vclass)]
            conn = min(enumerate(cands), key=lambda jc: (
                not _leads(jc[1], nxt, vclass, ahead),
                jc[1].getToLane().getIndex() not in ahead,
                abs(jc[1].getToLane().getIndex() - preferred) if preferred is not None else 0,
                jc[0]))[1]
            cur = conn.getToLane().getIndex()
        out.append((seq, conn))
    return out


def _bounds(edge, index: int, w: float, vclass: str | None = None) -> tuple[float, float]:
    """The outer edges of the unbroken run of lanes around ``index`` that ``vclass`` may use and
    change between both ways (the whole road without a vClass), as offsets from lane ``index``'s
    centre, less the half-width ``w``: a corridor never reaches over a sidewalk, a bike lane or
    another lane it may not use, nor over a line it could not cross back."""
    lo, hi = 0, edge.getLaneNumber() - 1
    if vclass is not None:
        ok = usable(edge, vclass)

        def free(a: int) -> bool:  # lanes a and a + 1: both usable, changes allowed both ways
            return {a, a + 1} <= ok and may_change(edge.getLane(a), True, vclass) \
                and may_change(edge.getLane(a + 1), False, vclass)

        lo = hi = index
        while lo > 0 and free(lo - 1):
            lo -= 1
        while hi + 1 < edge.getLaneNumber() and free(hi):
            hi += 1
    right = sum(edge.getLane(k).getWidth() for k in range(lo, index))
    left = sum(edge.getLane(k).getWidth() for k in range(index + 1, hi + 1))
    half = edge.getLane(index).getWidth() / 2
    return -(right + half) + w, left + half - w


def _lengths(nominal: list[float], room: float, minimum: float) -> list[float]:
    """Lane-change lengths fitted into ``room`` [m]: scaled down together, none below ``minimum``,
    and below it (sharing the whole room) only where the room is shorter than all at ``minimum``."""
    if sum(nominal) <= room:
        return nominal
    if minimum * len(nominal) >= room:
        return [max(room, 1e-3) / len(nominal)] * len(nominal)
    lo, hi = 0.0, 1.0  # the common scale, by bisection: sum(max(minimum, n c)) = room
    for _ in range(60):
        c = (lo + hi) / 2
        lo, hi = (c, hi) if sum(max(minimum, n * c) for n in nominal) <= room else (lo, c)
    return [max(minimum, n * lo) for n in nominal]


def forced(lane, nxt) -> bool:
    """Whether ``lane`` has no connection to the edge ``nxt`` (its vehicles must change off it)."""
    return nxt is not None and not any(c.getTo() == nxt for c in lane.getOutgoing())


def _zipper_rival(edge, conn):
    """The connection of the lane next to ``conn``'s that leads into the same lane (a zipper lane
    drop's through movement), or None."""
    i, to = conn.getFromLane().getIndex(), conn.getToLane()
    near = [c for ln in edge.getLanes() if abs(ln.getIndex() - i) == 1
            for c in ln.getOutgoing() if c.getToLane() == to]
    return near[0] if near else None


def build(net, edges: list, plan: list[tuple[list[int], object | None]], w: float,
          change_length: Callable[[object], float], minimum: float,
          s_start: float = 0.0, defer: bool = False, defer_first: bool = True,
          zipper_change: bool = False, vclass: str | None = None) -> LaneGeometry:
    """The reference along ``plan`` (from :func:`lane_sequence`) with its per-point data.

    ``change_length(lane)`` is the nominal length of a lane change starting on ``lane`` [m];
    ``s_start`` is the vehicle's arc length on the first edge (changes there start from it);
    ``defer``: forced changes (:func:`forced`) as late as they fit before the lane's end (module doc),
    on the first edge too unless ``defer_first`` is false (the vehicle changes there now);
    ``zipper_change``: an edge driven on one lane that ends in a zipper lane drop (:func:`drops`)
    ends with a change into the neighbour that the zipper feeds, as late as it fits, and its
    straight connection (instead of the drop's internal lane, a 3.2 m sideways S within the
    junction that the speed profile's curvature cap slowed to about 7 m/s); ``vclass``: the
    corridor spans only lanes it may use (:func:`_bounds`).
    """
    g = LaneGeometry()
    for k, (edge, (seq, conn)) in enumerate(zip(edges, plan, strict=True)):
        lanes = [edge.getLane(i) for i in seq]
        bounds = [_bounds(edge, i, w, vclass) for i in seq]
        zipped = False
        if zipper_change and conn is not None and len(seq) == 1 \
                and seq[0] in drops(edge, edges[k + 1]) \
                and (rival := _zipper_rival(edge, conn)) is not None:
            lanes.append(rival.getFromLane())
            bounds.append(_bounds(edge, rival.getFromLane().getIndex(), w, vclass))
            conn, zipped = rival, True
        if k:
            g.exits.append(lanes[0].getShape()[0])
        start = g.s
        if len(lanes) == 1:
            g.add(lane_points(lanes[0]), *bounds[0], lanes[0].getSpeed())
            g.piece("lane", lanes[0].getID(), start)
        else:
            late = zipped or (defer and (k > 0 or defer_first)
                              and forced(lanes[0], edges[k + 1] if k + 1 < len(edges) else None))
            _changes(g, lanes, bounds, change_length, minimum, s_start if k == 0 else 0.0, late)
        if conn is not None:
            _junction(g, net, conn, bounds[-1], _bounds(conn.getTo(), conn.getToLane().getIndex(),
                                                        w, vclass))
    return g


def _changes(g: LaneGeometry, lanes: list, bounds: list, change_length: Callable[[object], float],
             minimum: float, s_in: float, late: bool = False) -> None:
    """One edge's lanes with the changes between them, from arc length ``s_in`` on its first
    (``late``: as late as they fit before its end)."""
    shapes = [lane_path(ln, extend=False) for ln in lanes]
    f = min(max(s_in / shapes[0].length, 0.0), 1.0)  # position as a fraction of the edge
    room = (1.0 - f) * shapes[0].length
    room -= min(END_MARGIN, 0.2 * room)
    nominal = [change_length(ln) for ln in lanes[:-1]]
    lengths = _lengths(nominal, room, minimum)
    if late and sum(lengths) < room:
        f += (room - sum(lengths)) / shapes[0].length
    first = shapes[0]
    keep = first.s < f * first.length
    start = g.s
    g.add(first.points[keep], *bounds[0], lanes[0].getSpeed())
    g.add(first.at(np.array([f * first.length]))[0], *bounds[0], lanes[0].getSpeed())
    g.piece("lane", lanes[0].getID(), start)
    for j, length in enumerate(lengths):
        a, b = shapes[j], shapes[j + 1]
        df = length / a.length
        n = max(int(math.ceil(length / SAMPLE)), 2)
        fs = np.linspace(f, min(f + df, 1.0), n + 1)
        beta = 0.5 - 0.5 * np.cos(math.pi * (fs - fs[0]) / max(fs[-1] - fs[0], 1e-12))
        pa, pb = a.at(fs * a.length)[0], b.at(fs * b.length)[0]
        pts = pa + beta[:, None] * (pb - pa)
        lo = list((1 - beta) * bounds[j][0] + beta * bounds[j + 1][0])
        hi = list((1 - beta) * bounds[j][1] + beta * bounds[j + 1][1])
        start = g.s
        g.add(pts, lo, hi, min(lanes[j].getSpeed(), lanes[j + 1].getSpeed()))
        g.piece("change", lanes[j].getID(), start)
        f = fs[-1]
    last = shapes[-1]
    start = g.s
    g.add(last.points[last.s > f * last.length], *bounds[-1], lanes[-1].getSpeed())
    g.piece("lane", lanes[-1].getID(), start)


def _junction(g: LaneGeometry, net, conn, b_from: tuple[float, float],
              b_to: tuple[float, float]) -> None:
    """The connection's internal lanes; the corridor there spans both ends' corridors."""
    lo, hi = min(b_from[0], b_to[0]), max(b_from[1], b_to[1])
    via = conn.getViaLaneID()
    while via:
        vlane = net.getLane(via)
        start = g.s
        g.add(lane_points(vlane), lo, hi, vlane.getSpeed())
        g.piece("internal", via, start)
        nxt = vlane.getOutgoing()
        via = nxt[0].getViaLaneID() if nxt else ""
