"""Closed-loop runs of the coordinator without SUMO: for tests, benchmarks and the paper's tables.

``ideal`` tracking moves each vehicle to its plan at the next replanning time (the paper's
unstructured-road and intersection runs); ``controller`` steps the kinematic bicycle model under the
low-level tracking controller every ``T_r``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

from ..vehicle import make_controller
from ..vehicle.model import VehicleState, bicycle_step
from ..vehicle.tracking import ideal_tracking
from .coordinator import Coordinator, RoundResult

WHEELBASE = 2.7  # [m], of the vehicles driven by the tracking controller


@dataclass
class Rollout:
    """States and round results of a closed-loop run; ``states[k]`` is the state before round k."""

    rounds: list[RoundResult] = field(default_factory=list)
    states: list[dict[str, VehicleState]] = field(default_factory=list)
    round_seconds: list[float] = field(default_factory=list)  # wall time of each whole round


def rollout(coord: Coordinator, states: dict[str, VehicleState], steps: int, t0: float = 0.0,
            tracking: Literal["ideal", "controller"] = "ideal",
            controller: str = "pursuit") -> Rollout:
    """Run ``steps`` replanning rounds of ``T_r`` each from ``states`` at time ``t0``."""
    p = coord.p
    ctrl = make_controller(controller, WHEELBASE, p.T_r)
    out = Rollout()
    t = t0
    for _ in range(steps):
        out.states.append(states)
        start = time.perf_counter()
        rnd = coord.round(t, states)
        out.round_seconds.append(time.perf_counter() - start)
        out.rounds.append(rnd)
        nxt = {}
        for vid, res in rnd.results.items():
            st = states[vid]
            if tracking == "ideal":
                nxt[vid] = ideal_tracking(res.plan.points, res.plan.t0, t + p.T_r, p.T_s, st.theta)
            else:
                a, delta = ctrl.control(st, res.plan.points, res.plan.t0, t, p.T_s)
                nxt[vid] = bicycle_step(st, a, delta, p.T_r, WHEELBASE)
        states = nxt
        t += p.T_r
    out.states.append(states)
    return out
