"""Roads that cross without a junction: bridges and tunnels (``sim.grade_separation``).

A network's shapes are flat (an OpenStreetMap import keeps no heights), so a motorway and the road
on the bridge over it overlap in x-y where no junction joins them. SUMO's vehicles there never
meet: SUMO only lets vehicles on the same lane or the same junction interact. A taken-over car
that sees the car on the bridge as a vehicle in its lane brakes for it, and the own footprint check
counts their overlap as a collision.

The rule, from the network's topology alone: two vehicles are on *different levels* when the
shortest way along the road network between their lanes is longer than ``2 d + slack`` (``d``
their distance in the plane). A lane's ends are its edge's two nodes (an internal lane's: its
junction); along the roads, two vehicles are at least as far apart as the nearest nodes of their
lanes are from each other. Vehicles on the same surface are about as far apart along the roads as in
the plane (the factor 2 allows for curves, ``slack`` for bodies reaching over a short edge); at a
bridge the way between the two roads leads round over ramps or further junctions, and is far longer
than the two cars' distance.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from ..scenarios.routes import read_net

SLACK = 20.0  # [m] room for a body (its back over a short edge behind its front's lane)
FACTOR = 2.0  # along the roads at most this times the distance in the plane, on one surface


class Levels:
    """Which pairs of vehicles, by their SUMO lanes and positions, are on different levels."""

    def __init__(self, net_file: Path, slack: float = SLACK, factor: float = FACTOR,
                 limit: float = 2000.0) -> None:
        net = read_net(net_file)
        nodes = [n.getID() for n in net.getNodes()]
        self._node = {n: k for k, n in enumerate(nodes)}
        short: dict[tuple[int, int], float] = {}  # parallel edges: the shortest
        for e in net.getEdges():
            a, b = self._node[e.getFromNode().getID()], self._node[e.getToNode().getID()]
            for key in ((a, b), (b, a)):
                short[key] = min(max(e.getLength(), 0.01), short.get(key, math.inf))  # 0: no edge
        keys = [k for k in short if k[0] != k[1]]
        self._graph = csr_matrix(([short[k] for k in keys], ([k[0] for k in keys], [k[1] for k in keys])),
                                 shape=(len(nodes), len(nodes)))
        self.slack, self.factor, self.limit = slack, factor, limit
        self._ends: dict[str, tuple[int, ...]] = {}
        self._dist: dict[tuple[tuple[int, ...], tuple[int, ...]], float] = {}
        self._net = net

    def _lane_ends(self, lane: str) -> tuple[int, ...]:
        """The nodes a lane joins: its edge's two, or an internal lane's junction (none: unknown)."""
        hit = self._ends.get(lane)
        if hit is None:
            hit = ()
            if lane.startswith(":"):
                junction = lane[1:].rsplit("_", 2)[0]
                if junction in self._node:
                    hit = (self._node[junction],)
            elif lane:
                edge = lane.rsplit("_", 1)[0]
                if self._net.hasEdge(edge):
                    e = self._net.getEdge(edge)
                    hit = (self._node[e.getFromNode().getID()], self._node[e.getToNode().getID()])
            self._ends[lane] = hit
        return hit

    def road_distance(self, lane_a: str, lane_b: str) -> float:
        """The shortest way along the roads between the two lanes' nodes (0: they share one, or
        either lane is unknown; inf: none within ``limit``). Cached per pair of node sets."""
        ea, eb = self._lane_ends(lane_a), self._lane_ends(lane_b)
        if not ea or not eb or set(ea) & set(eb):
            return 0.0
        key = (ea, eb) if ea <= eb else (eb, ea)
        d = self._dist.get(key)
        if d is None:
            near = dijkstra(self._graph, directed=False, indices=list(key[0]), limit=self.limit,
                            min_only=True)
            d = self._dist[key] = float(near[list(key[1])].min())
        return d

    def apart(self, lane_a: str, lane_b: str, distance: float) -> bool:
        """Whether two vehicles ``distance`` [m] apart in the plane, on these lanes, are on
        different levels (module docstring)."""
        if lane_a == lane_b:
            return False
        return self.road_distance(lane_a, lane_b) > self.factor * distance + self.slack

    def pair_test(self, ids: list[str], lanes: list[str], xy: np.ndarray) -> Callable[[str, str], bool]:
        """``apart(a, b)`` for two of ``ids`` (on ``lanes``, at the centres ``xy`` (N, 2)); ids
        not among them are never apart."""
        at = {vid: k for k, vid in enumerate(ids)}

        def apart(a: str, b: str) -> bool:
            i, j = at.get(a), at.get(b)
            if i is None or j is None:
                return False
            return self.apart(lanes[i], lanes[j], float(np.hypot(*(xy[i] - xy[j]))))
        return apart
