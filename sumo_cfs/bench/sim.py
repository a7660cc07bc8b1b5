"""``sumo_cfs bench sim``: the co-simulation's step time and where it goes, with SUMO in the loop.

Four cases, each a few co-simulations run one after the other in this process (libsumo holds one
simulation per process) into a temporary folder removed at the end, and without ``--quick`` a
fifth, the large grid of :mod:`sumo_cfs.bench.grid` (one process per size):

1. ``controlled``: N vehicles controlled by CFS-DMPC on the bundled highway, no background traffic;
   the step time against N (the slope, in ms per step and controlled vehicle, is fitted), then
   again with ``planner.batched`` (the same plans) and with ``planner.free_first`` off beside it,
   with the real-time factors.
2. ``background``: 10 controlled vehicles and B SUMO vehicles from a generated route file.
3. ``sublane``: case 2 again with SUMO's sublane model on (``sim.lateral_resolution``), set beside
   the off runs of case 2 (the same benchmark run).
4. ``scale``: ``configs/traffic_highway.yaml`` at 1500 veh/h per lane, penetration 0.2, in this
   single process: the real-time factor and the time shares.

Per run: ms per step (the wall time of the stepping loop / steps) and its shares in SUMO's
``simulationStep``, in planning (perception + the coordinator round) and in the bridge (the rest),
from the run summary's ``time_sumo_s`` / ``time_planning_s`` / ``time_bridge_s``, and the planning
time per vehicle and replanning. Case 1's bridge time is set beside that of earlier code
(:mod:`sumo_cfs.bench.baseline`). The controlled vehicles start with the planner and sim
settings of ``configs/traffic_highway.yaml`` at 25 m/s on their own lane,
:data:`SPACING` apart on each lane (staggered by a third of it between the lanes), so that every
neighbour's time-gap footprint is clear and they hardly interact. In cases 2 and 3 they drive at
the front of the road and the background vehicles, which depart at t = 0 evenly spaced on the three
lanes from the road's start to :data:`BG_GAP` behind them (:func:`background_routes`), follow them
without catching up within the run. SUMO delays a departure that has no safe gap, so the vehicles
actually present at the end (``bg``), those still waiting to be inserted (``wait``) and those that
left the road are counted from SUMO's summary output. Prints the tables, then one line of JSON.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import numpy as np
import yaml

from ..config import ScenarioConfig
from ..scenarios.files import load
from ..scenarios.networks import bundled_net
from ..sim.cosim import run as cosim
from .baseline import baseline_bridge
from .batch import load_avg
from .grid import grid_case

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
TRAFFIC = CONFIGS / "traffic_highway.yaml"
LANES_Y = (-4.0, 0.0, 4.0)  # highway_0/1/2 centrelines
X0 = 0.0  # first controlled vehicle of case 1 [m]; the edge runs from x = -100 to 3000
SPACING = 40.0  # between controlled vehicles on one lane [m]: 25 m of time gap at 25 m/s + 2 r + l
SPEED = 25.0  # [m/s]
LANE_START_X = -100.0
ROAD_END_X = 3000.0
END_MARGIN = 80.0  # the controlled vehicles stay this far before the road's end (released at 30 m)
BG_FIRST = 10.0  # the rearmost background departure on its lane [m from the lane's start]
BG_GAP = 150.0  # from the front background vehicle to the rear controlled one [m]
BG_MAX_SPEED = 30.0  # [m/s]
# a car (4.5 m, minGap 2.5) departs at speed v behind one at v iff the gap is >= v * tau (Krauss,
# tau 1 s, equal decelerations): the spacing on a lane must be >= v + 7 m
CAR_LENGTH_GAP = 7.0
SUBLANE = 0.8  # sim.lateral_resolution of the sublane case [m]
N_CONTROLLED_BG = 10  # controlled vehicles of the background cases

FULL = {"n": (10, 50, 100, 200), "b": (0, 100, 200, 400), "steps": 100, "duration": 300.0}
QUICK = {"n": (4, 8), "b": (0, 20), "steps": 10, "duration": 30.0}


def _traffic_yaml() -> dict:
    return yaml.safe_load(TRAFFIC.read_text())


def controlled_vehicles(n: int, x0: float = X0) -> list[dict]:
    """``n`` controlled vehicles: lane ``i % 3``, :data:`SPACING` apart on a lane, staggered by a
    third of it between the lanes, the rearmost at ``x0``."""
    out = []
    for i in range(n):
        lane, k = i % 3, i // 3
        out.append({"id": f"c{i}", "x": x0 + k * SPACING + lane * SPACING / 3, "y": LANES_Y[lane],
                    "speed": SPEED, "target_lane": lane})
    return out


def front_block_x0(n: int, horizon_s: float) -> float:
    """The rearmost x of ``n`` controlled vehicles placed as far ahead as they can be and still be
    on the road, :data:`END_MARGIN` before its end, after ``horizon_s`` seconds at 25 m/s."""
    length = controlled_vehicles(n)[-1]["x"] - X0
    return ROAD_END_X - END_MARGIN - SPEED * horizon_s - length


def scene(n: int, steps: int, lateral_resolution: float | None = None, x0: float = X0,
          planner: dict | None = None) -> ScenarioConfig:
    """The highway with ``n`` controlled vehicles, planner and sim as in traffic_highway.yaml
    (``planner``: keys set on top, e.g. ``planner.batched``)."""
    base = _traffic_yaml()
    base["planner"] = {**base["planner"], **(planner or {})}
    sim = {k: v for k, v in base["sim"].items() if k != "duration"}
    sim["duration"] = steps * sim["T_r"]
    sim["lateral_resolution"] = lateral_resolution
    return ScenarioConfig.model_validate({
        "name": f"bench_n{n}", "network": "highway", "planner": base["planner"], "sim": sim,
        "vehicles": controlled_vehicles(n, x0),
        "outputs": {"plans": False, "trajectories": "none"}})


def background_routes(b: int, path: Path, end_x: float) -> tuple[Path, float]:
    """A route file of ``b`` SUMO cars (4.5 x 1.8 m, maxSpeed 30) departing at t = 0, round-robin
    over the three lanes, evenly spaced from the lane's start to ``end_x``; and their departSpeed.

    That is 25 m/s where the spacing on a lane leaves a safe gap at that speed; a denser queue
    (B = 400 on 2.4 km) departs at 90 % of the speed that its gap allows: traffic that dense cannot
    drive at 25 m/s, and SUMO would hold back each departure without a safe gap (no teleports, so
    for good). They are listed front to back, so each one is checked only against the ones ahead,
    already inserted: SUMO stops trying an edge's remaining departures of a step at the first that
    fails, and back to front almost none of a dense queue would get in at t = 0.
    """
    root = ET.Element("routes")
    ET.SubElement(root, "vType", id="bg", vClass="passenger", length="4.5", width="1.8",
                  maxSpeed=f"{BG_MAX_SPEED:g}")
    ET.SubElement(root, "route", id="bg_route", edges="highway")
    per_lane = -(-b // 3)
    step = (end_x - LANE_START_X - BG_FIRST) / max(per_lane, 1)
    speed = SPEED if step >= SPEED + CAR_LENGTH_GAP else round(0.9 * (step - CAR_LENGTH_GAP), 2)
    cars = sorted(((BG_FIRST + (i // 3 + (i % 3) / 3) * step, i % 3, i) for i in range(b)),
                  reverse=True)
    for pos, lane, i in cars:
        ET.SubElement(root, "vehicle", id=f"bg{i}", type="bg", route="bg_route", depart="0",
                      departLane=str(lane), departPos=f"{pos:.2f}", departSpeed=f"{speed:g}")
    ET.indent(root)
    path.write_text(ET.tostring(root, encoding="unicode") + "\n")
    return path, speed


def _summary_cfg(path: Path, output: Path) -> Path:
    """A .sumocfg that only adds SUMO's summary output (vehicles running / waiting per step)."""
    path.write_text(f'<configuration>\n    <output>\n        <summary-output value="{output}"/>\n'
                    f'    </output>\n</configuration>\n')
    return path


