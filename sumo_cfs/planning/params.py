"""Parameters of CFS-DMPC, named as in the paper (Zhou & Liu, ICRA 2021, Algorithm 1).

Defaults reproduce the published implementation's effective cost, so results compare number for
number: ``c_o = 2``, ``c_a = 11`` on raw second differences (``x^{h+1} - 2 x^h + x^{h-1}``, not
divided by ``T_s^2``), ``c_s = 50``, ``r = 3``, ``l = 1.9``, ``w = 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class PlannerParams:
    """Everything one vehicle's planner needs; units are SI throughout.

    H          planning horizon [steps]
    T_s        sampling time of a plan: plan point h is at time t0 + (h - 1) T_s [s]
    T_r        replanning period [s]
    c_o        weight of the deviation from the reference [1/m^2]
    c_a        weight of the raw second differences of the plan [1/m^2]
    c_s        weight of the start slack s, x^1 = x^c + s [1/m^2]
    r          radius of the ego circle kept out of the others' rectangles [m]
    l, w       half-length and half-width of the others' rectangles [m]
    n          number of final plan points the deadlock test looks at
    epsilon_1  deadlock test: spread of their distances to the reference at most this [m]
    epsilon_2  deadlock test: mean distance to the reference at least this [m]
    deadlock_gain     speed added per lower-priority vehicle when a deadlock is broken [x v_des]
    deadlock_margin   a neighbour whose clearance phi along the plan is below this takes part in
                      the ego's deadlock [m]
    max_cfs_iter      CFS iterations per replanning (the paper: 1; every iterate is feasible)
    cfs_tol           stop CFS iterating when the plan moves less than this [m]
    sensing_radius    neighbours farther than this (centre to centre) are ignored [m]
    max_neighbours    QP rows are sized for this many neighbours; the nearest are kept
    update_order      ``sequential`` (Gauss-Seidel) or ``synchronous`` (Jacobi) rounds
    time_gap          each neighbour's footprint reaches back this many seconds of its planned
                      speed, so followers keep a speed-dependent gap, not only r [s]; 0: the paper
    ignore_behind     leave the neighbours behind the ego's rear (along its reference) out of its
                      QP: they keep clear of it, it need not flee them; off: the paper
    mutual_margin     also keep each neighbour's centre r away from the ego's own rectangle (a
                      second linearised row per neighbour and step), so the margin holds in both
                      directions instead of only from the ego's circle; off: the paper's QP.
                      Geometry ``paper`` only (``rectangles`` is symmetric already)
    geometry          the collision rows of a vehicle whose planner is not told otherwise:
                      ``paper`` (the ego's centre circle of radius r outside the others'
                      rectangles) or ``rectangles`` (the ego's own rectangle, headed along its
                      previous plan, at least ``margin`` from the others' by the separating-axis
                      gap, :func:`~sumo_cfs.planning.geometry.separation`)
    margin            the gap kept between rectangles under ``rectangles`` [m]
    accel_bound       an extension: softened rows ``|t_h . (x^{h+1} - 2 x^h + x^{h-1})| / T_s^2
                      <= a_max`` on the plan's along-track acceleration (``t_h`` the reference's
                      unit tangent at step h), so a plan asks no more than the low-level
                      controller can do; off: the paper's QP
    a_max             the bound [m/s^2] (the controller's 5)
    accel_weight      the rows' slack penalty per (m/s^2)^2 of excess at one step
    deadlock_cap      an extension: breaking a deadlock raises a desired speed to no more than
                      the larger of the original and the lane limit where the vehicle is (its
                      route's ``path.limits``); off: the paper's ``deadlock_gain`` alone
    restore_decel     an extension: a vehicle done breaking a deadlock ramps its desired speed
                      down to the original at this rate instead of at once [m/s^2]; 0: the paper
    fallback_keep_clear  an extension: a fallback brakes hard enough (from 5 up to
                      ``a_emergency`` m/s^2) to stay behind the neighbours' predicted footprints
                      along its path, instead of at 5 m/s^2 whatever they do; off: the 5 m/s^2
    a_emergency       the fallback's largest deceleration [m/s^2]
    batched           plan a round in layers of vehicles that do not depend on each other, with
                      the per-round work shared (``batch.py``): the same plans as one by one
    gap_recovery      an extension (``following.py``): a neighbour's ``time_gap`` reach never
                      covers the ego's current centre and grows from there at this rate along the
                      horizon [m/s], so a vehicle inserted (or cut in on) inside the time gap opens
                      it gradually instead of an infeasible QP; 0: the full reach at once
    follow_profile    an extension (``following.py``): the reference is slowed so that it can
                      brake at ``follow_decel`` [m/s^2] to the speed of every neighbour ahead on
                      its path before reaching its footprint; off: the paper's reference
    accel_start       also bound the first step against the measured velocity (a virtual point
                      ``x^0 = x^c - v T_s u_theta`` behind the start)
    standstill_rows   an extension: when the rows linearised around the previous plan are
                      infeasible, the restart around standing still asks no row for more clearance
                      than standing still has (less ``STAND_TOL``), so standing still is always a
                      solution there; off: the paper's rows in the restart too
    solver            the QP solver, ``osqp`` or ``daqp`` (:mod:`~sumo_cfs.planning.solvers`)
    free_first        the distributed QP's minimiser over its start rows alone is tried first and
                      returned when it holds every row: then it is the exact optimum, without a
                      solve (:mod:`~sumo_cfs.planning.free_optimum`; on by default); off: the
                      solver every time, OSQP's plans bit for bit
    """

    H: int = 20
    T_s: float = 0.1
    T_r: float = 0.1
    c_o: float = 2.0
    c_a: float = 11.0
    c_s: float = 50.0
    r: float = 3.0
    l: float = 1.9
    w: float = 1.0
    n: int = 5
    epsilon_1: float = 0.01
    epsilon_2: float = 0.2
    deadlock_gain: float = 0.5
    deadlock_margin: float = 3.0
    deadlock_cap: bool = False
    max_cfs_iter: int = 1
    cfs_tol: float = 1e-3
    sensing_radius: float = math.inf
    max_neighbours: int = 8
    update_order: Literal["sequential", "synchronous"] = "sequential"
    time_gap: float = 0.0
    ignore_behind: bool = False
    mutual_margin: bool = False
    geometry: Literal["paper", "rectangles"] = "paper"
    margin: float = 0.4
    accel_bound: bool = False
    a_max: float = 5.0
    accel_weight: float = 10.0
    accel_start: bool = False
    restore_decel: float = 0.0
    fallback_keep_clear: bool = False
    a_emergency: float = 8.0
    solver: Literal["osqp", "daqp"] = "osqp"
    free_first: bool = True
    batched: bool = False
    gap_recovery: float = 0.0
    follow_profile: bool = False
    follow_decel: float = 3.0
    standstill_rows: bool = False

    def __post_init__(self) -> None:
        checks = {
            "H": self.H >= 3,
            "T_s": self.T_s > 0,
            "T_r": self.T_r > 0,
            "c_o": self.c_o > 0,
            "c_a": self.c_a >= 0,
            "c_s": self.c_s > 0,
            "r": self.r > 0,
            "l": self.l > 0,
            "w": self.w > 0,
            "n": 1 <= self.n <= self.H,
            "epsilon_1": self.epsilon_1 >= 0,
            "epsilon_2": self.epsilon_2 >= 0,
            "deadlock_gain": self.deadlock_gain >= 0,
            "max_cfs_iter": self.max_cfs_iter >= 1,
            "cfs_tol": self.cfs_tol > 0,
            "sensing_radius": self.sensing_radius > 0,
            "max_neighbours": self.max_neighbours >= 1,
            "update_order": self.update_order in ("sequential", "synchronous"),
            "geometry": self.geometry in ("paper", "rectangles"),
            "margin": self.margin > 0,
            "a_max": self.a_max > 0,
            "accel_weight": self.accel_weight > 0,
            "restore_decel": self.restore_decel >= 0,
            "a_emergency": self.a_emergency > 0,
            "solver": self.solver in ("osqp", "daqp"),
            "gap_recovery": self.gap_recovery >= 0,
            "follow_decel": self.follow_decel > 0,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise ValueError(f"invalid planner parameter(s): {', '.join(bad)}")
