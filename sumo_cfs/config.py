"""Run configuration: YAML parsed and validated once, at the edge, into typed objects.

Every error names the file and the key and says what is expected; ``ConfigError`` carries that one
line, and the CLI prints it and exits with status 2. Every number must be finite and within a
physical range (the constrained types below; docs/config.md lists them).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal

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
from .planning.params import MIN_STEP, Decel, Period, PlannerParams, PlannerSettings, Radius, Weight
from .planning.params import finite as _range
from .yaml_input import AtKeyError, ConfigError, apply_override, read_mapping, validation_line


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              use_attribute_docstrings=True)

    @field_validator("*", mode="before")
    @classmethod
    def _no_bool_numbers(cls, value: object, info: ValidationInfo) -> object:
        """A bool is not a number (:mod:`sumo_cfs.bool_numbers`)."""
        kind = cls.model_fields[info.field_name].annotation if info.field_name else None
        return refuse_bool_number(value, kind)


MAX_STEPS = 10_000_000  # duration / T_r at most: a run must end
MAX_SEED = 2**31 - 1  # SUMO's --seed is a signed 32-bit int

Speed = _range(0, 100)  # [m/s]: 360 km/h
Length = _range(0, 50)  # a vehicle's dimension or a margin [m]
Seconds = _range(0, 3600)  # a time constant [s]
Coord = _range(-1e6, 1e6, open_lo=False)  # a position [m]
Share = _range(0, 1, open_lo=False)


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
    standoff: _range(0.05, 60) = 0.5
    """Seconds without anybody inside a junction or moving at its lines, a controlled vehicle held there,
    before that vehicle is released from SUMO's drivers outside [s]."""


A_LAT_MAX = 3.0  # [m/s^2] sim.a_lat_max's default where the network's bound does not apply
UNSET_EXTENSIONS = ("accel_bound", "restore_decel", "fallback_keep_clear", "gap_recovery",
                    "follow_profile", "standstill_rows")
RESTORE_DECEL = 3.0  # [m/s^2], restore_decel's default for taken-over vehicles
GAP_RECOVERY = 2.0  # [m/s], gap_recovery's default for taken-over vehicles
BY_KIND = ("reverse_keeps_heading", "avoid_lane_drops", "merge_gaps", "zipper_change",
           "speed_profile")  # sim keys whose unset default depends on the kind of vehicle
