"""The round planner a run's config names, and the compiled kernels loaded before it plans."""

from __future__ import annotations

from ..config import ScenarioConfig
from ..planning.coordinator import Coordinator, RoundPlanner
from ..planning.mccfs import CentralizedCoordinator
from ..planning.orca_planner import OrcaCoordinator
from ..planning.params import PlannerParams
from ..planning.preload import warm_up
from .preload import warm_up_bridge


def warm_up_for(cfg: ScenarioConfig) -> None:
    """The compiled kernels loaded (once per process): the bridge's, the planner's if it uses them."""
    warm_up_bridge()
    if cfg.planner.kind in ("cfs-dmpc", "mccfs"):
        warm_up()


def make_planner(cfg: ScenarioConfig, p: PlannerParams) -> RoundPlanner:
    """The round planner that ``planner.kind`` names (``sumo`` has none: SUMO drives)."""
    kind = cfg.planner.kind
    if kind == "mccfs":
        return CentralizedCoordinator(p, tol=cfg.planner.mccfs.tol, max_iter=cfg.planner.mccfs.max_iter)
    if kind == "orca":
        return OrcaCoordinator(p, cfg.planner.orca.time_horizon, cfg.planner.orca.lookahead)
    return Coordinator(p)
