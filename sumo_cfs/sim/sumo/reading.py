"""Reading a :class:`~sumo_cfs.sim.sumo.session.SumoSession`'s vehicles after a step: one subscription
fetch per step, the controlled vehicles' states and SUMO's own traffic as columns, lanes. A mixin:
the session holds the state these methods share."""

from __future__ import annotations

import itertools
from collections.abc import Iterable

import numpy as np

from sumo_cfs.scenarios.shapes import factor
from sumo_cfs.sim.sumo.state import SessionState
from sumo_cfs.sim.sumo.sumo_api import (
    _STATE_VARS,
    _VAR_ANGLE,
    _VAR_LANE_ID,
    _VAR_LANEPOSITION,
    _VAR_POSITION,
    _VAR_ROUTE_ID,
    _VAR_SPEED,
    EMPTY_TRAFFIC,
    BackgroundState,
    Traffic,
    VehicleState,
    _centre_columns,
    _centre_state,
)


class StateReading(SessionState):
    """Reading methods of :class:`~sumo_cfs.sim.sumo.session.SumoSession`."""

    def _refresh(self, new: Iterable[str]) -> None:
        """Subscribe the ``new`` vehicles (position, angle, speed, lane) and fetch every vehicle's
        values in one call: after a step, those that departed in it (or at the start, those that
        are there). Under libsumo that call costs what four getters per vehicle cost; under TraCI
        it saves a round trip per vehicle."""
        v = self._vehicle
        if self._poll:
            self._results = res = {vid: {_VAR_POSITION: v.getPosition(vid),
                                         _VAR_ANGLE: v.getAngle(vid), _VAR_SPEED: v.getSpeed(vid),
                                         _VAR_LANE_ID: v.getLaneID(vid)}
                                   for vid in sorted(v.getIDList())}
            for vid in self._route_id:  # the watched ones (sim/sumo/watching.py)
                if (r := res.get(vid)) is not None:
                    r[_VAR_ROUTE_ID], r[_VAR_LANEPOSITION] = v.getRouteID(vid), v.getLanePosition(vid)
            return
        for vid in new:
            if vid not in self._subscribed:
                v.subscribe(vid, list(_STATE_VARS))
                self._subscribed.add(vid)
        res = v.getAllSubscriptionResults()
        # libsumo lists them sorted by id, as getIDList does; traci in its arrival order
        self._results = res if self._backend == "libsumo" else dict(sorted(res.items()))

    def vehicle_ids(self) -> tuple[str, ...]:
        """All vehicles in the network (inserted, not yet arrived), as of the last step."""
        self._check_open()
        gone = self._gone
        return tuple(v for v in self._results if v not in gone)

    def _length(self, vid: str) -> float:
        length = self._lengths.get(vid)
        if length is None:
            length = self._lengths[vid] = float(self._vehicle.getLength(vid))
        return length

    def _width(self, vid: str) -> float:
        width = self._widths.get(vid)
        if width is None:
            width = self._widths[vid] = float(self._vehicle.getWidth(vid))
        return width

    def _factor(self, lane: str) -> float:
        """SUMO's length-geometry factor of ``lane`` (1 off the road), cached."""
        f = self._factors.get(lane)
        if f is None:
            api = self._api.lane
            f = self._factors[lane] = factor(float(api.getLength(lane)), api.getShape(lane)) \
                if lane else 1.0
        return f

    def states(self, ids: Iterable[str] | None = None) -> dict[str, VehicleState]:
        """``{id: VehicleState(x_centre, y_centre, theta, speed, lane_id)}`` (default: every vehicle).

        From the step's subscription results (:meth:`_refresh`); a vehicle without any (added
        but not yet through a :meth:`step`: its state is NaN; unknown: :class:`SumoError`) is read
        with getters. Lengths (for the front-bumper -> centre shift) are read once and cached.
        """
        self._check_open()
        res, out = self._results, {}
        vid: str | None = None
        try:
            for vid in self.vehicle_ids() if ids is None else ids:
                r = res.get(vid)
                if r is None or vid in self._gone:
                    v = self._vehicle
                    xf, yf = v.getPosition(vid)
                    out[vid] = _centre_state(xf, yf, v.getAngle(vid), v.getSpeed(vid),
                                             v.getLaneID(vid), self._length(vid))
                else:
                    xf, yf = r[_VAR_POSITION]
                    out[vid] = _centre_state(xf, yf, r[_VAR_ANGLE], r[_VAR_SPEED], r[_VAR_LANE_ID],
                                             self._length(vid))
        except self._errors as exc:
            raise self._error("reading the vehicle state failed", vid, exc) from exc
        return out

    def background(self) -> Traffic:
        """Every vehicle that is not controlled (SUMO's own traffic), as columns, in one pass over
        the step's subscription results; sizes are read once per vehicle and cached. A length is
        the arc length SUMO's vehicle covers: its vType's length (in lane positions) times its
        lane's length-geometry factor (:mod:`sumo_cfs.scenarios.shapes`), the centre halfway."""
        self._check_open()
        controlled, gone, res = self._added.keys() | self._taken_over.keys(), self._gone, self._results
        ids = [v for v in res if v not in controlled and v not in gone]
        if not ids:
            return EMPTY_TRAFFIC
        rows = [res[v] for v in ids]
        vid: str | None = None
        lengths, widths = self._lengths, self._widths
        try:
            for vid in ids:  # new ones: read once (the getters cache them)
                if vid not in widths or vid not in lengths:
                    self._length(vid)
                    self._width(vid)
        except self._errors as exc:
            raise self._error("reading the vehicle's size failed", vid, exc) from exc
        n = len(ids)
        lanes = [r[_VAR_LANE_ID] for r in rows]
        try:
            known = self._factors.get
            scale = np.fromiter((known(ln) or self._factor(ln) for ln in lanes), dtype=float,
                                count=n)
        except self._errors as exc:
            raise self._error("reading the lane's length failed", None, exc) from exc
        length = np.fromiter(map(lengths.__getitem__, ids), dtype=float, count=n) * scale
        width = np.fromiter(map(widths.__getitem__, ids), dtype=float, count=n)
        front = np.fromiter(itertools.chain.from_iterable(r[_VAR_POSITION] for r in rows),
                            dtype=float, count=2 * n).reshape(-1, 2)
        angle = np.fromiter((r[_VAR_ANGLE] for r in rows), dtype=float, count=n)
        speed = np.fromiter((r[_VAR_SPEED] for r in rows), dtype=float, count=n)
        x, y, theta = _centre_columns(front, angle, length)
        return Traffic(ids, x, y, theta, speed, lanes, length, width)

    def background_states(self) -> dict[str, BackgroundState]:
        """States and sizes of every vehicle that is not controlled (SUMO's own traffic)."""
        return self.background().states()

    def lane_ids(self, ids: Iterable[str]) -> list[str]:
        """:meth:`lane_id` of each of ``ids``."""
        res, gone = self._results, self._gone
        return [r[_VAR_LANE_ID] if (r := res.get(vid)) is not None and vid not in gone
                else self.lane_id(vid) for vid in ids]

    def lane_id(self, vid: str) -> str:
        """SUMO's lane of the vehicle (``''`` off-road), as of the last step."""
        self._check_open()
        r = self._results.get(vid)
        if r is not None and vid not in self._gone:
            return r[_VAR_LANE_ID]
        try:
            return self._vehicle.getLaneID(vid)
        except self._errors as exc:
            raise self._error("vehicle.getLaneID failed", vid, exc) from exc
