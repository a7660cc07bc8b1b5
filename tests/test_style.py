"""The code base stays ruff clean."""

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_clean():
    ruff = shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    out = subprocess.run([ruff, "check", "sumo_cfs", "tests"], cwd=ROOT, capture_output=True,
                         text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_planning_core_imports_nothing_from_sumo():
    for path in (ROOT / "sumo_cfs" / "planning").rglob("*.py"):
        text = path.read_text()
        for name in ("libsumo", "traci", "sumolib", "sumo_cfs.sim", "from ..sim"):
            assert f"import {name}" not in text and f"from {name}" not in text, (path, name)
