"""Traffic metrics of a run: mean speed, throughput through cross-sections, stuck vehicles (every
step), and travel times and near misses from SUMO's own outputs (tripinfo, SSM device) at the end.

Definitions, stated once:
- mean speed: over every vehicle and step from the warm-up on [m/s];
- throughput: crossings of the measurement cross-sections (line segments) on a bundled network;
  on a user's network entries into the counted edges (a vehicle whose lane moves onto one of
  them from another edge; one departing there is not counted) or, without counted edges, the
  vehicles arriving at their destination; from the warm-up on, per hour of measured time [veh/h];
- stuck: a vehicle slower than :data:`STUCK_SPEED` for more than :data:`STUCK_TIME`;
- near miss: an SSM conflict whose minimum time-to-collision is below the threshold, one per pair;
- time loss: SUMO's, of the background vehicles' trips only (see :func:`tripinfo_means`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from ..planning.geometry import Array

STUCK_SPEED = 0.1  # [m/s]
STUCK_TIME = 30.0  # [s]


class TrafficMeter:
    """Accumulates the per-step traffic metrics of all vehicles."""

    def __init__(self, sections: list[tuple[tuple[float, float], tuple[float, float]]],
                 warmup: float, T_r: float, count_edges: frozenset[str] = frozenset(),
                 arrivals: bool = False) -> None:
        self.sections = [(np.asarray(p, float), np.asarray(q, float)) for p, q in sections]
        self.count_edges = count_edges
        self.arrivals = arrivals  # the throughput counts arrivals (count_arrivals)
        self._edge: dict[str, str] = {}  # vehicle -> the last edge it was seen on
        self.warmup, self.T_r = warmup, T_r
        self._side: list[dict[str, float]] = [{} for _ in self.sections]
        self._slow_since: dict[str, float] = {}
        self.stuck: set[str] = set()
        self.crossings = 0
        self.speed_sum = self.speed_count = 0.0
        self.ctrl_speed_sum = self.ctrl_speed_count = 0.0
        self.t_first: float | None = None
        self.t_last = 0.0

    def update(self, t: float, ids: list[str], centres: Array, speeds: Array,
               controlled: Array) -> None:
        measured = t >= self.warmup - 1e-9
        if measured:
            if self.t_first is None:
                self.t_first = t
            self.t_last = t
            self.speed_sum += float(speeds.sum())
            self.speed_count += len(speeds)
            self.ctrl_speed_sum += float(speeds[controlled].sum())
            self.ctrl_speed_count += int(controlled.sum())
        for (p, q), prev in zip(self.sections, self._side, strict=True):
            d = q - p
            rel = centres - p
            side = d[0] * rel[:, 1] - d[1] * rel[:, 0]
            along = rel @ d / (d @ d)
            within = (along >= 0) & (along <= 1)
            now = {}
            for vid, sd, w in zip(ids, side, within, strict=True):
                if w:
                    before = prev.get(vid)
                    if measured and before is not None and (before < 0) != (sd < 0):
                        self.crossings += 1
                    now[vid] = sd
            prev.clear()
            prev.update(now)
        # the slow ones one by one (few), the others leave the slow stretch at once
        slow_since = self._slow_since
        slow = [ids[i] for i in np.flatnonzero(speeds < STUCK_SPEED).tolist()]
        if slow_since:
            moving = set(ids).difference(slow)
            for vid in [v for v in slow_since if v in moving]:
                del slow_since[vid]
        for vid in slow:
            if t - slow_since.setdefault(vid, t) > STUCK_TIME:
                self.stuck.add(vid)

    def update_edges(self, t: float, ids: list[str], lanes: list[str]) -> None:
        """Count entries into :attr:`count_edges` from the vehicles' lanes at ``t``."""
        if not self.count_edges:
            return
        measured = t >= self.warmup - 1e-9
        for vid, lane in zip(ids, lanes, strict=True):
            if not lane or lane.startswith(":"):
                continue  # off the road or inside a junction: the last edge stands
            edge = lane.rsplit("_", 1)[0]
            before = self._edge.get(vid)
            if measured and before is not None and before != edge and edge in self.count_edges:
                self.crossings += 1
            self._edge[vid] = edge

    def count_arrivals(self, t: float, n: int) -> None:
        """``n`` vehicles arrived in the step that ended at ``t`` (counted with :attr:`arrivals`,
        over every step, also those with no vehicle left)."""
        if self.arrivals and t >= self.warmup - 1e-9:
            self.crossings += n
            if self.t_first is None:
                self.t_first = t
            self.t_last = max(self.t_last, t)

    def stuck_now(self, t: float, present: set[str]) -> int:
        """Vehicles still present and stuck at the end."""
        return sum(1 for v, since in self._slow_since.items() if v in present and t - since > STUCK_TIME)

    def values(self) -> dict:
        span = (self.t_last - self.t_first + self.T_r) if self.t_first is not None else 0.0
        return {
            "mean_speed": round(self.speed_sum / self.speed_count, 4) if self.speed_count else "",
            "mean_speed_controlled": round(self.ctrl_speed_sum / self.ctrl_speed_count, 4)
            if self.ctrl_speed_count else "",
            "throughput_veh_h": round(self.crossings * 3600.0 / span, 2)
            if (self.sections or self.count_edges or self.arrivals) and span > 0 else "",
            "vehicles_stuck": len(self.stuck),
        }