def _last_step(summary_xml: Path) -> dict[str, float]:
    last: dict[str, str] = {}
    for _, el in ET.iterparse(summary_xml):
        if el.tag == "step":
            last = dict(el.attrib)
        el.clear()
    return {k: float(last.get(k, 0)) for k in ("running", "waiting", "arrived")}


def shares(v: dict, steps: int) -> dict[str, float]:
    """ms per step of the stepping loop and its SUMO / planning / bridge shares, from a summary."""
    sumo, plan, bridge = v["time_sumo_s"], v["time_planning_s"], v["time_bridge_s"]
    loop = sumo + plan + bridge
    return {"ms_per_step": round(1e3 * loop / steps, 3), "sumo_ms_per_step": round(1e3 * sumo / steps, 3),
            "sumo_share": round(sumo / loop, 3), "planning_share": round(plan / loop, 3),
            "bridge_share": round(bridge / loop, 3),
            # everything outside planning and SUMO's simulationStep, per controlled vehicle
            "bridge_us_per_vehicle": round(1e6 * bridge / steps / max(int(v["vehicles_controlled"]), 1), 2),
            "planning_ms_per_vehicle": float(v["planning_ms_mean"]),
            "round_ms_mean": float(v["round_ms_mean"])}


def run_scene(cfg: ScenarioConfig, tmp: Path, tag: str, steps: int,
              route_files: tuple[Path, ...] = ()) -> dict:
    """Co-simulate ``cfg`` for ``steps`` steps; the step figures and the vehicles at the end."""
    summary_xml = tmp / f"{tag}.summary.xml"
    sumocfg = _summary_cfg(tmp / f"{tag}.sumocfg", summary_xml)
    v = cosim(cfg, bundled_net("highway"), tmp / tag, steps=steps, route_files=route_files,
              sumocfg=sumocfg).values
    last = _last_step(summary_xml)
    controlled_now = v["vehicles_controlled"] - v["vehicles_arrived"]
    return {**shares(v, steps), "vehicles_controlled": int(v["vehicles_controlled"]),
            "vehicles_background": int(last["running"]) - controlled_now,
            "background_waiting": int(last["waiting"]),
            "background_arrived": int(last["arrived"]),  # left the road (none expected)
            "steps": steps, "collisions_sumo": int(v["collisions_sumo"]),
            "collisions_sumo_controlled": int(v["collisions_sumo_controlled"]),
            "collisions_own": int(v["collisions_own"]), "fallback_plans": int(v["fallback_plans"])}


