"""Safety metrics computed every step from the vehicles' footprints, independent of SUMO's check.

SUMO misses overlaps between vehicles in adjacent lanes and off the road, so the co-simulation also
tests every controlled vehicle against every vehicle within a radius with an exact oriented-rectangle
overlap test, and tracks the smallest circle-to-rectangle distance between controlled vehicles
(each planner keeps only its own circle out of the others' rectangles, so the reverse distance can
dip below ``r`` while no footprints overlap: it is reported, not hidden).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..planning.geometry import Array, rectangles_overlap, signed_distance, unit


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
    """Pairs (controlled, other) whose footprints overlap, each controlled pair once."""
    ctrl = np.flatnonzero(fp.controlled)
    if len(ctrl) == 0 or len(fp.ids) < 2:
        return []
    out = []
    for i in ctrl:
        d = np.hypot(*(fp.centres - fp.centres[i]).T)
        near = np.flatnonzero((d <= radius) & (np.arange(len(fp.ids)) != i))
        near = near[~fp.controlled[near] | (near > i)]  # a controlled pair only once
        if len(near) == 0:
            continue
        hit = rectangles_overlap(fp.centres[i], fp.theta[i], fp.centres[near], fp.theta[near],
                                 fp.half_length[i], fp.half_width[i], fp.half_length[near],
                                 fp.half_width[near])
        out += [(fp.ids[i], fp.ids[j]) for j in near[hit]]
    return out


def min_circle_to_rectangle(fp: Footprints) -> float:
    """Smallest distance [m] from a controlled vehicle's centre to another controlled rectangle."""
    ctrl = np.flatnonzero(fp.controlled)
    if len(ctrl) < 2:
        return float("inf")
    c, th = fp.centres[ctrl], fp.theta[ctrl]
    sd, _ = signed_distance(c[:, None], c[None], unit(th)[None], fp.half_length[ctrl][None],
                            fp.half_width[ctrl][None], with_grad=False)
    np.fill_diagonal(sd, np.inf)
    return float(sd.min())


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
