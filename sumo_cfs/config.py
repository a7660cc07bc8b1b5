"""Run configuration: YAML parsed and validated once, at the edge, into typed objects.

Every error names the file and the key and says what is expected; ``ConfigError`` carries that one
line, and the CLI prints it and exits with status 2. Every number must be finite and within a
physical range (the constrained types below; the README's config table lists them).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from .bool_numbers import refuse_bool_number
from .planning.params import PlannerParams
from .yaml_input import AtKeyError, ConfigError, apply_override, read_mapping, validation_line


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bool_numbers(cls, value: object, info: ValidationInfo) -> object:
        """A bool is not a number (:mod:`sumo_cfs.bool_numbers`)."""
        kind = cls.model_fields[info.field_name].annotation if info.field_name else None
        return refuse_bool_number(value, kind)


def _range(lo: float, hi: float, *, open_lo: bool = True) -> Any:
    """A finite float in (lo, hi] (or [lo, hi] with ``open_lo=False``)."""
    lower = {"gt": lo} if open_lo else {"ge": lo}
    return Annotated[float, Field(**lower, le=hi, allow_inf_nan=False)]


MAX_STEPS = 10_000_000  # duration / T_r at most: a run must end
MAX_SEED = 2**31 - 1  # SUMO's --seed is a signed 32-bit int
MIN_STEP = 0.001  # SUMO's smallest step length and its time resolution [s]

PosFloat = _range(0, 1e6)  # a positive weight or tolerance
Weight = _range(0, 1e6, open_lo=False)
Speed = _range(0, 100)  # [m/s]: 360 km/h
Length = _range(0, 50)  # a vehicle's dimension or a margin [m]
Radius = _range(0, 10_000)  # a search radius [m]
Seconds = _range(0, 3600)  # a time constant [s]
Coord = _range(-1e6, 1e6, open_lo=False)  # a position [m]
Share = _range(0, 1, open_lo=False)


class MccfsConfig(_Strict):
    """The centralized baseline's CFS loop, iterated to convergence at every replanning."""

    tol: _range(0, 10) = 1e-3  # stop when no plan point moves more than this [m]
    max_iter: Annotated[int, Field(ge=1, le=1000)] = 50  # CFS iterations per replanning at most


class OrcaConfig(_Strict):
    """The RVO baseline (ORCA); its discs keep centres ``r + sqrt(l^2 + w^2)`` apart."""

    time_horizon: _range(0, 60) = 2.0  # tau: velocities collision-free for this long [s]
    lookahead: _range(0, 60) = 1.0  # preferred velocity aims this far ahead on the reference [s]


class JunctionConfig(_Strict):
    """The junction protocol (``planning/junction.py``): tickets, planning order, holds at the
    junction entry. ``protocol``: on or off; unset, on for ``traffic:`` runs and user scenarios
    (``controlled:``), off for configured ``vehicles:`` (the paper's scenarios)."""

    protocol: bool | None = None
    ticket_distance: _range(0, 1000) = 30.0  # a ticket is drawn this far before the entry [m]
    # tickets on a major movement (yielding to no foe: a ring, a priority road) go first
    right_of_way: bool = True
    # at a zipper at least v^2 / (2 sim.decel_comfort) + 10 m before it; None: on in user scenarios
    # (``controlled:``), off elsewhere
    ticket_speed: bool | None = None
    # a vehicle queued behind another within ticket_distance is held too (a line at its entry
    # while a conflicting vehicle with precedence has not cleared)
    hold_queued: bool = True
    # a SUMO driver inside a near movement (not SUMO's foe, centrelines within 3.6 m), or
    # approaching on a major one near a minor one, holds too
    sumo_near: bool = True
    # nobody inside a junction or moving at its lines this long, a controlled vehicle held there:
    # a standoff, which releases it from SUMO's drivers that have not entered [s]
    standoff: _range(0.05, 60) = 0.5


A_LAT_MAX = 3.0  # [m/s^2] sim.a_lat_max's default where the network's bound does not apply
UNSET_EXTENSIONS = ("accel_bound", "restore_decel", "fallback_keep_clear", "gap_recovery",
                    "follow_profile", "standstill_rows")
RESTORE_DECEL = 3.0  # [m/s^2], restore_decel's default for taken-over vehicles
GAP_RECOVERY = 2.0  # [m/s], gap_recovery's default for taken-over vehicles


