"""Run folders that can be trusted: ``--resume`` and ``sumo_cfs check`` verify each run's
manifest.json, ``sumo_cfs plot`` names a damaged run, and ``sumo_cfs run --out`` cannot write into
the folder of a batch that is running."""

import json
import os
import shutil
import subprocess
import sys
import time

import pandas as pd
import pytest

from sumo_cfs.results.manifest import config_hash

from .conftest import PLATOON, SHORT, sumo_cfs, write_sweep


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    """A complete 3-run batch (seeds 0-2 of the short platoon); tests damage copies of it."""
    tmp = tmp_path_factory.mktemp("trusted")
    sweep = write_sweep(tmp / "s.yaml", grid={"sim.seed": [0, 1, 2]}, fixed=SHORT)
    out = tmp / "out"
    res = sumo_cfs("batch", sweep, "--workers", "2", "--out", out, "--quiet", cwd=tmp)
    assert res.returncode == 0, res.stderr
    return sweep, out


def _copy(batch, tmp_path):
    sweep, out = batch
    shutil.copy(sweep, tmp_path / sweep.name)
    shutil.copytree(out, tmp_path / "out")
    runs = sorted(p for p in (tmp_path / "out" / "runs").iterdir())
    return tmp_path / sweep.name, tmp_path / "out", runs


