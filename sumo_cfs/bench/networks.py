"""``sumo_cfs bench networks``: the plug-in judged on the corpus of SUMO networks
(:mod:`sumo_cfs.scenarios.corpus`, ``docs/corpus.md``).

Per network and penetration (the seeded share of its passenger cars given the vType ``cav``),
one run under ``cfs-dmpc`` and one under ``sumo`` (SUMO's drivers on the same vehicles, same
files, same seed), through the normal run path: a generated config with ``sumocfg`` +
``controlled: {vtypes: [cav]}`` and the planner and sim keys of ``configs/traffic_highway.yaml``
(the README's traffic settings), run by the batch engine on two workers (``--workers``), each run its own
process. Then, unless left out, ``bench sim``'s dense grid (:mod:`.grid`) at 250 + 500 and
1000 + 2000 vehicles, each size its own process. Everything goes to ``OUT/``: ``scenarios/``,
``base.yaml`` and ``sweep.yaml``, ``batch/`` (the runs), ``bench_networks.csv`` (the table) and
``collisions_sumo.csv`` (every SUMO-reported collision involving a controlled vehicle, with the
footprint distance at that time). The columns are :mod:`.judging`'s criteria, measured, not
asserted. Prints the table, the failed runs' last lines, the collision list, then one line of
JSON.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from pathlib import Path

import yaml

from ..batch.engine import OK, run_batch
from ..batch.sweep import load_sweep
from ..scenarios import corpus
from . import grid
from .judging import judge, measure

TRAFFIC = Path(__file__).resolve().parents[2] / "configs" / "traffic_highway.yaml"
PENETRATIONS = (0.2, 0.3, 0.5)
PLANNERS = ("cfs-dmpc", "sumo")
DURATION = 300.0  # [s]
QUICK_DURATION = 15.0
WORKERS = 2
SEED = 0
GRID_SIZES = ((250, 500), (1000, 2000))  # controlled, background
SIM_KEYS = ("T_r", "tracking", "lane_keeping", "road_bounds")  # of traffic_highway.yaml
COLUMNS = ("network", "penetration", "status", "tracebacks", "departed", "departed_sumo",
           "collisions_own", "collisions_sumo", "sumo_min_distance_m", "red_light_entries",
           "stopped_30s", "stopped_30s_sumo", "hand_backs", "hand_backs_pct", "insertions_pct",
           "speed_ratio", "time_loss_ratio", "background_matched", "sumo_loss_pct", "teleports",
           "out_of_bounds",
           "real_time_factor", "done")
HEADER = (("network", 22), ("pen", 5), ("status", 16), ("tb", 3), ("dep", 5), ("own", 5),
          ("sumo", 5), ("min d", 7), ("red", 4), ("stop", 5), ("/sumo", 6), ("back%", 7),
          ("ins%", 7), ("v/sumo", 7), ("loss/sumo", 10), ("oob", 5), ("rtf", 7),
          ("sumo loss%", 11), ("done", 5))
_KEYS = ("network", "penetration", "status", "tracebacks", "departed", "collisions_own",
         "collisions_sumo", "sumo_min_distance_m", "red_light_entries", "stopped_30s",
         "stopped_30s_sumo", "hand_backs_pct", "insertions_pct", "speed_ratio", "time_loss_ratio",
         "out_of_bounds", "real_time_factor", "sumo_loss_pct", "done")
LEGEND = ("tb: runs of the pair that ended in a traceback; dep: controlled vehicles departed "
          "(cfs-dmpc); own / sumo: collisions involving a controlled vehicle, own footprint check "
          "/ SUMO-reported; min d: smallest footprint distance at a SUMO-reported one [m]; red: "
          "red-light entries; stop: controlled vehicles stopped > 30 s outside signal waits, "
          "/sumo: the same under SUMO's drivers; back%: hand-backs other than at the route's end, "
          "of the taken-over vehicles; ins%: controlled insertions, of SUMO's drivers'; v/sumo: "
          "controlled mean speed over SUMO's drivers'; loss/sumo: background time loss over "
          "SUMO's run (the vehicles with a trip in both); oob: executed steps outside the "
          "drivability bounds (n/a: the run writes no such count); rtf: real-time factor of the "
          "cfs-dmpc run; sumo loss%: time lost by every finished trip of SUMO's run, of its "
          "free-flow time (how near capacity the demand is); done: every criterion met. grid "
          "rows: bench sim's dense grid, controlled + background vehicles, own collisions and "
          "hand-backs over its measured steps")


def scenario_name(network: str, penetration: float) -> str:
    return f"{network}_p{round(penetration * 100):02d}"


def prepare(out: Path, duration: float, networks: tuple[str, ...],
            penetrations: tuple[float, ...]) -> tuple[Path, list[dict]]:
    """Build the scenarios, the base config and the sweep file into ``out``: the sweep's path and
    per run (in the sweep's order) its network, penetration, planner and vehicle sizes."""
    runs, meta = [], []
    for net_name in networks:
        for pen in penetrations:
            sc = corpus.build(net_name, out / "scenarios" / scenario_name(net_name, pen), pen,
                              SEED, duration)
            for planner in PLANNERS:
                runs.append({"name": f"{scenario_name(net_name, pen)}_{planner}",
                             "sumocfg": str(sc.sumocfg.relative_to(out)), "planner.kind": planner})
                meta.append({"network": net_name, "penetration": pen, "planner": planner,
                             "sizes": sc.sizes})
    traffic = yaml.safe_load(TRAFFIC.read_text())
    base = {"sumocfg": runs[0]["sumocfg"], "controlled": {"vtypes": [corpus.CAV]},
            "planner": traffic["planner"],
            "sim": {**{k: traffic["sim"][k] for k in SIM_KEYS}, "duration": duration, "seed": SEED},
            "outputs": {"plans": False, "trajectories": "all"}}
    (out / "base.yaml").write_text(yaml.safe_dump(base, sort_keys=False))
    path = out / "sweep.yaml"
    path.write_text(yaml.safe_dump({"base": "base.yaml", "runs": runs, "timeout_s": 3600},
                                   sort_keys=False))
    return path, meta


def _traceback(log: Path) -> tuple[bool, str]:
    """Whether a failed run's log holds a Python traceback, and its last lines."""
    text = log.read_text(errors="replace") if log.is_file() else ""
    return "Traceback (most recent call last)" in text, "\n".join(text.strip().splitlines()[-3:])


def _cell(value) -> str:
    if value is None or value == "":
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    return f"{value:.2f}" if isinstance(value, float) else str(value)


def format_row(row: dict) -> str:
    """One table line; ``-`` where a column has no value (a failed run, no baseline)."""
    return "".join(f"{_cell(row.get(k)):<{w}}" if i < 3 else f"{_cell(row.get(k)):>{w}}"
                   for i, ((_, w), k) in enumerate(zip(HEADER, _KEYS, strict=True)))


def pair_rows(batch: Path, runs: list, meta: list[dict]) -> tuple[list[dict], list[dict], list[str]]:
    """Per network and penetration, the judged row of its cfs-dmpc run against its sumo run;
    the SUMO-reported collisions of the cfs-dmpc runs; the failed runs' last lines."""
    with open(batch / "summary.csv", newline="") as f:
        status = {r["run_id"]: r["status"] for r in csv.DictReader(f)}
    got, failed, failures = {}, {}, []
    for r, m in zip(runs, meta, strict=True):
        key = (m["network"], m["penetration"], m["planner"])
        if status[r.id] == OK:
            got[key] = measure(batch / "runs" / r.id, m["sizes"])
        else:
            tb, last = _traceback(batch / "logs" / f"{r.id}.log")
            failed[key] = (status[r.id], tb)
            failures.append(f"{scenario_name(*key[:2])} {m['planner']}: {status[r.id]}\n{last}")
    rows, collisions = [], []
    for net, pen in dict.fromkeys((m["network"], m["penetration"]) for m in meta):
        row = {"network": net, "penetration": pen}
        bad = {p: failed[net, pen, p] for p in PLANNERS if (net, pen, p) in failed}
        row["tracebacks"] = sum(1 for _, tb in bad.values() if tb)
        if bad:
            row.update(status=f"{'+'.join(p.split('-')[0] for p in bad)} {next(iter(bad.values()))[0]}",
                       done=False)
        else:
            (cfs, listed), (sumo, _) = got[net, pen, PLANNERS[0]], got[net, pen, PLANNERS[1]]
            row.update(status=OK, **judge(cfs, sumo))
            if row["out_of_bounds"] is None:
                row["out_of_bounds"] = "n/a"
            collisions += [{"network": net, "penetration": pen, **c} for c in listed]
        rows.append(row)
    return rows, collisions, failures


def grid_rows(steps: int, sizes=GRID_SIZES) -> list[dict]:
    """``bench sim``'s dense grid at each size (its own process), as table rows."""
    rows = []
    for c, b in sizes:
        m = grid._run(c, b, steps, None)
        row = {"network": f"grid {c}+{b}", "penetration": "", "tracebacks": 0}
        if isinstance(m, str):
            row.update(status="failed", tracebacks=int("Error" in m), done=False)
        else:
            back = 100.0 * m["handed_back"] / max(m["controlled_at_start"], 1)
            row.update(status=f"{m['steps']} steps", departed=m["controlled_at_start"],
                       collisions_own=m["collisions_own"], hand_backs=m["handed_back"],
                       hand_backs_pct=round(back, 2), real_time_factor=m["real_time_factor"],
                       done=m["collisions_own"] == 0 and back <= 1.0)
        rows.append(row)
    return rows


def run(out: Path, duration: float, networks: tuple[str, ...], penetrations: tuple[float, ...],
        grid_steps: int = 0, workers: int = WORKERS, echo: Callable[[str], None] = print) -> dict:
    """Build, run and judge ``networks`` at ``penetrations`` into ``out`` on ``workers`` local
    processes (then the dense grid for ``grid_steps`` measured steps, 0: not); prints as it goes,
    returns the JSON."""
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    sweep_path, meta = prepare(out, duration, networks, penetrations)
    sweep = load_sweep(sweep_path)
    batch = out / "batch"
    run_batch(sweep, batch, workers=workers, resume=True, progress=False)
    rows, collisions, failures = pair_rows(batch, sweep.runs, meta)
    if grid_steps:
        rows += grid_rows(grid_steps)
    _write_csv(out / "bench_networks.csv", COLUMNS, rows)
    _write_csv(out / "collisions_sumo.csv", ("network", "penetration", "time", "collider",
                                             "victim", "type", "footprint_distance_m"), collisions)
    echo(f"bench networks: {len(networks)} networks x penetration {penetrations}, cfs-dmpc "
         f"against sumo, {duration:g} s each, seed {SEED}, {workers} workers; runs in {batch}")
    echo("".join(f"{h:<{w}}" if i < 3 else f"{h:>{w}}" for i, (h, w) in enumerate(HEADER)))
    for r in rows:
        echo(format_row(r))
    echo(LEGEND)
    done = sum(1 for r in rows if r["done"])
    echo(f"done: {done} of {len(rows)} rows")
    for f in failures:
        echo(f"failed: {f}")
    echo(f"SUMO-reported collisions involving a controlled vehicle: {len(collisions)} "
         f"(all in {out / 'collisions_sumo.csv'})")
    for c in collisions[:20]:
        echo(f"  {scenario_name(c['network'], c['penetration'])} t={c['time']:.1f} s "
             f"{c['collider']} / {c['victim']} ({c['type']}): footprint distance "
             f"{_cell(c['footprint_distance_m'])} m")
    if len(collisions) > 20:
        echo(f"  ... and {len(collisions) - 20} more")
    return {"duration_s": duration, "seed": SEED, "networks": list(networks),
            "penetrations": list(penetrations), "grid_steps": grid_steps, "rows": rows,
            "collisions_sumo": collisions}


def _write_csv(path: Path, columns: tuple[str, ...], rows: list[dict]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def main(out: Path, duration: float | None, quick: bool, networks: tuple[str, ...] = (),
         penetrations: tuple[float, ...] = (), grid_steps: int | None = None,
         workers: int = WORKERS) -> None:
    dur = duration if duration is not None else (QUICK_DURATION if quick else DURATION)
    steps = grid_steps if grid_steps is not None else (0 if quick else grid.STEPS)
    print(json.dumps(run(out, dur, networks or corpus.names(), penetrations or PENETRATIONS,
                         steps, workers)))
