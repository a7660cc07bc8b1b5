"""What can be checked of a scenario before SUMO starts, for ``validate`` and ``run`` alike.

Beyond the config's own keys (:mod:`sumo_cfs.config`): the network must be readable (and what a
run reads of it, :func:`check_network`), the configured vehicles must be placeable and their
initial footprints apart, and a user scenario's demand files (the sumocfg's route and additional
files, ``route_files``) must be well-formed XML naming edges of the network and vTypes they define
(each once, as SUMO requires), with at least one vehicle that ``controlled`` selects, on an edge
that has its ``target_lane``. Each problem is a :class:`ScenarioError` whose message starts with
the config key it is about. Nothing here runs SUMO.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sumolib
from pydantic import ValidationError

from ..config import (
    ConfigError,
    ControlSelector,
    ScenarioConfig,
    apply_override,
    load,
    net_of_sumocfg,
    resolve_files,
    resolve_network,
    validation_line,
)
from ..planning.geometry import rectangles_overlap
from ..planning.reference import Path as RefPath
from .conflicts import movements
from .routes import ControlledSpec, ScenarioError, build_vehicles, read_net
from .shapes import lane_path
from .traffic import CAV, DISTRIBUTION

_DEFAULT_TYPE = "DEFAULT_VEHTYPE"  # SUMO's vType of a vehicle that names none
# the vTypes SUMO defines itself (a demand file may redefine each once)
_SUMO_TYPES = frozenset({_DEFAULT_TYPE, "DEFAULT_PEDTYPE", "DEFAULT_BIKETYPE", "DEFAULT_TAXITYPE",
                         "DEFAULT_RAILTYPE", "DEFAULT_CONTAINERTYPE"})


@dataclass(frozen=True)
class Departure:
    """A ``<vehicle>``, ``<trip>`` or ``<flow>`` of a demand file (a flow's vehicles are ``id.N``)."""

    id: str
    type: str
    start_edges: tuple[str, ...]  # the first edge of its route(s), where it departs
    flow: bool


@dataclass
class Demand:
    """The vehicles a scenario's demand files declare, and the vTypes its distributions draw."""

    departures: list[Departure] = field(default_factory=list)
    distributions: dict[str, tuple[str, ...]] = field(default_factory=dict)

    def selected(self, sel: ControlSelector) -> list[Departure]:
        """The departures ``sel`` takes over (by id, id prefix, or any vType they may draw)."""
        return [d for d in self.departures if _selects(sel, d, self.distributions.get(d.type, (d.type,)))]


def _selects(sel: ControlSelector, d: Departure, types: tuple[str, ...]) -> bool:
    if any(t in sel.vtypes for t in types):
        return True
    if not d.flow:
        return sel.matches(d.id, d.type)
    own = f"{d.id}."
    if any(i.startswith(own) and i[len(own):].isdigit() for i in sel.ids):
        return True
    p = sel.id_prefix
    return p is not None and (own.startswith(p) or (p.startswith(own) and p[len(own):].isdigit()))


def demand_files(cfg: ScenarioConfig, config_path: Path) -> list[tuple[str, Path]]:
    """(config key, absolute path) of every demand file: the sumocfg's route and additional files,
    then ``route_files``. The sumocfg itself is checked by :func:`sumo_cfs.config.load`."""
    out: list[tuple[str, Path]] = []
    if cfg.sumocfg:
        sumocfg = (config_path.parent / cfg.sumocfg).resolve()
        try:
            root = ET.parse(sumocfg).getroot()
        except (ET.ParseError, OSError) as exc:
            raise ScenarioError(f"sumocfg: {sumocfg} is not valid XML: {exc}") from None
        for option in ("route-files", "additional-files"):
            node = root.find(f"./input/{option}")
            for name in (node.get("value", "") if node is not None else "").split(","):
                if name.strip():
                    out.append((f"sumocfg ({option})", (sumocfg.parent / name.strip()).resolve()))
    out += [(f"route_files[{i}]", (config_path.parent / f).resolve())
            for i, f in enumerate(cfg.route_files)]
    return out


def read_demand(files: list[tuple[str, Path]], net: sumolib.net.Net, net_name: str,
                known_types: frozenset[str] = frozenset()) -> Demand:
    """Parse the demand ``files``; the first missing or malformed file, edge not in ``net``, or
    vType neither defined there nor in ``known_types`` raises :class:`ScenarioError` naming the key
    and the file."""
    demand = Demand()
    routes: dict[str, tuple[str, ...]] = {}  # route or routeDistribution id -> first edges
    pending: list[tuple[str, Path, ET.Element, str]] = []  # (key, file, element, tag)
    types: set[str] = set()  # vType and vTypeDistribution ids defined so far
    for key, path in files:
        if not path.is_file():
            raise ScenarioError(f"{key}: no such file {path}")
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as exc:
            raise ScenarioError(f"{key}: {path} is not valid XML: {exc}") from None
        for el in root.iter():
            where = f"{key}: {path.name}: <{el.tag} id={el.get('id', '?')!r}>"
            if el.tag == "route" and el.get("edges") is not None:
                edges = el.get("edges", "").split()
                _known(net, edges, where, net_name)
                if el.get("id") and edges:
                    routes[el.get("id", "")] = (edges[0],)
            elif el.tag in ("trip", "flow", "vehicle"):
                _known(net, [el.get(a, "") for a in ("from", "to") if el.get(a)]
                       + el.get("via", "").split(), where, net_name)
                pending.append((key, path, el, el.tag))
            if el.tag in ("vType", "vTypeDistribution") and el.get("id"):
                if el.get("id") in types:  # SUMO stops on a second definition
                    raise ScenarioError(f"{where}: vType {el.get('id')!r} is defined twice")
                types.add(el.get("id", ""))
            if el.tag == "vTypeDistribution":
                members = el.get("vTypes", "").split() + [t.get("id", "") for t in el.findall("vType")]
                demand.distributions[el.get("id", "")] = tuple(members)
            elif el.tag == "routeDistribution":
                routes[el.get("id", "")] = tuple(r.get("edges", "").split()[0] for r in el.findall("route")
                                                 if r.get("edges", "").split())
    for key, path, el, tag in pending:
        vtype = el.get("type", _DEFAULT_TYPE)
        if vtype not in types | _SUMO_TYPES | known_types:
            raise ScenarioError(f"{key}: {path.name}: <{tag} id={el.get('id', '?')!r}> names vType "
                                f"{vtype!r}, which no demand file defines")
        inline = el.find("route")
        ref = el.get("route")
        if ref is not None and ref not in routes:
            raise ScenarioError(f"{key}: {path.name}: <{tag} id={el.get('id', '?')!r}> names route "
                                f"{ref!r}, which no demand file defines")
        if inline is not None and inline.get("edges", "").split():
            start: tuple[str, ...] = (inline.get("edges", "").split()[0],)
        elif ref is not None:
            start = routes[ref]
        else:
            start = (el.get("from"),) if el.get("from") else ()
        demand.departures.append(Departure(el.get("id", ""), el.get("type", _DEFAULT_TYPE), start,
                                           tag == "flow"))
    return demand


def _known(net: sumolib.net.Net, edges: list[str], where: str, net_name: str) -> None:
    for e in edges:
        if not net.hasEdge(e):
            raise ScenarioError(f"{where} names edge {e!r}, which is not in {net_name}")


def check_selector(sel: ControlSelector, demand: Demand, net: sumolib.net.Net) -> None:
    """``controlled`` must select some departure, and its ``target_lane`` must exist on the start
    edge of at least one of them (on an edge with fewer lanes the take-over uses its outermost
    lane, as documented); without known start edges, on some edge of the network."""
    chosen = demand.selected(sel)
    if not chosen:
        hint = [t for t in sel.vtypes if t in demand.distributions]
        extra = (f" ({hint[0]} is a vTypeDistribution: name its member vTypes)" if hint else "")
        raise ScenarioError(f"controlled: selects none of the {len(demand.departures)} vehicles "
                            f"and flows of the demand files{extra}")
    if sel.target_lane is None:
        return
    starts = {e for d in chosen for e in d.start_edges if net.hasEdge(e)}
    edges = [net.getEdge(e) for e in sorted(starts)] or list(net.getEdges())
    most = max((e.getLaneNumber() for e in edges), default=0)
    if sel.target_lane >= most:
        on = "the selected vehicles' start edges" if starts else "the edges of the network"
        raise ScenarioError(f"controlled.target_lane: lane index {sel.target_lane} does not exist: "
                            f"{on} have at most {most} lane{'s' if most != 1 else ''}")


def check_overlaps(specs: list[ControlledSpec], l: float, w: float) -> None:
    """No two configured vehicles' initial footprints (2l x 2w at their start poses) may overlap."""
    for j in range(1, len(specs)):
        a, b = specs[:j], specs[j]
        c = np.array([[s.state.x, s.state.y] for s in a])
        th = np.array([s.state.theta for s in a])
        hit = rectangles_overlap(c, th, np.array([b.state.x, b.state.y]), np.array(b.state.theta),
                                 l, w, l, w)
        if hit.any():
            i = int(np.flatnonzero(hit)[0])
            raise ScenarioError(f"vehicles[{j}]: vehicle {b.id} overlaps vehicle {a[i].id} "
                                f"(vehicles[{i}]) at the start: their {2 * l:g} x {2 * w:g} m "
                                f"footprints at ({a[i].state.x:g}, {a[i].state.y:g}) and "
                                f"({b.state.x:g}, {b.state.y:g}) intersect")


def check_network(net: sumolib.net.Net, net_file: Path) -> None:
    """What a run reads of the network before its first step: every lane's centreline as a path
    (:func:`~sumo_cfs.scenarios.shapes.lane_path`) and the junctions' movements with their paths
    (:func:`~sumo_cfs.scenarios.conflicts.movements`)."""
    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            try:
                lane_path(lane)
            except ValueError as exc:
                raise ScenarioError(f"{net_file.name}: lane {lane.getID()}: {exc}") from None
    for key, m in movements(net_file).items():
        try:
            RefPath(m.path)
        except ValueError as exc:
            raise ScenarioError(f"{net_file.name}: junction {m.junction}: movement {key}: "
                                f"{exc}") from None


def check_scenario(cfg: ScenarioConfig, config_path: Path, net_file: Path) -> list[ControlledSpec]:
    """Every check of the module docstring; returns the configured vehicles' specs."""
    key = "sumocfg" if cfg.sumocfg else "network"
    try:
        net = read_net(net_file)
        check_network(net, net_file)
    except ScenarioError as exc:
        raise ScenarioError(f"{key}: {exc}") from None
    specs = build_vehicles(cfg, net_file)
    check_overlaps(specs, cfg.planner.l, cfg.planner.w)
    files = demand_files(cfg, Path(config_path))
    if files:
        tr = cfg.traffic  # its flows' vTypes come from the file it writes
        known = frozenset({CAV, DISTRIBUTION, *(v.id for v in tr.mix)} if tr else ())
        demand = read_demand(files, net, net_file.name, known)
        if cfg.controlled is not None:
            check_selector(cfg.controlled, demand, net)
    return specs


@dataclass(frozen=True)
class Scenario:
    """A config ready to run: validated and checked (:func:`prepare`)."""

    cfg: ScenarioConfig
    source: Path  # the config file (a ScenarioConfig: ``<name>`` in the current folder)
    net_file: Path
    specs: list[ControlledSpec]
    sumocfg: Path | None
    route_files: tuple[Path, ...]


def prepare(config: str | Path | ScenarioConfig, overrides: dict | None = None) -> Scenario:
    """A config file (with dotted ``overrides``, as ``--set`` applies them) or a
    :class:`ScenarioConfig` (its files relative to the current folder), with every check of
    ``sumo_cfs validate``; bad input raises ConfigError or ScenarioError, one line naming the
    file and the key."""
    if isinstance(config, ScenarioConfig):
        source = Path(f"<{config.name or 'config'}>")
        if overrides:
            raw = config.model_dump(mode="json")
            for key, value in overrides.items():
                try:
                    apply_override(raw, key, value)
                except ConfigError as exc:
                    raise ConfigError(f"{source}: {exc}") from None
            try:
                config = ScenarioConfig.model_validate(raw)
            except ValidationError as exc:
                raise ConfigError(validation_line(source, exc)) from None
        cfg = config
        sumocfg, _ = resolve_files(cfg, source)
        net = net_of_sumocfg(sumocfg, source) if sumocfg else resolve_network(cfg.network, source)
    else:
        source = Path(config)
        cfg, net = load(source, overrides)
    try:
        specs = check_scenario(cfg, source, net)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    sumocfg, route_files = resolve_files(cfg, source)
    return Scenario(cfg, source, net, specs, sumocfg, route_files)
