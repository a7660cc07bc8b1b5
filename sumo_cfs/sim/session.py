"""One SUMO simulation driven through libsumo (embedded) or TraCI (socket).

SUMO runs the network and the background traffic; the project's planners drive the *controlled*
vehicles, whose poses are written back every step with ``vehicle.moveToXY``. This module and the
rest of :mod:`sumo_cfs.sim` are the only places in the project that import libsumo or traci; the
rest of the code uses a :class:`SumoSession`, or the :class:`SumoAPI` protocol for anything the
session does not wrap.

SUMO behaviour relied on (TraCI docs "Change Vehicle State", SUMO 1.28; measured facts in
``shared/notes/sumo-and-osqp-facts.md`` and in ``tests/sim/test_session.py``):

* ``moveToXY`` places the **front-bumper centre** at (x, y) with a navigational angle; it is
  applied during the next ``simulationStep`` (getters before the step show the old state), after
  SUMO's own movement of the vehicle, so it overrides that movement. Calling it right after
  ``vehicle.add`` inserts the vehicle there ("You can force a vehicle to be inserted instantly by
  calling the function vehicle.moveTo or vehicle.moveToXY after adding it").
* ``keepRoute`` is a bitset: bit0 = map only onto edges of the vehicle's route (else onto the
  closest edge, and a route not containing it is *replaced by that single edge*), bit1 = keep the
  exact x, y (also off-road), bit2 = ignore lane permissions. ``2`` (the default here) keeps the
  exact pose; ``3`` additionally restricts the mapping to the route, which disambiguates
  overlapping internal lanes of a junction.
* The reported speed of a moved vehicle is its displacement per step, capped at the allowed speed
  ``min(maxSpeed, speedFactor * lane speed, speedFactor * desiredMaxSpeed)`` (Simulation/
  VehicleSpeed). :meth:`SumoSession.define_controlled_type` therefore sets a large ``maxSpeed``
  and ``speedFactor`` (with ``speedDev`` 0), so that the speed is never capped.
* Collisions: ``simulation.getCollisions()`` lists, after each step, every pair that overlaps in
  that step, again and again while they overlap; the session reports a pair once until it
  separates (:meth:`SumoSession.collisions`).
"""

from __future__ import annotations

import contextlib
import io
import itertools
import math
import os
import subprocess
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Literal, NamedTuple, Protocol, runtime_checkable

from sumo_cfs.sim.options import SumoOptions, build_command

__all__ = [
    "SumoError",
    "LibsumoBusyError",
    "SumoAPI",
    "SumoSession",
    "VehicleState",
    "BackgroundState",
    "Collision",
    "Teleports",
    "SPEED_MODE_ALL_CHECKS_OFF",
    "SPEED_MODE_DEFAULT",
    "LANE_CHANGE_MODE_ALL_OFF",
    "LANE_CHANGE_MODE_DEFAULT",
    "CONTROLLED_TYPE",
]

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
_TRACI_CONNECT_TIMEOUT = 60.0  # s, for SUMO to open its TraCI port
_TRACI_CONNECT_POLL = 0.02  # s between connection attempts (traci.start waits 1 s)


# --- errors -------------------------------------------------------------------------------------
class SumoError(Exception):
    """A SUMO/TraCI error raised inside a :class:`SumoSession` method (the original is ``__cause__``).

    Attributes:
        vehicle: id of the vehicle the failing call was about, if any.
        time: simulation time [s] when it failed, if known.
    """

    def __init__(self, message: str, vehicle: str | None = None, time: float | None = None) -> None:
        self.vehicle = vehicle
        self.time = time
        self.detail = message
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
    def getTypeID(self, vehID: str, /) -> str: ...
    def getLaneIndex(self, vehID: str, /) -> int: ...
    def getLength(self, vehID: str, /) -> float: ...
    def getWidth(self, vehID: str, /) -> float: ...
    def getSpeedMode(self, vehID: str, /) -> int: ...
    def setSpeedMode(self, vehID: str, speedMode: int, /) -> None: ...
    def getLaneChangeMode(self, vehID: str, /) -> int: ...
    def setLaneChangeMode(self, vehID: str, laneChangeMode: int, /) -> None: ...
    def getMaxSpeed(self, vehID: str, /) -> float: ...
    def setMaxSpeed(self, vehID: str, speed: float, /) -> None: ...
    def getSpeedFactor(self, vehID: str, /) -> float: ...
    def setSpeedFactor(self, vehID: str, factor: float, /) -> None: ...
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


