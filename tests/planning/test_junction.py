"""The junction protocol's pure logic: conflicts from the network (the bundled all-way stop and a
netgenerate priority grid), tickets, holds, and the planning order by ticket."""

import subprocess
from dataclasses import replace

import numpy as np
import pytest

from sumo_cfs.planning.junction import (
    Claim,
    Movement,
    Tickets,
    conflict_zone,
    entered,
    holds,
    order_by_tickets,
    standoff_release,
    stop_line,
)
from sumo_cfs.scenarios.conflicts import movements
from sumo_cfs.scenarios.networks import BUNDLED_NETWORKS_DIR

NET = BUNDLED_NETWORKS_DIR / "intersection" / "intersection.net.xml"
S_STRAIGHT, E_STRAIGHT, S_RIGHT, N_STRAIGHT = ":C_7_0", ":C_4_0", ":C_6_0", ":C_1_0"


@pytest.fixture(scope="module")
def moves() -> dict[str, Movement]:
    return movements(NET)


def _grid(folder, *options: str):
    """A netgenerate 3 x 3 priority grid (100 m, one lane) in ``folder``, with ``options``."""
    net = folder / "grid.net.xml"
    subprocess.run(["netgenerate", "--grid", "--grid.number", "3", "--grid.length", "100", "-L",
                    "1", *options, "--no-turnarounds", "true", "-o", str(net)], check=True,
                   capture_output=True)
    return net


def test_bundled_conflicts_are_sumo_foes(moves):
    """Crossing straights conflict, opposite straights do not, a right turn only with the paths
    that merge into its exit; every foe is mutual (all-way stop) with a zone inside the path."""
    assert len(moves) == 12
    s = moves[S_STRAIGHT]
    assert s.incoming == "S2C_0" and s.outgoing == "C2N_0" and np.allclose(s.entry, (2, 17))
    assert E_STRAIGHT in s.foes and N_STRAIGHT not in s.foes
    assert moves[S_RIGHT].foes == {":C_10_0", ":C_2_0"}  # W straight and N left also end in C2E
    for m in moves.values():
        assert m.yields_to == m.foes  # all-way stop: every foe is mutual
        for f in m.foes:
            assert m.key in moves[f].foes
            lo, hi = m.zones[f]
            assert 0.0 <= lo < hi <= m.length + 1e-9
    # two straights cross at the middle: S straight's zone is around (2, 27), 10 m in, +-2 m
    assert s.zones[E_STRAIGHT] == pytest.approx((6.0, 14.0), abs=0.3)
    # near, for the planners only: opposite left turns (3.5 m apart), not opposite straights (4 m)
    assert moves[":C_8_0"].near == {":C_2_0", ":C_9_0"} and not moves[S_STRAIGHT].near
    # a merge's zone runs to the end of the movement
    assert moves[S_RIGHT].zones[":C_10_0"][1] == pytest.approx(moves[S_RIGHT].length)


def test_grid_priorities_and_internal_junction(tmp_path):
    """A netgenerate grid (priority junctions): a left turn from the major road runs through two
    internal lanes (an internal junction), the minor road yields to the major one, not back."""
    net = _grid(tmp_path)
    moves = {k: m for k, m in movements(net).items() if m.junction == "B1"}
    by = {(m.incoming, m.outgoing): m for m in moves.values()}
    left = by[("B2B1_0", "B1C1_0")]
    assert len(left.lanes) == 2
    minor = by[("A1B1_0", "B1C1_0")]  # west-east straight crosses the north-south major road
    major = by[("B2B1_0", "B1B0_0")]
    assert major.key in minor.foes and major.key in minor.yields_to
    assert minor.key not in major.yields_to
    assert by[("B0B1_0", "B1B2_0")].key in left.yields_to  # a left turn yields to oncoming


