"""Pose conversion between the planners' convention (centre, theta CCW from +x) and SUMO's."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sumo_cfs.sim import coords
from sumo_cfs.sim.coords import (
    centre_to_front,
    centre_to_sumo,
    front_to_centre,
    sumo_angle_to_theta,
    sumo_to_centre,
    theta_to_sumo_angle,
    wrap_angle,
)

finite = st.floats(min_value=-1e4, max_value=1e4, allow_nan=False)
angles = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False)
lengths = st.floats(min_value=0.0, max_value=30.0, allow_nan=False)
sumo_angles = st.floats(min_value=0.0, max_value=360.0, allow_nan=False, exclude_max=True)


def _angle_diff_deg(a: float, b: float) -> float:
    d = (a - b) % 360.0
    return min(d, 360.0 - d)


def _angle_diff_rad(a: float, b: float) -> float:
    d = (a - b) % (2 * math.pi)
    return min(d, 2 * math.pi - d)


@pytest.mark.parametrize(
    ("theta", "angle"),
    [(0.0, 90.0), (math.pi / 2, 0.0), (math.pi, 270.0), (-math.pi / 2, 180.0), (math.pi / 4, 45.0),
     (-math.pi, 270.0), (3 * math.pi / 2, 180.0)],
)  # fmt: skip
def test_cardinal_directions(theta: float, angle: float) -> None:
    # east: theta 0 = SUMO 90; north: theta pi/2 = SUMO 0; west 270; south 180
    assert theta_to_sumo_angle(theta) == pytest.approx(angle, abs=1e-12)
    assert _angle_diff_rad(sumo_angle_to_theta(angle), theta) < 1e-12


def test_ranges_at_the_wrap() -> None:
    # just past north (CCW) is just below 360 in SUMO; a value that rounds to 360 maps to 0
    assert 359.0 < theta_to_sumo_angle(math.pi / 2 + 1e-9) < 360.0
    assert theta_to_sumo_angle(math.pi / 2 + 1e-17) == 0.0
    assert sumo_angle_to_theta(270.0) == pytest.approx(math.pi)  # west is +pi, not -pi
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    a = theta_to_sumo_angle(np.array([math.pi / 2 + 1e-17, 0.0]))
    assert a.tolist() == [0.0, 90.0]


@given(angles)
def test_theta_to_angle_range_and_round_trip(theta: float) -> None:
    a = theta_to_sumo_angle(theta)
    assert isinstance(a, float)
    assert 0.0 <= a < 360.0
    back = sumo_angle_to_theta(a)
    assert -math.pi < back <= math.pi
    assert _angle_diff_rad(back, theta) < 1e-9


@given(sumo_angles)
def test_angle_to_theta_round_trip(angle: float) -> None:
    assert _angle_diff_deg(theta_to_sumo_angle(sumo_angle_to_theta(angle)), angle) < 1e-9


@given(finite, finite, angles, lengths)
def test_centre_front_round_trip(x: float, y: float, theta: float, length: float) -> None:
    xf, yf = centre_to_front(x, y, theta, length)
    assert math.hypot(xf - x, yf - y) == pytest.approx(length / 2, abs=1e-9)
    xc, yc = front_to_centre(xf, yf, theta, length)
    assert xc == pytest.approx(x, abs=1e-9)
    assert yc == pytest.approx(y, abs=1e-9)


@given(finite, finite, angles, lengths)
def test_pose_round_trip(x: float, y: float, theta: float, length: float) -> None:
    xf, yf, angle = centre_to_sumo(x, y, theta, length)
    xc, yc, th = sumo_to_centre(xf, yf, angle, length)
    assert (xc, yc) == (pytest.approx(x, abs=1e-9), pytest.approx(y, abs=1e-9))
    assert _angle_diff_rad(th, theta) < 1e-9


def test_front_is_ahead_along_the_heading() -> None:
    assert centre_to_front(0.0, 0.0, 0.0, 3.8) == pytest.approx((1.9, 0.0))  # east
    assert centre_to_front(0.0, 0.0, math.pi / 2, 3.8) == pytest.approx((0.0, 1.9))  # north
    assert front_to_centre(0.0, 0.0, math.pi, 4.0) == pytest.approx((2.0, 0.0))  # facing west


def test_vectorised_matches_scalar() -> None:
    rng = np.random.default_rng(7)
    x, y = rng.uniform(-100, 100, 50), rng.uniform(-100, 100, 50)
    theta, length = rng.uniform(-10, 10, 50), rng.uniform(1, 10, 50)
    xf, yf, angle = centre_to_sumo(x, y, theta, length)
    assert isinstance(xf, np.ndarray) and xf.shape == (50,)
    for i in range(50):
        sx, sy, sa = centre_to_sumo(float(x[i]), float(y[i]), float(theta[i]), float(length[i]))
        assert (xf[i], yf[i], angle[i]) == (pytest.approx(sx), pytest.approx(sy), pytest.approx(sa))
    xc, yc, th = sumo_to_centre(xf, yf, angle, length)
    np.testing.assert_allclose(xc, x, atol=1e-9)
    np.testing.assert_allclose(yc, y, atol=1e-9)
    np.testing.assert_allclose(np.cos(th - theta), 1.0, atol=1e-12)
    # broadcasting: one length for all, and the outputs are writable arrays
    xf2, yf2 = centre_to_front(x, y, theta, 3.8)
    xf2[0] = 0.0
    assert yf2.shape == (50,)


def test_numpy_scalars_give_floats() -> None:
    assert isinstance(theta_to_sumo_angle(np.float64(0.3)), float)
    assert isinstance(sumo_angle_to_theta(np.float32(10.0)), float)
    xf, yf = centre_to_front(np.float64(1.0), 2, np.float64(0.0), np.int64(4))
    assert (xf, yf) == (3.0, 2.0) and isinstance(xf, float)


def test_coords_does_not_import_sumo() -> None:
    tree = ast.parse(Path(coords.__file__).read_text(encoding="utf-8"))
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module.split(".")[0])
    assert imported <= {"__future__", "math", "typing", "numpy"}
