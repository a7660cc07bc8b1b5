"""What a run writes: a run of duration D covers [0, D] on SUMO's own clock, the files name their
final paths, and the summary line reads as English."""

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pandas as pd
from click.testing import CliRunner

from sumo_cfs.cli import main
from sumo_cfs.scenarios.files import load
from sumo_cfs.sim.cosim import RunSummary, run

MERGE = Path(__file__).resolve().parents[2] / "configs" / "merge.yaml"


def test_a_run_of_duration_d_covers_zero_to_d_with_d_over_t_r_rounds(tmp_path):
    cfg, net = load(MERGE, {"sim.duration": 0.2})  # T_r = 0.02: 10 rounds
    out = tmp_path / "r"
    summary = run(cfg, net, out).values
    traj = pd.read_csv(out / "trajectories.csv")
    rounds = sorted(set(pd.read_csv(out / "planner.csv").time))
    assert traj.time.min() == 0.0 and traj.time.max() == 0.2
    assert len(rounds) == 10 and rounds[0] == 0.0 and math.isclose(rounds[-1], 0.18)
    assert summary["sim_time_s"] == 0.2
    command = (out / "sumo_command.txt").read_text()
    assert ".partial" not in command and f"{out}/tripinfo.xml" in command


def test_our_times_are_sumos_for_the_same_state(tmp_path):
    """SUMO stamps a collision (and a trip) with the begin of its step; our rows use the same
    clock: the collider's front bumper in SUMO's collision output is where our row puts it."""
    cfg, net = load(MERGE, {"sim.duration": 0.6, "planner.kind": "mccfs"})  # collides at 0.44
    out = tmp_path / "r"
    run(cfg, net, out)
    hits = ET.parse(out / "sumo_collisions.xml").getroot().findall("collision")
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str})
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    assert hits
    for hit in hits:
        t, vid = float(hit.get("time")), hit.get("collider")
        assert ((events.kind == "collision_sumo") & (events.time == t) & (events.vehicle_id == vid)).any()
        row = traj[(traj.time == t) & (traj.vehicle_id == vid)].iloc[0]
        fx, fy = (float(v) for v in hit.get("colliderFront").split(","))
        l = cfg.planner.l
        assert math.hypot(row.x + l * math.cos(row.heading) - fx,
                          row.y + l * math.sin(row.heading) - fy) < 0.05


def test_steps_as_many_as_the_duration_end_at_the_duration(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, ["run", str(MERGE), "--out", "r", "--quiet", "--steps",
                                       "5", "--set", "sim.duration=0.1"])
    assert result.exit_code == 0, result.stderr
    assert pd.read_csv(tmp_path / "r" / "trajectories.csv").time.max() == 0.1


def test_the_summary_line_says_no_consensus_and_faster_or_slower_than_real_time():
    values = {"scenario": "s", "planner": "cfs-dmpc", "vehicles_controlled": 2, "collisions_sumo": 0,
              "collisions_own": 0, "min_distance": 3.0, "r": 3.0, "planning_ms_mean": 0.5,
              "wall_s": 1.0, "consensus_tr": "", "real_time_factor": 2.7}
    line = RunSummary(values).line()
    assert "no consensus" in line and "2.7x faster than real time" in line
    line = RunSummary({**values, "consensus_tr": 4, "real_time_factor": 0.4}).line()
    assert "consensus in 4 T_r" in line and "2.5x slower than real time" in line
