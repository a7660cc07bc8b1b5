"""A route that starts where a vehicle is: for a vehicle beside its lane's centreline (past a kink
of the lane's polyline that a car with bounded lateral acceleration cannot take at once), a
straight line from its centre to the route's path ``length`` ahead of its projection, then the
route's path on. A lane-kept plan along it starts at the vehicle, and the vehicle drives back into
its lane over ``length``, as in a lane change, instead of being asked to jump there."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .geometry import Array
from .reference import Path, Route


def rejoin(route: Route, xy: Array, length: float, beside: float) -> Route:
    """``route`` from ``xy`` (x, y) [m], rejoining its path ``length`` [m] ahead of the
    projection of ``xy``; ``route`` itself when ``xy`` is within ``beside`` of its path or no
    vertex of the path lies past that point (the path's end is near)."""
    path = route.path
    (s0,), (off,) = path.project(np.asarray(xy, dtype=float).reshape(1, 2))
    k = int(np.searchsorted(path.s, s0 + length, side="left"))
    if abs(off) <= beside or k >= len(path.points) - 1:
        return route
    points = np.vstack([np.asarray(xy, dtype=float).reshape(1, 2), path.points[k:]])
    new = Path(points, extend=path.extend)
    if len(new.points) != len(points):  # the vehicle on a vertex: keep the route
        return route
    shift = float(path.s[k] - new.s[1])  # old arc length - new, from vertex k on
    if path.limits is not None:
        new.limits = np.concatenate([path.limits[k - 1:k], path.limits[k:]])
    if path.profile is not None:
        grid, v = path.profile
        keep = grid - shift > 0.0
        new.profile = (np.concatenate([[0.0], grid[keep] - shift]),
                       np.concatenate([[np.interp(shift, grid, v)], v[keep]]))
    bounds = route.bounds_profile
    if bounds is not None:
        grid, lo, hi = bounds
        keep = grid - shift > 0.0
        bounds = (np.concatenate([[0.0], grid[keep] - shift]),
                  np.concatenate([[np.interp(shift, grid, lo)], lo[keep]]),
                  np.concatenate([[np.interp(shift, grid, hi)], hi[keep]]))
    return replace(route, path=new, bounds_profile=bounds)
