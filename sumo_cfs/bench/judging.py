"""The criteria ``bench networks`` judges a run by: what one run's outputs say (:func:`measure`)
and how a ``cfs-dmpc`` run compares with SUMO's drivers on the same files (:func:`judge`).

The thresholds are the "done means" of the corpus judgement (``docs/corpus.md``): no tracebacks,
no own collisions, no SUMO-reported collision involving a controlled vehicle, no red-light entry,
no more controlled cars stopped over 30 s outside signal waits than under SUMO's drivers,
hand-backs other than at the route's end at most :data:`MAX_BACK_PCT` % of the taken-over
vehicles, controlled insertions at least :data:`MIN_INSERT_PCT` % of SUMO's, the controlled mean
speed at least :data:`MIN_SPEED_RATIO` of SUMO's drivers', the background time loss at most
:data:`MAX_LOSS_RATIO` of SUMO's run and no executed step outside the drivability bounds.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..planning.geometry import signed_distance, unit
from ..results.traffic import finished_trips

MAX_BACK_PCT = 1.0
MIN_INSERT_PCT = 98.0
MIN_SPEED_RATIO = 0.9
MAX_LOSS_RATIO = 1.1
CAR = (5.0, 1.8)  # [m] the footprint of a vehicle of unknown size
# the summary.csv column that counts a run's executed steps outside the drivability bounds, when
# the run writes one (else the bench says n/a)
OUT_OF_BOUNDS = "bound_violations"
HAND_BACKS = ("handed_back", "removed")  # a controlled vehicle given up before its route's end


def footprint_distance(a: tuple, b: tuple) -> float:
    """Distance [m] between two oriented rectangles ``(x, y, theta, length, width)``; negative:
    they overlap, by this penetration depth (the smallest along the separating axes)."""
    (x1, y1, t1, l1, w1), (x2, y2, t2, l2, w2) = a, b
    c1, c2 = np.array([x1, y1]), np.array([x2, y2])
    axes = [unit(t1), unit(t1 + math.pi / 2), unit(t2), unit(t2 + math.pi / 2)]
    gaps = []
    for ax in axes:
        r1 = l1 / 2 * abs(ax @ unit(t1)) + w1 / 2 * abs(ax @ unit(t1 + math.pi / 2))
        r2 = l2 / 2 * abs(ax @ unit(t2)) + w2 / 2 * abs(ax @ unit(t2 + math.pi / 2))
        gaps.append(abs((c2 - c1) @ ax) - r1 - r2)
    if max(gaps) < 0:
        return float(max(gaps))

    def corners(c, t, length, width):
        u, v = unit(t) * length / 2, unit(t + math.pi / 2) * width / 2
        return np.array([c + u + v, c + u - v, c - u + v, c - u - v])

    d1, _ = signed_distance(corners(c1, t1, l1, w1), c2, unit(t2), l2 / 2, w2 / 2, with_grad=False)
    d2, _ = signed_distance(corners(c2, t2, l2, w2), c1, unit(t1), l1 / 2, w1 / 2, with_grad=False)
    return float(max(0.0, min(d1.min(), d2.min())))


def _num(value) -> float | None:
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def trips_of(path: Path) -> dict[str, tuple[float, float]]:
    """Vehicle id -> (time loss, duration) [s] of every finished trip in a tripinfo.xml
    (undeparted and still-driving vehicles, which ``write-undeparted`` lists with arrival -1,
    have none)."""
    return {el.get("id"): (float(el.get("timeLoss")), float(el.get("duration")))
            for el in finished_trips(path)}


def loss_pct(trips: dict[str, tuple[float, float]]) -> float | None:
    """The time the trips lost, in % of their free-flow time (duration less time loss): how near
    capacity the demand is (the corpus asks at least 20 % of SUMO's own drivers)."""
    loss = sum(t[0] for t in trips.values())
    free = sum(t[1] - t[0] for t in trips.values())
    return round(100.0 * loss / free, 1) if free > 0 else None


def measure(run_dir: Path, sizes: dict[str, tuple[float, float]]) -> tuple[dict, list[dict]]:
    """One run's counts, and its SUMO-reported collisions involving a controlled vehicle, each
    with the footprint distance at that time (``sizes``: vehicle id -> length, width; from
    ``trajectories.csv``, blank where a vehicle has no row then)."""
    summary = pd.read_csv(run_dir / "summary.csv").iloc[0]
    events = pd.read_csv(run_dir / "events.csv", dtype={"vehicle_id": str, "other_id": str},
                         keep_default_na=False)
    ctrl = set(events.vehicle_id[events.kind.isin(["taken_over", "driven_by_sumo"])])
    traj = pd.read_csv(run_dir / "trajectories.csv", dtype={"vehicle_id": str},
                       usecols=["time", "vehicle_id", "x", "y", "heading"])
    traj["t"] = traj.time.round(6)
    at = traj.set_index(["t", "vehicle_id"])
    listed = []
    for _, e in events[events.kind == "collision_sumo"].iterrows():
        a, b = e.vehicle_id, e.other_id
        if a not in ctrl and b not in ctrl:
            continue
        dist, key = None, round(float(e.time), 6)
        if (key, a) in at.index and (key, b) in at.index:
            ra, rb = at.loc[(key, a)], at.loc[(key, b)]
            dist = round(footprint_distance((ra.x, ra.y, ra.heading, *sizes.get(a, CAR)),
                                            (rb.x, rb.y, rb.heading, *sizes.get(b, CAR))), 3)
        listed.append({"time": float(e.time), "collider": a, "victim": b, "type": e.detail,
                       "footprint_distance_m": dist})
    dists = [c["footprint_distance_m"] for c in listed if c["footprint_distance_m"] is not None]
    oob = summary.get(OUT_OF_BOUNDS)
    return {"controlled": ctrl,
            "hand_backs": len(set(events.vehicle_id[events.kind.isin(HAND_BACKS)]) & ctrl),
            "trips": trips_of(run_dir / "tripinfo.xml"),
            "collisions_own": int(summary.collisions_own),
            "collisions_sumo": len(listed),
            "sumo_min_distance_m": min(dists) if dists else None,
            "teleports": int(summary.teleports),
            "red_light_entries": int(summary.get("red_light_entries", 0)),
            "stopped_30s": int(summary.stopped_30s),
            "mean_speed_controlled": _num(summary.get("mean_speed_controlled")),
            "out_of_bounds": None if oob is None or _num(oob) is None else int(oob),
            "real_time_factor": _num(summary.get("real_time_factor"))}, listed


def _ratio(x: float | None, base: float | None) -> float | None:
    return round(x / base, 3) if x is not None and base else None


def judge(cfs: dict, sumo: dict) -> dict:
    """The comparison row of a ``cfs-dmpc`` run's :func:`measure` with SUMO's drivers' on the same
    files: the counts, the ratios, SUMO's run's :func:`loss_pct`, and ``done`` (every threshold
    of the module docstring met; the out-of-bounds count only where the run writes one). The
    background time loss is the mean over the vehicles with a trip in both runs, controlled in
    neither (a vehicle delayed past the run's end has no trip, which would flatter the slower
    run)."""
    everyone = cfs["controlled"] | sumo["controlled"]
    matched = [v for v in cfs["trips"] if v in sumo["trips"] and v not in everyone]
    loss = (float(np.mean([cfs["trips"][v][0] for v in matched])) if matched else None,
            float(np.mean([sumo["trips"][v][0] for v in matched])) if matched else None)
    taken = len(cfs["controlled"])
    row = {"departed": taken, "departed_sumo": len(sumo["controlled"]),
           "collisions_own": cfs["collisions_own"], "collisions_sumo": cfs["collisions_sumo"],
           "sumo_min_distance_m": cfs["sumo_min_distance_m"],
           "red_light_entries": cfs["red_light_entries"], "stopped_30s": cfs["stopped_30s"],
           "stopped_30s_sumo": sumo["stopped_30s"], "hand_backs": cfs["hand_backs"],
           "hand_backs_pct": round(100.0 * cfs["hand_backs"] / taken, 2) if taken else None,
           "insertions_pct": round(100.0 * taken / len(sumo["controlled"]), 1)
           if sumo["controlled"] else None,
           "speed_ratio": _ratio(cfs["mean_speed_controlled"], sumo["mean_speed_controlled"]),
           "time_loss_ratio": _ratio(*loss), "background_matched": len(matched),
           "sumo_loss_pct": loss_pct(sumo["trips"]),
           "teleports": cfs["teleports"], "out_of_bounds": cfs["out_of_bounds"],
           "real_time_factor": cfs["real_time_factor"]}
    row["done"] = (row["collisions_own"] == 0 and row["collisions_sumo"] == 0
                   and row["red_light_entries"] == 0
                   and row["stopped_30s"] <= row["stopped_30s_sumo"]
                   and (row["hand_backs_pct"] or 0.0) <= MAX_BACK_PCT
                   and (row["insertions_pct"] is None or row["insertions_pct"] >= MIN_INSERT_PCT)
                   and (row["speed_ratio"] is None or row["speed_ratio"] >= MIN_SPEED_RATIO)
                   and (row["time_loss_ratio"] is None or row["time_loss_ratio"] <= MAX_LOSS_RATIO)
                   and not row["out_of_bounds"])
    return row
