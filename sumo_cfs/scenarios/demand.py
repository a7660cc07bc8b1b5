"""A user scenario's demand files read for the checks before SUMO starts, streamed (plain or
gzipped): memory grows with the distinct vTypes, routes and start edges, not with the vehicles.

A departure is a ``<vehicle>``, ``<trip>`` or ``<flow>``. Persons, containers and their flows
(``<person>``, ``<personFlow>``, ``<container>``, ``<containerFlow>``) are SUMO's background and
never a departure to take over. The planners drive road vehicles only (:data:`DRIVABLE`): a
selected vType of another class (a bicycle, a tram, a train, a ship, a pedestrian) is refused.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import sumolib

from ..config import ControlSelector
from .routes import ScenarioError
from .xmlfiles import file_problem, iter_xml

__all__ = ["DEFAULT_TYPE", "DRIVABLE", "Demand", "check_selector", "read_demand"]

DEFAULT_TYPE = "DEFAULT_VEHTYPE"  # SUMO's vType of a vehicle that names none
# the vTypes SUMO defines itself (a demand file may redefine each once)
SUMO_TYPES = frozenset({DEFAULT_TYPE, "DEFAULT_PEDTYPE", "DEFAULT_BIKETYPE", "DEFAULT_TAXITYPE",
                        "DEFAULT_RAILTYPE", "DEFAULT_CONTAINERTYPE"})
# vClasses a car planner can drive: SUMO's road motor vehicles (not bicycles, mopeds, rail, ships,
# pedestrians); a vType without vClass is a passenger car
DRIVABLE = frozenset({"passenger", "private", "taxi", "bus", "coach", "delivery", "truck",
                      "trailer", "emergency", "authority", "army", "vip", "evehicle", "hov",
                      "custom1", "custom2", "motorcycle"})
_DEPARTURES = ("vehicle", "trip", "flow")
_REF = "\0route:"  # a start key naming a route id, resolved once every file is read


@dataclass
class Demand:
    """What the checks need of the departures: their number, and per (vType, start) how many and
    how many of them the selector picks by id or id prefix."""

    count: int = 0
    groups: dict[tuple[str, str], list[int]] = field(default_factory=dict)  # -> [all, by id]
    distributions: dict[str, tuple[str, ...]] = field(default_factory=dict)
    vclasses: dict[str, str] = field(default_factory=dict)  # vType id -> vClass
    routes: dict[str, tuple[str, ...]] = field(default_factory=dict)  # route id -> first edges
    types: set[str] = field(default_factory=set)  # vType and vTypeDistribution ids defined

    def members(self, vtype: str) -> tuple[str, ...]:
        return self.distributions.get(vtype, (vtype,))

    def vclass(self, vtype: str) -> str:
        return self.vclasses.get(vtype, "bicycle" if vtype == "DEFAULT_BIKETYPE" else "passenger")

    def starts(self, start: str) -> tuple[str, ...]:
        if start.startswith(_REF):
            return self.routes.get(start[len(_REF):], ())
        return (start,) if start else ()


def _id_selects(sel: ControlSelector | None, vid: str, flow: bool) -> bool:
    """Whether ``sel`` picks this departure by id or id prefix (a flow's vehicles are ``id.N``)."""
    if sel is None:
        return False
    if not flow:
        return vid in sel.ids or (sel.id_prefix is not None and vid.startswith(sel.id_prefix))
    own = f"{vid}."
    if any(i.startswith(own) and i[len(own):].isdigit() for i in sel.ids):
        return True
    p = sel.id_prefix
    return p is not None and (own.startswith(p) or (p.startswith(own) and p[len(own):].isdigit()))


def _where(file: str, el: ET.Element) -> str:
    """``key: file: <tag id='...'>``: an element named in an error (built only when needed)."""
    return f"{file}: <{el.tag} id={el.get('id', '?')!r}>"


def _known(net: sumolib.net.Net, edges: list[str], file: str, el: ET.Element,
           net_name: str) -> None:
    for e in edges:
        if not net.hasEdge(e):
            raise ScenarioError(f"{_where(file, el)} names edge {e!r}, which is not in {net_name}")


def read_demand(files: list[tuple[str, Path]], net: sumolib.net.Net, net_name: str,
                sel: ControlSelector | None = None,
                known_types: frozenset[str] = frozenset()) -> Demand:
    """Stream the demand ``files``; the first missing, special or malformed file, edge not in
    ``net``, route no file defines, vType defined twice, or vType neither defined there nor in
    ``known_types`` raises :class:`ScenarioError` naming the key and the file."""
    demand = Demand()
    first_use: dict[str, str] = {}  # route id referenced -> where, for the error
    type_use: dict[str, str] = {}  # vType id named by a departure -> where, for the error
    for key, path in files:
        problem = file_problem(path)
        if problem:
            raise ScenarioError(f"{key}: {problem}")
        try:
            file = f"{key}: {path.name}"
            for event, el, depth in iter_xml(path):
                if event == "end" and depth == 1:
                    _element(demand, el, file, net, net_name, sel, first_use, type_use)
        except ET.ParseError as exc:
            raise ScenarioError(f"{key}: {path} is not valid XML: {exc}") from None
        except OSError as exc:
            raise ScenarioError(f"{key}: {path} cannot be read: {exc.strerror}") from None
    for ref, where in first_use.items():
        if ref not in demand.routes:
            raise ScenarioError(f"{where} names route {ref!r}, which no demand file defines")
    for vtype, where in type_use.items():
        if vtype not in demand.types | SUMO_TYPES | known_types:
            raise ScenarioError(f"{where} names vType {vtype!r}, which no demand file defines")
    return demand


def _element(demand: Demand, el: ET.Element, file: str, net: sumolib.net.Net, net_name: str,
             sel: ControlSelector | None, first_use: dict[str, str],
             type_use: dict[str, str]) -> None:
    """One top-level element of a demand file (``file``: ``key: name``), complete with its
    children."""
    tag = el.tag
    if tag in ("vType", "vTypeDistribution") and el.get("id"):
        if el.get("id") in demand.types:  # SUMO stops on a second definition
            raise ScenarioError(f"{_where(file, el)}: vType {el.get('id')!r} is defined twice")
        demand.types.add(el.get("id", ""))
    if tag == "route" and el.get("edges") is not None:
        edges = el.get("edges", "").split()
        _known(net, edges, file, el, net_name)
        if el.get("id") and edges:
            demand.routes[el.get("id", "")] = (edges[0],)
    elif tag == "routeDistribution":
        firsts = []
        for r in el.iter("route"):
            edges = r.get("edges", "").split()
            _known(net, edges, file, el, net_name)
            if edges:
                firsts.append(edges[0])
                if r.get("id"):
                    demand.routes[r.get("id", "")] = (edges[0],)
        demand.routes[el.get("id", "")] = tuple(firsts)
    elif tag == "vType":
        demand.vclasses[el.get("id", "")] = el.get("vClass", "passenger")
    elif tag == "vTypeDistribution":
        for t in el.findall("vType"):
            demand.vclasses[t.get("id", "")] = t.get("vClass", "passenger")
            if t.get("id"):
                demand.types.add(t.get("id", ""))
        members = el.get("vTypes", "").split() + [t.get("id", "") for t in el.findall("vType")]
        demand.distributions[el.get("id", "")] = tuple(members)
    elif tag in _DEPARTURES:
        _known(net, [el.get(a, "") for a in ("from", "to") if el.get(a)] + el.get("via", "").split(),
               file, el, net_name)
        inline = el.find("route")
        ref = el.get("route")
        if inline is not None and inline.get("edges", "").split():
            edges = inline.get("edges", "").split()
            _known(net, edges, file, el, net_name)
            start = edges[0]
        elif ref is not None:
            if ref not in first_use:
                first_use[ref] = _where(file, el)
            start = _REF + ref
        else:
            start = el.get("from", "")
        vtype = el.get("type", DEFAULT_TYPE)
        if vtype not in type_use:
            type_use[vtype] = _where(file, el)
        group = demand.groups.setdefault((vtype, start), [0, 0])
        group[0] += 1
        group[1] += _id_selects(sel, el.get("id", ""), tag == "flow")
        demand.count += 1


def check_selector(sel: ControlSelector, demand: Demand, net: sumolib.net.Net) -> None:
    """``controlled`` must select some departure of a vType the planners drive, and its
    ``target_lane`` must exist on the start edge of at least one of them (on an edge with fewer
    lanes the take-over uses its outermost lane, as documented); without known start edges, on
    some edge of the network."""
    chosen: list[tuple[str, str]] = []
    for (vtype, start), (_, by_id) in demand.groups.items():
        if by_id or any(t in sel.vtypes for t in demand.members(vtype)):
            chosen.append((vtype, start))
    if not chosen:
        hint = [t for t in sel.vtypes if t in demand.distributions]
        extra = (f" ({hint[0]} is a vTypeDistribution: name its member vTypes)" if hint else "")
        raise ScenarioError(f"controlled: selects none of the {demand.count} vehicles "
                            f"and flows of the demand files{extra}")
    drivable = [(v, s) for v, s in chosen
                if any(demand.vclass(t) in DRIVABLE for t in demand.members(v))]
    if not drivable:
        vtype = chosen[0][0]
        raise ScenarioError(f"controlled: selects only vehicles the planners do not drive (vType "
                            f"{vtype!r} has vClass {demand.vclass(demand.members(vtype)[0])}; "
                            "road motor vehicles only)")
    if sel.target_lane is None:
        return
    starts = {e for _, s in drivable for e in demand.starts(s) if net.hasEdge(e)}
    edges = [net.getEdge(e) for e in sorted(starts)] or list(net.getEdges())
    most = max((e.getLaneNumber() for e in edges), default=0)
    if sel.target_lane >= most:
        on = "the selected vehicles' start edges" if starts else "the edges of the network"
        raise ScenarioError(f"controlled.target_lane: lane index {sel.target_lane} does not exist: "
                            f"{on} have at most {most} lane{'s' if most != 1 else ''}")
