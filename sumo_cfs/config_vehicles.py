"""What a config drives: its own vehicles (``vehicles:``), the vehicles taken over from a user's
scenario (``controlled:``), the bundled networks' background flows (``traffic:``) and what a run
writes (``outputs:``)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from .config_base import Coord, Length, Share, Speed, _Strict
from .planning.params import Weight
from .planning.params import finite as _range
from .yaml_input import AtKeyError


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
