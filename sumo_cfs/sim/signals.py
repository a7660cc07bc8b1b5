"""Traffic signals for the controlled vehicles: SUMO's next signal, the stop-line rule, red entries.

Read from SUMO each step, before the planning round: ``vehicle.getNextTLS`` gives the vehicle's
next signal on its route (tls id, link index, the front bumper's distance to the stop line, the
link's state). It works for vehicles moved with ``moveToXY`` (keepRoute 2) as long as they are on
a lane (tested). ``trafficlight.getNextSwitch`` gives the time of the next switch. The stop line is
the end of the link's incoming lane (its shape's last point, the normal along its last segment);
the vehicle's centre stops half its length before it. Behind a queue the line moves back: a
vehicle whose leader on its way to the line (SUMO's ``getLeader``) has its rear before the line
stops ``QUEUE_GAP`` behind where that leader can stop at the earliest (its rear plus its braking
distance at ``A_BRAKE``), or as close to that as braking at ``A_BRAKE`` allows. Without this the
reference's ``sqrt(2 b d)`` profile aims at the line, inside the queue, and a 2 s plan sees the
queue too late to stop behind it at the controller's limit.

Rules (``v`` the vehicle's speed, ``d`` its front bumper's distance to the line):
- red (``r``, ``R``, and ``u`` red-yellow): the stop line is active if the vehicle can still stop,
  ``v^2 / (2 d) <= A_BRAKE`` (5 m/s², the controller's limit); if it cannot, the row stays off
  and it goes (and the crossing is a ``red_light_entry``);
- yellow (``y``, ``Y``): active if it can stop at the comfortable deceleration ``B_COMFORT``
  (3 m/s²); a vehicle already stopping for this link keeps stopping while it can at ``A_BRAKE``
  (without this hysteresis a vehicle braking exactly on the ``sqrt(2 b d)`` profile would flip);
- green (``G``, ``g``, ``s``) and off (``o``, ``O``): inactive. Minor green ``g`` (yield, e.g. a
  left turn against oncoming traffic) is a right-of-way question for the junction protocol; here
  it counts as green.

A ``red_light_entry`` is a front bumper crossing the stop line while the link is red (``r``, ``R``,
``u``; yellow is never counted), read after the step, i.e. the state in force while it moved.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..planning.fallback import A_BRAKE
from ..planning.stopline import B_COMFORT, StopLine, can_stop
from ..scenarios.shapes import end_direction
from .sumo.session import SumoSession

RED = frozenset("rRu")
YELLOW = frozenset("yY")
STOPPED_SPEED = 0.1  # a vehicle slower than this is standing [m/s]
CROSS_RANGE = 20.0  # a signal that disappears from the list while this close was crossed [m]
QUEUE_GAP = 2.0  # bumper-to-bumper gap kept behind the last vehicle queued at a signal [m]


@dataclass(frozen=True)
class Signal:
    """A vehicle's next signal: ``distance`` [m] front bumper to the stop line, the link's
    ``state`` letter and the time until the signal switches ``switch_in`` [s]."""

    tls: str
    link: int
    distance: float
    state: str
    switch_in: float


def stop_active(state: str, v: float, d: float, holding: bool) -> bool:
    """The rule above: whether the stop line is active for a vehicle at speed ``v`` [m/s] whose
    front bumper is ``d`` [m] before it; ``holding``: it was active for this link last step."""
    if state in RED:
        return can_stop(v, d, A_BRAKE)
    if state in YELLOW:
        return can_stop(v, d, B_COMFORT) or (holding and can_stop(v, d, A_BRAKE))
    return False


class SignalReader:
    """Reads the controlled vehicles' signals each step, turns them into stop lines and reports
    crossings. ``sumo`` is the running simulation; ``horizon`` [s] how far ahead
    a plan reaches (signals farther than a plan and its braking distance are ignored)."""

    def __init__(self, sumo: SumoSession, horizon: float) -> None:
        self.sumo, self.horizon = sumo, horizon
        self._lines: dict[tuple[str, int], tuple[str, np.ndarray, np.ndarray]] = {}
        self._lengths: dict[str, float] = {}
        self._min_gaps: dict[str, float] = {}
        self._last: dict[str, Signal] = {}
        self._holding: set[tuple[str, str, int]] = set()
        self._stopped: set[tuple[str, str, int]] = set()
        self.red_light_entries = 0

    def _line(self, tls: str, link: int) -> tuple[str, np.ndarray, np.ndarray]:
        """(incoming lane, its end point, unit normal along its last segment), cached."""
        key = (tls, link)
        if key not in self._lines:
            lane, out, via = self.sumo.controlled_links(tls)[link][0][:3]
            get = self.sumo.lane_shape
            end, normal = end_direction(get(lane), [get(ln) for ln in (via, out) if ln])
            self._lines[key] = (lane, end, normal)
        return self._lines[key]

    def _length(self, vid: str) -> float:
        if vid not in self._lengths:
            self._lengths[vid] = self.sumo.vehicle_length(vid)
        return self._lengths[vid]

    def _stop_distance(self, vid: str, sig: Signal, v: float) -> float:
        """How far the front bumper may still go [m]: to the line, or to the end of the queue."""
        lead = self.sumo.leader(vid, sig.distance)
        if not lead or not lead[0]:
            return sig.distance
        if vid not in self._min_gaps:
            self._min_gaps[vid] = self.sumo.min_gap(vid)
        rear = float(lead[1]) + self._min_gaps[vid]  # getLeader's gap is net of the ego's minGap
        if rear >= sig.distance:
            return sig.distance
        v_lead = self.sumo.speed(lead[0])
        queue_end = rear + v_lead * v_lead / (2 * A_BRAKE) - QUEUE_GAP
        return min(sig.distance, max(queue_end, v * v / (2 * A_BRAKE)))

    def _next(self, vid: str, now: float) -> Signal | None:
        tls = self.sumo.next_tls(vid)
        if not tls:
            return None
        tid, link, dist, state = tls[0]
        return Signal(tid, int(link), float(dist), state,
                      self.sumo.next_switch(tid) - now)

    def read(self, now: float, states: dict[str, Any]) -> tuple[dict[str, StopLine], list[tuple]]:
        """Before a round: the active stop lines of the vehicles ``states`` ({id: state with x, y,
        v}) at time ``now``, and ``stopped_at_signal`` events (once per vehicle and held link)."""
        stops: dict[str, StopLine] = {}
        events: list[tuple] = []
        last: dict[str, Signal] = {}
        holding: set[tuple[str, str, int]] = set()
        for vid, st in states.items():
            sig = self._next(vid, now)
            if sig is None:
                continue
            last[vid] = sig
            key = (vid, sig.tls, sig.link)
            v = max(float(st.v), 0.0)
            if not stop_active(sig.state, v, sig.distance, key in self._holding):
                continue
            lane, end, normal = self._line(sig.tls, sig.link)
            # on an earlier lane, only a line that the plan and its braking can reach matters
            reach = v * self.horizon + v * v / (2 * B_COMFORT) + 10.0
            if sig.distance > reach and self.sumo.lane_id(vid) != lane:
                continue
            ahead = self._stop_distance(vid, sig, v)
            point = end - (sig.distance - ahead + 0.5 * self._length(vid)) * normal
            centre = np.array([st.x, st.y], dtype=float)
            # a half-plane stands for the line only where the approach is straight enough that
            # the centre is not already past it (a curved approach): never freeze a vehicle there
            if float(normal @ (point - centre)) < -1.0:
                continue
            stops[vid] = StopLine(point, normal)
            holding.add(key)
            if v < STOPPED_SPEED and key not in self._stopped:
                self._stopped.add(key)
                events.append((now, "stopped_at_signal", vid, sig.tls,
                               f"link={sig.link} state={sig.state} d={sig.distance:.3f}"))
        self._last, self._holding = last, holding
        return stops, events

    def crossings(self, now: float, ids: list[str]) -> list[tuple]:
        """After a step: the stop lines the vehicles ``ids`` crossed in it, as ``signal_passed``
        or ``red_light_entry`` events with the link's state in force while they moved."""
        events = []
        for vid in ids:
            old = self._last.get(vid)
            if old is None or old.distance > CROSS_RANGE:
                continue
            new = self._next(vid, now)
            lane = self.sumo.lane_id(vid)
            if (new is not None and new.tls == old.tls) or not lane \
                    or lane == self._line(old.tls, old.link)[0]:
                continue
            state = self.sumo.signal_state(old.tls)[old.link]
            red = state in RED
            self.red_light_entries += red
            events.append((now, "red_light_entry" if red else "signal_passed", vid, old.tls,
                           f"link={old.link} state={state}"))
            self._last.pop(vid)
        return events

