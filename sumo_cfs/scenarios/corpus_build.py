"""Rebuild the shipped corpus folders ``networks/corpus/<name>/`` from their sources.

``python -m sumo_cfs.scenarios.corpus_build SRC OUT [NAME ...]`` regenerates the networks and
the demand with SUMO's own tools (netconvert, netgenerate, randomTrips.py, duarouter); ``SRC``
holds the upstream files (an OpenStreetMap extract per OSM network, the shared scenarios'
folders as their repositories lay them out), named per recipe in :data:`RECIPES`. The shipped
folders are its output; each one's ``scenario.yaml`` and ``ATTRIBUTION.md`` say which source
and how it was cut. Kept in the package so that the recipe stays with the loader that reads it.
"""

from __future__ import annotations

import gzip
import shutil
import sys
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

from .foreign import netconvert
from .networks import sumo_binary
from .plain_net import PlainNet
from .tools import call, sumo_home

# osmWebWizard.py's netconvert options (osmBuild.DEFAULT_NETCONVERT_OPTS plus the wizard's
# additions for pedestrians, bicycles and public transport), as SUMO 1.28 ships them
OSM_OPTIONS = ("--geometry.remove", "--ramps.guess", "--junctions.join", "--tls.guess-signals",
               "--tls.discard-simple", "--tls.join", "--output.original-names",
               "--output.street-names", "--tls.default-type", "actuated", "--crossings.guess",
               "--osm.sidewalks", "--osm.bike-access", "--ptline-clean-up",
               "--railway.topology.repair")
OSM_TYPEMAPS = ("osmNetconvert.typ.xml", "osmNetconvertUrbanDe.typ.xml",
                "osmNetconvertPedestrians.typ.xml", "osmNetconvertBicycle.typ.xml")
CAR, TRUCK, BUS, BIKE = "car", "truck", "bus", "bike"
VTYPES = (  # SUMO's defaults per vClass but the truck's length (12 m)
    {"id": CAR, "vClass": "passenger"},
    {"id": TRUCK, "vClass": "truck", "length": "12.0"},
    {"id": BUS, "vClass": "bus"},
    {"id": BIKE, "vClass": "bicycle"},
)
DEPART = 'departLane="best" departSpeed="max"'


def _open(path: Path):
    return gzip.open(path, "rb") if path.suffix == ".gz" else open(path, "rb")


def write_xml(root: ET.Element, path: Path) -> Path:
    """``root`` into ``path``, gzipped when the name ends in ``.gz``."""
    ET.indent(root)
    with (gzip.GzipFile(path, "wb", mtime=0) if path.suffix == ".gz" else open(path, "wb")) as f:
        ET.ElementTree(root).write(f, encoding="UTF-8", xml_declaration=True)
    return path


def cut_osm(src: Path, out: Path, south: float, west: float, north: float, east: float) -> Path:
    """The roads and railways of ``src`` with a node inside the box (all their nodes kept, so no
    way is cut short) and the turn restrictions and routes among them, as an OSM file ``out``."""
    root = ET.parse(_open(src)).getroot()
    inside = {n.get("id") for n in root.iter("node")
              if south <= float(n.get("lat")) <= north and west <= float(n.get("lon")) <= east}
    ways = [w for w in root.iter("way") if any(t.get("k") in ("highway", "railway")
                                                for t in w.iter("tag"))
            and any(nd.get("ref") in inside for nd in w.iter("nd"))]
    keep = {nd.get("ref") for w in ways for nd in w.iter("nd")}
    way_ids = {w.get("id") for w in ways}
    rels = [r for r in root.iter("relation")
            if any(t.get("k") == "type" and t.get("v") in ("restriction", "route")
                   for t in r.iter("tag"))
            and any((m.get("type") == "way" and m.get("ref") in way_ids)
                   or (m.get("type") == "node" and m.get("ref") in keep) for m in r.iter("member"))]
    osm = ET.Element("osm", version="0.6", generator="sumo_cfs corpus_build cut_osm")
    ET.SubElement(osm, "note").text = ("The data included in this document is from "
                                       "www.openstreetmap.org. It is made available under ODbL.")
    ET.SubElement(osm, "bounds", minlat=repr(south), minlon=repr(west), maxlat=repr(north),
                  maxlon=repr(east))
    osm.extend(n for n in root.iter("node") if n.get("id") in keep)
    osm.extend(ways)
    osm.extend(rels)
    return write_xml(osm, out)


