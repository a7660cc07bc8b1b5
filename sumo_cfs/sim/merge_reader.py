"""Merging off a lane that ends (an acceleration lane): gap acceptance and anticipated cut-ins.

Each step before the round (:meth:`MergeReader.read`), with ``sim.merge_gaps``:

- **Gap acceptance.** A taken-over vehicle on a lane with no connection to its route's next edge
  drives a reference that stays on that lane to its end (``scenarios/lanes.py``, ``defer``). The
  vehicles on the target lane (the neighbour towards the lanes that continue, and the lanes
  leading into it; SUMO's and the controlled ones, from the step's states) are placed along it and
  :func:`~sumo_cfs.planning.merge.decide` accepts the gap beside the vehicle or says how to adjust
  to one it can reach: a line behind the new leader when too close to it, a speed to slow to for
  a target gap (a stop line whose profile brings it towards that speed, :meth:`_slow_line`),
  else it keeps going. The vehicle
  is held (a stop line) where the deferred change starts (its nominal length at the lane's limit,
  ``END_MARGIN`` before the end). On acceptance the caller rebuilds its reference from where it is, the change
  starting there (event ``merge_accepted`` with both gaps). A vehicle that can no longer stop
  before the hold point (one taken over past it) still waits for a gap, held ``END_MARGIN`` before
  the lane's end instead, as SUMO's drivers wait at the end of a lane they must leave; one that
  cannot stop before that either merges anyway (``merge_forced``).
- **Cut-ins.** A SUMO vehicle on such a lane, or on a lane into a zipper (or inside it), wholly
  ahead of a controlled vehicle on the lane it will move into (the neighbour; the lane the zipper
  feeds) or one leading into it, with less than :data:`CUT_IN_FACTOR` times the gap the
  controlled one needs behind it, enters the round as an extra obstacle on that lane (id
  ``<vid>>lane``), predicted at its speed along its centreline: it will change or merge in front
  of the controlled vehicle, and SUMO changes lanes in one step (measured: a 12 m truck at 15 m/s
  appeared 32 m ahead of a controlled car at 33 m/s, which then needed 7.7 m/s^2), and the QP
  keeps its time gap behind it. At a zipper this is how a controlled vehicle gives way to SUMO's
  (the junction protocol holds it only for controlled ones): a stop line behind a vehicle beside
  it asked for the controller's 5 m/s^2.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..config import ControlSelector, ScenarioConfig
from ..planning.coordinator import RoundPlanner
from ..planning.fallback import A_BRAKE
from ..planning.merge import Decision, GapRule, LaneVehicle, decide, follow_distance, required_gap
from ..planning.plans import Obstacle, Plan
from ..planning.reference import Path as RefPath
from ..planning.stopline import B_COMFORT, STOP_MARGIN, StopLine, can_stop
from ..scenarios.lanes import END_MARGIN, drops, forced, reachable
from ..scenarios.routes import ScenarioError, read_net, take_over_spec
from ..scenarios.shapes import geometry_factor, lane_path
from .executed import ExecutedBounds
from .fleet import Fleet
from .junction_reader import JunctionReader
from .sumo.session import SumoSession
from .sumo.sumo_api import Traffic

# a vehicle's own deceleration and the one a follower assumes it brakes at [m/s^2]
Decels = Callable[[str], tuple[float, float]]
WINDOW = 200.0  # target-lane vehicles this far from the merging one are considered [m]
CUT_IN_FACTOR = 2.0  # see the module doc
SLOW_TIME = 1.0  # a target speed is approached in steps of decel_comfort times this [s]


class MergeReader:
    """Gap acceptance and cut-ins on one network (module doc)."""

    def __init__(self, cfg: ScenarioConfig, net_file: Path, T_s: float, H: int) -> None:
        self.net = read_net(net_file)
        sim = cfg.sim
        stopping = cfg.merge_stopping()
        self.rule = GapRule(sim.merge_headway, sim.merge_min_gap, sim.decel_comfort, stopping,
                            sim.T_r, sim.follow_min_gap, sim.lane_change_time / 2.0)
        self.sim = sim
        self.avoid_drops = sim.for_vehicles(True).avoid_lane_drops
        self.T_s, self.H = T_s, H
        # vid -> the lane it accepted a gap on, and the reference it got for it
        self.accepted: dict[str, tuple[str, object]] = {}
        self._paths: dict[str, RefPath] = {}
        # (lane, next edge, vClass) -> the target lane and whether the vehicle is held before the end
        self._target: dict[tuple[str, str, str], tuple[str, bool] | None] = {}
        self._feeds: dict[str, frozenset[str]] = {}
        # where SUMO's drivers will move into another lane ahead of a controlled vehicle: from a
        # lane that ends (no connection at all, on an edge that continues) into its neighbour,
        # and from a lane into a zipper (and its internal lane) into the lane the zipper feeds
        self.into = {ln.getID(): t for e in self.net.getEdges() if e.getOutgoing()
                     for ln in e.getLanes() if not ln.getOutgoing()
                     and (t := self._neighbour(ln, None)) is not None}
        for node in self.net.getNodes():
            if node.getType() != "zipper":
                continue
            conns = node.getConnections()
            for c in conns:
                out = c.getToLane().getID()
                if sum(1 for d in conns if d.getToLane().getID() == out) > 1:
                    self.into[c.getFromLane().getID()] = out
                    if c.getViaLaneID():
                        self.into[c.getViaLaneID()] = out

    def path(self, lane: str) -> RefPath:
        p = self._paths.get(lane)
        if p is None:
            p = self._paths[lane] = lane_path(self.net.getLane(lane))
        return p

    def _neighbour(self, lane, nxt, vclass: str | None = None) -> str | None:
        """The lane next to ``lane`` towards the nearest lane of its edge that continues (to
        ``nxt``, or anywhere without one); with ``vclass``, only lanes it can change to
        (:func:`~sumo_cfs.scenarios.lanes.reachable`)."""
        edge, i = lane.getEdge(), lane.getIndex()
        near = reachable(edge, i, vclass) if vclass else set(range(edge.getLaneNumber()))
        good = [ln.getIndex() for ln in edge.getLanes() if ln.getIndex() in near and (
            (nxt is None and ln.getOutgoing()) or (nxt is not None and not forced(ln, nxt)))]
        if not good:
            return None
        want = min(good, key=lambda k: (abs(k - i), k))
        return edge.getLane(i + (1 if want > i else -1)).getID()

    def _feeding(self, lane: str) -> frozenset[str]:
        """``lane``, the internal lanes leading into it and the lanes leading into those."""
        if lane not in self._feeds:
            out = {lane}
            for via in self.net.getLane(lane).getIncoming():
                out.add(via.getID())
                out.update(ln.getID() for ln in via.getIncoming())
            self._feeds[lane] = frozenset(out)
        return self._feeds[lane]

    def target(self, lane: str, edges: tuple[str, ...],
               vclass: str = "passenger") -> tuple[str, bool] | None:
        """The lane to change to from ``lane`` if it has no connection to the route's next edge
        (held before its end), or it ends in a zipper lane drop and ``sim.avoid_lane_drops`` (not
        held: without a gap it merges in the zipper)."""
        if not lane or lane.startswith(":"):
            return None
        edge = lane.rsplit("_", 1)[0]
        if edge not in edges or edges.index(edge) + 1 >= len(edges):
            return None
        nxt = edges[edges.index(edge) + 1]
        key = (lane, nxt, vclass)
        if key not in self._target:
            ln = self.net.getLane(lane)
            nedge = self.net.getEdge(nxt)
            out = None
            if forced(ln, nedge):
                t = self._neighbour(ln, nedge, vclass)
                out = None if t is None else (t, True)
            elif self.avoid_drops and ln.getIndex() in (gone := drops(ln.getEdge(), nedge)):
                keep = [k for k in reachable(ln.getEdge(), ln.getIndex(), vclass) if k not in gone]
                if keep:
                    i = ln.getIndex()
                    want = min(keep, key=lambda k: (abs(k - i), k))
                    out = (ln.getEdge().getLane(i + (1 if want > i else -1)).getID(), False)
            self._target[key] = out
        return self._target[key]

    def _on(self, target: str, bg: Traffic, ctrl: list[tuple[str, Any, float]],
            at: tuple[dict[str, list[int]], dict[str, list[int]], dict[str, list[int]]],
            skip: str, decels: Decels | None) -> list[LaneVehicle]:
        """The vehicles on ``target`` and the lanes leading into it, placed along it: SUMO's
        (``bg``) and then the controlled ones (``ctrl``: id, state, half-length) but ``skip``,
        each in its order, found by lane in ``at`` (:func:`_by_lane` of each; its third: the
        controlled ones changing into a lane), with their ``decels`` (:data:`Decels`) when given."""
        feeds, path = self._feeding(target), self.path(target)
        bg_at, ctrl_at, into = at
        rows = [(bg.ids[k], bg.x[k], bg.y[k], float(bg.speed[k]), float(bg.length[k]) / 2)
                for k in sorted(k for lane in feeds for k in bg_at.get(lane, ()))]
        rows += [(v, st.x, st.y, float(st.v), hl) for v, st, hl in
                 (ctrl[j] for j in sorted({j for lane in feeds for j in ctrl_at.get(lane, ())}
                                          | set(into.get(target, ()))))
                 if v != skip]
        if not rows:
            return []
        s = path.project(np.array([[r[1], r[2]] for r in rows], dtype=float))[0]
        return [LaneVehicle(r[0], float(si), r[3], r[4], *(decels(r[0]) if decels else (None, None)))
                for r, si in zip(rows, s, strict=True)]

    def _changing(self, ctrl: dict[str, tuple[Any, str, float]],
                  specs: dict[str, Any]) -> dict[str, list[int]]:
        """The indices in ``ctrl`` of the vehicles that accepted a gap and are still on the lane
        they leave, by the lane they change into: the new follower or leader of a vehicle that
        looks for a gap there too, although SUMO places them on their old lane."""
        out: dict[str, list[int]] = {}
        for j, (vid, (_, lane, _)) in enumerate(ctrl.items()):
            if vid in self.accepted and vid in specs:
                found = self.target(lane, specs[vid].edges, specs[vid].vclass)
                if found is not None:
                    out.setdefault(found[0], []).append(j)
        return out

    def _hold(self, lane: str, latest: bool = False) -> float:
        """Where on ``lane`` a vehicle without a gap stops [m]: where the deferred change starts
        (its nominal length at the lane's limit, ``END_MARGIN`` before the end), and never later
        than a change of ``lane_change_min`` fits; ``latest``: ``END_MARGIN`` before the end, the
        last place it can wait for a gap on its lane."""
        ln, sim = self.net.getLane(lane), self.sim
        nominal = max(sim.lane_change_min, ln.getSpeed() * sim.lane_change_time)
        room = ln.getLength() * geometry_factor(ln) - END_MARGIN  # arc length, as the vehicle's s
        if latest:
            return max(room, 0.0)
        return room - nominal if room > nominal else max(room - sim.lane_change_min, 0.0)

    def _reachable_hold(self, lane: str, s_c: float, v: float) -> float | None:
        """Where on ``lane`` a vehicle whose centre is at ``s_c`` [m] at ``v`` [m/s] is held
        before its change: :meth:`_hold`, or past it (taken over there) the latest hold, the
        first it can stop at within ``A_BRAKE``; None: neither."""
        for latest in (False, True):
            hold = self._hold(lane, latest)
            if hold - s_c >= 0.0 and can_stop(v, hold - s_c, A_BRAKE):
                return hold
        return None

    def too_late(self, lane: str, edges: tuple[str, ...], vclass: str, x: float, y: float,
                 v: float) -> str | None:
        """Why a vehicle at ``x``, ``y`` at ``v`` on ``lane`` is not to be taken over yet: it
        must leave the lane before its end (no connection to the route's next edge), and a change
        of ``lane_change_min`` no longer fits before the latest hold point (its reference would
        start the change where it is, squeezed into what is left, beside the cars in the target
        lane), or it can stop at none of the hold points within ``A_BRAKE`` (the merge would change
        it blind, ``merge_forced``); SUMO's driver keeps it until it is on a lane that leads on.
        None: it can be taken over."""
        found = self.target(lane, edges, vclass)
        if found is None or not found[1]:
            return None
        s_c = float(self.path(lane).project(np.array([[x, y]]))[0][0])
        latest = self._hold(lane, latest=True)
        if latest - s_c >= self.sim.lane_change_min and self._reachable_hold(lane, s_c, v) is not None:
            return None
        left = latest + END_MARGIN - s_c
        return f"lane={lane} to={found[0]} left={left:.1f}m v={v:.2f}"

    def _slow_line(self, v: float, v_target: float) -> float:
        """How far ahead [m] a stop line slows a vehicle at ``v`` towards ``v_target`` < ``v``:
        its profile (``B_COMFORT``, ``stopline.cap_reference``) starts at ``v_line`` and meets
        the vehicle's own constant-speed positions at the horizon's end when ``v_line = v +
        B_COMFORT H T_s / 2`` (about no braking), and asks for about ``B_COMFORT`` from the start
        when ``v_line = v``; in between in proportion to how far ``v`` is above ``v_target``
        (fully at ``decel_comfort SLOW_TIME``)."""
        u = min((v - v_target) / (self.rule.decel * SLOW_TIME), 1.0)
        v_line = v + B_COMFORT * self.H * self.T_s / 2.0 * (1.0 - u)
        return v_line * v_line / (2.0 * B_COMFORT)

    def accept(self, vid: str, route: object) -> None:
        """Record the reference ``vid`` got for the gap it accepted on its current lane."""
        self.accepted[vid] = (self.accepted[vid][0], route)

    def read(self, t: float, ctrl: dict[str, tuple[Any, str, float]], specs: dict[str, Any],
             bg: Traffic, decels: Decels | None = None) -> tuple[dict[str, StopLine], list[str],
                                                            list[tuple]]:
        """Before a round at ``t``: ``ctrl`` {vid: (state with x, y, v; SUMO lane; half-length)} of
        the controlled vehicles, ``specs`` those that merge (the taken-over ones: their SUMO
        ``edges`` and ``route``), ``decels`` the vehicles' decelerations (with ``rule.stopping``).
        Returns the merge's stop lines, the vehicles to change now (their reference to be rebuilt
        from where they are, then :meth:`accept`) and events."""
        decels = decels if self.rule.stopping else None
        lines: dict[str, StopLine] = {}
        go: list[str] = []
        events: list[tuple] = []
        at: tuple | None = None  # the vehicles by lane, once a vehicle looks for a gap
        rows: list[tuple[str, Any, float]] = []
        for vid, (lane, route) in list(self.accepted.items()):
            if ctrl.get(vid, (None, ""))[1] != lane or vid not in specs \
                    or (route is not None and specs[vid].route is not route):
                del self.accepted[vid]  # it has left the lane or control, or was re-planned
        for vid, (st, lane, hl) in ctrl.items():
            if vid in self.accepted or vid not in specs:
                continue
            found = self.target(lane, specs[vid].edges, specs[vid].vclass)
            if found is None:
                continue
            target, held = found
            own = self.path(lane)
            s_c = float(own.project(np.array([[st.x, st.y]]))[0][0])
            hold = self._hold(lane)
            if not held and hold - s_c < 0.0:
                continue  # too late to change off a dropping lane: it merges in the zipper
            if held:
                hold = self._reachable_hold(lane, s_c, float(st.v))
            if held and hold is None:
                hold = self._hold(lane, latest=True)
                self.accepted[vid] = (lane, None)
                go.append(vid)
                events.append((t, "merge_forced", vid, "", f"lane={lane} to={target} "
                               f"left={hold + END_MARGIN - s_c:.1f}m"))
                continue
            s_t = float(self.path(target).project(np.array([[st.x, st.y]]))[0][0])
            if at is None:
                at = (_by_lane(bg.lanes), _by_lane([lane for _, lane, _ in ctrl.values()]),
                      self._changing(ctrl, specs) if self.rule.stopping else {})
                rows = [(v, st, hl) for v, (st, _, hl) in ctrl.items()]
            others = [o for o in self._on(target, bg, rows, at, vid, decels)
                      if abs(o.s - s_t) < WINDOW]
            v_max = min(self.net.getLane(lane).getSpeed(), float(specs[vid].v_des))
            d = decide(s_t, float(st.v), hl, others, self.rule, hold - s_c, v_max,
                       *(decels(vid) if decels else (None, None)))
            if d.accept:
                self.accepted[vid] = (lane, None)
                go.append(vid)
                events.append((t, "merge_accepted", vid, d.leader, _gaps(d, target)))
                continue
            if not held:
                continue  # a dropping lane: no speed adjustment (it can still merge in the zipper)
            ahead = hold - s_c
            if d.v_target is not None:  # towards its target gap (on its own lane: no one ahead)
                if d.v_target < float(st.v):
                    ahead = min(ahead, self._slow_line(float(st.v), d.v_target))
            elif d.follow is not None:  # no gap in reach: behind the new leader, as in a queue
                ahead = min(ahead, follow_distance(d.gap_leader, float(st.v), d.follow.v,
                                                   self.rule, A_BRAKE))
            point, tangent = own.at(np.array([s_c + ahead + STOP_MARGIN]))
            lines[vid] = StopLine(point[0], tangent[0])
        return lines, go, events

    def cut_ins(self, t: float, ctrl: dict[str, tuple[Any, str, float]],
                bg: Traffic) -> list[Obstacle]:
        """SUMO's vehicles about to change in front of a controlled vehicle (module doc), as
        obstacles on the target lane."""
        out: list[Obstacle] = []
        tau = self.T_s * np.arange(self.H)
        for k, lane in enumerate(bg.lanes):
            target = self.into.get(lane)
            if target is None:
                continue
            feeds = self._feeding(target)
            egos = [(st, hl) for st, ln, hl in ctrl.values() if ln in feeds and ln != lane]
            if not egos:
                continue
            path = self.path(target)
            v, hl_o = float(bg.speed[k]), float(bg.length[k]) / 2
            s_o = float(path.project(np.array([[bg.x[k], bg.y[k]]]))[0][0])
            s_e = path.project(np.array([[st.x, st.y] for st, _ in egos], dtype=float))[0]
            if not any(0.0 < s_o - hl_o - (s + hl) < CUT_IN_FACTOR * required_gap(
                    float(st.v), v, self.rule) for (st, hl), s in zip(egos, s_e, strict=True)):
                continue
            pts, tangent = path.at(s_o + v * tau)
            out.append(Obstacle(f"{bg.ids[k]}>{target}", Plan(pts, t, self.T_s), pts[0],
                                float(np.arctan2(tangent[0][1], tangent[0][0])), hl_o,
                                float(bg.width[k]) / 2))
        return out


def _by_lane(lanes: list[str]) -> dict[str, list[int]]:
    """The indices of ``lanes`` by lane, each list in order."""
    out: dict[str, list[int]] = {}
    for k, lane in enumerate(lanes):
        out.setdefault(lane, []).append(k)
    return out


def _gaps(d: Decision, target: str) -> str:
    return (f"to={target} leader={d.leader or '-'} gap={d.gap_leader:.1f}m "
            f"follower={d.follower or '-'} gap={d.gap_follower:.1f}m")


class Merging:
    """The loop's merge actions (a collaborator of the co-simulation loop, ``sim/loop.py``)."""

    def __init__(self, cfg: ScenarioConfig, net_file: Path, sumo: SumoSession, fleet: Fleet,
                 coord: RoundPlanner, merges: MergeReader, junctions: JunctionReader | None,
                 bounds: ExecutedBounds | None, selector: ControlSelector | None) -> None:
        self.cfg, self.net_file, self.sumo, self.fleet, self.coord = cfg, net_file, sumo, fleet, coord
        self.merges, self.junctions, self.bounds, self.selector = merges, junctions, bounds, selector

    def lines(self, t: float, obstacles: list[Obstacle],
              background: Traffic) -> tuple[dict, list[tuple]]:
        """The merge's stop lines and events (``sim/merge_reader.py``); appends the anticipated
        cut-ins to ``obstacles`` and rebuilds the reference of each vehicle that changes now,
        from where it is (keeping its planner, plan and desired speed)."""
        ids = list(self.fleet.states)
        ctrl = {v: (self.fleet.states[v], lane, self.fleet.size[v][0])
                for v, lane in zip(ids, self.sumo.lane_ids(ids), strict=True)}
        obstacles += self.merges.cut_ins(t, ctrl, background)
        fleet = self.fleet
        lines, go, events = self.merges.read(t, ctrl, {v: fleet.spec[v] for v in fleet.taken_over},
                                             background, self.bounds.decels if self.bounds else None)
        for vid in go:
            spec, st, lane = self.fleet.spec[vid], self.fleet.states[vid], ctrl[vid][1]
            try:
                new = take_over_spec(vid, st, list(spec.edges), int(lane.rsplit("_", 1)[1]),
                                     spec.v_des, self.cfg, self.net_file, self.selector,
                                     merge_now=True, vclass=spec.vclass)
            except ScenarioError as exc:
                events.append((t, "merge_failed", vid, "", str(exc)))
                continue
            self.fleet.spec[vid] = new
            self.coord.planners[vid].route = new.route
            self.merges.accept(vid, new.route)
            if self.junctions:
                self.junctions.add(vid, list(new.edges), new.route.path)
        return lines, events
