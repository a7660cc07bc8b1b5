"""Load the bridge's compiled kernels (the pursuit controller, the bicycle step, the poses written
into SUMO, the perception's prediction, the planner rows' rounding, the own distance check) before
anything is timed.

numba loads a cached kernel at its first call with each layout of its arrays (and compiles it
there the first time ever); a run would count that in its first step's bridge time. The
tracking's columns are views of one array (strided) and the tests' are contiguous: both are
loaded. Nothing of it is kept.
"""

from __future__ import annotations

import numpy as np

from ..planning.reference import Path
from ..results.metrics import Footprints, min_circle_to_rectangle
from ..results.writer import round4
from ..vehicle.compiled import sumo_poses
from ..vehicle.model import bicycle_steps
from ..vehicle.pursuit import PursuitController
from .perception import perceive
from .sumo.sumo_api import Traffic

_warm = False


def warm_up_bridge() -> None:
    """Call each kernel once per layout, once per process (later calls return at once)."""
    global _warm
    if _warm:
        return
    _warm = True
    rows = np.array([(0.0, 0.0, 0.0, 5.0), (10.0, 1.0, 0.1, 3.0)])
    plans = [np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]])] * 2
    for cols in (tuple(rows.T), tuple(np.ascontiguousarray(c) for c in rows.T)):
        a, delta = PursuitController(2.7).control_all(*cols, plans, np.zeros(2), 0.0, 0.1)
        bicycle_steps(*cols, a, delta, 0.1, 2.7)
        sumo_poses(*cols[:3], np.ones(2), np.empty(2), np.empty(2), np.empty(2))
    round4([0.5])
    min_circle_to_rectangle(Footprints(["a", "b"], rows[:, :2].copy(), rows[:, 2].copy(), np.ones(2),
                                       np.ones(2), np.ones(2, dtype=bool)))
    lane = Path(np.array([[0.0, 0.0], [50.0, 0.0], [60.0, 10.0]]))
    bg = Traffic(["b"], np.array([5.0]), np.array([1.0]), np.zeros(1), np.ones(1), ["l"],
                 np.full(1, 5.0), np.full(1, 2.0))
    perceive(bg, np.zeros((1, 2)), 50.0, lambda _: lane, 0.0, 0.1, 3)
