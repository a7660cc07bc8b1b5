"""Selected vehicles whose take-over waits: SUMO's driver keeps a vehicle that departs where the
plug-in could only change it blind off a lane it must leave (``sim.take_over_wait``).

A vehicle inserted at speed within a few metres of the end of a lane with no connection to its
route's next edge can stop at none of the merge's hold points within the controller's braking
(:meth:`~sumo_cfs.sim.merge_reader.MergeReader.too_late`). Taken over there, the merge changes it
at once whatever the gap (``merge_forced``), along a change squeezed into what is left of the lane,
that no car can steer, and it ran into the cars beside it. SUMO's drivers stop at such a lane's end
and change when a gap opens; so the vehicle stays SUMO's, and is taken over, as if it departed then,
at the first step it is on a lane (not inside a junction) where it can be: event
``take_over_deferred`` once, then ``taken_over``.
"""

from __future__ import annotations

from collections.abc import Iterable

from .merge_reader import MergeReader


class Waiting:
    """The vehicles whose take-over waits, in the order they first did."""

    def __init__(self, merges: MergeReader) -> None:
        self.merges = merges
        self.ids: dict[str, None] = {}

    def candidates(self, departed: Iterable[str], arrived: Iterable[str]) -> list[str]:
        """The vehicles to try to take over now: those that departed in the last step, then the
        waiting ones still in the network."""
        for vid in arrived:
            self.ids.pop(vid, None)
        new = list(departed)
        return new + [vid for vid in self.ids if vid not in set(new)]

    def holds(self, t: float, vid: str, lane: str, route: tuple[str, ...], vclass: str,
              x: float, y: float, v: float, events: list[tuple]) -> bool:
        """Whether ``vid`` (on SUMO's ``lane``, its full ``route``) keeps waiting; the event of its
        first wait into ``events``."""
        why = "in a junction" if lane.startswith(":") and vid in self.ids \
            else self.merges.too_late(lane, route, vclass, x, y, v) if lane else None
        if why is None:
            self.ids.pop(vid, None)
            return False
        if vid not in self.ids:
            self.ids[vid] = None
            events.append((t, "take_over_deferred", vid, "", why))
        return True
