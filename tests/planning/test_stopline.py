"""The stop-line row: a half-plane on the plan, its reference cap and the fallback that honours it."""

import numpy as np
import pytest

from sumo_cfs.bench.cases import lane
from sumo_cfs.planning.cfs_dmpc import VehiclePlanner
from sumo_cfs.planning.fallback import A_BRAKE, fallback_plan, straight_plan
from sumo_cfs.planning.params import PlannerParams
from sumo_cfs.planning.plans import Obstacle, Plan
from sumo_cfs.planning.stopline import B_COMFORT, StopLine, can_stop, cap_reference

P = PlannerParams(H=20)
LINE = StopLine(np.array([30.0, 0.0]), np.array([1.0, 0.0]))  # centre stops at x <= 29.5


def _planner() -> VehiclePlanner:
    init = straight_plan(np.zeros(2), 0.0, 10.0, 0.0, P.T_s, P.H)
    return VehiclePlanner("ego", P, lane(0.0), 10.0, init, capacity=1)


def _neighbour(t: float) -> Obstacle:
    """A vehicle 2.5 m to the left at 8 m/s, close enough for its rows to be active."""
    x0 = np.array([5.0 + 8.0 * t, 2.5])
    return Obstacle("n", straight_plan(x0, 0.0, 8.0, t, P.T_s, P.H), x0, 0.0)


def _drive(planner: VehiclePlanner, stop: StopLine | None, rounds: int) -> list[np.ndarray]:
    """Replan ``rounds`` times under ideal tracking from x = 0 at 10 m/s beside a neighbour."""
    x, v, plans = np.zeros(2), 10.0, []
    for k in range(rounds):
        t = k * P.T_r
        res = planner.replan(t, x, v, [_neighbour(t)], stop=stop)
        assert not res.fallback
        plans.append(res.plan.points)
        nxt = res.plan.points[1]
        v, x = float(np.hypot(*(nxt - x))) / P.T_s, nxt
    return plans


def test_the_plan_stops_before_the_line_and_stays_there():
    plans = _drive(_planner(), LINE, 60)
    bound = 30.0 - LINE.margin
    assert max(p[:, 0].max() for p in plans) <= bound + 1e-4  # OSQP eps_abs
    last = plans[-1]
    assert last[0, 0] > bound - 0.5  # it got there (it did not stop far short)
    assert np.ptp(last[:, 0]) < 0.05  # and stands


def test_an_inactive_row_changes_nothing():
    """A vehicle never given a stop line has no stop rows at all (its QP is the paper's, bit for
    bit). Once built, inactive rows (infinite bounds) still sit in OSQP's KKT matrix with OSQP's
    minimum rho, which moves the plan by round-off only."""
    assert not _planner()._qp.stop
    free = _drive(_planner(), None, 15)
    with_rows = _planner()
    with_rows._stop_rows = True  # what the first stop line does: the rows exist from then on
    with_rows._qp = with_rows._build_qp()
    assert with_rows._qp.m == _planner()._qp.m + P.H
    inactive = _drive(with_rows, None, 15)
    assert any(np.ptp(p[:, 1]) > 0.01 for p in free)  # the neighbour's rows shaped the plans
    for a, b in zip(free, inactive, strict=True):
        assert np.max(np.abs(a - b)) < 1e-9


def test_the_reference_is_capped_by_the_stop_profile_and_never_crosses():
    x_ref = np.stack([np.linspace(0.0, 19 * 1.5, 20), np.zeros(20)], axis=1)  # 15 m/s
    capped = cap_reference(x_ref, StopLine(np.array([10.5, 0.0]), np.array([1.0, 0.0])), 0.1)
    assert capped[:, 0].max() <= 10.0 + 1e-9
    v = np.diff(capped[:, 0]) / 0.1
    d = 10.0 - capped[:-1, 0]
    assert np.all(v <= np.sqrt(2 * B_COMFORT * d) + 1e-9)
    far = cap_reference(x_ref, StopLine(np.array([500.0, 0.0]), np.array([1.0, 0.0])), 0.1)
    assert np.array_equal(far, x_ref)  # far from the line the cap does nothing


@pytest.mark.parametrize("v", [5.0, 14.0])
def test_the_fallback_brakes_to_the_line_not_through_it(v):
    prev = Plan(np.stack([np.linspace(0.0, 19 * v * 0.1, 20), np.zeros(20)], axis=1), 0.0, 0.1)
    line = StopLine(np.array([8.0, 0.0]), np.array([1.0, 0.0]))
    plain = fallback_plan(prev, 0.0, 20, np.zeros(2), v)
    held = fallback_plan(prev, 0.0, 20, np.zeros(2), v, stop=line)
    assert held.points[:, 0].max() <= 7.5 + 1e-6
    if v**2 / (2 * A_BRAKE) > 7.5:
        assert plain.points[:, 0].max() > 7.5  # without the line it would have braked through
    assert np.all(np.diff(held.points[:, 0]) >= -1e-9)  # never backwards


def test_can_stop():
    assert can_stop(10.0, 10.0**2 / 6.0, 3.0) and not can_stop(10.0, 10.0**2 / 6.0 - 0.1, 3.0)
    assert can_stop(0.0, 0.0, 3.0) and not can_stop(1.0, 0.0, 5.0)
