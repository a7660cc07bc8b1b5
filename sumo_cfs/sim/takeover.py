"""Vehicles coming under control (a collaborator of the co-simulation loop,
:mod:`sumo_cfs.sim.loop`): the configured vehicles inserted at their start poses, and the selected
vehicles of a user's scenario or of the traffic taken over as they depart."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

from ..config import ControlSelector, ScenarioConfig
from ..planning.coordinator import RoundPlanner
from ..planning.params import PlannerParams
from ..scenarios.routes import ControlledSpec, ScenarioError, read_net, take_over_spec
from ..scenarios.shapes import along_path, route_factor
from ..vehicle.bounds import Dynamics
from ..vehicle.model import VehicleState
from .drivable import not_drivable
from .executed import ExecutedBounds
from .fleet import Fleet
from .junction_reader import JunctionReader
from .stats import RunStats
from .sumo.session import CONTROLLED_TYPE, SumoSession
from .waiting import Waiting

DRIVEN_TYPE = "sumo_cfs_driven"  # the scenario's vehicles under ``planner: sumo``


class TakeOver:
    """Insertion and take-over: each vehicle's spec, size, state and planner."""

    def __init__(self, cfg: ScenarioConfig, net_file: Path, p: PlannerParams, sumo: SumoSession,
                 fleet: Fleet, coord: RoundPlanner, junctions: JunctionReader | None,
                 bounds: ExecutedBounds | None, stats: RunStats, selector: ControlSelector | None,
                 sumocfg_step: float | None, waiting: Waiting | None = None) -> None:
        self.cfg, self.net_file, self.p, self.sumo, self.fleet = cfg, net_file, p, sumo, fleet
        self.coord, self.junctions, self.bounds, self.stats = coord, junctions, bounds, stats
        self.selector, self.sumocfg_step, self.waiting = selector, sumocfg_step, waiting
        self.sumo_drives = cfg.planner.kind == "sumo"

    def insert_configured(self) -> list[ControlledSpec]:
        """Insert the configured vehicles at their start poses (the next SUMO step places them).
        Each has its configured length and width (default: the planner's ``2 l`` x ``2 w``), as a
        vType per size, in its rows, as the others' obstacle and in the own footprint check."""
        s = self.cfg.planner
        base = DRIVEN_TYPE if self.sumo_drives else CONTROLLED_TYPE
        types: dict[tuple[float, float], str] = {}
        specs = list(self.fleet.spec.values())
        for spec, v in zip(specs, self.cfg.vehicles, strict=True):
            size = (v.length or 2 * s.l, v.width or 2 * s.w)
            if size not in types:
                name = base if not types else f"{base}_{size[0]:g}x{size[1]:g}"
                # SUMO does not drive controlled vehicles: decelerations it infers from our moves
                # (a lateral move lowers its longitudinal speed) are not braking, so no warnings
                brake = {} if self.sumo_drives else dict(decel=1000.0, emergency_decel=1000.0)
                types[size] = self.sumo.define_controlled_type(name, length=size[0],
                                                               width=size[1], **brake)
            self.fleet.size[spec.id] = (size[0] / 2, size[1] / 2)
            st = spec.state
            if self.sumo_drives:
                self.sumo.add_driven(spec.id, list(spec.edges), st.x, st.y, st.theta, st.v,
                                     spec.v_des, types[size], spec.lane_index)
            else:
                self.sumo.add_controlled(spec.id, list(spec.edges), st.x, st.y, st.theta, st.v,
                                         types[size], lane_index=spec.lane_index)
        return specs

    def adopt_inserted(self, t: float, specs: list[ControlledSpec]) -> list[tuple]:
        """The inserted vehicles' states and planners (or SUMO's lane changes, under ``planner:
        sumo``), after the step that placed them; their events."""
        for spec in specs:
            self.fleet.states[spec.id] = spec.state
            if self.sumo.attached:
                self.sumo.watch(spec.id)
            if self.sumo_drives:
                self.sumo.request_lane(spec.id, spec.target_lane)
            else:
                self.coord.add(spec.id, spec.route, spec.v_des, spec.state, t,
                               capacity=len(specs) - 1, size=self.fleet.size[spec.id])
                if self.junctions:
                    self.junctions.add(spec.id, list(spec.edges), spec.route.path)
        kind = "driven_by_sumo" if self.sumo_drives else "taken_over"
        return [(t, kind, s.id, "", "") for s in specs]

    def take_over_departed(self, t: float) -> list[tuple]:
        """Take over the selected vehicles of a user's scenario that departed in the last step."""
        sel = self.selector
        if sel is None:
            return []
        events: list[tuple] = []
        wait = self.waiting
        departed = self.sumo.departed() if wait is None \
            else wait.candidates(self.sumo.departed(), self.sumo.arrived())
        for vid in departed:
            info = self.sumo.describe(vid)
            if not sel.matches(vid, info.type_id):
                continue
            why = not_drivable(self.sumo, vid) if self.cfg.controlled else None
            if why:
                events.append((t, "not_taken_over", vid, "", f"type={info.type_id} {why}"))
                continue
            st = self.sumo.states([vid])[vid]
            if wait is not None and wait.holds(t, vid, self.sumo.lane_ids([vid])[0], info.route,
                                               info.vclass, st.x, st.y, st.speed, events):
                continue  # SUMO's driver keeps it for now (sim/waiting.py)
            state = VehicleState(st.x, st.y, st.theta, st.speed)
            try:
                spec = take_over_spec(vid, state, list(info.route), info.lane_index,
                                      info.lane_speed, self.cfg, self.net_file, sel,
                                      vclass=info.vclass)
            except ScenarioError as exc:  # no lanes it may use along its route: SUMO keeps it
                events.append((t, "take_over_refused", vid, "", str(exc)))
                continue
            if self.cfg.controlled is not None:  # SUMO drove it along its lane
                state = along_path(state, spec.route.path)
                spec = replace(spec, state=state)
            self.fleet.spec[vid] = spec
            self.fleet.states[vid] = state
            # its own vType, kept in SUMO; as long as SUMO makes it on its route's lanes
            self.fleet.size[vid] = (info.length / 2 * route_factor(read_net(self.net_file), spec.edges),
                              info.width / 2)
            self.fleet.size_columns = None
            self.stats.n_controlled += 1
            if self.sumo_drives:  # the baseline: the same vehicles are followed, SUMO drives them
                events.append((t, "driven_by_sumo", vid, "", f"type={info.type_id}"))
                continue
            # a user's scenario: SUMO's drivers behind it see its own decel (sim/sumo/vehicles.py)
            self.sumo.take_over(vid, own_decel=self.cfg.controlled is not None)
            if self.sumo.attached:
                self.sumo.watch(vid)
            geometry = self.fleet.geometry
            self.coord.add(vid, spec.route, spec.v_des, state, t,
                           capacity=max(1, len(self.fleet.states) - 1), size=self.fleet.size[vid],
                           geometry=geometry)
            if self.junctions:
                self.junctions.add(vid, list(spec.edges), spec.route.path)
            self.fleet.taken_over.add(vid)
            self.fleet.ever_taken_over.add(vid)
            self.fleet.own_max_speed[vid] = self.sumo.max_speed(vid)
            if self.bounds is not None:
                self.bounds.add(vid, Dynamics(*self.sumo.dynamics(vid)))
            events.append((t, "taken_over", vid, "", f"type={info.type_id} size="
                           f"{info.length:g}x{info.width:g} geometry={geometry}"))
        return events

    def step_length_note(self, t: float) -> list[tuple]:
        """The user's sumocfg's own step length, replaced by ``T_r``: a warning and an event."""
        if self.sumocfg_step is None or math.isclose(self.sumocfg_step, self.p.T_r):
            return []
        note = f"the sumocfg's step-length {self.sumocfg_step:g} s is replaced by sim.T_r = {self.p.T_r:g} s"
        print(f"sumo_cfs: warning: {note}", file=sys.stderr)
        return [(t, "step_length_replaced", "", "", note)]