class PlannerConfig(_Strict):
    """The planner and its parameters (see :class:`~sumo_cfs.planning.params.PlannerParams`).

    ``kind``: ``cfs-dmpc`` (distributed, default), ``mccfs`` (centralized), ``orca`` (reciprocal
    velocity obstacles) or ``sumo`` (SUMO's own driver models; nothing is taken over).
    """

    kind: Literal["cfs-dmpc", "mccfs", "orca", "sumo"] = "cfs-dmpc"
    mccfs: MccfsConfig = MccfsConfig()
    orca: OrcaConfig = OrcaConfig()
    junction: JunctionConfig = JunctionConfig()
    H: Annotated[int, Field(ge=3, le=200)] = 20
    T_s: Annotated[float, Field(ge=MIN_STEP, le=2.0, allow_inf_nan=False)] = 0.1
    c_o: PosFloat = 2.0
    c_a: Weight = 11.0
    c_s: PosFloat = 50.0
    r: _range(0, 20) = 3.0
    l: _range(0, 25) = 1.9
    w: _range(0, 5) = 1.0
    n: Annotated[int, Field(ge=1)] = 5
    epsilon_1: _range(0, 100, open_lo=False) = 0.01
    epsilon_2: _range(0, 100, open_lo=False) = 0.2
    deadlock_gain: _range(0, 10, open_lo=False) = 0.5
    deadlock_margin: _range(0, 100, open_lo=False) = 3.0
    max_cfs_iter: Annotated[int, Field(ge=1, le=100)] = 1
    cfs_tol: _range(0, 10) = 1e-3
    sensing_radius: Radius | None = None
    max_neighbours: Annotated[int, Field(ge=1, le=64)] = 8
    update_order: Literal["sequential", "synchronous"] = "sequential"
    time_gap: _range(0, 10, open_lo=False) = 0.0  # [s], see PlannerParams; 0: the paper's margin
    ignore_behind: bool = False  # see PlannerParams; off: the paper
    mutual_margin: bool = False
    # collision rows: paper (centre circle r vs rectangles), rectangles (own rectangle vs the
    # others', gap >= margin), auto (rectangles for vehicles taken over from a user's scenario
    # under cfs-dmpc, paper for the rest)
    geometry: Literal["paper", "rectangles", "auto"] = "auto"
    margin: _range(0, 10) = 0.4  # [m], the gap between rectangles under rectangles
    # extensions (cfs-dmpc only; see PlannerParams). Unset: restore_decel and fallback_keep_clear
    # on for vehicles taken over from SUMO (traffic: and controlled: scenarios), everything off for
    # configured vehicles: (the paper's method); accel_bound only where a config turns it on
    accel_bound: bool | None = None  # softened along-track acceleration rows
    a_max: _range(0, 50) = 5.0  # [m/s^2], their bound
    accel_weight: _range(0, 1e6) = 10.0  # slack penalty per (m/s^2)^2 and step
    accel_start: bool = False  # the first step too, against the measured velocity
    restore_decel: _range(0, 50, open_lo=False) | None = None  # [m/s^2]; 0: at once; unset: 3 / 0
    fallback_keep_clear: bool | None = None  # a fallback brakes to stay behind the neighbours
    a_emergency: _range(0, 50) = 8.0  # [m/s^2], its largest deceleration
    solver: Literal["osqp", "daqp"] = "osqp"  # the QP solver of cfs-dmpc and mccfs (solvers.py)
    free_first: bool = True  # cfs-dmpc: the QP's optimum without a solve when no row binds
    batched: bool = False  # cfs-dmpc: a round planned in layers, the same plans (planning/batch.py)
    # car following (planning/following.py); unset: on for taken-over vehicles, off for vehicles:
    gap_recovery: _range(0, 50, open_lo=False) | None = None  # [m/s]; 0: off; unset: 2 / 0
    follow_profile: bool | None = None  # reference slowed to brake to the leaders ahead
    follow_decel: _range(0, 50) = 3.0  # [m/s^2], its deceleration
    # the restart around standing still asks no row for more clearance than standing has
    standstill_rows: bool | None = None

    @model_validator(mode="after")
    def _n_within_horizon(self) -> PlannerConfig:
        if self.n > self.H:
            raise AtKeyError("n", f"n = {self.n} must not exceed the horizon H = {self.H}")
        if self.geometry == "rectangles" and self.kind in ("mccfs", "orca"):
            raise AtKeyError("geometry", f"rectangles is built for cfs-dmpc only, not {self.kind}")
        if self.geometry == "rectangles" and self.mutual_margin:
            raise AtKeyError("mutual_margin", "applies to geometry paper only (the rectangles' gap "
                             "is the same from both vehicles)")
        return self

    def params(self, T_r: float) -> PlannerParams:
        fields = self.model_dump(exclude={"kind", "sensing_radius", "mccfs", "orca", "geometry",
                                          "junction", *UNSET_EXTENSIONS})
        radius = math.inf if self.sensing_radius is None else self.sensing_radius
        ext = self.with_extensions(False)
        return PlannerParams(T_r=T_r, sensing_radius=radius, geometry=self.geometry_for(False),
                             **{k: getattr(ext, k) for k in UNSET_EXTENSIONS}, **fields)

    def with_extensions(self, taken_over: bool) -> PlannerConfig:
        """The extensions left unset (``None``) resolved: ``restore_decel`` (3 m/s^2) and
        ``fallback_keep_clear`` on when the scenario's vehicles are taken over from SUMO, off for
        configured ``vehicles:``; ``accel_bound`` off (on a signalised netgenerate grid it turned a
        queue's stop into a rear-end at the stop line, 1 own collision against 0 without it)."""
        on = taken_over and self.kind == "cfs-dmpc"
        defaults = {"accel_bound": False, "restore_decel": RESTORE_DECEL if on else 0.0,
                    "fallback_keep_clear": on, "gap_recovery": GAP_RECOVERY if on else 0.0,
                    "follow_profile": on, "standstill_rows": on}
        return self.model_copy(update={k: v for k, v in defaults.items()
                                       if getattr(self, k) is None})

    def geometry_for(self, user_vehicle: bool) -> Literal["paper", "rectangles"]:
        """The collision geometry of a vehicle; ``user_vehicle``: taken over from a user's own
        scenario (``controlled:``), whose SUMO lanes are 3.2 m wide by default."""
        if self.geometry != "auto":
            return self.geometry
        return "rectangles" if user_vehicle and self.kind == "cfs-dmpc" else "paper"


