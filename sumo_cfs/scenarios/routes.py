"""From a network and a vehicle's config to the planner's reference route and SUMO's edge route.

Uses sumolib only (network geometry); nothing here runs SUMO. A vehicle's reference path is the
chain of lane centrelines along its SUMO route on the lanes that connect (:mod:`.lanes`: its target
lane where that connects, smooth lane changes where it must), through the junctions' internal
lanes; in free space it is the straight line to its goal.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import sumolib

from ..config import ControlSelector, ScenarioConfig, VehicleConfig
from ..planning.reference import Path as RefPath
from ..planning.reference import Route, speed_profile
from ..vehicle.model import VehicleState
from ..vehicle.tracking import TrackingLimits
from . import changes, lanes, turns
from .shapes import lane_path
from .xmlfiles import open_xml


class ScenarioError(Exception):
    """A scenario that cannot be set up on its network (no lane near a start point, a bad edge)."""


@dataclass(frozen=True)
class ControlledSpec:
    """Everything needed to insert and control one vehicle."""

    id: str
    state: VehicleState  # initial centre, heading, speed
    v_des: float
    route: Route  # the planner's reference
    edges: tuple[str, ...]  # SUMO route
    lane_index: int  # SUMO lane index to insert on
    target_lane: int
    vclass: str = "passenger"  # its vType's vClass: the lanes it may use


@lru_cache(maxsize=8)
def read_net(net_file: Path) -> sumolib.net.Net:
    """The network ``net_file`` (cached); one that sumolib cannot read raises :class:`ScenarioError`."""
    try:
        net = sumolib.net.readNet(str(net_file), withInternal=True)
        changes.attach(net, net_file)
        return net
    except Exception as exc:  # noqa: BLE001 - sumolib's SAX handler raises anything (KeyError, ...)
        reason = str(exc).removeprefix(f"{net_file}:") or type(exc).__name__
        raise ScenarioError(f"{net_file} is not a valid SUMO network: {type(exc).__name__}: "
                            f"{_short(reason)}") from None


def _short(text: str, limit: int = 80) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _nearest_lane(net: sumolib.net.Net, x: float, y: float, radius: float = 10.0,
                  vclass: str | None = None):
    """The nearest normal lane within ``radius`` (one ``vclass`` may use, if given), or None."""
    lanes = [(lane, d) for lane, d in net.getNeighboringLanes(x, y, radius, includeJunctions=False)
             if not lane.getEdge().isSpecial() and (vclass is None or lane.allows(vclass))]
    if not lanes:
        return None
    return min(lanes, key=lambda ld: (ld[1], ld[0].getID()))[0]


def _straight_on(edge) -> list:
    """The edges reached by going straight on from ``edge`` until the network ends."""
    out, seen = [edge], {edge.getID()}
    while True:
        nxt = [c for c in edge.getOutgoing().values() for c in c if c.getDirection() == "s"]
        nxt = [c.getTo() for c in nxt if c.getTo().getID() not in seen]
        if not nxt:
            return out
        edge = nxt[0]
        out.append(edge)
        seen.add(edge.getID())


@lru_cache(maxsize=16)
def turn_speed_limit(net_file: Path) -> float | None:
    """The lateral acceleration [m/s^2] a network's turn speeds were built with (the root's
    ``limitTurnSpeed``, netconvert's ``junctions.limit-turn-speed``), None if it records none."""
    with open_xml(net_file) as f:  # plain or gzipped, as SUMO reads it
        head = f.read(1 << 16).decode("utf-8", errors="replace")  # the root follows the header
    m = re.search(r'<net\b[^>]*\blimitTurnSpeed="([-0-9.eE+]+)"', head)
    return float(m.group(1)) if m else None


