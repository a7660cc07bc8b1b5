"""The corpus of SUMO networks the bench judges the plug-in on (``docs/corpus.md``).

Two kinds of entries: the five networks :mod:`.foreign` generates (built on the fly, their
demand scaled by :data:`GENERATED_SCALE` to near capacity) and the folders under
``networks/corpus/<name>/``, each with a ``scenario.yaml`` naming its net, route and additional
files and ``cav_from``: the vType (or vTypeDistribution) of the passenger cars among which the
controlled ones are chosen. :func:`build` writes a scenario for one penetration: every route file
copied unzipped with a seeded share of those cars given the vType :data:`CAV` (a copy of
``cav_model``, so SUMO drives them as before under ``planner: sumo``), and a ``.sumocfg`` naming
the corpus net and additional files by absolute path. Nothing else in the demand changes.
"""

from __future__ import annotations

import gzip
import random
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from . import foreign

CORPUS = Path(__file__).resolve().parents[2] / "networks" / "corpus"
CAV = foreign.CAV
DEFAULT_VTYPE = "DEFAULT_VEHTYPE"  # SUMO's vType of a vehicle without a type attribute
GENERATED_SCALE = 2.5  # x foreign.DEMAND_VEH_H: the generated networks near capacity
VEHICLE_TAGS = ("vehicle", "trip")
LICENSE_FILES = ("LICENSE", "LICENSE.md", "ATTRIBUTION.md")
# SUMO's default length x width [m] per vClass (its vehicle type defaults)
CLASS_SIZES = {"passenger": (5.0, 1.8), "private": (5.0, 1.8), "taxi": (5.0, 1.8),
               "truck": (7.1, 2.4), "trailer": (16.5, 2.55), "bus": (12.0, 2.5),
               "coach": (14.0, 2.6), "delivery": (6.5, 2.16), "motorcycle": (2.2, 0.9),
               "moped": (2.1, 0.8), "bicycle": (1.6, 0.65), "emergency": (6.5, 2.16),
               "tram": (22.0, 2.4), "ignoring": (5.0, 1.8)}


@dataclass(frozen=True)
class Entry:
    """One corpus network: its files (absolute) or, for a generated one, ``generated=True``."""

    name: str
    folder: Path | None = None
    net: Path | None = None
    routes: tuple[Path, ...] = ()
    additional: tuple[Path, ...] = ()
    cav_from: str = "car"
    cav_model: str = "car"
    generated: bool = False
    meta: dict = field(default_factory=dict, compare=False)


@dataclass(frozen=True)
class Scenario:
    """A corpus network at one penetration: its sumocfg, the controlled vehicles' ids and every
    vehicle's (length, width) for the footprint distance."""

    sumocfg: Path
    controlled: tuple[str, ...]
    sizes: dict[str, tuple[float, float]]


def shipped(root: Path = CORPUS) -> tuple[str, ...]:
    """The folders under ``root`` with a ``scenario.yaml``, sorted."""
    return tuple(sorted(p.parent.name for p in root.glob("*/scenario.yaml")))


def names(root: Path = CORPUS) -> tuple[str, ...]:
    """Every corpus network: the generated five, then the shipped folders."""
    return (*foreign.NAMES, *shipped(root))


def load(name: str, root: Path = CORPUS) -> Entry:
    """The entry ``name``; a shipped one's scenario.yaml must name existing files."""
    if name in foreign.NAMES:
        return Entry(name=name, generated=True)
    folder = root / name
    path = folder / "scenario.yaml"
    if not path.is_file():
        raise KeyError(f"unknown corpus network {name!r}; known: {', '.join(names(root))}")
    meta = yaml.safe_load(path.read_text())

    def files(key: str) -> tuple[Path, ...]:
        out = []
        for f in meta.get(key) or []:
            p = folder / f
            if not p.is_file():
                raise FileNotFoundError(f"{path}: {key}: {f} does not exist")
            out.append(p)
        return tuple(out)

    net = files("net")
    if len(net) != 1:
        raise ValueError(f"{path}: net: name exactly one file")
    return Entry(name=name, folder=folder, net=net[0], routes=files("routes"),
                 additional=files("additional"), cav_from=meta.get("cav_from", DEFAULT_VTYPE),
                 cav_model=meta.get("cav_model", meta.get("cav_from", DEFAULT_VTYPE)), meta=meta)


def _parse(path: Path) -> ET.Element:
    if path.suffix == ".gz":
        with gzip.open(path, "rb") as f:
            return ET.parse(f).getroot()
    return ET.parse(path).getroot()


def _vtypes(roots: list[ET.Element]) -> dict[str, ET.Element]:
    """Every vType (also those inside a vTypeDistribution) by id."""
    return {t.get("id"): t for r in roots for t in r.iter("vType")}