class SimConfig(_Strict):
    """Simulation settings. Times in seconds."""

    duration: _range(0, 1e6) = 10.0
    T_r: Annotated[float, Field(ge=MIN_STEP, le=10.0, allow_inf_nan=False)] = 0.1  # = SUMO's step
    seed: Annotated[int, Field(ge=0, le=MAX_SEED)] = 0
    tracking: Literal["ideal", "controller"] = "ideal"
    controller: Literal["pursuit", "path"] = "pursuit"  # which low-level tracking controller
    wheelbase: Annotated[float, Field(ge=0.5, le=20, allow_inf_nan=False)] = 2.7  # [m], bicycle model
    lateral_resolution: Annotated[float, Field(ge=0.01, le=10, allow_inf_nan=False)] | None = None
    # (SUMO's sublane model; None = off)
    # ideal tracking: a plan moving backwards keeps the vehicle's heading at any speed (it reverses),
    # not only below CREEP_SPEED (0.1 m/s); None: on for vehicles taken over from SUMO, off for
    # ``vehicles:`` (the paper's point vehicles turn round)
    reverse_keeps_heading: bool | None = None
    road_bounds: bool = True  # keep plans inside the road's outer edges (highway)
    lane_keeping: bool = False  # "do not deviate from the lane centreline" (intersection)
    deadlock_at_junction_exit: bool = False  # intersection variant of eq. (Eq_Deadlock)
    # a lane change on a route is max(lane_change_min, v lane_change_time) long [m, s]
    lane_change_time: Seconds = 3.0
    lane_change_min: _range(0, 1000) = 15.0
    # a lane ending in a lane drop (zipper) is left as the vehicle enters its edge, not merged at
    # its end; None: on for vehicles taken over from SUMO, off for ``vehicles:``
    avoid_lane_drops: bool | None = None
    # gap acceptance off an acceleration lane and anticipated cut-ins from one (sim/merging.py);
    # None: on for vehicles taken over from SUMO (the only ones it acts on)
    merge_gaps: bool | None = None
    # with merge_gaps, a lane ending in a zipper lane drop that is kept (no gap accepted before) ends
    # in a lane change into the lane the zipper feeds, as late as it fits, instead of the zipper's
    # sideways internal lane; None: on wherever merge_gaps is
    zipper_change: bool | None = None
    merge_headway: Seconds = 1.0  # time headway kept to the new leader and follower [s]
    merge_min_gap: _range(0, 100) = 2.5  # bumper-to-bumper gap at standstill (SUMO's minGap) [m]
    # desired speed capped by lane limits, curvature and braking ahead; None: on for vehicles taken
    # over from SUMO, off for ``vehicles:``
    speed_profile: bool | None = None
    # lateral acceleration bound of the speed profile [m/s^2]; None: for vehicles taken over in a
    # user's scenario the network's own turn-speed bound (its limitTurnSpeed, netconvert's
    # junctions.limit-turn-speed, 5.5 by default: what SUMO's drivers' turn speeds come from),
    # else A_LAT_MAX
    a_lat_max: _range(0, 50) | None = None
    decel_comfort: _range(0, 50) = 2.0  # the profile ramps down to slower sections at this [m/s^2]
    collision_radius: Radius = 30.0  # own footprint check against vehicles this close [m]
    # SUMO's vehicles this close to a controlled one are predicted obstacles in its QP; 0: ignored [m]
    perception_radius: _range(0, 10_000, open_lo=False) = 60.0
    # a user's scenario: throughput counts vehicles entering these edges (default: the exits)
    count_edges: list[str] = []
    # controlled vehicles keep behind the stop line at red (and stoppable yellow) signals
    traffic_lights: bool = True
    # plausibility guard (planning/guard.py) on the taken-over vehicles' new plans; a rejected plan
    # is replaced by the fallback. guard_configured: also on the configured vehicles' (off: the
    # paper's plans exceed these limits briefly, and its scenarios run unchecked)
    guard: bool = True
    guard_configured: bool = False
    # x max(desired speed, lane limit), at most the vType's
    guard_speed_factor: _range(1, 100, open_lo=False) = 1.2
    guard_accel: _range(0, 100) = 8.0  # [m/s^2] the controller's 5 plus a tolerance
    # heading change per T_s [deg]: 30 held vehicles still in tight junction turns (a netgenerate
    # spider), where a car lagging its path plans back to it 36-73 deg off its heading
    guard_heading_deg: _range(0, 180) = 90.0
    guard_road_margin: _range(0, 100, open_lo=False) = 0.5  # beyond the route's corridor [m]
    # recovery: after this many consecutive fallback (or rejected) replannings a vehicle is
    # re-planned along its lane; after as many again a taken-over one is handed back to SUMO
    recovery_after: Annotated[int, Field(ge=1, le=100_000)] = 20
    offroad_distance: _range(0, 100) = 2.0  # off the road: no lane centreline this close [m]
    offroad_after: Seconds = 3.0  # a taken-over vehicle off the road this long is handed back [s]

    @field_validator("T_r")
    @classmethod
    def _whole_ms(cls, T_r: float) -> float:
        if abs(T_r / MIN_STEP - round(T_r / MIN_STEP)) > 1e-6:
            raise ValueError(f"must be a multiple of {MIN_STEP} s (SUMO's time resolution)")
        return T_r

    @model_validator(mode="after")
    def _steps(self) -> SimConfig:
        if self.duration < self.T_r:
            raise AtKeyError("duration", f"{self.duration:g} s is shorter than one step T_r = {self.T_r:g} s")
        if self.duration / self.T_r > MAX_STEPS:
            raise AtKeyError("duration", f"{self.duration:g} s at T_r = {self.T_r:g} s is "
                        f"{self.duration / self.T_r:.3g} steps, more than {MAX_STEPS:.0e}")
        return self

    def lateral_accel(self, network: float | None = None) -> float:
        """The speed profile's lateral acceleration bound: ``a_lat_max``, else ``network`` (the
        network's turn-speed bound, given for a user's scenario), else :data:`A_LAT_MAX`."""
        if self.a_lat_max is not None:
            return self.a_lat_max
        return network if network is not None and network > 0 else A_LAT_MAX