def _damage(runs) -> None:
    """A trajectories.csv cut mid-row, an empty summary.csv, a deleted tripinfo.xml."""
    traj = runs[0] / "trajectories.csv"
    traj.write_bytes(traj.read_bytes()[: traj.stat().st_size // 2 + 7])
    (runs[1] / "summary.csv").write_text("")
    (runs[2] / "tripinfo.xml").unlink()


def test_the_manifest_lists_every_file_and_the_versions(batch):
    _, out = batch
    run = sorted((out / "runs").iterdir())[0]
    body = json.loads((run / "manifest.json").read_text())
    on_disk = {p.name for p in run.iterdir() if p.name != "manifest.json"}
    assert set(body["files"]) == on_disk >= {"summary.csv", "trajectories.csv", "tripinfo.xml"}
    for name, entry in body["files"].items():
        assert entry["size"] == (run / name).stat().st_size
    assert body["versions"]["sumo"] == "SUMO 1.28.0"
    assert body["versions"]["libsumo"] == body["versions"]["traci"] == "1.28.0"
    assert body["versions"]["sumo-cfs"]
    assert body["seed"] == 0 and body["command"][:3] == [sys.executable, "-m",
                                                        "sumo_cfs.batch.worker"]
    config = json.loads((out / "batch.json").read_text())["runs"][0]["config"]
    assert body["config_sha256"] == config_hash(config)


def test_check_finds_damaged_runs(batch, tmp_path):
    _, out, runs = _copy(batch, tmp_path)
    good = sumo_cfs("check", out, cwd=tmp_path)
    assert good.returncode == 0 and good.stdout.strip() == f"{out}: ok (3 runs)", good.stdout
    assert sumo_cfs("check", runs[0], cwd=tmp_path).returncode == 0
    _damage(runs)

    bad = sumo_cfs("check", out, cwd=tmp_path)
    assert bad.returncode == 1, bad.stderr
    lines = bad.stdout.strip().splitlines()
    assert lines == [
        f"{runs[0]}: trajectories.csv has {(runs[0] / 'trajectories.csv').stat().st_size} bytes, "
        f"the manifest says "
        f"{json.loads((runs[0] / 'manifest.json').read_text())['files']['trajectories.csv']['size']}",
        f"{runs[1]}: summary.csv has 0 bytes, the manifest says "
        f"{json.loads((runs[1] / 'manifest.json').read_text())['files']['summary.csv']['size']}",
        f"{runs[2]}: tripinfo.xml is missing"]
    assert bad.stderr.strip() == f"{out}: 3 of 3 runs bad"
    one = sumo_cfs("check", runs[2], cwd=tmp_path)
    assert one.returncode == 1 and one.stdout.strip() == f"{runs[2]}: tripinfo.xml is missing"


def test_resume_reruns_damaged_runs(batch, tmp_path):
    """The reported case: each of the three damages was kept as ok."""
    sweep, out, runs = _copy(batch, tmp_path)
    _damage(runs)
    res = sumo_cfs("batch", sweep, "--workers", "2", "--out", out, "--resume", "--quiet",
                   cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "3 runs: ok 3, failed 0, skipped (resumed) 0" in res.stdout, res.stdout
    for run in runs:
        assert f"sumo_cfs: rerunning {run.name}: " in res.stderr, res.stderr
    assert sumo_cfs("check", out, cwd=tmp_path).returncode == 0
    df = pd.read_csv(out / "summary.csv")
    assert (df.status == "ok").all() and df.min_distance.notna().all()


def test_resume_reruns_a_run_without_a_manifest(batch, tmp_path):
    sweep, out, runs = _copy(batch, tmp_path)
    (runs[1] / "manifest.json").unlink()
    res = sumo_cfs("batch", sweep, "--out", out, "--resume", "--quiet", cwd=tmp_path)
    assert res.returncode == 0 and "ok 1, failed 0, skipped (resumed) 2" in res.stdout, res.stderr
    assert f"rerunning {runs[1].name}: no manifest.json" in res.stderr


def test_check_refuses_what_is_no_run_or_batch(tmp_path):
    (tmp_path / "stuff").mkdir()
    for path in (tmp_path / "stuff", tmp_path / "absent"):
        res = sumo_cfs("check", path, cwd=tmp_path)
        assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
        assert res.stderr.startswith(f"sumo_cfs: error: {path}: not a run folder")


def test_plot_names_a_damaged_run(batch, tmp_path):
    """The summary an earlier --resume wrote for an emptied run: status ok, no values."""
    _, out, runs = _copy(batch, tmp_path)
    df = pd.read_csv(out / "summary.csv", dtype=str, keep_default_na=False)
    own = [c for c in df.columns if c not in ("run_id", "status", "error", "sim.seed")]
    df.loc[1, own] = ""
    df.to_csv(out / "summary.csv", index=False)
    (runs[1] / "summary.csv").write_text("")
    res = sumo_cfs("plot", out, cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr, res.stderr
    assert res.stderr.startswith(f"sumo_cfs: error: {out}/summary.csv: run {runs[1].name}: ")
    assert "sumo_cfs check" in res.stderr


def _wait_for_lock(out, proc, deadline_s: float = 60) -> None:
    deadline = time.monotonic() + deadline_s
    while not ((out / ".lock").is_file() and (out / "batch.json").is_file()
               and (out / ".lock").read_text().strip() == str(proc.pid)):
        assert proc.poll() is None and time.monotonic() < deadline, "the batch ended too early"
        time.sleep(0.02)


def test_run_out_into_a_running_batch_is_refused(tmp_path):
    sweep = write_sweep(tmp_path / "s.yaml", grid={"sim.seed": [0, 1, 2]},
                        fixed={"sim.duration": 2.0})
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "sumo_cfs.cli", "batch", str(sweep),
                             "--workers", "1", "--out", str(out), "--quiet"], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_lock(out, proc)
        target = out / "runs" / "0002-sim.seed=2"
        res = sumo_cfs("run", PLATOON, "--out", target, "--set", "sim.duration=0.2", "--quiet",
                       cwd=tmp_path)
        assert proc.poll() is None, "the batch ended before the run was refused"
        assert res.returncode == 2, res.stderr
        assert res.stderr.strip() == (
            f"sumo_cfs: error: {target}: inside the folder of a running batch, {out} (pid "
            f"{proc.pid}); refusing to write there while it runs, give another --out")
    finally:
        _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err


def test_a_stale_lock_is_taken_over_and_a_foreign_run_is_rerun(batch, tmp_path):
    sweep, out, runs = _copy(batch, tmp_path)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / ".lock").write_text(f"{dead.pid}\n")  # the lock file of a batch that died
    res = sumo_cfs("run", PLATOON, "--out", runs[0], "--set", "sim.duration=0.2", "--quiet",
                   cwd=tmp_path)
    assert res.returncode == 0, res.stderr  # no batch runs there: the folder is the user's to use
    res = sumo_cfs("batch", sweep, "--out", out, "--resume", "--quiet", cwd=tmp_path)
    assert res.returncode == 0 and "ok 1, failed 0, skipped (resumed) 2" in res.stdout, res.stderr
    assert (f"rerunning {runs[0].name}: a run of another config (its config hash differs from "
            "the batch's)") in res.stderr
    assert (out / ".lock").read_text().strip() != str(dead.pid)
    assert os.path.getsize(runs[0] / "trajectories.csv") > 0
