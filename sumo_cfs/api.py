"""The plug-in from Python: :func:`run` for notebooks (and :class:`~sumo_cfs.sim.bridge.Bridge`
for a user's own TraCI loop, exported by the package)."""

from __future__ import annotations

import functools
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from .config import ConfigError, ScenarioConfig

__all__ = ["RunResult", "run"]

_IDS = {"vehicle_id": str, "other_id": str, "lane_id": str, "detail": str, "status": str}


def _table(name: str) -> functools.cached_property[pd.DataFrame]:
    """The run's ``<name>.csv`` as an attribute of :class:`RunResult`, read when first used."""
    return functools.cached_property(lambda result: result.table(name))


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

    trajectories = _table("trajectories")
    plans = _table("plans")
    planner = _table("planner")
    events = _table("events")

    def __repr__(self) -> str:
        return f"RunResult({str(self.path)!r}: {self.line})"


def run(config: str | Path | ScenarioConfig | dict, *, out: str | Path | None = None,
        steps: int | None = None, **overrides: Any) -> RunResult:
    """Run ``config`` (a YAML file, a mapping of its keys or a :class:`ScenarioConfig`) as
    ``sumo_cfs run`` does and return its results.

    ``overrides`` are config keys, the dots written as double underscores
    (``sim__duration=5``, ``vehicles__0__x=3``, ``planner="mccfs"``), or dotted through a dict
    (``**{"sim.duration": 5}``), applied in order and validated like ``--set``; a mapping merges
    into its section (``sim={"duration": 5}`` keeps the other ``sim`` keys). ``out``: the run
    folder (default ``results/<name>/``; required for a config without a name); ``steps``: run
    only this many. Bad input raises :class:`~sumo_cfs.config.ConfigError` or
    :class:`~sumo_cfs.scenarios.routes.ScenarioError`, a SUMO failure
    :class:`~sumo_cfs.sim.sumo.session.SumoError`, an output folder that may not be written
    :class:`~sumo_cfs.results.writer.OutputError`: each a one-line message. SIGINT and SIGTERM
    stop the run as on the command line (nothing written, an earlier result kept) and raise
    :class:`~sumo_cfs.interrupt.Interrupted`, a ``KeyboardInterrupt``.
    """
    from .batch.lock import refuse_live_batch
    from .interrupt import stop_on_signals
    from .results.writer import check_out, check_out_argument
    from .scenarios.checks import prepare
    from .scenarios.outputs import input_notes
    from .scenarios.routes import ScenarioError
    from .scenarios.sumocfg import read_sumocfg, run_window
    from .sim.cosim import run as run_scenario

    check_out_argument(out)
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int)):
        raise ConfigError(f"steps={steps!r}: expected a whole number of steps, "
                          f"got {type(steps).__name__}")
    sc = prepare(config, {k.replace("__", "."): v for k, v in overrides.items()})
    cfg, sim = sc.cfg, sc.cfg.sim
    try:
        own = read_sumocfg(sc.sumocfg) if sc.sumocfg else None
        _, total = run_window(sim.duration, "duration" in sim.model_fields_set, sim.T_r, own)
    except ScenarioError as exc:
        raise ScenarioError(f"{sc.source}: {exc}") from None
    if steps is not None and not 1 <= steps <= total:
        what = ("sim.duration" if own is None
                else f"the run from the sumocfg's begin {own.begin:g} s")
        raise ConfigError(f"{sc.source}: steps={steps}: give 1 to the {total} steps of {what} "
                          f"({total * sim.T_r:g} s at T_r = {sim.T_r:g} s)")
    for line in input_notes(cfg, sc.source, False):  # as `sumo_cfs run` prints them
        print(line, file=sys.stderr)
    name = cfg.name or (sc.source.stem if isinstance(config, str | os.PathLike) else None)
    if out is None and not name:
        raise ConfigError(f"{sc.source}: name: the config has no name, so no default folder "
                          f"results/<name>: give out= or a name")
    folder = Path(out) if out is not None else Path("results") / name
    refuse_live_batch(folder)
    check_out(folder)
    with stop_on_signals():
        try:
            summary = run_scenario(cfg, sc.net_file, folder, steps=steps, sumocfg=sc.sumocfg,
                                   route_files=sc.route_files)
        except ScenarioError as exc:
            raise ScenarioError(f"{sc.source}: {exc}") from None
    return RunResult(folder, summary.values, summary.line())
