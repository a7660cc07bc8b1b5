"""The sweep file: a base scenario config and the overrides of each run, expanded into runs.

```yaml
base: platoon.yaml            # a scenario config, relative to the sweep file
grid:                         # cartesian product of dotted config overrides (last key fastest)
  planner.kind: [cfs-dmpc, sumo]
  sim.seed: [0, 1, 2]
runs:                         # optional: explicit override dicts, run after the grid's
  - {planner.H: 30, sim.seed: 7}
fixed: {sim.duration: 20}     # overrides applied to every run (a run's own keys win over them)
quick:                        # optional, used with --quick (tests and smoke runs):
  grid: {sim.seed: [0]}       #   entries replace the grid's (a key here leaves fixed),
  fixed: {sim.duration: 0.5}  #   entries replace fixed's (a key here leaves the grid),
  runs: []                    #   a list here replaces runs,
  timeout_s: 60               #   and this the per-run timeout
timeout_s: 900                # per run [s]; null: no limit
```

Keys are dotted config keys (``sim.seed``); a value may be any YAML value (a list replaces the
whole entry, e.g. ``vehicles: [...]``; a mapping merges into a mapping key by key, as ``--set``
does). A grid key may not also be fixed.

Every run's config is validated up front with :func:`sumo_cfs.scenarios.files.load`, so a bad key or value
fails before anything runs, as one line naming the sweep file, the sweep entry and the config key
(:class:`SweepError`; the CLI exits with status 2). What only a run can find out (a vehicle that
cannot be placed on the network, SUMO failing) fails that run alone.

Run ids are ``<index>-<key>=<value>+...`` over the run's own (swept) keys, e.g.
``0007-planner.kind=sumo+sim.seed=1``: other characters than letters, digits and ``._=+-`` become
``_``, and at most :data:`MAX_LABEL` characters follow the index (which keeps ids unique). Not
commas: a run folder's files are passed to SUMO, which splits file lists at commas. The same file
expands to the same ids, which is what ``--resume`` relies on.
"""

from __future__ import annotations

import copy
import itertools
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from ..scenarios.files import load
from ..yaml_input import ConfigError, read_mapping, validation_line

MAX_LABEL = 120
_DOTTED = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")
_UNSAFE = re.compile(r"[^A-Za-z0-9._=+-]+")  # no commas: SUMO splits its file lists at them


