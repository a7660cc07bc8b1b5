"""Run configuration: YAML parsed and validated once, at the edge, into typed objects.

Every error names the file and the key and says what is expected; ``ConfigError`` carries that one
line, and the CLI prints it and exits with status 2. Every number must be finite and within a
physical range (docs/config.md lists them). This module holds the planner's sections and the
whole :class:`ScenarioConfig`; the ``sim`` section is in :mod:`sumo_cfs.config_sim`, the vehicles,
the controlled selector, the traffic and the outputs in :mod:`sumo_cfs.config_vehicles`, and all
of them are importable from here.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal

from pydantic import (
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from .config_base import MAX_SEED, MAX_STEPS, _Strict
from .config_sim import A_LAT_MAX, BY_KIND, BY_SCENARIO, SimConfig
from .config_vehicles import ControlSelector, OutputConfig, TrafficConfig, VehicleConfig, VTypeSpec
from .planning.params import Decel, PlannerParams, PlannerSettings, Radius
from .planning.params import finite as _range
from .yaml_input import AtKeyError, ConfigError, apply_override, read_mapping, validation_line

__all__ = [
    "A_LAT_MAX", "BY_KIND", "BY_SCENARIO", "GAP_RECOVERY", "MAX_SEED", "MAX_STEPS", "RESTORE_DECEL",
    "UNSET_EXTENSIONS", "AtKeyError", "ConfigError", "ControlSelector", "JunctionConfig",
    "MccfsConfig", "OrcaConfig", "OutputConfig", "PlannerConfig", "ScenarioConfig", "SimConfig",
    "TrafficConfig", "VTypeSpec", "VehicleConfig", "apply_override", "parse", "read_mapping",
    "validation_line",
]


class MccfsConfig(_Strict):
    """The centralized baseline's CFS loop, iterated to convergence at every replanning."""

    tol: _range(0, 10) = 1e-3
    """MCCFS iterates CFS until no plan point moves more than this [m]."""
    max_iter: Annotated[int, Field(ge=1, le=1000)] = 50
    """MCCFS's CFS iterations per replanning at most."""


class OrcaConfig(_Strict):
    """The RVO baseline (ORCA); its discs keep centres ``r + sqrt(l^2 + w^2)`` apart."""

    time_horizon: _range(0, 60) = 2.0
    """ORCA's tau: velocities are collision-free for this long [s]."""
    lookahead: _range(0, 60) = 1.0
    """ORCA's preferred velocity aims this far ahead on the reference [s]."""


class JunctionConfig(_Strict):
    """The junction protocol (``planning/junction.py``): tickets, planning order, holds at the
    junction entry. ``protocol``: on or off; unset, on for ``traffic:`` runs and user scenarios
    (``controlled:``), off for configured ``vehicles:`` (the paper's scenarios)."""

    protocol: bool | None = None
    """The junction protocol (tickets, planning order, holds at the entry); unset: on for `traffic:` and
    `controlled:` runs, off for configured `vehicles:`."""
    ticket_distance: _range(0, 1000) = 30.0
    """A ticket is drawn this far (front bumper) before the junction entry [m]."""
    right_of_way: bool = True
    """Tickets on a major movement (yielding to none of its foes: a roundabout's ring, a priority road) go
    before those on minor ones; false: first come first served only."""
    ticket_speed: bool | None = None
    """At a zipper the ticket distance is at least `v^2 / (2 sim.decel_comfort) + 10` m; unset: on in user
    scenarios (`controlled:`), off elsewhere."""
    hold_queued: bool = True
    """A controlled vehicle queued behind another within `ticket_distance` (no ticket yet) is held at its
    entry too, by SUMO's drivers inside a conflicting movement."""
    sumo_near: bool = True
    """A SUMO driver inside a near movement (not SUMO's foe, centrelines within 3.6 m), or approaching on a
    major one near a minor one, holds a controlled vehicle as a foe would."""
    waiting_inside: bool | None = None
    """A SUMO driver standing inside a junction wholly beside a controlled vehicle's movement (outside its
    lane), whose link has right of way over its own (a left turn waiting at its internal stop for
    oncoming traffic), waits for that vehicle and does not hold it; unset: on in user scenarios
    (`controlled:`), off elsewhere."""
    standoff: _range(0.05, 60) = 0.5
    """Seconds without anybody inside a junction or moving at its lines, a controlled vehicle held there,
    before that vehicle is released from SUMO's drivers outside [s]."""


