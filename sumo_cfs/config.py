"""Run configuration: YAML parsed and validated once, at the edge, into typed objects.

Every error names the file and the key and says what is expected; ``ConfigError`` carries that one
line, and the CLI prints it and exits with status 2.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .planning.params import PlannerParams


class ConfigError(Exception):
    """A configuration problem, as one line naming the file and the key."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


PosFloat = Annotated[float, Field(gt=0)]


class MccfsConfig(_Strict):
    """The centralized baseline's CFS loop, iterated to convergence at every replanning."""

    tol: PosFloat = 1e-3  # stop when no plan point moves more than this [m]
    max_iter: Annotated[int, Field(ge=1, le=1000)] = 50  # CFS iterations per replanning at most


class OrcaConfig(_Strict):
    """The RVO baseline (ORCA); its discs keep centres ``r + sqrt(l^2 + w^2)`` apart."""

    time_horizon: PosFloat = 2.0  # tau: velocities collision-free for this long [s]
    lookahead: PosFloat = 1.0  # preferred velocity aims this far ahead on the reference [s]


class PlannerConfig(_Strict):
    """The planner and its parameters (see :class:`~sumo_cfs.planning.params.PlannerParams`).

    ``kind``: ``cfs-dmpc`` (distributed, default), ``mccfs`` (centralized), ``orca`` (reciprocal
    velocity obstacles) or ``sumo`` (SUMO's own driver models; nothing is taken over).
    """

    kind: Literal["cfs-dmpc", "mccfs", "orca", "sumo"] = "cfs-dmpc"
    mccfs: MccfsConfig = MccfsConfig()
    orca: OrcaConfig = OrcaConfig()
    H: Annotated[int, Field(ge=3, le=200)] = 20
    T_s: PosFloat = 0.1
    c_o: PosFloat = 2.0
    c_a: Annotated[float, Field(ge=0)] = 11.0
    c_s: PosFloat = 50.0
    r: PosFloat = 3.0
    l: PosFloat = 1.9
    w: PosFloat = 1.0
    n: Annotated[int, Field(ge=1)] = 5
    epsilon_1: Annotated[float, Field(ge=0)] = 0.01
    epsilon_2: Annotated[float, Field(ge=0)] = 0.2
    deadlock_gain: Annotated[float, Field(ge=0)] = 0.5
    deadlock_margin: Annotated[float, Field(ge=0)] = 3.0
    max_cfs_iter: Annotated[int, Field(ge=1, le=100)] = 1
    cfs_tol: PosFloat = 1e-3
    sensing_radius: PosFloat | None = None
    max_neighbours: Annotated[int, Field(ge=1, le=64)] = 8
    update_order: Literal["sequential", "synchronous"] = "sequential"
    time_gap: Annotated[float, Field(ge=0)] = 0.0  # [s], see PlannerParams; 0: the paper's margin
    ignore_behind: bool = False  # see PlannerParams; off: the paper
    mutual_margin: bool = False

    @model_validator(mode="after")
    def _n_within_horizon(self) -> PlannerConfig:
        if self.n > self.H:
            raise ValueError(f"n = {self.n} must not exceed the horizon H = {self.H}")
        return self

    def params(self, T_r: float) -> PlannerParams:
        fields = self.model_dump(exclude={"kind", "sensing_radius", "mccfs", "orca"})
        radius = math.inf if self.sensing_radius is None else self.sensing_radius
        return PlannerParams(T_r=T_r, sensing_radius=radius, **fields)


class SimConfig(_Strict):
    """Simulation settings. Times in seconds."""

    duration: PosFloat = 10.0
    T_r: PosFloat = 0.1  # replanning period = SUMO's step length
    seed: Annotated[int, Field(ge=0)] = 0
    tracking: Literal["ideal", "controller"] = "ideal"
    controller: Literal["pursuit", "path"] = "pursuit"  # which low-level tracking controller
    wheelbase: PosFloat = 2.7  # [m], bicycle model under the tracking controller
    lateral_resolution: PosFloat | None = None  # SUMO's sublane model; None = off
    road_bounds: bool = True  # keep plans inside the road's outer edges (highway)
    lane_keeping: bool = False  # "do not deviate from the lane centreline" (intersection)
    deadlock_at_junction_exit: bool = False  # intersection variant of eq. (Eq_Deadlock)
    collision_radius: PosFloat = 30.0  # own footprint check against vehicles this close [m]
    # SUMO's vehicles this close to a controlled one are predicted obstacles in its QP; 0: ignored [m]
    perception_radius: Annotated[float, Field(ge=0)] = 60.0
    # controlled vehicles keep behind the stop line at red (and stoppable yellow) signals
    traffic_lights: bool = True


