"""A junction protocol among the vehicles that plan: tickets, conflicts, and who must wait.

Pure logic (no SUMO): ``scenarios/conflicts.py`` reads the movements and their foes from the
network, ``sim/junction_reader.py`` says each step where every vehicle is, and this module decides.

- A **movement** is one connection through a junction: its internal lanes' centreline, the
  junction entry (the end of its incoming lane) and the unit normal there. Two movements
  **conflict** when the junction's ``<request foes=...>`` row says so (SUMO's own right-of-way
  data: crossing and merging paths). Among controlled vehicles two movements that are not foes
  also conflict when they are **near**: their centrelines come within :data:`NEAR_DISTANCE`
  (opposite left turns 3.5 m apart in the bundled all-way stop: the planners' rectangles, headed
  along their plans, could not pass each other there and locked; parallel paths 4 m apart pass).
  Paths **side by side** are not near (:mod:`.side_by_side`): where they come that close, they
  run so nearly parallel, so far apart, that two cars on them pass each other (neighbouring
  lanes through a junction, 3.2 m apart: a ramp's lane beside the main line's).
  The **conflict zone** of a movement against a foe is the
  stretch of its centreline within half the sum of both lanes' widths of the foe's centreline
  (a merge's zone runs to the movement's end).
- A controlled vehicle draws a **ticket** (a number, first come first served; vehicles drawing in
  the same step by distance, then id) when its front bumper comes within ``ticket_distance`` of its
  movement's entry with no vehicle ahead of it before the entry (a ticket drawn in a queue made
  the vehicles at the other lines wait for one stuck behind SUMO's: 6 s at 600 veh/h); it keeps
  it until its rear has left the movement.
- A controlled vehicle that has not entered is **held** (a stop line at its entry) while a
  conflicting vehicle with precedence has not cleared its conflict zone (its rear past the zone's
  end). Among controlled vehicles precedence is the earlier ticket, so the vehicle with the
  earliest ticket is never held by another controlled one and no cycle of waits can form. With
  ``right_of_way`` a ticket on a **major** movement (one that yields to none of its foes: a
  roundabout's ring, a priority road) goes before every ticket on a minor one, then ticket order
  (a total order, so still no cycle); one that has entered goes before any that has not.
  SUMO's drivers have precedence as SUMO's own junction model gives it to them, mirrored here so
  that no side waits for the other (measured, see ``sim/junction_reader.py``): a SUMO vehicle already
  inside; one approaching on a link with right of way over the controlled one's; at an all-way
  stop (mutual foes) one standing at its line that has waited longer than the controlled vehicle
  (SUMO's all-way stop lets the longer wait go and ignores a foe that is still moving), or moving
  at its line (starting in: its waiting time is back at 0 then); at a
  zipper none (see :func:`_zipper_first`; controlled vehicles there go in the order they drive).
- With ``hold_queued`` a controlled vehicle queued behind another within the ticket distance
  (no ticket yet) is held too, by a conflicting SUMO vehicle inside: its line at the entry caps
  its speed if its leader goes in the same round.
- At a **signalised** junction the phases keep most foes apart: there a movement waits only
  while its link is open, for an open foe whose link has right of way over it (a permissive
  left turn on minor green for oncoming traffic) or for any foe inside.
- With a ticket ``decel`` the ticket distance at a zipper grows with speed: at least
  ``v^2 / (2 decel)`` plus :data:`TICKET_MARGIN`, so a vehicle at motorway speed draws (and SUMO's
  drivers claim) early enough to adjust.
- A hold switches on only if the vehicle can still stop before the line at ``a_brake`` (as at a
  red light); a vehicle that cannot, or whose front is past the entry, is committed and goes. A
  hold, once on, stays on until its reason is gone (the row is hard and the fallback brakes to
  the line).
- A **standoff** (nobody inside a junction or moving at its lines for a while, a controlled
  vehicle held there: SUMO's drivers and ours waiting for each other, measured) releases the
  held controlled vehicle with the earliest ticket from the SUMO vehicles that have not entered.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .geometry import Array
from .reference import Path as RefPath
from .stopline import StopLine, can_stop

NEAR_DISTANCE = 3.6  # see the module doc: two 2 m wide cars, 0.4 m apart, plus 1.2 m [m]
STANDING = 0.1  # a vehicle slower than this is standing (SUMO's halting speed) [m/s]
AT_LINE = 2.0  # a standing SUMO vehicle whose front is this close to its line waits there [m]
TICKET_MARGIN = 10.0  # added to the braking distance of the speed-dependent ticket distance [m]
ENTER_TOL = 0.1  # a controlled front at most this far past its entry is still at its line [m]


@dataclass(eq=False)
class Movement:
    """One connection through a junction (see the module doc). ``key``: its first internal lane."""

    key: str
    junction: str
    incoming: str  # incoming lane id
    outgoing: str  # outgoing lane id
    lanes: tuple[str, ...]  # its internal lanes in order
    path: Array  # (N, 2) centreline through the junction [m]
    normal: Array  # unit direction of travel at the entry (the incoming lane's last segment)
    width: float  # lane width [m]
    foes: frozenset[str] = frozenset()
    yields_to: frozenset[str] = frozenset()  # foes whose link has right of way over this one
    near: frozenset[str] = frozenset()  # not foes, but too close for two planners' footprints
    zones: dict[str, tuple[float, float]] = field(default_factory=dict)  # along path [m]
    signalised: bool = False  # at a traffic light: only yielding while open counts (see precedes)
    zipper: bool = False  # at a zipper junction (mutual foes take turns by arrival)

    @property
    def entry(self) -> Array:
        return self.path[0]

    @cached_property
    def length(self) -> float:
        """Its centreline's length [m] (read every step: computed once)."""
        return float(np.sum(np.hypot(*np.diff(self.path, axis=0).T)))


