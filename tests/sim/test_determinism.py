"""Same config and seed, same trajectories and plans, bit for bit (timing columns aside)."""

from pathlib import Path

import pandas as pd

from sumo_cfs.config import load
from sumo_cfs.sim.cosim import run

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
TIMING = ["planning_ms", "solver_ms"]


def test_two_runs_are_identical(tmp_path):
    cfg, net = load(CONFIGS / "merge.yaml")
    for name in ("a", "b"):
        run(cfg, net, tmp_path / name, steps=100)
    for table in ("trajectories.csv", "plans.csv", "events.csv"):
        assert (tmp_path / "a" / table).read_bytes() == (tmp_path / "b" / table).read_bytes()
    a, b = (pd.read_csv(tmp_path / n / "planner.csv").drop(columns=TIMING) for n in "ab")
    pd.testing.assert_frame_equal(a, b)
