"""Gap acceptance for a vehicle that must leave its lane before the lane ends (an acceleration lane).

Pure logic (no SUMO): ``sim/merge_reader.py`` reads the vehicles on the target lane, this module
decides. Every vehicle is placed by its centre's arc length ``s`` along the target lane.

A gap between the target lane's nearest vehicle ahead (the new leader ``L``) and behind (the new
follower ``F``) is **accepted** when both bumper-to-bumper gaps reach what the rear vehicle of
each pair needs (:func:`required_gap`): a standstill gap, a time headway at its own speed, and
the distance it loses braking at ``decel`` to the speed of the one ahead. The follower's need is
measured at its own speed, so a fast follower needs a long gap, as a SUMO driver braking for the
merging vehicle would. Until a gap is accepted the vehicle adapts its speed to a target gap it
can reach before the lane ends (:func:`decide`): the gap beside it, or, when the new follower is
too close and it cannot get ahead of it within the speed limit (or the gap beside is too short),
the first long enough gap behind it. Its target is a point :data:`SLACK` inside that gap's
acceptable window, which moves with the gap's front vehicle; the vehicle is given a speed
``v_front - sqrt(2 decel e)`` (``e`` how far it is ahead of the target), so that it falls back
and arrives there at the stream's speed, as a driver lets a car pass to fall in behind it.
Without a target speed it keeps going. The caller holds it before the lane's end whatever
happens.

With ``GapRule.stopping`` every rear vehicle of a pair whose ``decel`` is known also needs the
safe-following gap of docs/safety.md (:func:`stopping_gap`): braking at its own ``decel`` it can
still stop behind the one ahead, which may brake at its ``b_lead``; the new follower only after
``react`` at unchanged speeds, as it notices the change only once the vehicle moves over into its
lane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..vehicle.bounds import euler_stop_distance, stop_reserve, travel


@dataclass(frozen=True)
class LaneVehicle:
    """A vehicle on the target lane. ``b_lead`` is what a follower assumes it brakes at (its
    vType's ``decel`` or ``emergencyDecel``; ``None``: unknown, no safe-following gap)."""

    vid: str
    s: float  # centre arc length [m]
    v: float  # speed [m/s]
    half_length: float  # [m]
    decel: float | None = None  # its own braking [m/s^2]
    b_lead: float | None = None  # [m/s^2]


@dataclass(frozen=True)
class GapRule:
    """``headway`` [s] at the rear vehicle's speed, ``min_gap`` [m] at standstill, ``decel``
    [m/s^2] the braking a rear vehicle may need to match the speed of the one ahead; ``stopping``:
    also the safe-following gap (:func:`stopping_gap`) with the step ``tau`` [s] and the standstill
    gap ``follow_min_gap`` [m] of the executed bounds, the new follower's after ``react`` [s]."""

    headway: float = 1.0
    min_gap: float = 2.5
    decel: float = 2.0
    stopping: bool = False
    tau: float = 0.1
    follow_min_gap: float = 1.0
    react: float = 1.5


@dataclass(frozen=True)
class Decision:
    """``accept``: change now. Otherwise ``follow`` is the new leader it is too close to (a line
    behind it) and ``v_target`` [m/s] the speed that takes it to its target gap; without either:
    keep going. The gaps are bumper to bumper, inf without a leader (follower)."""

    accept: bool
    leader: str
    follower: str
    gap_leader: float  # [m]
    gap_follower: float  # [m]
    follow: LaneVehicle | None = None
    v_target: float | None = None


SLACK = 5.0  # the target lies this far inside its gap's acceptable window (or at its middle) [m]


def required_gap(v_rear: float, v_front: float, rule: GapRule) -> float:
    """The bumper-to-bumper gap [m] a rear vehicle at ``v_rear`` needs behind one at ``v_front``."""
    closing = max(0.0, v_rear - v_front)
    return rule.min_gap + rule.headway * max(v_rear, 0.0) + closing * closing / (2.0 * rule.decel)


def stopping_gap(v_rear: float, b_rear: float, v_front: float, b_front: float, rule: GapRule,
                 react: float = 0.0) -> float:
    """The bumper-to-bumper gap [m] a rear vehicle at ``v_rear`` needs so that braking at its
    ``b_rear`` keeps the safe-following conditions (C1) and (C2) of docs/safety.md behind one at
    ``v_front`` that brakes at up to ``b_front``, after ``react`` [s] at unchanged speeds."""
    tau = rule.tau
    v1, d = travel(v_rear, -b_rear, tau)
    u = max(v_front, 0.0)
    c1 = d - tau * max(u - b_front * tau, 0.0)
    c2 = d + stop_reserve(v1, min(b_rear, b_front), tau) - euler_stop_distance(u, b_front, tau)
    return rule.follow_min_gap + max(c1, c2, 0.0) + max(v_rear - v_front, 0.0) * react


def _need(rear: LaneVehicle, v_front: float, front: LaneVehicle, rule: GapRule,
          react: float) -> float:
    """The gap [m] ``rear`` needs behind ``front`` (at ``v_front``): :func:`required_gap`, and
    with ``rule.stopping`` and both decelerations known, :func:`stopping_gap` too."""
    need = required_gap(rear.v, v_front, rule)
    if rule.stopping and rear.decel is not None and front.b_lead is not None:
        need = max(need, stopping_gap(rear.v, rear.decel, v_front, front.b_lead, rule, react))
    return need


def decide(s: float, v: float, half_length: float, others: list[LaneVehicle], rule: GapRule,
           room: float = math.inf, v_max: float = math.inf, decel: float | None = None,
           b_lead: float | None = None) -> Decision:
    """Whether the vehicle at ``s`` [m] (speed ``v``, ``half_length``, its ``decel`` and
    ``b_lead`` as in :class:`LaneVehicle`) accepts the gap it is beside on the target lane among
    ``others``, and if not, how it adjusts to one it can reach within ``room`` [m] (to where it
    is held) at ``v_max`` [m/s] at most (module doc)."""
    ahead = sorted((o for o in others if o.s >= s), key=lambda o: o.s)
    behind = sorted((o for o in others if o.s < s), key=lambda o: -o.s)
    lead = ahead[0] if ahead else None
    foll = behind[0] if behind else None
    g_lead = lead.s - lead.half_length - (s + half_length) if lead else math.inf
    g_foll = s - half_length - (foll.s + foll.half_length) if foll else math.inf
    ego = LaneVehicle("", s, v, half_length, decel, b_lead)
    ok_lead = lead is None or g_lead >= _need(ego, lead.v, lead, rule, 0.0)
    ok_foll = foll is None or g_foll >= _need(foll, v, ego, rule, rule.react)
    names = (lead.vid if lead else "", foll.vid if foll else "", g_lead, g_foll)
    if ok_lead and ok_foll:
        return Decision(True, *names)
    fronts = [lead, *behind]
    for k, front in enumerate(fronts):  # the gap beside, then those behind it
        rear = fronts[k + 1] if k + 1 < len(fronts) else None
        v_g = min(front.v if front else max(v, rear.v if rear else v), v_max)
        at_gap = LaneVehicle("", s, v_g, half_length, decel, b_lead)
        hi = front.s - front.half_length - half_length - _need(at_gap, front.v, front, rule, 0.0) \
            if front else math.inf
        lo = rear.s + rear.half_length + half_length + _need(rear, v_g, at_gap, rule, rule.react) \
            if rear else -math.inf
        if lo > hi:
            continue  # too short a gap
        if k == 0 and s < lo and rear is not None and _gain(rear.v, room, v_max) < lo - s:
            continue  # cannot get ahead of the new follower before it is held: fall behind it
        target = min(hi - SLACK, (hi + lo) / 2) if math.isfinite(lo) else hi - SLACK
        v_t = None if front is None or s <= target \
            else max(front.v - math.sqrt(2.0 * rule.decel * (s - target)), 0.0)
        return Decision(False, *names, follow=None if ok_lead else lead, v_target=v_t)
    return Decision(False, *names, follow=None if ok_lead else lead)


def _gain(v_rear: float, room: float, v_max: float) -> float:
    """How far [m] a vehicle at ``v_max`` gains on one at ``v_rear`` while it drives ``room``."""
    if not math.isfinite(v_max):
        return math.inf
    return max(v_max - v_rear, 0.0) * room / max(v_max, 1e-6)


def follow_distance(gap: float, v: float, v_front: float, rule: GapRule, a_brake: float) -> float:
    """How far [m] the vehicle's front may go behind a vehicle ``gap`` [m] ahead of it (bumper to
    bumper) at ``v_front``: its rear, plus where it can stop at the earliest (``a_brake``), less
    the standstill gap and the headway at ``v``; never nearer than the vehicle's own stopping
    distance at ``a_brake`` (a line it could not stop before would be ignored anyway)."""
    line = gap + v_front * v_front / (2.0 * a_brake) - rule.min_gap - rule.headway * v
    return max(line, v * v / (2.0 * a_brake))
