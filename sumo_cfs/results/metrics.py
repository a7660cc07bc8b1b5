"""Safety metrics computed every step from the vehicles' footprints, independent of SUMO's check.

SUMO misses overlaps between vehicles in adjacent lanes and off the road, so the co-simulation also
tests every controlled vehicle against every vehicle within a radius with an exact oriented-rectangle
overlap test (the pairs from a KD-tree, the tests vectorised), and tracks the smallest
circle-to-rectangle distance between controlled vehicles (each planner keeps only its own circle
out of the others' rectangles, so the reverse distance can dip below ``r`` while no footprints
overlap: it is reported, not hidden).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from ..planning.compiled.numeric import np_max, np_min
from ..planning.geometry import Array, rectangles_overlap, unit

NEAR = 12.0  # [m] beyond two half diagonals: the first, cheap search for the smallest distance
ALL_PAIRS = 20  # up to this many controlled vehicles, every pair is measured (no KD-tree)


@dataclass(frozen=True)
class Footprints:
    """Vehicles at one instant: ids, centres (N, 2), headings (N,), half-lengths and half-widths."""

    ids: list[str]
    centres: Array
    theta: Array
    half_length: Array
    half_width: Array
    controlled: Array  # (N,) bool


def overlaps(fp: Footprints, radius: float) -> list[tuple[str, str]]:
    """Pairs (controlled, other) whose footprints overlap, each controlled pair once, ordered by
    the controlled vehicle's then the other's index: the pairs within ``radius`` from one KD-tree
    query, then one separating-axis test over all of them."""
    ctrl = fp.controlled
    if not ctrl.any() or len(fp.ids) < 2:
        return []
    placed = np.flatnonzero(np.isfinite(fp.centres).all(axis=1))  # not yet placed: no pairs
    # rectangles farther apart than their half diagonals together cannot overlap
    reach = min(radius, 2 * float(np.hypot(fp.half_length, fp.half_width).max()) + 1e-6)
    pairs = placed[cKDTree(fp.centres[placed]).query_pairs(reach, output_type="ndarray")]  # i < j
    pairs = pairs[ctrl[pairs[:, 0]] | ctrl[pairs[:, 1]]]
    if not len(pairs):  # the usual case: no footprints within reach of each other
        return []
    # (controlled, other): the lower index first when both are controlled
    a = np.where(ctrl[pairs[:, 0]], pairs[:, 0], pairs[:, 1])
    b = np.where(ctrl[pairs[:, 0]], pairs[:, 1], pairs[:, 0])
    order = np.lexsort((b, a))
    a, b = a[order], b[order]
    hit = rectangles_overlap(fp.centres[a], fp.theta[a], fp.centres[b], fp.theta[b],
                             fp.half_length[a], fp.half_width[a], fp.half_length[b],
                             fp.half_width[b])
    return [(fp.ids[i], fp.ids[j]) for i, j in zip(a[hit].tolist(), b[hit].tolist(), strict=True)]


def min_circle_to_rectangle(fp: Footprints) -> float:
    """Smallest distance [m] from a controlled vehicle's centre to another controlled rectangle.

    Exact, without all N^2 pairs: a rectangle whose centre is farther than ``best`` + its half
    diagonal is farther than ``best``, so the pairs within that of each other (a KD-tree query)
    hold the minimum, for any upper bound ``best``: the closest of the pairs within a few metres,
    or else of the nearest few centres of each."""
    ctrl = np.flatnonzero(fp.controlled)
    if len(ctrl) < 2:
        return float("inf")
    c, th = fp.centres[ctrl], fp.theta[ctrl]
    if not np.isfinite(c).all():  # one not placed yet: no figure for this instant
        return float("nan")
    hl, hw = fp.half_length[ctrl], fp.half_width[ctrl]
    if len(c) <= ALL_PAIRS:  # a few vehicles: every ordered pair at once is cheaper than a tree
        return _circle_to_rectangle(c, th, hl, hw, *_ordered_pairs(len(c)))
    tree = cKDTree(c)
    # a pair farther apart than ``radius`` is farther than radius - the largest half diagonal: when
    # a pair within it is closer than that, those pairs hold the minimum (dense traffic, cheap)
    diag = float(np.hypot(hl, hw).max())
    radius = 2 * diag + NEAR
    pairs = tree.query_pairs(radius, output_type="ndarray")
    if len(pairs):
        a = np.concatenate([pairs[:, 0], pairs[:, 1]])
        b = np.concatenate([pairs[:, 1], pairs[:, 0]])
        best = _circle_to_rectangle(c, th, hl, hw, a, b)
        if best < radius - diag - 1e-6:
            return best
    _, near = tree.query(c, k=min(len(c), 5))
    a, b = np.repeat(np.arange(len(c)), near.shape[1]), near.ravel()
    a, b = a[a != b], b[a != b]
    best = _circle_to_rectangle(c, th, hl, hw, a, b)
    reach = best + diag + 1e-6
    pairs = tree.query_pairs(reach, output_type="ndarray")
    a = np.concatenate([pairs[:, 0], pairs[:, 1]])
    b = np.concatenate([pairs[:, 1], pairs[:, 0]])
    return min(best, _circle_to_rectangle(c, th, hl, hw, a, b))


@lru_cache(maxsize=64)
def _ordered_pairs(n: int) -> tuple[Array, Array]:
    """Every ordered pair (a, b), a != b, of ``n`` indices."""
    a, b = np.divmod(np.arange(n * n), n)
    off = a != b
    return a[off], b[off]


def _circle_to_rectangle(c: Array, th: Array, hl: Array, hw: Array, a: Array, b: Array) -> float:
    """The smallest signed distance from centre ``a[k]`` to rectangle ``b[k]`` over the pairs (a !=
    b; inf for none): :func:`signed_distance`'s operations per pair, compiled (its numpy columns
    are the tests' reference), the headings' unit vectors from numpy's cos and sin as there."""
    return _min_signed_distance(c, unit(th[b]), hl, hw, a, b)


@njit(cache=True)
def _min_signed_distance(c: Array, hd: Array, hl: Array, hw: Array, a: Array, b: Array) -> float:
    """``signed_distance(c[a], c[b], hd, hl[b], hw[b]).min()`` (NaN if any is NaN, inf if none)."""
    best = np.inf
    for k in range(len(a)):
        i, j = a[k], b[k]
        cos, sin = hd[k, 0], hd[k, 1]
        rx = c[i, 0] - c[j, 0]
        ry = c[i, 1] - c[j, 1]
        u = cos * rx + sin * ry
        v = cos * ry - sin * rx
        du = abs(u) - hl[j]
        dv = abs(v) - hw[j]
        ou, ov = np_max(du, 0.0), np_max(dv, 0.0)
        sd = math.sqrt(ou * ou + ov * ov) + np_min(np_max(du, dv), 0.0)
        if sd != sd:
            return np.nan
        if sd < best:
            best = sd
    return best


def consensus_rounds(reached: list[bool]) -> tuple[int, int] | None:
    """When the paper's consensus was lost and regained, from each round's consensus flag.

    Returns (the first round in which some plan does not reach its reference, i.e. the vehicles
    start to interact; the first later round in which every plan reaches it again). The consensus
    time is their difference in ``T_r``: 1 for a platoon that agrees in the round after it starts
    forming. ``(k, k)`` when no vehicle ever had to deviate (k = 0), None when consensus never
    came back.
    """
    start = next((k for k, ok in enumerate(reached) if not ok), None)
    if start is None:
        return (0, 0)
    end = next((k for k in range(start + 1, len(reached)) if reached[k]), None)
    return None if end is None else (start, end)
