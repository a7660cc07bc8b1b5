"""Load the compiled kernels (:mod:`~sumo_cfs.planning.compiled`) before anything is timed.

numba loads a cached kernel at its first call, about 2 s for all of them in a new process; a run
that timed its first replanning would report that as the planner's worst case (Table I's max
column went from 0.02 to 2.2 s). :func:`warm_up` plans three rounds of two crossing vehicles,
with each geometry, a time gap, a road corridor and a stop line, under each solver, with the free
optimum first and without (one of those rounds batched), and with ``ignore_behind`` and a finite
sensing radius under ``rectangles`` (the traffic configs' neighbour choice), so that the planners'
calls find their kernels loaded. Nothing of it is kept.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..vehicle.model import VehicleState
from .coordinator import Coordinator
from .params import PlannerParams
from .reference import Path, Route
from .solvers import SOLVERS
from .stopline import StopLine

_warm = False


def warm_up() -> None:
    """Plan a few throw-away rounds once per process (later calls return at once)."""
    global _warm
    if _warm:
        return
    _warm = True
    for geometry in ("paper", "rectangles"):
        traffic = geometry == "rectangles"
        for solver, free_first in itertools.product(SOLVERS, (True, False)):
            p = PlannerParams(H=10, T_s=0.1, T_r=0.1, geometry=geometry, solver=solver,
                              free_first=free_first, batched=not (traffic or free_first),
                              time_gap=1.0 if traffic else 0.0, ignore_behind=traffic,
                              sensing_radius=60.0 if traffic else np.inf)
            coord = Coordinator(p)
            states = {"a": VehicleState(0.0, -10.0, np.pi / 2, 5.0),
                      "b": VehicleState(-10.0, 0.0, 0.0, 5.0)}
            coord.add("a", Route(Path(np.array([[0.0, -50.0], [0.0, 50.0]])), (-1.0, 1.0)),
                      5.0, states["a"], 0.0, capacity=1)
            coord.add("b", Route(Path(np.array([[-50.0, 0.0], [50.0, 0.0]]))), 5.0, states["b"],
                      0.0, capacity=1)
            stop = {"a": StopLine(np.array([0.0, -3.0]), np.array([0.0, 1.0]))}
            for k in range(3):
                coord.round(0.1 * k, states, [], stops=stop)
