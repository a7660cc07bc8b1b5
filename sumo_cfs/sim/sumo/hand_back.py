"""Handing a taken-over vehicle back to SUMO (:meth:`HandingBack.release`): onto a lane of its
route that continues it, its modes and vType limits restored, its route and speed set after the
step that placed it. A mixin of :class:`~sumo_cfs.sim.sumo.session.SumoSession`: the session holds
the state these methods share."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from sumo_cfs.sim.sumo.state import SessionState
from sumo_cfs.sim.sumo.sumo_api import SumoError, _Previous


class HandingBack(SessionState):
    """Hand-back methods of :class:`~sumo_cfs.sim.sumo.session.SumoSession`."""

    def release(self, vid: str, speed: float | None = None) -> str:
        """Give a vehicle taken over with :meth:`take_over` back to SUMO on a lane of its route,
        restoring its modes; returns that lane's id.

        A vehicle off the road, on an edge off its route or on a lane that does not continue its
        route (an acceleration lane's end) would vanish without a trip or stop there for good: it
        is first moved (``moveToXY`` during the next step) onto the nearest lane of its take-over
        route that continues it, front bumper on the lane's centreline, heading along the lane.
        After that step its route is restored if a ``keepRoute=2`` move replaced it, and a moved
        vehicle gets ``speed`` [m/s] (SUMO would take the jump's length per step as its speed).
        """
        self._check_open()
        if vid in self._added:
            raise ValueError(f"vehicle {vid!r} was inserted by add_controlled; remove() it instead")
        prev = self._taken_over.pop(vid, None)
        if prev is None:
            raise ValueError(f"vehicle {vid!r} was not taken over")
        v = self._vehicle
        try:
            lane = v.getLaneID(vid)
            route = prev.route or tuple(v.getRoute(vid))
            moved = not self._continues(lane, route)
            if moved:
                lane, xf, yf, angle = self._nearest_route_lane(vid, route)
                edge = self._api.lane.getEdgeID(lane)
                keep = 1 if edge in v.getRoute(vid) else 0  # 0: maps onto the edge, restored below
                self._moved = True
                v.moveToXY(vid, edge, int(lane.rsplit("_", 1)[1]), xf, yf, angle, keep)
            restore(v, vid, prev)
            if moved or tuple(v.getRoute(vid)) != route:
                self._handing_back[vid] = (route, speed if moved else None)
        except self._errors as exc:
            raise self._error("release failed", vid, exc) from exc
        return lane

    def _continues(self, lane: str, route: Sequence[str]) -> bool:
        """Whether SUMO can drive a vehicle on ``lane`` along ``route`` (internal lanes: yes)."""
        if not lane:
            return False
        if lane.startswith(":"):
            return True
        edge = self._api.lane.getEdgeID(lane)
        if edge not in route:
            return False
        k = list(route).index(edge)
        if k == len(route) - 1:
            return True
        nxt = route[k + 1]
        return any(self._api.lane.getEdgeID(link[0]) == nxt for link in self._api.lane.getLinks(lane))

    def _nearest_route_lane(self, vid: str, route: Sequence[str]) -> tuple[str, float, float, float]:
        """The lane of ``route`` nearest to the vehicle's front bumper that continues the route,
        with the front's projection on its centreline and the lane's SUMO angle there."""
        xf, yf = self._vehicle.getPosition(vid)
        best: tuple[float, str, float, float, float] | None = None
        for edge in dict.fromkeys(route):
            for k in range(self._api.edge.getLaneNumber(edge)):
                lane = f"{edge}_{k}"
                if not self._continues(lane, route):
                    continue
                d, px, py, angle = _project(self._api.lane.getShape(lane), xf, yf)
                if best is None or d < best[0]:
                    best = (d, lane, px, py, angle)
        if best is None:
            raise SumoError(f"no lane of its route {' '.join(route)} continues it", vid, self._time)
        return best[1:]

    def _finish_hand_backs(self) -> None:
        """After the step that placed them: restore replaced routes and set the speeds."""
        v = self._vehicle
        for vid, (route, speed) in self._handing_back.items():
            try:
                edge = v.getRoadID(vid)
                if edge in route and tuple(v.getRoute(vid)) != tuple(route):
                    v.setRoute(vid, list(route[list(route).index(edge):]))
                if speed is not None:
                    v.setPreviousSpeed(vid, float(speed))
            except self._errors as exc:
                raise self._error("handing back failed", vid, exc) from exc
        self._handing_back.clear()



def restore(v: Any, vid: str, prev: _Previous) -> None:
    """Give the vehicle back the modes and vType limits it had before the take-over (``v``: the
    API's vehicle domain)."""
    v.setSpeedMode(vid, prev.speed_mode)
    v.setLaneChangeMode(vid, prev.lane_change_mode)
    if prev.max_speed is not None:
        v.setMaxSpeed(vid, prev.max_speed)
    if prev.speed_factor is not None:
        v.setSpeedFactor(vid, prev.speed_factor)
    if prev.decel is not None:
        v.setDecel(vid, prev.decel)
        v.setEmergencyDecel(vid, prev.emergency_decel)


def _project(shape: Sequence[tuple[float, float]], x: float, y: float) -> tuple[float, float, float, float]:
    """Distance from (x, y) to the polyline ``shape``, the nearest point on it and the SUMO angle
    (degrees clockwise from north) of its segment there."""
    best = (math.inf, x, y, 0.0)
    for (x0, y0), (x1, y1) in zip(shape[:-1], shape[1:], strict=True):
        dx, dy = x1 - x0, y1 - y0
        seg2 = dx * dx + dy * dy
        if seg2 == 0.0:
            continue
        u = min(max(((x - x0) * dx + (y - y0) * dy) / seg2, 0.0), 1.0)
        px, py = x0 + u * dx, y0 + u * dy
        d = math.hypot(x - px, y - py)
        if d < best[0]:
            best = (d, px, py, (90.0 - math.degrees(math.atan2(dy, dx))) % 360.0)
    return best
