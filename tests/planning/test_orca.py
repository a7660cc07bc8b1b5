"""ORCA (van den Berg et al., ISRR 2011): the paper's properties, checked in closed loop.

Scenarios are simulated synchronously (every agent from the same snapshot, then ``p += v dt``),
as RVO2's ``doStep`` does, with dt = 0.1 s and tau = 2 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import linprog

from sumo_cfs.planning.orca import (
    OrcaParams,
    agent_orca_lines,
    neighbours,
    orca_velocities,
    pref_velocity_to_goal,
)
from sumo_cfs.planning.orca_lp import OrcaLine, linear_program2, linear_program3

DT = 0.1
V_DES = 2.0


def simulate(start, goals, params: OrcaParams, t_max: float, bias_angle: float = 0.0):
    """Run to completion (all within 0.1 m of their goals) or ``t_max``.

    Returns (completion time or None, min centre distance over all pairs and steps,
    final positions, trajectory (steps+1, N, 2)).
    """
    pos = np.array(start, dtype=float)
    goals = np.array(goals, dtype=float)
    vel = np.zeros_like(pos)
    n = len(pos)
    off_diag = ~np.eye(n, dtype=bool)
    min_dist = math.inf
    traj = [pos.copy()]
    for k in range(round(t_max / DT)):
        pref = pref_velocity_to_goal(pos, goals, V_DES, DT, bias_angle=bias_angle)
        vel = orca_velocities(pos, vel, pref, params, DT)
        assert np.all(np.linalg.norm(vel, axis=1) <= params.max_speed + 1e-9)
        pos = pos + vel * DT
        traj.append(pos.copy())
        dist = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=2)
        min_dist = min(min_dist, float(dist[off_diag].min()))
        if np.all(np.linalg.norm(pos - goals, axis=1) < 0.1):
            return (k + 1) * DT, min_dist, pos, np.array(traj)
    return None, min_dist, pos, np.array(traj)


def circle(n: int, radius: float = 20.0):
    a = 2.0 * np.pi * np.arange(n) / n
    start = radius * np.column_stack((np.cos(a), np.sin(a)))
    return start, -start


# ---------------------------------------------------------------------------------------------
# (1) Two agents head-on
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("offset", [0.1, 1e-3])
def test_head_on_with_offset_passes_without_overlap(offset: float) -> None:
    params = OrcaParams(radius=3.0, max_speed=V_DES)
    start = [[-10.0, 0.0], [10.0, offset]]
    goals = [[10.0, 0.0], [-10.0, offset]]
    t_done, min_dist, _, traj = simulate(start, goals, params, t_max=30.0)
    assert min_dist >= 2 * params.radius - 1e-6
    assert t_done is not None and t_done <= 20.0  # 10 s unobstructed
    # They really swapped sides (passed each other), not merely stopped.
    assert traj[-1, 0, 0] > 9.9 and traj[-1, 1, 0] < -9.9


def test_head_on_exact_symmetry_deadlocks_without_bias() -> None:
    """Honest check of pure ORCA: with exact symmetry the relative velocity points at the
    centre of the velocity obstacle, so the nearest way out is straight back; both agents only
    brake and stall at touching distance (never overlapping, never arriving)."""
    params = OrcaParams(radius=3.0, max_speed=V_DES)
    start = [[-10.0, 0.0], [10.0, 0.0]]
    goals = [[10.0, 0.0], [-10.0, 0.0]]
    t_done, min_dist, final, traj = simulate(start, goals, params, t_max=60.0)
    assert t_done is None
    assert min_dist >= 2 * params.radius - 1e-6
    assert np.all(traj[:, :, 1] == 0.0)  # no lateral motion at all
    assert np.linalg.norm(final[0] - final[1]) == pytest.approx(2 * params.radius, abs=1e-3)


def test_head_on_exact_symmetry_resolved_by_keep_right_bias() -> None:
    params = OrcaParams(radius=3.0, max_speed=V_DES)
    start = [[-10.0, 0.0], [10.0, 0.0]]
    goals = [[10.0, 0.0], [-10.0, 0.0]]
    t_done, min_dist, final, traj = simulate(start, goals, params, t_max=30.0, bias_angle=0.05)
    assert min_dist >= 2 * params.radius - 1e-6
    assert t_done is not None and t_done <= 20.0
    # Both kept right: agent 0 (heading +x) passed below, agent 1 (heading -x) above.
    mid = np.argmin(np.abs(traj[:, 0, 0] - traj[:, 1, 0]))
    assert traj[mid, 0, 1] < 0.0 < traj[mid, 1, 1]


# ---------------------------------------------------------------------------------------------
# (2) Symmetric circle swaps
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("n", "radius", "t_bound"),
    [(8, 1.5, 40.0), (3, 3.0, 40.0)],
)
def test_circle_swap_completes_without_overlap(n: int, radius: float, t_bound: float) -> None:
    params = OrcaParams(radius=radius, max_speed=V_DES)
    start, goals = circle(n)
    t_done, min_dist, final, _ = simulate(start, goals, params, t_max=t_bound, bias_angle=0.05)
    assert min_dist >= 2 * radius - 1e-6
    assert t_done is not None  # 20 s unobstructed
    assert np.all(np.linalg.norm(final - goals, axis=1) < 0.1)


# ---------------------------------------------------------------------------------------------
# (3) The linear programs
# ---------------------------------------------------------------------------------------------


def half_plane(point, n) -> OrcaLine:
    return OrcaLine.from_normal(point, n)


def test_lp2_returns_preferred_velocity_when_feasible() -> None:
    lines = [half_plane((1.0, 0.0), (-1.0, 0.0)), half_plane((0.0, -1.0), (0.0, 1.0))]
    k, v = linear_program2(lines, radius=5.0, opt_velocity=(0.3, 0.4))
    assert k == len(lines)
    assert v == (0.3, 0.4)


def test_lp2_clips_preferred_velocity_to_max_speed() -> None:
    k, v = linear_program2([], radius=2.0, opt_velocity=(3.0, 4.0))
    assert k == 0
    assert v == pytest.approx((1.2, 1.6))


def test_lp2_hand_computed_corner() -> None:
    # v_x <= 1 and v_y >= 0.5, v_pref = (2, 0): the nearest permitted point is the corner.
    lines = [half_plane((1.0, 0.0), (-1.0, 0.0)), half_plane((0.0, 0.5), (0.0, 1.0))]
    k, v = linear_program2(lines, radius=5.0, opt_velocity=(2.0, 0.0))
    assert k == len(lines)
    assert v == pytest.approx((1.0, 0.5), abs=1e-12)


def random_lines(rng: np.random.Generator, m: int, spread: float) -> list[OrcaLine]:
    pts = rng.uniform(-spread, spread, size=(m, 2))
    ang = rng.uniform(0, 2 * np.pi, size=m)
    return [half_plane(p, (math.cos(a), math.sin(a))) for p, a in zip(pts, ang, strict=True)]


def closest_feasible_by_enumeration(lines: list[OrcaLine], radius: float, opt: np.ndarray):
    """Exact reference for the 2-D problem: the optimum has at most two active constraints, so
    it is among v_pref, its projections on each boundary, and the boundaries' intersections."""
    cands = [opt, opt * min(1.0, radius / max(np.linalg.norm(opt), 1e-300))]
    for (px, py), (dx, dy) in lines:
        p, d = np.array([px, py]), np.array([dx, dy])
        cands.append(p + ((opt - p) @ d) * d)
        disc = (p @ d) ** 2 + radius**2 - p @ p  # line meets circle
        if disc >= 0:
            cands += [p + (-(p @ d) + s * math.sqrt(disc)) * d for s in (-1.0, 1.0)]
    for i, ((pix, piy), di) in enumerate(lines):
        for (pjx, pjy), dj in lines[i + 1 :]:
            det = di[0] * dj[1] - di[1] * dj[0]
            if abs(det) > 1e-12:
                t = (dj[0] * (piy - pjy) - dj[1] * (pix - pjx)) / det
                cands.append(np.array([pix + t * di[0], piy + t * di[1]]))
    feasible = [
        c
        for c in cands
        if np.linalg.norm(c) <= radius + 1e-9 and all(ln.violation(c) <= 1e-9 for ln in lines)
    ]
    return min(feasible, key=lambda c: float(np.linalg.norm(c - opt)), default=None)


