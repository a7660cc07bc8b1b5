"""What can be checked of a scenario before SUMO starts, for ``validate`` and ``run`` alike.

Beyond the config's own keys (:mod:`sumo_cfs.config`): the network must be readable (and what a
run reads of it, :func:`check_network`), the configured vehicles must be placeable and their
initial footprints apart, and a user scenario's demand files (the sumocfg's route and additional
files, ``route_files``) must be well-formed XML naming edges of the network and vTypes they define
(each once, as SUMO requires), with at least one vehicle that ``controlled`` selects, on an edge
that has its ``target_lane``; and every file SUMO writes outside the run folder must be one it can
create. Each problem is a :class:`ScenarioError` whose message starts with the config key it is
about. Nothing here runs SUMO.
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sumolib
from pydantic import ValidationError

from ..config import (
    ConfigError,
    ScenarioConfig,
    apply_override,
    validation_line,
)
from ..planning.geometry import rectangles_overlap
from ..planning.reference import Path as RefPath
from .conflicts import movements
from .demand import check_selector, read_demand
from .files import load, net_of_sumocfg, resolve_files, resolve_network
from .outputs import check_outputs
from .routes import ControlledSpec, ScenarioError, build_vehicles, read_net
from .shapes import lane_path
from .sumocfg import read_sumocfg
from .traffic import CAV, DISTRIBUTION


def demand_files(cfg: ScenarioConfig, config_path: Path) -> list[tuple[str, Path]]:
    """(config key, absolute path) of every demand file: the sumocfg's additional and route files
    (SUMO loads the additional files first), then ``route_files``."""
    out: list[tuple[str, Path]] = []
    if cfg.sumocfg:
        sumocfg = read_sumocfg((config_path.parent / cfg.sumocfg).resolve())
        for option in ("additional-files", "route-files"):
            out += [(f"sumocfg ({option})", f) for f in sumocfg.files(option)]
    out += [(f"route_files[{i}]", (config_path.parent / f).resolve())
            for i, f in enumerate(cfg.route_files)]
    return out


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
    if cfg.sumocfg:
        check_outputs(read_sumocfg((Path(config_path).parent / cfg.sumocfg).resolve()))
    files = demand_files(cfg, Path(config_path))
    if files:
        tr = cfg.traffic  # its flows' vTypes come from the file it writes
        known = frozenset({CAV, DISTRIBUTION, *(v.id for v in tr.mix)} if tr else ())
        demand = read_demand(files, net, net_file.name, cfg.controlled, known)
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


def prepare(config: str | Path | ScenarioConfig | dict, overrides: dict | None = None) -> Scenario:
    """A config file, a mapping of config keys (validated as a file's) or a
    :class:`ScenarioConfig` (the last two with their files relative to the current folder), with
    dotted ``overrides`` applied as ``--set`` applies them and every check of ``sumo_cfs
    validate``; bad input raises ConfigError or ScenarioError, one line naming the file (or
    ``<name>`` for a mapping or a ScenarioConfig) and the key."""
    if isinstance(config, ScenarioConfig | dict):
        name = config.get("name") if isinstance(config, dict) else config.name
        source = Path(f"<{name if isinstance(name, str) and name.strip() else 'config'}>")
        if overrides or isinstance(config, dict):
            raw = copy.deepcopy(config) if isinstance(config, dict) else config.model_dump(mode="json")
            for key, value in (overrides or {}).items():
                try:
                    apply_override(raw, str(key), value)
                except ConfigError as exc:
                    raise ConfigError(f"{source}: {exc}") from None
            try:
                config = ScenarioConfig.model_validate(raw)
            except ValidationError as exc:
                raise ConfigError(validation_line(source, exc)) from None
        cfg = config
        sumocfg, _ = resolve_files(cfg, source)
        net = net_of_sumocfg(sumocfg, source) if sumocfg else resolve_network(cfg.network, source)
    elif isinstance(config, str | os.PathLike):
        source = Path(config)
        cfg, net = load(source, overrides)
    else:
        raise ConfigError(f"config: expected a YAML file's path, a mapping of config keys or a "
                          f"ScenarioConfig, got {type(config).__name__}")
    try:
        specs = check_scenario(cfg, source, net)
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    sumocfg, route_files = resolve_files(cfg, source)
    return Scenario(cfg, source, net, specs, sumocfg, route_files)