class VehicleConfig(_Strict):
    """A controlled vehicle of a bundled scenario. Positions are the vehicle's centre [m]."""

    id: str
    x: Coord
    y: Coord
    speed: _range(0, 100, open_lo=False) = 10.0  # initial speed [m/s]
    v_des: Speed | None = None  # desired speed [m/s]; default: the initial speed
    heading_deg: _range(-360, 360, open_lo=False) | None = None  # [deg, ccw from +x]; default: along its path
    target_lane: Annotated[int, Field(ge=0)] | None = None  # SUMO lane index to drive on
    route: list[str] | None = None  # SUMO edges; default: the edge it starts on
    goal: tuple[Coord, Coord] | None = None  # free space: drive straight to this point
    length: Length | None = None  # [m]; default: the planner's 2 l
    width: _range(0, 10) | None = None  # [m]; default: the planner's 2 w

    @model_validator(mode="after")
    def _one_reference(self) -> VehicleConfig:
        if self.goal is not None and (self.target_lane is not None or self.route is not None):
            raise AtKeyError("goal", "give either goal (free space) or target_lane/route, not both")
        return self


class ControlSelector(_Strict):
    """Which vehicles of a user's own SUMO scenario the planners take over when they depart."""

    vtypes: list[str] = []  # by vType id
    id_prefix: str | None = None  # by id prefix
    ids: list[str] = []  # a listed set of ids
    target_lane: Annotated[int, Field(ge=0)] | None = None  # lane index; default: its own lane
    v_des: Speed | None = None  # desired speed [m/s]; default: its lane's speed limit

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
    share: _range(0, 1e6)  # relative share of the background departures
    vClass: str = "passenger"
    length: Length = 4.5  # [m]
    width: _range(0, 10) = 1.8  # [m]
    max_speed: Speed = 33.33  # [m/s]
    accel: _range(0, 50) = 2.6  # [m/s^2]
    decel: _range(0, 50) = 4.5  # [m/s^2]
    sigma: Share = 0.5  # Krauss driver imperfection
    speed_dev: Share = 0.1  # spread of the desired speed factor