def test_lp2_is_the_closest_feasible_point() -> None:
    """Against exact enumeration: LP2's answer satisfies every half-plane and the disc, is as
    close to v_pref as the true optimum, and LP2 reports infeasibility only when there is none."""
    rng = np.random.default_rng(0)
    radius = 3.0
    checked = 0
    for _ in range(500):
        lines = random_lines(rng, int(rng.integers(1, 7)), spread=2.0)
        opt = rng.uniform(-4, 4, size=2)
        k, v = linear_program2(lines, radius, opt)
        ref = closest_feasible_by_enumeration(lines, radius, opt)
        if k < len(lines):
            assert ref is None
            continue
        assert ref is not None
        assert all(line.violation(v) <= 1e-9 for line in lines)
        assert math.hypot(*v) <= radius + 1e-9
        assert np.asarray(v) == pytest.approx(ref, abs=1e-7)
        checked += 1
    assert checked > 100


def test_lp2_fails_and_lp3_splits_opposite_half_planes() -> None:
    # v_x >= 1 and v_x <= -1 contradict each other; min-max violation is 1, at v_x = 0.
    lines = [half_plane((1.0, 0.0), (1.0, 0.0)), half_plane((-1.0, 0.0), (-1.0, 0.0))]
    k, v2 = linear_program2(lines, radius=5.0, opt_velocity=(0.0, 0.2))
    assert k == 1
    v = linear_program3(lines, 0, k, 5.0, v2)
    assert v[0] == pytest.approx(0.0, abs=1e-12)
    assert max(ln.violation(v) for ln in lines) == pytest.approx(1.0, abs=1e-12)