def osm_net(osm: Path, out: Path, box: tuple[float, float, float, float]) -> Path:
    """netconvert of an OSM extract with the OSM web wizard's options and typemaps, the edges
    kept that lie in the (south, west, north, east) box. The public transport stops are rewritten
    without netconvert's header comment, which names this machine's paths."""
    typemaps = ",".join(str(sumo_home() / "data" / "typemap" / t) for t in OSM_TYPEMAPS)
    south, west, north, east = box
    stops = out.parent / "stops.add.xml"
    call([sumo_binary("netconvert"), "--type-files", typemaps, *OSM_OPTIONS,
           "--keep-edges.in-geo-boundary", f"{west},{south},{east},{north}",
           "--ptstop-output", str(stops), "--osm-files", str(osm), "--output-file", str(out)])
    write_xml(ET.parse(stops).getroot(), stops)
    return out


def random_trips(net: Path, work: Path, prefix: str, vtype: str, period: float, end: float,
                 seed: int, extra: tuple[str, ...] = ()) -> list[ET.Element]:
    """randomTrips.py routed by duarouter (persons: SUMO routes their walks): its vehicles or
    persons, of vType ``vtype`` (``""`` for persons)."""
    vtypes = work / "vtypes.add.xml"
    add = ET.Element("additional")
    for attrs in VTYPES:
        ET.SubElement(add, "vType", attrs)
    write_xml(add, vtypes)
    trips, routes = work / f"{prefix}.trips.xml", work / f"{prefix}.rou.xml"
    argv = [sys.executable, str(sumo_home() / "tools" / "randomTrips.py"), "-n", str(net),
            "-o", str(trips), "--seed", str(seed), "-b", "0", "-e", repr(float(end)),
            "-p", repr(period), "--prefix", prefix, "--validate", *extra]
    if vtype:
        argv += ["-r", str(routes), "--trip-attributes", f'type="{vtype}" {DEPART}',
                 "--additional-files", str(vtypes)]
    call(argv, "randomTrips.py")
    root = ET.parse(routes if vtype else trips).getroot()
    return [e for e in root if e.tag in ("vehicle", "person", "trip")]


def write_demand(path: Path, elements: list[ET.Element], vtypes=VTYPES) -> Path:
    """One route file: the vTypes, then every vehicle and person sorted by departure."""
    root = ET.Element("routes")
    for attrs in vtypes:
        ET.SubElement(root, "vType", attrs)
    elements = sorted(elements, key=lambda e: (float(e.get("depart")), e.get("id")))
    root.extend(elements)
    return write_xml(root, path)


def mixed_demand(net: Path, work: Path, end: float, car_period: float, seed: int,
                 truck_share: float = 0.15, buses: float = 0.0, bikes: float = 0.0,
                 pedestrians: float = 0.0, extra: tuple[str, ...] = ()) -> list[ET.Element]:
    """Cars every ``car_period`` s, a ``truck_share`` of 12 m trucks, and buses, bicycles and
    pedestrians per hour (0: none), each class one seeded randomTrips call."""
    out = random_trips(net, work, "car", CAR, car_period, end, seed,
                       ("--vclass", "passenger", "--fringe-factor", "10", *extra))
    if truck_share:
        out += random_trips(net, work, "truck", TRUCK, car_period / truck_share, end, seed + 1,
                            ("--vclass", "truck", "--fringe-factor", "10",
                             "--min-distance", "200", *extra))
    for prefix, vtype, per_hour, opts, s in (
            ("bus", BUS, buses, ("--vclass", "bus", "--min-distance", "300"), 2),
            ("bike", BIKE, bikes, ("--vclass", "bicycle",), 3),
            ("ped", "", pedestrians, ("--pedestrians", "--max-distance", "800"), 4)):
        if per_hour:
            out += random_trips(net, work, prefix, vtype, 3600.0 / per_hour, end, seed + s, opts)
    return out


FLOW_ONLY = ("begin", "end", "number", "period", "vehsPerHour")


def expand_flow(flow: ET.Element) -> list[ET.Element]:
    """A ``<flow>`` with ``number``, ``period`` or ``vehsPerHour`` as the vehicles (``<trip>``
    for from/to) SUMO departs from it: ids ``<flow id>.<k>``, equally spaced from ``begin``."""
    begin, end = float(flow.get("begin", 0)), float(flow.get("end", 3600))
    if flow.get("number"):
        n = int(flow.get("number"))
        period = (end - begin) / max(n, 1)
    else:
        period = float(flow.get("period") or 3600.0 / float(flow.get("vehsPerHour")))
        n = int((end - begin) / period + 1e-9)
    tag = "trip" if flow.get("from") and not flow.get("route") and flow.find("route") is None \
        else "vehicle"
    out = []
    for k in range(n):
        e = ET.Element(tag, {a: v for a, v in flow.attrib.items() if a not in FLOW_ONLY})
        e.set("id", f"{flow.get('id')}.{k}")
        e.set("depart", repr(begin + k * period))
        e.extend(flow)
        out.append(e)
    return out


