"""One SUMO simulation driven through libsumo (embedded) or TraCI (socket).

SUMO runs the network and the background traffic; the project's planners drive the *controlled*
vehicles, whose poses are written back every step with ``vehicle.moveToXY``. This package
(:mod:`sumo_cfs.sim.sumo`) is the only place in the project that imports libsumo or traci or calls
their API; the rest of the code asks a :class:`SumoSession`.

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
import itertools
import warnings
from collections.abc import Callable
from typing import Any, ClassVar

from sumo_cfs.sim.sumo.hand_back import HandingBack
from sumo_cfs.sim.sumo.launch import check_inputs, connect_traci, launch_traci, start_error
from sumo_cfs.sim.sumo.options import SumoOptions, build_command, stderr_captured
from sumo_cfs.sim.sumo.queries import Queries
from sumo_cfs.sim.sumo.reading import StateReading
from sumo_cfs.sim.sumo.stepping import Stepping
from sumo_cfs.sim.sumo.sumo_api import (
    _STEP_VARS,
    CONTROLLED_TYPE,
    LANE_CHANGE_MODE_ALL_OFF,
    LANE_CHANGE_MODE_DEFAULT,
    SPEED_MODE_ALL_CHECKS_OFF,
    SPEED_MODE_DEFAULT,
    Backend,
    BackgroundState,
    Collision,
    LaneDomain,
    LibsumoBusyError,
    RouteDomain,
    SimulationDomain,
    SumoAPI,
    SumoError,
    Teleports,
    Traffic,
    TrafficLightDomain,
    VehicleDomain,
    VehicleInfo,
    VehicleState,
    VehicleTypeDomain,
    _Previous,
    _traci_errors,
)
from sumo_cfs.sim.sumo.vehicles import VehicleControl
from sumo_cfs.sim.sumo.watching import Watching

PENDING_MOVES = (
    "the bridge's last moves wait in libsumo for the next simulationStep(): make one before "
    "libsumo.close() if this process starts libsumo again (SUMO 1.28 crashes at the next start "
    "where a moved vehicle's id comes back)")

__all__ = [
    "SumoError",
    "LibsumoBusyError",
    "SumoAPI",
    "SimulationDomain",
    "VehicleDomain",
    "RouteDomain",
    "VehicleTypeDomain",
    "LaneDomain",
    "TrafficLightDomain",
    "SumoSession",
    "VehicleInfo",
    "VehicleState",
    "BackgroundState",
    "Traffic",
    "Collision",
    "Teleports",
    "SPEED_MODE_ALL_CHECKS_OFF",
    "SPEED_MODE_DEFAULT",
    "LANE_CHANGE_MODE_ALL_OFF",
    "LANE_CHANGE_MODE_DEFAULT",
    "CONTROLLED_TYPE",
]

class SumoSession(Stepping, VehicleControl, HandingBack, StateReading, Queries, Watching):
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
        """Internal: use :meth:`start` or :meth:`attach`."""
        self._api = api
        self._backend: Backend = backend
        self.command: list[str] | None = command
        """The SUMO argv this session started (``None`` when it connected to a running SUMO)."""
        self._errors = errors
        self._closed = False
        self._owned = True  # close() ends the simulation; not for an attached one (the user's)
        self._advance: Callable[[], object] = api.simulationStep  # what step() advances SUMO with
        self._delta: float | None = None  # attached: SUMO's step length, each step checked
        self._vehicle = api.vehicle
        self._sim = api.simulation
        self._time = 0.0
        self._lengths: dict[str, float] = {}  # vehicle id -> length [m], cached
        self._widths: dict[str, float] = {}  # vehicle id -> width [m], cached
        self._factors: dict[str, float] = {}  # lane id -> SUMO's length-geometry factor, cached
        self._type_lengths: dict[str, float] = {}  # vType id -> length
        self._added: dict[str, None] = {}  # controlled vehicles inserted by add_controlled (ordered)
        self._parked: set[str] = set()  # off-road vehicles moved back onto their route for removal
        self._moved = False  # a moveToXY since the last step (libsumo holds it until the next)
        self._taken_over: dict[str, _Previous] = {}  # SUMO vehicles controlled via take_over
        # released vehicles placed on a lane in the coming step: (take-over route, speed or None)
        self._handing_back: dict[str, tuple[tuple[str, ...], float | None]] = {}
        self._subscribed: set[str] = set()  # vehicles with a state subscription
        self._results: dict[str, dict[int, Any]] = {}  # their values at the last step
        self._gone: set[str] = set()  # removed since the last step (their results are stale)
        self._route_ids = itertools.count()
        self._departed: tuple[str, ...] = ()
        self._arrived: tuple[str, ...] = ()
        self._teleports = Teleports()
        self._new_collisions: list[Collision] = []
        self._collision_log: list[Collision] = []
        self._overlapping: set[frozenset[str]] = set()
        # attached to a user's SUMO: what the user's calls did (sim/sumo/watching.py)
        self._poll = False  # read with getters: a user's removal breaks libsumo's subscriptions
        self._commanded: dict[str, tuple] = {}  # SUMO's state before the move, the move's front
        self._route_id: dict[str, str] = {}  # the controlled vehicles' route ids
        self._vanished: tuple[str, ...] = ()
        self._jump_speed: dict[str, float] = {}  # the speeds of the vehicles the user moved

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
        check_inputs(opts)
        import libsumo

        if libsumo.simulation.isLoaded():
            raise LibsumoBusyError(
                "libsumo already runs a simulation in this process that no SumoSession started; "
                "call libsumo.close() first"
            )
        errors = (libsumo.TraCIException, libsumo.FatalTraCIError, *_traci_errors())
        command = build_command(opts)
        failure, output = stderr_captured(lambda: libsumo.start(command), errors)
        if failure is not None:
            with contextlib.suppress(*errors):  # a failed load can leave libsumo "loaded"
                libsumo.close()
            raise start_error("SUMO could not start", failure, output, command) from failure
        session = cls(libsumo, "libsumo", command, errors)
        cls._libsumo_owner = session
        session._time = libsumo.simulation.getTime()
        session._refresh(libsumo.vehicle.getIDList())
        return session

    @classmethod
    def _start_traci(cls, opts: SumoOptions | None, port: int | None, host: str | None) -> SumoSession:
        import traci

        errors = (*_traci_errors(), ConnectionError)
        label = f"sumo_cfs_{next(cls._labels)}"
        command: list[str] | None = None
        if port is not None:  # connect to a running SUMO
            conn = connect_traci(traci, port, host, label, errors)
        else:
            if opts is None:
                raise ValueError("SumoOptions are needed to start SUMO (or give the port of a running one)")
            if host is not None:
                raise ValueError("SUMO is started on this machine; host only applies together with port")
            check_inputs(opts)
            command = build_command(opts)
            conn = launch_traci(traci, command, label, errors)
        session = cls(conn, "traci", command, errors)
        try:
            conn.simulation.subscribe(list(_STEP_VARS))
            session._time = conn.simulation.getTime()
            session._refresh(conn.vehicle.getIDList())
        except errors as exc:
            session.close()
            raise SumoError(f"TraCI setup failed: {exc}") from exc
        return session

    @classmethod
    def attach(cls, api: Any, backend: Backend | None = None,
               advance: Callable[[], object] | None = None) -> SumoSession:
        """A session on a SUMO that someone else started and owns: the ``libsumo`` module (loaded)
        or a traci connection (the ``traci`` module itself, or ``traci.getConnection()``).

        ``backend`` is read from ``api`` unless given. ``advance`` is what :meth:`step` calls in
        place of ``simulationStep()``: a caller that steps SUMO itself passes a function that
        returns once it has (:class:`sumo_cfs.sim.bridge.Bridge`). :meth:`step` then checks that
        SUMO moved on by exactly one step. :meth:`close` leaves the simulation running (it is the
        owner's to close). The session subscribes, on the same connection, every vehicle's
        position, angle, speed and lane, and under TraCI the simulation's time, departures,
        arrivals, teleports and collisions (SUMO adds the variables to an existing subscription
        of the same object, so the owner's own subscriptions keep theirs); under libsumo it reads
        them with getters instead, as libsumo fails every later step once the user has removed a
        subscribed vehicle."""
        if backend is None:
            backend = "libsumo" if getattr(api, "__name__", "") == "libsumo" else "traci"
        if backend == "libsumo":
            import libsumo

            owner = cls._libsumo_owner
            if owner is not None and not owner._closed:
                raise LibsumoBusyError("a SumoSession is already open on libsumo in this process")
            if not libsumo.simulation.isLoaded():
                raise SumoError("libsumo runs no simulation: call libsumo.start([...]) first")
            errors: tuple[type[BaseException], ...] = (
                libsumo.TraCIException, libsumo.FatalTraCIError, *_traci_errors())
        elif backend == "traci":
            errors = (*_traci_errors(), ConnectionError)
        else:
            raise ValueError(f"backend must be 'libsumo' or 'traci', got {backend!r}")
        session = cls(api, backend, None, errors)
        session._owned = False
        session._poll = backend == "libsumo"
        if advance is not None:
            session._advance = advance
        try:
            if backend == "traci":
                api.simulation.subscribe(list(_STEP_VARS))
            session._delta = float(api.simulation.getDeltaT())
            session._time = api.simulation.getTime()
            session._refresh(api.vehicle.getIDList())
        except errors as exc:
            raise SumoError(f"reading the running simulation failed: {exc}") from exc
        if backend == "libsumo":
            cls._libsumo_owner = session
        return session

    @property
    def step_length(self) -> float:
        """SUMO's step length [s] (``simulation.getDeltaT()``)."""
        if self._delta is None:
            self._delta = float(self._sim.getDeltaT())
        return self._delta

    def version(self) -> str:
        """The running SUMO's version (``simulation.getVersion()``, e.g. ``SUMO 1.28.0``)."""
        get = getattr(self._sim, "getVersion", None) or self._api.getVersion
        try:
            return str(get()[1])
        except self._errors as exc:
            raise SumoError(f"reading SUMO's version failed: {exc}") from exc

    @property
    def attached(self) -> bool:
        """Whether the simulation is someone else's (:meth:`attach`), who may change it between
        steps."""
        return not self._owned

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    def close(self) -> None:
        """End the simulation (SUMO writes its outputs); safe to call again. An attached session
        only lets go of the simulation, which runs on."""
        if self._closed:
            return
        if not self._owned:
            self._closed = True
            if SumoSession._libsumo_owner is self:
                SumoSession._libsumo_owner = None
            if self._moved and self._backend == "libsumo":
                warnings.warn(PENDING_MOVES, stacklevel=3)
            return
        # finish the parked vehicles' removal, and apply libsumo's pending moves: SUMO 1.28 crashes
        # at the next load otherwise
        if self._parked or (self._moved and self._backend == "libsumo"):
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
    def backend(self) -> Backend:
        """How the session talks to SUMO: ``"libsumo"`` (embedded) or ``"traci"`` (socket)."""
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