# traci variable ids for the per-vehicle subscription (traci.constants): position, angle, speed,
# lane id, length, width.
_VAR_POSITION, _VAR_ANGLE, _VAR_SPEED, _VAR_LANE_ID = 0x42, 0x43, 0x40, 0x51
_VAR_LENGTH, _VAR_WIDTH = 0x44, 0x4D
_STATE_VARS = (_VAR_POSITION, _VAR_ANGLE, _VAR_SPEED, _VAR_LANE_ID, _VAR_LENGTH, _VAR_WIDTH)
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
    # coords.sumo_to_centre (scalar path), inlined: this runs once per vehicle and step.
    if xf == _INVALID_DOUBLE or angle == _INVALID_DOUBLE:  # added, but not through a step yet
        return VehicleState(math.nan, math.nan, math.nan, math.nan, lane)
    theta = math.pi - (math.pi - math.radians(90.0 - angle)) % (2.0 * math.pi)
    if theta <= -math.pi:
        theta += 2.0 * math.pi
    h = 0.5 * length
    return VehicleState(xf - h * math.cos(theta), yf - h * math.sin(theta), theta, speed, lane)


class SumoSession:
    """One running SUMO simulation; a context manager. Create it with :meth:`start`.

    Every libsumo/traci exception raised inside a method is re-raised as :class:`SumoError`
    naming the vehicle and the simulation time. ``close()`` may be called any number of times.
    """

    _libsumo_owner: ClassVar[SumoSession | None] = None
    _labels: ClassVar[itertools.count] = itertools.count()

    def __init__(
        self, api: SumoAPI, backend: Backend, command: list[str] | None,
        errors: tuple[type[BaseException], ...],
    ) -> None:  # fmt: skip
        """Internal: use :meth:`start`."""
        self._api = api
        self._backend: Backend = backend
        self.command: list[str] | None = command
        """The SUMO argv this session started (``None`` when it connected to a running SUMO)."""
        self._errors = errors
        self._closed = False
        self._vehicle = api.vehicle
        self._sim = api.simulation
        self._time = 0.0
        self._lengths: dict[str, float] = {}  # vehicle id -> length [m], cached
        self._widths: dict[str, float] = {}  # vehicle id -> width [m], cached
        self._type_lengths: dict[str, float] = {}  # vType id -> length
        self._added: dict[str, None] = {}  # controlled vehicles inserted by add_controlled (ordered)
        self._parked: set[str] = set()  # off-road vehicles moved back onto their route for removal
        self._taken_over: dict[str, _Previous] = {}  # SUMO vehicles controlled via take_over
        self._subscribed: set[str] = set()  # traci: vehicles with a state subscription
        self._route_ids = itertools.count()
        self._departed: tuple[str, ...] = ()
        self._arrived: tuple[str, ...] = ()
        self._teleports = Teleports()
        self._new_collisions: list[Collision] = []
        self._collision_log: list[Collision] = []
        self._overlapping: set[frozenset[str]] = set()

    # --- life cycle -----------------------------------------------------------------------------
    @classmethod
    def start(
        cls,
        opts: SumoOptions | None,
        backend: Backend = "libsumo",
        port: int | None = None,
        host: str | None = None,
    ) -> SumoSession:
        """Start SUMO with ``build_command(opts)``, or connect to a running SUMO.

        * ``backend="libsumo"`` (default): SUMO embedded in this process; fastest, no GUI, and one
          simulation per process (libsumo's ``start`` silently replaces a running one), so a
          second start while a libsumo session is open raises :class:`LibsumoBusyError`.
        * ``backend="traci"`` without ``port``: run ``sumo``/``sumo-gui`` as a child process and
          connect over a socket (needed for ``opts.gui``). Several may run at once.
        * ``backend="traci"`` with ``port`` (and optionally ``host``, default localhost): connect
          to a SUMO already listening there (``sumo ... --remote-port PORT``); ``opts`` may then
          be ``None`` and :attr:`command` is ``None``.
        """
        if backend == "libsumo":
            return cls._start_libsumo(opts, port, host)
        if backend == "traci":
            return cls._start_traci(opts, port, host)
        raise ValueError(f"backend must be 'libsumo' or 'traci', got {backend!r}")

    @staticmethod
    def _check_inputs(opts: SumoOptions) -> None:
        files = [opts.net_file, opts.sumocfg, *opts.route_files, *opts.additional_files]
        for f in files:
            if f is not None and not Path(f).is_file():
                raise FileNotFoundError(f"SUMO input file not found: {f}")

    @classmethod
    def _start_libsumo(cls, opts: SumoOptions | None, port: int | None, host: str | None) -> SumoSession:
        if opts is None:
            raise ValueError("the libsumo backend needs SumoOptions")
        if port is not None or host is not None:
            raise ValueError("libsumo cannot connect to a running SUMO; use backend='traci' with port")
        if opts.gui:
            raise ValueError("libsumo cannot run sumo-gui; use backend='traci' for gui=True")
        owner = cls._libsumo_owner
        if owner is not None and not owner._closed:
            raise LibsumoBusyError(
                "a libsumo simulation is already open in this process (libsumo holds one per process "
                "and a second start would silently replace it): close the open SumoSession first, "
                "use backend='traci', or run the second simulation in another process"
            )
        cls._check_inputs(opts)
        import libsumo

        if libsumo.simulation.isLoaded():
            raise LibsumoBusyError(
                "libsumo already runs a simulation in this process that no SumoSession started; "
                "call libsumo.close() first"
            )
        errors = (libsumo.TraCIException, libsumo.FatalTraCIError, *_traci_errors())
        command = build_command(opts)
        try:
            libsumo.start(command)
        except errors as exc:
            with contextlib.suppress(*errors):  # a failed load can leave libsumo "loaded"
                libsumo.close()
            raise SumoError(
                f"libsumo could not start SUMO ({exc}; SUMO's reason is printed above): "
                f"{' '.join(command)}"
            ) from exc
        session = cls(libsumo, "libsumo", command, errors)
        cls._libsumo_owner = session
        session._time = libsumo.simulation.getTime()
        return session

    @classmethod
    def _start_traci(cls, opts: SumoOptions | None, port: int | None, host: str | None) -> SumoSession:
        import traci

        errors = (*_traci_errors(), ConnectionError)
        label = f"sumo_cfs_{next(cls._labels)}"
        command: list[str] | None = None
        if port is not None:  # connect to a running SUMO
            try:
                with contextlib.redirect_stdout(io.StringIO()):  # traci's "Retrying in ..." lines
                    conn = traci.connect(
                        port=port, numRetries=int(_TRACI_CONNECT_TIMEOUT / _TRACI_CONNECT_POLL),
                        host=host or "localhost", waitBetweenRetries=_TRACI_CONNECT_POLL, label=label,
                    )  # fmt: skip
            except (*errors, OSError) as exc:
                raise SumoError(f"could not connect to SUMO at {host or 'localhost'}:{port}: {exc}") from exc
        else:
            if opts is None:
                raise ValueError("SumoOptions are needed to start SUMO (or give the port of a running one)")
            if host is not None:
                raise ValueError("SUMO is started on this machine; host only applies together with port")
            cls._check_inputs(opts)
            command = build_command(opts)
            conn = cls._launch_traci(traci, command, label, errors)
        session = cls(conn, "traci", command, errors)
        try:
            conn.simulation.subscribe(list(_STEP_VARS))
            session._time = conn.simulation.getTime()
        except errors as exc:
            session.close()
            raise SumoError(f"TraCI setup failed: {exc}") from exc
        return session

    @staticmethod
    def _launch_traci(traci: Any, command: list[str], label: str, errors: tuple) -> Any:
        # traci.start() does the same with a fixed 1 s pause after the first failed connection
        # attempt (SUMO is never listening that early), i.e. every start takes > 1 s; polling every
        # 20 ms cuts that to the time SUMO needs to load. SUMO_HOME is set for the child the way
        # libsumo sets it for itself (else SUMO warns and disables XML validation).
        from sumolib.miscutils import getFreeSocketPort

        env = dict(os.environ)
        if not env.get("SUMO_HOME"):
            with contextlib.suppress(ImportError):
                import sumo

                env["SUMO_HOME"] = sumo.SUMO_HOME
        port = getFreeSocketPort()
        proc = subprocess.Popen([*command, "--remote-port", str(port)], env=env)
        chatter = io.StringIO()  # traci prints "Retrying in ..." lines while SUMO loads
        try:
            with contextlib.redirect_stdout(chatter):
                return traci.connect(
                    port=port, numRetries=int(_TRACI_CONNECT_TIMEOUT / _TRACI_CONNECT_POLL),
                    host="localhost", proc=proc, waitBetweenRetries=_TRACI_CONNECT_POLL, label=label,
                )  # fmt: skip
        except (*errors, OSError) as exc:
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            raise SumoError(
                f"could not start SUMO for TraCI (exit code {proc.returncode}; SUMO's reason is "
                f"printed above): {exc}: {' '.join(command)}"
            ) from exc

    def close(self) -> None:
        """End the simulation (SUMO writes its outputs); safe to call again."""
        if self._closed:
            return
        if self._parked:  # finish their removal: SUMO 1.28 crashes at the next load otherwise
            with contextlib.suppress(SumoError):
                self.step()
        self._closed = True
        try:
            self._api.close()
        except self._errors:
            pass  # the connection is gone already (SUMO quit or crashed): nothing left to close
        finally:
            if SumoSession._libsumo_owner is self:
                SumoSession._libsumo_owner = None

    def __enter__(self) -> SumoSession:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def backend(self) -> Backend:
        return self._backend

    @property
    def api(self) -> SumoAPI:
        """The libsumo module or traci connection, for calls the session does not wrap."""
        return self._api

    @property
    def time(self) -> float:
        """Current simulation time [s] (after the last :meth:`step`)."""
        return self._time

    def _error(self, what: str, vehicle: str | None, exc: BaseException) -> SumoError:
        return SumoError(f"{what}: {exc}", vehicle=vehicle, time=self._time)

    def _check_open(self) -> None:
        if self._closed:
            raise SumoError("the SUMO session is closed", time=self._time)

    # --- stepping -------------------------------------------------------------------------------
    def step(self) -> float:
        """Advance one SUMO step (moves given with :meth:`move` take effect now); returns the time."""
        self._check_open()
        begin = self._time
        try:
            self._api.simulationStep()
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
        self._departed, self._arrived = tuple(departed), tuple(arrived)
        self._teleports = Teleports(tuple(tp_start), tuple(tp_end))
        for vid in self._arrived:
            self._forget(vid)
        # a parked vehicle's jump back onto the road is no collision
        self._update_collisions([c for c in raw if not {c.collider, c.victim} & self._parked], begin)
        for vid in sorted(self._parked):
            try:
                self._vehicle.remove(vid)
            except self._errors as exc:
                raise self._error("removing the vehicle failed", vid, exc) from exc
        self._parked.clear()
        return self._time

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

    # --- reading --------------------------------------------------------------------------------
    def vehicle_ids(self) -> tuple[str, ...]:
        """All vehicles in the network (inserted, not yet arrived)."""
        self._check_open()
        try:
            return tuple(v for v in self._vehicle.getIDList() if v not in self._parked)
        except self._errors as exc:
            raise self._error("vehicle.getIDList failed", None, exc) from exc

    def _length(self, vid: str) -> float:
        length = self._lengths.get(vid)
        if length is None:
            length = self._lengths[vid] = float(self._vehicle.getLength(vid))
        return length

    def states(self, ids: Iterable[str] | None = None) -> dict[str, VehicleState]:
        """``{id: VehicleState(x_centre, y_centre, theta, speed, lane_id)}`` (default: every vehicle).

        libsumo: plain getters (fastest there). traci: a variable subscription per vehicle, made on
        the first request; later reads cost no round trip (values are those of the last step).
        Lengths (for the front-bumper -> centre shift) are read once per vehicle and cached.
        A vehicle added but not yet through a :meth:`step` has no position: its state is NaN.
        """
        return self._read(self.vehicle_ids() if ids is None else ids, False)

    def background_states(self) -> dict[str, BackgroundState]:
        """States and sizes of every vehicle that is not controlled (SUMO's own traffic)."""
        controlled = self._added.keys() | self._taken_over.keys()
        return self._read([v for v in self.vehicle_ids() if v not in controlled], True)

    def lane_id(self, vid: str) -> str:
        """SUMO's lane of the vehicle (``''`` off-road), as of the last step."""
        self._check_open()
        try:
            if vid in self._subscribed:
                r = self._vehicle.getSubscriptionResults(vid)
                if r:
                    return r[_VAR_LANE_ID]
            return self._vehicle.getLaneID(vid)
        except self._errors as exc:
            raise self._error("vehicle.getLaneID failed", vid, exc) from exc

    def _read(self, ids: Iterable[str], dims: bool) -> Any:
        self._check_open()
        out: dict[str, Any] = {}
        vid: str | None = None
        v = self._vehicle
        try:
            if self._backend == "traci":
                for vid in ids:
                    if vid not in self._subscribed:
                        v.subscribe(vid, list(_STATE_VARS))
                        self._subscribed.add(vid)
                    r = v.getSubscriptionResults(vid)
                    if not r:
                        raise SumoError("no subscription results: the vehicle has left", vid, self._time)
                    xf, yf = r[_VAR_POSITION]
                    st = _centre_state(xf, yf, r[_VAR_ANGLE], r[_VAR_SPEED], r[_VAR_LANE_ID], r[_VAR_LENGTH])
                    out[vid] = BackgroundState(*st, r[_VAR_LENGTH], r[_VAR_WIDTH]) if dims else st
            else:
                lengths, widths = self._lengths, self._widths
                for vid in ids:
                    xf, yf = v.getPosition(vid)
                    length = lengths.get(vid)
                    if length is None:
                        length = lengths[vid] = float(v.getLength(vid))
                    st = _centre_state(xf, yf, v.getAngle(vid), v.getSpeed(vid), v.getLaneID(vid), length)
                    if dims:
                        width = widths.get(vid)
                        if width is None:
                            width = widths[vid] = float(v.getWidth(vid))
                        out[vid] = BackgroundState(*st, length, width)
                    else:
                        out[vid] = st
        except self._errors as exc:
            raise self._error("reading the vehicle state failed", vid, exc) from exc
        return out

    # --- controlled vehicles --------------------------------------------------------------------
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
            h = 0.5 * length
            xf, yf = x + h * math.cos(theta), y + h * math.sin(theta)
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
            angle = (90.0 - math.degrees(theta)) % 360.0
            self._vehicle.moveToXY(vid, "", -1, xf, yf, 0.0 if angle >= 360.0 else angle, keep_route)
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
            xf, yf = x + 0.5 * length * math.cos(theta), y + 0.5 * length * math.sin(theta)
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

    def take_over(self, vid: str, uncap_speed: bool = True) -> None:
        """Hand a SUMO-driven vehicle to the planners (undo with :meth:`release`).

        Sets speed mode :data:`SPEED_MODE_ALL_CHECKS_OFF` (32) and lane change mode
        :data:`LANE_CHANGE_MODE_ALL_OFF` (0), remembering the previous modes; with ``uncap_speed``
        also the vehicle's own ``maxSpeed``/``speedFactor`` (as in the controlled vType), so
        that its reported speed is not capped while it is moved, and its decelerations, so that
        SUMO does not warn of "emergency braking" it infers from moves it does not make itself.
        """
        self._check_open()
        if vid in self._taken_over or vid in self._added:
            raise ValueError(f"vehicle {vid!r} is controlled already")
        v = self._vehicle
        try:
            prev = _Previous(v.getSpeedMode(vid), v.getLaneChangeMode(vid), None, None)
            if uncap_speed:
                prev.max_speed, prev.speed_factor = v.getMaxSpeed(vid), v.getSpeedFactor(vid)
                prev.decel, prev.emergency_decel = v.getDecel(vid), v.getEmergencyDecel(vid)
            self._length(vid)
            v.setSpeedMode(vid, SPEED_MODE_ALL_CHECKS_OFF)
            v.setLaneChangeMode(vid, LANE_CHANGE_MODE_ALL_OFF)
            if uncap_speed:
                v.setMaxSpeed(vid, _UNCAPPED_MAX_SPEED)
                v.setSpeedFactor(vid, _UNCAPPED_SPEED_FACTOR)
                v.setDecel(vid, _UNCAPPED_DECEL)
                v.setEmergencyDecel(vid, _UNCAPPED_DECEL)
        except self._errors as exc:
            raise self._error("take_over failed", vid, exc) from exc
        self._taken_over[vid] = prev

    def release(self, vid: str) -> None:
        """Give a vehicle taken over with :meth:`take_over` back to SUMO, restoring its modes."""
        self._check_open()
        if vid in self._added:
            raise ValueError(f"vehicle {vid!r} was inserted by add_controlled; remove() it instead")
        prev = self._taken_over.pop(vid, None)
        if prev is None:
            raise ValueError(f"vehicle {vid!r} was not taken over")
        v = self._vehicle
        try:
            v.setSpeedMode(vid, prev.speed_mode)
            v.setLaneChangeMode(vid, prev.lane_change_mode)
            if prev.max_speed is not None:
                v.setMaxSpeed(vid, prev.max_speed)
            if prev.speed_factor is not None:
                v.setSpeedFactor(vid, prev.speed_factor)
            if prev.decel is not None:
                v.setDecel(vid, prev.decel)
                v.setEmergencyDecel(vid, prev.emergency_decel)
        except self._errors as exc:
            raise self._error("release failed", vid, exc) from exc

    def describe(self, vid: str) -> VehicleInfo:
        """A vehicle's type, route, lane index, its lane's speed limit and its size, as of the last
        step."""
        self._check_open()
        v = self._vehicle
        try:
            lane = v.getLaneID(vid)
            return VehicleInfo(v.getTypeID(vid), tuple(v.getRoute(vid)), v.getLaneIndex(vid),
                               self._api.lane.getMaxSpeed(lane) if lane else math.nan,
                               self._length(vid), float(v.getWidth(vid)))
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
            h = 0.5 * self._length(vid)
            angle = (90.0 - math.degrees(theta)) % 360.0
            self._vehicle.moveToXY(
                vid, edge, lane, x + h * math.cos(theta), y + h * math.sin(theta),
                0.0 if angle >= 360.0 else angle, keep_route,
            )  # fmt: skip
        except self._errors as exc:
            raise self._error("moveToXY failed", vid, exc) from exc

    def remove(self, vid: str) -> None:
        """Remove a vehicle from the simulation (an off-road one at the next step).

        SUMO 1.28 crashes (segmentation fault) when a vehicle that is off the road is removed while
        ``--tripinfo-output`` is on. Such a vehicle is first moved back onto the start of its
        route's first lane and removed right after the next step; until then it is in no list.
        """
        self._check_open()
        try:
            if self._vehicle.getLaneID(vid) == "":
                edge = self._vehicle.getRoute(vid)[0]
                x, y = self._api.lane.getShape(f"{edge}_0")[0]
                self._vehicle.moveToXY(vid, edge, 0, x, y, _INVALID_DOUBLE, 1)
                self._parked.add(vid)
            else:
                self._vehicle.remove(vid)
        except self._errors as exc:
            raise self._error("removing the vehicle failed", vid, exc) from exc
        finally:
            self._forget(vid)
