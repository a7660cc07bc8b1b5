"""What the session speaks to SUMO with: the libsumo/traci API subset, its constants, errors and
result types. Shared by :mod:`sumo_cfs.sim.sumo.session` (life cycle, stepping, reading) and
:mod:`sumo_cfs.sim.sumo.vehicles` (controlled vehicles); nothing here runs SUMO."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Container, Sequence
from dataclasses import dataclass
from typing import Any, Literal, NamedTuple, Protocol, runtime_checkable

import numpy as np

from sumo_cfs.sim.coords import centre_columns, from_sumo

# --- speed mode / lane change mode ---------------------------------------------------------------
# TraCI docs, "Change Vehicle State", speed mode (0xb3): a bitset, bit0 = regard safe speed,
# bit1 = regard maximum acceleration, bit2 = regard maximum deceleration, bit3 = regard right of way
# at intersections (foes approaching), bit4 = brake hard to avoid passing a red light, bit5 =
# *disregard* right of way within intersections (inverted semantics). "Setting the bit enables the
# check"; documented examples: default 31 = 0b011111, "most checks off (legacy)" 0, "all checks
# off" 32 = 0b100000.
SPEED_MODE_ALL_CHECKS_OFF = 32
"""Speed mode of controlled vehicles: every check off, including right of way inside junctions."""
SPEED_MODE_DEFAULT = 31
"""SUMO's default speed mode (all checks on)."""

# Lane change mode (0xb6): bit1..0 strategic, bit3..2 cooperative, bit5..4 speed gain, bit7..6 keep
# right (00 = never, 01 = unless in conflict with TraCI, 10 = even if overriding TraCI), bit9..8
# how TraCI requests respect others (00 = not at all), bit11..10 sublane changes (00 = never).
# 0 disables every autonomous lane change of SUMO's model; default 1621 = 0b011001010101.
LANE_CHANGE_MODE_ALL_OFF = 0
"""Lane change mode of controlled vehicles: SUMO's lane-change model never acts on its own."""
LANE_CHANGE_MODE_DEFAULT = 1621
"""SUMO's default lane change mode."""

CONTROLLED_TYPE = "sumo_cfs_controlled"
"""Default vType id of the controlled vehicles (see :meth:`SumoSession.define_controlled_type`)."""

_UNCAPPED_MAX_SPEED = 1000.0  # m/s
_UNCAPPED_SPEED_FACTOR = 100.0  # x lane speed limit
_UNCAPPED_DECEL = 1000.0  # m/s^2: moved vehicles do not brake, SUMO must not warn that they do
_INVALID_DOUBLE = -1073741824.0  # libsumo/traci INVALID_DOUBLE_VALUE


# --- errors -------------------------------------------------------------------------------------
def unwrapped(domain: Any, name: str) -> Callable[..., Any]:
    """``domain.name`` (a TraCI domain's method, e.g. ``vehicle.moveToXY``); for libsumo's, the
    compiled function its static method forwards all arguments to (``_libsumo.vehicle_moveToXY``):
    the same call without the wrapper's Python frame (0.2 us of the 1-2 us of a moveToXY)."""
    if getattr(domain, "__module__", None) == "libsumo.libsumo":
        fn = getattr(sys.modules.get("libsumo._libsumo"), f"{domain.__name__}_{name}", None)
        if fn is not None:
            return fn
    return getattr(domain, name)


class SumoError(Exception):
    """A SUMO/TraCI error raised inside a :class:`SumoSession` method (the original is ``__cause__``).

    Attributes:
        vehicle: id of the vehicle the failing call was about, if any.
        time: simulation time [s] when it failed, if known.
    """

    def __init__(self, message: str, vehicle: str | None = None, time: float | None = None,
                 detail: str | None = None) -> None:
        self.vehicle = vehicle
        self.time = time
        self.detail = detail or message
        """Everything known: for a failed start, the SUMO command and SUMO's whole output."""
        if vehicle is None and time is None:  # a start error: SUMO's reason alone
            super().__init__(message)
            return
        who = "no vehicle" if vehicle is None else f"vehicle {vehicle!r}"
        when = "time unknown" if time is None else f"t = {time:g} s"
        super().__init__(f"{message} [{who}, {when}]")


class LibsumoBusyError(RuntimeError):
    """A second libsumo simulation was requested while one is open in this process."""


