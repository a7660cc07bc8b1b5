"""``sumo_cfs bench networks``: the plug-in on five SUMO networks it did not design (issue 9).

The scenarios of :mod:`sumo_cfs.scenarios.foreign` (grid with traffic lights, spider, random,
motorway with on-ramp and lane drop, roundabout; randomTrips demand with 12 m trucks) at
penetrations 0.2 and 0.5 (the seeded ``cav`` vehicles), each run under ``cfs-dmpc`` and under
``sumo`` (SUMO's drivers on the same vehicles, same seed), through the normal run path: a
generated config with ``sumocfg`` + ``controlled: {vtypes: [cav]}`` and the planner and sim keys
of ``configs/traffic_highway.yaml`` (the README's traffic settings), run by the batch engine on
two workers, each run its own process. Everything goes to ``OUT/``: ``scenarios/``, ``base.yaml``
and ``sweep.yaml``, ``batch/`` (the runs), ``bench_networks.csv`` (the table) and
``collisions_sumo.csv`` (every SUMO-reported collision involving a controlled vehicle, with the
footprint distance at that time).

Per network, penetration and planner, the issue's "done means" criteria, measured, not asserted:
controlled vehicles departed; of them those **in time** (SUMO's own driver of the same vehicle,
in the ``sumo`` run of the same network and penetration, arrived :data:`IN_TIME_SLACK` of its
travel time before the run's end: room to be that much slower and still arrive), and of
those the ones handed back on a lane (cfs-dmpc) and with a trip in ``tripinfo.xml``; collisions
involving a controlled vehicle by the own footprint check and as SUMO reports them, with the
smallest footprint distance over SUMO's (from ``trajectories.csv`` at the reported time; the
vehicles' vType sizes, negative = penetration depth); teleports; red-light entries
(``red_light_entries``); controlled vehicles stopped for more than 30 s other than at a red light
or in a queue behind one, and those that waited that long at one (``sim/stops.py``); the
controlled mean speed and the background vehicles' time loss, each with its ratio to the ``sumo``
run. The time loss is the mean over the **matched** background vehicles, those with a trip in
both runs (the runs' own trip sets differ: a background vehicle delayed past the run's end has no
trip, which would flatter the slower run); ``bg late`` counts the background vehicles with a trip
in the ``sumo`` run but none in this one. Prints the table, the collision list, then one line of
JSON.
"""

from __future__ import annotations

import csv
import json
import math
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ..batch.engine import OK, run_batch
from ..batch.sweep import load_sweep
from ..planning.geometry import signed_distance, unit
from ..scenarios import foreign

TRAFFIC = Path(__file__).resolve().parents[2] / "configs" / "traffic_highway.yaml"
PENETRATIONS = (0.2, 0.5)
PLANNERS = ("cfs-dmpc", "sumo")
DURATION = 120.0  # [s]
QUICK_DURATION = 15.0
WORKERS = 2
SEED = 0
IN_TIME_SLACK = 0.15  # of SUMO's driver's travel time left before the run's end ("in time"): the
# speed criterion's 15 %
SIM_KEYS = ("T_r", "tracking", "lane_keeping", "road_bounds")  # of traffic_highway.yaml
COLUMNS = ("network", "penetration", "planner", "status", "departed", "in_time", "handed_back",
           "trips", "collisions_own", "collisions_sumo", "sumo_min_distance_m", "teleports",
           "red_light_entries", "stopped_30s", "stopped_30s_signal", "mean_speed_controlled",
           "speed_ratio", "time_loss_background_s", "time_loss_ratio", "background_matched",
           "background_late", "real_time_factor")


def scenario_name(network: str, penetration: float) -> str:
    return f"{network}_p{round(penetration * 100):02d}"


