"""``bench sim``'s large case: 1000 controlled and 2000 SUMO vehicles on a 10 x 10 grid.

The network is ``netgenerate --grid --grid.number 10 --grid.length 200 -L 2`` (SUMO's default lane
widths, priority junctions, no turnarounds), built into a temporary folder. Demand: ``randomTrips.py``
(seeded, routed, trips of at least :data:`MIN_TRIP` m), every vehicle departing at t = 0 at a free
random position of its first edge (``departPos="random_free"``), so that all are on the grid after
the first step or few, without a warm-up of departures; every third one has the vType ``cav``,
which ``controlled: {vtypes: [cav]}`` takes over when it departs. Planner and sim keys as in
``configs/traffic_highway.yaml`` (with the whole road open: ``lane_keeping`` needs lanes that
continue, a grid's junctions turn). Each size runs in its own process (one co-simulation, one core),
so that its memory is its own (resident at the end of the measured steps, and the peak
``ru_maxrss``): 250 + 500, 500 + 1000 for the growth, then
1000 + 2000 for :data:`STEPS` measured steps after the vehicles are in, and that size again with
``planner.free_first`` off (the solver on every QP).
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml

from ..config import ScenarioConfig
from ..results.writer import RunWriter
from ..scenarios import foreign
from ..scenarios.routes import build_vehicles
from ..scenarios.tools import sumo_home
from ..sim.loop import Loop
from ..sim.sumo.options import SumoOptions
from ..sim.sumo.session import SumoSession

GRID = ("--grid", "--grid.number", "10", "--grid.length", "200", "-L", "2")
MIN_TRIP = 1500.0  # [m]: no trip ends within the run (released 30 m before its end)
STEPS = 100  # measured
WARMUP = 5  # steps before the measured ones: the last insertions
SIZES = ((250, 500), (500, 1000), (1000, 2000))  # controlled, background
TRAFFIC = Path(__file__).resolve().parents[2] / "configs" / "traffic_highway.yaml"


def build(folder: Path, controlled: int, background: int, seed: int = 1) -> tuple[Path, Path]:
    """The grid network and the demand of ``controlled`` + ``background`` vehicles in ``folder``."""
    net = foreign.netgenerate(folder / "grid.net.xml", *GRID)
    n = controlled + background
    trips = folder / "grid.rou.xml"
    subprocess.run([sys.executable, str(sumo_home() / "tools" / "randomTrips.py"),
                    "-n", str(net), "-o", str(folder / "grid.trips.xml"), "-r", str(trips),
                    "--seed", str(seed), "-b", "0", "-e", str(n), "-p", "1",
                    "--min-distance", repr(MIN_TRIP), "--validate"],
                   check=True, capture_output=True)
    root = ET.Element("routes")
    ET.SubElement(root, "vType", id="cav", vClass="passenger")
    ET.SubElement(root, "vType", id="bg", vClass="passenger")
    vehicles = ET.parse(trips).getroot().findall("vehicle")[:n]
    for i, v in enumerate(vehicles):
        v.attrib.update(depart="0", departPos="random_free", departLane="random",
                        type="cav" if i % 3 == 0 and i // 3 < controlled else "bg")
        root.append(v)
    ET.indent(root)
    demand = folder / "demand.rou.xml"
    ET.ElementTree(root).write(demand, encoding="UTF-8")
    return net, demand


def scene(net: Path, demand: Path, steps: int, planner: dict | None = None) -> ScenarioConfig:
    """The grid's config: planner and sim of traffic_highway.yaml (``planner``: keys on top)."""
    base = yaml.safe_load(TRAFFIC.read_text())
    sim = {**{k: v for k, v in base["sim"].items() if k != "duration"},
           "duration": steps * base["sim"]["T_r"], "lane_keeping": False}
    return ScenarioConfig.model_validate({
        "name": "bench_grid", "network": str(net), "planner": {**base["planner"], **(planner or {})},
        "sim": sim,
        "route_files": [str(demand)], "controlled": {"vtypes": ["cav"]},
        "outputs": {"plans": False, "trajectories": "none"}})


