"""``sumo_cfs plot`` on a real run folder."""

import subprocess
import sys
from pathlib import Path

from sumo_cfs.config import load
from sumo_cfs.sim.cosim import run

ROOT = Path(__file__).resolve().parents[1]


def test_plot_writes_a_png_of_a_run(tmp_path):
    cfg, net = load(ROOT / "configs" / "crossing.yaml", {"sim.tracking": "ideal", "sim.T_r": 0.1})
    out = tmp_path / "crossing"
    run(cfg, net, out)
    res = subprocess.run([sys.executable, "-m", "sumo_cfs.cli", "plot", str(out)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    png = out / "trajectories.png"
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert not list(out.glob("*.partial.png"))


def test_plot_refuses_a_folder_without_a_complete_run(tmp_path):
    res = subprocess.run([sys.executable, "-m", "sumo_cfs.cli", "plot", str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "no summary.csv" in res.stderr
    assert "Traceback" not in res.stderr
