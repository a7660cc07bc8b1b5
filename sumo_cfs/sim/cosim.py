"""The co-simulation loop: SUMO steps the world, CFS-DMPC plans the controlled vehicles.

A thin orchestrator (the shape of CARLA's Co-Simulation/Sumo): every step of ``T_r`` it
1. runs one coordinator round on the controlled vehicles' states (Algorithm 1),
2. advances each controlled vehicle one ``T_r`` along its new plan (ideal tracking, or the tracking
   controller on the kinematic bicycle model),
3. writes the new poses into SUMO with ``moveToXY`` and steps SUMO,
4. records trajectories, plans, planner statistics, SUMO's collisions and our own footprint check.
The controlled vehicles' states are the project's own (SUMO's reported speed is capped and derived
from displacement); SUMO is the world they are written into.
"""

from __future__ import annotations

import os
import shlex
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np
import yaml

from ..config import ScenarioConfig
from ..interrupt import Interrupted, checkpoint
from ..planning.coordinator import Coordinator
from ..planning.plans import Obstacle
from ..results.manifest import config_hash
from ..results.metrics import Footprints, min_circle_to_rectangle, overlaps
from ..results.writer import OutputError, RunWriter
from ..scenarios.conflicts import movements
from ..scenarios.routes import ControlledSpec, build_vehicles, read_net
from ..scenarios.sumocfg import read_sumocfg, run_window, written_copy
from ..scenarios.traffic import selector, write_demand
from ..vehicle import TrackingLimits, make_controller
from ..vehicle.model import VehicleState
from .control import Supervision, Supervisor
from .ends import EndWatch
from .executed import ExecutedBounds
from .fleet import Fleet
from .junction_reader import JunctionReader, nearer
from .lifecycle import Lifecycle
from .merge_reader import MergeReader, Merging
from .meter import traffic_meter
from .perception import Perceiver
from .planners import make_planner, warm_up_for
from .signals import SignalReader
from .stats import RunStats
from .stops import StopMeter
from .summary import RunEnd, RunSummary, run_summary
from .sumo.options import SumoOptions
from .sumo.prefix import unprefix
from .sumo.session import SumoSession
from .sumo.sumo_api import EMPTY_TRAFFIC
from .sumo.versions import checked_versions
from .takeover import TakeOver


def run(cfg: ScenarioConfig, net_file: Path, out: Path, steps: int | None = None,
        backend: str = "libsumo", gui: bool = False,
        progress: Callable[[int, int], None] | None = None, sumocfg: Path | None = None,
        route_files: tuple[Path, ...] = ()) -> RunSummary:
    """Run ``cfg`` for ``steps`` steps (default and at most: its duration) and write the results
    to ``out``, covering [begin, begin + steps T_r] in SUMO's time.

    ``sumocfg`` / ``route_files``: a user's own SUMO scenario (see ``scenarios.files.resolve_files``),
    whose vehicles selected by ``cfg.controlled`` are taken over when they depart. The run begins at
    the sumocfg's begin and ends at its end or after ``sim.duration`` (:func:`run_window`); without
    ``gui``, the sumocfg's GUI-only options are left out of a copy in the run folder.
    """
    warm_up_for(cfg)  # a start-up cost like the imports: before SUMO starts and the wall clock
    wall0 = time.perf_counter()
    sim = cfg.sim
    T_r = sim.T_r
    own = read_sumocfg(sumocfg) if sumocfg is not None else None
    begin, total = run_window(sim.duration, "duration" in sim.model_fields_set, T_r, own)
    n_steps = total if steps is None else min(steps, total)
    specs = build_vehicles(cfg, net_file)
    loop: _Loop | None = None
    try:
        with RunWriter(out, plans=cfg.outputs.plans) as writer:
            extra: tuple[str, ...] = ()
            if cfg.traffic is not None:
                demand = writer.tmp / "demand.rou.xml"
                try:
                    write_demand(cfg, net_file, demand, n_steps * T_r)
                except OSError as exc:
                    raise OutputError(f"{demand}: cannot write: {exc.strerror}") from None
                route_files = (*route_files, demand)
                if cfg.traffic.ssm:
                    extra = ("--device.ssm.file", str(writer.tmp / "ssm.xml"),
                             "--device.ssm.measures", "TTC", "--device.ssm.thresholds",
                             repr(cfg.traffic.ttc_threshold), "--device.ssm.trajectories", "false")
            if own is not None and own.gui_only and not gui:
                sumocfg = written_copy(own, writer.tmp / f"{sumocfg.stem}.nogui.sumocfg",
                                       own.gui_only)
            opts = SumoOptions(net_file=net_file, sumocfg=sumocfg, route_files=route_files,
                               step_length=T_r, seed=sim.seed, begin=begin,
                               lateral_resolution=sim.lateral_resolution, gui=gui,
                               collision_output=writer.tmp / "sumo_collisions.xml",
                               tripinfo_output=writer.tmp / "tripinfo.xml", extra_args=extra)
            with SumoSession.start(opts, backend=backend) as sumo:
                # the paths as they will be once the run is complete, not the partial folder's
                command = shlex.join(a.replace(f"{writer.tmp}{os.sep}", f"{writer.out}{os.sep}")
                                     for a in sumo.command)
                loop = open_loop(cfg, net_file, specs, sumo, writer, command,
                                 own.step_length() if own else None)
                loop.start()
                drive(loop, range(n_steps), progress and (lambda k: progress(k, n_steps)))
                summary = finish(loop, wall0)
    except Interrupted as exc:
        exc.t = None if loop is None else loop.t
        exc.written = loop is not None and loop.w.committed  # it came during the final rename
        raise
    return summary