# --- the API subset the session uses (satisfied by the libsumo module and a traci Connection) ----
@runtime_checkable
class SimulationDomain(Protocol):
    def getTime(self) -> float: ...
    def getDeltaT(self) -> float: ...
    def getDepartedIDList(self) -> Sequence[str]: ...
    def getArrivedIDList(self) -> Sequence[str]: ...
    def getStartingTeleportIDList(self) -> Sequence[str]: ...
    def getEndingTeleportIDList(self) -> Sequence[str]: ...
    def getCollisions(self) -> Sequence[Any]: ...
    def convertRoad(self, x: float, y: float, isGeo: bool = ..., vClass: str = ..., /) -> Any: ...
    def subscribe(self, varIDs: Any = ..., /) -> Any: ...
    def getSubscriptionResults(self) -> Any: ...


@runtime_checkable
class VehicleDomain(Protocol):
    def getIDList(self) -> Sequence[str]: ...
    def add(self, vehID: str, routeID: str, *args: Any, **kwargs: Any) -> None: ...
    def remove(self, vehID: str, reason: int = ..., /) -> None: ...
    def moveToXY(
        self, vehID: str, edgeID: str, laneIndex: int, x: float, y: float, angle: float = ...,
        keepRoute: int = ..., /,
    ) -> None: ...  # fmt: skip
    def changeLane(self, vehID: str, laneIndex: int, duration: float, /) -> None: ...
    def getPosition(self, vehID: str, /) -> tuple[float, float]: ...
    def getAngle(self, vehID: str, /) -> float: ...
    def getSpeed(self, vehID: str, /) -> float: ...
    def getLaneID(self, vehID: str, /) -> str: ...
    def getRoute(self, vehID: str, /) -> Sequence[str]: ...
    def setRoute(self, vehID: str, edgeList: list[str], /) -> None: ...
    def getRoadID(self, vehID: str, /) -> str: ...
    def setPreviousSpeed(self, vehID: str, speed: float, /) -> None: ...
    def getTypeID(self, vehID: str, /) -> str: ...
    def getLaneIndex(self, vehID: str, /) -> int: ...
    def getLength(self, vehID: str, /) -> float: ...
    def getWidth(self, vehID: str, /) -> float: ...
    def getVehicleClass(self, vehID: str, /) -> str: ...
    def getWaitingTime(self, vehID: str, /) -> float: ...
    def getNextTLS(self, vehID: str, /) -> Sequence[tuple[str, int, float, str]]: ...
    def getNextLinks(self, vehID: str, /) -> Sequence[Any]: ...
    def getLanePosition(self, vehID: str, /) -> float: ...
    def getLeader(self, vehID: str, dist: float = ..., /) -> tuple[str, float] | None: ...
    def getMinGap(self, vehID: str, /) -> float: ...
    def getStops(self, vehID: str, limit: int = ..., /) -> Sequence[Any]: ...
    def getSpeedMode(self, vehID: str, /) -> int: ...
    def setSpeedMode(self, vehID: str, speedMode: int, /) -> None: ...
    def getLaneChangeMode(self, vehID: str, /) -> int: ...
    def setLaneChangeMode(self, vehID: str, laneChangeMode: int, /) -> None: ...
    def getMaxSpeed(self, vehID: str, /) -> float: ...
    def setMaxSpeed(self, vehID: str, speed: float, /) -> None: ...
    def getSpeedFactor(self, vehID: str, /) -> float: ...
    def setSpeedFactor(self, vehID: str, factor: float, /) -> None: ...
    def getAccel(self, vehID: str, /) -> float: ...
    def getDecel(self, vehID: str, /) -> float: ...
    def setDecel(self, vehID: str, decel: float, /) -> None: ...
    def getEmergencyDecel(self, vehID: str, /) -> float: ...
    def setEmergencyDecel(self, vehID: str, decel: float, /) -> None: ...
    def subscribe(self, objectID: str, varIDs: Any = ..., /) -> Any: ...
    def getSubscriptionResults(self, objectID: str, /) -> Any: ...


@runtime_checkable
class RouteDomain(Protocol):
    def add(self, routeID: str, edges: list[str], /) -> None: ...
    def getIDList(self) -> Sequence[str]: ...


