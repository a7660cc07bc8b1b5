"""Five SUMO scenarios this project did not design, built with SUMO's own tools (a test bed).

Each :func:`build` writes ``<name>.net.xml``, ``<name>.rou.xml`` (the demand) and
``<name>.sumocfg`` into a folder. Networks keep SUMO's defaults (3.2 m lanes, netconvert's junction
geometry); only their layout is chosen here:

``grid``
    ``netgenerate --grid``: 3 x 3 junctions 150 m apart, 2 lanes per direction, 100 m fringe arms,
    traffic lights at every junction (``--tls.guess``).
``spider``
    ``netgenerate --spider``: 5 arms, 3 circles 80 m apart, no centre node, priority junctions.
``random``
    ``netgenerate --rand`` (seeded): 30 iterations, edges 100-200 m, random lane numbers 1-2.
``motorway``
    netconvert from plain XML: a 3-lane main line (33.33 m/s) joined by a 1-lane on-ramp
    (22.22 m/s) whose lane continues as a 250 m acceleration lane that ends (no onward
    connection: SUMO's drivers must change lanes off it); 300 m later a lane drop from 3 to 2
    lanes at a zipper node. Demand: 2000 veh/h on the main line, 400 veh/h from the ramp.
``roundabout``
    netconvert from plain XML: a one-lane ring of radius 25 m (a ``roundabout`` element, so the
    ring has right of way) with four two-way arms of 150 m.

Demand comes from SUMO's ``randomTrips.py`` (``$SUMO_HOME/tools/randomTrips.py``, routed by
duarouter): one call for cars and one for 12 m trucks (:data:`TRUCK_SHARE` of the vehicles), each
seeded, merged into one route file sorted by departure. The controlled vehicles are a seeded
choice of cars, ``round(penetration x all vehicles)`` of them, given the vType :data:`CAV`. Cars
and ``cav`` are both SUMO's default passenger car (5 x 1.8 m, no attribute but ``vClass``), so
under ``planner: sumo`` SUMO drives exactly the same departures with the same models, and
``controlled: {vtypes: [cav]}`` selects them. Same arguments, same files.
"""

from __future__ import annotations

import math
import random
import sys
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

from .networks import sumo_binary
from .plain_net import PlainNet
from .tools import call, sumo_home

__all__ = ["NAMES", "CAV", "SIZES", "build", "build_net", "netconvert", "netgenerate",
           "write_demand", "write_sumocfg"]

CAV = "cav"  # the vType of the vehicles to control
TRUCK_SHARE = 0.15  # of all departures
TRUCK_LENGTH = 12.0  # [m]
VTYPES = (  # SUMO's defaults but for vClass and the truck's length
    {"id": "car", "vClass": "passenger"},
    {"id": CAV, "vClass": "passenger"},
    {"id": "truck", "vClass": "truck", "length": repr(TRUCK_LENGTH)},
)
# length x width [m] of each vType: SUMO's defaults for the passenger and truck classes, and 12 m
SIZES = {"car": (5.0, 1.8), CAV: (5.0, 1.8), "truck": (TRUCK_LENGTH, 2.4)}
DEPART = 'departLane="best" departSpeed="max"'
NET_SEED = 7  # netgenerate --rand


def _netgenerate(options: list[str]) -> Callable[[Path], None]:
    def make(out: Path) -> None:
        call([sumo_binary("netgenerate"), *options, "--no-turnarounds", "true",
               "--output-file", str(out)], "netgenerate")
    return make


def _netconvert(nodes: str, edges: str, connections: str = "", extra: tuple[str, ...] = (),
                stem: Path | None = None) -> Callable[[Path], None]:
    def make(out: Path) -> None:
        base = stem or out.parent / out.name.removesuffix(".net.xml")
        argv = [sumo_binary("netconvert"), "--no-turnarounds", "true", *extra]
        for text, suffix, option in ((nodes, "nod", "--node-files"), (edges, "edg", "--edge-files"),
                                     (connections, "con", "--connection-files")):
            if text:
                f = Path(f"{base}.{suffix}.xml")
                f.write_text(text)
                argv += [option, str(f)]
        call([*argv, "--output-file", str(out)], "netconvert")
    return make


def netgenerate(out: Path, *options: str) -> Path:
    """``netgenerate OPTIONS`` (without turnarounds) into ``out``, a .net.xml; returns ``out``."""
    _netgenerate(list(options))(Path(out))
    return Path(out)


def netconvert(out: Path, nodes: str, edges: str, connections: str = "", *extra: str,
               stem: Path | None = None) -> Path:
    """netconvert from plain-XML texts into ``out``; returns ``out``. The texts are written as
    ``<stem>.nod.xml`` (``.edg``, ``.con``); ``stem`` defaults to ``out`` without ``.net.xml``."""
    _netconvert(nodes, edges, connections, extra, stem)(Path(out))
    return Path(out)


