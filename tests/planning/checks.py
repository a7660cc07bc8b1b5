"""Helpers shared by the planning tests."""

import itertools

import numpy as np

from sumo_cfs.planning.geometry import rectangles_overlap, signed_distance, unit
from sumo_cfs.planning.rollout import Rollout

L, W, R = 1.9, 1.0, 3.0


def overlapping_pairs(run: Rollout) -> list[tuple[int, str, str]]:
    """(step, i, j) for every pair of footprints that overlap in an executed state."""
    out = []
    for k, states in enumerate(run.states):
        for (i, a), (j, b) in itertools.combinations(states.items(), 2):
            if rectangles_overlap(a.position, np.array(a.theta), b.position, np.array(b.theta),
                                  L, W, L, W):
                out.append((k, i, j))
    return out


def min_circle_to_rectangle(run: Rollout) -> float:
    """The smallest executed distance from a vehicle's centre to another's rectangle [m]."""
    best = np.inf
    for states in run.states:
        for a, b in itertools.permutations(states.values(), 2):
            sd, _ = signed_distance(a.position, b.position, unit(b.theta), L, W, with_grad=False)
            best = min(best, float(sd))
    return best
