"""Whether two paths through a junction run side by side: close enough to count as **near** in the
junction protocol (:data:`~.junction.NEAR_DISTANCE`), yet so nearly parallel and so far apart that
two cars on them pass each other (neighbouring lanes through a junction, 3.2 m apart: a ramp's
lane beside the main line's). Pure geometry, for ``scenarios/conflicts.py``."""

from __future__ import annotations

import numpy as np

from .geometry import Array
from .junction import NEAR_DISTANCE, _distance_to_polyline

CAR_WIDTH, CAR_LENGTH, CAR_CLEARANCE = 2.0, 5.0, 0.4  # the car of NEAR_DISTANCE [m]
CAR_WHEELBASE = 2.7  # [m] its heading on a path: the chord between its axles (see side_by_side)
PARALLEL = np.cos(np.radians(30.0))  # side by side: headings within 30 degrees (see side_by_side)


def _samples(a: Array, step: float) -> tuple[Array, Array]:
    """Points of the polyline ``a`` every ``step`` [m], and the heading there of a car whose axles
    lie on it :data:`CAR_WHEELBASE` apart (the chord between them; clipped at the ends) [rad]."""
    lengths = np.hypot(*np.diff(a, axis=0).T)
    s_pts = np.concatenate([[0.0], np.cumsum(lengths)])
    s = np.linspace(0.0, s_pts[-1], max(2, int(np.ceil(s_pts[-1] / step)) + 1))

    def at(q: Array) -> Array:
        return np.column_stack([np.interp(q, s_pts, a[:, 0]), np.interp(q, s_pts, a[:, 1])])

    half = CAR_WHEELBASE / 2
    chord = at(np.minimum(s + half, s_pts[-1])) - at(np.maximum(s - half, 0.0))
    return at(s), np.arctan2(chord[:, 1], chord[:, 0])


def _passes(a: Array, b: Array, step: float) -> bool:
    """Whether a car on ``a`` passes one on ``b`` wherever ``a`` comes within
    :data:`NEAR_DISTANCE` of ``b`` (see :func:`side_by_side`)."""
    if float(np.sum(np.hypot(*np.diff(a, axis=0).T))) <= 0.0:
        return False
    pts, heading = _samples(a, step)
    dist = _distance_to_polyline(pts, b)
    close = dist <= NEAR_DISTANCE
    if not close.any():
        return True
    other, other_heading = _samples(b, step)
    pts, heading, dist = pts[close], heading[close], dist[close]
    gaps = np.hypot(*(pts[:, None, :] - other[None]).transpose(2, 0, 1))
    nearest = np.argmin(gaps, axis=1)
    rel = heading - other_heading[nearest]
    c = np.cos(rel)
    need = CAR_WIDTH * (1.0 + c) / 2 + CAR_LENGTH / 2 * np.abs(np.sin(rel)) + CAR_CLEARANCE
    return bool(np.all((c >= PARALLEL) & (dist >= need)))


def side_by_side(a: Array, b: Array, step: float = 0.25) -> bool:
    """Whether cars on the polylines ``a`` and ``b`` (N, 2), each on its centreline, drive side
    by side: at every point where one comes within :data:`NEAR_DISTANCE` of the other, they head
    the same way (within ``acos PARALLEL``) and their distance is at least the extent of two
    such cars across it at their relative heading ``alpha``, ``W (1 + cos alpha) / 2 +
    L |sin alpha| / 2``, plus :data:`CAR_CLEARANCE` (``W``, ``L``: :data:`CAR_WIDTH`,
    :data:`CAR_LENGTH`). A car's heading is the chord between its axles on the path, not one
    polyline segment's (netconvert's internal lanes bend 25 degrees over a metre to join lanes
    4 m apart; a car spans the bend). Neighbouring lanes 3.2 m apart are (2.4 m needed); opposite left turns
    3.5 m apart are not (they head opposite ways: the planners' footprints on their curves
    locked there)."""
    return _passes(a, b, step) and _passes(b, a, step)
