"""Parameters of CFS-DMPC, named as in the paper (Zhou & Liu, ICRA 2021, Algorithm 1).

The single definition of every planner parameter: its default, its range and its unit.
:class:`PlannerSettings` holds those a config sets under ``planner:`` (the YAML model
:class:`~sumo_cfs.config.PlannerConfig` extends it); :class:`PlannerParams` adds the replanning
period, which a config sets as ``sim.T_r``. Both are validated once, when they are made.

Defaults reproduce the published implementation's effective cost, so results compare number for
number: ``c_o = 2``, ``c_a = 11`` on raw second differences (``x^{h+1} - 2 x^h + x^{h-1}``, not
divided by ``T_s^2``), ``c_s = 50``, ``r = 3``, ``l = 1.9``, ``w = 1``.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..yaml_input import AtKeyError

MIN_STEP = 0.001  # SUMO's smallest step length and its time resolution [s]


def finite(lo: float, hi: float, *, open_lo: bool = True) -> Any:
    """A finite float in (lo, hi] (or [lo, hi] with ``open_lo=False``)."""
    lower = {"gt": lo} if open_lo else {"ge": lo}
    return Annotated[float, Field(**lower, le=hi, allow_inf_nan=False)]


PosFloat = finite(0, 1e6)  # a positive weight or tolerance
Weight = finite(0, 1e6, open_lo=False)
Radius = finite(0, 10_000)  # a search radius [m]
Decel = finite(0, 50, open_lo=False)  # a rate that may be 0 (off) [m/s^2 or m/s]
Step = Annotated[float, Field(ge=MIN_STEP, le=2.0, allow_inf_nan=False)]  # a plan's T_s [s]
Period = Annotated[float, Field(ge=MIN_STEP, le=10.0, allow_inf_nan=False)]  # a replanning period [s]


class PlannerSettings(BaseModel):
    """The planner's parameters that a config sets under ``planner:``; units are SI throughout."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              use_attribute_docstrings=True)

    H: Annotated[int, Field(ge=3, le=200)] = 20
    """Planning horizon [steps]."""
    T_s: Step = 0.1
    """Sampling time of a plan [s]."""
    c_o: PosFloat = 2.0
    """Weight of the deviation from the reference."""
    c_a: Weight = 11.0
    """Weight of the plan's raw second differences (may be 0)."""
    c_s: PosFloat = 50.0
    """Weight of the start slack `s`, `x^1 = x^c + s`."""
    r: finite(0, 20) = 3.0
    """Radius of the ego circle kept out of the others' rectangles [m]."""
    l: finite(0, 25) = 1.9
    """Half-length of configured vehicles [m]."""
    w: finite(0, 5) = 1.0
    """Half-width of configured vehicles [m]."""
    n: Annotated[int, Field(ge=1)] = 5
    """Deadlock test window: the last `n` plan points (at most `H`)."""
    epsilon_1: finite(0, 100, open_lo=False) = 0.01
    """Deadlock test: spread of the window's distances to the reference at most this [m]."""
    epsilon_2: finite(0, 100, open_lo=False) = 0.2
    """Deadlock test: mean distance to the reference at least this [m]; also the consensus threshold."""
    deadlock_gain: finite(0, 10, open_lo=False) = 0.5
    """Speed added per lower-ranked vehicle when a deadlock is broken [x v_des]."""
    deadlock_margin: finite(0, 100, open_lo=False) = 3.0
    """A neighbour whose clearance along the plan is below this takes part in the ego's deadlock [m]."""
    deadlock_cap: bool = False
    """Breaking a deadlock raises a desired speed to no more than the larger of the original and the
    lane limit where the vehicle is; off: the paper's `deadlock_gain` alone."""
    max_cfs_iter: Annotated[int, Field(ge=1, le=100)] = 1
    """CFS iterations per replanning (the paper: 1)."""
    cfs_tol: finite(0, 10) = 1e-3
    """CFS stops iterating when the plan moves less than this [m]."""
    sensing_radius: Annotated[float, Field(gt=0, allow_inf_nan=True)] = math.inf
    """Neighbours farther than this (centre to centre) are ignored [m]; inf: none ignored."""
    max_neighbours: Annotated[int, Field(ge=1, le=64)] = 8
    """At most this many neighbours (the nearest) enter a QP."""
    update_order: Literal["sequential", "synchronous"] = "sequential"
    """`sequential` (Gauss-Seidel: each vehicle plans against the plans already broadcast in the round) or
    `synchronous` (Jacobi: against the previous round's)."""
    time_gap: finite(0, 10, open_lo=False) = 0.0
    """Each neighbour's footprint reaches back this many seconds of its planned speed, along its own plan
    and only as far as that runs within 10 deg of its heading [s]; 0: the paper."""
    ignore_behind: bool = False
    """Leave neighbours behind the vehicle's rear out of its QP (they keep clear of it)."""
    mutual_margin: bool = False
    """Also keep each neighbour's centre `r` from the ego's own rectangle (geometry `paper` only)."""
    geometry: Literal["paper", "rectangles"] = "paper"
    """Collision rows: `paper` (the ego's circle `r` outside the others' rectangles) or `rectangles` (its
    own rectangle, headed along its previous plan, `margin` from the others' by the separating-axis
    gap)."""
    margin: finite(0, 10) = 0.4
    """The gap kept between rectangles under `geometry: rectangles` [m]."""
    accel_bound: bool = False
    """Softened rows `|t_h . (x^{h+1} - 2 x^h + x^{h-1})| / T_s^2 <= a_max` on the plan's along-track
    acceleration; off: the paper's QP."""
    a_max: finite(0, 50) = 5.0
    """The acceleration rows' bound [m/s^2]."""
    accel_weight: finite(0, 1e6) = 10.0
    """The acceleration rows' slack penalty per (m/s^2)^2 and step."""
    accel_start: bool = False
    """The acceleration rows also tie the first step to the measured velocity."""
    restore_decel: Decel = 0.0
    """A restored deadlock speed ramps down at this rate [m/s^2]; 0: at once (the paper)."""
    fallback_keep_clear: bool = False
    """A fallback brakes enough (up to `a_emergency`) to stay behind the predicted neighbours; off: at
    5 m/s^2 whatever they do."""
    a_emergency: finite(0, 50) = 8.0
    """The keep-clear fallback's largest deceleration [m/s^2]."""
    solver: Literal["osqp", "daqp"] = "osqp"
    """The QP solver of `cfs-dmpc` and `mccfs`: `osqp` or `daqp` (exact active-set, dense)."""
    free_first: bool = True
    """`cfs-dmpc`: return the QP's minimiser over its start rows when it holds every row (its exact
    optimum, no solve); false: the solver every time, OSQP's plans bit for bit (the paper's six
    configs)."""
    batched: bool = False
    """`cfs-dmpc`: plan a round in layers of independent vehicles with the per-round work shared; the same
    plans."""
    gap_recovery: Decel = 0.0
    """A time gap that covers the ego grows open at this rate [m/s]; 0: the full reach at once."""
    follow_profile: bool = False
    """The reference brakes in time (at `follow_decel`) behind leaders on the path; off: the paper's
    reference."""
    follow_decel: finite(0, 50) = 3.0
    """The follow profile's deceleration [m/s^2]."""
    standstill_rows: bool = False
    """The restart around standing still asks no row for more clearance than standing has; off: the
    paper's rows in the restart too."""

    @model_validator(mode="after")
    def _n_within_horizon(self) -> PlannerSettings:
        if self.n > self.H:
            raise AtKeyError("n", f"n = {self.n} must not exceed the horizon H = {self.H}")
        return self


class PlannerParams(PlannerSettings):
    """Everything one vehicle's planner needs: the settings and the replanning period."""

    T_r: Period = 0.1
    """Replanning period [s] (a config's `sim.T_r`)."""
