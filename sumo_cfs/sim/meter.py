"""A run's traffic meter: the sections it measures, its warm-up and the throughput's edges."""

from __future__ import annotations

from pathlib import Path

from ..config import ScenarioConfig
from ..results.traffic import TrafficMeter, sections_for
from ..scenarios.routes import ScenarioError, read_net


def traffic_meter(cfg: ScenarioConfig, net_file: Path, T_r: float) -> TrafficMeter:
    """The meter of a run of ``cfg``: the traffic's sections, or a user scenario's throughput."""
    return TrafficMeter(sections_for(cfg.network, read_net(net_file)) if cfg.traffic
                        else [], cfg.traffic.warmup if cfg.traffic else 0.0, T_r,
                        _count_edges(cfg, net_file) if cfg.controlled else frozenset(),
                        arrivals=cfg.controlled is not None and not cfg.sim.count_edges)


def _count_edges(cfg: ScenarioConfig, net_file: Path) -> frozenset[str]:
    """A user's scenario: the edges whose entries are its throughput (``sim.count_edges``; none
    named: the throughput counts arrivals)."""
    net = read_net(net_file)
    named = cfg.sim.count_edges
    missing = [e for e in named if not net.hasEdge(e)]
    if missing:
        raise ScenarioError(f"sim.count_edges: no edge {missing[0]!r} in {net_file.name}")
    return frozenset(named)
