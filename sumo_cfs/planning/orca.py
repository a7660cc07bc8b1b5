"""ORCA: optimal reciprocal collision avoidance for holonomic disc agents (a CFS-DMPC baseline).

Van den Berg, Guy, Lin, Manocha, "Reciprocal n-body collision avoidance", ISRR 2011. Each agent
A, for every neighbour B, takes the smallest change ``u`` of the relative velocity that leaves
the truncated velocity obstacle ``VO^tau_{A|B}`` and claims half of it: the permitted velocities
form the half-plane ``ORCA^tau_{A|B} = {v : (v - (v_A + u/2)) . n >= 0}``, with ``n`` the outward
normal of the obstacle at ``v_A - v_B + u``. The new velocity is the one closest to ``v_pref``
inside all half-planes and the ``max_speed`` disc (a 2-D incremental linear program); if there is
none, the one that violates the half-planes least (a 3-D linear program). The structure, the
special cases and the tie rules follow the RVO2 library (``Agent::computeNewVelocity``,
``linearProgram1/2/3``, agents only, no static obstacles), in float64.

Pure ORCA deadlocks in exactly symmetric encounters; ``pref_velocity_to_goal(bias_angle=...)``
gives a deterministic way out (see there).

The half-planes and the linear programs are in :mod:`sumo_cfs.planning.orca_lp`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .orca_lp import OrcaLine, linear_program2, linear_program3

Array = NDArray[np.float64]
Vec = tuple[float, float]


@dataclass(frozen=True)
class OrcaParams:
    """Parameters shared by all agents (homogeneous discs).

    radius           safety radius r of every disc; two agents collide below 2 r [m]
    time_horizon     tau: velocities are made collision-free for this long [s]
    neighbour_dist   neighbours farther than this (centre to centre) are ignored [m]
    max_neighbours   only the nearest this many neighbours give half-planes
    max_speed        radius of the disc of admissible velocities [m/s]
    """

    radius: float = 3.0
    time_horizon: float = 2.0
    neighbour_dist: float = 15.0
    max_neighbours: int = 10
    max_speed: float = 10.0

    def __post_init__(self) -> None:
        checks = {
            "radius": self.radius > 0,
            "time_horizon": self.time_horizon > 0,
            "neighbour_dist": self.neighbour_dist > 0,
            "max_neighbours": self.max_neighbours >= 0,
            "max_speed": self.max_speed > 0,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise ValueError(f"invalid ORCA parameter(s): {', '.join(bad)}")


def neighbours(positions: Array, params: OrcaParams) -> list[list[int]]:
    """Per agent, the indices of its neighbours: strictly within ``neighbour_dist``, nearest
    first (ties by index), at most ``max_neighbours`` of them."""
    n_agents = positions.shape[0]
    diff = positions[None, :, :] - positions[:, None, :]
    dist_sq = np.einsum("ijk,ijk->ij", diff, diff)
    range_sq = params.neighbour_dist**2
    out: list[list[int]] = []
    for i in range(n_agents):
        cand = [j for j in range(n_agents) if j != i and dist_sq[i, j] < range_sq]
        cand.sort(key=lambda j: (dist_sq[i, j], j))
        out.append(cand[: params.max_neighbours])
    return out


def orca_line(
    i: int,
    j: int,
    rel_position: Vec,
    rel_velocity: Vec,
    velocity: Vec,
    combined_radius: float,
    tau: float,
    dt: float,
) -> OrcaLine:
    """``ORCA^tau_{A|B}`` for agent ``A = i`` against ``B = j``.

    ``rel_position = p_B - p_A``, ``rel_velocity = v_A - v_B``, ``velocity = v_A``. ``u`` is the
    vector from ``v_A - v_B`` to the nearest point on the boundary of ``VO^tau_{A|B}`` (the
    cut-off disc of centre ``(p_B - p_A)/tau`` and radius ``combined_radius/tau``, or one of the
    two legs); ``n`` is the boundary's outward normal there. Already overlapping agents use the
    cut-off disc for ``tau = dt`` instead, so they separate within one step (as RVO2 does).
    """
    px, py = rel_position
    vx, vy = rel_velocity
    dist_sq = px * px + py * py
    r_sq = combined_radius * combined_radius

    if dist_sq > r_sq:
        inv_tau = 1.0 / tau
        wx, wy = vx - inv_tau * px, vy - inv_tau * py  # from cut-off centre to v_A - v_B
        w_len_sq = wx * wx + wy * wy
        dot1 = wx * px + wy * py
        if dot1 < 0.0 and dot1 * dot1 > r_sq * w_len_sq:
            # Nearest boundary point is on the cut-off circle.
            w_len = math.sqrt(w_len_sq)
            ux_, uy_ = wx / w_len, wy / w_len
            direction = (uy_, -ux_)
            scale = combined_radius * inv_tau - w_len
            u = (scale * ux_, scale * uy_)
        else:
            # Nearest boundary point is on a leg; the left one if w is left of p_B - p_A
            # (an exact tie, det = 0, takes the right leg as RVO2 does).
            leg = math.sqrt(dist_sq - r_sq)
            if px * wy - py * wx > 0.0:
                direction = (
                    (px * leg - py * combined_radius) / dist_sq,
                    (px * combined_radius + py * leg) / dist_sq,
                )
            else:
                direction = (
                    -(px * leg + py * combined_radius) / dist_sq,
                    -(-px * combined_radius + py * leg) / dist_sq,
                )
            dot2 = vx * direction[0] + vy * direction[1]
            u = (dot2 * direction[0] - vx, dot2 * direction[1] - vy)
    else:
        inv_dt = 1.0 / dt
        wx, wy = vx - inv_dt * px, vy - inv_dt * py
        w_len = math.hypot(wx, wy)
        if w_len > 0.0:
            ux_, uy_ = wx / w_len, wy / w_len
        else:
            # Degenerate (RVO2 divides by zero): v_A - v_B == (p_B - p_A)/dt, only possible for
            # coincident agents at equal velocity. Push apart along x; the lower index goes -x,
            # so the two half-planes are reciprocal.
            ux_, uy_ = (-1.0, 0.0) if i < j else (1.0, 0.0)
        direction = (uy_, -ux_)
        scale = combined_radius * inv_dt - w_len
        u = (scale * ux_, scale * uy_)

    point = (velocity[0] + 0.5 * u[0], velocity[1] + 0.5 * u[1])
    return OrcaLine(point, direction)


def agent_orca_lines(
    positions: ArrayLike, velocities: ArrayLike, params: OrcaParams, dt: float,
    radii: ArrayLike | None = None,
) -> list[list[OrcaLine]]:
    """Per agent, its ORCA half-planes, one per neighbour (nearest neighbour first). ``radii``
    (N,): each agent's own disc radius [m] (default: ``params.radius`` for all)."""
    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    vel = np.asarray(velocities, dtype=float).reshape(-1, 2)
    if pos.shape != vel.shape:
        raise ValueError("positions and velocities must both be (N, 2)")
    rad = (np.full(len(pos), params.radius) if radii is None
           else np.asarray(radii, dtype=float).reshape(-1)).tolist()
    pos_l, vel_l = pos.tolist(), vel.tolist()
    out: list[list[OrcaLine]] = []
    for i, nbrs in enumerate(neighbours(pos, params)):
        pa, va = pos_l[i], vel_l[i]
        out.append(
            [
                orca_line(
                    i,
                    j,
                    (pos_l[j][0] - pa[0], pos_l[j][1] - pa[1]),
                    (va[0] - vel_l[j][0], va[1] - vel_l[j][1]),
                    (va[0], va[1]),
                    rad[i] + rad[j],
                    params.time_horizon,
                    dt,
                )
                for j in nbrs
            ]
        )
    return out


