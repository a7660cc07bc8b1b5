"""Killing only the main batch process ends its workers; a live batch locks its folder; a complete
run folder is ok whatever its worker did."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from sumo_cfs.batch.engine import run_task
from sumo_cfs.batch.worker import PARENT_ENV
from sumo_cfs.results.manifest import write_manifest

from .conftest import PLATOON, sumo_cfs, write_sweep

WAIT_S = 60  # a bound on waiting for a state, never an assertion on how fast it comes


def _workers(out: Path) -> dict[int, str]:
    """Live worker processes of the batch in ``out``: pid -> its run folder (from /proc; a zombie
    has an empty cmdline and does not count)."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            args = [a.decode(errors="replace") for a in (entry / "cmdline").read_bytes().split(b"\0")]
        except OSError:
            continue
        if "sumo_cfs.batch.worker" in args:
            runs = [a for a in args if a.startswith(f"{out}{os.sep}")]
            if runs:
                found[int(entry.name)] = runs[0]
    return found


def _wait(cond, what: str) -> None:
    deadline = time.monotonic() + WAIT_S
    while not cond():
        assert time.monotonic() < deadline, f"no {what} after {WAIT_S} s"
        time.sleep(0.02)


def _start(sweep: Path, out: Path, workers: int) -> subprocess.Popen:
    """The batch in its own session (its process group id is its pid, for the clean-up)."""
    return subprocess.Popen([sys.executable, "-m", "sumo_cfs.cli", "batch", str(sweep), "--workers",
                             str(workers), "--out", str(out), "--quiet"], cwd=sweep.parent,
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def _running(proc: subprocess.Popen, out: Path, n: int) -> dict[int, str]:
    def seen() -> bool:
        assert proc.poll() is None, f"the batch ended before {n} workers ran: {proc.stderr.read()}"
        return len(_workers(out)) >= n

    _wait(seen, f"{n} running workers")
    return _workers(out)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_killing_the_batch_ends_its_workers_and_resume_completes(tmp_path, sig):
    # runs of a few seconds of wall time: in flight when the batch is killed, and an orphan would
    # still complete its run well within WAIT_S
    sweep = write_sweep(tmp_path / "s.yaml", grid={"sim.seed": [0, 1, 2]},
                        fixed={"sim.duration": 8.0})
    out = tmp_path.resolve() / "out"
    proc = _start(sweep, out, workers=2)
    try:
        in_flight = set(_running(proc, out, 2).values())
        # the main process only; SIGTERM through a thread other than the main one (Linux: kill() of
        # a thread id delivers the process's signal to that thread), as the kernel may choose
        threads = sorted(int(t) for t in os.listdir(f"/proc/{proc.pid}/task"))
        os.kill(proc.pid if sig == signal.SIGKILL else threads[-1], sig)
        rc = proc.wait(timeout=WAIT_S)
        stderr = proc.stderr.read()
        _wait(lambda: not _workers(out), "end of the workers")
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)  # what a failure left
    for run in in_flight:  # killed, not finished by an orphan
        assert not (Path(run) / "summary.csv").exists(), f"{run} was completed after the kill"
    df = pd.read_csv(out / "summary.csv")
    complete = {rid for rid in df.run_id if (out / "runs" / rid / "summary.csv").is_file()}
    assert set(df.status) <= {"ok", "pending"}
    if sig == signal.SIGTERM:
        assert rc == 143, stderr
        lines = stderr.strip().splitlines()
        assert len(lines) == 1 and "terminated (SIGTERM)" in lines[0] and "--resume" in lines[0]
        assert set(df.run_id[df.status == "ok"]) == complete
        assert not list((out / "runs").glob("*.partial"))
    else:
        assert rc == -signal.SIGKILL

    res = sumo_cfs("batch", sweep, "--workers", "2", "--out", out, "--resume", cwd=tmp_path)
    assert res.returncode == 0, res.stderr  # the dead batch's lock does not block
    df = pd.read_csv(out / "summary.csv")
    assert (df.status == "ok").all() and len(df) == 3
    assert not list((out / "runs").glob("*.partial"))


def test_a_second_batch_on_a_live_folder_is_refused(tmp_path):
    # a run far longer than the checks, ended by the SIGTERM at the end (the planner got faster:
    # a 30 s run once ended before the second batch started, and that one then found it complete)
    sweep = write_sweep(tmp_path / "s.yaml", grid={"sim.seed": [0]}, fixed={"sim.duration": 600.0})
    out = tmp_path.resolve() / "out"
    proc = _start(sweep, out, workers=1)
    try:
        _running(proc, out, 1)
        for extra in ([], ["--resume"]):
            res = sumo_cfs("batch", sweep, "--out", out, *extra, cwd=tmp_path)
            lines = res.stderr.strip().splitlines()
            assert res.returncode == 2 and len(lines) == 1, res.stderr
            assert f"{out}: another batch is running in this folder (pid {proc.pid})" in lines[0]
        os.kill(proc.pid, signal.SIGTERM)
        assert proc.wait(timeout=WAIT_S) == 143
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)


def test_a_complete_run_folder_is_ok_whatever_its_worker_did(tmp_path):
    run_dir = tmp_path / "run"
    bad = run_task(str(PLATOON), str(run_dir), "not json", None)  # the worker exits 3 at once
    assert bad["status"] == "failed" and bad["returncode"] == 3
    assert bad["error"].startswith("overrides are not valid JSON")
    run_dir.mkdir()
    (run_dir / "summary.csv").write_text("scenario,min_distance\nplatoon,3.5\n")
    res = run_task(str(PLATOON), str(run_dir), "not json", None)  # a summary alone is no run
    assert res["status"] == "failed" and res["error"].startswith("overrides are not valid"), res
    write_manifest(run_dir, {"config_sha256": "c0ffee"})  # completed by another process
    res = run_task(str(PLATOON), str(run_dir), "not json", None, config_sha256="c0ffee")
    assert res["status"] == "ok" and res["returncode"] == 3 and res["error"] == ""
    assert res["row"] == {"scenario": "platoon", "min_distance": "3.5"}
    res = run_task(str(PLATOON), str(run_dir), "not json", None, config_sha256="another")
    assert res["status"] == "failed"  # complete, but a run of another config


def test_a_worker_whose_parent_is_already_gone_kills_itself():
    """The start-up race of the parent-death signal: the parent died before the worker set it."""
    env = {**os.environ, PARENT_ENV: str(os.getpid())}  # not the worker's parent: the shell is
    res = subprocess.run(["sh", "-c", f'"{sys.executable}" -m sumo_cfs.batch.worker a b "{{}}"; '
                          'echo "$?"'], env=env, capture_output=True, text=True, timeout=WAIT_S)
    assert res.stdout.strip() == str(128 + signal.SIGKILL), res.stderr


def test_the_parent_watchdog_kills_an_orphan():
    """The watchdog of platforms without prctl, here run directly: a process whose parent ends."""
    grandchild = ("import os; from sumo_cfs.batch.worker import _watch_parent; "
                  "print(os.getpid(), flush=True); _watch_parent(os.getppid(), 0.02)")
    child = (f"import subprocess, sys; p = subprocess.Popen([sys.executable, '-c', {grandchild!r}], "
             "stdout=subprocess.PIPE, text=True); print(p.stdout.readline().strip())")
    res = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True,
                         timeout=WAIT_S)
    pid = int(res.stdout)
    try:
        _wait(lambda: not Path(f"/proc/{pid}/cmdline").is_file()
              or not Path(f"/proc/{pid}/cmdline").read_bytes(), "end of the orphan")
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