@runtime_checkable
class VehicleTypeDomain(Protocol):
    def getIDList(self) -> Sequence[str]: ...
    def copy(self, origTypeID: str, newTypeID: str, /) -> None: ...
    def getLength(self, typeID: str, /) -> float: ...
    def setLength(self, typeID: str, length: float, /) -> None: ...
    def setWidth(self, typeID: str, width: float, /) -> None: ...
    def setMinGap(self, typeID: str, minGap: float, /) -> None: ...
    def setMaxSpeed(self, typeID: str, speed: float, /) -> None: ...
    def setSpeedFactor(self, typeID: str, factor: float, /) -> None: ...
    def setSpeedDeviation(self, typeID: str, deviation: float, /) -> None: ...
    def setAccel(self, typeID: str, accel: float, /) -> None: ...
    def setDecel(self, typeID: str, decel: float, /) -> None: ...
    def setEmergencyDecel(self, typeID: str, decel: float, /) -> None: ...
    def setColor(self, typeID: str, color: tuple[int, ...], /) -> None: ...


@runtime_checkable
class LaneDomain(Protocol):
    def getMaxSpeed(self, laneID: str, /) -> float: ...
    def getLength(self, laneID: str, /) -> float: ...
    def getWidth(self, laneID: str, /) -> float: ...
    def getShape(self, laneID: str, /) -> Sequence[tuple[float, float]]: ...
    def getEdgeID(self, laneID: str, /) -> str: ...
    def getLinks(self, laneID: str, /) -> Sequence[Any]: ...


@runtime_checkable
class EdgeDomain(Protocol):
    def getLaneNumber(self, edgeID: str, /) -> int: ...


@runtime_checkable
class TrafficLightDomain(Protocol):
    def getControlledLinks(self, tlsID: str, /) -> Sequence[Sequence[tuple[str, str, str]]]: ...
    def getNextSwitch(self, tlsID: str, /) -> float: ...
    def getRedYellowGreenState(self, tlsID: str, /) -> str: ...


@runtime_checkable
class SumoAPI(Protocol):
    """The part of the libsumo / traci API the project uses.

    Satisfied by the ``libsumo`` module itself and by a ``traci.connection.Connection`` (whose
    domains are per-connection objects). The session exposes the one it drives as
    :attr:`SumoSession.api`.
    """

    simulation: SimulationDomain
    vehicle: VehicleDomain
    route: RouteDomain
    vehicletype: VehicleTypeDomain
    lane: LaneDomain
    edge: EdgeDomain
    trafficlight: TrafficLightDomain

    def simulationStep(self, step: float = ..., /) -> Any: ...
    def close(self) -> Any: ...


# --- results ------------------------------------------------------------------------------------
class VehicleInfo(NamedTuple):
    """What the bridge needs to take a SUMO vehicle over."""

    type_id: str
    route: tuple[str, ...]  # edge ids
    lane_index: int
    lane_speed: float  # speed limit of its lane [m/s] (NaN off the road)
    length: float  # its vType's length [m]
    width: float  # its vType's width [m]
    vclass: str = "passenger"  # its vType's vClass


class VehicleState(NamedTuple):
    """A vehicle's state in the planners' convention (centre, heading CCW from +x in rad)."""

    x: float
    y: float
    theta: float
    speed: float
    """SUMO's reported speed [m/s] (see the module docstring for how it is computed)."""
    lane_id: str
    """SUMO lane id, ``''`` when off-road (moved off the network with ``keepRoute=2``)."""


class BackgroundState(NamedTuple):
    """:class:`VehicleState` plus the vehicle's size, for SUMO's own (uncontrolled) vehicles."""

    x: float
    y: float
    theta: float
    speed: float
    lane_id: str
    length: float
    width: float


class Traffic(NamedTuple):
    """SUMO's own vehicles at one step, as columns (the fields of :class:`BackgroundState`)."""

    ids: list[str]
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    speed: np.ndarray
    lanes: list[str]
    length: np.ndarray
    width: np.ndarray

    def without(self, drop: Container[str]) -> Traffic:
        """The same step without the vehicles in ``drop``."""
        if not any(map(drop.__contains__, self.ids)):  # the usual case, at C speed
            return self
        keep = np.array([v not in drop for v in self.ids], dtype=bool)
        return Traffic([v for v, k in zip(self.ids, keep, strict=True) if k],
                       *(c[keep] for c in self[1:5]),
                       [ln for ln, k in zip(self.lanes, keep, strict=True) if k],
                       self.length[keep], self.width[keep])

    def states(self) -> dict[str, BackgroundState]:
        """The same vehicles as ``{id: BackgroundState}``."""
        return {vid: BackgroundState(*row) for vid, *row in
                zip(self.ids, self.x.tolist(), self.y.tolist(), self.theta.tolist(),
                    self.speed.tolist(), self.lanes, self.length.tolist(), self.width.tolist(),
                    strict=True)}


