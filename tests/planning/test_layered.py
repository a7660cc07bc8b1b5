"""Batched rounds (``planner.batched``): layer by layer, the one-by-one round's plans exactly."""

from dataclasses import replace

import numpy as np
import pytest

from sumo_cfs.bench import cases
from sumo_cfs.planning.layered import layers
from sumo_cfs.planning.rollout import rollout

MAKERS = {
    "crossing": lambda **kw: cases.crossing(**kw),
    "merge": lambda **kw: cases.merge(**kw),
    "platoon_sequential": lambda **kw: cases.platoon(5, update_order="sequential", **kw),
    "platoon_synchronous": lambda **kw: cases.platoon(5, **kw),
    "circle_8": lambda **kw: cases.circle_swap(8, steps=40, **kw),
    "circle_20_mutual": lambda **kw: cases.circle_swap(20, steps=40, mutual_margin=True,
                                                       max_neighbours=4, **kw),
    "traffic_40": lambda **kw: cases.traffic(40, steps=10, time_gap=0.6, ignore_behind=True,
                                             accel_bound=True, **kw),
    "traffic_30_rectangles": lambda **kw: cases.traffic(30, steps=20, geometry="rectangles",
                                                        max_neighbours=3, **kw),
}


def assert_same_rounds(a, b) -> int:
    """Every plan of every round equal to 1e-9 m (and the statuses equal); returns the count."""
    n = 0
    for ra, rb in zip(a.rounds, b.rounds, strict=True):
        assert list(ra.results) == list(rb.results)
        for vid, res in ra.results.items():
            other = rb.results[vid]
            assert res.status == other.status and res.neighbours == other.neighbours
            assert np.max(np.abs(res.plan.points - other.plan.points)) <= 1e-9
            n += 1
    return n


@pytest.mark.parametrize("name", list(MAKERS))
def test_batched_round_equals_the_one_by_one_round(name):
    runs = []
    for batched in (False, True):
        case = MAKERS[name](batched=batched)
        runs.append(rollout(case.coordinator, case.states, case.steps, tracking=case.tracking))
    assert assert_same_rounds(*runs) > 0


def test_layers_follow_the_priority_order():
    # order 0, 1, 2, 3; 1 sees 0, 2 sees nobody, 3 sees 1 and 2; 0 sees 2 (lower priority)
    neighbours = [np.array([2]), np.array([0]), np.array([], dtype=int), np.array([1, 2])]
    assert layers([0, 1, 2, 3], neighbours) == [[0, 2], [1], [3]]
    # 0 has 3 as a neighbour: 3 must not plan before 0, though it sees nobody planned earlier
    assert layers([0, 1, 2, 3], [np.array([3]), np.array([0]), np.array([1]),
                                 np.array([], dtype=int)]) == [[0, 3], [1], [2]]


def test_traffic_round_has_several_vehicles_per_layer():
    """With a sensing radius most vehicles of the scaling case share a layer."""
    case = cases.traffic(50, batched=True)
    from sumo_cfs.planning.layered import Table, choose_neighbours

    coord = case.coordinator
    snapshot = [coord._as_obstacle(v, case.states) for v in coord.planners]
    table = Table(0.0, snapshot, coord.p)
    neighbours = choose_neighbours(table, list(coord.planners.values()), coord.p)
    row = {v: k for k, v in enumerate(coord.planners)}
    groups = layers([row[v] for v in coord.sweep_order()], neighbours)
    assert sum(map(len, groups)) == 50 and len(groups) < 25


@pytest.mark.parametrize("batched", [False, True])
def test_a_rounds_check_replaces_a_plan_before_the_later_vehicles_plan_against_it(batched):
    """The bridge's guard as the round's ``check``: vehicle 2 (in front, planned first) is made to
    stand; vehicle 1 behind it in the same lane, planned later in the same round, stops behind it
    rather than following 2's rejected plan (10 m/s ahead)."""
    from sumo_cfs.planning.plans import Plan

    ends = {}
    for checked in (False, True):
        case = cases.merge(batched=batched)
        coord, p = case.coordinator, case.coordinator.p
        stand = Plan(np.repeat(case.states["2"].position[None], p.H, axis=0), 0.0, p.T_s)

        def check(vid, res, coord=coord, stand=stand):
            if vid != "2":
                return res
            coord.planners[vid].plan = stand
            return replace(res, plan=stand, fallback=True)

        rnd = coord.round(0.0, case.states, check=check if checked else None)
        ends[checked] = rnd.results["1"].plan.points[-1, 0]
        assert rnd.results["2"].fallback == checked
    assert ends[False] > 10.0  # following 2's plan
    assert ends[True] < 6.0 - 2.5 + 1e-3  # its circle r = 2.5 behind 2's standing centre


@pytest.mark.parametrize("ignore_behind", [False, True])
@pytest.mark.parametrize("spacing", [25.0, 8.0])
def test_neighbour_rows_are_each_planners_own_choice(ignore_behind, spacing):
    """The round's neighbour choice for all vehicles at once (which the one-by-one round uses too)
    against each planner's ``select_neighbours``: the same neighbours in the same order, with ties
    at the K-th distance (vehicles on a regular grid) and external obstacles beside them."""
    from sumo_cfs.planning.layered import neighbour_rows
    from sumo_cfs.planning.plans import Obstacle

    case = cases.traffic(30, ignore_behind=ignore_behind, max_neighbours=3, sensing_radius=40.0)
    coord = case.coordinator
    states = {v: replace(st, x=spacing * (k // 3), y=4.0 * (k % 3 - 1))
              for k, (v, st) in enumerate(case.states.items())}
    snapshot = [coord._as_obstacle(v, states) for v in coord.planners]
    external = [Obstacle(f"bg{k}", o.plan, o.position + [spacing / 2, 2.0], 0.0)
                for k, o in enumerate(snapshot[:10])]
    everyone = snapshot + external
    rows = neighbour_rows(np.array([o.position for o in everyone]), [o.id for o in everyone],
                          list(coord.planners.values()), coord.p)
    chosen = 0
    for (vid, pl), cols in zip(coord.planners.items(), rows, strict=True):
        others = [o for o in everyone if o.id != vid]
        own = [o.id for o in pl.select_neighbours(np.asarray(states[vid].position), others)]
        assert [everyone[c].id for c in cols] == own
        chosen += len(own)
    assert chosen > 30