def open_loop(cfg: ScenarioConfig, net_file: Path, specs: list[ControlledSpec],
              sumo: SumoSession, writer: RunWriter, command: str,
              sumocfg_step: float | None = None) -> _Loop:
    """The loop of a run on ``sumo``, its SUMO command and config written into the run folder;
    :meth:`_Loop.start` comes next (it inserts the configured vehicles and steps SUMO once)."""
    warm_up_for(cfg)  # the Bridge's path: before its first timed replanning
    versions = checked_versions(sumo.version(), sumo.backend)  # refuses a mismatched SUMO
    writer.text("sumo_command.txt", command + "\n")
    writer.text("config.yaml", yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False))
    loop = _Loop(cfg, net_file, specs, sumo, writer, cfg.planner.params(cfg.sim.T_r),
                 sumocfg_step=sumocfg_step)
    loop.versions = versions
    return loop


def drive(loop: _Loop, steps: Iterable[int], progress: Callable[[int], None] | None = None) -> None:
    """Step ``loop`` once per ``k`` in ``steps``, until they end or no controlled vehicle is
    left (and none can come: no ``controlled:`` or traffic selection); ``progress(k + 1)`` after
    each."""
    t_loop = time.perf_counter()
    try:
        for k in steps:
            checkpoint()  # an interrupt swallowed on its way stops the run here
            if not loop.step(k) and loop.selector is None:
                break
            if progress:
                progress(k + 1)
    finally:
        loop.stats.time_loop = time.perf_counter() - t_loop


def finish(loop: _Loop, wall0: float) -> RunSummary:
    """Close the session (an own SUMO then flushes its outputs, tripinfo and SSM, which the
    summary reads), write ``summary.csv`` and the manifest and move the run folder into place."""
    loop.sumo.close()
    unprefix(loop.w.tmp)  # a sumocfg's output-prefix renamed them
    summary = loop.summary(time.perf_counter() - wall0)
    cfg = loop.cfg
    loop.w.commit(summary.values, {"config_sha256": config_hash(cfg.model_dump(mode="json")),
                                   "seed": cfg.sim.seed, "versions": loop.versions,
                                   "backend": loop.sumo.backend, "command": sys.orig_argv})
    return summary


