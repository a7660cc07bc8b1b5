"""Vehicle model and low-level tracking (no SUMO dependency)."""

from sumo_cfs.vehicle.model import VehicleState, bicycle_step
from sumo_cfs.vehicle.pursuit import PursuitController
from sumo_cfs.vehicle.tracking import TrackingController, TrackingLimits, ideal_tracking


def make_controller(kind: str, wheelbase: float,
                    T_r: float) -> PursuitController | TrackingController:
    """The low-level controller by name: ``pursuit`` (default; aiming 2 ``T_r`` ahead) or ``path``."""
    if kind == "pursuit":
        return PursuitController(wheelbase=wheelbase, lookahead=2 * T_r)
    if kind == "path":
        return TrackingController(wheelbase=wheelbase)
    raise ValueError(f"unknown controller {kind!r} (pursuit or path)")


__all__ = [
    "PursuitController",
    "TrackingController",
    "TrackingLimits",
    "VehicleState",
    "bicycle_step",
    "ideal_tracking",
    "make_controller",
]