def prepare(out: Path, duration: float,
            networks: tuple[str, ...] = foreign.NAMES) -> tuple[Path, list[dict]]:
    """Build the scenarios, the base config and the sweep file into ``out``: the sweep's path and
    per run (in the sweep's order) its network, penetration, planner and sumocfg."""
    runs, meta = [], []
    for net_name in networks:
        folder = out / "scenarios" / net_name
        net = foreign.build_net(net_name, folder)
        for pen in PENETRATIONS:
            name = scenario_name(net_name, pen)
            routes, _ = foreign.write_demand(net_name, net, folder / f"{name}.rou.xml", pen,
                                             end=duration, seed=SEED)
            cfg = foreign.write_sumocfg(folder / f"{name}.sumocfg", net, [routes])
            for planner in PLANNERS:
                runs.append({"name": f"{name}_{planner}", "sumocfg": str(cfg.relative_to(out)),
                             "planner.kind": planner})
                meta.append({"network": net_name, "penetration": pen, "planner": planner,
                             "sumocfg": cfg})
    traffic = yaml.safe_load(TRAFFIC.read_text())
    base = {"sumocfg": runs[0]["sumocfg"], "controlled": {"vtypes": [foreign.CAV]},
            "planner": traffic["planner"],
            "sim": {**{k: traffic["sim"][k] for k in SIM_KEYS}, "duration": duration, "seed": SEED},
            "outputs": {"plans": False, "trajectories": "all"}}
    (out / "base.yaml").write_text(yaml.safe_dump(base, sort_keys=False))
    sweep = {"base": "base.yaml", "runs": runs, "timeout_s": 3600}
    path = out / "sweep.yaml"
    path.write_text(yaml.safe_dump(sweep, sort_keys=False))
    return path, meta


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


def _vtypes(sumocfg: Path) -> dict[str, str]:
    """Vehicle id -> vType id in a scenario's demand."""
    routes = sumocfg.with_suffix(".rou.xml")
    return {v.get("id"): v.get("type") for v in ET.parse(routes).getroot().iter("vehicle")}


def _num(value) -> float | None:
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _trips(path: Path) -> dict[str, tuple[float, float]]:
    """Vehicle id -> (time loss, arrival + IN_TIME_SLACK x travel time) [s] of every trip in a
    tripinfo.xml."""
    return {el.get("id"): (float(el.get("timeLoss")),
                           float(el.get("arrival")) + IN_TIME_SLACK * float(el.get("duration")))
            for el in ET.parse(path).getroot().iter("tripinfo")}


def sizes_of(sumocfg: Path) -> dict[str, tuple[float, float]]:
    """Vehicle id -> (length, width) [m] in a foreign scenario's demand."""
    return {v: foreign.SIZES[t] for v, t in _vtypes(sumocfg).items()}


def measure(run_dir: Path, sizes: dict[str, tuple[float, float]]) -> tuple[dict, list[dict], dict]:
    """One run's criteria, its SUMO-reported collisions involving a controlled vehicle (footprints
    from ``sizes``: vehicle id -> length, width), and the sets that :func:`compare` matches
    against the baseline run: ``controlled`` (departed), ``back`` (handed back on a lane),
    ``trips`` (see :func:`_trips`)."""
    summary = pd.read_csv(run_dir / "summary.csv").iloc[0]
    events = pd.read_csv(run_dir / "events.csv", dtype={"vehicle_id": str, "other_id": str},
                         keep_default_na=False)
    traj = pd.read_csv(run_dir / "trajectories.csv", dtype={"vehicle_id": str},
                       usecols=["time", "vehicle_id", "controlled", "x", "y", "speed", "heading"])
    ctrl = set(events.vehicle_id[events.kind.isin(["taken_over", "driven_by_sumo"])])
    trips = _trips(run_dir / "tripinfo.xml")
    back = set(events.vehicle_id[events.kind.isin(["released", "handed_back"])
                                 & events.detail.str.contains(r"lane=[^\s;]", regex=True)])
    traj["t"] = traj.time.round(6)
    at = traj.set_index(["t", "vehicle_id"])
    listed = []
    for _, e in events[events.kind == "collision_sumo"].iterrows():
        a, b = e.vehicle_id, e.other_id
        if a not in ctrl and b not in ctrl:
            continue
        dist = None
        key = round(float(e.time), 6)
        if (key, a) in at.index and (key, b) in at.index:
            ra, rb = at.loc[(key, a)], at.loc[(key, b)]
            fa = (ra.x, ra.y, ra.heading, *sizes.get(a, foreign.SIZES["car"]))
            fb = (rb.x, rb.y, rb.heading, *sizes.get(b, foreign.SIZES["car"]))
            dist = round(footprint_distance(fa, fb), 3)
        listed.append({"time": float(e.time), "collider": a, "victim": b, "type": e.detail,
                       "footprint_distance_m": dist})
    dists = [c["footprint_distance_m"] for c in listed if c["footprint_distance_m"] is not None]
    planned = summary.planner != "sumo"
    row = {"departed": len(ctrl),
           "collisions_own": int(summary.collisions_own),
           "collisions_sumo": len(listed),
           "sumo_min_distance_m": min(dists) if dists else "",
           "teleports": int(summary.teleports),
           "red_light_entries": int(summary.get("red_light_entries", 0)),
           "stopped_30s": int(summary.stopped_30s),
           "stopped_30s_signal": int(summary.stopped_30s_signal),
           "mean_speed_controlled": _num(summary.get("mean_speed_controlled")),
           "real_time_factor": _num(summary.get("real_time_factor"))}
    return row, listed, {"controlled": ctrl, "back": back if planned else None, "trips": trips}


