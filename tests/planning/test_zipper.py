"""The junction protocol at a zipper (``planning/junction.py``): controlled vehicles take turns in
driving order, SUMO's never hold one, and the ticket distance there grows with speed."""

from __future__ import annotations

import numpy as np
import pytest

from sumo_cfs.planning.junction import TICKET_MARGIN, Claim, Movement, Tickets, behind, holds, precedes


def _moves(zipper: bool) -> dict[str, Movement]:
    a = Movement(":z_0", "z", "in_0", "out_0", (":z_0",), np.array([[0.0, 0.0], [8.0, 3.2]]),
                 np.array([1.0, 0.0]), 3.2, frozenset({":z_1"}), frozenset({":z_1"}),
                 zones={":z_1": (0.0, 8.0)}, zipper=zipper)
    b = Movement(":z_1", "z", "in_1", "out_0", (":z_1",), np.array([[0.0, 3.2], [8.0, 3.2]]),
                 np.array([1.0, 0.0]), 3.2, frozenset({":z_0"}), frozenset({":z_0"}),
                 zones={":z_0": (0.0, 8.0)}, zipper=zipper)
    return {a.key: a, b.key: b}


def test_zipper_turns_follow_driving_order_not_tickets():
    moves, tickets = _moves(True), Tickets(30.0, decel=2.0)
    far = Claim("far", ":z_0", 200.0, -205.0, 33.0)  # draws first: its reach is 282 m
    near = Claim("near", ":z_1", 100.0, -105.0, 20.0)  # draws later (110 m), drives in front
    tickets.update([far], moves)
    tickets.update([far, near], moves)
    assert tickets.of("far") < tickets.of("near")
    assert precedes(near, far, moves, tickets) and not precedes(far, near, moves, tickets)
    assert holds([far, near], moves, tickets, 5.0) == {"far": "near"}
    sumo = Claim("bg", ":z_1", 50.0, -55.0, 20.0, controlled=False)  # SUMO's: the QP handles it
    assert not precedes(sumo, far, moves, tickets)
    # elsewhere (not a zipper) the earlier ticket goes first, as before
    plain = _moves(False)
    assert precedes(far, near, plain, tickets) and not precedes(near, far, plain, tickets)


def test_ticket_reach_grows_with_speed_at_zippers_only():
    t = Tickets(30.0, decel=2.0)
    assert t.reach(33.0) == pytest.approx(33.0**2 / 4 + TICKET_MARGIN)
    assert t.reach(5.0) == 30.0 and t.reach(33.0, zipper=False) == 30.0
    assert Tickets(30.0).reach(33.0) == 30.0


def test_behind_a_zipper_foe_never_asks_more_than_comfort_braking():
    c = Claim("c", ":z_0", 60.0, -65.0, 15.0)
    ahead = Claim("o", ":z_1", 20.0, -25.0, 25.0)  # its rear 35 m ahead of c's front
    assert behind(c, ahead, 5.0, 3.0) == pytest.approx(35.0 + 25.0**2 / 10 - 2.0)
    beside = Claim("o", ":z_1", 58.0, -63.0, 15.0)
    assert behind(c, beside, 5.0, 3.0) == pytest.approx(15.0**2 / 6)
