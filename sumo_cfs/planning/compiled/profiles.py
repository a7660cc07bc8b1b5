"""Compiled speed profiles along the horizon: the time gap's eased growth
(:func:`~sumo_cfs.planning.following.eased_reach`), the braking room behind leaders
(:func:`~sumo_cfs.planning.following.follow_cap`) and the stop line's approach
(:func:`~sumo_cfs.planning.stopline.cap_reference`). Each is a recurrence over the H plan steps,
which numpy could only run as H passes of small array calls."""

from __future__ import annotations

import numpy as np
from numba import njit

from .numeric import Array, np_max, np_min, py_max, py_min


@njit(cache=True)
def eased_reach(reach: Array, cap_now: Array, rate: float, T_s: float, ease: float,
                out: Array) -> None:
    """The eased time-gap reach (M, H) into ``out``: grown from ``cap_now`` (M,) towards ``reach``
    (M, H) at most ``rate`` [m/s] and at most ``sqrt(2 ease D)``; an infinite cap keeps ``reach``."""
    M, H = reach.shape
    for m in range(M):
        c = cap_now[m]
        g = np_min(reach[m, 0], c)
        out[m, 0] = g
        finite = np.isfinite(c)
        for h in range(1, H):
            missing = np_max(reach[m, h - 1] - g, 0.0)
            g = np_min(g + T_s * np_min(rate, np.sqrt(2.0 * ease * missing)), reach[m, h])
            out[m, h] = np_max(g, np_min(reach[m, h], c)) if finite else reach[m, h]


@njit(cache=True)
def follow_profile(s_ref: Array, s: Array, off: Array, half_l: Array, half_w: Array, own_w: float,
                   side_gap: float, clear: float, T_s: float, b: float, capped: Array) -> bool:
    """The reference's arc lengths ``s_ref`` (H,) capped into ``capped`` (H,) so that it can brake
    at ``b`` to every neighbour ahead on the path (arc lengths ``s`` and lateral offsets ``off``
    of their centres (M, H), half sizes ``half_l`` (M, H) and ``half_w`` (M,)): a neighbour's
    centre at step h counts when it is within ``own_w + half_w + side_gap`` of the path and the
    neighbour starts ahead of the reference; False (``capped`` untouched) when none counts."""
    M, H = s.shape
    rear = np.empty((M, H))
    v_lead = np.empty((M, H))
    anyone = False
    for m in range(M):
        lim = own_w + half_w[m] + side_gap
        front = s[m, 0] > s_ref[0]
        for h in range(H):
            ahead = abs(off[m, h]) < lim and front
            anyone = anyone or ahead
            rear[m, h] = (s[m, h] - half_l[m, h]) - clear if ahead else np.inf
            nxt = s[m, h + 1] if h < H - 1 else 2 * s[m, H - 1] - s[m, H - 2]
            v_lead[m, h] = np_max((nxt - s[m, h]) / T_s, 0.0)
    if not anyone:
        return False
    capped[0] = s_ref[0]
    for h in range(1, H):
        low = np.inf
        for m in range(M):
            d = np_max(rear[m, h - 1] - capped[h - 1], 0.0)
            x = v_lead[m, h - 1] + np.sqrt(2.0 * b * d)
            low = x if x < low else low
        v = py_min((s_ref[h] - s_ref[h - 1]) / T_s, low)
        capped[h] = capped[h - 1] + T_s * py_max(v, 0.0)
    return True


@njit(cache=True)
def stop_profile(x_ref: Array, steps: Array, s_ref: Array, normal: Array, line: float, T_s: float,
                 b: float, out: Array) -> None:
    """``x_ref`` (H, 2) slowed down along its own polyline into ``out``: speed at most
    ``sqrt(2 b d)``, ``d = line - n . x`` the distance left to the stop row (``normal`` n);
    ``steps`` (H - 1,) are its segment lengths, ``s_ref`` (H,) its arc lengths."""
    K = len(steps)
    n0, n1 = normal[0], normal[1]
    out[:] = x_ref
    s = 0.0
    for h in range(1, len(x_ref)):
        k = min(np.searchsorted(s_ref, s, side="right") - 1, K - 1)
        f = (s - s_ref[k]) / py_max(steps[k], 1e-12)
        p0 = x_ref[k, 0] + f * (x_ref[k + 1, 0] - x_ref[k, 0])
        p1 = x_ref[k, 1] + f * (x_ref[k + 1, 1] - x_ref[k, 1])
        d = py_max(line - (p0 * n0 + p1 * n1), 0.0)
        s = py_min(s_ref[h], s + py_min(T_s * np.sqrt(2.0 * b * d), d))
        k = min(np.searchsorted(s_ref, s, side="right") - 1, K - 1)
        if s < s_ref[h]:
            f = (s - s_ref[k]) / py_max(steps[k], 1e-12)
            out[h, 0] = x_ref[k, 0] + f * (x_ref[k + 1, 0] - x_ref[k, 0])
            out[h, 1] = x_ref[k, 1] + f * (x_ref[k + 1, 1] - x_ref[k, 1])