RESTORE_DECEL = 3.0  # [m/s^2], restore_decel's default for taken-over vehicles
GAP_RECOVERY = 2.0  # [m/s], gap_recovery's default for taken-over vehicles


def extension_defaults(on: bool) -> dict[str, bool | float]:
    """The values of the planner extensions a config leaves unset; ``on``: for vehicles taken
    over from SUMO under cfs-dmpc. ``accel_bound`` stays off unless a config turns it on."""
    return {"accel_bound": False, "restore_decel": RESTORE_DECEL if on else 0.0,
            "fallback_keep_clear": on, "gap_recovery": GAP_RECOVERY if on else 0.0,
            "follow_profile": on, "standstill_rows": on}


UNSET_EXTENSIONS = tuple(extension_defaults(False))


class _PlannerChoice(_Strict):
    """The planner's kind and the settings beside its parameters (first in a written config)."""

    kind: Literal["cfs-dmpc", "mccfs", "orca", "sumo"] = "cfs-dmpc"
    """The planner: `cfs-dmpc` (distributed), `mccfs` (centralized), `orca` (reciprocal velocity obstacles)
    or `sumo` (SUMO drives; nothing is taken over). `planner: mccfs` is short for `planner: {kind:
    mccfs}`."""
    mccfs: MccfsConfig = MccfsConfig()
    """The centralized baseline's settings (below)."""
    orca: OrcaConfig = OrcaConfig()
    """The ORCA baseline's settings (below)."""
    junction: JunctionConfig = JunctionConfig()
    """The junction protocol's settings (below)."""


