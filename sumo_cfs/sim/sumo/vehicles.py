"""The controlled vehicles of a :class:`~sumo_cfs.sim.sumo.session.SumoSession`: their vType, inserting,
taking over, moving, handing back and removing them (see the session's module docstring for the
SUMO behaviour relied on). A mixin: the session holds the state these methods share."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from sumo_cfs.sim.coords import front, sumo_angle, to_sumo
from sumo_cfs.sim.sumo.state import SessionState
from sumo_cfs.sim.sumo.sumo_api import (
    _INVALID_DOUBLE,
    _UNCAPPED_DECEL,
    _UNCAPPED_MAX_SPEED,
    _UNCAPPED_SPEED_FACTOR,
    CONTROLLED_TYPE,
    LANE_CHANGE_MODE_ALL_OFF,
    SPEED_MODE_ALL_CHECKS_OFF,
    SumoError,
    VehicleInfo,
    _Previous,
    unwrapped,
)
from sumo_cfs.vehicle.compiled import sumo_poses


class VehicleControl(SessionState):
    """Controlled-vehicle methods of :class:`~sumo_cfs.sim.sumo.session.SumoSession`."""

    def define_controlled_type(
        self,
        type_id: str = CONTROLLED_TYPE,
        length: float = 3.8,
        width: float = 2.0,
        *,
        min_gap: float = 0.0,
        base_type: str = "DEFAULT_VEHTYPE",
        accel: float | None = None,
        decel: float | None = None,
        emergency_decel: float | None = None,
        color: tuple[int, int, int, int] | None = None,
    ) -> str:
        """Create the vType of the controlled vehicles as a copy of ``base_type``; returns its id.

        Defaults: the paper's rectangle (length ``2 l = 3.8`` m, width ``2 w = 2.0`` m),
        ``minGap`` 0, and a ``maxSpeed`` of 1000 m/s with ``speedFactor`` 100 and ``speedDev`` 0,
        so that SUMO never caps the reported speed of a moved vehicle (cap = min(maxSpeed,
        speedFactor x lane speed, speedFactor x desiredMaxSpeed); the passenger class's
        desiredMaxSpeed is 2778 m/s). ``accel``/``decel``/``emergency_decel`` keep the base
        type's values unless given: followers use them to judge the controlled vehicle, and a
        moveToXY step implying a deceleration above ``decel`` makes SUMO warn of emergency braking.
        """
        self._check_open()
        vt = self._api.vehicletype
        try:
            vt.copy(base_type, type_id)
            vt.setLength(type_id, float(length))
            vt.setWidth(type_id, float(width))
            vt.setMinGap(type_id, float(min_gap))
            vt.setMaxSpeed(type_id, _UNCAPPED_MAX_SPEED)
            vt.setSpeedFactor(type_id, _UNCAPPED_SPEED_FACTOR)
            vt.setSpeedDeviation(type_id, 0.0)
            if accel is not None:
                vt.setAccel(type_id, float(accel))
            if decel is not None:
                vt.setDecel(type_id, float(decel))
            if emergency_decel is not None:
                vt.setEmergencyDecel(type_id, float(emergency_decel))
            if color is not None:
                vt.setColor(type_id, tuple(color))
        except self._errors as exc:
            raise self._error(f"defining vType {type_id!r} failed", None, exc) from exc
        self._type_lengths[type_id] = float(length)
        return type_id

    def _type_length(self, type_id: str) -> float:
        """A vType's length [m], cached for the types this session defined."""
        length = self._type_lengths.get(type_id)
        if length is None:
            length = self._type_lengths[type_id] = float(self._api.vehicletype.getLength(type_id))
        return length

    def add_controlled(
        self,
        vid: str,
        edges: Sequence[str],
        x: float,
        y: float,
        theta: float,
        speed: float,
        type_id: str = CONTROLLED_TYPE,
        lane_index: int | None = None,
        *,
        keep_route: int = 2,
    ) -> None:
        """Insert a controlled vehicle with its centre at (x, y), heading ``theta``, ``speed``.

        ``edges`` is the vehicle's full route (a route that ends early makes the vehicle vanish
        at its end). The vehicle is added with ``departSpeed=speed`` (a 0 depart speed for a moving
        vehicle gives a one-step acceleration spike), ``departLane``/``departPos`` where the front
        bumper lies (``simulation.convertRoad``) or ``lane_index``, speed mode
        :data:`SPEED_MODE_ALL_CHECKS_OFF` and lane change mode :data:`LANE_CHANGE_MODE_ALL_OFF`;
        then ``moveToXY`` inserts it at the pose before the next step. The vType should come from
        :meth:`define_controlled_type` (else the reported speed may be capped).
        """
        self._check_open()
        edges = list(edges)
        if not edges:
            raise ValueError("add_controlled needs the vehicle's route (a non-empty list of edges)")
        if not speed >= 0:
            raise ValueError(f"speed must be >= 0, got {speed!r}")
        try:
            length = self._type_length(type_id)
            xf, yf = front(x, y, theta, length)
            depart_lane, depart_pos = "best", "base"
            try:
                edge, pos, index = self._sim.convertRoad(xf, yf)
            except self._errors:  # off the network: moveToXY with keepRoute=2 may still place it
                edge, pos, index = "", 0.0, -1
            if edge == edges[0]:
                lane_length = self._api.lane.getLength(f"{edge}_{index}")
                depart_pos = repr(min(max(float(pos), 0.0), lane_length))
                depart_lane = str(index)
            if lane_index is not None:
                depart_lane = str(int(lane_index))
            route_id = f"sumo_cfs_route_{vid}_{next(self._route_ids)}"
            self._api.route.add(route_id, edges)
            self._vehicle.add(
                vid, route_id, typeID=type_id, depart="now", departLane=depart_lane,
                departPos=depart_pos, departSpeed=repr(float(speed)),
            )  # fmt: skip
        except self._errors as exc:
            raise self._error("adding the controlled vehicle failed", vid, exc) from exc
        try:
            self._vehicle.setSpeedMode(vid, SPEED_MODE_ALL_CHECKS_OFF)
            self._vehicle.setLaneChangeMode(vid, LANE_CHANGE_MODE_ALL_OFF)
            self._moved = True
            self._vehicle.moveToXY(vid, "", -1, xf, yf, sumo_angle(theta), keep_route)
        except self._errors as exc:
            with contextlib.suppress(*self._errors):
                self._vehicle.remove(vid)
            raise self._error("placing the controlled vehicle failed", vid, exc) from exc
        self._lengths[vid] = length
        self._added[vid] = None

    def add_driven(self, vid: str, edges: Sequence[str], x: float, y: float, theta: float,
                   speed: float, v_des: float, type_id: str, lane_index: int | None = None) -> None:
        """Insert a vehicle that SUMO drives (the ``sumo`` baseline) where a controlled one would
        start: centre (x, y), heading ``theta``, ``speed``; SUMO's models drive it at up to
        ``v_des`` [m/s] along ``edges`` (see :meth:`request_lane` for a target lane)."""
        self._check_open()
        try:
            length = self._type_length(type_id)
            xf, yf = front(x, y, theta, length)
            edge, pos, index = self._sim.convertRoad(xf, yf)
            if edge != edges[0]:
                raise SumoError(f"its start ({x:.2f}, {y:.2f}) is not on its first edge {edges[0]!r} "
                                "(SUMO drives vehicles only on lanes)", vid, self._time)
            route_id = f"sumo_cfs_route_{vid}_{next(self._route_ids)}"
            self._api.route.add(route_id, list(edges))
            lane = index if lane_index is None else int(lane_index)
            self._vehicle.add(vid, route_id, typeID=type_id, depart="now", departLane=str(lane),
                              departPos=repr(max(float(pos), 0.0)), departSpeed=repr(float(speed)))
            self._vehicle.setMaxSpeed(vid, float(v_des))
        except self._errors as exc:
            raise self._error("adding the SUMO-driven vehicle failed", vid, exc) from exc
        self._lengths[vid] = length

    def request_lane(self, vid: str, lane: int) -> None:
        """Ask SUMO's lane-change model to take an inserted vehicle to ``lane`` and keep it there
        (``changeLane`` for the whole run); SUMO changes when it finds the gap. (Only after the
        vehicle's first step: SUMO 1.28 crashes on changeLane for a vehicle not yet inserted.)"""
        self._check_open()
        try:
            self._vehicle.changeLane(vid, int(lane), 1e9)
        except self._errors as exc:
            raise self._error("changeLane failed", vid, exc) from exc

    def take_over(self, vid: str, uncap_speed: bool = True, own_decel: bool = False) -> None:
        """Hand a SUMO-driven vehicle to the planners (undo with :meth:`release`).

        Sets speed mode :data:`SPEED_MODE_ALL_CHECKS_OFF` (32) and lane change mode
        :data:`LANE_CHANGE_MODE_ALL_OFF` (0), remembering the previous modes; with ``uncap_speed``
        also the vehicle's own ``maxSpeed``/``speedFactor`` (as in the controlled vType), so
        that its reported speed is not capped while it is moved, and its decelerations, so that
        SUMO does not warn of "emergency braking" it infers from moves it does not make itself.
        ``own_decel``: its ``decel`` stays its vType's (only ``emergencyDecel``, which alone
        triggers that warning, is uncapped): SUMO's drivers behind it and inserted behind it
        assume their leader can brake at its ``decel``, and at 1000 m/s^2 they took it for a car
        that stops at once, followed it at a crawl and inserted behind it at a few m/s.
        """
        self._check_open()
        if vid in self._taken_over or vid in self._added:
            raise ValueError(f"vehicle {vid!r} is controlled already")
        v = self._vehicle
        try:
            prev = _Previous(v.getSpeedMode(vid), v.getLaneChangeMode(vid), None, None,
                             route=tuple(v.getRoute(vid)))
            if uncap_speed:
                prev.max_speed, prev.speed_factor = v.getMaxSpeed(vid), v.getSpeedFactor(vid)
                prev.decel, prev.emergency_decel = v.getDecel(vid), v.getEmergencyDecel(vid)
            self._length(vid)
            v.setSpeedMode(vid, SPEED_MODE_ALL_CHECKS_OFF)
            v.setLaneChangeMode(vid, LANE_CHANGE_MODE_ALL_OFF)
            if uncap_speed:
                v.setMaxSpeed(vid, _UNCAPPED_MAX_SPEED)
                v.setSpeedFactor(vid, _UNCAPPED_SPEED_FACTOR)
                if not own_decel:
                    v.setDecel(vid, _UNCAPPED_DECEL)
                v.setEmergencyDecel(vid, _UNCAPPED_DECEL)
        except self._errors as exc:
            raise self._error("take_over failed", vid, exc) from exc
        self._taken_over[vid] = prev

    def max_speed(self, vid: str) -> float:
        """The vehicle's own ``maxSpeed`` [m/s] (as it was before :meth:`take_over` uncapped it)."""
        prev = self._taken_over.get(vid)
        if prev is not None and prev.max_speed is not None:
            return prev.max_speed
        try:
            return float(self._vehicle.getMaxSpeed(vid))
        except self._errors as exc:
            raise self._error("vehicle.getMaxSpeed failed", vid, exc) from exc

    def dynamics(self, vid: str) -> tuple[float, float, float, float]:
        """The vehicle's own ``accel``, ``decel``, ``emergencyDecel`` [m/s^2] and ``maxSpeed``
        [m/s] (as they were before :meth:`take_over` uncapped them)."""
        prev = self._taken_over.get(vid)
        v = self._vehicle
        try:
            if prev is not None and prev.decel is not None and prev.emergency_decel is not None:
                decel, emergency = prev.decel, prev.emergency_decel
            else:
                decel, emergency = float(v.getDecel(vid)), float(v.getEmergencyDecel(vid))
            return float(v.getAccel(vid)), decel, emergency, self.max_speed(vid)
        except self._errors as exc:
            raise self._error("reading the vehicle's vType limits failed", vid, exc) from exc

    def describe(self, vid: str) -> VehicleInfo:
        """A vehicle's type, route, lane index, its lane's speed limit and its size, as of the last
        step."""
        self._check_open()
        v = self._vehicle
        try:
            lane = v.getLaneID(vid)
            return VehicleInfo(v.getTypeID(vid), tuple(v.getRoute(vid)), v.getLaneIndex(vid),
                               self._api.lane.getMaxSpeed(lane) if lane else math.nan,
                               self._length(vid), float(v.getWidth(vid)),
                               v.getVehicleClass(vid))
        except self._errors as exc:
            raise self._error("reading the vehicle failed", vid, exc) from exc

    def controlled(self) -> tuple[str, ...]:
        """Vehicles currently controlled (added with :meth:`add_controlled` or taken over)."""
        return (*self._added, *self._taken_over)

    def move(
        self, vid: str, x: float, y: float, theta: float, edge: str = "", lane: int = -1, keep_route: int = 2
    ) -> None:
        """Put the vehicle's centre at (x, y) with heading ``theta`` [rad] during the next step.

        Converts centre -> front bumper and theta -> SUMO angle, then ``vehicle.moveToXY(vid, edge,
        lane, x_front, y_front, angle, keep_route)``. ``edge``/``lane`` are optional hints that
        resolve ambiguous positions (junctions, bridges). ``keep_route`` 2 keeps the exact pose
        (also off-road); 3 maps only onto the route's edges.
        """
        if self._closed:
            raise SumoError("the SUMO session is closed", vid, self._time)
        try:
            self._move(vid, x, y, theta, edge, lane, keep_route)
        except self._errors as exc:
            raise self._error("moveToXY failed", vid, exc) from exc

    def _move(self, vid: str, x: float, y: float, theta: float, edge: str = "", lane: int = -1,
              keep_route: int = 2) -> None:
        xf, yf, angle = to_sumo(x, y, theta, self._length(vid))
        self._moved = True
        self._vehicle.moveToXY(vid, edge, lane, xf, yf, angle, keep_route)

    def move_all(self, ids: Sequence[str], x: Any, y: Any, theta: Any) -> None:
        """:meth:`move` for every vehicle of ``ids`` (columns ``x, y, theta``), without hints: the
        front bumpers and SUMO angles of all in one compiled pass (:func:`sumo_poses`, the same
        operations as :meth:`_move`), then one ``moveToXY`` each, as libsumo has no call for many."""
        if self._closed:
            raise SumoError("the SUMO session is closed", None, self._time)
        n = len(ids)
        xf, yf, angle = np.empty(n), np.empty(n), np.empty(n)
        sumo_poses(np.asarray(x, dtype=float), np.asarray(y, dtype=float),
                   np.asarray(theta, dtype=float), self._half_lengths(ids), xf, yf, angle)
        vid, move = None, unwrapped(self._vehicle, "moveToXY")
        self._moved = True
        try:
            for vid, a, b, c in zip(ids, xf.tolist(), yf.tolist(), angle.tolist(), strict=True):
                move(vid, "", -1, a, b, c, 2)
        except self._errors as exc:
            raise self._error("moveToXY failed", vid, exc) from exc
        if not self._owned:  # what the step after it should show (sim/sumo/watching.py)
            res = self._results
            self._commanded = {vid: (r, (a, b)) for vid, a, b in
                               zip(ids, xf.tolist(), yf.tolist(), strict=True)
                               if (r := res.get(vid)) is not None}

    def _half_lengths(self, ids: Sequence[str]) -> np.ndarray:
        """Half the lengths of ``ids`` (as :meth:`_move` takes them), from the session's cache in
        one pass while all are in it (the lookup per vehicle cost more than the arithmetic)."""
        try:
            length = np.fromiter(map(self._lengths.__getitem__, ids), dtype=float, count=len(ids))
        except KeyError:
            length = np.array([self._length(vid) for vid in ids], dtype=float)
        return 0.5 * length

    def remove(self, vid: str) -> None:
        """Remove a vehicle from the simulation (an off-road one at the next step).

        SUMO 1.28 crashes (segmentation fault) when a vehicle that is off the road is removed while
        ``--tripinfo-output`` is on. Such a vehicle is first moved back onto the start of its
        route's first lane and removed right after the next step; until then it is in no list.
        """
        self._check_open()
        try:
            self._unsubscribe(vid)
            if self._vehicle.getLaneID(vid) == "":
                edge = self._vehicle.getRoute(vid)[0]
                x, y = self._api.lane.getShape(f"{edge}_0")[0]
                self._moved = True
                self._vehicle.moveToXY(vid, edge, 0, x, y, _INVALID_DOUBLE, 1)
                self._parked.add(vid)
            else:
                self._vehicle.remove(vid)
            self._gone.add(vid)
        except self._errors as exc:
            raise self._error("removing the vehicle failed", vid, exc) from exc
        finally:
            self._forget(vid)