def _columns(echo: Callable[[str], None], first: str, extra: str = "") -> None:
    echo(f"{first:<10}{'ctrl':>6}{'bg':>6}{'wait':>6}{'ms/step':>10}{'sumo':>7}{'plan':>7}"
         f"{'bridge':>8}{'plan ms/veh':>13}{'round ms':>10}{'bridge us/veh':>15}{extra}")


def _line(echo: Callable[[str], None], key: str, m: dict) -> None:
    echo(f"{key:<10}{m['vehicles_controlled']:>6d}{m['vehicles_background']:>6d}"
         f"{m['background_waiting']:>6d}{m['ms_per_step']:>10.2f}{m['sumo_share']:>7.2f}"
         f"{m['planning_share']:>7.2f}{m['bridge_share']:>8.2f}{m['planning_ms_per_vehicle']:>13.3f}"
         f"{m['round_ms_mean']:>10.2f}{m['bridge_us_per_vehicle']:>15.1f}")


def controlled_case(sizes: tuple[int, ...], steps: int, tmp: Path, echo,
                    against: tuple[str, ...] = ()) -> dict:
    echo(f"1. step time against controlled vehicles N (no background, {steps} steps)")
    _columns(echo, "N")
    out = {}
    for n in sizes:
        m = run_scene(scene(n, steps), tmp, f"n{n}", steps)
        out[f"N{n}"] = m
        _line(echo, f"N{n}", m)
    ns = np.array(sizes, dtype=float)
    ms = np.array([m["ms_per_step"] for m in out.values()])
    slope = float(np.polyfit(ns, ms, 1)[0]) if len(ns) > 1 else float("nan")
    echo(f"slope: {slope:.3f} ms per step and controlled vehicle")
    return {"runs": out, "slope_ms_per_vehicle": round(slope, 4),
            **{key: variant_case(key, planner, label, sizes, steps, tmp, out, echo)
               for key, planner, label in VARIANTS},
            "baseline": baseline_bridge(sizes, steps, tmp, out, echo, against)}


# case 1 again with a planner key set, beside the plain runs: (JSON key, planner keys, label)
VARIANTS = (("batched", {"batched": True}, "planner.batched (the same plans)"),
            ("every_solve", {"free_first": False},
             "planner.free_first off (the solver on every QP, OSQP's plans bit for bit)"))