def orca_velocities(
    positions: ArrayLike,
    velocities: ArrayLike,
    pref_velocities: ArrayLike,
    params: OrcaParams,
    dt: float,
) -> Array:
    """New velocity of every agent, ``(N, 2)`` [m/s], from positions, current velocities and
    preferred velocities ``v_pref`` (all ``(N, 2)``).

    All agents are updated from the same snapshot (synchronous, as in RVO2's ``doStep``); the
    caller then moves them by ``v dt``. ``dt`` [s] is the step, used for overlapping pairs.
    Deterministic: no randomness, and ties are broken by agent index.
    """
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt}")
    pref = np.asarray(pref_velocities, dtype=float).reshape(-1, 2)
    all_lines = agent_orca_lines(positions, velocities, params, dt)
    if len(all_lines) != pref.shape[0]:
        raise ValueError("pref_velocities must be (N, 2) like positions")
    out = np.empty_like(pref)
    for i, lines in enumerate(all_lines):
        k, v = linear_program2(lines, params.max_speed, pref[i])
        if k < len(lines):
            v = linear_program3(lines, 0, k, params.max_speed, v)
        out[i] = v
    return out


def pref_velocity_to_goal(
    positions: ArrayLike,
    goals: ArrayLike,
    v_des: float | ArrayLike,
    dt: float,
    bias_angle: float = 0.0,
) -> Array:
    """Preferred velocity ``v_pref`` ``(N, 2)`` [m/s]: towards the goal at speed ``v_des``,
    slowed to ``distance/dt`` near it so that one step of ``dt`` lands exactly on the goal (zero
    at the goal).

    ``bias_angle`` [rad] turns the cruising ``v_pref`` (not the final, landing step) clockwise:
    a deterministic "keep right" bias. ORCA deadlocks in exactly symmetric encounters (head-on,
    circle swaps): the relative velocity then points straight at the velocity obstacle's
    centre, whose nearest boundary point is straight behind it, so agents only brake. RVO2's
    examples break such symmetry by randomly perturbing ``v_pref``; a small bias does it
    without randomness.
    """
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt}")
    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    to_goal = np.asarray(goals, dtype=float).reshape(-1, 2) - pos
    dist = np.linalg.norm(to_goal, axis=1)
    v = np.broadcast_to(np.asarray(v_des, dtype=float), dist.shape)
    speed = np.minimum(v, dist / dt)
    scale = np.divide(speed, dist, out=np.zeros_like(dist), where=dist > 0)
    pref = to_goal * scale[:, None]
    if bias_angle != 0.0:
        c, s = math.cos(bias_angle), math.sin(bias_angle)
        cruising = dist / dt > v
        rotated = np.column_stack((c * pref[:, 0] + s * pref[:, 1], c * pref[:, 1] - s * pref[:, 0]))
        pref = np.where(cruising[:, None], rotated, pref)
    return pref
