"""Stepping a :class:`~sumo_cfs.sim.sumo.session.SumoSession` and what happened in the step:
departures, arrivals, teleports, the collisions that began, the parked vehicles' removal. A mixin:
the session holds the state these methods share."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from sumo_cfs.sim.sumo.state import SessionState
from sumo_cfs.sim.sumo.sumo_api import (
    _VAR_ARRIVED,
    _VAR_COLLISIONS,
    _VAR_DEPARTED,
    _VAR_TELEPORT_END,
    _VAR_TELEPORT_START,
    _VAR_TIME,
    Collision,
    SumoError,
    Teleports,
)


class Stepping(SessionState):
    """Stepping methods of :class:`~sumo_cfs.sim.sumo.session.SumoSession`."""

    def step(self) -> float:
        """Advance one SUMO step (moves given with :meth:`move` take effect now); returns the time."""
        self._check_open()
        begin = self._time
        try:
            self._advance()
            self._moved = False
            if self._backend == "traci":
                r = self._sim.getSubscriptionResults()
                self._time = r[_VAR_TIME]
                departed, arrived = r[_VAR_DEPARTED], r[_VAR_ARRIVED]
                tp_start, tp_end, raw = r[_VAR_TELEPORT_START], r[_VAR_TELEPORT_END], r[_VAR_COLLISIONS]
            else:
                sim = self._sim
                self._time = sim.getTime()
                departed, arrived = sim.getDepartedIDList(), sim.getArrivedIDList()
                tp_start, tp_end = sim.getStartingTeleportIDList(), sim.getEndingTeleportIDList()
                raw = sim.getCollisions()
        except self._errors as exc:
            raise self._error("simulationStep failed", None, exc) from exc
        if not self._owned and not math.isclose(self._time - begin, self.step_length,
                                                abs_tol=1e-9):
            raise SumoError(f"expected one simulationStep() of {self.step_length:g} s since the "
                            f"last step, but SUMO's time went from {begin:g} s to "
                            f"{self._time:g} s", time=self._time)
        self._departed, self._arrived = tuple(departed), tuple(arrived)
        self._teleports = Teleports(tuple(tp_start), tuple(tp_end))
        for vid in self._arrived:
            self._forget(vid)
            self._handing_back.pop(vid, None)
        self._finish_hand_backs()
        # a parked vehicle's jump back onto the road is no collision
        self._update_collisions([c for c in raw if not {c.collider, c.victim} & self._parked], begin)
        try:
            for vid in sorted(self._parked):
                self._vehicle.remove(vid)
            # the parked ones stay in the fetched results until the next step
            ours = self._gone | self._parked  # removed by the session itself
            self._gone, self._parked = self._parked, set()
            before = self._results
            self._refresh(self._departed)
            if not self._owned:
                self._note_vanished(before, (*self._arrived, *self._teleports.starting, *ours))
        except self._errors as exc:
            raise self._error("reading the vehicles after the step failed", None, exc) from exc
        return self._time

    def _unsubscribe(self, vid: str) -> None:
        """Before a removal: a removed vehicle's subscription makes libsumo's next step fail."""
        if vid in self._subscribed:
            self._vehicle.unsubscribe(vid)
            self._subscribed.discard(vid)

    def _forget(self, vid: str) -> None:
        self._lengths.pop(vid, None)
        self._widths.pop(vid, None)
        self._added.pop(vid, None)
        self._taken_over.pop(vid, None)
        self._subscribed.discard(vid)

    def _update_collisions(self, raw: Iterable[Any], begin: float) -> None:
        now: set[frozenset[str]] = set()
        new: list[Collision] = []
        for c in raw:
            pair = frozenset((c.collider, c.victim))
            if pair in now:
                continue
            now.add(pair)
            if pair not in self._overlapping:
                new.append(Collision(c.collider, c.victim, c.type, begin, self._time, c.lane, c.pos))
        self._overlapping = now
        self._new_collisions = new
        self._collision_log.extend(new)

    def departed(self) -> tuple[str, ...]:
        """Vehicles inserted into the network in the last step."""
        return self._departed

    def arrived(self) -> tuple[str, ...]:
        """Vehicles that reached their destination (or were removed) in the last step."""
        return self._arrived

    def teleports(self) -> Teleports:
        """Vehicles that started / ended a teleport in the last step.

        ``--time-to-teleport -1`` and ``--collision.action warn`` switch off the usual causes (a
        vehicle stuck too long, a collision); any teleport that still happens shows up here.
        """
        return self._teleports

    def collisions(self) -> list[Collision]:
        """Collisions that *began* in the last step.

        SUMO's ``simulation.getCollisions()`` repeats a pair on every step while the two overlap;
        here a pair (either order) is reported once, and again only after a step in which it did
        not collide. All reported collisions of the episode are in :attr:`collision_log`.
        """
        return list(self._new_collisions)

    @property
    def collision_log(self) -> list[Collision]:
        """Every collision reported by :meth:`collisions` since the start (or the last reset)."""
        return list(self._collision_log)

    def reset_collisions(self) -> None:
        """Start a new episode: forget the log and the pairs currently overlapping."""
        self._collision_log.clear()
        self._overlapping.clear()
        self._new_collisions = []
