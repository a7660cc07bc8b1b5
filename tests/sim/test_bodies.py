"""The own check's bodies of SUMO's vehicles: a truck's back follows the path its front drove."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sumo_cfs.sim.bodies import Bodies
from sumo_cfs.sim.sumo.sumo_api import Traffic

L = 12.0  # a truck [m]


def seen(front: tuple[float, float], back: tuple[float, float], lane: str) -> Traffic:
    """The truck as the bridge reads it from SUMO: a full-length rectangle behind its front along
    SUMO's angle, from its back to its front."""
    theta = math.atan2(front[1] - back[1], front[0] - back[0])
    return Traffic(["t"], np.array([front[0] - L / 2 * math.cos(theta)]),
                   np.array([front[1] - L / 2 * math.sin(theta)]), np.array([theta]),
                   np.array([5.0]), [lane], np.array([L]), np.array([2.5]))


def test_a_turning_truck_is_its_chord_from_back_to_front():
    """Straight for 20 m, then a right turn of radius 6 m: SUMO's back is one length back along
    the path; the own check's body runs from there to the front, not 12 m behind the front."""
    def point(s: float) -> tuple[float, float]:  # the path: east, then turning right round (20, -6)
        if s <= 20.0:
            return (s, 0.0)
        a = (s - 20.0) / 6.0
        return (20.0 + 6.0 * math.sin(a), -6.0 + 6.0 * math.cos(a))

    b = Bodies(0.1)
    for k in range(1, 70):
        s = 0.5 * k
        out = b.place(seen(point(s), point(max(s - L, 0.0)), "E_0"))
        if s < L:  # a trail shorter than the truck: as read
            assert out.length[0] == L
    back, front = point(s - L), point(s)
    chord = math.dist(back, front)
    assert chord < L - 1.5  # deep in the turn
    assert out.length[0] == pytest.approx(chord, abs=0.05)
    assert out.x[0] == pytest.approx((back[0] + front[0]) / 2, abs=0.05)
    assert out.y[0] == pytest.approx((back[1] + front[1]) / 2, abs=0.05)


def test_a_lane_change_starts_the_trail_anew():
    b = Bodies(0.1)
    for k in range(40):
        b.place(seen((float(k), 0.0), (k - L, 0.0), "E_0"))
    out = b.place(seen((40.0, 3.2), (40.0 - L, 3.2), "E_1"))  # SUMO moved it sideways in a step
    assert out.length[0] == L and out.y[0] == pytest.approx(3.2)


def test_a_vehicle_moved_back_or_far_in_one_step_starts_its_trail_anew():
    """A user's ``moveTo`` 28 m back, or a teleport ahead: the body is the full-length rectangle
    behind the new front, not a chord back to where the front was (which lies ahead of it)."""
    for jump in (-28.0, 40.0):
        b = Bodies(0.1)
        for k in range(40):  # 20 m driven east at 5 m/s: a trail longer than the truck
            b.place(seen((0.5 * k, 0.0), (0.5 * k - L, 0.0), "E_0"))
        front = (19.5 + jump, 0.0)
        out = b.place(seen(front, (front[0] - L, 0.0), "E_0"))
        assert out.length[0] == L and out.x[0] == pytest.approx(front[0] - L / 2)
