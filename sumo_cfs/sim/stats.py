"""The run's counters and measurements (:class:`RunStats`): what the loop counts and measures as
it steps, and what the run's ``summary.csv`` is made of."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class RunStats:
    """A run's counts, collisions, planner figures and wall times, filled in by the loop."""

    n_controlled: int = 0  # inserted plus taken over
    collided_sumo: set[tuple[str, str]] = field(default_factory=set)  # SUMO's collision pairs
    collided_own: set[tuple[str, str]] = field(default_factory=set)  # own footprint-check pairs
    min_distance: float = math.inf  # between controlled vehicles' footprints [m]
    consensus: list[bool] = field(default_factory=list)  # per round
    round_times: list[float] = field(default_factory=list)  # of the rounds [s]
    total_cost: float = 0.0
    plan_ms: list[float] = field(default_factory=list)  # per vehicle and replanning
    round_ms: list[float] = field(default_factory=list)  # per round, summed over the vehicles
    fallbacks: int = 0
    rejected: int = 0  # plans the guard replaced by their fallback
    recoveries: int = 0
    deadlocks: int = 0
    deadlocks_resolved: int = 0
    teleports: int = 0
    path_length: dict[str, float] = field(default_factory=dict)  # executed, per subject [m]
    # wall time of the stepping loop: in SUMO's simulationStep, in planning (the coordinator's
    # round), and the rest (the bridge: reading states, perception, tracking, moveToXY,
    # recording) [s]
    time_sumo: float = 0.0
    time_planning: float = 0.0
    time_loop: float = 0.0
    time_move: float = 0.0  # of the bridge's: in moveToXY, one call per vehicle [s]
    time_solver: float = 0.0  # of the planning's: the QP solvers' update + solve [s]
