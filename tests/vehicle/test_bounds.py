"""The executed-step bounds as pure functions: the safe-following guarantee in a 1-D rollout against
random leaders (hypothesis), the Euler stopping distance, and each bound on its own."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from sumo_cfs.vehicle.bounds import (
    Dynamics,
    StepBounds,
    accepts,
    bound_step,
    euler_stop_distance,
    safe_accel,
    stop_reserve,
    travel,
)

TAU = 0.1
CAR = Dynamics(accel=2.6, decel=4.5, emergency=9.0, max_speed=55.0)


def bounds(gap: float = math.inf, v_l: float = 0.0, b_l: float = 4.5, v_max: float = math.inf,
           dyn: Dynamics = CAR) -> StepBounds:
    return StepBounds(dyn, v_max, gap, v_l, b_l, 4.0, 0.0, math.radians(60),
                      math.tan(math.radians(45)) / 2.7)


def holds(gap: float, v_e: float, v_l: float, b_l: float) -> bool:
    """The condition of safe_accel for the step braking at min(decel, b_l) from v_e."""
    b = min(CAR.decel, b_l)
    v1, d = travel(v_e, -b, TAU)
    return (d <= gap + TAU * max(v_l - b_l * TAU, 0.0)
            and d + stop_reserve(v1, b, TAU) <= gap + euler_stop_distance(v_l, b_l, TAU))


def test_euler_stop_distance_is_the_euler_leaders_own() -> None:
    for v in (0.0, 0.3, 4.5, 13.0, 24.0, 33.3):
        x, u = 0.0, v
        while u > 0:
            u = max(u - 4.5 * TAU, 0.0)
            x += u * TAU
        assert math.isclose(euler_stop_distance(v, 4.5, TAU), x, abs_tol=1e-9)
        assert euler_stop_distance(v, 4.5, TAU) <= v * v / 9.0 + 1e-12


def test_safe_accel_is_the_largest_acceleration_that_keeps_the_condition() -> None:
    for gap in (0.01, 0.5, 3.0, 40.0, 200.0):
        for v in (0.0, 1.0, 12.0, 24.0):
            for v_l, b_l in ((0.0, 4.5), (10.0, 1.0), (24.0, 9.0)):
                a = safe_accel(gap, v_l, b_l, v, CAR.decel, TAU)
                if not math.isfinite(a) or (v == 0.0 and a == 0.0):
                    continue
                b = min(CAR.decel, b_l)
                for da, ok in ((0.0, True), (1e-3, False)):
                    v1, d = travel(v, a + da, TAU)
                    fits = (d <= gap + TAU * max(v_l - b_l * TAU, 0.0) + 1e-12
                            and d + stop_reserve(v1, b, TAU)
                            <= gap + euler_stop_distance(v_l, b_l, TAU) + 1e-12)
                    assert fits == ok, (gap, v, v_l, b_l, da)
    assert safe_accel(-1.0, 5.0, 4.5, 5.0, CAR.decel, TAU) == -math.inf


@settings(max_examples=200, deadline=None)
@given(v_e=st.floats(0, 40), v_l=st.floats(0, 40), slack=st.floats(0, 30),
       b_l=st.floats(1.0, 9.0), commands=st.lists(st.floats(-10, 10), min_size=60, max_size=60),
       brakes=st.lists(st.floats(-3, 1), min_size=60, max_size=60), euler=st.booleans())
def test_never_a_collision_behind_any_leader(v_e, v_l, slack, b_l, commands, brakes, euler) -> None:
    """Started where braking keeps the condition, the ego never hits a leader that brakes at up
    to its ``b_l`` (any sequence, Euler or exact integration), whatever it is commanded, and never
    needs more than its ``decel``."""
    lo, hi = 0.0, 1e4  # the least gap where braking keeps the condition, plus the slack
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if holds(mid, v_e, v_l, b_l) else (mid, hi)
    x_e, x_l = 0.0, hi + slack
    for a_cmd, frac in zip(commands, brakes, strict=True):
        step = bound_step(v_e, 0.0, a_cmd, 0.0, TAU, bounds(x_l - x_e, v_l, b_l))
        assert not step.emergency
        assert -CAR.decel - 1e-9 <= step.a <= CAR.accel + 1e-9
        v_e, x_e = step.v1, x_e + step.distance
        dec = frac * b_l if frac > 0 else frac * 2.0  # braking at up to b_l, or accelerating
        v_next = max(v_l - dec * TAU, 0.0)
        x_l += v_next * TAU if euler else travel(v_l, (v_next - v_l) / TAU, TAU)[1]
        v_l = v_next
        assert x_l - x_e >= -1e-9


def test_a_cut_in_brakes_beyond_decel_as_an_emergency() -> None:
    step = bound_step(20.0, 0.0, 2.0, 0.0, TAU, bounds(8.0, 10.0, 4.5))
    assert step.emergency and -CAR.emergency - 1e-9 <= step.a < -CAR.decel
    free = bound_step(20.0, 0.0, 2.0, 0.0, TAU, bounds())
    assert not free.emergency and not free.cut and free.a == 2.0


def test_speed_accel_lateral_and_heading_are_bounded() -> None:
    s = bound_step(14.0, 0.0, 5.0, 0.0, TAU, bounds(v_max=13.9 * 1.05))
    assert s.a <= CAR.accel and s.v1 <= 13.9 * 1.05 + 1e-9
    s = bound_step(20.0, 0.0, 0.0, 0.0, TAU, bounds(v_max=10.0))
    assert s.a == -CAR.decel and not s.emergency  # a lower limit is no emergency
    s = bound_step(13.0, 0.0, 0.0, 0.37, TAU, bounds())  # full lock at 13 m/s
    assert max(13.0, s.v1) ** 2 * abs(s.kappa) <= 4.0 + 1e-9
    lim = StepBounds(CAR, math.inf, math.inf, 0.0, 4.5, 100.0, 0.0, math.radians(30), 1.0)
    s = bound_step(2.0, math.radians(25), 0.0, 1.0, TAU, lim)  # would turn past 30 deg
    assert abs(math.radians(25) + s.kappa * s.distance) <= math.radians(30) + 1e-9


def test_accepts_only_steps_within_every_bound() -> None:
    lim = bounds(100.0, 10.0, v_max=15.0)
    assert accepts(10.0, 0.0, 10.1, 1.0, 0.0, TAU, lim)
    assert not accepts(10.0, 0.0, 10.1, -0.2, 0.0, TAU, lim)  # reversing
    assert not accepts(10.0, 0.0, 11.0, 1.05, 0.0, TAU, lim)  # 10 m/s^2
    assert not accepts(10.0, 0.0, 10.0, 1.0, math.pi, TAU, lim)  # a heading flip
    assert not accepts(10.0, 0.0, 10.0, 1.0, 0.0, TAU, bounds(5.0, 0.0))  # no room to stop


def test_a_standing_car_starts_along_its_lane() -> None:
    """From standing, the first step turns only towards the route's direction (here 0 rad)."""
    s = bound_step(0.0, 0.0, 2.0, 0.37, TAU, bounds())  # plan: full lock off the lane
    assert s.a > 0 and s.distance > 0 and abs(s.kappa * s.distance) <= 1e-9
    s = bound_step(0.0, 0.5, 2.0, 0.37, TAU, bounds())  # stopped turned 29 deg, plan: further
    assert s.kappa <= 0.0
    assert accepts(0.0, 0.5, 0.2, 0.01, -0.001, TAU, bounds())  # towards the lane
    assert not accepts(0.0, 0.5, 0.2, 0.01, 0.001, TAU, bounds())  # away from it
    moving = bound_step(5.0, 0.0, 0.0, 0.1, TAU, bounds())  # a moving car may turn up to 60 deg
    assert moving.kappa == 0.1
