"""The controlled vehicles (:class:`Fleet`): their specs, states, sizes and commands, who is
taken over from SUMO and who left control, and their states as columns for the loop's passes
over all of them (:mod:`sumo_cfs.sim.loop`)."""

from __future__ import annotations

import itertools
import math
import operator

import numpy as np

from ..planning.coordinator import RoundPlanner
from ..planning.plans import Plan
from ..scenarios.routes import ControlledSpec
from ..vehicle.model import VehicleState


class Fleet:
    """The controlled vehicles of one run, owned here and shared by the loop's collaborators."""

    def __init__(self, specs: list[ControlledSpec], geometry: str) -> None:
        self.spec = {s.id: s for s in specs}
        self.geometry = geometry  # the collision geometry of the taken-over vehicles
        self.states: dict[str, VehicleState] = {}
        self.size: dict[str, tuple[float, float]] = {}  # half-length, half-width per subject [m]
        self.commands: dict[str, tuple[float, float]] = {}
        self.taken_over: set[str] = set()
        self.ever_taken_over: set[str] = set()
        self.handed_back: set[str] = set()
        self.own_max_speed: dict[str, float] = {}  # taken-over vehicles' vType maxSpeed [m/s]
        self.arrived: list[str] = []  # left control: removed at their goal, released, handed back
        # the vehicles' positions at their last record: those of the last record's vehicles in
        # _last_rec (ids, x, y), the older ones in _last_pos
        self._last_pos: dict[str, tuple[float, float]] = {}
        self._last_rec: tuple[list[str], np.ndarray, np.ndarray] | None = None
        self.size_columns: tuple[list[str], np.ndarray, np.ndarray] | None = None  # of half_sizes
        self.command_columns: tuple[list[str], list[float], list[float]] | None = None  # tracking's
        self.end_columns: tuple[list[str], list, list[float]] | None = None  # of the release
        self.columns: tuple | None = None  # ids, states, x, y, theta, v of the controlled

    def changed(self) -> None:
        """The vehicles changed: the columns kept for the same vehicles are made anew."""
        self.columns = self.size_columns = self.end_columns = self.command_columns = None

    def replan(self, coord: RoundPlanner, vid: str, spec: ControlledSpec, st: VehicleState,
               t: float, initial_plan: Plan | None = None) -> None:
        """A fresh planner for ``vid`` along ``spec``'s route from ``st`` (a recovery, a user's new
        route), with the collision geometry it was first added with."""
        coord.remove(vid)
        geometry = self.geometry if vid in self.taken_over else None
        coord.add(vid, spec.route, spec.v_des, st, t, initial_plan=initial_plan,
                       capacity=max(1, len(self.states) - 1), size=self.size[vid],
                       geometry=geometry)

    def columns_of(self, ids: list[str], sts: list[VehicleState]) -> tuple[np.ndarray, ...]:
        """The x, y, theta, v columns of the states ``sts`` of ``ids``: those the last tracking
        made while they are still its states (the same objects), or else read from them."""
        c = self.columns
        if c is not None and c[0] == ids and all(map(operator.is_, c[1], sts)):
            return c[2:]
        return tuple(np.array([(st.x, st.y, st.theta, st.v) for st in sts], dtype=float)
                     .reshape(-1, 4).T)

    def state_columns(self) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The controlled vehicles' ids and x, y, theta, v columns: those the tracking made while
        the states are still the ones it made (the same objects), or else read from the states."""
        ids, sts = list(self.states), list(self.states.values())
        cols = self.columns_of(ids, sts)
        self.columns = (ids, sts, *cols)
        return ids, *cols

    def add_path_lengths(self, ids: list[str], x: np.ndarray, y: np.ndarray,
                         pl: dict[str, float]) -> None:
        """Add each vehicle's move since its last record to its path length: for the same vehicles
        as the last record's (every step but those in which the fleet changed) in one pass, else
        one by one from the last position of each (the last record's kept in ``_last_pos`` then);
        ``pl``: the path lengths by vehicle."""
        last = self._last_rec
        self._last_rec = (ids, x.copy(), y.copy())
        if last is not None and last[0] == ids:
            d = map(math.hypot, (x - last[1]).tolist(), (y - last[2]).tolist())
            pl.update(zip(ids, map(operator.add, map(pl.get, ids, itertools.repeat(0.0)), d),
                          strict=True))
            return
        if last is not None:
            self._last_pos.update(zip(last[0], zip(last[1].tolist(), last[2].tolist(), strict=True),
                                      strict=True))
        for vid, xi, yi in zip(ids, x.tolist(), y.tolist(), strict=True):
            q = self._last_pos.get(vid)
            if q is not None:
                pl[vid] = pl.get(vid, 0.0) + math.hypot(xi - q[0], yi - q[1])

    def half_sizes(self, ids: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """The half-lengths and half-widths of the controlled ``ids``: those of the last call for
        the same vehicles (a take-over starts anew: a vehicle's size is set there)."""
        last = self.size_columns
        if last is None or last[0] != ids:
            size = [self.size[vid] for vid in ids]
            last = self.size_columns = (ids, np.array([h[0] for h in size], dtype=float),
                                  np.array([h[1] for h in size], dtype=float))
        return last[1], last[2]
