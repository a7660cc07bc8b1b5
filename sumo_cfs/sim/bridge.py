"""The plug-in inside a user's own TraCI / libsumo loop: :class:`Bridge`.

A researcher's script starts SUMO with its own options and steps it itself (signal control, own
logging, ...). The bridge runs the same loop as ``sumo_cfs run`` (:func:`~.cosim.open_loop`,
:func:`~.cosim.finish`) on a session attached to that SUMO (:meth:`SumoSession.attach`), whose
step is the user's: ``bridge.step()`` makes the two halves of the loop's step around the user's
``simulationStep()``, first the read-back of the step SUMO made (:meth:`~.loop.Loop.stepped`),
then the next plan and moves (:meth:`~.loop.Loop.plan`). SUMO is driven exactly as by ``run``,
call for call: the same ``simulationStep()`` sequence and the same options give the same bytes in
``trajectories.csv`` and ``events.csv``.
"""

from __future__ import annotations

import time
from pathlib import Path
from types import TracebackType
from typing import Any

from ..config import ConfigError, ScenarioConfig
from ..interrupt import checkpoint
from ..results.writer import RunWriter, check_out_argument
from ..scenarios.checks import prepare
from .cosim import finish, open_loop
from .loop import Loop
from .sumo.launch import check_connection
from .sumo.session import SumoError, SumoSession

__all__ = ["Bridge"]


def _check_arguments(conn: Any, out: object) -> None:
    """Refuse, in one line, a ``conn`` that is no live libsumo / traci connection and an ``out``
    that is no path."""
    check_connection(conn)
    check_out_argument(out)


def _stepped_by_caller() -> None:
    """The session's advance under a bridge: SUMO has stepped already, in the caller's loop."""


