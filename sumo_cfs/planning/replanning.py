"""What one replanning carries from its setup to its finish (:class:`Setup`), and a round's check
of each new plan (:data:`Check`), shared by the planner, the coordinator and the batched round."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .geometry import Array
from .plans import PlanResult
from .stopline import StopLine

# a round's check of each new plan, before the vehicles planned after it see it (the bridge's
# guard): given the vehicle and its result, the result to keep (a replacement also set as its plan)
Check = Callable[[str, PlanResult], PlanResult]


@dataclass(slots=True)
class Setup:
    """One replanning up to its first linearisation (:meth:`VehiclePlanner.setup`): the
    reference, the neighbours' rows' geometry (``obs`` .. ``active``, per QP slot), the previous
    plan at ``t`` (``x_k``) and the own headings along it, the warm start. Not frozen: a frozen
    dataclass's ``__init__`` of 17 fields took 4 us per replanning; nothing changes one."""

    t: float
    x_c: Array
    v: float
    stop: StopLine | None
    start: float
    ids: tuple[str, ...]
    x_ref: Array
    stop_row: tuple[Array, float] | None
    obs: Array
    heading: Array
    half_l: Array
    half_w: Array
    active: Array
    x_k: Array
    own: Array | None  # only with the rectangles' rows or mutual_margin
    accel_rows: tuple[Array, float] | None
    warm_y: Array | None
