"""Background traffic for the bundled networks: a SUMO route file of flows from a ``traffic:`` config.

Highway: one flow per lane at ``demand`` veh/h, departing on that lane. Intersection: per approach
``demand`` veh/h split over its right / straight / left connections by ``turning``. Every flow
draws its vehicles from one vTypeDistribution: the controlled type :data:`CAV` with probability
``penetration`` (the paper's rectangle, ``2 l`` x ``2 w``, desired speed ``v_des``), the
background ``mix`` sharing the rest. The bridge takes over every ``cav`` on departure.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from ..config import ControlSelector, ScenarioConfig, TrafficConfig
from .routes import read_net

CAV = "cav"  # the vType of the vehicles the planners take over
DISTRIBUTION = "traffic_mix"
_DIRECTIONS = ("r", "s", "l")  # sumolib's connection directions, in the order of ``turning``


def selector(traffic: TrafficConfig) -> ControlSelector:
    """Which departures the bridge takes over: every ``cav``, at the traffic's desired speed."""
    return ControlSelector(vtypes=[CAV], v_des=traffic.v_des)


def _vtypes(root: ET.Element, cfg: ScenarioConfig) -> None:
    tr, pl = cfg.traffic, cfg.planner
    dist = ET.SubElement(root, "vTypeDistribution", id=DISTRIBUTION)
    total = sum(v.share for v in tr.mix)
    members = []
    if tr.penetration > 0:
        members.append(({"id": CAV, "vClass": "passenger", "length": 2 * pl.l, "width": 2 * pl.w,
                          "maxSpeed": tr.v_des, "speedDev": 0.0, "minGap": 2.5},
                         tr.penetration))
    if tr.penetration < 1:
        for v in tr.mix:
            members.append(({"id": v.id, "vClass": v.vClass, "length": v.length, "width": v.width,
                              "maxSpeed": v.max_speed, "accel": v.accel, "decel": v.decel,
                              "sigma": v.sigma, "speedDev": v.speed_dev},
                             (1 - tr.penetration) * v.share / total))
    for attrs, probability in members:
        vt = ET.SubElement(dist, "vType", {k: str(x) for k, x in attrs.items()},
                           probability=repr(probability))
        if tr.ssm:
            ET.SubElement(vt, "param", key="has.ssm.device", value="true")


def write_demand(cfg: ScenarioConfig, net_file: Path, out: Path, end: float) -> Path:
    """Write the flows of ``cfg.traffic`` on ``net_file`` (departures until ``end`` [s]) to ``out``."""
    tr = cfg.traffic
    net = read_net(net_file)
    root = ET.Element("routes")
    _vtypes(root, cfg)
    flows = []
    if cfg.network == "highway":
        edge = net.getEdge("highway")
        for k in range(edge.getLaneNumber()):
            flows.append((f"lane{k}", [edge.getID()], tr.demand, str(k)))
    else:
        for junction in net.getNodes():
            if junction.getType() == "dead_end":
                continue
            approaches = [e for e in junction.getIncoming() if e.getFunction() != "internal"]
            for inc in sorted(approaches, key=lambda e: e.getID()):
                targets = {}
                for conn in inc.getOutgoing().values():
                    for c in conn:
                        if c.getDirection() in _DIRECTIONS:
                            targets[c.getDirection()] = c.getTo().getID()
                shares = {d: s for d, s in zip(_DIRECTIONS, tr.turning, strict=True) if d in targets}
                norm = sum(shares.values())
                for d, share in shares.items():
                    if share > 0:
                        flows.append((f"{inc.getID()}_{d}", [inc.getID(), targets[d]],
                                      tr.demand * share / norm, "best"))
    for fid, edges, per_hour, lane in flows:
        flow = ET.SubElement(root, "flow", id=fid, type=DISTRIBUTION, begin="0",
                             end=repr(float(end)), vehsPerHour=repr(float(per_hour)),
                             departLane=lane, departSpeed="max", departPos="base")
        ET.SubElement(flow, "route", edges=" ".join(edges))
    ET.indent(root)
    ET.ElementTree(root).write(out, encoding="UTF-8", xml_declaration=True)
    return out