class VehicleConfig(_Strict):
    """A controlled vehicle of a bundled scenario. Positions are the vehicle's centre [m]."""

    id: str
    x: float
    y: float
    speed: Annotated[float, Field(ge=0)] = 10.0  # initial speed [m/s]
    v_des: PosFloat | None = None  # desired speed [m/s]; default: the initial speed
    heading_deg: float | None = None  # [deg, counter-clockwise from +x]; default: along its path
    target_lane: Annotated[int, Field(ge=0)] | None = None  # SUMO lane index to drive on
    route: list[str] | None = None  # SUMO edges; default: the edge it starts on
    goal: tuple[float, float] | None = None  # free space: drive straight to this point

    @model_validator(mode="after")
    def _one_reference(self) -> VehicleConfig:
        if self.goal is not None and (self.target_lane is not None or self.route is not None):
            raise ValueError("give either goal (free space) or target_lane/route, not both")
        return self


class ControlSelector(_Strict):
    """Which vehicles of a user's own SUMO scenario the planners take over when they depart."""

    vtypes: list[str] = []  # by vType id
    id_prefix: str | None = None  # by id prefix
    ids: list[str] = []  # a listed set of ids
    target_lane: Annotated[int, Field(ge=0)] | None = None  # lane index; default: its own lane
    v_des: PosFloat | None = None  # desired speed [m/s]; default: its lane's speed limit

    @model_validator(mode="after")
    def _selects_something(self) -> ControlSelector:
        if not (self.vtypes or self.id_prefix or self.ids):
            raise ValueError("give vtypes, id_prefix or ids")
        return self

    def matches(self, vid: str, type_id: str) -> bool:
        return (type_id in self.vtypes or vid in self.ids
                or (self.id_prefix is not None and vid.startswith(self.id_prefix)))


class VTypeSpec(_Strict):
    """One vType of the background mix (SUMO's vType attributes, SI units)."""

    id: str
    share: Annotated[float, Field(gt=0)]  # relative share of the background departures
    vClass: str = "passenger"
    length: PosFloat = 4.5  # [m]
    width: PosFloat = 1.8  # [m]
    max_speed: PosFloat = 33.33  # [m/s]
    accel: PosFloat = 2.6  # [m/s^2]
    decel: PosFloat = 4.5  # [m/s^2]
    sigma: Annotated[float, Field(ge=0, le=1)] = 0.5  # Krauss driver imperfection
    speed_dev: Annotated[float, Field(ge=0)] = 0.1  # spread of the desired speed factor


class TrafficConfig(_Strict):
    """Background traffic on a bundled network: SUMO flows, a share of which the planners take over.

    ``demand`` [veh/h] is per lane on the highway, per approach at the intersection. Each departure
    is a controlled vehicle (vType ``cav``, the planner's rectangle) with probability
    ``penetration``, else a background vehicle drawn from ``mix``; SUMO's seeded random numbers
    decide, so a seed gives the same departures for every planner.
    """

    demand: PosFloat
    penetration: Annotated[float, Field(ge=0, le=1)] = 0.2
    warmup: Annotated[float, Field(ge=0)] = 0.0  # metrics count from this time on [s]
    v_des: PosFloat = 30.0  # the controlled vehicles' desired speed [m/s]
    mix: list[VTypeSpec] = [VTypeSpec(id="car", share=0.9),
                            VTypeSpec(id="truck", share=0.1, vClass="truck", length=12.0, width=2.5,
                                      max_speed=25.0, accel=1.3, decel=4.0)]
    turning: tuple[float, float, float] = (0.2, 0.6, 0.2)  # intersection: right, straight, left
    ssm: bool = True  # SUMO's SSM device on every vehicle, for near misses
    ttc_threshold: PosFloat = 1.5  # a near miss: time-to-collision below this [s]


class OutputConfig(_Strict):
    plans: bool = True  # write plans.csv (every replanning's planned trajectory)
    # trajectories.csv: every vehicle, the controlled ones only, or none (long traffic runs)
    trajectories: Literal["all", "controlled", "none"] = "all"


class ScenarioConfig(_Strict):
    """One run: a network, the controlled vehicles, the planner and the simulation settings."""

    name: str | None = None
    network: str = "highway"  # a bundled network's name, or a .net.xml path
    sumocfg: str | None = None  # a user's own .sumocfg (its net, routes and settings) instead
    route_files: list[str] = []  # extra SUMO route files (demand), relative to this config
    planner: PlannerConfig = PlannerConfig()
    sim: SimConfig = SimConfig()
    vehicles: list[VehicleConfig] = []
    controlled: ControlSelector | None = None
    traffic: TrafficConfig | None = None
    outputs: OutputConfig = OutputConfig()

    @field_validator("planner", mode="before")
    @classmethod
    def _planner_by_name(cls, value: object) -> object:
        """``planner: mccfs`` is short for ``planner: {kind: mccfs}``."""
        return {"kind": value} if isinstance(value, str) else value

    @model_validator(mode="after")
    def _consistent(self) -> ScenarioConfig:
        if not self.vehicles and self.controlled is None and self.traffic is None:
            raise ValueError("nothing to control: give vehicles, traffic, or controlled with a "
                             "sumocfg or route_files")
        if self.traffic is not None:
            if self.network not in ("highway", "intersection") or self.sumocfg:
                raise ValueError("traffic: flows are built for the bundled highway and intersection "
                                 "networks; on your own scenario give its route files and controlled")
            if self.controlled is not None:
                raise ValueError("give traffic (whose cav vehicles are controlled) or controlled, not both")
        if self.planner.kind == "sumo":
            free = [i for i, v in enumerate(self.vehicles) if v.goal is not None]
            if free:
                raise ValueError(f"planner sumo: SUMO drives vehicles on lanes only, but "
                                 f"vehicles[{free[0]}] has a goal in free space")
        ids = [v.id for v in self.vehicles]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise ValueError(f"vehicle ids must be unique, repeated: {', '.join(dup)}")
        return self