def _rss_mb() -> float:
    """This process's resident memory now [MB] (Linux; NaN elsewhere): with SUMO's, which
    ``ru_maxrss`` (the peak) hides behind the start's transient peak at small sizes."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return float("nan")
    return round(pages * resource.getpagesize() / 2**20, 1)


def measure(controlled: int, background: int, steps: int, planner: dict | None = None) -> dict:
    """One size in this process: build, warm up, measure ``steps`` steps. The loop of
    :func:`sumo_cfs.sim.cosim.run`, without its outputs beyond the tables, so that the SUMO /
    planning / bridge split is read at the start and the end of the measured steps."""
    with tempfile.TemporaryDirectory(prefix="sumo_cfs_bench_grid_") as d:
        folder = Path(d)
        t0 = time.perf_counter()
        net, demand = build(folder, controlled, background)
        built = time.perf_counter() - t0
        cfg = scene(net, demand, WARMUP + steps, planner)
        T_r = cfg.sim.T_r
        with RunWriter(folder / "run", plans=False) as writer:
            opts = SumoOptions(net_file=net, route_files=(demand,), step_length=T_r,
                               seed=cfg.sim.seed, tripinfo_output=writer.tmp / "tripinfo.xml")
            with SumoSession.start(opts) as sumo:
                loop = Loop(cfg, net, build_vehicles(cfg, net), sumo, writer,
                            cfg.planner.params(T_r))
                loop.start()
                for _ in range(WARMUP):
                    loop.step()
                n0 = (len(loop.fleet.states), len(loop.background.ids))
                t1 = time.perf_counter()
                st = loop.stats
                before = (st.time_sumo, st.time_planning, st.time_move, st.time_solver)
                for _ in range(steps):
                    loop.step()
                wall = time.perf_counter() - t1
                sumo_s, plan_s, move_s, solver_s = (
                    loop.stats.time_sumo - before[0], loop.stats.time_planning - before[1],
                    loop.stats.time_move - before[2], loop.stats.time_solver - before[3])
                n_ctrl, n_bg = len(loop.fleet.states), len(loop.background.ids)
                rss = _rss_mb()
                own, handed_back = len(loop.stats.collided_own), len(loop.fleet.handed_back)
        start = t1 - t0 - built
    bridge = wall - sumo_s - plan_s
    return {"controlled_at_start": n0[0], "background_at_start": n0[1], "controlled": n_ctrl,
            "background": n_bg, "handed_back": handed_back, "steps": steps, "build_s": round(built, 2),
            "start_s": round(start, 2), "ms_per_step": round(1e3 * wall / steps, 1),
            "real_time_factor": round(steps * T_r / wall, 4),
            "sumo_share": round(sumo_s / wall, 3), "planning_share": round(plan_s / wall, 3),
            "bridge_share": round(bridge / wall, 3),
            "bridge_us_per_vehicle": round(1e6 * bridge / steps / max(n_ctrl, 1), 1),
            "move_us_per_vehicle": round(1e6 * move_s / steps / max(n_ctrl, 1), 1),
            "planning_ms_per_vehicle": round(1e3 * plan_s / steps / max(n_ctrl, 1), 3),
            "sumo_ms_per_step": round(1e3 * sumo_s / steps, 1),
            "solver_ms_per_step": round(1e3 * solver_s / steps, 1),
            "floor_real_time_factor": round(steps * T_r / (sumo_s + solver_s), 3),
            "collisions_own": own,
            "rss_mb": rss, "max_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)}


def _run(c: int, b: int, n: int, planner: dict | None) -> dict | str:
    """One size in its own process: its figures, or the last line of its error."""
    res = subprocess.run([sys.executable, "-m", "sumo_cfs.bench.grid", str(c), str(b), str(n),
                          json.dumps(planner or {})], capture_output=True, text=True)
    if res.returncode:
        return f"failed: {res.stderr.strip().splitlines()[-1:]}"
    return json.loads(res.stdout.strip().splitlines()[-1])


def grid_case(echo: Callable[[str], None], sizes=SIZES, steps: int = STEPS) -> list[dict]:
    """Every size in its own process, the largest measured over ``steps`` steps, and the largest
    again with ``planner.free_first`` off (appended last, ``free_first: false``)."""
    echo(f"5. large grid: netgenerate {' '.join(GRID)}, randomTrips demand departing at t = 0, "
         f"{WARMUP} warm-up steps, then the measured ones; one process per size")
    echo("ctrl / bg: at the start of the measured steps (at the end); handed back to SUMO so far")
    echo(f"{'ctrl':>12}{'bg':>12}{'back':>6}{'steps':>6}{'rtf':>8}{'ms/step':>10}{'sumo':>7}{'plan':>7}"
         f"{'bridge':>8}{'plan ms/veh':>13}{'bridge us/veh':>15}{'of it moveToXY':>16}"
         f"{'rss MB':>8}{'maxrss MB':>11}{'start s':>9}{'own coll':>10}")
    out = []
    runs = [(c, b, steps if i == len(sizes) - 1 else max(steps // 5, 1), None)
            for i, (c, b) in enumerate(sizes)] + [(*sizes[-1], steps, {"free_first": False})]
    for c, b, n, planner in runs:
        m = _run(c, b, n, planner)
        if isinstance(m, str):
            echo(f"{c:>6}{b:>6}: {m}")
            continue
        m["free_first"] = planner is None  # the default, or the run with it off
        out.append(m)
        ctrl = f"{m['controlled_at_start']} ({m['controlled']})"
        bg = f"{m['background_at_start']} ({m['background']})"
        echo(f"{ctrl:>12}{bg:>12}{m['handed_back']:>6}{m['steps']:>6}{m['real_time_factor']:>7.3f}x"
             f"{m['ms_per_step']:>10.1f}{m['sumo_share']:>7.2f}{m['planning_share']:>7.2f}"
             f"{m['bridge_share']:>8.2f}{m['planning_ms_per_vehicle']:>13.3f}"
             f"{m['bridge_us_per_vehicle']:>15.1f}{m['move_us_per_vehicle']:>16.1f}{m['rss_mb']:>8.1f}"
             f"{m['max_rss_mb']:>11.1f}{m['start_s']:>9.1f}{m['collisions_own']:>10d}"
             + ("" if m["free_first"] else "  planner.free_first off"))
    sized = [m for m in out if m["free_first"]]
    if len(sized) >= 2:  # resident memory against the vehicles present: a straight line?
        n = np.array([m["controlled"] + m["background"] for m in sized], dtype=float)
        rss = np.array([m["rss_mb"] for m in sized])
        slope, base = np.polyfit(n, rss, 1)
        worst = float(np.max(np.abs(rss - (base + slope * n))))
        echo(f"memory: resident {base:.1f} MB + {1e3 * slope:.1f} kB per vehicle (least squares over "
             f"the sizes), largest deviation from that line {worst:.1f} MB")
    echo("the floor of one process: SUMO's own step and the QP solvers' update + solve alone, per "
         "step, and the real-time factor if everything else cost nothing (target: at least 1x)")
    echo(f"{'ctrl':>12}{'bg':>12}{'sumo ms':>10}{'solver ms':>11}{'floor rtf':>11}{'rtf':>8}")
    for m in out:
        echo(f"{m['controlled_at_start']:>12}{m['background_at_start']:>12}"
             f"{m['sumo_ms_per_step']:>10.1f}{m['solver_ms_per_step']:>11.1f}"
             f"{m['floor_real_time_factor']:>10.3f}x{m['real_time_factor']:>7.3f}x"
             + ("" if m["free_first"] else "  planner.free_first off"))
    return out


if __name__ == "__main__":
    print(json.dumps(measure(*(int(a) for a in sys.argv[1:4]),
                             json.loads(sys.argv[4]) if len(sys.argv) > 4 else None)))
