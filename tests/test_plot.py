"""``sumo_cfs plot`` on real run folders: the figure, its view and legend, formats, and I/O errors."""

import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner, Result

from sumo_cfs.cli import main
from sumo_cfs.results.plot import MARGIN, MAX_ASPECT, _lanes, _sizes, _view
from sumo_cfs.scenarios.files import load
from sumo_cfs.sim.cosim import run

ROOT = Path(__file__).resolve().parents[1]
PNG = b"\x89PNG\r\n\x1a\n"


def _plot(*args) -> Result:
    """``sumo_cfs plot ARGS`` in this process (a subprocess costs 2 s of imports each)."""
    return CliRunner().invoke(main, ["plot", *map(str, args)])


def _refused(res: Result, words: str) -> None:
    """Exit 2 (a bug's exception would be exit 1) and one line on stderr that says ``words``."""
    assert res.exit_code == 2, res.stderr + repr(res.exception)
    assert words in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


@pytest.fixture(scope="module")
def crossing(tmp_path_factory) -> Path:
    """The crossing in ideal tracking (both vehicles change lanes, consensus in 2 T_r)."""
    cfg, net = load(ROOT / "configs" / "crossing.yaml", {"sim.tracking": "ideal", "sim.T_r": 0.1})
    out = tmp_path_factory.mktemp("plot") / "crossing"
    run(cfg, net, out)
    return out


def test_plot_writes_a_png_of_a_run(crossing):
    res = subprocess.run([sys.executable, "-m", "sumo_cfs.cli", "plot", str(crossing)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    data = (crossing / "trajectories.png").read_bytes()
    assert data[:8] == PNG and len(data) > 20_000
    assert not list(crossing.glob("*.partial*"))


def test_the_view_is_the_lanes_driven_on_and_the_paths(crossing):
    """Lanes at y = -4 and 4, 4 m wide: the view is y in [-6, 6] plus the margin, not +-30 m."""
    traj = pd.read_csv(crossing / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    assert set(traj.lane_id) >= {"highway_0", "highway_2"}
    x0, x1, y0, y1 = _view(traj, None, _lanes(crossing))
    assert (y0, y1) == pytest.approx((-6 - MARGIN, 6 + MARGIN))
    assert (x0, x1) == pytest.approx((traj.x.min() - MARGIN, traj.x.max() + MARGIN))
    assert _sizes((x0, x1, y0, y1))[2] == 1.0  # about 3:1, so drawn at equal aspect
    w, h, stretch = _sizes((0.0, 20 * MAX_ASPECT, 0.0, 10.0))  # twice too long: y doubled
    assert stretch == pytest.approx(2.0) and w / h == pytest.approx(MAX_ASPECT)


def test_the_legend_explains_every_mark(crossing, tmp_path):
    """Read from the SVG, whose texts carry their strings as comments."""
    res = _plot(crossing, "--out", tmp_path / "fig.svg")
    assert res.exit_code == 0, res.stderr
    svg = (tmp_path / "fig.svg").read_text()
    for label in ("vehicle 1", "vehicle 2", "start", "end", "every 5 T_r (0.5 s)",
                  "plans at consensus", "lane centrelines"):
        assert f"<!-- {label}" in svg, label
    assert "consensus in 2 T_r, min distance" in svg
    assert "SUMO's vehicles" not in svg
    mixed = shutil.copytree(crossing, tmp_path / "mixed")  # vehicle 2 as if SUMO drove it
    traj = pd.read_csv(mixed / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    traj.loc[traj.vehicle_id == "2", "controlled"] = 0
    traj.to_csv(mixed / "trajectories.csv", index=False)
    assert _plot(mixed, "--out", tmp_path / "mixed.svg").exit_code == 0
    svg = (tmp_path / "mixed.svg").read_text()
    assert "<!-- SUMO's vehicles -->" in svg and "<!-- vehicle 2 -->" not in svg


@pytest.mark.parametrize(("name", "magic"), [("fig.jpg", b"\xff\xd8\xff"), ("fig.JPEG", b"\xff\xd8"),
                                             ("fig.pdf", b"%PDF"), ("new/sub/fig.png", PNG)])
def test_plot_writes_the_format_its_suffix_names(crossing, tmp_path, name, magic):
    res = _plot(crossing, "--out", tmp_path / name)
    assert res.exit_code == 0, res.stderr
    assert (tmp_path / name).read_bytes().startswith(magic)
    assert not list(tmp_path.rglob("*.partial"))


def test_plot_refuses_outputs_it_cannot_write_in_one_line(crossing, tmp_path):
    _refused(_plot(crossing, "--out", tmp_path / "fig.jpgg"), "unknown image format '.jpgg'")
    _refused(_plot(crossing, "--out", tmp_path / "fig"), "no suffix naming the format")
    _refused(_plot(crossing, "--out", tmp_path), "is a folder")
    (tmp_path / "file").write_text("x")
    _refused(_plot(crossing, "--out", tmp_path / "file" / "fig.png"), "is a file, not a folder")
    if Path("/sys").is_dir():  # sysfs refuses new files, even to root
        _refused(_plot(crossing, "--out", "/sys/fig.png"), "cannot write")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_plot_refuses_a_run_without_trajectories(tmp_path):
    cfg, net = load(ROOT / "configs" / "crossing.yaml",
                    {"sim.tracking": "ideal", "sim.duration": 1.0, "outputs.trajectories": "none"})
    run(cfg, net, tmp_path / "run")
    _refused(_plot(tmp_path / "run"), "outputs.trajectories: none")
    assert not (tmp_path / "run" / "trajectories.png").exists()


def test_plot_refuses_broken_run_folders_in_one_line(crossing, tmp_path):
    _refused(_plot(tmp_path), "no summary.csv")
    _refused(_plot(tmp_path / "nope"), "no such folder")
    broken = shutil.copytree(crossing, tmp_path / "broken")
    (broken / "trajectories.csv").unlink()
    _refused(_plot(broken), "trajectories.csv: missing")
    (broken / "trajectories.csv").mkdir()
    _refused(_plot(broken), "trajectories.csv: cannot read")
    (broken / "trajectories.csv").rmdir()
    (broken / "trajectories.csv").write_bytes(b"\xff\xfe garbage\n")
    _refused(_plot(broken), "trajectories.csv: not a readable table")
    (broken / "trajectories.csv").write_text("a,b\n1,2\n")
    _refused(_plot(broken), "trajectories.csv: missing columns")
    (broken / "config.yaml").write_text("sim: [1\n")
    _refused(_plot(broken), "config.yaml: not readable YAML")
    nonet = shutil.copytree(crossing, tmp_path / "nonet")
    (nonet / "sumo_command.txt").unlink()  # the lanes are background: drawn without, and said
    res = _plot(nonet)
    assert res.exit_code == 0 and "lanes not drawn" in res.stderr, res.stderr
