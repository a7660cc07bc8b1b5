"""Lane shapes as usable polylines, and SUMO's lane positions against their geometry.

Every place that turns a SUMO lane's shape into a path goes through :func:`lane_points`: netconvert
writes internal lanes of about 0.1 m whose shape is one point twice (common in OSM imports), and a
path needs two distinct points. Such a degenerate shape is extended from its point along the
lane's direction of travel (the lane that leads into it, else the one it leads to) by the lane's
length, at least SUMO's minimum of :data:`MIN_LENGTH`.

SUMO measures lane positions along a lane's ``length`` attribute, which may differ from its
shape's length (an explicit ``length`` in plain XML, curved edges whose lanes share one length):
a position ``p`` lies at arc length ``p x factor`` of the shape, with ``factor = max(MIN_LENGTH,
shape length) / length`` (SUMO's length-geometry factor, :func:`geometry_factor`; a mismatch
within netconvert's rounding of lengths to 0.01 m counts as none). SUMO's own vehicles are read
with that length in arc length, and a taken-over vehicle plans with its route's largest factor
(:func:`route_factor`).
"""

from __future__ import annotations

import math

import numpy as np

from ..planning.reference import Path as RefPath
from ..vehicle.model import VehicleState

MIN_LENGTH = 0.1  # SUMO's minimum lane length (POSITION_EPS) [m]
ROUNDING = 0.01  # netconvert writes lengths to 2 decimals: a smaller mismatch is none [m]
_DISTINCT = 1e-9  # points closer than this are one point (as in RefPath) [m]


def _distinct(shape) -> np.ndarray:
    pts = np.asarray(shape, dtype=float)
    if pts.ndim != 2 or len(pts) == 0:
        return np.empty((0, 2))
    pts = pts[:, :2]
    keep = np.concatenate([[True], np.hypot(*np.diff(pts, axis=0).T) > _DISTINCT])
    return pts[keep]


def _tangent(shape, at_end: bool) -> np.ndarray | None:
    """The unit tangent at the end (or start) of a lane ``shape``, None if it is degenerate."""
    pts = _distinct(shape)
    if len(pts) < 2:
        return None
    d = pts[-1] - pts[-2] if at_end else pts[1] - pts[0]
    return d / np.hypot(*d)


def end_direction(shape, onward=()) -> tuple[np.ndarray, np.ndarray]:
    """A lane ``shape``'s end point and unit direction of travel there; where the shape is
    degenerate, the direction at the start of the first of the ``onward`` shapes (the lanes it
    leads into) that is not, else +x."""
    pts = _distinct(shape)
    for t in (_tangent(shape, True), *(_tangent(s, False) for s in onward)):
        if t is not None:
            return pts[-1], t
    return pts[-1], np.array([1.0, 0.0])


def direction(lane) -> np.ndarray:
    """A degenerate lane's direction of travel: the tangent at the end of a lane leading into it,
    else at the start of one it leads to, else along its edge's end nodes, else +x."""
    for inc in lane.getIncoming():
        t = _tangent(inc.getShape(), True)
        if t is not None:
            return t
    for c in lane.getOutgoing():
        t = _tangent(c.getToLane().getShape(), False)
        if t is not None:
            return t
    edge = lane.getEdge()
    try:
        a = np.asarray(edge.getFromNode().getCoord(), dtype=float)[:2]
        b = np.asarray(edge.getToNode().getCoord(), dtype=float)[:2]
        if np.hypot(*(b - a)) > _DISTINCT:
            return (b - a) / np.hypot(*(b - a))
    except (AttributeError, TypeError):  # internal edges have no such nodes in sumolib
        pass
    return np.array([1.0, 0.0])


def lane_points(lane) -> np.ndarray:
    """``lane``'s centreline (a sumolib lane) as (K >= 2, 2) distinct points."""
    pts = _distinct(lane.getShape())
    if len(pts) >= 2:
        return pts
    p = pts[0] if len(pts) else np.zeros(2)
    length = max(float(lane.getLength()), MIN_LENGTH)
    return np.vstack([p, p + length * direction(lane)])


def lane_path(lane, extend: bool = True) -> RefPath:
    """``lane``'s centreline as a reference path."""
    return RefPath(lane_points(lane), extend=extend)


def shape_length(shape) -> float:
    """The length of a lane shape's polyline [m] (0 for a degenerate one)."""
    pts = _distinct(shape)
    return float(np.sum(np.hypot(*np.diff(pts, axis=0).T))) if len(pts) > 1 else 0.0


def factor(length: float, shape) -> float:
    """SUMO's length-geometry factor of a lane of ``length`` with ``shape``: arc length of the
    shape per metre of lane position."""
    geometric = shape_length(shape)
    if not length > 0 or not math.isfinite(length) or abs(geometric - length) <= ROUNDING:
        return 1.0
    return max(MIN_LENGTH, geometric) / length


def geometry_factor(lane) -> float:
    """:func:`factor` of a sumolib lane."""
    return factor(float(lane.getLength()), lane.getShape())


def route_factor(net, edges) -> float:
    """The largest length-geometry factor of the lanes of ``edges`` (ids on the sumolib ``net``),
    at least 1: a vehicle of length ``L`` covers ``L x factor`` of arc length there in SUMO, so a
    controlled one plans with that length (its gaps in SUMO's lane positions stay positive)."""
    return max([1.0, *(geometry_factor(ln) for e in edges for ln in net.getEdge(e).getLanes())])


def along_path(state: VehicleState, path: RefPath) -> VehicleState:
    """``state`` heading along ``path`` where it is. SUMO drives a vehicle along its lane; the angle
    it reports for one whose rear is still behind the lane's start (just inserted there, or leaving
    a junction) mixes in the direction before it, some 20 degrees off the lane, and a car taken
    over with it steers into the next lane."""
    (s,), _ = path.project(np.array([[state.x, state.y]]))
    t = path.at(np.array([s]))[1][0]
    return VehicleState(state.x, state.y, math.atan2(float(t[1]), float(t[0])), state.v)