class SweepError(Exception):
    """A sweep file problem, as one line naming the file and the entry."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Values = Annotated[list[Any], Field(min_length=1)]
PosFloat = Annotated[float, Field(gt=0)]


def _dotted(mapping: dict) -> dict:
    for key in mapping:
        if not _DOTTED.match(key):
            raise ValueError(f"{key!r} is not a dotted config key (like sim.seed)")
    return mapping


class _Overrides(_Strict):
    """Grid, fixed entries and explicit runs, all keyed by dotted config keys."""

    grid: dict[str, Values] = {}
    fixed: dict[str, Any] = {}

    @field_validator("grid", "fixed")
    @classmethod
    def _keys(cls, mapping: dict) -> dict:
        return _dotted(mapping)

    @field_validator("runs", check_fields=False)
    @classmethod
    def _run_keys(cls, runs: list[dict] | None) -> list[dict] | None:
        for r in runs or []:
            _dotted(r)
        return runs


class QuickSection(_Overrides):
    """What ``--quick`` changes: grid and fixed entries, the explicit runs, the timeout."""

    runs: list[dict[str, Any]] | None = None
    timeout_s: PosFloat | None = None


class SweepFile(_Overrides):
    """The sweep file as written (see the module docstring)."""

    base: str
    runs: list[dict[str, Any]] = []
    quick: QuickSection | None = None
    timeout_s: PosFloat | None = 900.0


@dataclass(frozen=True)
class Run:
    """One run of a sweep.

    ``overrides``: everything applied to the base config (fixed entries and the run's own);
    ``values``: each of the sweep's swept keys with its value in the run's resolved config;
    ``config``: the resolved config (JSON-like), empty when the sweep was expanded unvalidated.
    """

    index: int
    id: str
    overrides: dict
    values: dict
    config: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Sweep:
    """A sweep file read, expanded and validated."""

    path: Path  # the sweep file
    text: str  # its contents, copied into the batch folder as sweep.yaml
    base: Path  # the base scenario config, absolute
    quick: bool
    timeout_s: float | None
    swept: list[str]  # the swept keys in order: the grid's, then those of the explicit runs
    runs: list[Run]

    @property
    def name(self) -> str:
        return self.path.stem


def _read(path: Path) -> tuple[str, SweepFile]:
    text, raw = read_mapping(path, SweepError, "sweep")
    try:
        return text, SweepFile.model_validate(raw)
    except ValidationError as exc:
        raise SweepError(validation_line(path, exc)) from None


def _label(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, int | float | str):
        return str(value)
    return json.dumps(value, separators=(",", ":"), sort_keys=True)


def run_id(index: int, own: dict, width: int = 4) -> str:
    """``0007-planner.kind=sumo+sim.seed=1``: the index, then the run's own keys and values."""
    label = "+".join(_UNSAFE.sub("_", f"{k}={_label(v)}") for k, v in own.items())
    label = label[:MAX_LABEL].strip("_")
    return f"{index:0{width}d}-{label}" if label else f"{index:0{width}d}"


def plan(spec: SweepFile, quick: bool = False) -> list[tuple[dict, dict, dict]]:
    """The runs of ``spec`` in order, each as (own overrides, fixed overrides, origin of each key).

    The origin names the sweep entry a key comes from (``grid.sim.seed``, ``runs[2].planner.H``,
    ``quick.fixed.sim.duration``), for error messages. Grid runs come first (cartesian product in
    the order written, the last key varying fastest), then the explicit runs.
    """
    grid = {k: (v, f"grid.{k}") for k, v in spec.grid.items()}
    fixed = {k: (v, f"fixed.{k}") for k, v in spec.fixed.items()}
    runs = [(r, f"runs[{i}]") for i, r in enumerate(spec.runs)]
    if quick:
        q = spec.quick or QuickSection()
        for k, v in q.grid.items():
            grid[k] = (v, f"quick.grid.{k}")
            fixed.pop(k, None)
        for k, v in q.fixed.items():
            fixed[k] = (v, f"quick.fixed.{k}")
            grid.pop(k, None)
        if q.runs is not None:
            runs = [(r, f"quick.runs[{i}]") for i, r in enumerate(q.runs)]
    both = sorted(set(grid) & set(fixed))
    if both:
        raise ValueError(f"{grid[both[0]][1]}: also set in {fixed[both[0]][1]}; a key is either "
                         f"swept or fixed")
    for values, where in grid.values():
        seen = [json.dumps(v, sort_keys=True, default=str) for v in values]
        if len(set(seen)) < len(seen):
            raise ValueError(f"{where}: a value is repeated")
    if not grid and not runs:
        raise ValueError("nothing to sweep: give grid or runs"
                         + (" (in quick or at the top level)" if quick else ""))
    fixed_values = {k: v for k, (v, _) in fixed.items()}
    fixed_origin = {k: w for k, (_, w) in fixed.items()}
    out = []
    if grid:
        keys = list(grid)
        for combo in itertools.product(*(grid[k][0] for k in keys)):
            own = dict(zip(keys, combo, strict=True))
            out.append((own, fixed_values, {**fixed_origin, **{k: grid[k][1] for k in keys}}))
    for r, where in runs:
        out.append((dict(r), fixed_values, {**fixed_origin, **{k: f"{where}.{k}" for k in r}}))
    return out


def _lookup(config: dict, key: str, default: Any) -> Any:
    node: Any = config
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return default
        node = node[part]
    return node


def _attribute(message: str, origin: dict[str, str]) -> str | None:
    """The sweep entry whose key a config error names (the longest matching key), if any."""
    hits = [k for k in origin if any(f": {k}{end}" in message for end in (":", ".", "["))]
    return origin[max(hits, key=len)] if hits else None


def load_sweep(path: str | Path, quick: bool = False, validate: bool = True) -> Sweep:
    """Read, expand and (unless ``validate`` is false) validate every run of the sweep file."""
    path = Path(path)
    text, spec = _read(path)
    if quick and spec.quick is None:
        raise SweepError(f"{path}: quick: --quick needs a quick section")
    try:
        planned = plan(spec, quick)
    except ValueError as exc:
        raise SweepError(f"{path}: {exc}") from None
    base = (path.parent / spec.base).resolve()
    if not base.is_file():
        raise SweepError(f"{path}: base: no such config file {base}")
    swept: list[str] = []
    for own, _, _ in planned:
        swept += [k for k in own if k not in swept]
    width = max(4, len(str(len(planned) - 1)))
    runs = []
    for i, (own, fixed, origin) in enumerate(planned):
        rid = run_id(i, own, width)
        overrides = {**fixed, **own}
        for k, v in overrides.items():
            try:
                json.dumps(v)
            except (TypeError, ValueError):
                raise SweepError(f"{path}: {origin[k]}: {type(v).__name__} values cannot be passed "
                                 f"to a run (use a string, number, list or mapping)") from None
        config: dict = {}
        if validate:
            try:
                cfg, _ = load(base, copy.deepcopy(overrides))
            except ConfigError as exc:
                where = _attribute(str(exc), origin) or f"run {rid}"
                raise SweepError(f"{path}: {where}: {exc}") from None
            config = cfg.model_dump(mode="json")
        values = {k: _lookup(config, k, own.get(k)) for k in swept}
        runs.append(Run(i, rid, overrides, values, config))
    timeout = spec.timeout_s
    if quick and spec.quick is not None and spec.quick.timeout_s is not None:
        timeout = spec.quick.timeout_s
    return Sweep(path, text, base, quick, timeout, swept, runs)