class Bridge:
    """CFS-DMPC on a SUMO that your own script starts and steps.

    ``Bridge(conn, config, out=None)``: ``conn`` is the ``libsumo`` module after
    ``libsumo.start([...])``, or a traci connection (the ``traci`` module after
    ``traci.start([...])``, or ``traci.getConnection(label)``); ``config`` a YAML config file or a
    :class:`~sumo_cfs.config.ScenarioConfig` (its files then relative to the current folder),
    checked as ``sumo_cfs validate`` checks it; ``out`` the run folder (default
    ``results/<name>/``). SUMO's step length must equal ``sim.T_r``. The configured
    ``vehicles:`` are inserted now, at their first step; ``controlled:`` selects SUMO's vehicles
    that depart from the first step on (not those already in the network).

    Then call :meth:`step` once after each ``simulationStep()`` of yours: it records the step,
    takes over the selected vehicles that departed in it, plans and sets their moves
    (``moveToXY``), which SUMO applies at your next ``simulationStep()``. :meth:`close` writes the
    run folder as ``sumo_cfs run`` does (built in ``<out>.partial/``, renamed into place, with
    the marker); as a context manager, an exception inside the block removes it instead, so
    nothing looks complete. ``sim.duration`` does not apply: your loop decides how long it runs.

    The folder then holds ``trajectories.csv``, ``plans.csv``, ``planner.csv``, ``events.csv``,
    ``summary.csv``, ``config.yaml`` and ``sumo_command.txt`` (which says SUMO was the caller's).
    SUMO's own outputs are yours: there is no ``tripinfo.xml`` or ``sumo_collisions.xml`` in it
    (SUMO's collisions are still in ``events.csv``), so the summary's tripinfo metrics are blank
    (``trips`` 0) and ``vehicles_arrived`` counts only configured vehicles removed at their goal.
    ``planner.csv`` and ``plans.csv`` also hold the round planned in your last :meth:`step`,
    whose moves no ``simulationStep()`` applied (``run`` stops after its last move), and the
    summary's round counts include it. ``time_sumo_s`` is the time between the bridge's steps
    (your loop and SUMO). For the same trajectories as ``sumo_cfs run``, start SUMO with the
    options it uses (its ``sumo_command.txt``; :func:`sumo_cfs.sim.sumo.options.build_command`).

    Under TraCI the bridge subscribes, on your connection, to every vehicle's position, angle,
    speed and lane, and to the simulation's time, departures, arrivals, teleports and collisions;
    SUMO adds these variables to a subscription of yours to the same object, which keeps its own.
    Under libsumo it reads them with getters (libsumo fails every later step once a subscribed
    vehicle is removed). Between your steps you may remove, reroute, move or slow a controlled
    vehicle: the bridge forgets, replans or releases it, with an event (``docs/usage/own-loop.md``
    lists each call). After :meth:`close` the simulation is yours again; vehicles still under
    control stay as they are (taken-over ones keep SUMO's checks off).
    """

    def __init__(self, conn: Any, config: str | Path | ScenarioConfig,
                 out: str | Path | None = None) -> None:
        self._wall0 = time.perf_counter()
        _check_arguments(conn, out)
        scenario = prepare(config)
        cfg = scenario.cfg
        if cfg.traffic is not None:
            raise ConfigError(f"{scenario.source}: traffic: generates the demand that sumo_cfs "
                              "run starts SUMO with; with your own SUMO, give it your routes and "
                              "select the vehicles with controlled:")
        self.out = Path(out) if out is not None else Path("results") / (cfg.name or "run")
        self._closed = False
        self._over = False  # no controlled vehicle is left and none can come: steps do nothing
        self._loop_since: float | None = None  # the first step's time, for time_loop
        self._folder: Path | None = None  # the run folder, once close() has written it
        self._writer = RunWriter(self.out, plans=cfg.outputs.plans)
        try:
            # the session's step reads back the step the caller's simulationStep() made
            self._session = SumoSession.attach(conn, advance=_stepped_by_caller)
            try:
                dt = self._session.step_length
                if abs(dt - cfg.sim.T_r) > 1e-9:
                    raise SumoError(f"SUMO's step length is {dt:g} s but {scenario.source} has "
                                    f"sim.T_r = {cfg.sim.T_r:g} s: start SUMO with "
                                    f"--step-length {cfg.sim.T_r:g}")
                what = f"SUMO started by the caller, attached through {self._session.backend}"
                self.loop: Loop = open_loop(cfg, scenario.net_file, scenario.specs,
                                             self._session, self._writer, f"# {what}")
                self.loop.insert()  # the caller's first simulationStep places them
            except BaseException:
                self._session.close()
                raise
        except BaseException:
            self._writer.abort()
            raise

    def step(self) -> None:
        """After one ``simulationStep()`` of yours: record it, take over, plan, set the moves."""
        if self._closed:
            raise SumoError("the bridge is closed")
        if self._over:
            return
        try:
            self._session.step()
            self.loop.stepped()
            if self._loop_since is None:
                self._loop_since = time.perf_counter()
            checkpoint()  # an interrupt swallowed on its way stops the run here
            self._over = not self.loop.plan()
            if self._over:
                self._stop_clock()
        except BaseException:
            self._abort()
            raise

    def _stop_clock(self) -> None:
        """The loop's wall time, from the first step's plan on (``run``'s ``time_loop``)."""
        if self._loop_since is not None:
            self.loop.stats.time_loop = time.perf_counter() - self._loop_since
            self._loop_since = None

    @property
    def time(self) -> float:
        """The run's time: that of the last step recorded [s]."""
        return self.loop.t

    def close(self) -> Path:
        """Write the run folder and let go of SUMO (which runs on); returns the folder. Again:
        the same folder; after a failed step or close there is none (SumoError)."""
        if self._closed:
            if self._folder is None:
                raise SumoError(f"{self.out}: the bridge stopped on an error and wrote no run "
                                "folder")
            return self._folder
        self._closed = True
        try:
            self._stop_clock()
            finish(self.loop, self._wall0)
        except BaseException:
            self._writer.abort()
            self._session.close()
            raise
        self._folder = self._writer.out
        return self._folder

    def _abort(self) -> None:
        """Stop without results: the partial folder goes, SUMO is let go."""
        if self._closed:
            return
        self._closed = True
        try:
            self._session.close()
        finally:
            self._writer.abort()

    def __enter__(self) -> Bridge:
        return self

    def __exit__(self, exc_type: type | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None:
            if not self._closed:
                self.close()
        else:
            self._abort()
