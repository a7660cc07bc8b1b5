"""Gap acceptance for a vehicle that must leave its lane before the lane ends (an acceleration lane).

Pure logic (no SUMO): ``sim/merging.py`` reads the vehicles on the target lane, this module
decides. Every vehicle is placed by its centre's arc length ``s`` along the target lane.

A gap between the target lane's nearest vehicle ahead (the new leader ``L``) and behind (the new
follower ``F``) is **accepted** when both bumper-to-bumper gaps reach what the rear vehicle of
each pair needs (:func:`required_gap`): a standstill gap, a time headway at its own speed, and
the distance it loses braking at ``decel`` to the speed of the one ahead. The follower's need is
measured at its own speed, so a fast follower needs a long gap, as a SUMO driver braking for the
merging vehicle would. Until a gap is accepted the vehicle adjusts its speed to the gap
(:func:`decide`): it falls in behind the leader when too close to it, and otherwise keeps going
(a faster follower passes it, a slower one falls behind; braking to let a faster follower pass
made it slower than the lane and every later gap too short). The caller holds it before the
lane's end whatever happens.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class LaneVehicle:
    """A vehicle on the target lane: centre arc length ``s`` [m], speed ``v`` [m/s], half-length."""

    vid: str
    s: float
    v: float
    half_length: float


@dataclass(frozen=True)
class GapRule:
    """``headway`` [s] at the rear vehicle's speed, ``min_gap`` [m] at standstill, ``decel``
    [m/s^2] the braking a rear vehicle may need to match the speed of the one ahead."""

    headway: float = 1.0
    min_gap: float = 2.5
    decel: float = 2.0


@dataclass(frozen=True)
class Decision:
    """``accept``: change now. Otherwise ``follow`` is the vehicle to fall in behind (a line
    behind it); without one: keep going.
    ``gap_leader``, ``gap_follower``: the bumper-to-bumper gaps [m] (inf without one)."""

    accept: bool
    leader: str
    follower: str
    gap_leader: float
    gap_follower: float
    follow: LaneVehicle | None = None


def required_gap(v_rear: float, v_front: float, rule: GapRule) -> float:
    """The bumper-to-bumper gap [m] a rear vehicle at ``v_rear`` needs behind one at ``v_front``."""
    closing = max(0.0, v_rear - v_front)
    return rule.min_gap + rule.headway * max(v_rear, 0.0) + closing * closing / (2.0 * rule.decel)


def decide(s: float, v: float, half_length: float, others: list[LaneVehicle],
           rule: GapRule) -> Decision:
    """Whether the vehicle at ``s`` [m] (speed ``v``, ``half_length``) accepts the gap it is
    beside on the target lane among ``others``, and if not, how it adjusts to one."""
    ahead = [o for o in others if o.s >= s]
    behind = [o for o in others if o.s < s]
    lead = min(ahead, key=lambda o: o.s) if ahead else None
    foll = max(behind, key=lambda o: o.s) if behind else None
    g_lead = lead.s - lead.half_length - (s + half_length) if lead else math.inf
    g_foll = s - half_length - (foll.s + foll.half_length) if foll else math.inf
    ok_lead = lead is None or g_lead >= required_gap(v, lead.v, rule)
    ok_foll = foll is None or g_foll >= required_gap(foll.v, v, rule)
    names = (lead.vid if lead else "", foll.vid if foll else "", g_lead, g_foll)
    if ok_lead and ok_foll:
        return Decision(True, *names)
    return Decision(False, *names, follow=None if ok_lead else lead)


def follow_distance(gap: float, v: float, v_front: float, rule: GapRule, a_brake: float) -> float:
    """How far [m] the vehicle's front may go behind a vehicle ``gap`` [m] ahead of it (bumper to
    bumper) at ``v_front``: its rear, plus where it can stop at the earliest (``a_brake``), less
    the standstill gap and the headway at ``v``; never nearer than the vehicle's own stopping
    distance at ``a_brake`` (a line it could not stop before would be ignored anyway)."""
    line = gap + v_front * v_front / (2.0 * a_brake) - rule.min_gap - rule.headway * v
    return max(line, v * v / (2.0 * a_brake))