def test_lp3_empty_triangle() -> None:
    # v . n_k >= 1 for three normals 120 degrees apart: sum of n_k = 0 makes it infeasible;
    # the least-violating velocity is 0, violating each by exactly 1.
    lines = [
        half_plane((math.cos(a), math.sin(a)), (math.cos(a), math.sin(a)))
        for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)
    ]
    k, v2 = linear_program2(lines, radius=10.0, opt_velocity=(0.5, 0.5))
    assert k < len(lines)
    v = linear_program3(lines, 0, k, 10.0, v2)
    assert v == pytest.approx((0.0, 0.0), abs=1e-9)
    assert [ln.violation(v) for ln in lines] == pytest.approx([1.0, 1.0, 1.0], abs=1e-9)


def min_max_violation_lp(lines: list[OrcaLine], apothem: float, sides: int = 4) -> float:
    """min over v in a regular polygon (``sides``, given apothem) of max_i det(d_i, p_i - v),
    as an LP in (v_x, v_y, t) solved by HiGHS."""
    a_ub, b_ub = [], []
    for (px, py), (dx, dy) in lines:
        # dx (py - vy) - dy (px - vx) <= t
        a_ub.append([dy, -dx, -1.0])
        b_ub.append(dy * px - dx * py)
    for k in range(sides):
        a = 2 * math.pi * k / sides
        a_ub.append([math.cos(a), math.sin(a), 0.0])
        b_ub.append(apothem)
    res = linprog(c=[0.0, 0.0, 1.0], A_ub=a_ub, b_ub=b_ub, bounds=[(None, None)] * 3, method="highs")
    assert res.status == 0
    return float(res.fun)