def test_right_of_way_among_controlled_vehicles(tmp_path):
    """On a netgenerate grid's priority junction a minor-road vehicle with the earlier ticket waits
    for a major-road one (right_of_way), which never waits for it and plans first; by tickets
    only (off) it is the other way round; a minor one that has entered holds the major one."""
    net = _grid(tmp_path)
    moves = movements(net)
    by = {(m.incoming, m.outgoing): m.key for m in moves.values() if m.junction == "B1"}
    minor = _claim("m", by[("A1B1_0", "B1C1_0")], 10.0)
    major = _claim("M", by[("B2B1_0", "B1B0_0")], 25.0)
    for right_of_way, held, order in ((True, {"m": "M"}, {"M": 0, "m": 1}),
                                      (False, {"M": "m"}, {"m": 0, "M": 1})):
        t = Tickets(30.0, right_of_way)
        t.update([minor], moves)
        t.update([minor, major], moves)  # the minor vehicle drew first
        assert t.of("m") < t.of("M")
        assert holds([minor, major], moves, t, 5.0) == held and t.ranks() == order
    inside = Claim("m", minor.movement, -2.0, -3.0, 5.0)
    assert holds([inside, major], moves, t, 5.0) == {"M": "m"}
    t = Tickets(30.0, True)
    t.update([minor, major], moves)
    assert holds([inside, major], moves, t, 5.0) == {"M": "m"}


def test_a_held_vehicle_at_its_line_has_not_entered(tmp_path):
    """A minor-road car held for a major-road one brakes to its entry; its front there, a hair
    past it (the QP's tolerance), is still at its line: it stays held and takes no precedence, so
    the major-road car is not held for it. Past :data:`ENTER_TOL` it has entered and goes first."""
    net = _grid(tmp_path)
    moves = movements(net)
    by = {(m.incoming, m.outgoing): m.key for m in moves.values() if m.junction == "B1"}
    minor = _claim("m", by[("A1B1_0", "B1C1_0")], 10.0)
    major = _claim("M", by[("B2B1_0", "B1B0_0")], 15.0, v=10.0)
    t = Tickets(30.0, True)
    t.update([minor], moves)
    t.update([minor, major], moves)
    assert holds([minor, major], moves, t, 5.0) == {"m": "M"}
    for d in (0.0, -1e-9, -0.09):
        at_line = replace(minor, d=d, s_rear=d - 3.8, v=0.0)
        assert not entered(at_line)
        assert holds([at_line, major], moves, t, 5.0, before=frozenset({"m"})) == {"m": "M"}, d
    past = replace(minor, d=-0.2, s_rear=-4.0, v=0.0)
    assert entered(past) and holds([past, major], moves, t, 5.0) == {"M": "m"}
    assert entered(Claim("s", minor.movement, 0.0, -4.0, 0.0, controlled=False))  # SUMO's: at it


def test_a_sumo_driver_leaving_a_roundabout_holds_one_entering_beside_its_exit(tmp_path):
    """The foreign roundabout (netconvert): entering (minor) and leaving the ring (major) are no
    foes in SUMO's rows but near (a truck's body sweeps across the entry). With ``sumo_near`` a
    SUMO driver approaching the exit holds a controlled car about to enter, not without it; a
    SUMO driver approaching the entry beside a controlled one leaving holds nobody (the ring goes
    first), nor does a controlled one approaching the exit (planners see each other)."""
    from sumo_cfs.scenarios import foreign

    moves = movements(foreign.build_net("roundabout", tmp_path))
    by = {(m.incoming, m.outgoing): m.key for m in moves.values() if m.junction == "rN"}
    enter, leave = by[("inN_0", "ringNW_0")], by[("ringEN_0", "outN_0")]
    assert leave in moves[enter].near and leave not in moves[enter].foes
    assert not moves[leave].yields_to and moves[enter].yields_to
    car = _claim("c", enter, 17.8, v=11.3)
    t = Tickets(30.0, True)
    t.update([car], moves)
    truck = Claim("t1", leave, 9.4, -21.4, 7.3, controlled=False)
    assert holds([car, truck], moves, t, 5.0, sumo_near=True) == {"c": "t1"}
    assert holds([car, truck], moves, t, 5.0) == {}
    ours_leaving = _claim("c2", leave, 10.0, v=7.0)
    sumo_entering = Claim("s", enter, 5.0, -10.0, 5.0, controlled=False)
    t.update([car, ours_leaving], moves)
    assert holds([ours_leaving, sumo_entering], moves, t, 5.0, sumo_near=True) == {}
    ctl_truck = replace(truck, controlled=True)
    assert "c" not in holds([car, ctl_truck], moves, t, 5.0, sumo_near=True)


