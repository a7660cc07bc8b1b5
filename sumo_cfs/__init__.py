"""sumo-cfs: CFS-DMPC planners co-simulated in SUMO.

From Python: ``sumo_cfs.run(config, **overrides)`` (a run's results as DataFrames; ``config`` a
YAML file, a mapping or a ``sumo_cfs.ScenarioConfig``) and
``sumo_cfs.Bridge`` (the planners inside your own TraCI / libsumo loop); imported on first use,
so that the command line starts fast.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"
__all__ = ["Bridge", "ConfigError", "Interrupted", "RunResult", "ScenarioConfig", "ScenarioError",
           "SumoError", "run"]

_WHERE = {"Bridge": "sim.bridge", "run": "api", "RunResult": "api", "ConfigError": "config",
          "ScenarioConfig": "config", "ScenarioError": "scenarios.routes", "SumoError": "sim.sumo.session",
          "Interrupted": "interrupt"}


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module 'sumo_cfs' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
