"""Which departed vehicles of a user's scenario the planners may take over: road motor vehicles
(:data:`sumo_cfs.scenarios.demand.DRIVABLE`) without stops in their plan (a bus serving its stops,
a delivery van parking: the planners follow the route and would drive past them)."""

from __future__ import annotations

from ..scenarios.demand import DRIVABLE
from .sumo.session import SumoSession

__all__ = ["not_drivable"]


def not_drivable(sumo: SumoSession, vid: str) -> str | None:
    """Why the departed vehicle ``vid`` stays SUMO's (``vClass=bicycle``, ``stops=2``), or None."""
    vclass = sumo.vehicle_class(vid)
    if vclass not in DRIVABLE:
        return f"vClass={vclass}"
    stops = len(sumo.stops(vid))
    return f"stops={stops}" if stops else None
