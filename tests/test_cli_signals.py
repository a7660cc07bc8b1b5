"""SIGINT and SIGTERM stop a real run every time: during OSQP's solves (whose own SIGINT handler
would swallow the signal), during DAQP's (which has none), in SUMO, anywhere; nothing is left, an
earlier result stays as it was.

50 signals go to in-process runs on OSQP and 16 on DAQP (no start-up cost per signal; half of
them with the centralized planner, whose QPs are larger) and 8 to ``sumo_cfs run`` processes (exit
status, the one line on stderr). Each is sent at a random moment 0.02-0.6 s into the run's stepping
loop; about one SIGINT in six lands inside an OSQP solve (some after OSQP's last check of its flag,
where the status still says ``solved``), so a swallowed one would fail the test almost surely; the
flag itself is tested deterministically in ``tests/test_interrupt.py``.
"""

import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from sumo_cfs.interrupt import Interrupted, stop_on_signals
from sumo_cfs.scenarios.files import load
from sumo_cfs.sim.cosim import run

ROOT = Path(__file__).resolve().parents[1]
MERGE = ROOT / "configs" / "merge.yaml"
LONG = {"sim.duration": 60.0}  # far longer than any delay: a swallowed signal runs to its end
SIGNALS = (signal.SIGINT, signal.SIGTERM)


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(f.relative_to(folder)): f.read_bytes() for f in sorted(folder.rglob("*"))
            if f.is_file()}


def earlier_result(tmp_path: Path) -> tuple[Path, dict[str, bytes]]:
    """A complete result in ``tmp_path/out`` that no interrupted run may touch."""
    cfg, net = load(MERGE)
    out = tmp_path / "out"
    run(cfg, net, out, steps=2)
    return out, snapshot(out)


@pytest.mark.parametrize("solver, signals", [("osqp", 50), ("daqp", 16)])
def test_signals_in_process_stop_every_run_and_leave_nothing(tmp_path, solver, signals):
    out, before = earlier_result(tmp_path)
    configs = [load(MERGE, {**LONG, "planner.kind": kind, "planner.solver": solver})
               for kind in ("cfs-dmpc", "mccfs")]
    rng = random.Random(12)
    for i in range(signals):
        sig = SIGNALS[i % 2]
        cfg, net = configs[(i // 2) % 2]
        delay = rng.uniform(0.02, 0.6)
        timer = threading.Timer(delay, os.kill, (os.getpid(), sig))

        def first_step(done: int, total: int, timer=timer) -> None:
            if done == 1:
                timer.start()

        with stop_on_signals():
            try:
                run(cfg, net, out, progress=first_step)
                pytest.fail(f"signal {sig.name} after {delay:.2f} s was swallowed: the run ended")
            except Interrupted as exc:
                assert exc.signum == sig and exc.t is not None and 0 < exc.t < 60
            finally:
                timer.join()  # the signal has been handled here, never by pytest
        assert sorted(p.name for p in tmp_path.iterdir()) == ["out"], f"signal {i}: left files"
        assert snapshot(out) == before, f"signal {i}: the earlier result changed"


def _start(out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "sumo_cfs", "run", str(MERGE), "--out", str(out), "--quiet",
         "--set", "sim.duration=60"], cwd=out.parent, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True)


def test_signals_to_the_run_command_give_one_line_and_exit_130_or_143(tmp_path):
    out, before = earlier_result(tmp_path)
    rng = random.Random(3)
    started = out.with_name("out.partial") / "sumo_command.txt"  # the stepping loop is next
    for i in range(8):
        sig = SIGNALS[i % 2]
        proc = _start(out)
        deadline = time.monotonic() + 60
        while not started.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(rng.uniform(0.02, 0.6))
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=60)
        assert proc.returncode == 128 + sig, (sig, proc.returncode, stderr)
        lines = stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in stderr, stderr
        assert re.fullmatch(rf"sumo_cfs: interrupted \({sig.name}\) at t = \d+\.\d\d s; nothing "
                            rf"written to {re.escape(str(out))}", lines[0]), lines[0]
        assert "results in" not in stdout
        assert sorted(p.name for p in tmp_path.iterdir()) == ["out"], f"signal {i}: left files"
        assert snapshot(out) == before, f"signal {i}: the earlier result changed"