BY_SCENARIO = ("executed_bounds",)  # sim keys whose unset default is on in controlled: scenarios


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
        """The extensions left unset (``None``) resolved: ``restore_decel`` (3 m/s^2) and
        ``fallback_keep_clear`` on when the scenario's vehicles are taken over from SUMO, off for
        configured ``vehicles:``; ``accel_bound`` off (it is on only where a config turns it on;
        docs/extensions.md says why)."""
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
    """Simulated time, at least `T_r` and at most 10^7 steps [s]."""
    T_r: Period = 0.1
    """Replanning period = SUMO's step length, a multiple of 0.001 [s]."""
    seed: Annotated[int, Field(ge=0, le=MAX_SEED)] = 0
    """SUMO's seed (a 32-bit int, as SUMO accepts)."""
    tracking: Literal["ideal", "controller"] = "ideal"
    """`ideal` (the vehicle is put on its plan) or `controller` (bicycle model under a low-level
    controller)."""
    controller: Literal["pursuit", "path"] = "pursuit"
    """The low-level controller under `tracking: controller`: `pursuit` or `path`."""
    wheelbase: Annotated[float, Field(ge=0.5, le=20, allow_inf_nan=False)] = 2.7
    """The bicycle model's wheelbase [m]."""
    lateral_resolution: Annotated[float, Field(ge=0.01, le=10, allow_inf_nan=False)] | None = None
    """SUMO's sublane model [m]; unset: off."""
    reverse_keeps_heading: bool | None = None
    """Under `ideal`, a plan moving backwards keeps the heading at any speed (the car reverses); false:
    only below 0.1 m/s; unset: on for taken-over vehicles, off for `vehicles:`."""
    road_bounds: bool = True
    """Keep plans inside the road's outer edges."""
    lane_keeping: bool = False
    """Plans stay on the lane centreline (intersection)."""
    deadlock_at_junction_exit: bool = False
    """The deadlock distance is measured to the junction exit (intersection variant of `Eq_Deadlock`)."""
    lane_change_time: Seconds = 3.0
    """A lane change on a route is `max(lane_change_min, v lane_change_time)` long [s]."""
    lane_change_min: _range(0, 1000) = 15.0
    """The shortest lane change on a route [m]; a change is compressed to fit, not below this."""
    avoid_lane_drops: bool | None = None
    """Leave a lane that ends at a zipper lane drop as the vehicle enters its edge (with `merge_gaps`: once
    it accepts a gap); unset: on for taken-over vehicles, off for `vehicles:`."""
    merge_gaps: bool | None = None
    """Gap acceptance off ending lanes and anticipated cut-ins; unset: on for taken-over vehicles (the only
    ones it acts on)."""
    zipper_change: bool | None = None
    """A dropping lane kept to a zipper ends in a late change into the lane the zipper feeds, not the
    zipper's sideways internal lane; unset: on wherever `merge_gaps` is."""
    merge_headway: Seconds = 1.0
    """The gap acceptance's time headway to the new leader and follower [s]."""
    merge_min_gap: _range(0, 100) = 2.5
    """The gap acceptance's bumper-to-bumper gap at standstill (SUMO's minGap) [m]."""
    speed_profile: bool | None = None
    """Desired speed capped by lane limits, curvature and braking ahead; unset: on for taken-over vehicles,
    off for `vehicles:`."""
    a_lat_max: _range(0, 50) | None = None
    """The speed profile's lateral acceleration bound [m/s^2]; unset: the network's own turn-speed bound
    (`limitTurnSpeed`, 5.5 by netconvert's default) for vehicles taken over in a user's scenario, 3
    elsewhere."""
    decel_comfort: _range(0, 50) = 2.0
    """The speed profile's deceleration towards slower sections [m/s^2]."""
    collision_radius: Radius = 30.0
    """The own footprint check looks at vehicles this close [m]."""
    perception_radius: _range(0, 10_000, open_lo=False) = 60.0
    """SUMO's vehicles this close to a controlled one enter its QP as predicted obstacles [m]; 0 ignores
    them."""
    count_edges: list[str] = []
    """A user's scenario: throughput counts vehicles entering these edges; empty: the arrivals."""
    traffic_lights: bool = True
    """Controlled vehicles stop at red and stoppable yellow signals."""
    guard: bool = True
    """Plausibility guard on taken-over vehicles' plans; a rejected plan is replaced by the fallback."""
    guard_configured: bool = False
    """The guard also checks configured `vehicles:` (off: the paper's plans exceed a car's limits briefly)."""
    guard_speed_factor: _range(1, 100, open_lo=False) = 1.2
    """Guard: a plan's next step may need at most this times `max(desired speed, min(lane limit, vType
    maxSpeed))`."""
    guard_accel: _range(0, 100) = 8.0
    """Guard: a plan's own speed gain from its first segment to its second at most this [m/s^2]."""
    guard_heading_deg: _range(0, 180) = 90.0
    """Guard: heading change per `T_s` at most this [deg]."""
    guard_road_margin: _range(0, 100, open_lo=False) = 0.5
    """Guard: the points driven before the next replanning at most this far outside the route's corridor
    [m]."""
    executed_bounds: bool | None = None
    """Bound every executed step of a taken-over vehicle: speed, acceleration, safe following, lateral
    acceleration, heading (docs/safety.md); unset: on in `controlled:` scenarios, off elsewhere."""
    executed_speed_factor: _range(1, 2, open_lo=False) = 1.05
    """Executed speed at most this times `min(lane limit, vType maxSpeed)`."""
    executed_a_lat: _range(0, 50) | None = None
    """Executed lateral acceleration bound [m/s^2]; unset: max(4, the speed profile's bound)."""
    executed_heading_deg: _range(0, 180) = 60.0
    """The executed heading's largest deviation from the route's [deg]."""
    leader_decel: Literal["decel", "emergency"] = "decel"
    """Safe following assumes a leader brakes at most at its vType's `decel` or `emergencyDecel`."""
    follow_min_gap: _range(0, 20) = 1.0
    """Bumper-to-bumper gap kept to the leader at standstill [m]."""
    recovery_after: Annotated[int, Field(ge=1, le=100_000)] = 20
    """Consecutive fallback replannings before a vehicle is re-planned along its lane (and as many again
    before a taken-over one is handed back)."""
    offroad_distance: _range(0, 100) = 2.0
    """Off the road: no lane centreline this close [m]."""
    offroad_after: Seconds = 3.0
    """A taken-over vehicle off the road this long is handed back [s]."""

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

    def for_vehicles(self, taken_over: bool) -> SimConfig:
        """These settings with the keys left unset for a kind of vehicle (:data:`BY_KIND`) set: on
        for vehicles taken over from SUMO, off for configured ``vehicles:``. The one place where
        those defaults are decided; ``zipper_change`` acts only where ``merge_gaps`` is on."""
        return self.model_copy(update={k: taken_over for k in BY_KIND if getattr(self, k) is None})

    def lateral_accel(self, network: float | None = None) -> float:
        """The speed profile's lateral acceleration bound: ``a_lat_max``, else ``network`` (the
        network's turn-speed bound, given for a user's scenario), else :data:`A_LAT_MAX`."""
        if self.a_lat_max is not None:
            return self.a_lat_max
        return network if network is not None and network > 0 else A_LAT_MAX