def _key(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _message(err: dict) -> str:
    kind, msg = err["type"], err["msg"]
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "required key is missing"
    return msg.removeprefix("Value error, ")


def read_mapping(path: Path, error: type[Exception] = ConfigError,
                 what: str = "config") -> tuple[str, dict]:
    """The YAML file ``path`` as text and as a mapping; any problem raises ``error`` with one line."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise error(f"{path}: no such {what} file") from None
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc.strerror}") from None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark else ""
        raise error(f"{path}{where}: not valid YAML: {getattr(exc, 'problem', exc)}") from None
    if not isinstance(raw, dict):
        raise error(f"{path}: expected a mapping of keys at the top level")
    return text, raw


def validation_line(path: Path, exc: ValidationError) -> str:
    """A pydantic error as one line: the file, the first key at fault, what is expected."""
    err = exc.errors()[0]
    more = f" (and {len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
    got = "" if err["type"] in ("missing", "extra_forbidden") else f", got {err['input']!r}"
    return f"{path}: {_key(err['loc'])}: {_message(err)}{got}{more}"


def load(path: str | Path, overrides: dict | None = None) -> tuple[ScenarioConfig, Path]:
    """Read and validate ``path``; returns the config and the network file it names."""
    path = Path(path)
    _, raw = read_mapping(path)
    for key, value in (overrides or {}).items():
        node = raw
        *parents, leaf = key.split(".")
        for part in parents:
            if isinstance(node.get(part), str) and part == "planner":
                node[part] = {"kind": node[part]}  # the ``planner: NAME`` shorthand
            node = node.setdefault(part, {})
        node[leaf] = value
    raw.setdefault("name", path.stem)
    try:
        cfg = ScenarioConfig.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(validation_line(path, exc)) from None
    sumocfg, _ = resolve_files(cfg, path)  # checks that every named file exists
    if sumocfg is not None:
        return cfg, _net_of_sumocfg(sumocfg, path)
    return cfg, resolve_network(cfg.network, path)


def _existing(name: str, config_path: Path, key: str) -> Path:
    f = (config_path.parent / name).resolve()
    if not f.is_file():
        raise ConfigError(f"{config_path}: {key}: no such file {f}")
    return f


def resolve_files(cfg: ScenarioConfig, config_path: Path) -> tuple[Path | None, tuple[Path, ...]]:
    """The config's ``sumocfg`` and ``route_files`` as absolute, existing paths."""
    path = Path(config_path)
    sumocfg = _existing(cfg.sumocfg, path, "sumocfg") if cfg.sumocfg else None
    return sumocfg, tuple(_existing(f, path, f"route_files[{i}]")
                          for i, f in enumerate(cfg.route_files))


def _net_of_sumocfg(sumocfg: Path, config_path: Path) -> Path:
    """The network a .sumocfg names (its input/net-file), which sumolib reads for geometry."""
    import xml.etree.ElementTree as ET

    try:
        node = ET.parse(sumocfg).find("./input/net-file")
    except ET.ParseError as exc:
        raise ConfigError(f"{config_path}: sumocfg: {sumocfg} is not valid XML: {exc}") from None
    if node is None or not node.get("value"):
        raise ConfigError(f"{config_path}: sumocfg: {sumocfg} names no input/net-file")
    net = (sumocfg.parent / node.get("value")).resolve()
    if not net.is_file():
        raise ConfigError(f"{config_path}: sumocfg: its net-file {net} does not exist")
    return net


def resolve_network(network: str, config_path: Path) -> Path:
    """A bundled network's .net.xml, or a path relative to the config file."""
    from .scenarios.networks import NETWORK_NAMES, bundled_net

    if network in NETWORK_NAMES:
        return bundled_net(network)
    net = (config_path.parent / network).resolve()
    if not net.is_file():
        raise ConfigError(f"{config_path}: network: no such network file {net} "
                          f"(or use a bundled network: {', '.join(NETWORK_NAMES)})")
    return net