def conflict_zone(a: Array, b: Array, half_widths: float, step: float = 0.25) -> tuple[float, float] | None:
    """The arc-length range along polyline ``a`` (N, 2) whose points are within ``half_widths`` of
    polyline ``b`` (M, 2), sampled every ``step`` [m]; None if they never come that close (at
    once when their bounding boxes are further apart than that: a third of a grid's pairs)."""
    gap = np.maximum(np.maximum(a.min(axis=0) - b.max(axis=0), b.min(axis=0) - a.max(axis=0)), 0.0)
    if float(np.hypot(*gap)) > half_widths + 1e-6:
        return None
    seg = np.diff(a, axis=0)
    lengths = np.hypot(*seg.T)
    s_pts = np.concatenate([[0.0], np.cumsum(lengths)])
    s = np.linspace(0.0, s_pts[-1], max(2, int(np.ceil(s_pts[-1] / step)) + 1))
    pts = np.column_stack([np.interp(s, s_pts, a[:, 0]), np.interp(s, s_pts, a[:, 1])])
    near = _distance_to_polyline(pts, b) <= half_widths
    if not near.any():
        return None
    idx = np.flatnonzero(near)
    return float(s[idx[0]]), float(s[idx[-1]])


def _distance_to_polyline(pts: Array, poly: Array) -> Array:
    """Distance of each point (K, 2) to the polyline (M, 2)."""
    p0, p1 = poly[:-1], poly[1:]
    d = p1 - p0
    l2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
    rel = pts[:, None, :] - p0[None]
    u = np.clip(np.einsum("kij,ij->ki", rel, d) / l2, 0.0, 1.0)
    closest = p0[None] + u[..., None] * d[None]
    return np.min(np.hypot(*(pts[:, None, :] - closest).transpose(2, 0, 1)), axis=1)


@dataclass(frozen=True)
class Claim:
    """A vehicle on its way through a movement, as the protocol sees it this step.

    ``d``: its front bumper's distance to the entry along its path [m] (<= 0: at or past it, see
    :func:`entered`);
    ``s_rear``: its rear's progress along the movement from the entry [m]; ``v`` [m/s];
    ``waiting``: SUMO's waiting time [s]; ``controlled``: planned by us; ``open``: (SUMO's)
    its link is not red; ``first``: no vehicle ahead of it before the entry (it heads its
    lane's queue); ``corners``: a SUMO vehicle's footprint corners once inside [m]."""

    vid: str
    movement: str
    d: float
    s_rear: float
    v: float
    waiting: float = 0.0
    controlled: bool = True
    open: bool = True
    first: bool = True
    corners: tuple[tuple[float, float], ...] = ()