class VehicleConfig(_Strict):
    """A controlled vehicle of a bundled scenario. Positions are the vehicle's centre [m]."""

    id: str
    """The vehicle's id."""
    x: Coord
    """Initial centre, x [m]."""
    y: Coord
    """Initial centre, y [m]."""
    speed: _range(0, 100, open_lo=False) = 10.0
    """Initial speed [m/s]."""
    v_des: Speed | None = None
    """Desired speed [m/s]; unset: the initial speed."""
    heading_deg: _range(-360, 360, open_lo=False) | None = None
    """Initial heading [deg, counter-clockwise from +x]; unset: along its path."""
    target_lane: Annotated[int, Field(ge=0)] | None = None
    """SUMO lane index to drive on; unset: its start lane."""
    route: list[str] | None = None
    """SUMO edges; unset: straight on from the edge it starts on."""
    goal: tuple[Coord, Coord] | None = None
    """Free space: drive to this point instead (x, y) [m]."""
    length: Length | None = None
    """The vehicle's own length (its SUMO vType's too) [m]; unset: `2 planner.l`."""
    width: _range(0, 10) | None = None
    """The vehicle's own width [m]; unset: `2 planner.w`."""

    @model_validator(mode="after")
    def _one_reference(self) -> VehicleConfig:
        if self.goal is not None and (self.target_lane is not None or self.route is not None):
            raise AtKeyError("goal", "give either goal (free space) or target_lane/route, not both")
        return self


class ControlSelector(_Strict):
    """Which vehicles of a user's own SUMO scenario the planners take over when they depart."""

    vtypes: list[str] = []
    """Take over the vehicles of these vTypes (also members of a `vTypeDistribution`)."""
    id_prefix: str | None = None
    """Take over the vehicles whose id starts with this."""
    ids: list[str] = []
    """Take over these vehicles (a flow's vehicles are `FLOWID.N`)."""
    target_lane: Annotated[int, Field(ge=0)] | None = None
    """Preferred lane index where it connects (it must exist on some selected vehicle's start edge); unset:
    the vehicle's own lane."""
    v_des: Speed | None = None
    """Desired speed [m/s]; unset: the route's fastest lane limit, capped by the speed profile."""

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
    """The vType's id."""
    share: _range(0, 1e6)
    """Relative share of the background departures."""
    vClass: str = "passenger"
    """SUMO's vehicle class."""
    length: Length = 4.5
    """Length [m]."""
    width: _range(0, 10) = 1.8
    """Width [m]."""
    max_speed: Speed = 33.33
    """SUMO's maxSpeed [m/s]."""
    accel: _range(0, 50) = 2.6
    """SUMO's accel [m/s^2]."""
    decel: _range(0, 50) = 4.5
    """SUMO's decel [m/s^2]."""
    sigma: Share = 0.5
    """Krauss driver imperfection."""
    speed_dev: Share = 0.1
    """Spread of the desired speed factor."""


class TrafficConfig(_Strict):
    """Background traffic on a bundled network: SUMO flows, a share of which the planners take over.

    ``demand`` [veh/h] is per lane on the highway, per approach at the intersection. Each departure
    is a controlled vehicle (vType ``cav``, the planner's rectangle) with probability
    ``penetration``, else a background vehicle drawn from ``mix``; SUMO's seeded random numbers
    decide, so a seed gives the same departures for every planner.
    """

    demand: _range(0, 10_000)
    """Background flows [veh/h], per lane on the highway, per approach at the intersection."""
    penetration: Share = 0.2
    """Share of departures that are controlled (vType `cav`)."""
    warmup: _range(0, 1e6, open_lo=False) = 0.0
    """Metrics count from this time on [s]."""
    v_des: Speed = 30.0
    """The controlled vehicles' desired speed [m/s]."""
    mix: list[VTypeSpec] = [VTypeSpec(id="car", share=0.9),
                            VTypeSpec(id="truck", share=0.1, vClass="truck", length=12.0, width=2.5,
                                      max_speed=25.0, accel=1.3, decel=4.0)]
    """Background vTypes (see `traffic.mix[]`)."""
    turning: tuple[Weight, Weight, Weight] = (0.2, 0.6, 0.2)
    """Intersection: right, straight and left shares (not all 0)."""
    ssm: bool = True
    """SUMO's SSM device on every vehicle, for near misses."""
    ttc_threshold: _range(0, 60) = 1.5
    """A near miss is a time-to-collision below this [s]."""

    @model_validator(mode="after")
    def _some_turn(self) -> TrafficConfig:
        if sum(self.turning) <= 0:
            raise AtKeyError("turning", "the right, straight and left shares must not all be 0")
        return self


class OutputConfig(_Strict):
    plans: bool = True
    """Write `plans.csv` (every replanning's plan)."""
    trajectories: Literal["all", "controlled", "none"] = "all"
    """`trajectories.csv` rows for `all` vehicles, the `controlled` ones, or `none`."""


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
