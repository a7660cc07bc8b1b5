"""The fleet's columns kept across the loop's passes: the states as columns while they are the
tracking's own objects, the path lengths across a fleet that changes, the sizes until a change."""

import math

import numpy as np

from sumo_cfs.sim.fleet import Fleet
from sumo_cfs.vehicle.model import VehicleState


def test_state_columns_are_the_trackings_while_the_states_are_its_own():
    fleet = Fleet([], "paper")
    fleet.states = {"a": VehicleState(1.0, 2.0, 0.5, 3.0), "b": VehicleState(4.0, 5.0, 0.0, 6.0)}
    ids, x, y, theta, v = fleet.state_columns()
    assert ids == ["a", "b"] and x.tolist() == [1.0, 4.0] and v.tolist() == [3.0, 6.0]
    kept = (np.array([9.0, 9.0]), np.array([8.0, 8.0]), np.array([0.0, 0.0]), np.array([1.0, 1.0]))
    fleet.columns = (ids, list(fleet.states.values()), *kept)  # as the tracking leaves them
    assert all(c is k for c, k in zip(fleet.state_columns()[1:], kept, strict=True))
    fleet.states = {"a": VehicleState(7.0, 2.0, 0.5, 3.0), "b": fleet.states["b"]}  # a new state
    assert fleet.state_columns()[1].tolist() == [7.0, 4.0]


def test_path_lengths_go_on_from_a_vehicles_last_record_when_the_fleet_changes():
    fleet, pl = Fleet([], "paper"), {}

    def record(ids, xy):
        fleet.add_path_lengths(ids, np.array([p[0] for p in xy]), np.array([p[1] for p in xy]), pl)

    record(["a", "b"], [(0.0, 0.0), (0.0, 0.0)])
    record(["a", "b"], [(3.0, 4.0), (0.0, 1.0)])
    assert pl == {"a": 5.0, "b": 1.0}
    record(["a"], [(3.0, 5.0)])  # b is not recorded now
    record(["a", "b"], [(3.0, 6.0), (0.0, 3.0)])  # b from where it was last recorded
    assert pl == {"a": 7.0, "b": 3.0}
    record(["c"], [(1.0, 1.0)])  # a new vehicle starts at nought
    assert math.isclose(pl.get("c", 0.0), 0.0)


def test_half_sizes_are_kept_for_the_same_vehicles_until_the_fleet_changes():
    fleet = Fleet([], "paper")
    fleet.size = {"a": (2.0, 1.0), "b": (3.0, 1.5)}
    hl, hw = fleet.half_sizes(["a", "b"])
    assert hl.tolist() == [2.0, 3.0] and hw.tolist() == [1.0, 1.5]
    fleet.size["a"] = (5.0, 2.0)
    assert fleet.half_sizes(["a", "b"])[0].tolist() == [2.0, 3.0]  # the same vehicles' kept
    assert fleet.half_sizes(["a"])[0].tolist() == [5.0]  # other vehicles: read anew
    fleet.half_sizes(["a", "b"])
    fleet.changed()  # a take-over, a removal: the sizes are read anew
    assert fleet.half_sizes(["a", "b"])[0].tolist() == [5.0, 3.0]