class Tickets:
    """First-come-first-served tickets for the controlled vehicles (see the module doc)."""

    def __init__(self, distance: float, right_of_way: bool = False,
                 decel: float | None = None) -> None:
        self.distance, self.right_of_way, self.decel = distance, right_of_way, decel
        self.held_by: dict[str, tuple[int, str]] = {}  # vid -> (ticket, movement)
        self._minor: dict[str, bool] = {}  # vid -> its ticket's movement yields to a foe
        self._next = 0

    def reach(self, v: float, zipper: bool = True) -> float:
        """How far before its entry a vehicle at ``v`` [m/s] draws a ticket (or claims) [m]: with
        ``decel``, speed-dependent at a ``zipper``, else ``distance``."""
        if self.decel is None or not zipper:
            return self.distance
        return max(self.distance, v * v / (2.0 * self.decel) + TICKET_MARGIN)

    def update(self, claims: list[Claim], movements: dict[str, Movement]) -> None:
        """Draw tickets for controlled vehicles that came within range; drop those whose rear has
        left their movement, that left the protocol, or whose movement changed (a new junction
        draws anew)."""
        mine = {c.vid: c for c in claims if c.controlled}
        for vid, (_, move) in list(self.held_by.items()):
            c = mine.get(vid)
            if c is None or c.movement != move or c.s_rear > movements[move].length:
                del self.held_by[vid]
                del self._minor[vid]
        new = sorted((c for c in mine.values() if c.vid not in self.held_by
                      and c.first and c.d <= self.reach(c.v, movements[c.movement].zipper)
                      and c.s_rear <= movements[c.movement].length),
                     key=lambda c: (c.d, c.vid))
        for c in new:
            self.held_by[c.vid] = (self._next, c.movement)
            self._minor[c.vid] = bool(movements[c.movement].yields_to)
            self._next += 1

    def of(self, vid: str) -> int | None:
        held = self.held_by.get(vid)
        return None if held is None else held[0]

    def rank(self, vid: str) -> tuple[bool, int]:
        """The precedence of a ticket holder, smaller first: its ticket, after every major
        movement's ticket with ``right_of_way``."""
        return (self.right_of_way and self._minor[vid], self.held_by[vid][0])

    def ranks(self) -> dict[str, int]:
        """Every holder's place in precedence order (the planning order)."""
        return {vid: k for k, vid in enumerate(sorted(self.held_by, key=self.rank))}


def entered(c: Claim) -> bool:
    """Whether ``c`` is inside its movement: a SUMO vehicle whose front is at or past the entry, a
    controlled one whose front is more than :data:`ENTER_TOL` past it. A held vehicle's stop row
    holds its front at the entry only to the solver's and the tracking's tolerance: on a
    netgenerate grid a minor-road car held for a major-road one crept to 1e-9 m past its entry,
    counted as entered, took precedence, went, and was hit by the major-road car, by then too
    close to stop (``bench sim``'s grid case, 250 + 500 vehicles)."""
    return c.d < -ENTER_TOL if c.controlled else c.d <= 0.0


def _cleared(o: Claim, movements: dict[str, Movement], foe: str) -> bool:
    """Whether ``o``'s rear is past the end of its conflict zone against movement ``foe``."""
    zone = movements[o.movement].zones.get(foe)
    return zone is None or o.s_rear > zone[1]


def _zipper_first(o: Claim, c: Claim, tickets: Tickets) -> bool:
    """At a zipper the controlled vehicles take turns in the order they drive (the front nearer
    the entry first; equal: the earlier ticket), whatever the tickets, which a fast vehicle draws
    long before a slow one. SUMO's drivers never hold a controlled vehicle here: one ahead of it
    enters its QP on the merged lane instead (``sim/merge_reader.py``), which keeps a time gap behind
    it rather than a stop line."""
    if not o.controlled:
        return False
    if o.d != c.d:
        return o.d < c.d
    to, tc = tickets.of(o.vid), tickets.of(c.vid)
    return to is not None and (tc is None or to < tc)


