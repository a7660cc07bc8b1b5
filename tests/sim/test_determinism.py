"""Same config and seed, same trajectories and plans, bit for bit (timing columns aside)."""

from pathlib import Path

import pandas as pd

from sumo_cfs.scenarios.files import load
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


def test_two_traffic_runs_are_identical_and_a_seed_changes_the_departures(tmp_path):
    """SUMO's flows, the cav draw and the planners' reaction to SUMO's vehicles repeat exactly."""
    over = {"sim.duration": 20.0, "traffic.demand": 1200, "traffic.penetration": 0.5,
            "outputs.trajectories": "all"}
    for name, seed in (("a", 0), ("b", 0), ("c", 1)):
        cfg, net = load(CONFIGS / "traffic_highway.yaml", {**over, "sim.seed": seed})
        run(cfg, net, tmp_path / name)
    for table in ("trajectories.csv", "events.csv"):
        assert (tmp_path / "a" / table).read_bytes() == (tmp_path / "b" / table).read_bytes()
    assert (tmp_path / "a" / "events.csv").read_bytes() != (tmp_path / "c" / "events.csv").read_bytes()
