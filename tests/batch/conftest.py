"""Shared by the batch tests: a CLI runner, sweep files over the bundled platoon, one local batch."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
PLATOON = ROOT / "configs" / "platoon.yaml"
SHORT = {"sim.duration": 0.5}  # 25 steps of the platoon: well under a second per run
# hang guards, not timings: the first runs of a fresh install compile the planner's kernels


def sumo_cfs(*args: str, cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sumo_cfs.cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


def write_sweep(path: Path, **spec) -> Path:
    spec.setdefault("base", str(PLATOON))
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


GRID = {"planner.kind": ["cfs-dmpc"], "planner.H": [15, 20], "sim.seed": [0, 1]}


@pytest.fixture(scope="session")
def local_batch(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """The 4-run GRID sweep run once on the local executor with 2 workers."""
    tmp = tmp_path_factory.mktemp("local_batch")
    sweep = write_sweep(tmp / "grid.yaml", grid=GRID, fixed=SHORT, timeout_s=600)
    out = tmp / "out"
    res = sumo_cfs("batch", sweep, "--workers", "2", "--out", out, cwd=tmp)
    return out, res