def test_lp3_minimises_max_violation_against_reference_lp() -> None:
    """Random infeasible sets (the disc is large, so infeasibility is the half-planes' own):
    LP3's maximum violation equals the optimum of the equivalent 3-D LP solved by HiGHS."""
    rng = np.random.default_rng(1)
    radius = 1000.0
    checked = 0
    for _ in range(400):
        lines = random_lines(rng, int(rng.integers(3, 9)), spread=2.0)
        k, v2 = linear_program2(lines, radius, rng.uniform(-1, 1, size=2))
        if k == len(lines):
            continue
        v = linear_program3(lines, 0, k, radius, v2)
        worst = max(ln.violation(v) for ln in lines)
        assert worst > 0.0
        assert math.hypot(*v) <= radius + 1e-6
        assert worst == pytest.approx(min_max_violation_lp(lines, radius / 2), abs=1e-7)
        checked += 1
    assert checked > 50


def test_orca_falls_back_to_lp3_when_crowded() -> None:
    """Agent 0 is rushed by three neighbours faster than its max speed allows it to escape, so
    its ORCA half-planes and speed disc have no common point: the new velocity must minimise the
    largest violation over the disc. The optimum is bracketed by the same LP over an inscribed
    and a circumscribed 720-gon."""
    params = OrcaParams(radius=1.0, max_speed=1.0)
    ang = np.deg2rad([0.0, 110.0, 250.0])
    ring = np.column_stack((np.cos(ang), np.sin(ang)))
    pos = np.vstack([[0.0, 0.0], 2.5 * ring])
    vel = np.vstack([[0.0, 0.0], -3.0 * ring])
    pref = np.zeros((4, 2))
    pref[0] = [1.0, 0.0]
    lines = agent_orca_lines(pos, vel, params, DT)[0]
    assert len(lines) == 3
    k, _ = linear_program2(lines, params.max_speed, pref[0])
    assert k < len(lines)  # the 2-D program is infeasible
    v = orca_velocities(pos, vel, pref, params, DT)[0]
    assert np.linalg.norm(v) <= params.max_speed + 1e-9
    worst = max(ln.violation(v) for ln in lines)
    sides = 720
    lower = min_max_violation_lp(lines, params.max_speed, sides)  # circumscribed polygon
    upper = min_max_violation_lp(lines, params.max_speed * math.cos(math.pi / sides), sides)
    assert lower - 1e-9 <= worst <= upper + 1e-9
    assert upper - lower < 1e-4


# ---------------------------------------------------------------------------------------------
# ORCA half-planes and neighbours
# ---------------------------------------------------------------------------------------------


def test_overlapping_agents_separate_within_one_step() -> None:
    """In-collision case (dt cut-off, as RVO2): each takes half of the escape, so the pair is
    back at 2r after one step."""
    params = OrcaParams(radius=3.0, max_speed=10.0)
    pos = np.array([[0.0, 0.0], [5.0, 0.0]])
    zeros = np.zeros((2, 2))
    vel = orca_velocities(pos, zeros, zeros, params, DT)
    assert vel == pytest.approx(np.array([[-5.0, 0.0], [5.0, 0.0]]))
    new = pos + vel * DT
    assert np.linalg.norm(new[1] - new[0]) == pytest.approx(6.0)


def test_coincident_agents_split_deterministically() -> None:
    params = OrcaParams(radius=1.0, max_speed=50.0)
    pos = np.zeros((2, 2))
    vel = orca_velocities(pos, np.zeros((2, 2)), np.zeros((2, 2)), params, DT)
    assert vel[0, 0] < 0.0 < vel[1, 0]
    assert np.linalg.norm((vel[1] - vel[0]) * DT) == pytest.approx(2.0)


def test_far_agents_keep_preferred_velocity_and_speed_is_capped() -> None:
    params = OrcaParams(radius=1.0, neighbour_dist=15.0, max_speed=2.0)
    pos = np.array([[0.0, 0.0], [15.0, 0.0]])  # exactly at neighbour_dist: not a neighbour
    pref = np.array([[3.0, 4.0], [-1.0, 0.0]])
    vel = orca_velocities(pos, pref, pref, params, DT)
    assert vel == pytest.approx(np.array([[1.2, 1.6], [-1.0, 0.0]]))


