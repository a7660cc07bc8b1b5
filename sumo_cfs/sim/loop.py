"""The co-simulation loop: SUMO steps the world, CFS-DMPC plans the controlled vehicles.

A thin orchestrator (the shape of CARLA's Co-Simulation/Sumo): every step of ``T_r`` it
1. runs one coordinator round on the controlled vehicles' states (Algorithm 1),
2. advances each controlled vehicle one ``T_r`` along its new plan (ideal tracking, or the tracking
   controller on the kinematic bicycle model),
3. writes the new poses into SUMO with ``moveToXY`` and steps SUMO,
4. records trajectories, plans, planner statistics, SUMO's collisions and our own footprint check.
Steps 1-3 up to SUMO's step are :meth:`Loop.plan`, step 4 after it :meth:`Loop.stepped`, so that
a caller that steps SUMO itself (the Bridge) makes the two halves around its own step. The
controlled vehicles' states are the project's own (SUMO's reported speed is capped and derived
from displacement); SUMO is the world they are written into.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..config import ScenarioConfig
from ..planning.coordinator import Coordinator
from ..planning.params import PlannerParams
from ..planning.plans import Obstacle
from ..results.writer import RunWriter
from ..scenarios.conflicts import movements
from ..scenarios.routes import ControlledSpec, read_net
from ..scenarios.traffic import selector
from ..vehicle import TrackingLimits
from ..vehicle.model import VehicleState
from .bodies import Bodies
from .control import Supervision, Supervisor
from .executed import ExecutedBounds
from .fleet import Fleet
from .junction_reader import JunctionReader, nearer
from .levels import Levels
from .lifecycle import Lifecycle
from .merge_reader import MergeReader, Merging
from .meter import traffic_meter
from .moves import Mover
from .perception import Perceiver
from .planner_log import planner_rows
from .planners import make_planner
from .record import Recorder
from .signals import SignalReader
from .stats import RunStats
from .stops import StopMeter
from .summary import RunEnd, RunSummary, run_summary
from .sumo.session import SumoSession
from .sumo.sumo_api import EMPTY_TRAFFIC
from .takeover import TakeOver
from .waiting import Waiting


class Loop:
    """The co-simulation loop of one run: composes its collaborators (the fleet, the supervision,
    the take-over, the vehicles' lives, the merges, the moves, the record) and orchestrates a
    step: :meth:`plan` before SUMO's step, :meth:`stepped` after it."""

    def __init__(self, cfg: ScenarioConfig, net_file: Path, specs: list[ControlledSpec],
                 sumo: SumoSession, writer: RunWriter, p: PlannerParams,
                 sumocfg_step: float | None = None) -> None:
        self.cfg, self.net_file, self.sumo, self.w, self.p = cfg, net_file, sumo, writer, p
        self.versions: dict[str, str | None] = {}  # the manifest's, set by open_loop
        self.sumocfg_step = sumocfg_step  # the user's sumocfg's step length, replaced by T_r
        self.stats = stats = RunStats(n_controlled=len(specs))
        self.sumo_drives = cfg.planner.kind == "sumo"
        # departures to take over: a user scenario's selection, or the traffic's cav vehicles
        self.selector = sel = cfg.controlled or (selector(cfg.traffic) if cfg.traffic else None)
        self.background = EMPTY_TRAFFIC
        self.perception = Perceiver(net_file, cfg.sim.perception_radius, p.T_s, p.H)
        self.meter = traffic_meter(cfg, net_file, p.T_r)
        self.stops = StopMeter(sumo)  # long stops of the controlled vehicles, signal waits apart
        self.coord = coord = make_planner(cfg, p)
        # signals: read (and red-light entries counted) wherever the network has any; obeyed by
        # the CFS-DMPC planners with sim.traffic_lights (MCCFS and ORCA do not read them)
        self.signals = SignalReader(sumo, p.H * p.T_s) \
            if read_net(net_file).getTrafficLights() else None
        self.obey_signals = cfg.sim.traffic_lights and isinstance(coord, Coordinator)
        # the junction protocol among the CFS-DMPC planners (planning/junction.py)
        self.junctions = junctions = JunctionReader(
            sumo, movements(net_file), cfg.planner.junction,
            cfg.sim.decel_comfort if cfg.ticket_speed() else None, cfg.waiting_inside()) \
            if cfg.junction_protocol() and isinstance(coord, Coordinator) else None
        # roads crossing without a junction (sim/levels.py): vehicles there do not meet
        on = cfg.sim.grade_separation
        self.levels = levels = Levels(net_file) \
            if (on if on is not None else cfg.controlled is not None) else None
        self.supervisor = supervisor = Supervisor(cfg.sim, net_file, p.T_s, p.T_r,
                                                  cfg.executed_bounds())
        # the executed-step bounds (on: cfg.executed_bounds()) and metrics of taken-over vehicles,
        # in user scenarios and wherever the bounds are on
        self.bounds = bounds = ExecutedBounds(cfg.sim, p.T_r, TrackingLimits().delta_max,
                                              sumo, cfg.executed_bounds(), levels) \
            if sel is not None and not self.sumo_drives \
            and (cfg.controlled is not None or cfg.executed_bounds()) else None
        self.fleet = fleet = Fleet(specs, cfg.planner.geometry_for(cfg.controlled is not None))
        # gap acceptance off ending lanes and anticipated cut-ins (sim/merge_reader.py), CFS-DMPC only
        self.merging = Merging(cfg, net_file, sumo, fleet, coord, MergeReader(cfg, net_file, p.T_s, p.H),
                               junctions, bounds, sel) \
            if cfg.sim.for_vehicles(True).merge_gaps and sel is not None \
            and isinstance(coord, Coordinator) else None
        self.supervision = Supervision(cfg, net_file, p, sumo, fleet, coord, supervisor, bounds,
                                       stats, sel)
        # take-overs that wait for a lane that leads on (sim/waiting.py)
        waiting = Waiting(self.merging.merges) \
            if self.merging is not None and cfg.sim.for_vehicles(True).take_over_wait else None
        self.take_over = TakeOver(cfg, net_file, p, sumo, fleet, coord, junctions, bounds, stats,
                                  sel, sumocfg_step, waiting)
        self.lifecycle = Lifecycle(cfg, net_file, sumo, fleet, coord, supervisor, junctions, sel)
        self.mover = Mover(cfg, p, sumo, fleet, coord, supervisor, bounds, stats)
        on = cfg.sim.sumo_bodies  # SUMO's bodies along their trails in the own check (sim/bodies.py)
        bodies = Bodies(p.T_r) if (on if on is not None else cfg.controlled is not None) else None
        self.recorder = Recorder(cfg, sumo, writer, fleet, self.meter, self.stops, stats, bodies,
                                 levels)
        self.t = 0.0
        self.t_begin = 0.0  # SUMO's time at the first step (a sumocfg's begin)
        # what stepped() does after SUMO's coming step, the step's events so far, and since when
        # SUMO has had the turn (see _set_after)
        self._after: Callable[[], list[tuple]] | None = None
        self._events: list[tuple] = []
        self._stepping_since: float | None = None

    def summary(self, wall: float) -> RunSummary:
        """The run's summary row, ``wall`` seconds after it began."""
        f = self.fleet
        end = RunEnd(self.w.tmp, set(f.spec), set(f.states), set(self.background.ids),
                     self.recorder.seen_background, f.arrived, f.ever_taken_over, f.handed_back,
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
        """Insert the configured vehicles, step SUMO once, which places them, and take over the
        selected vehicles that departed in that step."""
        self.insert()
        self.sumo.step()
        self.stepped()

    def insert(self) -> None:
        """Before SUMO's first step: insert the configured vehicles (the step places them)."""
        specs = self.take_over.insert_configured()
        self._after = lambda: self._started(specs)

    def step(self) -> bool:
        """One T_r: plan, SUMO's step, read back; False once no controlled vehicle is left and
        none can come (no ``controlled:`` or traffic selection), with SUMO not stepped."""
        if not self.plan():
            return False
        self.sumo.step()
        self.stepped()
        return True

    def plan(self) -> bool:
        """Before SUMO's step: plan the controlled vehicles and write their poses into SUMO (the
        step applies them); False, with nothing done, once none is left and none can come."""
        t, states = self.t, self.fleet.states
        if not states:
            if self.selector is None:
                return False
            self._set_after([], self._waited)  # a user's scenario: wait for selected vehicles
            return True
        stops, events = self.signals.read(t, states) if self.signals else ({}, [])
        if self.sumo_drives:  # the baseline: SUMO moves the scenario's vehicles, we measure
            self._set_after(events, self._advanced)
            return True
        obstacles = self._perceived(t)  # the bridge's: it reads SUMO's vehicles
        t0 = time.perf_counter()
        previous = {vid: pl.plan for vid, pl in self.coord.planners.items()}
        stops, protocol_kw = self._stop_lines(t, stops if self.obey_signals else {}, obstacles,
                                              events)
        # CFS-DMPC guards each plan as it is made (before the later vehicles of the round plan
        # against it), its fallback braking to every stop line of the step, the junction
        # protocol's too; the other planners' plans are guarded after their round
        guarded: list[tuple] = []
        guard = ({"check": self.supervision.guard(t, previous, stops or None, guarded)}
                 if isinstance(self.coord, Coordinator) else {})
        if guard and self.levels is not None:
            guard["apart"] = self._apart()
        if stops or guard or protocol_kw:
            rnd = self.coord.round(t, states, obstacles, stops=stops, **protocol_kw, **guard)
        else:
            rnd = self.coord.round(t, states, obstacles)
        self.stats.time_planning += time.perf_counter() - t0
        results, hand_back, supervised = self.supervision.supervise(
            t, rnd.results, previous, stops or None, checked=bool(guard))
        events += guarded + supervised
        self.stats.consensus.append(rnd.consensus)
        self.stats.round_times.append(t)
        for e in rnd.deadlock_events:
            self.stats.deadlocks += e.kind == "detected"
            self.stats.deadlocks_resolved += e.kind == "restored"
            events.append((t, f"deadlock_{e.kind}", e.vehicle, "", f"v_des={e.v_des:.3f}"))
        events += planner_rows(t, results, self.coord.planners, self.stats, self.w)
        for vid, why in hand_back.items():
            events += self.supervision.hand_back(t, vid, why)
        events += self.mover.track(t, results, hand_back, self.background)
        self._set_after(events, self._advanced)
        return True

    def _stop_lines(self, t: float, stops: dict, obstacles: list[Obstacle],
                    events: list[tuple]) -> tuple[dict, dict]:
        """The round's stop lines, the signals' ``stops`` and the merges' and junction protocol's
        nearer ones, and the protocol's arguments to the round; appends the merges' anticipated
        cut-ins to ``obstacles`` and the readers' events to ``events``."""
        states = self.fleet.states
        if self.merging:
            lines, merge_events = self.merging.lines(t, obstacles, self.background)
            events += merge_events
            stops = nearer(stops, lines, states)
        protocol_kw: dict = {}
        if self.junctions:
            held, protocol = self.junctions.read(t, states, {v: self.fleet.size[v][0] for v in states},
                                                 self.background.states())
            events += protocol
            stops = nearer(stops, held, states)
            protocol_kw = {"tickets": self.junctions.order(), "held": self.junctions.claimed}
        return stops, protocol_kw

    def _set_after(self, events: list[tuple], after: Callable[[], list[tuple]]) -> None:
        """What :meth:`stepped` does after SUMO's coming step, with this step's ``events`` so far;
        the time from now to then is SUMO's."""
        self._events, self._after = events, after
        self._stepping_since = time.perf_counter()

    def stepped(self) -> None:
        """After SUMO's step: read it back (trajectories, events, the vehicles' lives) and write
        the step's events."""
        if self._stepping_since is not None:
            self.stats.time_sumo += time.perf_counter() - self._stepping_since
        events, after = self._events, self._after
        self._events, self._after, self._stepping_since = [], None, None
        self.w.rows("events", events + after())

    def _started(self, specs: list[ControlledSpec]) -> list[tuple]:
        """After the first step: the inserted vehicles' states and planners, the first take-overs
        and record."""
        self.t = self.t_begin = self._clock()
        take = self.take_over
        events = take.step_length_note(self.t) + take.adopt_inserted(self.t, specs)
        return events + take.take_over_departed(self.t) + self._record()

    def _waited(self) -> list[tuple]:
        """After a step without controlled vehicles: the vehicles' lives, take-overs, record."""
        self.t = self._clock()
        return (self.lifecycle.after_step(self.t) + self.take_over.take_over_departed(self.t)
                + self._record())

    def _advanced(self) -> list[tuple]:
        """After a step of the controlled vehicles: record teleports, collisions, trajectories;
        release, take over."""
        events = []
        self.t = self._clock()
        events += self.lifecycle.after_step(self.t)
        fleet = self.fleet
        if self.sumo_drives:
            gone = set(self.sumo.arrived())
            for vid in [v for v in fleet.states if v in gone]:
                del fleet.states[vid]
                fleet.arrived.append(vid)
                events.append((self.t, "arrived", vid, "", ""))
            now = self.sumo.states([v for v in fleet.states])
            fleet.states = {v: VehicleState(st.x, st.y, st.theta, st.speed) for v, st in now.items()}
        if self.signals:
            events += self.signals.crossings(self.t, list(fleet.states))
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
            events += self.mover.release_finished(self.t)
        events += self.take_over.take_over_departed(self.t)  # recorded from the next step on
        # not their own obstacle in the next round (their first plan was infeasible against it)
        self.background = self.background.without(fleet.states)
        return events

    def _record(self) -> list[tuple]:
        """The record of every vehicle at the current time (:class:`Recorder`)."""
        self.background = self.sumo.background().without(self.fleet.states)  # not those SUMO
        # drives for us
        return self.recorder.record(self.t, self.background)

    def _apart(self) -> Callable[[str, str], bool]:
        """Which of the controlled and SUMO's vehicles are on roads crossing without a junction."""
        ids, x, y, _, _ = self.fleet.state_columns()
        bg = self.background
        return self.levels.pair_test([*ids, *bg.ids], [*self.sumo.lane_ids(ids), *bg.lanes],
                                     np.column_stack([np.concatenate([x, bg.x]),
                                                      np.concatenate([y, bg.y])]))

    def _perceived(self, t: float) -> list[Obstacle]:
        """SUMO's vehicles within the perception radius of a controlled one (:func:`perceive`)."""
        _, x, y, _, _ = self.fleet.state_columns()
        return self.perception.obstacles(self.background, np.column_stack([x, y]), t)
