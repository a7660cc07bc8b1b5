"""Vehicle model and low-level tracking (no SUMO dependency)."""

from sumo_cfs.vehicle.model import VehicleState, bicycle_step
from sumo_cfs.vehicle.tracking import TrackingController, TrackingLimits, ideal_tracking

__all__ = [
    "TrackingController",
    "TrackingLimits",
    "VehicleState",
    "bicycle_step",
    "ideal_tracking",
]