class TrafficConfig(_Strict):
    """Background traffic on a bundled network: SUMO flows, a share of which the planners take over.

    ``demand`` [veh/h] is per lane on the highway, per approach at the intersection. Each departure
    is a controlled vehicle (vType ``cav``, the planner's rectangle) with probability
    ``penetration``, else a background vehicle drawn from ``mix``; SUMO's seeded random numbers
    decide, so a seed gives the same departures for every planner.
    """

    demand: _range(0, 10_000)  # [veh/h]
    penetration: Share = 0.2
    warmup: _range(0, 1e6, open_lo=False) = 0.0  # metrics count from this time on [s]
    v_des: Speed = 30.0  # the controlled vehicles' desired speed [m/s]
    mix: list[VTypeSpec] = [VTypeSpec(id="car", share=0.9),
                            VTypeSpec(id="truck", share=0.1, vClass="truck", length=12.0, width=2.5,
                                      max_speed=25.0, accel=1.3, decel=4.0)]
    turning: tuple[Weight, Weight, Weight] = (0.2, 0.6, 0.2)  # intersection: right, straight, left
    ssm: bool = True  # SUMO's SSM device on every vehicle, for near misses
    ttc_threshold: _range(0, 60) = 1.5  # a near miss: time-to-collision below this [s]

    @model_validator(mode="after")
    def _some_turn(self) -> TrafficConfig:
        if sum(self.turning) <= 0:
            raise AtKeyError("turning", "the right, straight and left shares must not all be 0")
        return self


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

    def junction_protocol(self) -> bool:
        """Whether the junction protocol runs: ``planner.junction.protocol``, or by default on
        for traffic runs and user scenarios, off for configured vehicles (the paper's runs)."""
        on = self.planner.junction.protocol
        return on if on is not None else (self.traffic is not None or self.controlled is not None)

    def ticket_speed(self) -> bool:
        """Whether the ticket distance grows with speed: ``planner.junction.ticket_speed``, or by
        default on in user scenarios (``controlled:``)."""
        on = self.planner.junction.ticket_speed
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
        object.__setattr__(self, "planner", self.planner.with_extensions(taken_over))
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


def load(path: str | Path, overrides: dict | None = None) -> tuple[ScenarioConfig, Path]:
    """Read and validate ``path`` with the dotted ``overrides`` applied (see
    :func:`apply_override`); returns the config and the network file it names."""
    path = Path(path)
    _, raw = read_mapping(path)
    for key, value in (overrides or {}).items():
        try:
            apply_override(raw, key, value)
        except ConfigError as exc:
            raise ConfigError(f"{path}: {exc}") from None
    raw.setdefault("name", path.stem)
    try:
        cfg = ScenarioConfig.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(validation_line(path, exc)) from None
    sumocfg, _ = resolve_files(cfg, path)  # checks that every named file exists
    if sumocfg is not None:
        return cfg, net_of_sumocfg(sumocfg, path)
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


def net_of_sumocfg(sumocfg: Path, config_path: Path) -> Path:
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
