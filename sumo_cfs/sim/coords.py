"""Pose conversion between the planners' convention and SUMO's (pure: math and numpy only).

The planners describe a vehicle by its **centre** ``(x, y)`` and its heading ``theta`` in radians,
counter-clockwise from the +x axis (east = 0, north = pi/2). SUMO describes it by the centre of
its **front bumper** and a **navigational angle** in degrees, clockwise from north (north = 0,
east = 90, south = 180, west = 270); see TraCI "Change Vehicle State", *move to XY*: "The vehicle
(the center of it's front bumper) is moved ...", "The angle value is assumed to be in navigational
degrees (between 0 and 360 with 0 at the top, going clockwise)".

The front bumper is ``length / 2`` ahead of the centre along the heading. Every function accepts
Python / numpy scalars (and returns floats) or array-likes (and returns numpy arrays, broadcast
together). This module must not import libsumo or traci: it is a plain conversion helper, like
the ``sumo_integration`` bridge helpers of CARLA's Co-Simulation/Sumo.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "centre_to_front",
    "front_to_centre",
    "theta_to_sumo_angle",
    "sumo_angle_to_theta",
    "centre_to_sumo",
    "sumo_to_centre",
    "wrap_angle",
]

_TWO_PI = 2.0 * math.pi


def _scalars(*values: object) -> bool:
    # numpy floating scalars subclass float; numpy integer scalars do not subclass int
    return all(isinstance(v, (int, float, np.integer, np.floating)) for v in values)


def wrap_angle(theta: ArrayLike) -> Any:
    """Wrap an angle in radians into (-pi, pi]."""
    if _scalars(theta):
        t = math.pi - (math.pi - float(theta)) % _TWO_PI  # % of a float may round up to 2 pi
        return t + _TWO_PI if t <= -math.pi else t
    t = math.pi - np.mod(math.pi - np.asarray(theta, dtype=np.float64), _TWO_PI)
    return np.where(t <= -math.pi, t + _TWO_PI, t)


def theta_to_sumo_angle(theta: ArrayLike) -> Any:
    """Heading [rad, CCW from +x] -> SUMO navigational angle [deg, CW from north] in [0, 360)."""
    if _scalars(theta):
        a = (90.0 - math.degrees(float(theta))) % 360.0
        return 0.0 if a >= 360.0 else a  # -1e-15 % 360 rounds to 360.0
    a = np.mod(90.0 - np.degrees(np.asarray(theta, dtype=np.float64)), 360.0)
    return np.where(a >= 360.0, 0.0, a)


def sumo_angle_to_theta(angle: ArrayLike) -> Any:
    """SUMO navigational angle [deg, CW from north] -> heading [rad, CCW from +x] in (-pi, pi]."""
    if _scalars(angle):
        return wrap_angle(math.radians(90.0 - float(angle)))
    return wrap_angle(np.radians(90.0 - np.asarray(angle, dtype=np.float64)))


def _offset(x: Any, y: Any, theta: Any, length: Any, sign: float) -> Any:
    if _scalars(x, y, theta, length):
        h = sign * 0.5 * float(length)
        return float(x) + h * math.cos(theta), float(y) + h * math.sin(theta)
    theta = np.asarray(theta, dtype=np.float64)
    h = sign * 0.5 * np.asarray(length, dtype=np.float64)
    x_out = np.asarray(x, dtype=np.float64) + h * np.cos(theta)
    y_out = np.asarray(y, dtype=np.float64) + h * np.sin(theta)
    x_out, y_out = np.broadcast_arrays(x_out, y_out)
    return x_out.copy(), y_out.copy()  # broadcast_arrays returns read-only views


def centre_to_front(x: ArrayLike, y: ArrayLike, theta: ArrayLike, length: ArrayLike) -> Any:
    """Vehicle centre -> front-bumper centre: ``(x, y) + length/2 * (cos theta, sin theta)``.

    ``theta`` is the planner heading in radians (CCW from +x). Returns ``(x_front, y_front)``.
    """
    return _offset(x, y, theta, length, 1.0)


def front_to_centre(x: ArrayLike, y: ArrayLike, theta: ArrayLike, length: ArrayLike) -> Any:
    """Front-bumper centre -> vehicle centre: ``(x, y) - length/2 * (cos theta, sin theta)``.

    ``theta`` is the planner heading in radians (convert SUMO's angle first with
    :func:`sumo_angle_to_theta`, or use :func:`sumo_to_centre`). Returns ``(x_centre, y_centre)``.
    """
    return _offset(x, y, theta, length, -1.0)


def centre_to_sumo(x: ArrayLike, y: ArrayLike, theta: ArrayLike, length: ArrayLike) -> Any:
    """Planner pose (centre, theta [rad]) -> SUMO pose ``(x_front, y_front, angle [deg])``."""
    xf, yf = centre_to_front(x, y, theta, length)
    return xf, yf, theta_to_sumo_angle(theta)


def sumo_to_centre(x: ArrayLike, y: ArrayLike, angle: ArrayLike, length: ArrayLike) -> Any:
    """SUMO pose (front bumper, angle [deg]) -> planner pose ``(x_centre, y_centre, theta [rad])``."""
    theta = sumo_angle_to_theta(angle)
    xc, yc = front_to_centre(x, y, theta, length)
    return xc, yc, theta
