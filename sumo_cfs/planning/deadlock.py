"""Deadlock detection (``Eq_Deadlock``) and its resolution by changing desired speeds.

Vehicle i is deadlocked when the distances ``d`` of its plan's last ``n`` points to its reference
are nearly constant and far from zero: ``|max d - min d| <= epsilon_1`` and ``|mean d| >= epsilon_2``.

The paper's priority rules, read as one total order over the deadlocked vehicles of a group:
1. the front vehicle first (further along the ego's reference by more than a car length ``2 l``);
2. among vehicles side by side, the smaller ``|mean d|`` first;
3. if those tie (within ``tie_tol``), the vehicle left of its reference (merging from the left,
   ``mean d > 0``) first; the vehicle id last, so the order is always defined.
Vehicles that are not deadlocked (they already drive on their reference) rank below all deadlocked
ones and keep their speed; vehicles still breaking an earlier deadlock rank above the new ones.
A deadlocked vehicle's desired speed becomes
``v_des (1 + deadlock_gain * k)``, with ``k`` the number of lower-ranked vehicles among those it
interacts with (its neighbours whose clearance ``phi`` along its plan is below ``deadlock_margin``).
With ``deadlock_gain = 0.5`` this reproduces the paper's merge (vehicle 4: 10 -> 25 m/s, vehicle 3:
10 -> 20 m/s, vehicles 1 and 2 unchanged) and crossing (vehicle 2 speeds up, vehicle 1 keeps 10 m/s).
The original speed comes back once the vehicle is on its reference again, after which a new
deadlock can be detected and broken.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cmp_to_key

import numpy as np

from .geometry import Array


def is_deadlocked(d: Array, epsilon_1: float, epsilon_2: float) -> bool:
    """``Eq_Deadlock`` on the distances ``d`` (n,) of the last n plan points."""
    return deadlocked(np.max(d) - np.min(d), np.mean(d), epsilon_1, epsilon_2)


def deadlocked(spread: float, mean: float, epsilon_1: float, epsilon_2: float) -> bool:
    """``Eq_Deadlock`` on the ``spread`` (max - min) and ``mean`` of the distances."""
    return bool(abs(spread) <= epsilon_1 and abs(mean) >= epsilon_2)


@dataclass(frozen=True)
class Candidate:
    """A deadlocked vehicle as the priority rules see it."""

    id: str
    position: Array  # current centre [m]
    tangent: Array  # unit direction of its reference at its position
    mean_d: float  # signed mean distance of its plan's end to the reference [m]
    interacting: frozenset[str]  # neighbours with clearance below deadlock_margin


def priority_order(cands: list[Candidate], car_length: float, tie_tol: float) -> list[str]:
    """Ids of the deadlocked vehicles, highest priority first."""

    def cmp(a: Candidate, b: Candidate) -> int:
        ahead = float(np.dot(b.position - a.position, a.tangent))  # > 0: b is in front of a
        if abs(ahead) > car_length:
            return 1 if ahead > 0 else -1
        da, db = abs(a.mean_d), abs(b.mean_d)
        if abs(da - db) > tie_tol:
            return -1 if da < db else 1
        if (a.mean_d > 0) != (b.mean_d > 0):
            return -1 if a.mean_d > 0 else 1
        return -1 if a.id < b.id else (1 if a.id > b.id else 0)

    return [c.id for c in sorted(cands, key=cmp_to_key(cmp))]


def speed_factors(cands: list[Candidate], gain: float, car_length: float, tie_tol: float,
                  resolving: frozenset[str] = frozenset()) -> dict[str, float]:
    """Desired-speed multiplier of each deadlocked vehicle: ``1 + gain * k`` (see module doc).

    Vehicles in ``resolving`` are breaking an earlier deadlock with a raised speed: they keep their
    precedence, so they rank above the new candidates and are not counted as lower.
    """
    rank = {vid: r for r, vid in enumerate(priority_order(cands, car_length, tie_tol))}
    out = {}
    for c in cands:
        lower = [j for j in c.interacting
                 if j not in resolving and (j not in rank or rank[j] > rank[c.id])]
        out[c.id] = 1.0 + gain * len(lower)
    return out
