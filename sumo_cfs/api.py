"""The plug-in from Python: :func:`run` for notebooks (and :class:`~sumo_cfs.sim.bridge.Bridge`
for a user's own TraCI loop, exported by the package)."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from .config import ConfigError, ScenarioConfig

__all__ = ["RunResult", "run"]

_IDS = {"vehicle_id": str, "other_id": str, "lane_id": str, "detail": str, "status": str}


@dataclass(frozen=True)
class RunResult:
    """A finished run: its folder, ``summary`` (``summary.csv``'s row as a dict) and its tables
    as DataFrames (read when first used; ids and lanes as strings)."""

    path: Path
    summary: dict[str, Any]
    line: str  # the one-line summary that ``sumo_cfs run`` prints

    def table(self, name: str) -> pd.DataFrame:
        """``<name>.csv`` of the run folder."""
        cols = pd.read_csv(self.path / f"{name}.csv", nrows=0).columns
        return pd.read_csv(self.path / f"{name}.csv", keep_default_na=False, na_values=[""],
                           dtype={c: t for c, t in _IDS.items() if c in cols})

    @functools.cached_property
    def trajectories(self) -> pd.DataFrame:
        return self.table("trajectories")

    @functools.cached_property
    def plans(self) -> pd.DataFrame:
        return self.table("plans")

    @functools.cached_property
    def planner(self) -> pd.DataFrame:
        return self.table("planner")

    @functools.cached_property
    def events(self) -> pd.DataFrame:
        return self.table("events")

    def __repr__(self) -> str:
        return f"RunResult({str(self.path)!r}: {self.line})"


def run(config: str | Path | ScenarioConfig, *, out: str | Path | None = None,
        steps: int | None = None, **overrides: Any) -> RunResult:
    """Run ``config`` (a YAML file or a :class:`ScenarioConfig`) as ``sumo_cfs run`` does and
    return its results.

    ``overrides`` are config keys, the dots written as double underscores
    (``sim__duration=5``, ``vehicles__0__x=3``, ``planner="mccfs"``), or dotted through a dict
    (``**{"sim.duration": 5}``), applied in order and validated like ``--set``. ``out``: the run
    folder (default ``results/<name>/``); ``steps``: run only this many. Bad input raises
    :class:`~sumo_cfs.config.ConfigError` or :class:`~sumo_cfs.scenarios.routes.ScenarioError`, a
    SUMO failure :class:`~sumo_cfs.sim.session.SumoError`, an output folder that may not be
    written :class:`~sumo_cfs.results.writer.OutputError`: each a one-line message.
    """
    from .scenarios.checks import prepare
    from .scenarios.routes import ScenarioError
    from .sim.cosim import run as run_scenario

    sc = prepare(config, {k.replace("__", "."): v for k, v in overrides.items()})
    cfg = sc.cfg
    total = int(round(cfg.sim.duration / cfg.sim.T_r))
    if steps is not None and not 1 <= steps <= total:
        raise ConfigError(f"{sc.source}: steps={steps}: give 1 to the {total} steps of "
                          f"sim.duration ({cfg.sim.duration:g} s at T_r = {cfg.sim.T_r:g} s)")
    folder = Path(out) if out is not None else Path("results") / (cfg.name or sc.source.stem)
    try:
        summary = run_scenario(cfg, sc.net_file, folder, steps=steps, sumocfg=sc.sumocfg,
                               route_files=sc.route_files)
    except ScenarioError as exc:
        raise ScenarioError(f"{sc.source}: {exc}") from None
    return RunResult(folder, summary.values, summary.line())
