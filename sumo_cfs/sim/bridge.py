"""The plug-in inside a user's own TraCI / libsumo loop: :class:`Bridge`.

A researcher's script starts SUMO with its own options and steps it itself (signal control, own
logging, ...). The bridge runs the same loop as ``sumo_cfs run`` (:func:`~.cosim.open_loop`,
:meth:`_Loop.start`, :func:`~.cosim.drive`, :func:`~.cosim.finish`) on a session attached to
that SUMO (:meth:`SumoSession.attach`), whose step is the user's: the loop runs in a worker
thread that pauses where it would call ``simulationStep()`` and goes on when the user's
``bridge.step()`` says SUMO has made it. The two threads never run at once (one hands over to
the other and waits), so SUMO is driven exactly as by ``run``, call for call: the same
``simulationStep()`` sequence and the same options give the same bytes in ``trajectories.csv``
and ``events.csv``.
"""

from __future__ import annotations

import itertools
import threading
import time
from pathlib import Path
from types import TracebackType
from typing import Any

from ..config import ConfigError, ScenarioConfig
from ..results.writer import RunWriter, check_out_argument
from ..scenarios.checks import prepare
from .cosim import _Loop, drive, finish, open_loop
from .sumo.launch import check_connection
from .sumo.session import SumoError, SumoSession

__all__ = ["Bridge"]


def _check_arguments(conn: Any, out: object) -> None:
    """Refuse, in one line, a ``conn`` that is no live libsumo / traci connection and an ``out``
    that is no path."""
    check_connection(conn)
    check_out_argument(out)


class _Stopped(BaseException):
    """Raised in the worker at its pause when the bridge closes or aborts (not an error)."""


class _Handoff:
    """Runs ``target`` in a worker thread that pauses at every :meth:`pause` until the caller's
    next :meth:`resume`; exactly one of the two threads runs at any time."""

    def __init__(self, target: Any) -> None:
        self._target = target
        self._to_worker = threading.Semaphore(0)
        self._to_caller = threading.Semaphore(0)
        self._stop = False
        self._running = False  # the worker has the turn (also after an interrupted resume)
        self.done = False
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._main, name="sumo_cfs-bridge", daemon=True)

    def _main(self) -> None:
        try:
            self._to_worker.acquire()
            if not self._stop:
                self._target()
        except _Stopped:
            pass
        except BaseException as exc:  # noqa: BLE001 - handed to the caller's thread
            self.error = exc
        finally:
            self.done = True
            self._to_caller.release()

    def pause(self) -> None:
        """Worker: hand the turn to the caller, wait for it back."""
        self._to_caller.release()
        self._to_worker.acquire()
        if self._stop:
            raise _Stopped

    def resume(self) -> None:
        """Caller: let the worker run to its next pause or its end; its error is raised here."""
        if not self._thread.is_alive() and not self.done:
            self._thread.start()
        if self.done:
            return
        self._running = True
        self._to_worker.release()
        self._to_caller.acquire()
        self._running = False
        if self.error is not None:
            raise self.error

    def stop(self) -> None:
        """Caller: end the worker at its pause (waiting for it to get there if it has the turn)."""
        if not self._thread.is_alive():
            self.done = True
            return
        if self._running:
            self._to_caller.acquire()
            self._running = False
        if not self.done:
            self._stop = True
            self._to_worker.release()
        self._thread.join()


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
        self._handoff = _Handoff(self._work)
        self._closed = False
        self._folder: Path | None = None  # the run folder, once close() has written it
        self._writer = RunWriter(self.out, plans=cfg.outputs.plans)
        try:
            self._session = SumoSession.attach(conn, advance=self._handoff.pause)
            try:
                dt = self._session.step_length
                if abs(dt - cfg.sim.T_r) > 1e-9:
                    raise SumoError(f"SUMO's step length is {dt:g} s but {scenario.source} has "
                                    f"sim.T_r = {cfg.sim.T_r:g} s: start SUMO with "
                                    f"--step-length {cfg.sim.T_r:g}")
                what = f"SUMO started by the caller, attached through {self._session.backend}"
                self.loop: _Loop = open_loop(cfg, scenario.net_file, scenario.specs,
                                             self._session, self._writer, f"# {what}")
                self._handoff.resume()  # runs up to the first simulationStep
            except BaseException:
                self._session.close()
                raise
        except BaseException:
            self._handoff.stop()
            self._writer.abort()
            raise

    def _work(self) -> None:
        """The worker: ``run``'s loop, without end (the caller's loop decides)."""
        self.loop.start()
        drive(self.loop, itertools.count())

    def step(self) -> None:
        """After one ``simulationStep()`` of yours: record it, take over, plan, set the moves."""
        if self._closed:
            raise SumoError("the bridge is closed")
        try:
            self._handoff.resume()
        except BaseException:
            self._abort()
            raise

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
            self._handoff.stop()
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
            self._handoff.stop()
        finally:
            self._session.close()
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
