"""The sweep file: expansion (grid product, explicit runs, quick), run ids, validation up front."""

import re

import pytest

from sumo_cfs.batch.sweep import SweepError, load_sweep

from .conftest import PLATOON, SHORT, sumo_cfs, write_sweep


def test_grid_is_the_cartesian_product_last_key_fastest(tmp_path):
    sw = load_sweep(write_sweep(tmp_path / "s.yaml", grid={"planner.H": [15, 20],
                                                           "sim.seed": [0, 1, 2]}, fixed=SHORT))
    assert [r.id for r in sw.runs] == [
        "0000-planner.H=15+sim.seed=0", "0001-planner.H=15+sim.seed=1",
        "0002-planner.H=15+sim.seed=2", "0003-planner.H=20+sim.seed=0",
        "0004-planner.H=20+sim.seed=1", "0005-planner.H=20+sim.seed=2"]
    assert sw.swept == ["planner.H", "sim.seed"]
    assert sw.runs[4].overrides == {"sim.duration": 0.5, "planner.H": 20, "sim.seed": 1}
    assert sw.runs[4].config["planner"]["H"] == 20 and sw.runs[4].config["sim"]["duration"] == 0.5
    assert sw.base == PLATOON and sw.timeout_s == 900
    again = load_sweep(tmp_path / "s.yaml")
    assert [r.id for r in again.runs] == [r.id for r in sw.runs]  # stable: --resume finds them


def test_explicit_runs_follow_the_grid_and_own_keys_win_over_fixed(tmp_path):
    sw = load_sweep(write_sweep(tmp_path / "s.yaml", grid={"sim.seed": [0, 1]},
                                runs=[{"planner.H": 30}, {"sim.seed": 5, "sim.duration": 1.0}],
                                fixed=SHORT))
    assert [r.id for r in sw.runs] == ["0000-sim.seed=0", "0001-sim.seed=1", "0002-planner.H=30",
                                       "0003-sim.seed=5+sim.duration=1.0"]
    assert sw.swept == ["sim.seed", "planner.H", "sim.duration"]
    # a swept key a run does not set is its value in the run's resolved config
    assert sw.runs[2].values == {"sim.seed": 0, "planner.H": 30, "sim.duration": 0.5}
    assert sw.runs[0].values["planner.H"] == 20
    assert sw.runs[3].overrides == {"sim.duration": 1.0, "sim.seed": 5}


def test_runs_alone_are_a_sweep(tmp_path):
    sw = load_sweep(write_sweep(tmp_path / "s.yaml", runs=[{"planner.r": 2.5}, {"planner.r": 3.5}]))
    assert [r.id for r in sw.runs] == ["0000-planner.r=2.5", "0001-planner.r=3.5"]


def test_quick_replaces_grid_and_fixed_entries(tmp_path):
    path = write_sweep(tmp_path / "s.yaml",
                       grid={"planner.H": [15, 20, 25], "sim.seed": [0, 1, 2]},
                       fixed={"sim.duration": 20, "planner.r": 3.5}, runs=[{"planner.H": 40}],
                       quick={"grid": {"sim.seed": [0]}, "fixed": {"sim.duration": 0.5,
                                                                  "planner.H": 15},
                              "runs": [], "timeout_s": 30})
    full = load_sweep(path)
    assert len(full.runs) == 10 and full.timeout_s == 900
    quick = load_sweep(path, quick=True)
    assert quick.quick and quick.timeout_s == 30
    assert [r.id for r in quick.runs] == ["0000-sim.seed=0"]  # planner.H left the grid
    assert quick.runs[0].overrides == {"sim.duration": 0.5, "planner.r": 3.5, "planner.H": 15,
                                       "sim.seed": 0}


def test_run_ids_are_safe_file_names(tmp_path):
    sw = load_sweep(write_sweep(tmp_path / "s.yaml", runs=[
        {"name": "a b:c|d"}, {"vehicles": [{"id": "a", "x": 0, "y": 0, "target_lane": 1}]}]))
    for r in sw.runs:
        assert re.fullmatch(r"[0-9]{4}-[A-Za-z0-9._=+-]+", r.id), r.id
    assert sw.runs[0].id == "0000-name=a_b_c_d"


BAD = {
    "bad config key": ({"grid": {"sim.sed": [0, 1]}}, "grid.sim.sed: ", "sim.sed: unknown key"),
    "bad fixed value": ({"grid": {"sim.seed": [0]}, "fixed": {"planner.H": 1}},
                        "fixed.planner.H: ", "planner.H: Input should be greater than or equal"),
    "bad run value": ({"runs": [{"sim.tracking": "perfect"}]}, "runs[0].sim.tracking: ",
                      "sim.tracking: Input should be"),
    "unknown sweep key": ({"grid": {"sim.seed": [0]}, "seeds": [1]}, "seeds: unknown key", ""),
    "grid value not a list": ({"grid": {"sim.seed": 3}}, "grid.sim.seed: ", "valid list"),
    "empty grid list": ({"grid": {"sim.seed": []}}, "grid.sim.seed: ", "at least 1"),
    "not a dotted key": ({"grid": {"sim seed": [0]}}, "grid: ", "not a dotted config key"),
    "swept and fixed": ({"grid": {"sim.seed": [0]}, "fixed": {"sim.seed": 1}},
                        "grid.sim.seed: also set in fixed.sim.seed", ""),
    "repeated value": ({"grid": {"sim.seed": [0, 0]}}, "grid.sim.seed: a value is repeated", ""),
    "nothing to sweep": ({"fixed": SHORT}, "nothing to sweep", ""),
    "missing base": ({"base": "nope.yaml", "grid": {"sim.seed": [0]}}, "base: no such config file",
                     ""),
    "through a list": ({"grid": {"vehicles.x": [0]}}, "grid.vehicles.x: ",
                       "vehicles.x: vehicles is a list: give an index, e.g. vehicles.0"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_sweep_is_one_line_naming_file_and_key(tmp_path, case):
    spec, where, detail = BAD[case]
    path = write_sweep(tmp_path / "bad.yaml", **spec)
    with pytest.raises(SweepError) as exc:
        load_sweep(path)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"{path}: ") and where in msg and detail in msg, msg


def test_quick_needs_a_quick_section(tmp_path):
    with pytest.raises(SweepError, match="quick: --quick needs a quick section"):
        load_sweep(write_sweep(tmp_path / "s.yaml", grid={"sim.seed": [0]}), quick=True)


@pytest.mark.parametrize("args, expected", [
    (("--out", "res"), "grid.sim.sed: "),
    (("--out", "res", "--quick"), "--quick needs a quick section"),
    (("--out", "res", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"), "--workers"),
])
def test_cli_bad_input_exits_2_with_one_line_before_running(tmp_path, args, expected):
    path = write_sweep(tmp_path / "bad.yaml", grid={"sim.seed": [0, 1], "sim.sed": [0]},
                       fixed=SHORT)
    if "--workers" in args:
        path = write_sweep(tmp_path / "bad.yaml", grid={"sim.seed": [0]}, fixed=SHORT)
    res = sumo_cfs("batch", path, *args, cwd=tmp_path)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    assert expected in lines[0]
    if "--quick" not in args and "--workers" not in args:
        assert str(path) in lines[0] and "sim.sed: unknown key" in lines[0]
    assert not (tmp_path / "res").exists()
