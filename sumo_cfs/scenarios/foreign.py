"""SUMO networks this project did not design, built with SUMO's own tools and default lane widths.

For tests and benchmarks on "a user's network": ``netgenerate`` grids and random networks, and a
motorway with an on-ramp (an acceleration lane that ends) and a lane drop, from plain XML through
``netconvert``. Each builder writes into a folder and returns the ``.net.xml`` path.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import sumolib


def _run(tool: str, *args: str) -> None:
    cmd = [sumolib.checkBinary(tool), *args]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode:
        raise RuntimeError(f"{tool} failed ({done.returncode}): {done.stderr.strip()}")


def grid(out: Path, number: int = 3, length: float = 100.0, lanes: int = 2,
         tls: bool = False) -> Path:
    """A ``number`` x ``number`` grid of ``length`` m edges with ``lanes`` lanes per direction
    (netgenerate's defaults otherwise: 3.2 m lanes, 13.89 m/s), with traffic lights if ``tls``."""
    net = Path(out) / f"grid{number}x{lanes}{'_tls' if tls else ''}.net.xml"
    _run("netgenerate", "--grid", "--grid.number", str(number), "--grid.length", str(length),
         "-L", str(lanes), "--tls.guess", str(tls).lower(), "--seed", "0", "-o", str(net))
    return net


def random_net(out: Path, seed: int = 1, iterations: int = 40, lanes: int = 2) -> Path:
    """netgenerate's random network (``--rand``) with ``lanes`` lanes per edge."""
    net = Path(out) / f"rand{seed}.net.xml"
    _run("netgenerate", "--rand", "--rand.iterations", str(iterations), "--seed", str(seed),
         "-L", str(lanes), "-o", str(net))
    return net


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
    out = Path(out)
    files = {"nod": MOTORWAY_NODES, "edg": MOTORWAY_EDGES, "con": MOTORWAY_CONNECTIONS}
    for ext, text in files.items():
        (out / f"motorway.{ext}.xml").write_text(text)
    net = out / "motorway.net.xml"
    _run("netconvert", "-n", str(out / "motorway.nod.xml"), "-e", str(out / "motorway.edg.xml"),
         "-x", str(out / "motorway.con.xml"), "--no-turnarounds", "true",
         "--offset.disable-normalization", "true", "-o", str(net))
    return net
