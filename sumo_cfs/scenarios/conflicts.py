"""The network's junction movements and their conflicts, read once with sumolib. For every connection
from a normal lane through a junction's internal lanes (the chain of ``via`` lanes, two where
netconvert built an internal junction for a left turn) a
:class:`~sumo_cfs.planning.junction.Movement`: the internal lanes' joined centreline, the entry
(the incoming lane's end) and the normal along the incoming lane's last segment. Which movements
conflict is SUMO's own right-of-way data, the junction's ``<request index=i foes=...>`` rows
(sumolib ``Node.areFoes``), and which must yield to which its ``response`` rows (``Node.forbids``).
A junction without such rows for its links (``unregulated`` ones, a network edited by hand) gets
conservative foes from geometry instead: movements from different lanes whose centrelines come
closer than half the sum of both lane widths (neighbouring lanes side by side are not) or that
merge into one lane, each yielding to the other (as at an all-way stop: the protocol's ticket order
decides). Geometry only places the conflict zone along each movement (the stretch of its centreline
within half the sum of both lane widths of the foe's centreline), and the movements from other
lanes that are not foes but come within ``NEAR_DISTANCE`` and are not side by side (``near``,
for the controlled vehicles only; ``planning/side_by_side.py``). Dead-end and internal junctions
have no movements of their own. A signalised junction's movements are marked ``signalised``:
the phases keep most of SUMO's foes there apart, so the protocol only makes a movement that
yields while its link is open (a permissive left turn on minor green ``g``) wait for its open
foes (``planning/junction.py``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import sumolib

from ..planning.junction import NEAR_DISTANCE, Movement, conflict_zone
from ..planning.side_by_side import side_by_side
from .routes import ScenarioError, read_net
from .shapes import lane_points

SIDE_BY_SIDE = 0.1  # neighbouring lanes' centrelines are half their widths' sum apart [m]


def _chain(net: sumolib.net.Net, conn) -> list[str]:
    """The internal lanes a connection drives through, in order."""
    lanes: list[str] = []
    via = conn.getViaLaneID()
    while via:
        lanes.append(via)
        nxt = [c for c in net.getLane(via).getOutgoing()
               if c.getToLane().getID() == conn.getToLane().getID()]
        via = nxt[0].getViaLaneID() if nxt else ""
    return lanes


def _movement(net: sumolib.net.Net, node, conn) -> Movement | None:
    lanes = _chain(net, conn)
    if not lanes:
        return None
    pts: list[tuple[float, float]] = []
    for lid in lanes:
        shape = [tuple(p) for p in lane_points(net.getLane(lid))]
        pts += shape if not pts else shape[1:] if np.allclose(pts[-1], shape[0]) else shape
    path = np.asarray(pts, dtype=float)
    inc = lane_points(conn.getFromLane())
    seg = inc[-1] - inc[-2]
    return Movement(lanes[0], node.getID(), conn.getFromLane().getID(), conn.getToLane().getID(),
                    tuple(lanes), path, seg / np.hypot(*seg), float(net.getLane(lanes[0]).getWidth()))


def _has_rows(node, indices: list[int]) -> bool:
    """Whether ``node`` has a ``<request>`` row, as long as its links, for each link index."""
    if not indices:
        return True
    rows = node._foes  # sumolib keeps them privately; no public accessor exists
    n = max(indices) + 1
    return all(i in rows and len(rows[i]) >= n and len(node._prohibits.get(i, "")) >= n
               for i in indices)


def _crossing(m: Movement, f: Movement) -> bool:
    """Foes by geometry, where SUMO's rows are missing: the paths merge into one lane or come
    closer than half the sum of both lane widths (less :data:`SIDE_BY_SIDE`) to each other."""
    if m.incoming == f.incoming:
        return False  # from one lane: one behind the other
    reach = 0.5 * (m.width + f.width) - SIDE_BY_SIDE
    return m.outgoing == f.outgoing or conflict_zone(m.path, f.path, reach) is not None


def movements(net_file: Path) -> dict[str, Movement]:
    """Every movement of the network ``net_file``, keyed by its first internal lane, with its
    foes, the foes it yields to and the conflict zone against each foe. A junction whose data
    cannot be read is a :class:`~sumo_cfs.scenarios.routes.ScenarioError` naming it."""
    net = read_net(net_file)
    out: dict[str, Movement] = {}
    for node in net.getNodes():
        if node.getType() in ("dead_end", "internal"):
            continue
        try:
            out.update(_node_movements(net, node))
        except (ValueError, KeyError, IndexError, ZeroDivisionError) as exc:
            raise ScenarioError(f"{net_file.name}: junction {node.getID()} (type "
                                f"{node.getType()}): {type(exc).__name__}: {exc}") from None
    return out


def _node_movements(net: sumolib.net.Net, node) -> dict[str, Movement]:
    """The movements of one junction (see :func:`movements`)."""
    out: dict[str, Movement] = {}
    signalised = node.getType().startswith("traffic_light")
    # sumolib finds a connection's link index by a pass over the node's lanes: once each
    index = {c: c.getJunctionIndex() for c in node.getConnections()
             if c.getFrom().getFunction() != "internal"}
    made = [(c, _movement(net, node, c)) for c, i in index.items() if i >= 0]
    made = [(c, m) for c, m in made if m is not None]
    rows = _has_rows(node, [index[c] for c, _ in made])
    for c, m in made:
        if rows:
            i = index[c]
            foes = [(d, f) for d, f in made if f is not m and node.areFoes(i, index[d])]
            m.foes = frozenset(f.key for _, f in foes)
            m.yields_to = frozenset(f.key for d, f in foes if node.forbids(d, c))
        else:
            foes = [(d, f) for d, f in made if f is not m and _crossing(m, f)]
            m.foes = m.yields_to = frozenset(f.key for _, f in foes)
        m.signalised = signalised
        m.zipper = node.getType() == "zipper"
        for _, f in foes:
            zone = conflict_zone(m.path, f.path, 0.5 * (m.width + f.width))
            # foes by SUMO's rows that never come that close (e.g. a wide junction) keep a
            # zone over the whole movement: SUMO's data decides, not our geometry
            m.zones[f.key] = zone if zone is not None else (0.0, m.length)
        near = []
        for d, f in made:
            if f is m or f.key in m.foes or d.getFromLane() is c.getFromLane():
                continue
            zone = conflict_zone(m.path, f.path, NEAR_DISTANCE)
            if zone is not None and not side_by_side(m.path, f.path):
                near.append(f.key)
                m.zones[f.key] = zone
        m.near = frozenset(near)
        out[m.key] = m
    return out


def lane_index(moves: dict[str, Movement]) -> dict[str, Movement]:
    """Each internal lane's movement."""
    return {lane: m for m in moves.values() for lane in m.lanes}