def variant_case(key: str, planner: dict, label: str, sizes: tuple[int, ...], steps: int,
                 tmp: Path, single: dict, echo) -> dict:
    """Case 1 again with the ``planner`` keys set, beside the plain runs: ms per step, planning
    ms per vehicle, the slopes and the real-time factor at each N."""
    T_r = _traffic_yaml()["sim"]["T_r"]
    echo(f"case 1 with {label}, beside the plain runs")
    echo(f"{'N':<10}{'plain ms':>11}{key + ' ms':>16}{'ratio':>7}{'plan ms/veh':>13}"
         f"{key:>14}{'rtf plain':>11}{'rtf ' + key:>18}")
    out = {}
    for n in sizes:
        m = run_scene(scene(n, steps, planner=planner), tmp, f"n{n}_{key}", steps)
        a = single[f"N{n}"]
        out[f"N{n}"] = {**m, "real_time_factor": round(1e3 * T_r / m["ms_per_step"], 3),
                        "one_by_one_real_time_factor": round(1e3 * T_r / a["ms_per_step"], 3)}
        echo(f"{'N=' + str(n):<10}{a['ms_per_step']:>11.2f}{m['ms_per_step']:>16.2f}"
             f"{a['ms_per_step'] / m['ms_per_step']:>6.2f}x{a['planning_ms_per_vehicle']:>13.3f}"
             f"{m['planning_ms_per_vehicle']:>14.3f}{out[f'N{n}']['one_by_one_real_time_factor']:>10.2f}x"
             f"{out[f'N{n}']['real_time_factor']:>17.2f}x")
    ns = np.array(sizes, dtype=float)
    ms = np.array([m["ms_per_step"] for m in out.values()])
    slope = float(np.polyfit(ns, ms, 1)[0]) if len(ns) > 1 else float("nan")
    echo(f"slope {key}: {slope:.3f} ms per step and controlled vehicle (target 0.15)")
    return {"runs": out, "slope_ms_per_vehicle": round(slope, 4)}


def background_case(sizes: tuple[int, ...], steps: int, tmp: Path, echo,
                    lateral_resolution: float | None = None) -> dict:
    label = "off" if lateral_resolution is None else f"lateral_resolution {lateral_resolution:g}"
    echo(f"B background vehicles asked, {N_CONTROLLED_BG} controlled, sublane model {label}, {steps} "
         f"steps (bg: present at the end, wait: not inserted yet)")
    _columns(echo, "B")
    x0 = front_block_x0(N_CONTROLLED_BG, steps * _traffic_yaml()["sim"]["T_r"])
    out = {}
    tag = "off" if lateral_resolution is None else "on"
    for b in sizes:
        cfg = scene(N_CONTROLLED_BG, steps, lateral_resolution, x0)
        routes, speed = (background_routes(b, tmp / f"bg{b}.rou.xml", x0 - BG_GAP) if b
                         else (None, None))
        m = run_scene(cfg, tmp, f"b{b}_{tag}", steps, (routes,) if routes else ())
        out[f"B{b}"] = {"asked": b, "depart_speed": speed, **m}
        _line(echo, f"B{b}", m)
    speeds = ", ".join(f"B{b}: {m['depart_speed']:g}" for b, m in zip(sizes, out.values(), strict=True)
                       if b)
    if speeds:
        echo(f"background departSpeed [m/s] {speeds}")
    return out


def sublane_table(off: dict, on: dict, echo) -> dict:
    echo(f"the sublane model's cost: lateral_resolution off / {SUBLANE:g}, side by side")
    echo(f"{'B':<10}{'off ms':>9}{'on ms':>9}{'on/off':>8}{'sumo ms off':>13}{'sumo ms on':>12}"
         f"{'share off':>11}{'share on':>10}{'bg off':>8}{'bg on':>7}")
    out = {}
    for key, a in off.items():
        b = on[key]
        ratio = b["ms_per_step"] / a["ms_per_step"]
        out[key] = {"off_ms_per_step": a["ms_per_step"], "on_ms_per_step": b["ms_per_step"],
                    "ratio": round(ratio, 3), "sumo_ms_off": a["sumo_ms_per_step"],
                    "sumo_ms_on": b["sumo_ms_per_step"], "sumo_share_off": a["sumo_share"],
                    "sumo_share_on": b["sumo_share"], "vehicles_background_off": a["vehicles_background"],
                    "vehicles_background_on": b["vehicles_background"]}
        echo(f"{key:<10}{a['ms_per_step']:>9.2f}{b['ms_per_step']:>9.2f}{ratio:>8.2f}"
             f"{a['sumo_ms_per_step']:>13.2f}{b['sumo_ms_per_step']:>12.2f}"
             f"{a['sumo_share']:>11.2f}{b['sumo_share']:>10.2f}{a['vehicles_background']:>8d}"
             f"{b['vehicles_background']:>7d}")
    return out


