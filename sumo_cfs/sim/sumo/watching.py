"""What a user's own calls did to the controlled vehicles between two steps: a mixin of
:class:`~sumo_cfs.sim.sumo.session.SumoSession` for a session attached to the user's SUMO.

A user who steps SUMO can remove a vehicle, change its route or move it between the bridge's
steps; SUMO applies all of it during the user's next ``simulationStep()``. After that step the
session tells the bridge what happened, from SUMO's state alone:

* a vehicle of the last step missing from the network without an arrival, collision or teleport
  was removed by the user (a removal between steps is in ``getArrivedIDList`` only until the next
  step begins);
* a controlled vehicle whose front bumper is not where the bridge's ``moveToXY`` put it was moved
  by the user (``moveToXY``; a ``moveTo`` acts at once, and the bridge's move undoes it); one
  whose reported speed is not its progress along its lane per step got a speed command
  (``setSpeed``, ``slowDown``: SUMO then reports that speed); one whose lane change state has
  SUMO's TraCI bit got a ``changeLane`` (the bridge makes none);
* a controlled vehicle whose route id changed got a new route (``changeTarget``, ``setRoute``,
  ``setRouteID``), unless the new route is one that the bridge's own ``keepRoute=2`` move makes
  (:meth:`Watching.rerouted`): a user's route along the edges the vehicle follows anyway (on an
  internal lane, its first edge aside), to the same end, or of the current edge alone, is not told
  apart from those.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from sumo_cfs.sim.sumo.hand_back import restore
from sumo_cfs.sim.sumo.state import SessionState
from sumo_cfs.sim.sumo.sumo_api import (
    _VAR_LANE_ID,
    _VAR_LANEPOSITION,
    _VAR_POSITION,
    _VAR_ROUTE_ID,
    _VAR_SPEED,
    _WATCH_VARS,
    LANE_CHANGE_MODE_DEFAULT,
    SPEED_MODE_DEFAULT,
)

_LCA_TRACI = 128  # traci.constants.LCA_TRACI: a lane change state bit, set by a changeLane
MOVE_TOLERANCE = 0.01  # a front bumper this far from the commanded one was moved by the user [m]
SPEED_TOLERANCE = 0.5  # a reported speed this far from the progress along the lane was set [m/s]


class Watching(SessionState):
    """Detection of the user's calls on an attached session (see the module docstring)."""

    def vanished(self) -> tuple[str, ...]:
        """Vehicles of the step before the last that left the network in the last step without
        arriving (attached sessions only): the user removed them."""
        return self._vanished

    def colliding(self) -> tuple[str, ...]:
        """The vehicles SUMO found in a collision in the last step (``getCollidingVehiclesIDList``)."""
        try:
            return tuple(self._sim.getCollidingVehiclesIDList())
        except self._errors as exc:
            raise self._error("simulation.getCollidingVehiclesIDList failed", None, exc) from exc

    def _note_vanished(self, before: dict[str, Any], left: Sequence[str]) -> None:
        """After a step: the vehicles of ``before`` (the previous results) no longer there, but
        for those that SUMO reports having ``left`` (arrived, teleporting)."""
        now, gone = self._results, set(left)
        self._vanished = tuple(v for v in before if v not in now and v not in gone)
        for vid in self._vanished:
            self._lengths.pop(vid, None)
            self._widths.pop(vid, None)
            self._subscribed.discard(vid)  # SUMO dropped it with the vehicle

    def forget_controlled(self, vid: str) -> None:
        """Drop a controlled vehicle that SUMO no longer has (removed, arrived)."""
        self._added.pop(vid, None)
        self._taken_over.pop(vid, None)
        self._handing_back.pop(vid, None)
        self._commanded.pop(vid, None)
        self._route_id.pop(vid, None)
        self._subscribed.discard(vid)

    def watch(self, vid: str) -> None:
        """Start watching a controlled vehicle (at insertion or take-over): its route id and lane
        position come with its state from the next step on."""
        try:
            self._route_id[vid] = self._vehicle.getRouteID(vid)
            if not self._poll:
                self._vehicle.subscribe(vid, list(_WATCH_VARS))  # SUMO adds them to its state's
        except self._errors as exc:
            raise self._error("watching the vehicle failed", vid, exc) from exc

    def moved_by_user(self, ids: Sequence[str]) -> dict[str, str]:
        """Of the controlled ``ids`` present after the step, those whose pose, speed or lane SUMO
        has from a call of the user's, with what was seen. A speed is checked while the vehicle stays
        on one lane: SUMO reports a moved vehicle's progress along it per step, or the speed the
        user set."""
        out: dict[str, str] = {}
        dt, res, vid = self.step_length, self._results, None
        try:
            for vid in ids:
                if vid in res and any(self._vehicle.getLaneChangeState(vid, d)[1] & _LCA_TRACI
                                      for d in (-1, 1)):
                    out[vid] = "lane change requested"
        except self._errors as exc:
            raise self._error("vehicle.getLaneChangeState failed", vid, exc) from exc
        for vid in ids:
            cmd, r = self._commanded.get(vid), res.get(vid)
            if vid in out or cmd is None or r is None or _VAR_LANEPOSITION not in r:
                continue
            before, (xc, yc) = cmd
            x, y = r[_VAR_POSITION]
            off = math.hypot(x - xc, y - yc)
            if off > MOVE_TOLERANCE:
                out[vid] = f"moved {off:.2f} m from the commanded pose"
                self._jump_speed[vid] = before[_VAR_SPEED]
                continue
            lane = r[_VAR_LANE_ID]
            if not lane or lane != before[_VAR_LANE_ID] or _VAR_LANEPOSITION not in before:
                continue
            along = abs(r[_VAR_LANEPOSITION] - before[_VAR_LANEPOSITION]) / dt
            if abs(r[_VAR_SPEED] - along) > SPEED_TOLERANCE:
                out[vid] = f"speed {r[_VAR_SPEED]:.2f} m/s, progress {along:.2f} m/s"
        return out

    def rerouted(self, ids: Sequence[str], followed: Mapping[str, Sequence[str]]
                 ) -> dict[str, tuple[str, ...]]:
        """Of the controlled ``ids``, those whose route the user changed, with the new route.
        ``followed``: the edges each one's reference path runs along. A ``keepRoute=2`` move of
        the bridge's own replaces a route that does not continue from where it put the vehicle,
        by the edge it is on alone or by a route along the followed edges to the same end, whose
        first edge may be another where the move put the vehicle on another movement's internal
        lane (SUMO starts the route at that lane's incoming edge); any other new route is the
        user's."""
        out: dict[str, tuple[str, ...]] = {}
        v, res, vid = self._vehicle, self._results, None
        try:
            for vid in ids:
                old, r = self._route_id.get(vid), res.get(vid)
                if old is None or r is None or r.get(_VAR_ROUTE_ID, old) == old:
                    continue
                self._route_id[vid] = r[_VAR_ROUTE_ID]
                route = tuple(v.getRoute(vid))
                edge = v.getRoadID(vid) if r[_VAR_LANE_ID] else ""
                ref = followed[vid]
                # on an internal lane SUMO starts the route at that lane's incoming edge
                along = route[1:] if edge.startswith(":") else route
                if (len(route) == 1 and route[0] == edge) or \
                        (route[-1] == ref[-1] and set(along) <= set(ref)):
                    continue
                prev = self._taken_over.get(vid)
                if prev is not None:
                    prev.route = route  # a release keeps the user's route
                out[vid] = route
        except self._errors as exc:
            raise self._error("reading the vehicle's route failed", vid, exc) from exc
        return out

    def let_go(self, vid: str, v_max: float | None = None) -> None:
        """Stop controlling a vehicle where it is, for the user: a taken-over one gets back its
        speed and lane change modes, speeds and decelerations (as :meth:`release`, without a move
        or a route); one the bridge inserted gets SUMO's default modes and ``v_max`` as its
        maxSpeed (its vType's is uncapped). One the user moved keeps the speed it had before the
        move: SUMO takes a move's distance per step for its speed (300 m/s for 30 m in 0.1 s)."""
        v = self._vehicle
        prev = self._taken_over.pop(vid, None)
        jump = self._jump_speed.pop(vid, None)
        self._added.pop(vid, None)
        self._commanded.pop(vid, None)
        self._route_id.pop(vid, None)
        try:
            if jump is not None:
                v.setPreviousSpeed(vid, jump)
            if prev is None:
                v.setSpeedMode(vid, SPEED_MODE_DEFAULT)
                v.setLaneChangeMode(vid, LANE_CHANGE_MODE_DEFAULT)
                if v_max is not None:
                    v.setMaxSpeed(vid, float(v_max))
                return
            restore(v, vid, prev)
        except self._errors as exc:
            raise self._error("letting the vehicle go failed", vid, exc) from exc
