"""``sumo_cfs bench batch``: how the batch engine's local pool scales from one worker to two.

A temporary sweep of ``runs`` short runs of ``configs/platoon.yaml`` (a grid over ``sim.seed``,
``sim.duration`` fixed so that one run takes about 2-3 s of wall time including its process start;
``--quick``: shorter runs) runs twice with :func:`~sumo_cfs.batch.engine.run_batch`, on 1 worker
and on 2 workers, each into a fresh folder; everything is removed at the end. It reports both
walls, the mean wall of one run (its worker process, as the engine measures it) and the ratio of
the 2-worker wall to the 1-worker wall (ideal 0.5; target <= 0.6). Prints the table, then one line
of JSON.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import yaml

from ..batch.engine import OK, run_batch
from ..batch.sweep import load_sweep

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
BASE = CONFIGS / "platoon.yaml"
DURATION = 12.0  # [s] of simulated time per run: about 2.4 s of wall (50 steps per second)
QUICK_DURATION = 2.0
TARGET_RATIO = 0.6


def load_avg() -> float | None:
    """The 1-minute load average before the benchmark: other processes competing for the cores."""
    try:
        return round(os.getloadavg()[0], 2)
    except (AttributeError, OSError):
        return None


def write_sweep(path: Path, runs: int, duration: float) -> Path:
    spec = {"base": str(BASE), "grid": {"sim.seed": list(range(runs))},
            "fixed": {"sim.duration": duration}, "timeout_s": 600}
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def measure(sweep_path: Path, out: Path, workers: int) -> dict:
    """Run the sweep on ``workers`` local workers into ``out``: the wall and the runs' outcomes."""
    sweep = load_sweep(sweep_path)
    walls: list[float] = []

    def done(_run, res: dict) -> None:
        if res["status"] == OK:
            walls.append(float(res["wall_s"]))

    t0 = time.perf_counter()
    res = run_batch(sweep, out, workers=workers, progress=False, on_done=done)
    wall = time.perf_counter() - t0
    return {"workers": workers, "runs": res.total, "ok": res.ok, "failed": res.failed,
            "wall_s": round(wall, 3),
            "run_wall_mean_s": round(sum(walls) / len(walls), 3) if walls else float("nan")}


def run(runs: int = 40, quick: bool = False, echo: Callable[[str], None] = print) -> dict:
    """Both batches; prints the table as it goes and returns the JSON-able results."""
    duration = QUICK_DURATION if quick else DURATION
    with tempfile.TemporaryDirectory(prefix="sumo_cfs_bench_batch_") as d:
        tmp = Path(d)
        sweep = write_sweep(tmp / "bench_batch.yaml", runs, duration)
        out: dict = {"runs": runs, "sim_duration_s": duration, "base": BASE.name,
                     "cpu_count": os.cpu_count(), "load_avg_1min": load_avg()}
        echo(f"{runs} runs of {BASE.name}, sim.duration {duration:g} s, on a local pool "
             f"({os.cpu_count()} CPUs, load average {out['load_avg_1min']})")
        echo(f"{'workers':<9}{'runs':>6}{'ok':>6}{'failed':>8}{'wall s':>10}{'run wall s':>12}")
        for workers in (1, 2):
            m = measure(sweep, tmp / f"workers{workers}", workers)
            out[f"workers_{workers}"] = m
            echo(f"{workers:<9d}{m['runs']:>6d}{m['ok']:>6d}{m['failed']:>8d}{m['wall_s']:>10.2f}"
                 f"{m['run_wall_mean_s']:>12.2f}")
    ratio = out["workers_2"]["wall_s"] / out["workers_1"]["wall_s"]
    out["ratio"] = round(ratio, 3)
    out["target_ratio"] = TARGET_RATIO
    echo(f"wall 2 workers / 1 worker: {ratio:.2f} (ideal 0.5, target <= {TARGET_RATIO:g})")
    return out


def main(runs: int = 40, quick: bool = False) -> None:
    print(json.dumps(run(runs, quick)))
