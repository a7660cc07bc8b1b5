"""Networks for the lane-sequence tests, built with SUMO's own tools and default lane widths
(through :mod:`sumo_cfs.scenarios.foreign`): netgenerate grids and a random network, and a small
motorway whose edges the tests name (an on-ramp whose acceleration lane ends, a lane drop)."""

from __future__ import annotations

from pathlib import Path

from sumo_cfs.scenarios import foreign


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


MOTORWAY_NODES = """<nodes>
  <node id="A" x="0" y="0"/>
  <node id="R" x="250" y="-80"/>
  <node id="B" x="500" y="0" type="priority"/>
  <node id="C" x="750" y="0" type="priority"/>
  <node id="D" x="1250" y="0" type="priority"/>
  <node id="E" x="1600" y="0"/>
</nodes>
"""

MOTORWAY_EDGES = """<edges>
  <edge id="main1" from="A" to="B" numLanes="2" speed="33.33" priority="3"/>
  <edge id="ramp" from="R" to="B" numLanes="1" speed="22.22" priority="1"/>
  <edge id="main2" from="B" to="C" numLanes="3" speed="33.33" priority="3"/>
  <edge id="main3" from="C" to="D" numLanes="2" speed="33.33" priority="3"/>
  <edge id="main4" from="D" to="E" numLanes="1" speed="27.78" priority="3"/>
</edges>
"""

MOTORWAY_CONNECTIONS = """<connections>
  <connection from="main1" to="main2" fromLane="0" toLane="1"/>
  <connection from="main1" to="main2" fromLane="1" toLane="2"/>
  <connection from="ramp" to="main2" fromLane="0" toLane="0"/>
  <connection from="main2" to="main3" fromLane="1" toLane="0"/>
  <connection from="main2" to="main3" fromLane="2" toLane="1"/>
  <connection from="main3" to="main4" fromLane="0" toLane="0"/>
</connections>
"""


def motorway(out: Path) -> Path:
    """A motorway with an on-ramp: ``main1`` (2 lanes) and ``ramp`` (1 lane) join into ``main2``
    (3 lanes, 250 m; lane 0 is the acceleration lane, which ends: no connection onward), then
    ``main3`` (2 lanes, 500 m) and a lane drop into ``main4`` (1 lane: only lane 0 continues)."""
    return foreign.netconvert(Path(out) / "motorway.net.xml", MOTORWAY_NODES, MOTORWAY_EDGES,
                              MOTORWAY_CONNECTIONS, "--offset.disable-normalization", "true")


ARTEFACT_NODES = """<nodes>
  <node id="A" x="0" y="0"/>
  <node id="B" x="100" y="0" type="priority"/>
  <node id="C" x="200" y="0" type="unregulated"/>
  <node id="D" x="300" y="0"/>
  <node id="N" x="200" y="100"/>
  <node id="S" x="200" y="-100"/>
</nodes>
"""

# lanes 0-2 of AB and BC: a sidewalk, a bike lane and a bus lane (as OSM imports make them)
_SIDE_LANES = """    <lane index="0" allow="pedestrian" width="2.0"/>
    <lane index="1" allow="bicycle" width="1.5"/>
    <lane index="2" allow="bus"/>
"""
ARTEFACT_EDGES = f"""<edges>
  <edge id="AB" from="A" to="B" numLanes="5" speed="13.89">
{_SIDE_LANES}  </edge>
  <edge id="BC" from="B" to="C" numLanes="5" speed="13.89" length="80">
{_SIDE_LANES}  </edge>
  <edge id="CD" from="C" to="D" numLanes="2" speed="13.89"/>
  <edge id="NC" from="N" to="C" numLanes="1" speed="13.89"/>
  <edge id="CS" from="C" to="S" numLanes="1" speed="13.89"/>
</edges>
"""


def artefacts(out: Path) -> Path:
    """A network with the artefacts of real-world imports: at the plain node ``B`` netconvert's
    0.1 m internal lanes whose shape is one point twice; ``C`` an ``unregulated`` junction (no
    ``<request>`` rows); ``BC`` with ``length="80"`` against a 95.3 m shape; on ``AB`` and
    ``BC`` a sidewalk, a bike lane and a bus lane (lanes 0-2) right of two car lanes (3, 4)."""
    return foreign.netconvert(Path(out) / "artefacts.net.xml", ARTEFACT_NODES, ARTEFACT_EDGES, "",
                              "--offset.disable-normalization", "true")