def _major_near(o: Claim, c: Claim, movements: dict[str, Movement]) -> bool:
    """Whether ``o``'s movement yields to no foe (a roundabout's ring, a priority road) and
    ``c``'s yields to one (it enters from a minor road): with ``sumo_near``, then, a SUMO driver
    on it approaching a movement near ``c``'s holds ``c`` (a 12 m truck leaving a roundabout swept
    across the entry beside its exit, where a controlled car entered: not foes in SUMO's rows,
    ``bench networks --network roundabout``, 50 %)."""
    return not movements[o.movement].yields_to and bool(movements[c.movement].yields_to)


def behind(c: Claim, o: Claim, a_brake: float, b_comfort: float) -> float:
    """How far the front of ``c`` may go behind ``o``, whose movement merges with its own (a
    zipper): ``o``'s rear (``o.s_rear`` past its own entry, so ``c.d + o.s_rear`` ahead of
    ``c``'s front), plus where ``o`` can stop at the earliest (``a_brake``), less ``AT_LINE``;
    never nearer than ``c`` stops at ``b_comfort``."""
    line = c.d + o.s_rear + o.v * o.v / (2 * a_brake) - AT_LINE
    return max(line, c.v * c.v / (2 * b_comfort))


def _waits_inside(o: Claim, c: Claim, movements: dict[str, Movement]) -> bool:
    """Whether SUMO's ``o``, inside, stands wholly beside ``c``'s movement (every corner on one
    side of its centreline, outside its lane), whose link has right of way over its own: it waits
    there for ``c`` (a left turn at its internal stop, yielding to oncoming traffic, waited for a
    car that waited for it: ``bench networks --network spider``)."""
    mine, theirs = movements[c.movement], movements[o.movement]
    if o.v >= STANDING or not o.corners or c.movement not in theirs.yields_to \
            or o.movement in mine.yields_to:
        return False
    off = RefPath(mine.path, extend=False).project(np.array(o.corners))[1]
    return bool(np.all(off > mine.width / 2) or np.all(off < -mine.width / 2))


def precedes(o: Claim, c: Claim, movements: dict[str, Movement], tickets: Tickets,
             waiting_inside: bool = False) -> bool:
    """Whether vehicle ``o`` goes before the controlled vehicle ``c`` (their movements conflict).
    At a zipper the order they drive (:func:`_zipper_first`). At a signalised junction only a
    vehicle inside, or one whose open link has right of way over ``c``'s (a permissive left turn
    yields to oncoming traffic on green), goes first; a red link, or ``c``'s own red, is the
    signal's business. With ``waiting_inside`` a SUMO vehicle inside that waits for ``c``
    (:func:`_waits_inside`; a permissive left turn on green too) does not."""
    mine, theirs = movements[c.movement], movements[o.movement]
    if mine.zipper and theirs.zipper:
        return _zipper_first(o, c, tickets)
    if mine.signalised:
        if not c.open or not o.open:
            return False
        if entered(o):
            return not (waiting_inside and _waits_inside(o, c, movements))
        return o.d <= tickets.reach(o.v, theirs.zipper) and o.movement in mine.yields_to \
            and c.movement not in theirs.yields_to
    if o.controlled:
        if tickets.of(o.vid) is None:
            return False
        if tickets.of(c.vid) is None:
            return True
        if tickets.right_of_way and entered(o):
            return True  # it has entered
        return tickets.rank(o.vid) < tickets.rank(c.vid)
    if entered(o):  # SUMO's vehicle is inside
        return not (waiting_inside and _waits_inside(o, c, movements))
    if not o.open or o.d > tickets.reach(o.v, movements[o.movement].zipper):
        return False
    if o.movement not in mine.foes:  # near, not SUMO's foe: a major road's driver will not yield
        return _major_near(o, c, movements)
    if o.movement in mine.yields_to and c.movement not in theirs.yields_to:
        return True  # its link has right of way over ours: SUMO's driver will not yield
    if c.movement in theirs.yields_to and o.movement not in mine.yields_to:
        return False  # ours has right of way: SUMO's driver yields to our registered approach
    # mutual (all-way stop): SUMO lets the longer wait go, and ignores a foe still moving; one
    # moving at its line is starting in (its waiting time restarts at 0 then: seen at 600 veh/h,
    # 50 %, seed 1, where the released controlled car committed itself and was run into)
    return o.d < AT_LINE and (o.v >= STANDING or o.waiting > c.waiting)


