"""Plans made without the QP: the fallback that brakes along the previous plan (to a stop line
rather than through it), the deceleration that keeps a braking vehicle behind the neighbours'
predicted motion, and the straight constant-velocity plan broadcast before the first replanning."""

from __future__ import annotations

import numpy as np

from .geometry import Array
from .plans import Plan
from .reference import Path
from .stopline import StopLine

A_BRAKE = 5.0  # deceleration along the previous plan in a fallback [m/s^2], the controller's limit


def fallback_plan(previous: Plan, t: float, H: int, x_c: Array, v: float,
                  a_brake: float = A_BRAKE, stop: StopLine | None = None) -> Plan:
    """The previous plan resampled at ``t`` and braked along at ``a_brake`` from speed ``v``.

    With a ``stop`` line, it brakes to the line, not through it: where the path meets the stop
    row within the braking distance, the deceleration is raised to ``v^2 / (2 d)`` and the plan
    ends on the row.
    """
    T_s = previous.T_s
    pts = previous.at(t, H)
    pts = pts - pts[0] + x_c
    if np.hypot(*(pts[-1] - pts[0])) < 1e-6:
        return Plan(np.repeat(x_c[None], H, axis=0), t, T_s)
    path = Path(pts, extend=True)
    a, reach = a_brake, np.inf
    if stop is not None:
        reach = _distance_to_row(path, stop.bound(x_c), stop.normal, v**2 / (2 * a_brake))
        if reach < np.inf:
            a = max(a_brake, v**2 / (2 * max(reach, 1e-6)))
    tau = T_s * np.arange(H)
    travelled = np.where(tau < v / a, v * tau - 0.5 * a * tau**2, v**2 / (2 * a))
    return Plan(path.at(np.minimum(travelled, reach))[0], t, T_s)


def keep_clear_decel(path: Path, v: float, T_s: float, H: int, ahead: Array, half_l: Array,
                     half_w: Array, own_l: float, own_w: float, a_min: float, a_max: float,
                     gap: float = 0.5) -> float:
    """The smallest deceleration in [``a_min``, ``a_max``] [m/s^2] that keeps a vehicle braking
    along ``path`` from speed ``v`` behind the neighbours' predicted centres ``ahead`` (M, H, 2)
    with half sizes ``half_l``/``half_w`` (M, H) or (M, 1): at every step where a neighbour is
    on the path (lateral offset below the two half-widths plus ``gap``) and ahead of the start,
    the ego's centre stays ``own_l + half_l + gap`` behind it along the path. ``a_max`` if no
    deceleration up to it does."""
    if not len(ahead):
        return a_min
    s, off = path.project(ahead.reshape(-1, 2))
    s, off = s.reshape(ahead.shape[:2]), off.reshape(ahead.shape[:2])
    hl, hw = np.broadcast_to(half_l, s.shape), np.broadcast_to(half_w, s.shape)
    on_path = (np.abs(off) < own_w + hw + gap) & (s[:, :1] > 0.0)
    if not on_path.any():
        return a_min
    room = np.where(on_path, s - own_l - hl - gap, np.inf).min(axis=0)  # (H,) along-path room
    tau = T_s * np.arange(H)

    def fits(a: float) -> bool:
        travelled = np.where(tau < v / a, v * tau - 0.5 * a * tau**2, v**2 / (2 * a))
        return bool(np.all(travelled <= np.maximum(room, 0.0) + 1e-9))

    if fits(a_min):
        return a_min
    if not fits(a_max):
        return a_max
    lo, hi = a_min, a_max
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    return hi


def _distance_to_row(path: Path, bound: float, normal: Array, within: float) -> float:
    """Arc length along ``path`` where ``normal . x`` first reaches ``bound`` (inf if not within
    ``within`` [m] of the start)."""
    s = np.linspace(0.0, within, 64)
    g = path.at(s)[0] @ normal - bound
    past = np.flatnonzero(g >= 0)
    if not len(past):
        return np.inf
    k = past[0]
    if k == 0:
        return 0.0
    return float(s[k - 1] + (s[k] - s[k - 1]) * -g[k - 1] / (g[k] - g[k - 1]))


def straight_plan(x_c: Array, heading: float, v: float, t0: float, T_s: float, H: int) -> Plan:
    """A constant-velocity plan along ``heading``: the initial broadcast before any replanning."""
    step = v * T_s * np.array([np.cos(heading), np.sin(heading)])
    return Plan(np.asarray(x_c, dtype=float) + np.arange(H)[:, None] * step, t0, T_s)
