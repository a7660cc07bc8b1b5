"""A config file's network and SUMO files, resolved to existing absolute paths.

A bundled network's name (:mod:`sumo_cfs.scenarios.networks`) or a ``.net.xml`` relative to the
config; a user scenario's ``sumocfg`` and ``route_files`` relative to the config. A missing file is
a :class:`~sumo_cfs.config.ConfigError` naming the config and the key.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from ..config import ConfigError, ScenarioConfig, parse
from .networks import NETWORK_NAMES, bundled_net
from .xmlfiles import file_problem, open_xml


def load(path: str | Path, overrides: dict | None = None) -> tuple[ScenarioConfig, Path]:
    """The config at ``path`` with the dotted ``overrides`` applied
    (:func:`sumo_cfs.config.parse`), and the network file it names."""
    path = Path(path)
    cfg = parse(path, overrides)
    sumocfg, _ = resolve_files(cfg, path)  # checks that every named file exists
    if sumocfg is not None:
        return cfg, net_of_sumocfg(sumocfg, path)
    return cfg, resolve_network(cfg.network, path)


def _existing(name: str, config_path: Path, key: str) -> Path:
    f = (config_path.parent / name).resolve()
    problem = file_problem(f)
    if problem:
        raise ConfigError(f"{config_path}: {key}: {problem}")
    return f


def resolve_files(cfg: ScenarioConfig, config_path: Path) -> tuple[Path | None, tuple[Path, ...]]:
    """The config's ``sumocfg`` and ``route_files`` as absolute, existing paths."""
    path = Path(config_path)
    sumocfg = _existing(cfg.sumocfg, path, "sumocfg") if cfg.sumocfg else None
    return sumocfg, tuple(_existing(f, path, f"route_files[{i}]")
                          for i, f in enumerate(cfg.route_files))


def net_of_sumocfg(sumocfg: Path, config_path: Path) -> Path:
    """The network a .sumocfg names (its input/net-file), which sumolib reads for geometry."""
    try:
        with open_xml(sumocfg) as stream:
            root = ET.parse(stream).getroot()
    except ET.ParseError as exc:
        raise ConfigError(f"{config_path}: sumocfg: {sumocfg} is not valid XML: {exc}") from None
    node = next((el for tag in ("net-file", "net", "n") for el in root.iter(tag)), None)
    if node is None or not node.get("value"):
        raise ConfigError(f"{config_path}: sumocfg: {sumocfg} names no input/net-file")
    net = (sumocfg.parent / node.get("value")).resolve()
    problem = file_problem(net)
    if problem:
        raise ConfigError(f"{config_path}: sumocfg: its net-file: {problem}")
    return net


def resolve_network(network: str, config_path: Path) -> Path:
    """A bundled network's .net.xml, or a path relative to the config file."""
    if network in NETWORK_NAMES:
        return bundled_net(network)
    net = (config_path.parent / network).resolve()
    if not net.is_file():
        raise ConfigError(f"{config_path}: network: no such network file {net} "
                          f"(or use a bundled network: {', '.join(NETWORK_NAMES)})")
    return net
