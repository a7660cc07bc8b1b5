"""The traffic meter's stuck count (slow ones one by one, the others in one set operation)
against the per-vehicle loop it replaced, on fleets that come, go, stop, start and vanish."""

import math

import numpy as np

from sumo_cfs.results.traffic import STUCK_SPEED, STUCK_TIME, TrafficMeter


def stuck_per_vehicle(steps) -> tuple[set[str], dict[str, float]]:
    slow_since: dict[str, float] = {}
    stuck: set[str] = set()
    for t, ids, speeds in steps:
        for vid, v in zip(ids, speeds, strict=True):
            if v < STUCK_SPEED:
                if t - slow_since.setdefault(vid, t) > STUCK_TIME:
                    stuck.add(vid)
            else:
                slow_since.pop(vid, None)
    return stuck, slow_since


def test_stuck_vehicles_are_those_of_the_per_vehicle_loop():
    rng = np.random.default_rng(5)
    T_r, steps, slow = 1.0, [], rng.random(40) < 0.5
    for k in range(200):
        slow ^= rng.random(40) < 0.02  # long slow and moving stretches
        here = [i for i in range(40) if rng.random() < 0.97]  # some missing in a step
        speeds = np.where(slow[here], rng.choice([0.0, 0.05], len(here)),
                          rng.choice([STUCK_SPEED, 3.0, math.nan], len(here)))
        steps.append((k * T_r, [f"v{i}" for i in here], speeds))
    meter = TrafficMeter([], 0.0, T_r)
    for t, ids, speeds in steps:
        meter.update(t, ids, np.zeros((len(ids), 2)), speeds, np.ones(len(ids), dtype=bool))
    stuck, slow_since = stuck_per_vehicle(steps)
    assert meter.stuck == stuck and len(stuck) > 3
    assert meter._slow_since == slow_since
    present = set(steps[-1][1])
    assert meter.stuck_now(steps[-1][0], present) == sum(
        1 for v, s in slow_since.items() if v in present and steps[-1][0] - s > STUCK_TIME)
