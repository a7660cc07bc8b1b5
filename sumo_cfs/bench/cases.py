"""Planning cases without SUMO: the canonical platoon, the paper's interacting scenarios, scaling.

Shared by ``sumo_cfs bench planner`` and the planning tests, so both exercise the same setups.
Vehicle ids follow the paper's numbering where it has one. ``centralized=True`` plans a case with
the centralized baseline MCCFS (:class:`~sumo_cfs.planning.mccfs.CentralizedCoordinator`) instead
of CFS-DMPC, from the same vehicles and parameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..planning.coordinator import Coordinator
from ..planning.mccfs import CentralizedCoordinator
from ..planning.params import PlannerParams
from ..planning.reference import Path, Route
from ..vehicle.model import VehicleState

ROAD = (-100.0, 10_000.0)  # x-extent of the straight highway paths [m]


@dataclass
class Case:
    name: str
    coordinator: Coordinator | CentralizedCoordinator
    states: dict[str, VehicleState]
    steps: int
    tracking: Literal["ideal", "controller"] = "ideal"


def lane(y: float, bounds: tuple[float, float] | None = None) -> Route:
    """A straight highway lane centreline at ``y`` in +x, optionally with a road corridor."""
    return Route(Path(np.array([[ROAD[0], y], [ROAD[1], y]])), lateral_bounds=bounds)


def _case(name: str, p: PlannerParams, vehicles: list[tuple[str, float, float, float, Route, float]],
          steps: int, centralized: bool = False) -> Case:
    """``vehicles``: (id, x, y, heading, route, v_des); all start at their desired speed."""
    coord = CentralizedCoordinator(p) if centralized else Coordinator(p)
    states = {}
    for vid, x, y, th, route, v in vehicles:
        states[vid] = VehicleState(x, y, th, v)
        coord.add(vid, route, v, states[vid], 0.0, capacity=len(vehicles) - 1)
    return Case(name, coord, states, steps)


def platoon(N: int, steps: int = 30, centralized: bool = False, **kw) -> Case:
    """Canonical platoon: vehicle i at x = 6i, y = -4 (even i) or +4 (odd i), 20 m/s, forming on
    y = 0; H = 20, T_s = T_r = 0.1 s, synchronous update, ideal tracking."""
    p = PlannerParams(**{"H": 20, "T_s": 0.1, "T_r": 0.1, "update_order": "synchronous", **kw})
    veh = [(str(i), 6.0 * i, -4.0 if i % 2 == 0 else 4.0, 0.0, lane(0.0), 20.0) for i in range(N)]
    return _case(f"platoon N={N}", p, veh, steps, centralized)


def crossing(steps: int = 40, centralized: bool = False, **kw) -> Case:
    """The paper's crossing: vehicle 1 from (0, -4) to y = +4, vehicle 2 from (0, 4) to y = -4."""
    p = PlannerParams(**{"H": 20, "T_s": 0.1, "T_r": 0.1, "n": 5, "epsilon_1": 0.01,
                         "epsilon_2": 0.2, **kw})
    veh = [("1", 0.0, -4.0, 0.0, lane(4.0), 10.0), ("2", 0.0, 4.0, 0.0, lane(-4.0), 10.0)]
    return _case("crossing", p, veh, steps, centralized)


def merge(steps: int = 40, centralized: bool = False, **kw) -> Case:
    """The paper's merge: 1 and 2 on y = 0 at x = 0, 6; 3 and 4 on y = +4 at x = 0, 6, merging."""
    p = PlannerParams(H=25, T_s=0.1, T_r=0.1, n=5, epsilon_1=0.01, epsilon_2=0.2, **kw)
    veh = [("1", 0.0, 0.0, 0.0, lane(0.0), 10.0), ("2", 6.0, 0.0, 0.0, lane(0.0), 10.0),
           ("3", 0.0, 4.0, 0.0, lane(0.0), 10.0), ("4", 6.0, 4.0, 0.0, lane(0.0), 10.0)]
    return _case("merge", p, veh, steps, centralized)


def circle_swap(N: int, radius: float = 20.0, steps: int = 80, centralized: bool = False,
                **kw) -> Case:
    """N vehicles evenly on a circle, each driving to its antipode at 10 m/s in free space."""
    p = PlannerParams(H=10, T_s=0.1, T_r=0.1, **kw)
    veh = []
    for i in range(N):
        a = 2 * np.pi * i / N
        start = radius * np.array([np.cos(a), np.sin(a)])
        route = Route(Path(np.array([start, -start]), extend=False))
        veh.append((str(i + 1), *start, a + np.pi, route, 10.0))
    return _case(f"circle swap N={N}", p, veh, steps, centralized)


def traffic(N: int, steps: int = 30, seed: int = 0, sensing_radius: float = 30.0,
            centralized: bool = False, **kw) -> Case:
    """N vehicles on a long 3-lane road, 25 m apart per lane, at 18-26 m/s, a third of them changing
    lane: the scaling case, with the sensing radius on so each plans against its neighbours only."""
    rng = np.random.default_rng(seed)
    p = PlannerParams(H=20, T_s=0.1, T_r=0.1, sensing_radius=sensing_radius, **kw)
    veh = []
    for i in range(N):
        y = (-4.0, 0.0, 4.0)[i % 3]
        target = y if rng.random() > 1 / 3 else float(rng.choice([c for c in (-4.0, 0.0, 4.0)
                                                                  if abs(c - y) == 4.0]))
        veh.append((str(i), 25.0 * (i // 3) + 8.0 * (i % 3), y, 0.0, lane(target, (-5.0 - target,
                                                                                  5.0 - target)),
                    float(rng.uniform(18, 26))))
    case = _case(f"traffic N={N}", p, veh, steps, centralized)
    return case