# lane 0 of "accel" is the ramp's lane; it has no onward connection (the acceleration lane ends);
# at the zipper node the rightmost lane merges into the next one (the lane drop)
MOTORWAY = PlainNet(
    nodes={"in": (0, 0), "ramp_in": (150, -60), "merge": (500, 0), "accel_end": (750, 0),
           "drop": (1050, 0, "zipper"), "out": (1350, 0)},
    edges={"main_in": ("in", "merge", 3, 33.33, 3), "ramp": ("ramp_in", "merge", 1, 22.22, 1),
           "accel": ("merge", "accel_end", 4, 33.33, 3),
           "main_mid": ("accel_end", "drop", 3, 33.33, 3), "main_out": ("drop", "out", 2, 33.33, 3)},
    connections={("main_in", "accel"): {0: 1, 1: 2, 2: 3}, ("ramp", "accel"): {0: 0},
                 ("accel", "main_mid"): {1: 0, 2: 1, 3: 2},
                 ("main_mid", "main_out"): {0: 0, 1: 0, 2: 1}})
# per hour; sources weighted for randomTrips (its --weights-prefix), all trips end at the exit
MOTORWAY_FLOWS = {"main_in": 2000.0, "ramp": 400.0}

RING_RADIUS, ARM_LENGTH = 25.0, 150.0
_COMPASS = {"E": 0.0, "N": 90.0, "W": 180.0, "S": 270.0}  # counter-clockwise ring order


def _roundabout_xml() -> tuple[str, str]:
    """Nodes and edges of the roundabout: the ring counter-clockwise (right-hand traffic)."""
    nodes, edges = ["<nodes>"], ["<edges>"]
    names = list(_COMPASS)
    for k, deg in _COMPASS.items():
        a = math.radians(deg)
        nodes.append(f'    <node id="r{k}" x="{RING_RADIUS * math.cos(a):.2f}" '
                     f'y="{RING_RADIUS * math.sin(a):.2f}" type="priority"/>')
        far = RING_RADIUS + ARM_LENGTH
        nodes.append(f'    <node id="o{k}" x="{far * math.cos(a):.2f}" y="{far * math.sin(a):.2f}"/>')
        edges.append(f'    <edge id="in{k}" from="o{k}" to="r{k}" numLanes="1" speed="13.89"/>')
        edges.append(f'    <edge id="out{k}" from="r{k}" to="o{k}" numLanes="1" speed="13.89"/>')
    ring = []
    for i, k in enumerate(names):
        nxt = names[(i + 1) % len(names)]
        a0 = math.radians(_COMPASS[k])
        arc = [a0 + math.radians(90.0) * j / 6 for j in range(1, 6)]
        shape = " ".join(f"{RING_RADIUS * math.cos(a):.2f},{RING_RADIUS * math.sin(a):.2f}"
                         for a in arc)
        edges.append(f'    <edge id="ring{k}{nxt}" from="r{k}" to="r{nxt}" numLanes="1" '
                     f'speed="8.33" priority="2" shape="{shape}"/>')
        ring.append(f"ring{k}{nxt}")
    edges.append(f'    <roundabout nodes="{" ".join("r" + k for k in names)}" edges="{" ".join(ring)}"/>')
    return "\n".join([*nodes, "</nodes>", ""]), "\n".join([*edges, "</edges>", ""])


_NETS: dict[str, Callable[[Path], None]] = {
    "grid": _netgenerate(["--grid", "--grid.number", "3", "--grid.length", "150",
                          "--grid.attach-length", "100", "--default.lanenumber", "2",
                          "--tls.guess", "true"]),
    "spider": _netgenerate(["--spider", "--spider.arm-number", "5", "--spider.circle-number", "3",
                            "--spider.space-radius", "80", "--spider.omit-center", "true"]),
    "random": _netgenerate(["--rand", "--seed", str(NET_SEED), "--rand.iterations", "30",
                            "--rand.min-distance", "100", "--rand.max-distance", "200",
                            "--rand.random-lanenumber", "true", "--default.lanenumber", "2"]),
    "motorway": _netconvert(*MOTORWAY.texts()),
    "roundabout": _netconvert(*_roundabout_xml()),
}
NAMES: tuple[str, ...] = tuple(_NETS)
# departures per hour of each network's demand (the motorway's is MOTORWAY_FLOWS)
DEMAND_VEH_H = {"grid": 900.0, "spider": 700.0, "random": 700.0, "roundabout": 800.0,
                "motorway": sum(MOTORWAY_FLOWS.values())}


def build_net(name: str, folder: Path) -> Path:
    """Build network ``name`` into ``folder/<name>.net.xml``."""
    if name not in _NETS:
        raise KeyError(f"unknown foreign network {name!r}; known: {', '.join(NAMES)}")
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / f"{name}.net.xml"
    _NETS[name](out)
    return out