def cut_demand(src: Path, out: Path, begin: float, end: float) -> Path:
    """The vehicles (and their vTypes) of ``src`` departing in [begin, end), departure times
    shifted by ``-begin`` (a run starts at 0); vehicles keep their order and attributes, flows
    are expanded (:func:`expand_flow`)."""
    root = ET.parse(_open(src)).getroot()
    new = ET.Element("routes")
    vehicles = []
    for e in root:
        if e.tag in ("vType", "vTypeDistribution", "route"):
            new.append(e)
        elif e.tag in ("vehicle", "trip", "person"):
            vehicles.append(e)
        elif e.tag == "flow":
            vehicles += expand_flow(e)
    for e in sorted(vehicles, key=lambda v: float(v.get("depart"))):
        if begin <= float(e.get("depart")) < end:
            e.set("depart", f"{float(e.get('depart')) - begin:.2f}")
            new.append(e)
    return write_xml(new, out)


def _rilsa(k: int) -> Callable[[Path, Path], None]:
    """SUMO's RiLSA example ``k`` (sumolib/scenario/scenarios/RealWorld in SUMO's tools): its
    net, signal program and vTypes, its makeRoutes.py flows expanded, the first 300 s."""
    def make(src: Path, out: Path) -> None:
        folder = sumo_home() / "tools" / "sumolib" / "scenario" / "scenarios" / "RealWorld" / \
            f"RiLSA_example{k}"
        _copy_gz(folder / f"rilsa{k}.net.xml", out / "net.net.xml.gz")
        for f in (f"rilsa{k}_tls.add.xml", "vtypes.add.xml"):
            shutil.copy(folder / f, out / f)
        work = out / "_work"
        work.mkdir(exist_ok=True)
        call([sys.executable, str(folder / "makeRoutes.py")], "makeRoutes.py", cwd=work)
        cut_demand(work / "flows.rou.xml", out / "demand.rou.xml.gz", 0.0, 300.0)
        shutil.rmtree(work)
    return make


def _copy_gz(src: Path, out: Path) -> Path:
    with _open(src) as f, gzip.GzipFile(out, "wb", mtime=0) as g:
        shutil.copyfileobj(f, g)
    return out


def _osm(name: str, box: tuple[float, float, float, float], car_period: float,
         multimodal: bool = True) -> Callable[[Path, Path], None]:
    def make(src: Path, out: Path) -> None:
        osm = cut_osm(src / f"{name}.osm.xml.gz", out / f"{name}.osm.xml.gz", *box)
        net = osm_net(osm, out / "net.net.xml.gz", box)
        work = out / "_work"
        work.mkdir(exist_ok=True)
        els = mixed_demand(net, work, 300.0, car_period, 0, buses=20 if multimodal else 0,
                           bikes=120 if multimodal else 0, pedestrians=300 if multimodal else 0)
        write_demand(out / "demand.rou.xml.gz", els)
        shutil.rmtree(work)
    return make


def _grid(tls: bool, car_period: float) -> Callable[[Path, Path], None]:
    def make(src: Path, out: Path) -> None:
        net = out / "net.net.xml.gz"
        opts = ["--grid", "--default-junction-type", "traffic_light"] if tls else ["--grid"]
        call([sumo_binary("netgenerate"), *opts, "--output-file", str(net)], "netgenerate")
        work = out / "_work"
        work.mkdir(exist_ok=True)
        els = mixed_demand(net, work, 300.0, car_period, 0, truck_share=0.2, pedestrians=0)
        write_demand(out / "demand.rou.xml.gz", els)
        shutil.rmtree(work)
    return make


def _shared(net: str, routes: list[tuple[str, float, float]],
            extra: tuple[str, ...] = ()) -> Callable[[Path, Path], None]:
    """A shared scenario: its net copied (gzipped), each route file cut to a window."""
    def make(src: Path, out: Path) -> None:
        _copy_gz(src / net, out / "net.net.xml.gz")
        for i, (f, begin, end) in enumerate(routes):
            cut_demand(src / f, out / f"demand{i}.rou.xml.gz", begin, end)
        for f in extra:
            shutil.copy(src / f, out / Path(f).name)
    return make