def test_neighbours_nearest_first_ties_by_index_capped() -> None:
    params = OrcaParams(neighbour_dist=10.0, max_neighbours=2)
    pos = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 2.0], [-3.0, 0.0], [20.0, 0.0]])
    nb = neighbours(pos, params)
    assert nb[0] == [2, 1]  # 2 nearest; 1 and 3 tie at 3 m, index 1 wins
    assert nb[4] == []


def test_deterministic_and_permutation_equivariant() -> None:
    rng = np.random.default_rng(2)
    params = OrcaParams(radius=1.0, max_speed=3.0)
    pos = rng.uniform(-6, 6, size=(8, 2))
    vel = rng.uniform(-1, 1, size=(8, 2))
    pref = rng.uniform(-2, 2, size=(8, 2))
    out = orca_velocities(pos, vel, pref, params, DT)
    assert np.array_equal(out, orca_velocities(pos, vel, pref, params, DT))
    perm = rng.permutation(8)
    out_p = orca_velocities(pos[perm], vel[perm], pref[perm], params, DT)
    assert out_p == pytest.approx(out[perm], abs=1e-12)


def test_orca_half_plane_holds_in_two_agent_exchange() -> None:
    """Each new velocity lies in its ORCA half-plane, and the pair's new relative velocity is
    outside VO^tau: no collision within tau at constant velocity (the paper's guarantee)."""
    rng = np.random.default_rng(3)
    params = OrcaParams(radius=1.0, time_horizon=2.0, max_speed=5.0)
    tau, r2 = params.time_horizon, 2 * params.radius
    checked = 0
    for _ in range(200):
        pos = rng.uniform(-4, 4, size=(2, 2))
        if np.linalg.norm(pos[1] - pos[0]) <= r2:
            continue
        vel = rng.uniform(-2, 2, size=(2, 2))
        pref = rng.uniform(-2, 2, size=(2, 2))
        new = orca_velocities(pos, vel, pref, params, DT)
        rel_p, rel_v = pos[1] - pos[0], new[0] - new[1]
        # Closest approach within [0, tau] at these constant velocities.
        t_star = 0.0 if rel_v @ rel_v == 0 else float(np.clip(rel_p @ rel_v / (rel_v @ rel_v), 0, tau))
        assert np.linalg.norm(rel_p - t_star * rel_v) >= r2 - 1e-6
        checked += 1
    assert checked > 100


# ---------------------------------------------------------------------------------------------
# Preferred velocity helper
# ---------------------------------------------------------------------------------------------


def test_pref_velocity_points_at_goal_and_lands_exactly() -> None:
    pos = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]])
    goals = np.array([[10.0, 0.0], [0.0, 0.05], [1.0, 1.0]])
    pref = pref_velocity_to_goal(pos, goals, 2.0, DT)
    assert pref[0] == pytest.approx((2.0, 0.0))
    assert pos[1] + pref[1] * DT == pytest.approx(goals[1])  # 0.05 m < 2 m/s * 0.1 s
    assert np.array_equal(pref[2], [0.0, 0.0])


def test_pref_velocity_bias_turns_right_while_cruising_only() -> None:
    pos = np.zeros((2, 2))
    goals = np.array([[10.0, 0.0], [0.1, 0.0]])
    pref = pref_velocity_to_goal(pos, goals, 2.0, DT, bias_angle=0.1)
    assert pref[0] == pytest.approx((2.0 * math.cos(0.1), -2.0 * math.sin(0.1)))
    assert pref[1] == pytest.approx((1.0, 0.0))  # landing step is not biased


def test_params_validation() -> None:
    with pytest.raises(ValueError, match="radius"):
        OrcaParams(radius=0.0)
    with pytest.raises(ValueError, match="dt"):
        orca_velocities(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), OrcaParams(), 0.0)
