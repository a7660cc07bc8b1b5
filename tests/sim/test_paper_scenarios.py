"""The paper's scenarios run through real SUMO (libsumo) with ``sumo_cfs run``'s code path.

Each test states the paper's figure beside its own bound.
"""

from pathlib import Path

import pandas as pd

from sumo_cfs.config import load
from sumo_cfs.sim.cosim import run

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def run_config(name: str, tmp_path: Path) -> tuple[dict, Path]:
    cfg, net = load(CONFIGS / f"{name}.yaml")
    out = tmp_path / name
    summary = run(cfg, net, out)
    return summary.values, out


def test_platoon_forms_single_file_on_the_middle_lane(tmp_path):
    """Paper: four vehicles form a platoon on Lane 1 at safe distances; consensus in 1 T_r."""
    summary, out = run_config("platoon", tmp_path)
    assert summary["collisions_sumo"] == 0 and summary["collisions_own"] == 0
    assert summary["min_distance"] >= 0.0  # footprints apart (r = 3 is the planner's margin)
    assert summary["consensus_tr"] != "" and int(summary["consensus_tr"]) <= 1  # paper: 1 T_r
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    end = traj[traj.time == traj.time.max()].set_index("vehicle_id").sort_values("x")
    assert (end.y.abs() < 0.1).all()  # all in the middle lane (y = 0)
    assert (end.lane_id == "highway_1").all()
    gaps = end.x.diff().dropna()
    assert (gaps > 2 * 1.9).all()  # single file, bumper to bumper apart
    assert list(end.index) == ["1", "2", "3", "4"]
    for name in ("plans", "planner", "events", "summary"):
        assert not pd.read_csv(out / f"{name}.csv").empty or name == "events"
    assert not (tmp_path / "platoon.partial").exists()
