"""A controlled vehicle's life outside the planners' hands: SUMO or the user removes it, SUMO
teleports it, the user reroutes, moves or slows it (a mixin of the co-simulation loop,
:mod:`sumo_cfs.sim.cosim`). Right after each SUMO step, before anything reads the controlled
vehicles, :meth:`Lifecycle._lifecycle` lets go of those that are no longer the planners' and
gives a rerouted one a reference path along its new route; each with an event (the table in
``docs/usage/own-loop.md``)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..config import ControlSelector, ScenarioConfig
from ..planning.coordinator import RoundPlanner
from ..planning.plans import Plan
from ..scenarios.routes import ControlledSpec, ScenarioError, take_over_spec
from ..vehicle.model import VehicleState
from .control import Supervisor
from .junction_reader import JunctionReader
from .sumo.session import SumoSession


class Lifecycle:
    """What SUMO and the user did to the controlled vehicles in the last step."""

    cfg: ScenarioConfig
    net_file: Path
    t: float
    sumo: SumoSession
    coord: RoundPlanner
    spec: dict[str, ControlledSpec]
    states: dict[str, VehicleState]
    commands: dict[str, tuple[float, float]]
    selector: ControlSelector | None
    taken_over: set[str]
    sumo_drives: bool
    supervisor: Supervisor
    junctions: JunctionReader | None
    _columns: tuple | None
    _sizes: tuple | None
    _ends: tuple | None
    _command_cols: tuple | None

    if TYPE_CHECKING:  # provided by the loop's Fleet
        def _replan(self, vid: str, spec: ControlledSpec, st: VehicleState, t: float,
                    initial_plan: Plan | None = None) -> None: ...

    def _lifecycle(self) -> list[tuple]:
        """The controlled vehicles that SUMO removed (``arrived``, ``collision_removed``), the
        user removed (``removed_by_user``), SUMO teleported (``teleported``) or the user moved
        (``taken_by_user``) leave the planners; those the user rerouted follow the new route
        (``rerouted``)."""
        sumo, events = self.sumo, []
        arrived, vanished = sumo.arrived(), sumo.vanished()
        if arrived or vanished:
            gone = set(vanished) if self.sumo_drives else set(arrived) | set(vanished)
            ours = [v for v in self.states if v in gone]
            colliding = set(sumo.colliding()) if ours else set()
            for vid in ours:
                why = ("collision_removed" if vid in colliding else
                       "removed_by_user" if vid in vanished else "arrived")
                sumo.forget_controlled(vid)
                events.append(self._leave(vid, why, ""))
            events += [(self.t, "removed_by_user", vid, "", "not controlled")
                       for vid in vanished if vid not in ours]
        for vid in [v for v in sumo.teleports().starting if v in self.states]:
            sumo.let_go(vid, self.spec[vid].v_des)
            events.append(self._leave(vid, "teleported", ""))
        if not sumo.attached or self.sumo_drives:
            return events
        for vid, what in sumo.moved_by_user(list(self.states)).items():
            sumo.let_go(vid, self.spec[vid].v_des)
            events.append(self._leave(vid, "taken_by_user", what))
        followed = {v: self.spec[v].edges for v in self.states}
        for vid, route in sumo.rerouted(list(self.states), followed).items():
            events.append(self._reroute(vid, route))
        return events

    def _leave(self, vid: str, kind: str, note: str) -> tuple:
        """Drop ``vid`` from the planners and the loop; its event."""
        self.coord.remove(vid)
        self.supervisor.forget(vid)
        del self.states[vid]
        self.taken_over.discard(vid)
        self.commands.pop(vid, None)
        self._columns = self._sizes = self._ends = self._command_cols = None
        return (self.t, kind, vid, "", note)

    def _reroute(self, vid: str, route: tuple[str, ...]) -> tuple:
        """A fresh planner on a reference path along ``route``'s lanes from where it is."""
        st, spec = self.states[vid], self.spec[vid]
        lane = self.sumo.lane_id(vid)
        index = int(lane.rsplit("_", 1)[1]) if lane and not lane.startswith(":") \
            else spec.target_lane
        sel = self.selector or ControlSelector(ids=[vid], v_des=spec.v_des)
        try:
            new = take_over_spec(vid, st, list(route), index, spec.v_des, self.cfg,
                                 self.net_file, sel)
        except ScenarioError as exc:
            self.sumo.let_go(vid, spec.v_des)
            return self._leave(vid, "taken_by_user", f"no reference along its new route: {exc}")
        self.spec[vid] = new
        self._replan(vid, new, st, self.t)
        if self.junctions:
            self.junctions.add(vid, list(new.edges), new.route.path)
        self.supervisor.forget(vid)
        self._ends = None
        return (self.t, "rerouted", vid, "", "route=" + " ".join(route))
