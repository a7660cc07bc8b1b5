"""SUMO's answers the readers need (signals, junctions, long stops, the executed bounds, which
vehicles may be taken over), asked of the running simulation: a mixin of
:class:`~sumo_cfs.sim.sumo.session.SumoSession`, so that no code outside :mod:`sumo_cfs.sim.sumo`
calls libsumo or traci. Each call is SUMO's getter of the same name, its errors raised as
:class:`~sumo_cfs.sim.sumo.sumo_api.SumoError` naming the vehicle and the time."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from sumo_cfs.sim.sumo.state import SessionState


class Queries(SessionState):
    """Getters of :class:`~sumo_cfs.sim.sumo.session.SumoSession` for the readers."""

    def _ask(self, what: str, get: Callable[..., Any], key: str, *args: Any) -> Any:
        """``get(key, *args)``; an error names the vehicle, or the lane or signal ``key``."""
        try:
            return get(key, *args)
        except self._errors as exc:
            if what.startswith("vehicle."):
                raise self._error(f"{what} failed", key, exc) from exc
            raise self._error(f"{what}({key!r}) failed", None, exc) from exc

    def waiting_time(self, vid: str) -> float:
        """How long the vehicle has been standing [s] (``vehicle.getWaitingTime``)."""
        return float(self._ask("vehicle.getWaitingTime", self._vehicle.getWaitingTime, vid))

    def next_tls(self, vid: str) -> Any:
        """The signals ahead on its route: (tls id, link index, distance, state) each
        (``vehicle.getNextTLS``)."""
        return self._ask("vehicle.getNextTLS", self._vehicle.getNextTLS, vid)

    def next_links(self, vid: str) -> Any:
        """The links ahead on its route (``vehicle.getNextLinks``)."""
        return self._ask("vehicle.getNextLinks", self._vehicle.getNextLinks, vid)

    def lane_position(self, vid: str) -> float:
        """Its front bumper's position along its lane [m] (``vehicle.getLanePosition``)."""
        return float(self._ask("vehicle.getLanePosition", self._vehicle.getLanePosition, vid))

    def leader(self, vid: str, dist: float) -> Any:
        """Its leader within ``dist`` and the gap net of its minGap, or an empty answer
        (``vehicle.getLeader``)."""
        return self._ask("vehicle.getLeader", self._vehicle.getLeader, vid, dist)

    def min_gap(self, vid: str) -> float:
        """Its vType's standstill gap [m] (``vehicle.getMinGap``)."""
        return float(self._ask("vehicle.getMinGap", self._vehicle.getMinGap, vid))

    def vehicle_length(self, vid: str) -> float:
        """Its length [m] (``vehicle.getLength``)."""
        return float(self._ask("vehicle.getLength", self._vehicle.getLength, vid))

    def speed(self, vid: str) -> float:
        """Its speed [m/s] (``vehicle.getSpeed``)."""
        return float(self._ask("vehicle.getSpeed", self._vehicle.getSpeed, vid))

    def decel(self, vid: str, emergency: bool = False) -> float:
        """Its vType's deceleration, or emergency deceleration [m/s^2]."""
        if emergency:
            return float(self._ask("vehicle.getEmergencyDecel", self._vehicle.getEmergencyDecel, vid))
        return float(self._ask("vehicle.getDecel", self._vehicle.getDecel, vid))

    def vehicle_class(self, vid: str) -> str:
        """Its vehicle class (``vehicle.getVehicleClass``)."""
        return self._ask("vehicle.getVehicleClass", self._vehicle.getVehicleClass, vid)

    def stops(self, vid: str) -> Any:
        """The stops left in its plan (``vehicle.getStops``)."""
        return self._ask("vehicle.getStops", self._vehicle.getStops, vid)

    def lane_length(self, lane: str) -> float:
        """The lane's length [m] (``lane.getLength``)."""
        return float(self._ask("lane.getLength", self._api.lane.getLength, lane))

    def lane_shape(self, lane: str) -> Any:
        """The lane's centreline points (``lane.getShape``)."""
        return self._ask("lane.getShape", self._api.lane.getShape, lane)

    def controlled_links(self, tls: str) -> Any:
        """Per link index of the signal, its (incoming, outgoing, via) lanes
        (``trafficlight.getControlledLinks``)."""
        return self._ask("trafficlight.getControlledLinks",
                         self._api.trafficlight.getControlledLinks, tls)

    def next_switch(self, tls: str) -> float:
        """The time of the signal's next switch [s] (``trafficlight.getNextSwitch``)."""
        return float(self._ask("trafficlight.getNextSwitch", self._api.trafficlight.getNextSwitch, tls))

    def signal_state(self, tls: str) -> str:
        """The signal's state per link, e.g. ``"GrrG"`` (``trafficlight.getRedYellowGreenState``)."""
        return self._ask("trafficlight.getRedYellowGreenState",
                         self._api.trafficlight.getRedYellowGreenState, tls)