class _Loop(Supervision, Fleet, Merging, Lifecycle, TakeOver):
    def __init__(self, cfg: ScenarioConfig, net_file: Path, specs: list[ControlledSpec],
                 sumo: SumoSession, writer: RunWriter, p, sumocfg_step: float | None = None) -> None:
        self.cfg, self.net_file, self.sumo, self.w, self.p = cfg, net_file, sumo, writer, p
        self.versions: dict[str, str | None] = {}  # the manifest's, set by open_loop
        self.sumocfg_step = sumocfg_step  # the user's sumocfg's step length, replaced by T_r
        self.stats = RunStats(n_controlled=len(specs))
        self.taken_over: set[str] = set()
        self.sumo_drives = cfg.planner.kind == "sumo"
        # departures to take over: a user scenario's selection, or the traffic's cav vehicles
        self.selector = cfg.controlled or (selector(cfg.traffic) if cfg.traffic else None)
        self.background = EMPTY_TRAFFIC
        self.perception = Perceiver(net_file, cfg.sim.perception_radius, p.T_s, p.H)
        self.meter = traffic_meter(cfg, net_file, p.T_r)
        self.seen_background: set[str] = set()
        self.stops = StopMeter(sumo)  # long stops of the controlled vehicles, signal waits apart
        self.coord = make_planner(cfg, p)
        # signals: read (and red-light entries counted) wherever the network has any; obeyed by
        # the CFS-DMPC planners with sim.traffic_lights (MCCFS and ORCA do not read them)
        self.signals = SignalReader(sumo, p.H * p.T_s) \
            if read_net(net_file).getTrafficLights() else None
        self.obey_signals = cfg.sim.traffic_lights and isinstance(self.coord, Coordinator)
        # the junction protocol among the CFS-DMPC planners (planning/junction.py)
        self.junctions = JunctionReader(sumo, movements(net_file), cfg.planner.junction,
                                        cfg.sim.decel_comfort if cfg.ticket_speed() else None,
                                        cfg.waiting_inside()) \
            if cfg.junction_protocol() and isinstance(self.coord, Coordinator) else None
        # gap acceptance off ending lanes and anticipated cut-ins (sim/merge_reader.py), CFS-DMPC only
        self.merges = MergeReader(cfg, net_file, p.T_s, p.H) \
            if cfg.sim.for_vehicles(True).merge_gaps and self.selector is not None \
            and isinstance(self.coord, Coordinator) else None
        # ORCA's agents are holonomic: they move exactly along their new velocity
        self.tracking = "ideal" if cfg.planner.kind == "orca" else cfg.sim.tracking
        self.controller = make_controller(cfg.sim.controller, cfg.sim.wheelbase, p.T_r)
        self.states: dict[str, VehicleState] = {}
        self.spec = {s.id: s for s in specs}
        self.size: dict[str, tuple[float, float]] = {}  # half-length, half-width per subject [m]
        self.commands: dict[str, tuple[float, float]] = {}
        self.overlapping: set[tuple[str, str]] = set()
        self.arrived: list[str] = []  # left control: removed at their goal, released, handed back
        self.supervisor = Supervisor(cfg.sim, net_file, p.T_s, p.T_r, cfg.executed_bounds())
        # the executed-step bounds (on: cfg.executed_bounds()) and metrics of taken-over vehicles,
        # in user scenarios and wherever the bounds are on
        self.bounds = ExecutedBounds(cfg.sim, net_file, p.T_r, TrackingLimits().delta_max,
                                     sumo, cfg.executed_bounds()) \
            if self.selector is not None and not self.sumo_drives \
            and (cfg.controlled is not None or cfg.executed_bounds()) else None
        self.ever_taken_over: set[str] = set()
        self.own_max_speed: dict[str, float] = {}  # taken-over vehicles' vType maxSpeed [m/s]
        self.handed_back: set[str] = set()
        # the vehicles' positions at their last record: those of the last record's vehicles in
        # _last_rec (ids, x, y), the older ones in _last_pos
        self._last_pos: dict[str, tuple[float, float]] = {}
        self._last_rec: tuple[list[str], np.ndarray, np.ndarray] | None = None
        self._sizes: tuple[list[str], np.ndarray, np.ndarray] | None = None  # of _half_sizes
        self._command_cols: tuple[list[str], list[float], list[float]] | None = None  # of _track
        self._ends: tuple[list[str], list, list[float]] | None = None  # of _release_finished
        self.ends = EndWatch()
        self._columns: tuple | None = None  # ids, states, x, y, theta, v of the controlled
        self.t = 0.0
        self.t_begin = 0.0  # SUMO's time at the first step (a sumocfg's begin)

    def summary(self, wall: float) -> RunSummary:
        """The run's summary row, ``wall`` seconds after it began."""
        end = RunEnd(self.w.tmp, set(self.spec), set(self.states), set(self.background.ids),
                     self.seen_background, self.arrived, self.ever_taken_over, self.handed_back,
                     self.meter, self.stops, self.bounds,
                     self.signals.red_light_entries if self.signals else 0, self.sumo_drives,
                     self.t, self.t_begin, self.sumocfg_step)
        return run_summary(self.cfg, self.stats, end, wall)

    def _clock(self) -> float:
        """The run's time: SUMO's time at the begin of the step just made, as SUMO's own outputs
        (tripinfo, collisions, FCD) stamp a step. The vehicles inserted before the first step are
        at t = begin (0 unless a sumocfg sets one), and a run of D / T_r steps ends at t = begin +
        D. (SUMO refuses a negative --begin.)"""
        return round(self.sumo.time - self.p.T_r, 6)

    def start(self) -> None:
        """Insert the configured vehicles and step SUMO once, which places them; take over the
        selected vehicles that departed in that step."""
        specs = self._insert_configured()
        self.sumo.step()
        self.t = self.t_begin = self._clock()
        events = self._step_length_note() + self._adopt_inserted(specs) + self._take_over_departed()
        self.w.rows("events", events + self._record())

    def step(self, k: int) -> bool:
        """One T_r; returns False when no controlled vehicle is left."""
        t = self.t
        if not self.states:
            if self.selector is None:
                return False
            t0 = time.perf_counter()
            self.sumo.step()  # a user's scenario: wait for selected vehicles to depart
            self.stats.time_sumo += time.perf_counter() - t0
            self.t = self._clock()
            events = self._lifecycle() + self._take_over_departed() + self._record()
            self.w.rows("events", events)
            return False
        stops, events = self.signals.read(t, self.states) if self.signals else ({}, [])
        if self.sumo_drives:  # the baseline: SUMO moves the scenario's vehicles, we measure
            self.w.rows("events", events + self._advance())
            return True
        obstacles = self._perceived(t)  # the bridge's: it reads SUMO's vehicles
        t0 = time.perf_counter()
        previous = {vid: pl.plan for vid, pl in self.coord.planners.items()}
        if not self.obey_signals:
            stops = {}
        if self.merges:
            lines, merge_events = self._merging(t, obstacles)
            events += merge_events
            stops = nearer(stops, lines, self.states)
        protocol_kw: dict = {}
        if self.junctions:
            held, protocol = self.junctions.read(t, self.states, {v: self.size[v][0]
                                                                  for v in self.states},
                                                 self.background.states())
            events += protocol
            stops = nearer(stops, held, self.states)
            protocol_kw = {"tickets": self.junctions.order(), "held": self.junctions.claimed}
        # CFS-DMPC guards each plan as it is made (before the later vehicles of the round plan
        # against it), its fallback braking to every stop line of the step, the junction
        # protocol's too; the other planners' plans are guarded after their round
        guarded: list[tuple] = []
        guard = ({"check": self._guard(t, previous, stops or None, guarded)}
                 if isinstance(self.coord, Coordinator) else {})
        if stops or guard or protocol_kw:
            rnd = self.coord.round(t, self.states, obstacles, stops=stops, **protocol_kw, **guard)
        else:
            rnd = self.coord.round(t, self.states, obstacles)
        self.stats.time_planning += time.perf_counter() - t0
        results, hand_back, supervised = self._supervise(t, rnd.results, previous,
                                                         stops or None, checked=bool(guard))
        events += guarded + supervised
        self.stats.consensus.append(rnd.consensus)
        self.stats.round_times.append(t)
        for e in rnd.deadlock_events:
            self.stats.deadlocks += e.kind == "detected"
            self.stats.deadlocks_resolved += e.kind == "restored"
            events.append((t, f"deadlock_{e.kind}", e.vehicle, "", f"v_des={e.v_des:.3f}"))
        events += self._planner_stats(t, results)
        events += self._track(t, results, hand_back)
        self.w.rows("events", events + self._advance())
        return True

    def _advance(self) -> list[tuple]:
        """Step SUMO; record teleports, collisions, trajectories; release, take over."""
        events = []
        t0 = time.perf_counter()
        self.sumo.step()
        self.stats.time_sumo += time.perf_counter() - t0
        self.t = self._clock()
        events += self._lifecycle()
        if self.sumo_drives:
            gone = set(self.sumo.arrived())
            for vid in [v for v in self.states if v in gone]:
                del self.states[vid]
                self.arrived.append(vid)
                events.append((self.t, "arrived", vid, "", ""))
            now = self.sumo.states([v for v in self.states])
            self.states = {v: VehicleState(st.x, st.y, st.theta, st.speed) for v, st in now.items()}
        if self.signals:
            events += self.signals.crossings(self.t, list(self.states))
        tp = self.sumo.teleports()
        self.stats.teleports += len(tp)
        events += [(self.t, "teleport_start", v, "", "") for v in tp.starting]
        events += [(self.t, "teleport_end", v, "", "") for v in tp.ending]
        for c in self.sumo.collisions():
            pair = (c.collider, c.victim)
            if pair not in self.stats.collided_sumo:
                self.stats.collided_sumo.add(pair)
                events.append((self.t, "collision_sumo", c.collider, c.victim, c.type))
        events += self._record()
        if not self.sumo_drives:
            events += self._release_finished()
        events += self._take_over_departed()  # recorded from the next step on
        # not their own obstacle in the next round (their first plan was infeasible against it)
        self.background = self.background.without(self.states)
        return events

    def _record(self) -> list[tuple]:
        """Trajectories of every vehicle at the current time, and the own footprint check: one
        pass over the states, as columns (the controlled vehicles first, then SUMO's)."""
        t, states = self.t, self.states
        bg = self.sumo.background().without(states)  # without the ones SUMO drives for us
        self.background = bg
        self.seen_background.update(bg.ids)
        ids, x, y, theta, speed = self._state_columns()
        self._add_path_lengths(ids, x, y)
        lanes = self.sumo.lane_ids(ids)
        keep = self.cfg.outputs.trajectories
        cmd, self._command_cols = self._command_cols, None  # the tracking's of this step
        if keep != "none" and ids:
            if cmd is not None and cmd[0] == ids:
                acc, steer = cmd[1], cmd[2]
            else:
                none = ("", "") if self.sumo_drives else (0.0, 0.0)
                commands = [self.commands.get(vid, none) for vid in ids]
                acc, steer = [c[0] for c in commands], [c[1] for c in commands]
            # the time's text made once (the csv module writes a float as its repr)
            self.w.columns("trajectories", ([repr(t)] * len(ids), ids, [1] * len(ids), x, y, speed,
                                            theta, lanes, acc, steer))
        n_bg = len(bg.ids)
        if keep == "all" and n_bg:
            self.w.columns("trajectories", ([repr(t)] * n_bg, bg.ids, [0] * n_bg, bg.x, bg.y, bg.speed,
                                            bg.theta, bg.lanes, [""] * n_bg, [""] * n_bg))
        self.meter.count_arrivals(t, len(self.sumo.arrived()))
        all_ids = ids + bg.ids
        if not all_ids:
            return []
        hl, hw = self._half_sizes(ids)
        fp = Footprints(all_ids, np.column_stack([np.concatenate([x, bg.x]), np.concatenate([y, bg.y])]),
                        np.concatenate([theta, bg.theta]), np.concatenate([hl, bg.length / 2]),
                        np.concatenate([hw, bg.width / 2]), np.arange(len(all_ids)) < len(ids))
        self.meter.update(t, all_ids, fp.centres, np.concatenate([speed, bg.speed]), fp.controlled)
        self.meter.update_edges(t, all_ids, lanes + bg.lanes)
        self.stops.update(t, ids, speed.tolist())
        self.stats.min_distance = min(self.stats.min_distance, min_circle_to_rectangle(fp))
        now = set(overlaps(fp, self.cfg.sim.collision_radius))
        events = [(t, "collision_own", a, b, "footprints overlap")
                  for a, b in sorted(now - self.overlapping) if (a, b) not in self.stats.collided_own]
        self.stats.collided_own |= now
        self.overlapping = now
        return events

    def _perceived(self, t: float) -> list[Obstacle]:
        """SUMO's vehicles within the perception radius of a controlled one (:func:`perceive`)."""
        _, x, y, _, _ = self._state_columns()
        return self.perception.obstacles(self.background, np.column_stack([x, y]), t)