def lane_route(net: sumolib.net.Net, edges: list, start: int, preferred: int | None,
               cfg: ScenarioConfig, v_des: float, profile: bool, s_start: float = 0.0,
               avoid_drops: bool = False, turn_limit: float | None = None,
               defer: bool = False, defer_first: bool = True,
               drops_first_only: bool = False, zipper_change: bool = False,
               vclass: str = "passenger") -> Route:
    """The planner's reference along SUMO ``edges`` from lane index ``start``, on the lanes that
    connect (:mod:`.lanes`), with the corridor (the edges of the lanes it may use around the lane
    actually driven, or its centre with ``lane_keeping``), the junction-exit deadlock point and,
    with ``profile``,
    the speed profile (lane limits, curvature, braking ahead) capping ``v_des``; ``avoid_drops``:
    off lanes that end in a lane drop before it (:func:`.lanes.lane_sequence`); ``turn_limit``:
    the network's turn-speed bound, the profile's lateral one unless ``sim.a_lat_max`` is set;
    ``defer``: a change off a lane without onward connection at that lane's end
    (:func:`.lanes.build`), but not on the first edge if ``defer_first`` is false;
    ``drops_first_only``: ``avoid_drops`` on the first edge only; ``zipper_change``: a kept
    dropping lane ends with a change into the lane the zipper feeds (:func:`.lanes.build`);
    ``vclass``: only lanes it may use, and no change across one it may not."""
    sim, w = cfg.sim, cfg.planner.w

    def change_length(lane) -> float:
        v = min(v_des, lane.getSpeed()) if profile else v_des
        return max(sim.lane_change_min, v * sim.lane_change_time)

    try:
        plan = lanes.lane_sequence(edges, start, preferred, vclass, avoid_drops=avoid_drops,
                                   drops_first_only=drops_first_only)
    except lanes.NotConnectedError as exc:
        raise ScenarioError(str(exc)) from None
    geo = lanes.build(net, edges, plan, w, change_length, sim.lane_change_min, s_start, defer,
                      defer_first, zipper_change, vclass)
    path = RefPath(np.array(geo.points, dtype=float), extend=True)
    if len(path.points) != len(geo.points):  # the per-point data must match the path's vertices
        raise AssertionError("lane geometry and path vertices differ")
    path.limits = np.array(geo.speed[1:], dtype=float)
    if profile:
        path.profile = speed_profile(path, np.array(geo.speed[1:]), sim.lateral_accel(turn_limit),
                                     sim.decel_comfort)
    bounds, varying = None, None
    if sim.lane_keeping:
        bounds = (0.0, 0.0)
    elif sim.road_bounds:
        lo, hi = np.array(geo.lo), np.array(geo.hi)
        bounds = (geo.lo[0], geo.hi[0])
        if np.any(lo != lo[0]) or np.any(hi != hi[0]):
            varying = (np.array(geo.bound_s), lo, hi)
    point = tuple(geo.exits[0]) if sim.deadlock_at_junction_exit and geo.exits else None
    return Route(path, lateral_bounds=bounds, deadlock_point=point, bounds_profile=varying)


def take_over_spec(vid: str, state: VehicleState, edges: list[str], lane_index: int,
                   lane_speed: float, cfg: ScenarioConfig, net_file: Path,
                   sel: ControlSelector, defer: bool | None = None,
                   merge_now: bool = False, vclass: str = "passenger") -> ControlledSpec:
    """A SUMO vehicle taken over on departure: it follows its own SUMO route from its current edge
    and lane, on the lanes that connect, preferring ``sel.target_lane`` where that connects, at
    ``sel.v_des``. Default desired speed: with the speed profile (``sim.speed_profile``, on unless
    set false) the fastest lane limit on the route, which the profile caps lane by lane; without
    it, its departure lane's speed limit. ``defer`` (default: ``sim.merge_gaps``, on unless set
    false): a change off an acceleration lane waits at its end for the merge's gap acceptance,
    and a lane that ends in a zipper lane drop is kept (``sim.avoid_lane_drops``: left once a gap
    is accepted; with ``sim.zipper_change``, on unless set false, its change into the lane the
    zipper feeds is put at its end); ``merge_now``: except on the current edge, where the change
    starts from the vehicle's position (off a dropping lane too); ``vclass``: its vType's, the
    lanes it may use (a ``target_lane`` it may not use is ignored). Its route ends before a
    turnaround it cannot steer (:mod:`.turns`)."""
    net = read_net(net_file)
    chain = [net.getEdge(e) for e in edges]
    start = _nearest_lane(net, state.x, state.y, vclass=vclass)
    if start is not None and start.getEdge() in chain:
        chain = chain[chain.index(start.getEdge()):]
    chain = turns.steerable(chain, cfg.sim.wheelbase / math.tan(TrackingLimits().delta_max), net)
    sim = cfg.sim.for_vehicles(True)
    profile = sim.speed_profile
    index = min(max(lane_index, 0), chain[0].getLaneNumber() - 1)
    if sel.v_des:
        v_des = sel.v_des
    elif profile:
        v_des = max(e.getLane(i).getSpeed() for e in chain for i in lanes.usable(e, vclass))
    else:
        v_des = lane_speed
    lane = chain[0].getLane(index)
    s_start = float(lane_path(lane).project(np.array([[state.x, state.y]]))[0][0])
    if defer is None:
        defer = sim.merge_gaps
    avoid = sim.avoid_lane_drops and (merge_now or not defer)
    turn_limit = turn_speed_limit(net_file) if cfg.controlled is not None else None
    route = lane_route(net, chain, index, sel.target_lane, cfg, v_des, profile, s_start, avoid,
                       turn_limit, defer, not merge_now, defer and merge_now,
                       defer and sim.zipper_change, vclass)
    target = index if sel.target_lane is None else min(sel.target_lane,
                                                        chain[0].getLaneNumber() - 1)
    if target not in lanes.usable(chain[0], vclass):
        target = index
    return ControlledSpec(vid, state, v_des, route, tuple(e.getID() for e in chain), lane_index,
                          target, vclass)


