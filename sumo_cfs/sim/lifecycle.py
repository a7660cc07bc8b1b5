"""A controlled vehicle's life outside the planners' hands: SUMO or the user removes it, SUMO
teleports it, the user reroutes, moves or slows it (a collaborator of the co-simulation loop,
:mod:`sumo_cfs.sim.loop`). Right after each SUMO step, before anything reads the controlled
vehicles, :meth:`Lifecycle.after_step` lets go of those that are no longer the planners' and
gives a rerouted one a reference path along its new route; each with an event (the table in
``docs/usage/own-loop.md``)."""

from __future__ import annotations

from pathlib import Path

from ..config import ControlSelector, ScenarioConfig
from ..planning.coordinator import RoundPlanner
from ..scenarios.routes import ScenarioError, take_over_spec
from .control import Supervisor
from .fleet import Fleet
from .junction_reader import JunctionReader
from .sumo.session import SumoSession


class Lifecycle:
    """What SUMO and the user did to the controlled vehicles in the last step."""

    def __init__(self, cfg: ScenarioConfig, net_file: Path, sumo: SumoSession, fleet: Fleet,
                 coord: RoundPlanner, supervisor: Supervisor, junctions: JunctionReader | None,
                 selector: ControlSelector | None) -> None:
        self.cfg, self.net_file, self.sumo, self.fleet, self.coord = cfg, net_file, sumo, fleet, coord
        self.supervisor, self.junctions, self.selector = supervisor, junctions, selector
        self.sumo_drives = cfg.planner.kind == "sumo"

    def after_step(self, t: float) -> list[tuple]:
        """The controlled vehicles that SUMO removed (``arrived``, ``collision_removed``), the
        user removed (``removed_by_user``), SUMO teleported (``teleported``) or the user moved
        (``taken_by_user``) leave the planners; those the user rerouted follow the new route
        (``rerouted``)."""
        sumo, events = self.sumo, []
        arrived, vanished = sumo.arrived(), sumo.vanished()
        if arrived or vanished:
            gone = set(vanished) if self.sumo_drives else set(arrived) | set(vanished)
            ours = [v for v in self.fleet.states if v in gone]
            colliding = set(sumo.colliding()) if ours else set()
            for vid in ours:
                why = ("collision_removed" if vid in colliding else
                       "removed_by_user" if vid in vanished else "arrived")
                sumo.forget_controlled(vid)
                events.append(self._leave(t, vid, why, ""))
            events += [(t, "removed_by_user", vid, "", "not controlled")
                       for vid in vanished if vid not in ours]
        for vid in [v for v in sumo.teleports().starting if v in self.fleet.states]:
            sumo.let_go(vid, self.fleet.spec[vid].v_des)
            events.append(self._leave(t, vid, "teleported", ""))
        if not sumo.attached or self.sumo_drives:
            return events
        for vid, what in sumo.moved_by_user(list(self.fleet.states)).items():
            sumo.let_go(vid, self.fleet.spec[vid].v_des)
            events.append(self._leave(t, vid, "taken_by_user", what))
        followed = {v: self.fleet.spec[v].edges for v in self.fleet.states}
        for vid, route in sumo.rerouted(list(self.fleet.states), followed).items():
            events.append(self._reroute(t, vid, route))
        return events

    def _leave(self, t: float, vid: str, kind: str, note: str) -> tuple:
        """Drop ``vid`` from the planners and the loop; its event."""
        self.coord.remove(vid)
        self.supervisor.forget(vid)
        del self.fleet.states[vid]
        self.fleet.taken_over.discard(vid)
        self.fleet.commands.pop(vid, None)
        self.fleet.changed()
        return (t, kind, vid, "", note)

    def _reroute(self, t: float, vid: str, route: tuple[str, ...]) -> tuple:
        """A fresh planner on a reference path along ``route``'s lanes from where it is."""
        st, spec = self.fleet.states[vid], self.fleet.spec[vid]
        lane = self.sumo.lane_id(vid)
        index = int(lane.rsplit("_", 1)[1]) if lane and not lane.startswith(":") \
            else spec.target_lane
        sel = self.selector or ControlSelector(ids=[vid], v_des=spec.v_des)
        try:
            new = take_over_spec(vid, st, list(route), index, spec.v_des, self.cfg,
                                 self.net_file, sel)
        except ScenarioError as exc:
            self.sumo.let_go(vid, spec.v_des)
            return self._leave(t, vid, "taken_by_user", f"no reference along its new route: {exc}")
        self.fleet.spec[vid] = new
        self.fleet.replan(self.coord, vid, new, st, t)
        if self.junctions:
            self.junctions.add(vid, list(new.edges), new.route.path)
        self.supervisor.forget(vid)
        self.fleet.end_columns = None
        return (t, "rerouted", vid, "", "route=" + " ".join(route))
