"""The ``sim`` section of a config: the simulation, tracking, the extensions that act in the
bridge (gap acceptance, speed profile, guard, executed bounds, recovery) and their defaults."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from .config_base import MAX_SEED, MAX_STEPS, Seconds, _Strict
from .planning.params import MIN_STEP, Period, Radius
from .planning.params import finite as _range
from .yaml_input import AtKeyError

A_LAT_MAX = 3.0  # [m/s^2] sim.a_lat_max's default where the network's bound does not apply
A_LAT_FLOOR = 4.0  # [m/s^2] sim.executed_a_lat's default is at least this
BY_KIND = ("reverse_keeps_heading", "avoid_lane_drops", "merge_gaps", "zipper_change",
           "speed_profile", "take_over_wait")  # sim keys whose unset default depends on the kind of vehicle
# sim keys whose unset default is on in controlled: scenarios (merge_stopping: wherever
# executed_bounds is)
BY_SCENARIO = ("executed_bounds", "merge_stopping", "sumo_bodies", "grade_separation")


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
    take_over_wait: bool | None = None
    """A selected vehicle that departs where it can stop at none of the merge's hold points before a lane
    change it must make stays SUMO's until it is on a lane that leads on, then it is taken over (with
    `merge_gaps`); unset: on for taken-over vehicles (the only ones it acts on)."""
    merge_headway: Seconds = 1.0
    """The gap acceptance's time headway to the new leader and follower [s]."""
    merge_min_gap: _range(0, 100) = 2.5
    """The gap acceptance's bumper-to-bumper gap at standstill (SUMO's minGap) [m]."""
    merge_stopping: bool | None = None
    """The gap acceptance also needs the safe-following gap of the executed bounds for the new follower
    and behind the new leader, at each one's vType `decel` (docs/safety.md); unset: on wherever
    `executed_bounds` is."""
    speed_profile: bool | None = None
    """Desired speed capped by lane limits, curvature and braking ahead; unset: on for taken-over vehicles,
    off for `vehicles:`."""
    a_lat_max: _range(0, 50) | None = None
    """The speed profile's lateral acceleration bound [m/s^2]; unset: 3, or for vehicles taken over in a
    user's scenario the network's own turn-speed bound (`limitTurnSpeed`, 5.5 by netconvert's default)
    where it is lower."""
    decel_comfort: _range(0, 50) = 2.0
    """The speed profile's deceleration towards slower sections [m/s^2]."""
    sumo_bodies: bool | None = None
    """The own footprint check places SUMO's vehicles from the path their front drove (the back one
    length back along it), not as a full-length rectangle behind the front: a long vehicle's body in a
    turn; unset: on in `controlled:` scenarios, off elsewhere."""
    grade_separation: bool | None = None
    """Vehicles on roads that cross without a junction (a bridge, a tunnel: the shortest way along the
    roads between their lanes is longer than twice their distance plus 20 m) do not see each other:
    not in the taken-over vehicles' plans, not as a leader, not in the own footprint check; unset: on
    in `controlled:` scenarios, off elsewhere."""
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
    guard_from_plan_start: bool = False
    """Guard: a bounded car's next step is measured from its plan's first point when that lies within
    `offroad_distance` of the car (after a polyline's kink); off by default (docs/recovery.md)."""
    executed_bounds: bool | None = None
    """Bound every executed step of a taken-over vehicle: speed, acceleration, safe following, lateral
    acceleration, heading (docs/safety.md); unset: on in `controlled:` scenarios, off elsewhere."""
    executed_speed_factor: _range(1, 2, open_lo=False) = 1.05
    """Executed speed at most this times `min(lane limit, vType maxSpeed)`."""
    executed_a_lat: _range(0, 50) | None = None
    """Executed lateral acceleration bound [m/s^2]; unset: max(4, `a_lat_max`), 4 while that is unset."""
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
        """The speed profile's lateral acceleration bound: ``a_lat_max``, else :data:`A_LAT_MAX`,
        or ``network`` (the network's turn-speed bound, given for a user's scenario) if lower."""
        if self.a_lat_max is not None:
            return self.a_lat_max
        return min(network, A_LAT_MAX) if network is not None and network > 0 else A_LAT_MAX

    def executed_lateral_accel(self) -> float:
        """The executed steps' lateral acceleration bound: ``executed_a_lat``, else the larger of
        :data:`A_LAT_FLOOR` and the speed profile's bound without a network's (a network's bound
        only lowers the profile's, never below the floor's reach)."""
        if self.executed_a_lat is not None:
            return self.executed_a_lat
        return max(A_LAT_FLOOR, self.lateral_accel())