def build_vehicle(v: VehicleConfig, cfg: ScenarioConfig, net_file: Path) -> ControlledSpec:
    """The controlled vehicle ``v`` of ``cfg`` on the network ``net_file``."""
    net = read_net(net_file)
    start = np.array([v.x, v.y], dtype=float)
    v_des = v.v_des or v.speed
    if v.goal is not None:
        path = RefPath(np.array([start, v.goal], dtype=float), extend=False)
        lane = _nearest_lane(net, v.x, v.y, radius=1000.0)
        if lane is None:
            raise ScenarioError(f"vehicle {v.id}: no road within 1 km of ({v.x}, {v.y})")
        route = Route(path)
        edges = [lane.getEdge()]
        index = target = lane.getIndex()
    else:
        lane = _nearest_lane(net, v.x, v.y)
        if lane is None:
            raise ScenarioError(f"vehicle {v.id}: no lane within 10 m of ({v.x}, {v.y})")
        if v.route:
            try:
                edges = [net.getEdge(e) for e in v.route]
            except KeyError as exc:
                raise ScenarioError(f"vehicle {v.id}: route: no edge {exc} in {net_file.name}") \
                    from None
            if edges[0] != lane.getEdge():
                raise ScenarioError(f"vehicle {v.id}: route starts on {edges[0].getID()} but "
                                    f"({v.x}, {v.y}) is on {lane.getEdge().getID()}")
        else:
            edges = _straight_on(lane.getEdge())
        index = lane.getIndex()
        target = index if v.target_lane is None else v.target_lane
        if target >= edges[0].getLaneNumber():
            raise ScenarioError(f"vehicle {v.id}: target_lane {target}: edge "
                                f"{edges[0].getID()} has {edges[0].getLaneNumber()} lanes")
        s_start = float(lane_path(edges[0].getLane(target)).project(start[None])[0][0])
        sim = cfg.sim.for_vehicles(False)
        route = lane_route(net, edges, target, target, cfg, v_des, sim.speed_profile, s_start,
                           sim.avoid_lane_drops)
    if v.heading_deg is not None:
        theta = math.radians(v.heading_deg)
    else:
        s, _ = route.path.project(start[None])
        tangent = route.path.at(s)[1][0]
        theta = math.atan2(tangent[1], tangent[0])
    return ControlledSpec(v.id, VehicleState(v.x, v.y, theta, v.speed), v_des, route,
                          tuple(e.getID() for e in edges), index, target)


def build_vehicles(cfg: ScenarioConfig, net_file: Path) -> list[ControlledSpec]:
    """Every controlled vehicle of ``cfg``; an error names the vehicle's index in the config."""
    specs = []
    for i, v in enumerate(cfg.vehicles):
        try:
            specs.append(build_vehicle(v, cfg, net_file))
        except ScenarioError as exc:
            raise ScenarioError(f"vehicles[{i}]: {exc}") from None
    return specs
