"""The pose conversion between the planners' convention (centre, theta CCW from +x) and SUMO's."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sumo_cfs.sim import coords
from sumo_cfs.sim.coords import centre_columns, from_sumo, front, heading, sumo_angle, to_sumo
from sumo_cfs.vehicle.compiled import sumo_poses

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
    assert sumo_angle(theta) == pytest.approx(angle, abs=1e-12)
    assert _angle_diff_rad(heading(angle), theta) < 1e-12


def test_ranges_at_the_wrap() -> None:
    # just past north (CCW) is just below 360 in SUMO; a value that rounds to 360 maps to 0
    assert 359.0 < sumo_angle(math.pi / 2 + 1e-9) < 360.0
    assert sumo_angle(math.pi / 2 + 1e-17) == 0.0
    assert heading(270.0) == pytest.approx(math.pi)  # west is +pi, not -pi
    assert -math.pi < heading(270.0 - 1e-13) <= math.pi


@given(angles)
def test_heading_to_angle_range_and_round_trip(theta: float) -> None:
    a = sumo_angle(theta)
    assert 0.0 <= a < 360.0
    back = heading(a)
    assert -math.pi < back <= math.pi
    assert _angle_diff_rad(back, theta) < 1e-9


@given(sumo_angles)
def test_angle_to_heading_round_trip(angle: float) -> None:
    assert _angle_diff_deg(sumo_angle(heading(angle)), angle) < 1e-9


@given(finite, finite, angles, lengths)
def test_pose_round_trip(x: float, y: float, theta: float, length: float) -> None:
    xf, yf, angle = to_sumo(x, y, theta, length)
    assert math.hypot(xf - x, yf - y) == pytest.approx(length / 2, abs=1e-9)
    xc, yc, th = from_sumo(xf, yf, angle, length)
    assert (xc, yc) == (pytest.approx(x, abs=1e-9), pytest.approx(y, abs=1e-9))
    assert _angle_diff_rad(th, theta) < 1e-9


def test_front_is_ahead_along_the_heading() -> None:
    assert front(0.0, 0.0, 0.0, 3.8) == pytest.approx((1.9, 0.0))  # east
    assert front(0.0, 0.0, math.pi / 2, 3.8) == pytest.approx((0.0, 1.9))  # north
    assert from_sumo(0.0, 0.0, 270.0, 4.0)[:2] == pytest.approx((2.0, 0.0))  # facing west


def test_columns_and_the_compiled_kernel_give_the_scalar_values_bit_for_bit() -> None:
    """:func:`centre_columns` is :func:`from_sumo` per row, and the compiled ``sumo_poses`` is
    :func:`to_sumo` per vehicle: the same operations, so the same bits."""
    rng = np.random.default_rng(7)
    n = 200
    x, y = rng.uniform(-1e3, 1e3, n), rng.uniform(-1e3, 1e3, n)
    theta, length = rng.uniform(-10, 10, n), rng.uniform(1, 20, n)
    theta[:4] = [math.pi / 2 + 1e-17, math.pi, -math.pi, 0.0]  # at the wraps
    xf, yf, angle = np.empty(n), np.empty(n), np.empty(n)
    sumo_poses(x, y, theta, 0.5 * length, xf, yf, angle)
    assert [tuple(p) for p in zip(xf.tolist(), yf.tolist(), angle.tolist(), strict=True)] == \
        [to_sumo(*p) for p in zip(x.tolist(), y.tolist(), theta.tolist(), length.tolist(), strict=True)]
    cols = centre_columns(np.column_stack([xf, yf]), angle, length)
    assert list(zip(*(c.tolist() for c in cols), strict=True)) == \
        [from_sumo(*p) for p in zip(xf.tolist(), yf.tolist(), angle.tolist(), length.tolist(), strict=True)]


def test_coords_does_not_import_sumo() -> None:
    tree = ast.parse(Path(coords.__file__).read_text(encoding="utf-8"))
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module.split(".")[0])
    assert imported <= {"__future__", "math", "numpy"}