def test_signalised_junction_only_permissive_turns_yield(tmp_path):
    """At a traffic light a left turn (minor green) waits for an open oncoming straight, not for
    one at red, not while its own link is red, and a crossing straight (kept apart by the phases)
    holds nobody unless it is inside the junction."""
    net = _grid(tmp_path, "--default-junction-type", "traffic_light")
    moves = movements(net)
    by = {(m.incoming, m.outgoing): m.key for m in moves.values() if m.junction == "B1"}
    left, oncoming = by[("B2B1_0", "B1C1_0")], by[("B0B1_0", "B1B2_0")]
    crossing = by[("A1B1_0", "B1C1_0")]
    assert moves[left].signalised and oncoming in moves[left].yields_to
    assert crossing in moves[left].foes
    t = Tickets(30.0, True)
    me = _claim("c", left, 5.0, v=3.0)
    t.update([me], moves)
    sumo = Claim("s", oncoming, 20.0, -25.0, 10.0, controlled=False)
    assert holds([me, sumo], moves, t, 5.0) == {"c": "s"}
    red = Claim("s", oncoming, 20.0, -25.0, 10.0, controlled=False, open=False)
    mine_red = Claim("c", left, 5.0, -9.0, 3.0, open=False)
    cross = Claim("x", crossing, 10.0, -15.0, 10.0, controlled=False)
    for claims in ([me, red], [mine_red, sumo], [me, cross]):
        assert holds(claims, moves, t, 5.0) == {}
    inside = Claim("x", crossing, -1.0, 0.0, 5.0, controlled=False)
    assert holds([me, inside], moves, t, 5.0) == {"c": "x"}


def test_conflict_zone_geometry():
    a = np.array([[0.0, -10.0], [0.0, 10.0]])
    b = np.array([[-10.0, 0.0], [10.0, 0.0]])
    assert conflict_zone(a, b, 2.0) == pytest.approx((8.0, 12.0), abs=0.3)
    assert conflict_zone(a, b + [0.0, 50.0], 2.0) is None


def _claim(vid, move, d, v=5.0, **kw):
    return Claim(vid, move, d, -d - 4.0 if d > 0 else kw.pop("s_rear"), v, **kw)


def test_tickets_first_come_ties_by_distance_then_id(moves):
    t = Tickets(30.0)
    t.update([_claim("b", S_STRAIGHT, 20.0), _claim("a", E_STRAIGHT, 20.0),
              _claim("c", N_STRAIGHT, 10.0), _claim("far", S_RIGHT, 31.0)], moves)
    assert [t.of(v) for v in "cab"] == [0, 1, 2] and t.of("far") is None
    # fixed: a nearer newcomer draws a later ticket; leaving the movement returns it
    t.update([_claim("far", S_RIGHT, 1.0), _claim("c", N_STRAIGHT, -1.0, s_rear=17.0),
              _claim("a", E_STRAIGHT, 5.0), _claim("b", S_STRAIGHT, 5.0)], moves)
    assert t.of("far") == 3 and t.of("c") is None and t.of("a") == 1
    t.update([_claim("a", E_STRAIGHT, 5.0)], moves)  # the others left the protocol
    assert t.of("b") is None and t.of("a") == 1


def test_tickets_only_at_the_head_of_a_queue(moves):
    """A vehicle queued behind another before the entry draws no ticket; it does once it heads
    its lane, after a vehicle that arrived at another line meanwhile."""
    t = Tickets(30.0)
    t.update([_claim("q", S_STRAIGHT, 20.0, first=False)], moves)
    assert t.of("q") is None
    t.update([_claim("q", S_STRAIGHT, 20.0, first=False), _claim("e", E_STRAIGHT, 25.0)], moves)
    t.update([_claim("q", S_STRAIGHT, 8.0), _claim("e", E_STRAIGHT, 5.0)], moves)
    assert t.of("e") == 0 and t.of("q") == 1