# the weaving section: the ramp's lane is the auxiliary lane 0 that ends at the exit, which
# lanes 0 and 1 lead to; main lanes 1-3 continue; the fork splits lane 1 both ways
INTERCHANGE = PlainNet(
    nodes={"in": (0, 0), "ramp_in": (200, -150), "weave_start": (700, 0), "weave_end": (1200, 0),
           "ramp_out": (1500, -150), "fork": (2000, 0), "east": (3000, 0), "b_in": (3300, -300),
           "b_merge": (2800, -800), "b_out": (2300, -1400)},
    edges={"main_in": ("in", "weave_start", 3, 33.33, 3),
           "ramp": ("ramp_in", "weave_start", 1, 22.22, 1),
           "weave": ("weave_start", "weave_end", 4, 33.33, 3),
           "exit": ("weave_end", "ramp_out", 1, 22.22, 1),
           "main_mid": ("weave_end", "fork", 3, 33.33, 3), "main_east": ("fork", "east", 2, 33.33, 3),
           "connector": ("fork", "b_merge", 2, 22.22, 2), "b_main": ("b_in", "b_merge", 2, 33.33, 3),
           "b_out": ("b_merge", "b_out", 3, 33.33, 3)},
    connections={("main_in", "weave"): {0: 1, 1: 2, 2: 3}, ("ramp", "weave"): {0: 0},
                 ("weave", "exit"): {0: 0, 1: 0}, ("weave", "main_mid"): {1: 0, 2: 1, 3: 2},
                 ("main_mid", "connector"): {0: 0, 1: 1}, ("main_mid", "main_east"): {1: 0, 2: 1}})


def _bologna(name: str) -> Callable[[Path, Path], None]:
    """A Bologna scenario of SUMO's shared scenarios: its bus-lane net, the first 300 s of its car
    and bus demand, and its vTypes, bus stops and signal programs."""
    f = f"bologna/{name}/{name}"
    return _shared(f"{f}_buslanes.net.xml", [(f"{f}.rou.xml", 0.0, 300.0),
                                             (f"{f}_busses.rou.xml", 0.0, 300.0)],
                   tuple(f"{f}_{extra}.add.xml" for extra in ("vtypes", "bus_stops", "tls")))


def _interchange(src: Path, out: Path) -> None:
    work = out / "_work"
    work.mkdir(exist_ok=True)
    net = netconvert(out / "net.net.xml.gz", *INTERCHANGE.texts(), stem=out / "interchange")
    els = mixed_demand(net, work, 300.0, 0.75, 0, truck_share=0.15,
                       extra=("--fringe-factor", "1000"))
    write_demand(out / "demand.rou.xml.gz", els)
    shutil.rmtree(work)


RECIPES: dict[str, Callable[[Path, Path], None]] = {
    **{f"bologna_{k}": _bologna(k) for k in ("acosta", "pasubio")},
    "wildau": _shared("Wildau/net.net.xml.gz",
                      [("Wildau/randomTrips/osm.passenger.rou.xml", 54000.0, 54300.0)]),
    "doerpfeldstr": _shared("Doerpfeldstr/net.net.xml.gz",
                            [("Doerpfeldstr/samplertrips.rou.xml", 50300.0, 50600.0),
                             ("Doerpfeldstr/samplertrips_bike.rou.xml", 50300.0, 50600.0)],
                            ("Doerpfeldstr/vtypes.add.xml",)),
    "grid_tls_trucks": _grid(True, 1.2),
    "grid_priority_trucks": _grid(False, 1.2),
    "interchange": _interchange,
    **{f"rilsa{k}": _rilsa(k) for k in (1, 2, 3, 4)},
    "monaco_osm": _osm("monaco", (43.7370, 7.4170, 43.7450, 7.4290), 1.0),
    "badhersfeld_osm": _osm("badhersfeld", (50.8640, 9.6980, 50.8740, 9.7220), 1.0),
    "nds_motorway_osm": _osm("nds_motorway", (52.3000, 10.4950, 52.3200, 10.5350), 0.6,
                             multimodal=False),
}


def main(argv: list[str]) -> None:
    src, out, *names = argv
    for name in names or RECIPES:
        folder = Path(out) / name
        folder.mkdir(parents=True, exist_ok=True)
        RECIPES[name](Path(src), folder)
        print(folder)


if __name__ == "__main__":
    main(sys.argv[1:])
