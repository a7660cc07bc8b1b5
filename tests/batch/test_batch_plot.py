"""``sumo_cfs plot DIR`` on a batch folder: metric-versus-key curves, one line per planner."""

import json

import pandas as pd
import pytest

from sumo_cfs.results.batch_plot import plot_batch
from sumo_cfs.results.plot import PlotError

from .conftest import sumo_cfs

PNG = b"\x89PNG\r\n\x1a\n"


def _batch_folder(path):
    """A batch folder as `sumo_cfs batch` leaves it, with made-up metrics."""
    rows = []
    for kind in ("cfs-dmpc", "sumo"):
        for demand in (600, 1200, 1800):
            for seed in (0, 1, 2):
                rows.append({"run_id": f"{len(rows):04d}", "status": "ok", "error": "",
                             "planner.kind": kind, "route.demand_veh_h": demand, "sim.seed": seed,
                             "planner": kind, "collisions_own": int(kind == "sumo") * seed,
                             "min_distance": 3 - demand / 1000 + 0.1 * seed,
                             "mean_speed": 20 - demand / 200 - seed,
                             "planning_ms_mean": "" if kind == "sumo" else 1 + demand / 1e3})
    rows[4]["status"], rows[4]["error"] = "failed", "SUMO: boom"
    path.mkdir()
    pd.DataFrame(rows).to_csv(path / "summary.csv", index=False)
    (path / "sweep.yaml").write_text("base: x.yaml\n")
    (path / "batch.json").write_text(json.dumps(
        {"swept": ["planner.kind", "route.demand_veh_h", "sim.seed"]}))
    return path


def test_batch_plot_writes_a_png_from_a_summary(tmp_path):
    folder = _batch_folder(tmp_path / "b")
    out = plot_batch(folder)
    assert out == folder / "summary.png" and out.read_bytes()[:8] == PNG
    assert not list(folder.glob("*.partial*"))
    assert plot_batch(folder, tmp_path / "new" / "b.jpg").read_bytes()[:3] == b"\xff\xd8\xff"
    with pytest.raises(PlotError, match="unknown image format '.pgn'"):
        plot_batch(folder, tmp_path / "b.pgn")
    (tmp_path / "file").write_text("")
    with pytest.raises(PlotError, match="is a file, not a folder"):
        plot_batch(folder, tmp_path / "file" / "b.png")
    other = plot_batch(folder, tmp_path / "x.png", x="sim.seed", metrics=["mean_speed"])
    assert other.read_bytes()[:8] == PNG
    with pytest.raises(PlotError, match="--x nope: not a swept key"):
        plot_batch(folder, x="nope")
    with pytest.raises(PlotError, match="--metric teleports: not a numeric column"):
        plot_batch(folder, metrics=["teleports"])
    (folder / "summary.csv").write_bytes(b"\xff\xfe\n")
    with pytest.raises(PlotError, match="summary.csv: not a readable table"):
        plot_batch(folder)


def test_plot_command_on_a_real_batch_folder(local_batch, tmp_path):
    out, _ = local_batch
    res = sumo_cfs("plot", out, "--out", tmp_path / "batch.png", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    data = (tmp_path / "batch.png").read_bytes()
    assert res.stdout.strip() == str(tmp_path / "batch.png") and data[:8] == PNG
    assert len(data) > 20_000
    res = sumo_cfs("plot", out, "--x", "sim.sed", cwd=tmp_path)
    assert res.returncode == 2 and "--x sim.sed: not a swept key" in res.stderr
    run = next((out / "runs").iterdir())  # a run folder inside keeps the trajectory plot
    res = sumo_cfs("plot", run, cwd=tmp_path)
    assert res.returncode == 0 and (run / "trajectories.png").is_file(), res.stderr