def test_holds_earlier_ticket_until_cleared(moves):
    """The later ticket waits while the earlier one (crossing) has not cleared its zone; a
    vehicle that cannot stop, or is inside, is never held; non-conflicting paths never wait."""
    t = Tickets(30.0)
    first, second = _claim("a", S_STRAIGHT, 10.0), _claim("b", E_STRAIGHT, 12.0)
    t.update([first, second], moves)
    assert holds([first, second], moves, t, 5.0) == {"b": "a"}
    inside = Claim("a", S_STRAIGHT, -5.0, 10.0, 5.0)  # rear 10 m in: zone (6, 14) not cleared
    assert holds([inside, second], moves, t, 5.0) == {"b": "a"}
    cleared = Claim("a", S_STRAIGHT, -12.0, 14.5, 5.0)
    assert holds([cleared, second], moves, t, 5.0) == {}
    fast = _claim("b", E_STRAIGHT, 12.0, v=12.0)  # needs 14.4 m at 5 m/s^2
    assert holds([first, fast], moves, t, 5.0) == {}
    opposite = _claim("b", N_STRAIGHT, 12.0)
    assert holds([first, opposite], moves, t, 5.0) == {}
    s_left, n_left = _claim("a", ":C_8_0", 10.0), _claim("b", ":C_2_0", 12.0)  # near, not foes
    assert holds([s_left, n_left], moves, t, 5.0) == {"b": "a"}
    sumo_left = Claim("a", ":C_8_0", 0.5, -4.3, 0.0, waiting=9.0, controlled=False)
    assert holds([sumo_left, n_left], moves, t, 5.0) == {}  # SUMO's drivers pass each other
    # a SUMO driver inside a near movement holds with sumo_near, until its rear has left the zone
    s_right = _claim("b", ":C_6_0", 3.0)
    t.update([s_right], moves)
    e_left = Claim("s", ":C_5_0", -2.0, 2.0, 3.0, controlled=False)  # zone (3.7, 11.8)
    assert holds([s_right, e_left], moves, t, 5.0) == {}
    assert holds([s_right, e_left], moves, t, 5.0, sumo_near=True) == {"b": "s"}
    e_left_out = Claim("s", ":C_5_0", -14.0, 12.0, 3.0, controlled=False)
    assert holds([s_right, e_left_out], moves, t, 5.0, sumo_near=True) == {}
    e_left_before = Claim("s", ":C_5_0", 2.0, -6.5, 3.0, controlled=False)  # not entered
    assert holds([s_right, e_left_before], moves, t, 5.0, sumo_near=True) == {}


def test_holds_sumo_vehicles_as_sumo_orders_them(moves):
    """A SUMO vehicle inside holds; at the all-way stop one standing at its line holds only if it
    waited longer (SUMO's rule), one still moving, or at red, never does."""
    t = Tickets(30.0)
    me = Claim("c", S_STRAIGHT, 3.0, -7.0, 0.0, waiting=4.0)
    t.update([me], moves)
    inside = Claim("s", E_STRAIGHT, -1.0, 1.0, 2.0, controlled=False)
    assert holds([me, inside], moves, t, 5.0) == {"c": "s"}
    longer = Claim("s", E_STRAIGHT, 0.5, -5.0, 0.0, waiting=6.0, controlled=False)
    assert holds([me, longer], moves, t, 5.0) == {"c": "s"}
    shorter = Claim("s", E_STRAIGHT, 0.5, -5.0, 0.0, waiting=2.0, controlled=False)
    moving = Claim("s", E_STRAIGHT, 10.0, -15.0, 8.0, controlled=False)
    red = Claim("s", E_STRAIGHT, 0.5, -5.0, 0.0, waiting=6.0, controlled=False, open=False)
    for other in (shorter, moving, red):
        assert holds([me, other], moves, t, 5.0) == {}
    # one starting off its line (moving, its waiting time back at 0) is going in: it holds
    starting = Claim("s", E_STRAIGHT, 0.05, -4.45, 0.4, waiting=0.0, controlled=False)
    assert holds([me, starting], moves, t, 5.0) == {"c": "s"}


def test_stop_line_and_order(moves):
    line = stop_line(moves[S_STRAIGHT], 1.9)
    assert np.allclose(line.point, (2.0, 15.1)) and np.allclose(line.normal, (0.0, 1.0))
    assert order_by_tickets(["x", "b", "y", "a"], {"a": 0, "b": 3}) == ["x", "a", "y", "b"]
    assert order_by_tickets(["x", "y"], {}) == ["x", "y"]




def test_a_hold_stays_on_whatever_the_speed(moves):
    """A plan can jump from standing to 8 m/s at the line: a vehicle held the step before stays
    held although it could no longer stop at 5 m/s^2; one not held before is committed."""
    t = Tickets(30.0)
    first, jumped = _claim("a", S_STRAIGHT, 10.0), _claim("b", E_STRAIGHT, 2.0, v=8.0)
    t.update([first], moves)
    t.update([first, jumped], moves)
    assert holds([first, jumped], moves, t, 5.0) == {}
    assert holds([first, jumped], moves, t, 5.0, before=frozenset({"b"})) == {"b": "a"}