def scale_case(duration: float, tmp: Path, echo) -> dict:
    """traffic_highway.yaml at 1500 veh/h per lane, penetration 0.2, ``duration`` seconds."""
    cfg, net = load(TRAFFIC, {"traffic.demand": 1500, "traffic.penetration": 0.2,
                              "sim.duration": duration})
    steps = int(round(duration / cfg.sim.T_r))
    cpu0 = time.process_time()
    v = cosim(cfg, net, tmp / "scale").values
    cpu = time.process_time() - cpu0
    m = {**shares(v, steps), "real_time_factor": float(v["real_time_factor"]),
         "sim_time_s": float(v["sim_time_s"]), "wall_s": float(v["wall_s"]),
         "cores_used": round(cpu / v["wall_s"], 3),  # CPU time of this process / wall
         "vehicles_controlled": int(v["vehicles_controlled"]),
         "vehicles_background": int(v["vehicles_background"]), "steps": steps,
         "collisions_sumo": int(v["collisions_sumo"]),
         "collisions_sumo_controlled": int(v["collisions_sumo_controlled"]),
         "collisions_own": int(v["collisions_own"]), "fallback_plans": int(v["fallback_plans"])}
    echo(f"4. scale: traffic_highway.yaml, 1500 veh/h per lane, penetration 0.2, {duration:g} s, "
         f"one process")
    echo(f"{'rtf':>7}{'ctrl':>6}{'bg':>6}{'ms/step':>10}{'sumo':>7}{'plan':>7}{'bridge':>8}"
         f"{'plan ms/veh':>13}{'round ms':>10}{'cores':>7}")
    echo(f"{m['real_time_factor']:>6.2f}x{m['vehicles_controlled']:>6d}{m['vehicles_background']:>6d}"
         f"{m['ms_per_step']:>10.2f}{m['sumo_share']:>7.2f}{m['planning_share']:>7.2f}"
         f"{m['bridge_share']:>8.2f}{m['planning_ms_per_vehicle']:>13.3f}{m['round_ms_mean']:>10.2f}"
         f"{m['cores_used']:>7.2f}")
    echo("target: real-time factor >= 5x")
    return m


def run(quick: bool = False, echo: Callable[[str], None] = print,
        against: tuple[str, ...] = ()) -> dict:
    """Every case; prints the tables as it goes and returns the JSON-able results."""
    size = QUICK if quick else FULL
    steps = size["steps"]
    with tempfile.TemporaryDirectory(prefix="sumo_cfs_bench_sim_") as d:
        tmp = Path(d)
        out: dict = {"quick": quick, "load_avg_1min": load_avg()}
        echo(f"load average before the benchmark: {out['load_avg_1min']} ({os.cpu_count()} CPUs)")
        # the first run in a process compiles (or loads from the cache) the planner's kernels
        run_scene(scene(size["n"][0], 2), tmp, "warm_up", 2)
        echo("warm-up run done (kernels compiled or loaded; not measured)")
        out["controlled"] = controlled_case(size["n"], steps, tmp, echo, against)
        echo("")
        echo("2. step time against background vehicles")
        out["background"] = background_case(size["b"], steps, tmp, echo)
        echo("")
        echo(f"3. case 2 again with the sublane model on (lateral_resolution {SUBLANE:g})")
        on = background_case(size["b"], steps, tmp, echo, lateral_resolution=SUBLANE)
        echo("")
        out["sublane"] = {"lateral_resolution": SUBLANE, "runs": on,
                          "compare": sublane_table(out["background"], on, echo)}
        echo("")
        out["scale"] = scale_case(size["duration"], tmp, echo)
        if not quick:
            echo("")
            out["grid"] = grid_case(echo)
    return out


def main(quick: bool = False, against: tuple[str, ...] = ()) -> None:
    print(json.dumps(run(quick, against=against)))
