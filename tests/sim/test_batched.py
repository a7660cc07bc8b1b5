"""``planner.batched`` through SUMO: the paper's scenarios and a traffic run give the one-by-one
round's trajectories and plans, bit for bit (the CSVs hold every float's repr)."""

from pathlib import Path

import pytest

from sumo_cfs.scenarios.files import load
from sumo_cfs.sim.cosim import run

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
PAPER = ["unstructured", "intersection", "crossing", "platoon", "merge", "overtake"]


def runs_equal(tmp_path: Path, name: str, over: dict) -> None:
    for batched in (False, True):
        cfg, net = load(CONFIGS / f"{name}.yaml", {**over, "planner.batched": batched})
        run(cfg, net, tmp_path / str(batched))
    for table in ("trajectories.csv", "plans.csv", "events.csv"):
        a, b = (tmp_path / str(x) / table for x in (False, True))
        if a.exists() or b.exists():
            assert a.read_bytes() == b.read_bytes(), table


@pytest.mark.parametrize("name", PAPER)
def test_paper_scenario_batched_equals_one_by_one(tmp_path, name):
    runs_equal(tmp_path, name, {})


def test_traffic_run_batched_equals_one_by_one(tmp_path):
    """SUMO's vehicles as external obstacles, the junction protocol's tickets and holds, deadlocks,
    fallbacks and rejected plans (about 40 controlled vehicles)."""
    over = {"sim.duration": 20.0, "traffic.demand": 1800, "traffic.penetration": 0.7,
            "outputs.trajectories": "all"}
    runs_equal(tmp_path, "traffic_intersection", over)
