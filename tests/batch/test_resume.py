"""A batch killed mid-way (SIGKILL to its process group) is completed by --resume."""

import os
import signal
import subprocess
import sys
import time

import pandas as pd

from .conftest import SHORT, sumo_cfs, write_sweep


def _complete(out) -> dict:
    """Complete run folders: id -> (inode, mtime) of their summary.csv."""
    found = {}
    for f in (out / "runs").glob("*/summary.csv"):
        if not f.parent.name.endswith((".partial", ".old")):
            st = f.stat()
            found[f.parent.name] = (st.st_ino, st.st_mtime_ns)
    return found


def test_resume_after_a_killed_batch_reruns_only_the_rest(tmp_path):
    sweep = write_sweep(tmp_path / "s.yaml", grid={"sim.seed": [0, 1, 2, 3, 4]}, fixed=SHORT)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "sumo_cfs.cli", "batch", str(sweep),
                             "--workers", "1", "--out", str(out), "--quiet"], cwd=tmp_path,
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    try:
        while not _complete(out):
            assert proc.poll() is None, "the batch ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the batch and its worker processes
        proc.wait()
    before = _complete(out)
    assert 1 <= len(before) < 5, before

    killed = pd.read_csv(out / "summary.csv")  # a valid partial summary: every run, some pending
    assert len(killed) == 5 and set(killed.status) <= {"ok", "pending"}
    pending = sorted(set(killed.run_id) - set(before))
    (out / "runs" / f"{pending[-1]}.partial").mkdir(exist_ok=True)  # a stale one, for sure

    again = sumo_cfs("batch", sweep, "--out", out, cwd=tmp_path)
    assert again.returncode == 2 and "pass --resume" in again.stderr, again.stderr

    res = sumo_cfs("batch", sweep, "--workers", "2", "--out", out, "--resume", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().endswith(
        f"5 runs: ok {5 - len(before)}, failed 0, skipped (resumed) {len(before)}; "
        f"summary {out}/summary.csv")
    after = _complete(out)
    assert set(after) == set(killed.run_id)
    for rid, stamp in before.items():
        assert after[rid] == stamp, f"{rid} was run again"
    df = pd.read_csv(out / "summary.csv")
    assert (df.status == "ok").all() and list(df["sim.seed"]) == [0, 1, 2, 3, 4]
    assert df.min_distance.notna().all()
    assert not list((out / "runs").glob("*.partial"))


def test_resume_refuses_a_folder_of_another_sweep(tmp_path):
    out = tmp_path / "out"
    first = write_sweep(tmp_path / "a.yaml", grid={"sim.seed": [0]}, fixed=SHORT)
    assert sumo_cfs("batch", first, "--out", out, cwd=tmp_path).returncode == 0
    other = write_sweep(tmp_path / "b.yaml", grid={"sim.seed": [0]}, fixed={"sim.duration": 0.4})
    res = sumo_cfs("batch", other, "--out", out, "--resume", cwd=tmp_path)
    assert res.returncode == 2 and "different sweep" in res.stderr, res.stderr
    res = sumo_cfs("batch", first, "--out", out, "--resume", cwd=tmp_path)
    assert res.returncode == 0 and "skipped (resumed) 1" in res.stdout, res.stderr
