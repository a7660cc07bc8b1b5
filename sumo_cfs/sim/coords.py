"""The one pose conversion between the planners' convention and SUMO's (pure: math and numpy).

The planners describe a vehicle by its **centre** ``(x, y)`` and its heading ``theta`` in radians,
counter-clockwise from the +x axis (east = 0, north = pi/2). SUMO describes it by the centre of
its **front bumper** and a **navigational angle** in degrees, clockwise from north (north = 0,
east = 90, south = 180, west = 270); see TraCI "Change Vehicle State", *move to XY*: "The vehicle
(the center of it's front bumper) is moved ...", "The angle value is assumed to be in navigational
degrees (between 0 and 360 with 0 at the top, going clockwise)". The front bumper is
``length / 2`` ahead of the centre along the heading.

The session converts every pose it writes or reads here; the compiled
:func:`~sumo_cfs.vehicle.compiled.sumo_poses` does the same operations as :func:`to_sumo` for many
vehicles at once (its test holds it to this module's arithmetic).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["sumo_angle", "heading", "front", "to_sumo", "from_sumo", "centre_columns"]

_TWO_PI = 2.0 * math.pi


def sumo_angle(theta: float) -> float:
    """Heading [rad, CCW from +x] -> SUMO's navigational angle [deg, CW from north] in [0, 360)."""
    a = (90.0 - math.degrees(theta)) % 360.0
    return 0.0 if a >= 360.0 else a  # -1e-15 % 360 rounds to 360.0


def heading(angle: float) -> float:
    """SUMO's navigational angle [deg] -> heading [rad, CCW from +x] in (-pi, pi]."""
    theta = math.pi - (math.pi - math.radians(90.0 - angle)) % _TWO_PI  # may round to -pi
    return theta + _TWO_PI if theta <= -math.pi else theta


def front(x: float, y: float, theta: float, length: float) -> tuple[float, float]:
    """The front bumper of a vehicle of ``length`` with its centre at (x, y), heading ``theta``."""
    h = 0.5 * length
    return x + h * math.cos(theta), y + h * math.sin(theta)


def to_sumo(x: float, y: float, theta: float, length: float) -> tuple[float, float, float]:
    """Planner pose (centre, heading) -> SUMO pose (front bumper, navigational angle)."""
    xf, yf = front(x, y, theta, length)
    return xf, yf, sumo_angle(theta)


def from_sumo(xf: float, yf: float, angle: float, length: float) -> tuple[float, float, float]:
    """SUMO pose (front bumper, navigational angle) -> planner pose (centre, heading)."""
    theta = heading(angle)
    h = 0.5 * length
    return xf - h * math.cos(theta), yf - h * math.sin(theta), theta


def centre_columns(front_xy: np.ndarray, angle: np.ndarray, length: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`from_sumo` on columns: front bumpers (N, 2), angles and lengths (N,) -> centre x, y
    and heading, by the same operations (so the same values)."""
    theta = np.pi - np.remainder(np.pi - np.radians(90.0 - angle), _TWO_PI)
    theta[theta <= -np.pi] += _TWO_PI
    h = 0.5 * length
    return front_xy[:, 0] - h * np.cos(theta), front_xy[:, 1] - h * np.sin(theta), theta
