"""Gap acceptance with the safe-following gap (``GapRule.stopping``, ``planning/merge.py``): a gap
is accepted only when the new follower, after reacting (half a lane change), and the merging vehicle
behind its new leader can each keep the executed bounds' safe-following conditions braking at
their own ``decel`` (:func:`~sumo_cfs.vehicle.bounds.safe_accel`)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from sumo_cfs.planning.merge import GapRule, LaneVehicle, decide, required_gap
from sumo_cfs.vehicle.bounds import safe_accel

RULE = GapRule(headway=1.0, min_gap=2.5, decel=2.0, stopping=True, tau=0.1, follow_min_gap=1.0,
               react=1.5)


def test_a_fast_follower_that_could_not_stop_behind_the_merging_car_refuses_the_gap():
    """The motorway's case: the merging car at 22 m/s, the new follower at 33.3 m/s 70 m behind.
    The headway rule accepts 67.7 m; the follower needs about 73 m to stop behind it at its
    4.5 m/s^2, and 17 m more while it takes 1.5 s to notice the change."""
    foll = LaneVehicle("F", -75.0, 33.3, 2.5, 4.5, 4.5)
    assert required_gap(33.3, 22.0, RULE) < 70.0
    without = GapRule(headway=1.0, min_gap=2.5, decel=2.0)
    assert decide(0.0, 22.0, 2.5, [foll], without, decel=4.5, b_lead=4.5).accept
    d = decide(0.0, 22.0, 2.5, [foll], RULE, decel=4.5, b_lead=4.5)
    assert not d.accept and d.follower == "F" and d.gap_follower == 70.0
    # far enough back, or unknown decelerations (SUMO not read): accepted
    assert decide(0.0, 22.0, 2.5, [LaneVehicle("F", -100.0, 33.3, 2.5, 4.5, 4.5)], RULE,
                  decel=4.5, b_lead=4.5).accept
    assert decide(0.0, 22.0, 2.5, [LaneVehicle("F", -75.0, 33.3, 2.5)], RULE).accept


def test_a_follower_that_brakes_weakly_needs_more_room():
    """A truck's 2 m/s^2 behind the same car: the gap a car with 4.5 m/s^2 accepts is refused."""
    car = LaneVehicle("F", -100.0, 33.3, 2.5, 4.5, 4.5)
    truck = LaneVehicle("F", -100.0, 33.3, 2.5, 2.0, 2.0)
    assert decide(0.0, 22.0, 2.5, [car], RULE, decel=4.5, b_lead=4.5).accept
    assert not decide(0.0, 22.0, 2.5, [truck], RULE, decel=4.5, b_lead=4.5).accept


def test_the_merging_car_needs_to_stop_behind_a_slow_leader():
    """The merging car at 30 m/s with a 2 m/s^2 ``decel``, 150 m behind a leader at 10 m/s that
    may brake at 9: the headway rule's 2.5 + 30 + 100 m accepts; stopping behind it needs about
    225 m."""
    lead = LaneVehicle("L", 155.0, 10.0, 2.5, 4.5, 9.0)
    assert decide(0.0, 30.0, 2.5, [lead], GapRule(), decel=2.0, b_lead=4.5).accept
    assert not decide(0.0, 30.0, 2.5, [lead], RULE, decel=2.0, b_lead=4.5).accept
    assert decide(0.0, 30.0, 2.5, [LaneVehicle("L", 235.0, 10.0, 2.5, 4.5, 9.0)], RULE,
                  decel=2.0, b_lead=4.5).accept


speeds = st.floats(0.0, 45.0)
decels = st.floats(1.0, 9.0)


@settings(max_examples=400, deadline=None)
@given(v=speeds, b=decels, b_lead=decels, v_f=speeds, b_f=decels, bl_f=decels, g_f=st.floats(0.0, 200.0),
       v_l=speeds, b_l=decels, bl_l=decels, g_l=st.floats(0.0, 200.0))
def test_an_accepted_gap_keeps_safe_following_within_decel(v, b, b_lead, v_f, b_f, bl_f, g_f, v_l,
                                                             b_l, bl_l, g_l):
    """Whenever a gap is accepted, the merging car can keep safe following behind its new leader
    braking at its ``decel``, and so can the new follower after ``react`` at unchanged speeds."""
    foll = LaneVehicle("F", -(2.5 + g_f + 2.5), v_f, 2.5, b_f, bl_f)
    lead = LaneVehicle("L", 2.5 + g_l + 2.5, v_l, 2.5, b_l, bl_l)
    if not decide(0.0, v, 2.5, [foll, lead], RULE, decel=b, b_lead=b_lead).accept:
        return
    tau, gap0 = RULE.tau, RULE.follow_min_gap
    assert safe_accel(g_l - gap0, v_l, bl_l, v, b, tau) >= -b - 1e-6
    seen = g_f - max(v_f - v, 0.0) * RULE.react
    assert safe_accel(seen - gap0, v, b_lead, v_f, b_f, tau) >= -b_f - 1e-6