def _random_trips(net: Path, out: Path, prefix: str, vtype: str, per_hour: float, end: float,
                  seed: int, vtypes: Path, weights: str | None) -> list[ET.Element]:
    """randomTrips.py with duarouter: the routed vehicles of one vType."""
    argv = [sys.executable, str(sumo_home() / "tools" / "randomTrips.py"), "-n", str(net),
            "-o", str(out.with_suffix(".trips.xml")), "-r", str(out), "--seed", str(seed),
            "-b", "0", "-e", repr(float(end)), "-p", repr(3600.0 / per_hour),
            "--prefix", prefix, "--trip-attributes", f'type="{vtype}" {DEPART}',
            "--additional-files", str(vtypes), "--min-distance", "100", "--validate"]
    argv += ["--weights-prefix", weights] if weights else ["--fringe-factor", "10"]
    call(argv, "randomTrips.py")
    return ET.parse(out).getroot().findall("vehicle")


def write_demand(name: str, net: Path, out: Path, penetration: float, end: float = 600.0,
                 seed: int = 0, scale: float = 1.0) -> tuple[Path, list[str]]:
    """The mixed demand of ``name`` on ``net`` into ``out`` (departures until ``end`` [s], ``scale``
    x :data:`DEMAND_VEH_H`); a seeded ``penetration`` share of all vehicles (cars only) gets the
    vType :data:`CAV`. Returns the file and the controlled vehicles' ids."""
    work = out.parent
    vtypes = work / "vtypes.add.xml"
    add = ET.Element("additional")
    root = ET.Element("routes")
    for attrs in VTYPES:
        ET.SubElement(add, "vType", attrs)
        ET.SubElement(root, "vType", attrs)
    ET.indent(add)
    ET.ElementTree(add).write(vtypes, encoding="UTF-8", xml_declaration=True)
    weights = None
    if name == "motorway":
        weights = str(work / "motorway")
        # one element per line: randomTrips reads these files with sumolib's line-based parse_fast
        for suffix, values in ((".src.xml", MOTORWAY_FLOWS), (".dst.xml", {"main_out": 1.0})):
            rows = "".join(f'        <edge id="{e}" value="{v!r}"/>\n' for e, v in values.items())
            Path(weights + suffix).write_text(f'<edgedata>\n    <interval begin="0" end="{end!r}">\n'
                                              f"{rows}    </interval>\n</edgedata>\n")
    total = DEMAND_VEH_H[name] * scale
    vehicles = []
    for prefix, vtype, share, s in (("c", "car", 1 - TRUCK_SHARE, seed), ("t", "truck", TRUCK_SHARE,
                                                                           seed + 1)):
        vehicles += _random_trips(net, work / f"{name}.{vtype}.rou.xml", prefix, vtype,
                                  total * share, end, s, vtypes, weights)
    vehicles.sort(key=lambda v: (float(v.get("depart")), v.get("id")))
    cars = [v for v in vehicles if v.get("type") == "car"]
    n = min(len(cars), round(penetration * len(vehicles)))
    chosen = random.Random(seed).sample(cars, n)
    for v in chosen:
        v.set("type", CAV)
    for v in vehicles:
        root.append(v)
    ET.indent(root)
    ET.ElementTree(root).write(out, encoding="UTF-8", xml_declaration=True)
    return out, sorted(v.get("id") for v in chosen)


def write_sumocfg(path: Path, net: Path, routes: list[Path], step_length: float | None = None) -> Path:
    """A ``.sumocfg`` naming ``net`` and ``routes`` (relative to it), and a step length if given."""
    root = ET.Element("configuration")
    inp = ET.SubElement(root, "input")
    ET.SubElement(inp, "net-file", value=net.name)
    ET.SubElement(inp, "route-files", value=",".join(r.name for r in routes))
    if step_length is not None:
        ET.SubElement(ET.SubElement(root, "time"), "step-length", value=repr(step_length))
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="UTF-8", xml_declaration=True)
    return path


def build(name: str, folder: Path | str, penetration: float = 0.2, end: float = 600.0,
          seed: int = 0, net: Path | None = None) -> Path:
    """Scenario ``name`` into ``folder``: its network (or the given ``net``, copied by reference),
    the mixed demand with a ``penetration`` share of :data:`CAV` vehicles, and the ``.sumocfg``,
    whose path is returned."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if net is None:
        net = build_net(name, folder)
    elif net.parent.resolve() != folder.resolve():
        (folder / net.name).write_bytes(net.read_bytes())
        net = folder / net.name
    routes, _ = write_demand(name, net, folder / f"{name}.rou.xml", penetration, end, seed)
    return write_sumocfg(folder / f"{name}.sumocfg", net, [routes])