def compare(row: dict, sets: dict, base: dict, duration: float) -> None:
    """Fill ``row``'s columns that need the baseline run's ``base`` sets: the controlled vehicles
    in time and of them handed back / with a trip; the matched background time loss."""
    in_time = {v for v in sets["controlled"] if v in base["trips"]
               and base["trips"][v][1] <= duration}
    row["in_time"] = len(in_time)
    row["handed_back"] = len(in_time & sets["back"]) if sets["back"] is not None else ""
    row["trips"] = len(in_time & set(sets["trips"]))
    everyone = base["controlled"] | sets["controlled"]
    matched = [v for v in sets["trips"] if v in base["trips"] and v not in everyone]
    row["background_matched"] = len(matched)
    row["background_late"] = sum(1 for v in base["trips"] if v not in everyone
                                 and v not in sets["trips"])
    for key, trips in (("time_loss_background_s", sets["trips"]), ("_base_loss", base["trips"])):
        row[key] = round(float(np.mean([trips[v][0] for v in matched])), 3) if matched else None


def _ratio(x: float | None, base: float | None) -> float | str:
    return round(x / base, 3) if x is not None and base else ""


def _cell(value) -> str:
    if value is None or value == "":
        return "-"
    return f"{value:.2f}" if isinstance(value, float) else str(value)


HEADER = (("network", 11), ("pen", 5), ("planner", 9), ("dep", 4), ("in t", 5), ("back", 5),
          ("trips", 6), ("own", 5), ("sumo", 5), ("min d", 7), ("tele", 5), ("red", 4),
          ("stop", 5), ("sig", 4), ("v ctrl", 7), ("v/base", 7), ("loss bg", 8), ("/base", 6),
          ("bg n", 5), ("late", 5), ("rtf", 7))
_KEYS = ("network", "penetration", "planner", "departed", "in_time", "handed_back", "trips",
         "collisions_own", "collisions_sumo", "sumo_min_distance_m", "teleports",
         "red_light_entries", "stopped_30s", "stopped_30s_signal", "mean_speed_controlled",
         "speed_ratio", "time_loss_background_s", "time_loss_ratio", "background_matched",
         "background_late", "real_time_factor")


def format_row(row: dict) -> str:
    """One table line; a run that did not end ok shows its status, a column a failed baseline run
    left without a value shows ``-``."""
    if row["status"] != OK:
        return f"{row['network']:<11}{row['penetration']:<5}{row['planner']:<9}{row['status']}"
    return "".join(f"{_cell(row.get(k)):<{w}}" if i < 3 else f"{_cell(row.get(k)):>{w}}"
                   for i, ((_, w), k) in enumerate(zip(HEADER, _KEYS, strict=True)))


