"""Small netconvert roads driven through the co-simulation: the controlled cars tracked by the
vehicle controller inside real SUMO, as the take-over and following tests drive them."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

import sumo_cfs
from sumo_cfs.api import RunResult
from sumo_cfs.scenarios import foreign
from sumo_cfs.scenarios.files import load, resolve_files
from sumo_cfs.scenarios.plain_net import PlainNet, element, root, row
from sumo_cfs.sim.cosim import run

PLANNER = {"H": 20, "T_s": 0.1, "r": 2.5, "time_gap": 1.0, "ignore_behind": True,
           "sensing_radius": 60}
VEHICLE_FIELDS = ("type", "depart", "departLane", "departPos")


def route_file(vtypes: Mapping[str, Mapping[str, Any]], vehicles: Mapping[str, tuple[Any, ...]],
               persons: Mapping[str, tuple[float, float, str]] | None = None, **every: Any) -> str:
    """A route file's text: the ``vtypes`` (id -> attributes), then, in order of departure, the
    ``vehicles`` (id -> ``(edges, type, depart[, departLane[, departPos]][, attributes])``, each
    with ``every`` attribute and its route inside) and the walking ``persons`` (id -> ``(depart,
    departPos, edges)``)."""
    trips = [(float(v[2]), element("vehicle", {"id": k} | row(VEHICLE_FIELDS, v[1:]) | every,
                                   [element("route", {"edges": v[0]})]))
             for k, v in vehicles.items()]
    trips += [(float(t), element("person", {"id": k, "depart": t, "departPos": pos},
                                 [element("walk", {"edges": edges})]))
              for k, (t, pos, edges) in (persons or {}).items()]
    return root("routes", [element("vType", {"id": k} | dict(a)) for k, a in vtypes.items()]
                + [text for _, text in sorted(trips, key=lambda trip: trip[0])])


def write_sumocfg(folder: Path, name: str, net: Path | str, demand: str | None = None) -> Path:
    """``<name>.sumocfg`` in ``folder`` naming the net file ``net`` (as given: a name beside it or
    a path elsewhere) and ``demand.rou.xml``, written first from ``demand`` if given."""
    if demand is not None:
        (folder / "demand.rou.xml").write_text(demand)
    path = folder / f"{name}.sumocfg"
    path.write_text(f'<configuration><input><net-file value="{net}"/>'
                    '<route-files value="demand.rou.xml"/></input></configuration>')
    return path


def write_road(folder: Path, nodes: str, edges: str, connections: str, demand: str,
               name: str = "road") -> Path:
    """netconvert ``<name>.net.xml`` from plain XML, write ``demand.rou.xml`` and a
    ``<name>.sumocfg`` naming both; returns the net file."""
    net = foreign.netconvert(folder / f"{name}.net.xml", nodes, edges, connections)
    write_sumocfg(folder, name, net.name, demand)
    return net


def lane_end(length: float, onward: float, speed: float) -> PlainNet:
    """A two-lane road ``E1`` of ``length`` m whose left lane ends: only lane 0 continues, into the
    one-lane ``E2`` of ``onward`` m; both at ``speed`` [m/s]."""
    return PlainNet(nodes={"a": (0, 0), "b": (length, 0), "c": (length + onward, 0)},
                    edges={"E1": ("a", "b", 2, speed), "E2": ("b", "c", 1, speed)},
                    connections={("E1", "E2"): {0: 0}})


def drive(folder: Path, sumocfg: str, controlled: dict[str, list[str]], duration: float,
          trajectories: str = "all", planner: Mapping[str, Any] | None = None,
          **sim: Any) -> RunResult:
    """Run ``folder/sumocfg`` for ``duration`` s with ``controlled`` taken over (lane keeping, the
    controller tracking, no road bounds; ``planner`` and ``sim`` add keys) into ``folder/out``."""
    cfg = {"sumocfg": sumocfg, "controlled": controlled, "planner": {**PLANNER, **(planner or {})},
           "sim": {"T_r": 0.1, "tracking": "controller", "lane_keeping": True,
                   "road_bounds": False, "duration": duration, "seed": 0, **sim},
           "outputs": {"plans": False, "trajectories": trajectories}}
    path = folder / "run.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return sumo_cfs.run(path, out=folder / "out")


def run_yaml(path: Path, cfg: dict[str, Any], out: Path) -> dict[str, Any]:
    """Write ``cfg`` to the YAML file ``path`` and run it as the command line does (load it,
    resolve its files, run into ``out``); returns the summary."""
    path.write_text(yaml.safe_dump(cfg))
    scenario, net = load(path)
    sumocfg, routes = resolve_files(scenario, path)
    return run(scenario, net, out, sumocfg=sumocfg, route_files=routes).values