class PlannerConfig(PlannerSettings, _PlannerChoice):
    """The planner and its parameters (:class:`~sumo_cfs.planning.params.PlannerSettings`, whose
    ranges and defaults hold here), some of which a config may leave unset.

    ``kind``: ``cfs-dmpc`` (distributed, default), ``mccfs`` (centralized), ``orca`` (reciprocal
    velocity obstacles) or ``sumo`` (SUMO's own driver models; nothing is taken over).
    """

    sensing_radius: Radius | None = None
    """Neighbours farther than this (centre to centre) are ignored [m]; unset: none ignored."""
    geometry: Literal["paper", "rectangles", "auto"] = "auto"
    """Collision rows: `paper` (circle `r` against rectangles), `rectangles` (own rectangle `margin` from
    the others'), `auto` (rectangles for `controlled:` vehicles under cfs-dmpc, else paper)."""
    accel_bound: bool | None = None
    """Softened along-track acceleration rows; unset: off (on in the highway scenario configs)."""
    restore_decel: Decel | None = None
    """A restored deadlock speed ramps down at this rate [m/s^2]; 0: at once (the paper); unset: 3 for
    taken-over vehicles, else 0."""
    fallback_keep_clear: bool | None = None
    """A fallback brakes enough (up to `a_emergency`) to stay behind the predicted neighbours; unset: on
    for taken-over vehicles."""
    gap_recovery: Decel | None = None
    """A time gap that covers the ego grows open at this rate [m/s]; 0: off; unset: 2 for taken-over
    vehicles, else 0."""
    follow_profile: bool | None = None
    """The reference brakes in time behind leaders on the path; unset: on for taken-over vehicles."""
    standstill_rows: bool | None = None
    """The restart around standing still asks no row for more clearance than standing has; unset: on for
    taken-over vehicles."""
    deadlock_cap: bool | None = None
    """Breaking a deadlock raises no desired speed above the lane limit where the vehicle is; unset: on
    in `controlled:` scenarios, off elsewhere."""

    @model_validator(mode="after")
    def _geometry_fits(self) -> PlannerConfig:
        if self.geometry == "rectangles" and self.kind in ("mccfs", "orca"):
            raise AtKeyError("geometry", f"rectangles is built for cfs-dmpc only, not {self.kind}")
        if self.geometry == "rectangles" and self.mutual_margin:
            raise AtKeyError("mutual_margin", "applies to geometry paper only (the rectangles' gap "
                             "is the same from both vehicles)")
        return self

    def params(self, T_r: float) -> PlannerParams:
        """The planning core's parameters: these settings with the unset ones resolved as for
        configured vehicles, and the replanning period ``sim.T_r``; validated here already."""
        ext = self.with_extensions(False)
        values = {k: getattr(ext, k) for k in PlannerSettings.model_fields}
        values.update(sensing_radius=math.inf if self.sensing_radius is None else self.sensing_radius,
                      geometry=self.geometry_for(False), deadlock_cap=bool(self.deadlock_cap))
        return PlannerParams.model_construct(T_r=T_r, **values)

    def with_extensions(self, taken_over: bool) -> PlannerConfig:
        """The extensions left unset (``None``) resolved by :func:`extension_defaults`: on when
        the scenario's vehicles are taken over from SUMO under cfs-dmpc, off for configured
        ``vehicles:`` (docs/extensions.md says why)."""
        defaults = extension_defaults(taken_over and self.kind == "cfs-dmpc")
        return self.model_copy(update={k: v for k, v in defaults.items()
                                       if getattr(self, k) is None})

    def geometry_for(self, user_vehicle: bool) -> Literal["paper", "rectangles"]:
        """The collision geometry of a vehicle; ``user_vehicle``: taken over from a user's own
        scenario (``controlled:``), whose SUMO lanes are 3.2 m wide by default."""
        if self.geometry != "auto":
            return self.geometry
        return "rectangles" if user_vehicle and self.kind == "cfs-dmpc" else "paper"