def finished_trips(path: Path) -> Iterator[ET.Element]:
    """The ``<tripinfo>`` rows of SUMO's tripinfo output whose vehicle arrived (none if the file is
    missing). With ``tripinfo-output.write-unfinished`` / ``write-undeparted`` SUMO also writes the
    vehicles still driving or waiting at the end, with ``arrival="-1.00"`` (and
    ``vaporized="end"``): those are no trips. Each row is cleared after it is yielded."""
    if not path.is_file():
        return
    for _, el in ET.iterparse(path):
        if el.tag == "tripinfo":
            if float(el.get("arrival", "-1")) >= 0:
                yield el
            el.clear()


def tripinfo_means(path: Path, warmup: float, subjects: set[str]) -> dict:
    """From SUMO's tripinfo, the finished trips that departed from the warm-up on: the mean travel
    time [s] of all, and the mean time loss [s] of the background vehicles' trips. (SUMO's time
    loss of a controlled vehicle is meaningless: it is measured against the uncapped speed the
    vehicle gets while it is moved.)"""
    durations, losses = [], []
    for el in finished_trips(path):
        if float(el.get("depart", "nan")) >= warmup:
            durations.append(float(el.get("duration")))
            if el.get("id") not in subjects:
                losses.append(float(el.get("timeLoss")))
    return {"trips": len(durations),
            "mean_travel_time_s": round(float(np.mean(durations)), 3) if durations else "",
            "time_loss_s": round(float(np.mean(losses)), 3) if losses else ""}


def near_misses(path: Path, threshold: float, subjects: set[str]) -> dict:
    """SSM conflicts with min TTC below ``threshold`` [s]: all pairs, and those with a subject."""
    pairs: set[tuple[str, str]] = set()
    if path.is_file():
        for _, el in ET.iterparse(path):
            if el.tag == "conflict":
                ttc = el.find("minTTC")
                value = ttc.get("value") if ttc is not None else None
                if value not in (None, "NA") and float(value) < threshold:
                    pairs.add(tuple(sorted((el.get("ego"), el.get("foe")))))
                el.clear()
    return {"near_misses": len(pairs),
            "near_misses_controlled": sum(1 for a, b in pairs if a in subjects or b in subjects)}


def sections_for(network: str, net) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The measurement cross-sections of a bundled network: across the highway at its middle; at
    the intersection across every lane leaving the junction, 20 m after it."""
    out = []
    if network == "highway":
        edge = net.getEdge("highway")
        (x0, _), (x1, _) = edge.getShape()[0], edge.getShape()[-1]
        half = sum(edge.getLane(k).getWidth() for k in range(edge.getLaneNumber())) / 2
        xm = (x0 + x1) / 2
        out.append(((xm, -half - 1.0), (xm, half + 1.0)))
    elif network == "intersection":
        for node in net.getNodes():
            if node.getType() == "dead_end":
                continue
            for edge in node.getOutgoing():
                if edge.getFunction() == "internal":
                    continue
                for lane in edge.getLanes():
                    shape = np.asarray(lane.getShape(), float)
                    d = shape[1] - shape[0]
                    d /= math.hypot(*d)
                    c = shape[0] + 20.0 * d
                    n = np.array([-d[1], d[0]]) * (lane.getWidth() / 2 + 0.5)
                    out.append((tuple(c - n), tuple(c + n)))
    return out