def queued(c: Claim, m: Movement, tickets: Tickets) -> bool:
    """Whether the controlled ``c`` waits in a queue for movement ``m``: within the ticket
    distance of its entry behind a vehicle that has not entered (no ticket yet), not at a zipper
    (there the merge's own turn-taking orders it)."""
    return c.controlled and not c.first and not m.zipper and 0.0 < c.d <= tickets.reach(c.v, False)


def holds(claims: list[Claim], movements: dict[str, Movement], tickets: Tickets,
          a_brake: float, released: frozenset[str] = frozenset(),
          before: frozenset[str] = frozenset(), hold_queued: bool = False,
          sumo_near: bool = False, waiting_inside: bool = False) -> dict[str, str]:
    """The controlled vehicles that must wait at their entry this step: {vid: the vehicle it
    waits for}. The ``released`` ones (a standoff, :func:`standoff_release`) wait for no SUMO
    vehicle that has not entered. A vehicle held the step ``before`` stays held whatever its
    speed (the paper's QP has no velocity state, so a plan can jump from standing to 8 m/s at
    its line and would thus commit itself). With ``hold_queued`` a :func:`queued` vehicle (no
    ticket) is held as well, by SUMO's drivers inside only: unheld, it could follow its leader
    into the junction before its ticket came, and SUMO's driver, once inside, does not yield to a
    vehicle entering after it. With ``sumo_near`` a SUMO driver inside a **near** movement holds
    too, as a foe would, and so does one approaching on a major near movement while ``c``'s is
    minor (:func:`_major_near`). The measurements behind both rules are in docs/extensions.md.
    ``waiting_inside``: see :func:`precedes`."""
    out: dict[str, str] = {}
    for c in claims:
        if not c.controlled or entered(c) \
                or (c.vid not in before and not can_stop(c.v, c.d, a_brake)):
            continue
        mine = movements[c.movement]
        ticketed = tickets.of(c.vid) is not None
        if not ticketed and not (hold_queued and queued(c, mine, tickets)):
            continue
        for o in claims:
            # near: a planner's, or with sumo_near a SUMO driver's (inside: it does not steer
            # round one stopped in its path; approaching on a major movement: it does not yield;
            # precedes decides which)
            near = o.movement in mine.near and (o.controlled or sumo_near)
            if o.vid == c.vid or (o.movement not in mine.foes and not near) \
                    or (c.vid in released and not o.controlled and not entered(o)) \
                    or (not ticketed and (o.controlled or not entered(o))):
                continue
            if not _cleared(o, movements, c.movement) \
                    and precedes(o, c, movements, tickets, waiting_inside):
                out[c.vid] = o.vid
                break
    return out


def at_line(c: Claim) -> bool:
    """Whether ``c`` stands at its line (not yet entered)."""
    return not entered(c) and c.d < AT_LINE and c.v < STANDING


def standoff_release(claims: list[Claim], movements: dict[str, Movement], tickets: Tickets,
                     held: dict[str, str], junction: str) -> str | None:
    """In a standoff at ``junction`` (see the module doc), the controlled vehicle to release: of
    those standing held at their line, the one with the earliest ticket (no controlled vehicle
    precedes it, so it waits for SUMO's only); None if there is none."""
    waiting = [c for c in claims if c.controlled and c.vid in held and at_line(c)
               and movements[c.movement].junction == junction and tickets.of(c.vid) is not None]
    if not waiting:
        return None
    return min(waiting, key=lambda c: tickets.of(c.vid) or 0).vid


def stop_line(m: Movement, half_length: float) -> StopLine:
    """The stop line of a held vehicle: its centre stops half its length before the entry."""
    return StopLine(m.entry - half_length * m.normal, m.normal)


def order_by_tickets(order: list[str], tickets: dict[str, int]) -> list[str]:
    """``order`` with the ticket holders, in the places they occupy, sorted by ticket; the
    others keep their places."""
    slots = [i for i, v in enumerate(order) if v in tickets]
    out = list(order)
    for i, v in zip(slots, sorted((order[i] for i in slots), key=tickets.__getitem__), strict=True):
        out[i] = v
    return out
