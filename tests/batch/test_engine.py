"""Real batches: local pool, a dask cluster, failing and timed-out runs (each run in its own process)."""

import json
import logging

import pandas as pd
import pytest

from .conftest import GRID, SHORT, sumo_cfs, write_sweep

IDS = ["0000-planner.kind=cfs-dmpc+planner.H=15+sim.seed=0",
       "0001-planner.kind=cfs-dmpc+planner.H=15+sim.seed=1",
       "0002-planner.kind=cfs-dmpc+planner.H=20+sim.seed=0",
       "0003-planner.kind=cfs-dmpc+planner.H=20+sim.seed=1"]
DETERMINISTIC = ["collisions_own", "collisions_sumo", "min_distance", "total_cost", "consensus_tr"]


def _check_batch(out, res):
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().splitlines()[-1] == (
        f"4 runs: ok 4, failed 0, skipped (resumed) 0; summary {out}/summary.csv")
    df = pd.read_csv(out / "summary.csv")
    assert list(df.run_id) == IDS and (df.status == "ok").all() and df.error.isna().all()
    assert list(df.columns[:6]) == ["run_id", "status", "error", *GRID]
    assert list(df["planner.H"]) == [15, 15, 20, 20] and list(df["sim.seed"]) == [0, 1, 0, 1]
    assert list(df.seed) == [0, 1, 0, 1] and (df.scenario == "platoon").all()  # the runs' own
    assert {"min_distance", "planning_ms_mean", "wall_s"} <= set(df.columns)
    for rid in IDS:
        assert (out / "runs" / rid / "summary.csv").is_file()
        assert (out / "runs" / rid / "trajectories.csv").is_file()
    assert not list((out / "runs").glob("*.partial"))
    assert (out / "sweep.yaml").is_file() and json.loads((out / "batch.json").read_text())["swept"]
    return df


def test_local_batch_writes_one_summary_row_per_run(local_batch):
    out, res = local_batch
    df = _check_batch(out, res)
    cfg = (out / "runs" / IDS[3] / "config.yaml").read_text()
    assert "H: 20" in cfg and "seed: 1" in cfg and "duration: 0.5" in cfg
    assert (df.sim_time_s < 1).all()
    med = pd.read_csv(out / "summary_median.csv")  # one row per H, the median over the seeds
    assert list(med["planner.H"]) == [15, 20] and list(med.runs) == [2, 2]
    by_h = df.groupby("planner.H").planning_ms_mean.median()
    assert list(med.planning_ms_mean) == pytest.approx(list(by_h))


def test_distributed_batch_gives_the_same_summary(local_batch, tmp_path):
    import distributed
    sweep = write_sweep(tmp_path / "grid.yaml", grid=GRID, fixed=SHORT, timeout_s=600)
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        res = sumo_cfs("batch", sweep, "--scheduler", cluster.scheduler_address, "--out", out,
                       cwd=tmp_path)
    df = _check_batch(out, res)
    local = pd.read_csv(local_batch[0] / "summary.csv")
    pd.testing.assert_frame_equal(df[DETERMINISTIC], local[DETERMINISTIC])


def test_a_failing_run_is_recorded_and_the_others_complete(tmp_path):
    off_road = [{"id": "a", "x": 500, "y": 300}]  # valid config, but no lane there: fails at run time
    sweep = write_sweep(tmp_path / "s.yaml", runs=[{"sim.seed": 0}, {"vehicles": off_road},
                                                   {"sim.seed": 1}], fixed=SHORT)
    out = tmp_path / "out"
    res = sumo_cfs("batch", sweep, "--workers", "2", "--out", out, cwd=tmp_path)
    assert res.returncode == 1, res.stderr
    assert res.stdout.strip().endswith(
        f"3 runs: ok 2, failed 1, skipped (resumed) 0; summary {out}/summary.csv")
    df = pd.read_csv(out / "summary.csv")
    assert list(df.status) == ["ok", "failed", "ok"]
    bad = df.iloc[1]
    assert bad.error == "scenario: vehicles[0]: vehicle a: no lane within 10 m of (500.0, 300.0)"
    assert pd.isna(bad.min_distance) and df.min_distance.notna().sum() == 2
    failed_id = bad.run_id
    assert not (out / "runs" / failed_id).exists()
    assert not (out / "runs" / f"{failed_id}.partial").exists()
    assert "no lane within 10 m" in (out / "logs" / f"{failed_id}.log").read_text()


def test_a_run_over_its_timeout_is_killed_and_recorded(tmp_path):
    sweep = write_sweep(tmp_path / "s.yaml", grid={"sim.seed": [0]}, fixed={"sim.duration": 60},
                        timeout_s=1.5)  # killed mid-run, its partial folder written
    out = tmp_path / "out"
    res = sumo_cfs("batch", sweep, "--out", out, cwd=tmp_path)
    assert res.returncode == 1, res.stderr
    df = pd.read_csv(out / "summary.csv")
    assert list(df.status) == ["timeout"] and list(df.error) == ["timed out after 1.5 s"]
    assert not list((out / "runs").iterdir())  # nothing partial left behind
