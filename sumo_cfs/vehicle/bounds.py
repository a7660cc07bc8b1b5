"""Executed-step bounds: what one step of a controlled car may do, whatever its plan says.

Pure functions (no SUMO): the bridge (:mod:`sumo_cfs.sim.executed`) applies them to every step of
a taken-over vehicle before it is written into SUMO. A step is the constant acceleration ``a`` and
curvature ``kappa`` of the kinematic bicycle over ``tau``; its longitudinal motion is exact:
``v1 = max(v + a tau, 0)`` and the distance ``tau (v + v1) / 2`` (or ``v^2 / (2|a|)`` when it stops
inside the step). Bounds, in this order:

* speed at the step's end at most ``v_max`` (the lane limits ahead, ramped at ``decel``);
* safe following: after the step the ego can still stop behind its leader (the nearest vehicle
  ahead on its path) whatever the leader does, as long as the leader brakes at no more than its
  ``b_leader``: the step's progress fits in the gap plus the leader's least progress in one step,
  and the progress plus the ego's stopping distance at ``b = min(decel, b_leader)`` fits in the gap
  plus the leader's least stopping distance (:func:`safe_accel`; docs/safety.md has the proof that
  braking at ``b`` keeps both at every later step once they hold at one);
* acceleration within ``[-decel, accel]``; below ``-decel`` (down to ``-emergency``) only when the
  safe-following condition cannot be kept otherwise (a cut-in): an emergency brake;
* lateral acceleration ``max(v, v1)^2 |kappa|`` at most ``a_lat``, and the steering's own limit;
* heading at the step's end within ``heading_dev`` of the route's direction (or no further from it
  than it is now), so a car never turns round; a standing car (below ``STANDING``) starts along
  its lane: its first step turns only towards the route's direction; it never reverses (``v1 >= 0``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["STANDING", "Dynamics", "StepBounds", "Step", "euler_stop_distance", "safe_accel", "stop_reserve",
           "travel", "bound_step", "accepts"]

_TOL = 1e-9
_GAP_TOL = 1e-6  # [m]: a gap shortfall this small is rounding, not a cut-in
STANDING = 0.1  # [m/s] a car slower than this is standing (SUMO's halting speed)


@dataclass(frozen=True)
class Dynamics:
    """A vType's longitudinal limits: ``accel``, ``decel``, ``emergency`` [m/s^2] (all > 0) and
    ``max_speed`` [m/s]."""

    accel: float
    decel: float
    emergency: float
    max_speed: float


@dataclass(frozen=True)
class StepBounds:
    """The bounds of one step of one vehicle (see the module docstring)."""

    dyn: Dynamics
    v_max: float  # [m/s] speed at the step's end
    gap: float  # [m] bumper to bumper to the leader along the path (inf: no leader)
    v_leader: float  # [m/s] its speed along the path
    b_leader: float  # [m/s^2] the largest deceleration it is assumed to brake at
    a_lat: float  # [m/s^2]
    heading_ref: float  # [rad] the route's direction
    heading_dev: float  # [rad]
    kappa_max: float  # [1/m] the steering's limit, tan(delta_max) / wheelbase


@dataclass(frozen=True)
class Step:
    """A bounded step: acceleration, curvature, speed at its end, the distance it covers, and
    whether it brakes beyond ``decel`` (an emergency brake) or any bound cut the command."""

    a: float
    kappa: float
    v1: float
    distance: float
    emergency: bool
    cut: bool


def euler_stop_distance(v: float, b: float, tau: float) -> float:
    """The shortest distance a vehicle at ``v`` covers until it stands when each step of ``tau``
    lowers its speed by at most ``b tau`` and it moves by at least its new speed times ``tau`` (SUMO's
    Euler update; the ballistic one and the bicycle's exact one move further):
    ``tau sum_j max(v - j b tau, 0)``."""
    if v <= 0.0:
        return 0.0
    m = math.floor(v / (b * tau))
    return tau * (m * v - b * tau * m * (m + 1) / 2.0)


def travel(v: float, a: float, tau: float) -> tuple[float, float]:
    """Speed at the end of a step of constant ``a`` from ``v`` and the distance covered (a car
    that stops inside the step stays stopped)."""
    v1 = v + a * tau
    if v1 >= 0.0:
        return v1, tau * (v + v1) / 2.0
    return 0.0, (v * v / (-2.0 * a) if a < 0.0 else 0.0)


def stop_reserve(v: float, b: float, tau: float) -> float:
    """What the ego keeps free for stopping from ``v`` at ``b``: ``tau v / 2 + v^2 / (2 b) + b tau^2
    / 8``, at least its own (exact) stopping distance plus a step at ``v`` under SUMO's Euler update
    (docs/safety.md)."""
    return tau * v / 2.0 + v * v / (2.0 * b) + b * tau * tau / 8.0


def _accel_within(room: float, v: float, tau: float) -> float:
    """The largest constant acceleration whose step from ``v`` covers at most ``room`` [m]."""
    if room >= tau * v / 2.0:
        return 2.0 * (room - tau * v) / (tau * tau)
    if room > 0.0:  # stop inside the step: v^2 / (2 |a|) = room
        return -v * v / (2.0 * room)
    return 0.0 if v <= 0.0 else -math.inf


def safe_accel(gap: float, v_leader: float, b_leader: float, v: float, decel: float,
               tau: float) -> float:
    """The largest constant acceleration over ``tau`` from ``v`` that keeps the safe-following
    condition behind a leader ``gap`` [m] ahead at ``v_leader`` that brakes at up to ``b_leader``:
    progress <= gap + the leader's least progress in a step, and progress + :func:`stop_reserve`
    of the new speed at ``b = min(decel, b_leader)`` <= gap + the leader's least stopping distance
    (:func:`euler_stop_distance`). ``-inf`` when no braking keeps it (a vehicle inside the gap)."""
    b = min(decel, b_leader)
    v_l = max(v_leader, 0.0)
    a_step = _accel_within(gap + tau * max(v_l - b_leader * tau, 0.0), v, tau)
    room = gap + euler_stop_distance(v_l, b_leader, tau)
    q = room - tau * v / 2.0 - b * tau * tau / 8.0  # tau v1 + v1^2 / (2 b) <= q
    if q >= 0.0:
        a_stop = (b * (-tau + math.sqrt(tau * tau + 2.0 * q / b)) - v) / tau
    else:
        a_stop = _accel_within(room - b * tau * tau / 8.0, v, tau)
    return min(a_step, a_stop)


def bound_step(v: float, theta: float, a_cmd: float, kappa_cmd: float, tau: float,
               lim: StepBounds) -> Step:
    """The command ``(a_cmd, kappa_cmd)`` of a vehicle at speed ``v`` and heading ``theta`` within
    ``lim`` (module docstring)."""
    dyn = lim.dyn
    a_safe = safe_accel(lim.gap, lim.v_leader, lim.b_leader, v, dyn.decel, tau) \
        if math.isfinite(lim.gap) else math.inf
    a_speed = max((lim.v_max - v) / tau, -dyn.decel)  # slowing to a limit is never an emergency
    a = min(a_cmd, dyn.accel, a_speed, a_safe)
    # a cut-in, unless braking at decel misses the condition only by rounding (_GAP_TOL)
    emergency = a_safe < -dyn.decel - _TOL and safe_accel(
        lim.gap + _GAP_TOL, lim.v_leader, lim.b_leader, v, dyn.decel, tau) < -dyn.decel - _TOL
    a = max(a, max(a_safe, -dyn.emergency) if emergency else -dyn.decel)
    v1, dist = travel(v, a, tau)
    fast2 = max(v, v1) ** 2
    k_max = min(lim.kappa_max, lim.a_lat / fast2) if fast2 > 0.0 else lim.kappa_max
    kappa = min(max(kappa_cmd, -k_max), k_max)
    if dist > 0.0:  # the heading at the step's end (_allowed_dev)
        allowed = _allowed_dev(v, theta, lim)
        dev = math.remainder(theta + kappa * dist - lim.heading_ref, 2 * math.pi)
        if abs(dev) > allowed:
            turn = math.remainder(lim.heading_ref + math.copysign(allowed, dev) - theta, 2 * math.pi)
            kappa = min(max(turn / dist, -k_max), k_max)
    cut = abs(a - a_cmd) > _TOL or abs(kappa - kappa_cmd) > _TOL
    return Step(a, kappa, v1, dist, emergency, cut)


def accepts(v: float, theta: float, v1: float, progress: float, turn: float, tau: float,
            lim: StepBounds) -> bool:
    """Whether a proposed step (ideal tracking: speed ``v1`` at its end, ``progress`` [m], negative
    when it moves backwards, heading change ``turn`` [rad]) keeps every bound as it is."""
    dyn = lim.dyn
    a = (v1 - v) / tau
    fast = max(v, v1)
    dev = abs(math.remainder(theta + turn - lim.heading_ref, 2 * math.pi))
    return (progress >= 0.0 and v1 <= lim.v_max + _TOL and -dyn.decel - _TOL <= a <= dyn.accel + _TOL
            and _follows(v1, progress, tau, lim)
            and max(fast, abs(progress) / tau) * abs(turn) / tau <= lim.a_lat + _TOL
            and dev <= _allowed_dev(v, theta, lim) + _TOL)


def _allowed_dev(v: float, theta: float, lim: StepBounds) -> float:
    """The largest deviation from the route's direction a step from ``v``, ``theta`` may end with:
    ``heading_dev``, or the deviation now if larger; for a standing car only less than now (it
    starts along its lane)."""
    now = abs(math.remainder(theta - lim.heading_ref, 2 * math.pi))
    return min(lim.heading_dev, now) if v < STANDING else max(lim.heading_dev, now)


def _follows(v1: float, progress: float, tau: float, lim: StepBounds) -> bool:
    """The safe-following condition of :func:`safe_accel` for a step of ``progress`` to ``v1``."""
    if not math.isfinite(lim.gap):
        return True
    v_l = max(lim.v_leader, 0.0)
    return (progress <= lim.gap + tau * max(v_l - lim.b_leader * tau, 0.0) + _TOL
            and progress + stop_reserve(v1, min(lim.dyn.decel, lim.b_leader), tau)
            <= lim.gap + euler_stop_distance(v_l, lim.b_leader, tau) + _TOL)