def test_a_queued_vehicle_is_held_with_hold_queued(moves):
    """The lock at 600 veh/h, 50 %, seed 2: a controlled left-turner queued behind a controlled
    leader at its line (no ticket) followed the leader from standing to 8 m/s in one round while
    a SUMO driver was inside a foe movement, and was committed. With ``hold_queued`` it is held
    by that SUMO driver, not by one at its line nor by a controlled ticket holder (they wait for
    it once it has entered); it holds nobody (no ticket); beyond the ticket distance, or without
    the switch, it is not held."""
    t = Tickets(30.0)
    e_left = ":C_5_0"  # E2C's left turn, crossing W2C's straight (:C_10_0)
    leader = Claim("l", E_STRAIGHT, 0.5, -4.3, 0.0, waiting=3.0)
    follower = Claim("f", e_left, 4.7, -8.5, 0.0, waiting=3.0, first=False)
    t.update([leader, follower], moves)
    assert t.of("l") == 0 and t.of("f") is None
    w_straight = Claim("s", ":C_10_0", -1.0, -4.2, 1.0, controlled=False)
    claims = [leader, follower, w_straight]
    assert holds(claims, moves, t, 5.0, hold_queued=True) == {"f": "s"}
    assert holds(claims, moves, t, 5.0) == {}
    at_line = Claim("s", ":C_10_0", 0.5, -5.5, 0.0, waiting=9.0, controlled=False)  # waited longer
    assert holds([follower, at_line], moves, t, 5.0, hold_queued=True) == {}
    head = Claim("h", e_left, 0.5, -4.3, 0.0, waiting=3.0)  # at the head of its lane: it waits
    t.update([head], moves)
    assert holds([head, at_line], moves, t, 5.0, hold_queued=True) == {"h": "s"}
    far = replace(follower, d=35.0, s_rear=-38.8)
    assert holds([leader, far, w_straight], moves, t, 5.0, hold_queued=True) == {}
    n_straight = _claim("n", N_STRAIGHT, 3.0)  # crosses E's left turn, ticket 1
    t.update([leader, follower, n_straight], moves)
    assert holds([leader, follower, n_straight], moves, t, 5.0, hold_queued=True) == {"n": "l"}
    n_sumo = Claim("n2", N_STRAIGHT, -1.0, 2.0, 3.0, controlled=False)  # crosses both: inside
    assert holds([leader, follower, n_sumo], moves, t, 5.0,
                 hold_queued=True) == {"l": "n2", "f": "n2"}
    s_sumo = Claim("s2", ":C_0_0", -1.0, 2.0, 3.0, controlled=False)  # N right: the leader's foe
    assert holds([leader, follower, s_sumo], moves, t, 5.0, hold_queued=True) == {"l": "s2"}


def test_standoff_releases_the_earliest_ticket_from_sumo_holds(moves):
    """Two controlled vehicles stand at their lines, the earlier ticket waiting for a SUMO driver
    at its line (who waits for them): the release goes to the earlier ticket, which then waits
    for no SUMO vehicle outside the junction, but still for one inside."""
    t = Tickets(30.0)
    a = Claim("a", S_STRAIGHT, 0.5, -4.3, 0.0, waiting=3.0)
    b = Claim("b", E_STRAIGHT, 0.5, -4.3, 0.0, waiting=5.0)
    t.update([a], moves)
    t.update([a, b], moves)
    sumo = Claim("s", ":C_10_0", 0.5, -5.0, 0.0, waiting=9.0, controlled=False)  # W straight
    held = holds([a, b, sumo], moves, t, 5.0)
    assert held == {"a": "s", "b": "a"}
    assert standoff_release([a, b, sumo], moves, t, held, "C") == "a"
    assert standoff_release([a, b, sumo], moves, t, {}, "C") is None
    assert holds([a, b, sumo], moves, t, 5.0, released=frozenset({"a"})) == {"b": "a"}
    inside = Claim("s", ":C_10_0", -1.0, 1.0, 2.0, controlled=False)
    assert holds([a, b, inside], moves, t, 5.0, released=frozenset({"a"}))["a"] == "s"
