"""Long stops of the controlled vehicles, waits at a red light (or in a queue behind one) apart.

The criterion: no controlled vehicle stopped more than :data:`STUCK_TIME` except at a red
light or in a queue behind one. Each step, every controlled vehicle slower than
:data:`STUCK_SPEED` is classified from SUMO's own data:

- **at a signal**: its next traffic light (``vehicle.getNextTLS``, which works for moved vehicles
  on a lane) shows red, red-yellow or yellow for its link and its front bumper is within
  :data:`AT_LINE` of the stop line;
- **in a queue behind one**: its leader on the lane (``vehicle.getLeader``, within
  :data:`QUEUE_GAP_MAX` bumper to bumper) is itself slow and at a signal or in such a queue
  (followed up the queue, SUMO's vehicles too);
- otherwise its stop counts. A stretch of counted stop (reset whenever it moves or waits for a
  signal) longer than :data:`STUCK_TIME` makes it ``stopped_30s``; one whose stop of that length
  was (partly) a signal wait is ``stopped_30s_signal``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..results.traffic import STUCK_SPEED, STUCK_TIME
from .sumo.session import SumoSession

AT_LINE = 10.0  # [m] a stopped front bumper this close to a red line waits for it
QUEUE_GAP_MAX = 10.0  # [m] bumper-to-bumper gap to a queued leader
SLOW = 2.0  # [m/s] a leader this slow is part of a queue
STOP_STATES = frozenset("rRuyY")
MAX_QUEUE = 60  # vehicles followed up a queue at most


class StopMeter:
    """Accumulates the stops of the controlled vehicles (see the module doc). ``sumo``: the
    running simulation."""

    def __init__(self, sumo: SumoSession) -> None:
        self.sumo = sumo
        self._since: dict[str, float] = {}  # counted stop stretch began
        self._slow_since: dict[str, float] = {}  # any stop stretch began
        self.stopped: set[str] = set()
        self.stopped_signal: set[str] = set()

    def _at_signal(self, vid: str) -> bool:
        tls = self.sumo.next_tls(vid)
        return bool(tls) and tls[0][3] in STOP_STATES and float(tls[0][2]) <= AT_LINE

    def _waits(self, vid: str, memo: dict[str, bool]) -> bool:
        """Whether ``vid`` waits for a signal, at its line or in the queue behind it."""
        chain = []
        out = False
        while vid not in memo and len(chain) < MAX_QUEUE:
            chain.append(vid)
            if self._at_signal(vid):
                out = True
                break
            lead = self.sumo.leader(vid, QUEUE_GAP_MAX)
            if not lead or not lead[0] or float(lead[1]) > QUEUE_GAP_MAX \
                    or self.sumo.speed(lead[0]) > SLOW:
                break
            vid = lead[0]
        else:
            out = memo.get(vid, False)
        for v in chain:
            memo[v] = out
        return out

    def note_slow(self, vid: str, t: float, memo: dict[str, bool]) -> None:
        """``vid`` is slow at time ``t``: its stop stretches go on (a signal wait ends the counted
        one), and one longer than :data:`STUCK_TIME` marks it; ``memo`` is shared within a step."""
        slow_t = self._slow_since.setdefault(vid, t)
        if self._waits(vid, memo):
            self._since.pop(vid, None)
            if t - slow_t > STUCK_TIME:
                self.stopped_signal.add(vid)
        elif t - self._since.setdefault(vid, t) > STUCK_TIME:
            self.stopped.add(vid)

    def update(self, t: float, ids: list[str], speeds: Sequence[float]) -> None:
        """After a step at time ``t``: the controlled vehicles ``ids`` and their speeds. Only the
        slow ones are looked at one by one (few); the others leave both stop stretches at once."""
        memo: dict[str, bool] = {}
        slow = [ids[i] for i in np.flatnonzero(~(np.asarray(speeds, dtype=float) >= STUCK_SPEED)).tolist()]
        for vid in slow:
            self.note_slow(vid, t, memo)
        keep = set(slow)  # moving again or gone: out of both stretches
        for d in (self._since, self._slow_since):
            for vid in [v for v in d if v not in keep]:
                del d[vid]

    def values(self) -> dict:
        return {"stopped_30s": len(self.stopped), "stopped_30s_signal": len(self.stopped_signal)}