def _size(vtype: ET.Element | None) -> tuple[float, float]:
    if vtype is None:
        return CLASS_SIZES["passenger"]
    length, width = CLASS_SIZES.get(vtype.get("vClass", "passenger"), CLASS_SIZES["passenger"])
    return float(vtype.get("length", length)), float(vtype.get("width", width))


def _distributions(roots: list[ET.Element]) -> dict[str, ET.Element]:
    return {d.get("id"): d for r in roots for d in r.iter("vTypeDistribution")}


def retype(roots: list[ET.Element], cav_from: str, penetration: float, seed: int) -> list[str]:
    """Give a seeded ``penetration`` share of the vehicles of vType ``cav_from`` (in all
    ``roots``, in file order) the vType :data:`CAV`, in place; returns their ids."""
    cars = [v for r in roots for v in r.iter() if v.tag in VEHICLE_TAGS
            and v.get("type", DEFAULT_VTYPE) == cav_from]
    chosen = random.Random(seed).sample(cars, round(penetration * len(cars)))
    for v in chosen:
        v.set("type", CAV)
    return sorted(v.get("id") for v in chosen)


def _write(root: ET.Element, path: Path) -> Path:
    ET.ElementTree(root).write(path, encoding="UTF-8", xml_declaration=True)
    return path


def _generated(name: str, folder: Path, duration: float, seed: int) -> Entry:
    """A foreign network with its demand (every vehicle a plain car or truck) as an entry."""
    net = foreign.build_net(name, folder)
    routes, _ = foreign.write_demand(name, net, folder / f"{name}.demand.rou.xml", 0.0,
                                     end=duration, seed=seed, scale=GENERATED_SCALE)
    return Entry(name=name, folder=folder, net=net, routes=(routes,), generated=True)


def build(name: str, folder: Path, penetration: float, seed: int = 0, duration: float = 300.0,
          root: Path = CORPUS) -> Scenario:
    """Scenario ``name`` at ``penetration`` into ``folder`` (see the module docstring)."""
    folder = Path(folder).resolve()
    folder.mkdir(parents=True, exist_ok=True)
    entry = load(name, root)
    if entry.generated:
        entry = _generated(name, folder, duration, seed)
    roots = [_parse(p) for p in entry.routes]
    extra = [_parse(p) for p in entry.additional]
    types = _vtypes(roots + extra)
    if entry.cav_model != DEFAULT_VTYPE and entry.cav_model not in types:
        raise ValueError(f"{entry.folder}/scenario.yaml: cav_model: no vType {entry.cav_model!r}")
    controlled = retype(roots, entry.cav_from, penetration, seed)
    if CAV not in types:  # (the generated demand defines it)
        cav = ET.Element("vType", dict(types[entry.cav_model].attrib)
                         if entry.cav_model != DEFAULT_VTYPE else {})
        cav.set("id", CAV)
        cav.attrib.pop("probability", None)
        cav.tail = "\n"
        roots[0].insert(0, cav)
    tag = f"p{round(penetration * 100):02d}"
    written = []
    for i, r in enumerate(roots):
        written.append(_write(r, folder / f"{name}_{tag}_{i}.rou.xml"))
    types = _vtypes(roots + extra)
    dists = _distributions(roots + extra)
    sizes = {}
    for r in roots:
        for v in r.iter():
            if v.tag not in (*VEHICLE_TAGS, "flow"):
                continue
            t = v.get("type", DEFAULT_VTYPE)
            if t in dists:  # a drawn member: its distribution's first vType's size
                t = next(iter(dists[t].iter("vType"))).get("id")
            sizes[v.get("id")] = _size(types.get(t))
    cfg = ET.Element("configuration")
    inp = ET.SubElement(cfg, "input")
    ET.SubElement(inp, "net-file", value=str(entry.net))
    ET.SubElement(inp, "route-files", value=",".join(str(p) for p in written))
    if entry.additional:
        ET.SubElement(inp, "additional-files", value=",".join(str(p) for p in entry.additional))
    ET.indent(cfg)
    sumocfg = _write(cfg, folder / f"{name}_{tag}.sumocfg")
    return Scenario(sumocfg=sumocfg, controlled=tuple(controlled), sizes=sizes)


def run_config(name: str, folder: Path, penetration: float, planner: str = "cfs-dmpc",
               seed: int = 0, duration: float = 300.0, base: dict | None = None) -> dict:
    """A ``sumo_cfs run`` config (as a dict) for network ``name`` at ``penetration`` under
    ``planner``: the scenario :func:`build` writes into ``folder``, its ``cav`` vehicles
    controlled, ``base``'s planner and sim keys (else the defaults)."""
    scenario = build(name, folder, penetration, seed, duration)
    cfg = dict(base or {})
    cfg["sumocfg"] = str(scenario.sumocfg)
    cfg["controlled"] = {"vtypes": [CAV]}
    cfg["planner"] = {**cfg.get("planner", {}), "kind": planner}
    cfg["sim"] = {**cfg.get("sim", {}), "duration": duration, "seed": seed}
    return cfg