def run(out: Path, duration: float, quick: bool = False,
        networks: tuple[str, ...] = foreign.NAMES, echo: Callable[[str], None] = print) -> dict:
    """Build, run and measure ``networks`` into ``out``; prints as it goes, returns the JSON."""
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    sweep_path, meta = prepare(out, duration, networks)
    sweep = load_sweep(sweep_path)
    batch = out / "batch"
    run_batch(sweep, batch, workers=WORKERS, resume=True, progress=False)
    with open(batch / "summary.csv", newline="") as f:
        status = {r["run_id"]: r["status"] for r in csv.DictReader(f)}
    rows, collisions, sets = [], [], []
    for r, m in zip(sweep.runs, meta, strict=True):
        row = {k: m[k] for k in ("network", "penetration", "planner")}
        row["status"] = status[r.id]
        got = None
        if row["status"] == OK:
            measured, listed, got = measure(batch / "runs" / r.id, sizes_of(m["sumocfg"]))
            row.update(measured)
            collisions += [{**{k: m[k] for k in ("network", "penetration", "planner")}, **c}
                           for c in listed]
        rows.append(row)
        sets.append(got)
    key = {(r["network"], r["penetration"]): (r, s) for r, s in zip(rows, sets, strict=True)
           if r["planner"] == "sumo" and s is not None}
    for r, got in zip(rows, sets, strict=True):
        b, base_sets = key.get((r["network"], r["penetration"]), ({}, None))
        if got is not None and base_sets is not None:
            compare(r, got, base_sets, duration)
        r["speed_ratio"] = _ratio(r.get("mean_speed_controlled"), b.get("mean_speed_controlled"))
        r["time_loss_ratio"] = _ratio(r.get("time_loss_background_s"), r.pop("_base_loss", None))
    _write_csv(out / "bench_networks.csv", COLUMNS, rows)
    _write_csv(out / "collisions_sumo.csv", ("network", "penetration", "planner", "time", "collider",
                                             "victim", "type", "footprint_distance_m"), collisions)
    echo(f"bench networks: {len(networks)} networks x penetration {PENETRATIONS} x "
         f"{PLANNERS}, {duration:g} s each, seed {SEED}, {WORKERS} workers; runs in {batch}")
    echo("".join(f"{h:<{w}}" if i < 3 else f"{h:>{w}}" for i, (h, w) in enumerate(HEADER)))
    for r in rows:
        echo(format_row(r))
    echo("dep: controlled vehicles departed; in t: of them in time (SUMO's driver of the same "
         f"vehicle arrived in the sumo run, {IN_TIME_SLACK:.0%} of its travel time to spare); "
         "back / trips: of those, handed back on a lane (cfs-dmpc) / with a trip in tripinfo.xml; "
         "own / sumo: collisions involving a controlled "
         "vehicle, own footprint check / SUMO-reported; min d: smallest footprint distance at a "
         "SUMO-reported one [m]; tele: teleports; red: red-light entries; stop: controlled "
         "vehicles stopped > 30 s, not at a red light or in a queue behind one; sig: stopped "
         "> 30 s there; v ctrl: their mean speed [m/s]; loss bg: mean time loss [s] of the bg n "
         "background vehicles with a trip in this and the sumo run; /base: ratios to the sumo "
         "run (same network, penetration, seed; time loss over the same vehicles); late: "
         "background vehicles with a trip in the sumo run only; rtf: real-time factor")
    echo(f"SUMO-reported collisions involving a controlled vehicle: {len(collisions)} "
         f"(all in {out / 'collisions_sumo.csv'})")
    for c in collisions[:20]:
        echo(f"  {c['network']} p{c['penetration']} {c['planner']} t={c['time']:.1f} s "
             f"{c['collider']} / {c['victim']} ({c['type']}): footprint distance "
             f"{_cell(c['footprint_distance_m'])} m")
    if len(collisions) > 20:
        echo(f"  ... and {len(collisions) - 20} more")
    return {"duration_s": duration, "quick": quick, "seed": SEED, "networks": list(networks),
            "rows": rows,
            "collisions_sumo": collisions}


def _write_csv(path: Path, columns: tuple[str, ...], rows: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def main(out: Path, duration: float | None, quick: bool,
         networks: tuple[str, ...] = foreign.NAMES) -> None:
    dur = duration if duration is not None else (QUICK_DURATION if quick else DURATION)
    print(json.dumps(run(out, dur, quick, networks or foreign.NAMES)))