_NONE = np.zeros(0)
_NONE.setflags(write=False)
EMPTY_TRAFFIC = Traffic([], _NONE, _NONE, _NONE, _NONE, [], _NONE, _NONE)
"""No vehicles (shared: not to be changed)."""


@dataclass(frozen=True)
class Collision:
    """A collision as SUMO reported it, once per episode per overlapping pair.

    ``time`` is SUMO's time of the collision, the begin of the step in which it happened: the same
    value as in ``--collision-output`` and SUMO's warning. The overlapping poses are the ones the
    getters return after that step, at ``observed_at = time + step length`` (= session time).
    """

    collider: str
    victim: str
    type: str
    """SUMO's collision type: ``collision`` (rear-end), ``frontal``, ``junction``, ..."""
    time: float
    observed_at: float
    lane: str
    pos: float


@dataclass(frozen=True)
class Teleports:
    """Vehicles that started / ended a teleport in the last step; ``len()`` counts the started ones."""

    starting: tuple[str, ...] = ()
    ending: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.starting)


@dataclass
class _Previous:
    """What :meth:`SumoSession.take_over` changed, so that :meth:`SumoSession.release` restores it."""

    speed_mode: int
    lane_change_mode: int
    max_speed: float | None
    speed_factor: float | None
    decel: float | None = None
    emergency_decel: float | None = None
    route: tuple[str, ...] = ()  # its SUMO route (edge ids), which a keepRoute=2 move may replace


# traci variable ids for the per-vehicle subscription (traci.constants): position, angle, speed,
# lane id. Sizes are read once per vehicle: subscribing them too makes the per-step fetch slower.
_VAR_POSITION, _VAR_ANGLE, _VAR_SPEED, _VAR_LANE_ID = 0x42, 0x43, 0x40, 0x51
_STATE_VARS = (_VAR_POSITION, _VAR_ANGLE, _VAR_SPEED, _VAR_LANE_ID)
# ... and for the controlled vehicles of an attached session also route id and lane position
_VAR_ROUTE_ID, _VAR_LANEPOSITION = 0x53, 0x56
_WATCH_VARS = (*_STATE_VARS, _VAR_ROUTE_ID, _VAR_LANEPOSITION)
# ... and for the simulation subscription: time, departed, arrived, teleports, collisions.
_VAR_TIME, _VAR_DEPARTED, _VAR_ARRIVED = 0x66, 0x74, 0x7A
_VAR_TELEPORT_START, _VAR_TELEPORT_END, _VAR_COLLISIONS = 0x76, 0x78, 0x23
_STEP_VARS = (_VAR_TIME, _VAR_DEPARTED, _VAR_ARRIVED, _VAR_TELEPORT_START, _VAR_TELEPORT_END, _VAR_COLLISIONS)

Backend = Literal["libsumo", "traci"]


def _traci_errors() -> tuple[type[BaseException], ...]:
    """traci's exception classes, including the original ``TraCIException``.

    Importing libsumo replaces ``traci.exceptions.TraCIException`` by libsumo's class
    (``libsumo/__init__.py``: ``exceptions.TraCIException = TraCIException``), but traci's
    connection code keeps raising the original it imported before; some traci helpers look the
    name up at call time. Both are caught.
    """
    import traci.connection
    import traci.exceptions

    classes = (traci.connection.TraCIException, traci.exceptions.TraCIException,
               traci.connection.FatalTraCIError, traci.exceptions.FatalTraCIError)  # fmt: skip
    return tuple(dict.fromkeys(classes))


def _centre_state(xf: float, yf: float, angle: float, speed: float, lane: str, length: float) -> VehicleState:
    if xf == _INVALID_DOUBLE or angle == _INVALID_DOUBLE:  # added, but not through a step yet
        return VehicleState(math.nan, math.nan, math.nan, math.nan, lane)
    return VehicleState(*from_sumo(xf, yf, angle, length), speed, lane)



def _centre_columns(front: np.ndarray, angle: np.ndarray, length: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_centre_state` on columns: front bumpers (N, 2) and SUMO angles [deg] -> centre x,
    y and heading; the same operations, so the same values (NaN for a vehicle not placed yet)."""
    x, y, theta = centre_columns(front, angle, length)
    bad = (front[:, 0] == _INVALID_DOUBLE) | (angle == _INVALID_DOUBLE)
    if bad.any():
        x[bad] = y[bad] = theta[bad] = np.nan
    return x, y, theta
