"""The junction protocol in the co-simulation: where every vehicle is, per step, and its stop lines.

Each step before the planning round (:meth:`JunctionReader.read`):
- a **controlled** vehicle's movements are fixed at take-over from its SUMO route (for each pair
  of consecutive edges the movement between them whose centreline lies nearest the vehicle's
  reference) and placed along its reference path; its claim is on the first movement its rear has
  not left, with its SUMO waiting time (``vehicle.getWaitingTime``);
- a **SUMO** vehicle's movement comes from SUMO: on an internal lane, that lane's movement (kept
  after it leaves, until its rear has left the movement); on an incoming lane within the ticket
  distance of its end, the next link of its route (``vehicle.getNextLinks``: the via lane and the
  link's state; a red link is no claim), its front's distance to the line from
  ``vehicle.getLanePosition`` and its waiting time.
Then :mod:`sumo_cfs.planning.junction` draws the tickets and decides who is held; a held vehicle
gets a stop line at its entry (``cosim`` combines it with a signal's: the nearer one wins). A
controlled vehicle within the ticket distance that has not entered and follows a SUMO vehicle
(``vehicle.getLeader``) whose rear is before the entry also gets a line behind it, where that
leader can stop at the earliest (its rear plus its braking distance at ``A_BRAKE``, less
``QUEUE_GAP``), as behind a queue at a signal:
SUMO's drivers stop at an all-way stop's line, and a 1 s plan that predicts them at constant speed
sees the queue too late to stop behind it at the controller's limit (measured: rear-end
collisions at 10 m/s, 20-30 m before the entry).

What SUMO's drivers see of a vehicle moved with ``moveToXY`` (measured on the bundled all-way
stop, ``tests/sim/test_junction_protocol.py``): it registers as approaching its next link
(``vehicle.getJunctionFoes`` lists it, with its waiting time) and SUMO's drivers yield to it while
it stands at its line having waited longer than they have; but SUMO's all-way stop ignores a foe
that has waited less (a moving one has waited 0 s), so a SUMO driver that has stopped at its line
drives off in front of an approaching controlled vehicle, and once on its internal lane it does not
yield to a controlled vehicle entering after it. Hence the rules in ``planning/junction.py``: the
controlled vehicles mirror SUMO's order rather than expect SUMO to follow theirs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..config import JunctionConfig
from ..planning.fallback import A_BRAKE
from ..planning.junction import (
    AT_LINE,
    STANDING,
    Claim,
    Movement,
    Tickets,
    behind,
    entered,
    holds,
    standoff_release,
    stop_line,
)
from ..planning.reference import Path as RefPath
from ..planning.stopline import B_COMFORT, StopLine
from ..scenarios.shapes import factor
from .signals import QUEUE_GAP
from .sumo.session import SumoSession
from .sumo.sumo_api import BackgroundState

RED = frozenset("rRu")


@dataclass(frozen=True)
class Placed:
    """A controlled vehicle's movement placed along its reference: the entry's arc length."""

    movement: Movement
    s_entry: float


class JunctionReader:
    """The protocol's bridge to SUMO. ``sumo``: the running simulation;
    ``moves``: the network's movements (``scenarios/conflicts.py``); ``cfg``: the config's
    ``planner.junction``; ``ticket_decel``: with ``ticket_speed``, ``sim.decel_comfort``;
    ``waiting_inside``: the config's resolved ``planner.junction.waiting_inside``."""

    def __init__(self, sumo: SumoSession | None, moves: dict[str, Movement], cfg: JunctionConfig,
                 ticket_decel: float | None = None, waiting_inside: bool = False) -> None:
        self.sumo, self.moves, self.cfg, self.waiting_inside = sumo, moves, cfg, waiting_inside
        self.by_lane = {lane: m for m in moves.values() for lane in m.lanes}
        self.by_pair: dict[tuple[str, str], list[Movement]] = {}
        for m in moves.values():
            self.by_pair.setdefault((m.incoming.rsplit("_", 1)[0], m.outgoing.rsplit("_", 1)[0]),
                                    []).append(m)
        self.incoming = {m.incoming for m in moves.values()}
        self.zipper_in = {m.incoming for m in moves.values() if m.zipper}
        self.tickets = Tickets(cfg.ticket_distance, cfg.right_of_way, ticket_decel)
        self._placed: dict[str, tuple[RefPath, list[Placed]]] = {}
        self._inside: dict[str, Movement] = {}  # SUMO vehicles that entered a movement
        self._lane_len: dict[str, tuple[float, float]] = {}
        self._paths = {k: RefPath(m.path) for k, m in moves.items()}
        self.held: dict[str, str] = {}  # vid -> the vehicle it waits for (this step)
        # the controlled vehicles within the ticket distance or inside (this step): the protocol
        # orders them, so they get no deadlock speed-up
        self.claimed: frozenset[str] = frozenset()
        self._ahead: dict[str, tuple[str, float]] = {}  # vid -> its leader, rear distance [m]
        self._active: dict[str, float] = {}  # junction -> last time a vehicle moved in or at a line
        self._released: dict[str, str] = {}  # junction -> the vehicle a standoff released

    def add(self, vid: str, edges: list[str], path: RefPath) -> None:
        """Place a controlled vehicle's movements along its reference ``path``."""
        placed = []
        for a, b in zip(edges, edges[1:], strict=False):
            cands = self.by_pair.get((a, b))
            if not cands:
                continue
            m = min(cands, key=lambda m: float(np.mean(np.abs(path.project(m.path)[1]))))
            placed.append(Placed(m, float(path.project(m.entry[None])[0][0])))
        self._placed[vid] = (path, placed)

    def _controlled(self, vid: str, st: Any, half_length: float) -> Claim | None:
        path, placed = self._placed[vid]
        s_c = float(path.project(np.array([[st.x, st.y]]))[0][0])
        for p in placed:
            s_rear = s_c - half_length - p.s_entry
            if s_rear <= p.movement.length:
                d = p.s_entry - (s_c + half_length)
                return Claim(vid, p.movement.key, d, s_rear, max(float(st.v), 0.0),
                             self.sumo.waiting_time(vid),
                             open=self._open(vid) if p.movement.signalised and 0.0 < d
                             <= self.tickets.distance else True)
        return None

    def _open(self, vid: str) -> bool:
        """Whether a controlled vehicle's next signal (``vehicle.getNextTLS``) is not red."""
        tls = self.sumo.next_tls(vid)
        return not tls or tls[0][3] not in RED

    def _lane_length(self, lane: str) -> tuple[float, float]:
        """``lane``'s length [m of lane position] and SUMO's length-geometry factor (cached)."""
        if lane not in self._lane_len:
            length = self.sumo.lane_length(lane)
            self._lane_len[lane] = (length, factor(length, self.sumo.lane_shape(lane)))
        return self._lane_len[lane]

    def _background(self, vid: str, b: BackgroundState) -> list[Claim]:
        """A SUMO vehicle's claims: the movement it is in (or whose end its rear has not left),
        and the next one it approaches on an incoming lane. Both at once: on a short edge
        between junctions (a roundabout's ring) a vehicle whose rear is still in one movement
        already approaches the next, and a claim on the first only hid it from the second's
        foes (measured: a controlled vehicle entered a ring in front of a truck on it)."""
        claims = []
        m = self.by_lane.get(b.lane_id)
        if m is not None:
            self._inside[vid] = m
        m = m or self._inside.get(vid)
        if m is not None:  # inside, or its rear still in the movement
            rear = np.array([b.x, b.y]) - 0.5 * b.length * np.array([np.cos(b.theta),
                                                                     np.sin(b.theta)])
            s_rear = float(self._paths[m.key].project(rear[None])[0][0])
            if s_rear > m.length:
                del self._inside[vid]
            else:
                claims.append(Claim(vid, m.key, -1.0, s_rear, b.speed, controlled=False,
                                    corners=_corners(b)))
        if b.lane_id not in self.incoming:
            return claims
        length, f = self._lane_length(b.lane_id)
        d = (length - self.sumo.lane_position(vid)) * f  # in arc length
        if d > self.tickets.reach(b.speed, b.lane_id in self.zipper_in):
            return claims
        links = self.sumo.next_links(vid)
        if not links or links[0][4] not in self.by_lane:
            return claims
        m = self.by_lane[links[0][4]]
        claims.append(Claim(vid, m.key, d, -d - b.length, b.speed,
                            self.sumo.waiting_time(vid), controlled=False,
                            open=links[0][5] not in RED))
        return claims

    def read(self, now: float, states: dict[str, Any], half_lengths: dict[str, float],
             background: dict[str, BackgroundState]) -> tuple[dict[str, StopLine], list[tuple]]:
        """Before a round at time ``now``: the protocol's stop lines for the controlled vehicles
        ``states`` ({id: state with x, y, v}), and a ``junction_hold`` event whenever a vehicle
        starts waiting for another; tickets and ``held`` are updated."""
        for vid in [v for v in self._placed if v not in states]:  # left control
            del self._placed[vid]
        claims = [c for vid, st in states.items() if vid in self._placed
                  and (c := self._controlled(vid, st, half_lengths[vid])) is not None]
        self._ahead = {c.vid: self._leader(c) for c in claims if c.d > 0.0}
        claims = [replace(c, first=False) if c.vid in self._ahead and self._ahead[c.vid][1] < c.d
                  else c for c in claims]
        claims += [c for vid, b in background.items() for c in self._background(vid, b)]
        for vid in [v for v in self._inside if v not in background]:
            del self._inside[vid]
        self.tickets.update(claims, self.moves)
        reach = {c.vid: self.tickets.reach(c.v, self.moves[c.movement].zipper) for c in claims
                 if c.controlled}
        self.claimed = frozenset(c.vid for c in claims if c.controlled and c.d <= reach[c.vid])
        events = self._standoffs(now, claims)
        before = self.held
        self.held = holds(claims, self.moves, self.tickets, A_BRAKE,
                          frozenset(self._released.values()), frozenset(before),
                          self.cfg.hold_queued, self.cfg.sumo_near, self.waiting_inside)
        events += [(now, "junction_hold", vid, other, f"ticket={self.tickets.of(vid)}")
                   for vid, other in self.held.items() if before.get(vid) != other]
        lines = {}
        by_id = {c.vid: c for c in claims}
        for c in claims:
            if not c.controlled or entered(c) or c.d > reach[c.vid]:
                continue
            m = self.moves[c.movement]
            ahead = self._queue(c, background)
            o = by_id.get(self.held.get(c.vid, ""))
            if o is not None and m.zipper and self.moves[o.movement].zipper:
                # merge in behind it (the line may lie past the entry), not stop at the entry
                line = min(ahead, behind(c, o, A_BRAKE, B_COMFORT))
                lines[c.vid] = stop_line(m, half_lengths[c.vid] + c.d - line)
            elif ahead < c.d:  # a line behind the queue: the entry's, moved back
                lines[c.vid] = stop_line(m, half_lengths[c.vid] + c.d - ahead)
            elif c.vid in self.held:
                lines[c.vid] = stop_line(m, half_lengths[c.vid])
        return lines, events

    def _standoffs(self, now: float, claims: list[Claim]) -> list[tuple]:
        """Release one held controlled vehicle at each junction in a standoff: nobody inside and
        nobody moving at a line for ``cfg.standoff`` s while a controlled vehicle is held there
        (SUMO's drivers and ours waiting for each other; measured: a SUMO driver does not start
        while a moved vehicle is on a foe internal lane, ``tests/sim/test_junction_protocol.py``).
        A released vehicle keeps that until it enters or leaves the protocol."""
        by_vid = {c.vid: c for c in claims}
        for j, vid in list(self._released.items()):
            if vid not in by_vid or entered(by_vid[vid]):
                del self._released[j]
        for c in claims:
            if entered(c) or (c.d < AT_LINE and c.v >= STANDING):
                self._active[self.moves[c.movement].junction] = now
        events = []
        for j in dict.fromkeys(self.moves[c.movement].junction for c in claims):  # claims' order
            if j in self._released or now - self._active.setdefault(j, now) < self.cfg.standoff - 1e-9:
                continue
            vid = standoff_release(claims, self.moves, self.tickets, self.held, j)
            if vid is not None:
                self._released[j] = vid
                events.append((now, "junction_standoff", vid, self.held[vid],
                               f"ticket={self.tickets.of(vid)}"))
        return events

    def _queue(self, c: Claim, background: dict[str, BackgroundState]) -> float:
        """How far the front of ``c`` may go behind a SUMO leader before the entry [m]."""
        lead, rear = self._ahead.get(c.vid, ("", c.d))
        if lead not in background or rear >= c.d:
            return c.d
        v_lead = background[lead].speed
        queue_end = rear + v_lead * v_lead / (2 * A_BRAKE) - QUEUE_GAP
        return min(c.d, max(queue_end, c.v * c.v / (2 * A_BRAKE)))

    def _leader(self, c: Claim) -> tuple[str, float]:
        """``c``'s leader on its way (``vehicle.getLeader``) and its rear's distance from the
        front of ``c`` [m]; ("", inf) if none within ``c.d``."""
        lead = self.sumo.leader(c.vid, c.d)
        if not lead or not lead[0]:
            return "", float("inf")
        lane = self.sumo.lane_id(c.vid)
        f = self._lane_length(lane)[1] if lane else 1.0  # SUMO's gap is in lane positions
        return lead[0], (float(lead[1]) + self.sumo.min_gap(c.vid)) * f

    def order(self) -> dict[str, int]:
        """The controlled vehicles' planning order: their tickets' precedence."""
        return self.tickets.ranks()


def nearer(a: dict[str, StopLine], b: dict[str, StopLine], states: dict[str, Any]) -> dict[str, StopLine]:
    """Per vehicle, the stop line of ``a`` or ``b`` that its centre (``states``: x, y) reaches
    first: a red light before the junction's entry, or the entry before a light further on."""
    out = dict(a)
    for vid, line in b.items():
        centre = np.array([states[vid].x, states[vid].y])
        if vid not in out or line.distance(centre) < out[vid].distance(centre):
            out[vid] = line
    return out


def _corners(b: BackgroundState) -> tuple[tuple[float, float], ...]:
    """A SUMO vehicle's footprint corners (centre ``x``, ``y``, heading ``theta``) [m]."""
    c, s = np.cos(b.theta), np.sin(b.theta)
    hl, hw = b.length / 2, b.width / 2
    return tuple((float(b.x + i * hl * c - j * hw * s), float(b.y + i * hl * s + j * hw * c))
                 for i, j in ((1, 1), (1, -1), (-1, -1), (-1, 1)))
