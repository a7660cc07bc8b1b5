"""ORCA's half-planes of permitted velocities and RVO2's incremental linear programs over them
(``linearProgram1/2/3``, in float64): the velocity nearest the preferred one inside every
half-plane and the speed disc, or, when there is none, the one that violates them least.

A half-plane is stored as a directed line (:class:`OrcaLine`): a point on it and a unit direction;
the permitted side is on its left, ``det(direction, v - point) >= 0``, i.e. its normal is
``direction`` turned +90 degrees.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

Vec = tuple[float, float]

#: Parallel-line tolerance of RVO2 (``RVO_EPSILON``), on the sine of the angle between lines.
EPSILON = 1e-5


class OrcaLine(NamedTuple):
    """A half-plane of permitted velocities: the left side of the directed line."""

    point: Vec
    direction: Vec  # unit length

    @classmethod
    def from_normal(cls, point: ArrayLike, n: ArrayLike) -> OrcaLine:
        """The half-plane ``{v : (v - point) . n >= 0}`` (``n`` need not be unit)."""
        nx, ny = (float(c) for c in np.asarray(n, dtype=float))
        norm = math.hypot(nx, ny)
        px, py = (float(c) for c in np.asarray(point, dtype=float))
        return cls((px, py), (ny / norm, -nx / norm))

    def violation(self, v: ArrayLike) -> float:
        """Signed distance of ``v`` outside the half-plane (<= 0 when ``v`` satisfies it)."""
        vx, vy = (float(c) for c in np.asarray(v, dtype=float))
        return _det(self.direction, (self.point[0] - vx, self.point[1] - vy))


def _det(a: Vec, b: Vec) -> float:
    return a[0] * b[1] - a[1] * b[0]


# --------------------------------------------------------------------------------------------
# Linear programs (RVO2 linearProgram1/2/3)
# --------------------------------------------------------------------------------------------


def linear_program1(
    lines: Sequence[OrcaLine],
    line_no: int,
    radius: float,
    opt_velocity: Vec,
    direction_opt: bool,
) -> Vec | None:
    """Best point on line ``line_no`` inside the disc and the half-planes of lines before it.

    With ``direction_opt`` the objective is to go as far as possible along the unit vector
    ``opt_velocity``; otherwise to be as close as possible to it. ``None`` if the segment of the
    line left by the disc and the earlier half-planes is empty.
    """
    (px, py), (dx, dy) = lines[line_no]
    dot = px * dx + py * dy
    discriminant = dot * dot + radius * radius - (px * px + py * py)
    if discriminant < 0.0:
        return None  # the max-speed disc lies wholly outside this line's half-plane
    sqrt_disc = math.sqrt(discriminant)
    t_left = -dot - sqrt_disc
    t_right = -dot + sqrt_disc

    for i in range(line_no):
        (qx, qy), (ex, ey) = lines[i]
        denominator = dx * ey - dy * ex  # det(d_lineNo, d_i)
        numerator = ex * (py - qy) - ey * (px - qx)  # det(d_i, p_lineNo - p_i)
        if abs(denominator) <= EPSILON:
            if numerator < 0.0:
                return None  # (almost) parallel, and line_no lies outside half-plane i
            continue
        t = numerator / denominator
        if denominator >= 0.0:
            t_right = min(t_right, t)  # line i bounds line_no on the right
        else:
            t_left = max(t_left, t)  # line i bounds line_no on the left
        if t_left > t_right:
            return None

    if direction_opt:
        t = t_right if opt_velocity[0] * dx + opt_velocity[1] * dy > 0.0 else t_left
    else:
        t = dx * (opt_velocity[0] - px) + dy * (opt_velocity[1] - py)
        t = min(max(t, t_left), t_right)
    return (px + t * dx, py + t * dy)


def linear_program2(
    lines: Sequence[OrcaLine],
    radius: float,
    opt_velocity: ArrayLike,
    direction_opt: bool = False,
) -> tuple[int, Vec]:
    """The 2-D LP: the velocity closest to ``opt_velocity`` (``v_pref``) in all half-planes.

    Seidel-style incremental: whenever the current optimum violates a half-plane, the new one
    lies on its line (``linear_program1``). Returns ``(k, v)``: ``k == len(lines)`` on success;
    otherwise ``k`` is the first line that could not be satisfied and ``v`` the optimum of
    lines ``0..k-1`` (the starting point for ``linear_program3``).
    """
    ox, oy = (float(c) for c in np.asarray(opt_velocity, dtype=float))
    opt: Vec = (ox, oy)
    if direction_opt:
        result = (ox * radius, oy * radius)  # opt is a unit direction here
    elif ox * ox + oy * oy > radius * radius:
        norm = math.hypot(ox, oy)
        result = (ox / norm * radius, oy / norm * radius)
    else:
        result = opt

    for i, ((px, py), (dx, dy)) in enumerate(lines):
        if dx * (py - result[1]) - dy * (px - result[0]) > 0.0:  # result violates line i
            new = linear_program1(lines, i, radius, opt, direction_opt)
            if new is None:
                return i, result
            result = new
    return len(lines), result


def linear_program3(
    lines: Sequence[OrcaLine],
    num_obst_lines: int,
    begin_line: int,
    radius: float,
    result: ArrayLike,
) -> Vec:
    """The 3-D LP used when the 2-D one is infeasible: minimise the largest violation.

    Finds the velocity in the max-speed disc that minimises ``max_i det(d_i, p_i - v)`` over
    the agent lines (lines before ``num_obst_lines`` stay hard constraints), by incrementally
    solving, for each line still violated more than the current optimum, a 2-D LP on the
    bisectors between it and the earlier lines. ``result`` is the output of
    ``linear_program2`` and ``begin_line`` the line it failed on.
    """
    rx, ry = (float(c) for c in np.asarray(result, dtype=float))
    res: Vec = (rx, ry)
    distance = 0.0
    for i in range(begin_line, len(lines)):
        (pix, piy), (dix, diy) = lines[i]
        if dix * (piy - res[1]) - diy * (pix - res[0]) <= distance:
            continue
        proj_lines: list[OrcaLine] = list(lines[:num_obst_lines])
        for j in range(num_obst_lines, i):
            (pjx, pjy), (djx, djy) = lines[j]
            determinant = dix * djy - diy * djx
            if abs(determinant) <= EPSILON:
                if dix * djx + diy * djy > 0.0:
                    continue  # parallel, same direction: line i already dominates
                point = (0.5 * (pix + pjx), 0.5 * (piy + pjy))  # opposite: the midline
            else:
                s = (djx * (piy - pjy) - djy * (pix - pjx)) / determinant
                point = (pix + s * dix, piy + s * diy)
            bx, by = djx - dix, djy - diy
            norm = math.hypot(bx, by)
            proj_lines.append(OrcaLine(point, (bx / norm, by / norm)))

        # Go as far as possible along the inward normal of line i.
        k, new = linear_program2(proj_lines, radius, (-diy, dix), direction_opt=True)
        if k == len(proj_lines):
            res = new
        # else: float round-off (the previous result is feasible by construction); keep it.
        distance = dix * (piy - res[1]) - diy * (pix - res[0])
    return res


# --------------------------------------------------------------------------------------------
# ORCA half-planes and the per-step velocity update
# --------------------------------------------------------------------------------------------
