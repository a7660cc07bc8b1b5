"""Networks for the lane-sequence tests, built with SUMO's own tools and default lane widths
(through :mod:`sumo_cfs.scenarios.foreign`): netgenerate grids and a random network, and a small
motorway whose edges the tests name (an on-ramp whose acceleration lane ends, a lane drop)."""

from __future__ import annotations

from pathlib import Path

from sumo_cfs.scenarios import foreign
from sumo_cfs.scenarios.plain_net import PlainNet


def grid(out: Path, number: int = 3, length: float = 100.0, lanes: int = 2,
         tls: bool = False) -> Path:
    """A ``number`` x ``number`` grid of ``length`` m edges with ``lanes`` lanes per direction
    (netgenerate's defaults otherwise: 3.2 m lanes, 13.89 m/s), with traffic lights if ``tls``."""
    net = Path(out) / f"grid{number}x{lanes}{'_tls' if tls else ''}.net.xml"
    return foreign.netgenerate(net, "--grid", "--grid.number", str(number), "--grid.length",
                               str(length), "-L", str(lanes), "--tls.guess", str(tls).lower(),
                               "--seed", "0")


def random_net(out: Path, seed: int = 1, iterations: int = 40, lanes: int = 2) -> Path:
    """netgenerate's random network (``--rand``) with ``lanes`` lanes per edge."""
    return foreign.netgenerate(Path(out) / f"rand{seed}.net.xml", "--rand", "--rand.iterations",
                               str(iterations), "--seed", str(seed), "-L", str(lanes))


MOTORWAY = PlainNet(
    nodes={"A": (0, 0), "R": (250, -80), "B": (500, 0, "priority"), "C": (750, 0, "priority"),
           "D": (1250, 0, "priority"), "E": (1600, 0)},
    edges={"main1": ("A", "B", 2, 33.33, 3), "ramp": ("R", "B", 1, 22.22, 1),
           "main2": ("B", "C", 3, 33.33, 3), "main3": ("C", "D", 2, 33.33, 3),
           "main4": ("D", "E", 1, 27.78, 3)},
    connections={("main1", "main2"): {0: 1, 1: 2}, ("ramp", "main2"): {0: 0},
                 ("main2", "main3"): {1: 0, 2: 1}, ("main3", "main4"): {0: 0}})
KEEP_COORDINATES = ("--offset.disable-normalization", "true")


def motorway(out: Path) -> Path:
    """A motorway with an on-ramp: ``main1`` (2 lanes) and ``ramp`` (1 lane) join into ``main2``
    (3 lanes, 250 m; lane 0 is the acceleration lane, which ends: no connection onward), then
    ``main3`` (2 lanes, 500 m) and a lane drop into ``main4`` (1 lane: only lane 0 continues)."""
    return foreign.netconvert(Path(out) / "motorway.net.xml", *MOTORWAY.texts(), *KEEP_COORDINATES)


# lanes 0-2 of AB and BC: a sidewalk, a bike lane and a bus lane (as OSM imports make them)
SIDE_LANES = {0: {"allow": "pedestrian", "width": 2.0}, 1: {"allow": "bicycle", "width": 1.5},
              2: {"allow": "bus"}}
ARTEFACTS = PlainNet(
    nodes={"A": (0, 0), "B": (100, 0, "priority"), "C": (200, 0, "unregulated"), "D": (300, 0),
           "N": (200, 100), "S": (200, -100)},
    edges={"AB": ("A", "B", 5, 13.89), "BC": ("B", "C", 5, 13.89, {"length": 80}),
           "CD": ("C", "D", 2, 13.89), "NC": ("N", "C", 1, 13.89), "CS": ("C", "S", 1, 13.89)},
    lanes={"AB": SIDE_LANES, "BC": SIDE_LANES})


def artefacts(out: Path) -> Path:
    """A network with the artefacts of real-world imports: at the plain node ``B`` netconvert's
    0.1 m internal lanes whose shape is one point twice; ``C`` an ``unregulated`` junction (no
    ``<request>`` rows); ``BC`` with ``length="80"`` against a 95.3 m shape; on ``AB`` and
    ``BC`` a sidewalk, a bike lane and a bus lane (lanes 0-2) right of two car lanes (3, 4)."""
    return foreign.netconvert(Path(out) / "artefacts.net.xml", *ARTEFACTS.texts(), *KEEP_COORDINATES)


def crossing_net(kind: str) -> PlainNet:
    """The four-arm junction of :func:`crossing` as tables."""
    arm = {"allow": "rail"} if kind == "rail_crossing" else {}
    return PlainNet(
        nodes={"W": (-200, 0), "E": (200, 0), "N": (0, 200), "S": (0, -200), "C": (0, 0, kind)},
        edges={"WC": ("W", "C", 2, 13.89), "CW": ("C", "W", 2, 13.89), "EC": ("E", "C", 2, 13.89),
               "CE": ("C", "E", 2, 13.89), "NC": ("N", "C", 1, 13.89, arm),
               "CS": ("C", "S", 1, 13.89, arm)})


def crossing(out: Path, kind: str) -> Path:
    """A four-arm junction ``C`` of netconvert ``type=kind``: a two-way road W-E (2 lanes each
    way) crossed by a one-way N-S arm (a railway for ``rail_crossing``). Under ``priority`` the
    left turn from ``EC`` into ``CS`` waits at one of netconvert's ``internal`` junctions."""
    return foreign.netconvert(Path(out) / f"{kind}.net.xml", *crossing_net(kind).texts(),
                              *KEEP_COORDINATES)


PERMISSIONS = PlainNet(
    nodes={"A": (0, 0), "B": (200, 0, "priority"), "C": (400, 0, "priority"), "D": (600, 0),
           "E": (600, -150)},
    edges={"AB": ("A", "B", 6, 13.89), "BC": ("B", "C", 2, 13.89), "CD": ("C", "D", 1, 13.89),
           "CE": ("C", "E", 1, 13.89)},
    lanes={"AB": {**SIDE_LANES, 4: {"changeRight": "bus"}, 5: {"allow": "tram rail_urban"}},
           "BC": {0: {"changeLeft": "bus"}}},
    connections={("AB", "BC"): {1: 0, 2: 0, 3: 0, 4: 1}, ("BC", "CD"): {1: 0}, ("BC", "CE"): {0: 0}})


def permissions(out: Path) -> Path:
    """A road whose lanes are not all for cars, as city imports make them: ``AB`` (200 m) has a
    sidewalk, a bike lane, a bus lane, two car lanes (3, 4; no change right from 4) and a tram
    lane (0-5); ``BC`` two lanes with no change left from lane 0 for cars, and only its lane 1
    continues into ``CD`` (lane 0 into ``CE``): a car on ``AB_3`` bound for ``CD`` must change
    to ``AB_4`` before ``B``."""
    return foreign.netconvert(Path(out) / "permissions.net.xml", *PERMISSIONS.texts(),
                              *KEEP_COORDINATES)
