"""Car following in dense traffic: two extensions of the paper's QP for vehicles in a lane.

- :func:`reach_cap` (``gap_recovery``): the ``time_gap`` extension of a neighbour's footprint is
  capped so that the ego's current centre is never inside it, and the cap grows at
  ``gap_recovery`` m/s along the horizon. Why: SUMO inserts vehicles (and its drivers cut in)
  inside a 1 s time gap; the ego's centre then lies inside the leader's lengthened rectangle, whose
  row pushes sideways, which lane keeping forbids, so the QP would be infeasible. The physical
  footprint (reach 0) is never cut.
- :func:`follow_cap` (``follow_profile``): the reference is slowed down along its own path so
  that its speed at each step is at most ``v_j + sqrt(2 b d)`` behind every neighbour ``j`` ahead on
  the path, ``d`` the distance left to ``j``'s footprint (time gap included) less the clearance,
  ``v_j`` its planned speed along the path, ``b`` = ``follow_decel``. Why: the QP has no dynamics
  and a 2 s horizon, so its plan would run at the desired speed until the leader's row stops it
  and then drop to the leader's speed in one step, too late for the controller. The reference is
  a cost term only: the cap cannot make a QP infeasible.
"""

from __future__ import annotations

import numpy as np

from . import compiled
from .geometry import Array
from .reference import Path

SIDE_GAP = 0.5  # a neighbour is on the ego's path when it is this close to side by side [m]
GAP_EASE = 1.0  # the gap's opening eases to the leader's speed at this [m/s^2]


def reach_cap(x_c: Array, centre: Array, heading: Array, half_l: Array, half_w: Array,
              lateral: float, along: float, rounded: bool) -> Array:
    """The largest time-gap reach (M,) [m] of each neighbour (current ``centre`` (M, 2),
    unit ``heading`` (M, 2), physical half sizes (M,)) that keeps ``x_c`` outside the lengthened
    footprint by the row's clearance: ``along`` behind its rear when the ego's centre is within
    ``half_w + lateral`` of its axis (``rounded``: the circle of radius ``along`` around its rear
    corners, the paper's geometry); inf for neighbours behind the ego or beside it."""
    rel = np.asarray(x_c, dtype=float) - centre
    u = rel[:, 0] * heading[:, 0] + rel[:, 1] * heading[:, 1]
    v = np.abs(rel[:, 1] * heading[:, 0] - rel[:, 0] * heading[:, 1])
    excess = v - half_w
    behind = (u < 0) & (excess < lateral)
    need = np.sqrt(np.maximum(along**2 - np.maximum(excess, 0.0) ** 2, 0.0)) if rounded \
        else np.full_like(u, along)
    return np.where(behind, np.maximum(-u - half_l - need, 0.0), np.inf)


def eased_reach(reach: Array, cap_now: Array, rate: float, T_s: float) -> Array:
    """The time-gap reach (M, H) grown from ``cap_now`` (M,) towards the full ``reach`` (M, H):
    at most ``rate`` [m/s], and easing into it at :data:`GAP_EASE` (the growth's speed at most
    ``sqrt(2 GAP_EASE D)``, ``D`` the reach still missing), so the plan's speed relative to the
    leader changes by ``GAP_EASE T_s`` per step at most where the growth ends (a kink of ``rate``
    in one step asks 20 m/s^2 at 2 m/s and fails the guard's acceleration check). An infinite
    cap leaves a neighbour's reach as it is. Compiled (:mod:`.compiled.profiles`)."""
    out = np.empty_like(reach)
    compiled.profiles.eased_reach(reach, cap_now, rate, T_s, GAP_EASE, out)
    return out


def follow_cap(x_ref: Array, path: Path, obs: Array, half_l: Array, half_w: Array,
               own_w: float, clear: float, T_s: float, b: float) -> Array:
    """``x_ref`` (H, 2) slowed down along ``path`` so that it can still brake at ``b`` [m/s^2] to
    every neighbour ahead on the path: predicted centres ``obs`` (M, H, 2) with half sizes
    ``half_l`` (M, H) (time gap included) and ``half_w`` (M, 1); ``clear`` [m] is kept between the
    ego's centre and their rear. The recurrence along the horizon is compiled
    (:func:`.compiled.profiles.follow_profile`)."""
    if not len(obs):
        return x_ref
    s_ref, _ = path.project(x_ref)
    s, off = path.project(obs.reshape(-1, 2))
    s, off = s.reshape(obs.shape[:2]), off.reshape(obs.shape[:2])
    capped = np.empty_like(s_ref)
    if not compiled.profiles.follow_profile(s_ref, s, off, np.ascontiguousarray(half_l),
                                            np.ascontiguousarray(half_w[:, 0]), own_w, SIDE_GAP,
                                            clear, T_s, b, capped):
        return x_ref
    if np.all(capped >= s_ref - 1e-9):
        return x_ref
    return path.at(capped)[0]
