"""``sumo_cfs run --set KEY=VALUE``: dotted overrides, the value read as YAML."""

import yaml

from .conftest import PLATOON, sumo_cfs


def test_set_overrides_reach_the_run(tmp_path):
    out = tmp_path / "res"
    res = sumo_cfs("run", PLATOON, "--out", out, "--quiet", "--set", "sim.duration=0.2",
                   "--set", "planner.H=15", "--set", "outputs.plans=false", "--seed", "4",
                   cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["sim"]["duration"] == 0.2 and cfg["planner"]["H"] == 15
    assert cfg["sim"]["seed"] == 4 and cfg["outputs"]["plans"] is False
    assert not (out / "plans.csv").exists()


def test_bad_set_is_one_line_and_exit_2(tmp_path):
    for args, expected in ((("--set", "sim.duration"), "expected KEY=VALUE"),
                           (("--set", "sim.sed=1"), "sim.sed: unknown key"),
                           (("--set", "planner.H=[1"), "not valid YAML")):
        res = sumo_cfs("run", PLATOON, "--out", tmp_path / "res", *args, cwd=tmp_path)
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1 and expected in lines[0], res.stderr
    assert not (tmp_path / "res").exists()