JUNCTION_EDGES = """<edges>
  <edge id="WC" from="W" to="C" numLanes="2" speed="13.89"/>
  <edge id="CW" from="C" to="W" numLanes="2" speed="13.89"/>
  <edge id="EC" from="E" to="C" numLanes="2" speed="13.89"/>
  <edge id="CE" from="C" to="E" numLanes="2" speed="13.89"/>
  <edge id="NC" from="N" to="C" numLanes="1" speed="13.89"{allow}/>
  <edge id="CS" from="C" to="S" numLanes="1" speed="13.89"{allow}/>
</edges>
"""


def crossing(out: Path, kind: str) -> Path:
    """A four-arm junction ``C`` of netconvert ``type=kind``: a two-way road W-E (2 lanes each
    way) crossed by a one-way N-S arm (a railway for ``rail_crossing``). Under ``priority`` the
    left turn from ``EC`` into ``CS`` waits at one of netconvert's ``internal`` junctions."""
    nodes = ('<nodes><node id="W" x="-200" y="0"/><node id="E" x="200" y="0"/>'
             '<node id="N" x="0" y="200"/><node id="S" x="0" y="-200"/>'
             f'<node id="C" x="0" y="0" type="{kind}"/></nodes>')
    rail = ' allow="rail"' if kind == "rail_crossing" else ""
    return foreign.netconvert(Path(out) / f"{kind}.net.xml", nodes,
                              JUNCTION_EDGES.format(allow=rail), "",
                              "--offset.disable-normalization", "true")


PERMISSION_NODES = """<nodes>
  <node id="A" x="0" y="0"/>
  <node id="B" x="200" y="0" type="priority"/>
  <node id="C" x="400" y="0" type="priority"/>
  <node id="D" x="600" y="0"/>
  <node id="E" x="600" y="-150"/>
</nodes>
"""

PERMISSION_EDGES = """<edges>
  <edge id="AB" from="A" to="B" numLanes="6" speed="13.89">
    <lane index="0" allow="pedestrian" width="2.0"/>
    <lane index="1" allow="bicycle" width="1.5"/>
    <lane index="2" allow="bus"/>
    <lane index="4" changeRight="bus"/>
    <lane index="5" allow="tram rail_urban"/>
  </edge>
  <edge id="BC" from="B" to="C" numLanes="2" speed="13.89">
    <lane index="0" changeLeft="bus"/>
  </edge>
  <edge id="CD" from="C" to="D" numLanes="1" speed="13.89"/>
  <edge id="CE" from="C" to="E" numLanes="1" speed="13.89"/>
</edges>
"""

PERMISSION_CONNECTIONS = """<connections>
  <connection from="AB" to="BC" fromLane="1" toLane="0"/>
  <connection from="AB" to="BC" fromLane="2" toLane="0"/>
  <connection from="AB" to="BC" fromLane="3" toLane="0"/>
  <connection from="AB" to="BC" fromLane="4" toLane="1"/>
  <connection from="BC" to="CD" fromLane="1" toLane="0"/>
  <connection from="BC" to="CE" fromLane="0" toLane="0"/>
</connections>
"""


def permissions(out: Path) -> Path:
    """A road whose lanes are not all for cars, as city imports make them: ``AB`` (200 m) has a
    sidewalk, a bike lane, a bus lane, two car lanes (3, 4; no change right from 4) and a tram
    lane (0-5); ``BC`` two lanes with no change left from lane 0 for cars, and only its lane 1
    continues into ``CD`` (lane 0 into ``CE``): a car on ``AB_3`` bound for ``CD`` must change
    to ``AB_4`` before ``B``."""
    return foreign.netconvert(Path(out) / "permissions.net.xml", PERMISSION_NODES,
                              PERMISSION_EDGES, PERMISSION_CONNECTIONS,
                              "--offset.disable-normalization", "true")
