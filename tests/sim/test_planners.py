"""Each planner of ``planner.kind`` on a bundled scenario in SUMO: a short run of each, safe, and
doing what that planner is for."""

import pandas as pd
import pytest

from sumo_cfs.config import ConfigError
from sumo_cfs.scenarios.files import load
from sumo_cfs.sim.cosim import run

CONFIGS = "configs"


def _run(tmp_path, config: str, **overrides):
    cfg, net = load(f"{CONFIGS}/{config}.yaml", overrides)
    out = tmp_path / cfg.planner.kind
    return run(cfg, net, out).values, out


@pytest.mark.parametrize("kind", ["cfs-dmpc", "mccfs", "orca", "sumo"])
def test_every_planner_forms_the_platoon_without_collision(tmp_path, kind):
    """The paper's platoon: four vehicles from the outer lanes to the middle lane, any planner."""
    summary, out = _run(tmp_path, "platoon", **{"planner.kind": kind, "sim.duration": 4.0})
    assert summary["planner"] == kind
    assert summary["collisions_sumo"] == 0 and summary["collisions_own"] == 0
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    last = traj[traj.controlled == 1].groupby("vehicle_id").tail(1)
    assert len(last) == 4
    assert (last.y.abs() < 0.5).all(), last  # all in the middle lane (y = 0) at the end
    assert (last.x > 50).all()  # and moving on: 4 s at up to 20 m/s from x = 0..18


def test_mccfs_solves_one_problem_per_round_iterated_to_convergence(tmp_path):
    summary, out = _run(tmp_path, "merge", **{"planner.kind": "mccfs", "sim.duration": 2.0})
    assert summary["collisions_own"] == 0 and summary["fallback_plans"] == 0
    stats = pd.read_csv(out / "planner.csv")
    per_round = stats.groupby("time")
    # every vehicle of a round reports the same (shared) CFS iteration count
    assert (per_round.cfs_iterations.nunique() == 1).all()
    assert stats.cfs_iterations.max() <= 50


def test_orca_agents_swap_the_circle_holonomically(tmp_path):
    """Table III's unstructured swap: ORCA's discs keep r + sqrt(l^2 + w^2) apart, all arrive."""
    summary, out = _run(tmp_path, "unstructured", **{"planner.kind": "orca", "sim.duration": 12.0})
    assert summary["vehicles_arrived"] == 3 and summary["all_arrived_s"] != ""
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    wide = traj.pivot_table(index="time", columns="vehicle_id", values=["x", "y"])
    ids = sorted(traj.vehicle_id.unique())
    for i, a in enumerate(ids):
        for b in ids[i + 1:]:
            d = ((wide["x"][a] - wide["x"][b]) ** 2 + (wide["y"][a] - wide["y"][b]) ** 2) ** 0.5
            assert d.min() > 3.0 + (1.9**2 + 1.0**2) ** 0.5 - 0.05
    assert 40.0 <= summary["mean_path_length_m"] < 45.0  # near the 40 m straight line


def test_sumo_drives_the_scenario_vehicles_itself(tmp_path):
    summary, out = _run(tmp_path, "merge", **{"planner.kind": "sumo", "sim.duration": 6.0})
    assert summary["planning_ms_mean"] == "" and summary["consensus_tr"] == ""
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str})
    assert set(events[events.kind == "driven_by_sumo"].vehicle_id) == {"1", "2", "3", "4"}
    assert "taken_over" not in set(events.kind)
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    assert traj.accel.isna().all()  # no commands of ours
    lanes = traj.groupby("vehicle_id").lane_id.agg(["first", "last"])
    assert (lanes["first"] == "highway_2").sum() == 2  # 3 and 4 start in the paper's Lane 0
    # SUMO's lane-change model took at least one of them to the requested middle lane
    assert (lanes["last"] == "highway_1").sum() >= 3


def test_sumo_planner_refuses_free_space_goals():
    with pytest.raises(ConfigError, match="planner sumo: SUMO drives vehicles on lanes only"):
        load(f"{CONFIGS}/unstructured.yaml", {"planner.kind": "sumo"})


def test_planner_by_name_is_short_for_its_kind(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("planner: orca\nvehicles: [{id: a, x: 0, y: 0}]\n")
    cfg, _ = load(path)
    assert cfg.planner.kind == "orca"
    cfg, _ = load(path, {"planner.kind": "mccfs"})
    assert cfg.planner.kind == "mccfs"