class ScenarioConfig(_Strict):
    """One run: a network, the controlled vehicles, the planner and the simulation settings."""

    name: str | None = None
    """Scenario name in outputs and the default folder `results/<name>`: a plain folder name (no `/`,
    backslash or `..`); unset: the file's stem."""
    network: str = "highway"
    """`highway`, `intersection`, `open` (free space) or a `.net.xml` path relative to the config."""
    sumocfg: str | None = None
    """A user's own `.sumocfg` (its network, demand and settings) instead of `network`."""
    route_files: list[str] = []
    """Extra SUMO route files (demand), relative to the config; beside `sumocfg` they are added to its own
    route files."""
    planner: PlannerConfig = PlannerConfig()
    """The planner and its parameters (`planner.*`)."""
    sim: SimConfig = SimConfig()
    """Simulation settings (`sim.*`)."""
    vehicles: list[VehicleConfig] = []
    """Configured controlled vehicles (`vehicles[].*`); their footprints may not overlap at the start."""
    controlled: ControlSelector | None = None
    """Which of a user scenario's vehicles are taken over when they depart (`controlled.*`); needs
    `sumocfg` or `route_files`."""
    traffic: TrafficConfig | None = None
    """Background flows on a bundled network (`traffic.*`)."""
    outputs: OutputConfig = OutputConfig()
    """What is written (`outputs.*`)."""

    def junction_protocol(self) -> bool:
        """Whether the junction protocol runs: ``planner.junction.protocol``, or by default on
        for traffic runs and user scenarios, off for configured vehicles (the paper's runs)."""
        on = self.planner.junction.protocol
        return on if on is not None else (self.traffic is not None or self.controlled is not None)

    def executed_bounds(self) -> bool:
        """Whether the taken-over vehicles' steps are bounded (``sim.executed_bounds``, or by
        default on in user scenarios, ``controlled:``)."""
        on = self.sim.executed_bounds
        return on if on is not None else self.controlled is not None

    def merge_stopping(self) -> bool:
        """Whether gap acceptance keeps the follower's stopping distance: ``sim.merge_stopping``,
        or by default as the executed bounds (on in user scenarios, ``controlled:``)."""
        on = self.sim.merge_stopping
        return on if on is not None else self.executed_bounds()

    def ticket_speed(self) -> bool:
        """Whether the ticket distance grows with speed: ``planner.junction.ticket_speed``, or by
        default on in user scenarios (``controlled:``)."""
        on = self.planner.junction.ticket_speed
        return on if on is not None else self.controlled is not None

    def waiting_inside(self) -> bool:
        """Whether a SUMO driver waiting inside for a controlled vehicle's right of way lets it go:
        ``planner.junction.waiting_inside``, or by default on in user scenarios (``controlled:``)."""
        on = self.planner.junction.waiting_inside
        return on if on is not None else self.controlled is not None

    @field_validator("planner", mode="before")
    @classmethod
    def _planner_by_name(cls, value: object) -> object:
        """``planner: mccfs`` is short for ``planner: {kind: mccfs}``."""
        return {"kind": value} if isinstance(value, str) else value

    @field_validator("name")
    @classmethod
    def _plain_name(cls, value: str | None) -> str | None:
        """The default output folder is ``results/<name>``: the name must not lead out of it."""
        if value is not None and (value.strip() in ("", ".", "..") or any(c in value for c in "/\\\0")):
            raise ValueError("must be a plain folder name (it becomes results/<name>): no '/', "
                             "'\\', '..' or absolute path")
        return value

    @model_validator(mode="after")
    def _extensions(self) -> ScenarioConfig:
        """Resolve the planner extensions left unset (see ``PlannerConfig.with_extensions``)."""
        taken_over = self.controlled is not None or self.traffic is not None
        planner = self.planner.with_extensions(taken_over)
        if planner.deadlock_cap is None:
            planner = planner.model_copy(update={"deadlock_cap": self.controlled is not None})
        object.__setattr__(self, "planner", planner)
        return self

    @model_validator(mode="after")
    def _consistent(self) -> ScenarioConfig:
        if not self.vehicles and self.controlled is None and self.traffic is None:
            raise ValueError("nothing to control: give vehicles, traffic, or controlled with a "
                             "sumocfg or route_files")
        if self.controlled is not None and not self.sumocfg and not self.route_files:
            raise AtKeyError("controlled", "selects vehicles of your own scenario's demand, but there is "
                        "no sumocfg or route_files")
        if self.traffic is not None:
            if self.network not in ("highway", "intersection") or self.sumocfg:
                raise AtKeyError("traffic", "flows are built for the bundled highway and intersection "
                            "networks; on your own scenario give its route files and controlled")
            if self.controlled is not None:
                raise AtKeyError("controlled", "give traffic (whose cav vehicles are controlled) or "
                            "controlled, not both")
        if self.planner.kind == "sumo":
            free = [i for i, v in enumerate(self.vehicles) if v.goal is not None]
            if free:
                raise AtKeyError(f"vehicles.{free[0]}.goal", "planner sumo: SUMO drives vehicles on "
                            "lanes only, not to a goal in free space")
        ids = [v.id for v in self.vehicles]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise AtKeyError("vehicles", f"vehicle ids must be unique, repeated: {', '.join(dup)}")
        return self


def parse(path: str | Path, overrides: dict | None = None) -> ScenarioConfig:
    """Read and validate ``path`` with the dotted ``overrides`` applied (see
    :func:`apply_override`); the files it names are resolved by :mod:`sumo_cfs.scenarios.files`."""
    path = Path(path)
    _, raw = read_mapping(path)
    for key, value in (overrides or {}).items():
        try:
            apply_override(raw, key, value)
        except ConfigError as exc:
            raise ConfigError(f"{path}: {exc}") from None
    raw.setdefault("name", path.stem)
    try:
        return ScenarioConfig.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(validation_line(path, exc)) from None
