"""An override that names a section merges into it key by key (``--set 'sim={duration: 0.2}'``,
``sumo_cfs.run(cfg, sim={...})``): the file's other keys of the section stay, as with the dotted
form; a list or a plain value still replaces what is there."""

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import sumo_cfs
from sumo_cfs.cli import _overrides
from sumo_cfs.config import ScenarioConfig
from sumo_cfs.scenarios.checks import prepare
from sumo_cfs.scenarios.files import load
from tests.sim.test_user_scenario import make_scenario

ROOT = Path(__file__).resolve().parents[1]
PLATOON = ROOT / "configs" / "platoon.yaml"

# section -> (the file's keys in it, the override, the key the override sets, a file key it keeps)
VEHICLES = [{"id": "1", "x": 0, "y": 0, "speed": 10}]
SECTIONS = {
    "sim": ({"T_r": 0.02, "tracking": "controller", "duration": 4.0}, "{duration: 0.2}",
            "duration", "T_r"),
    "planner": ({"kind": "mccfs", "H": 25, "T_s": 0.2}, "{H: 12}", "H", "T_s"),
    "outputs": ({"plans": False, "trajectories": "controlled"}, "{plans: true}", "plans",
                "trajectories"),
    "traffic": ({"demand": 900, "penetration": 0.4, "v_des": 25.0}, "{demand: 500}", "demand",
                "penetration"),
    "controlled": ({"vtypes": ["av"], "v_des": 10.0, "target_lane": 0}, "{v_des: 12}", "v_des",
                   "vtypes"),
}


def _config(tmp_path: Path, section: str) -> Path:
    """A config file with the section's keys set away from their defaults."""
    keys = SECTIONS[section][0]
    if section == "controlled":
        path = make_scenario(tmp_path)
        raw = yaml.safe_load(path.read_text())
    else:
        raw = {"network": "highway"} | ({} if section == "traffic" else {"vehicles": VEHICLES})
        path = tmp_path / "c.yaml"
    raw[section] = keys
    path.write_text(yaml.safe_dump(raw))
    return path


def _section(cfg: ScenarioConfig, name: str) -> dict:
    return cfg.model_dump(mode="json")[name]


@pytest.mark.parametrize("section", sorted(SECTIONS))
def test_a_section_override_merges_on_the_command_line(tmp_path, section):
    keys, value, changed, kept = SECTIONS[section]
    config = _config(tmp_path, section)
    cfg, _ = load(config, _overrides((f"{section}={value}",), None))
    got = _section(cfg, section)
    assert got[changed] == yaml.safe_load(value)[changed]
    assert got[kept] == keys[kept]
    dotted, _ = load(config, _overrides((f"{section}.{changed}={yaml.safe_load(value)[changed]}",),
                                        None))
    assert cfg == dotted  # the same as the dotted form


@pytest.mark.parametrize("section", sorted(SECTIONS))
def test_a_section_override_merges_in_the_api(tmp_path, section):
    keys, value, changed, kept = SECTIONS[section]
    config = _config(tmp_path, section)
    new = yaml.safe_load(value)
    for source in (config, yaml.safe_load(config.read_text()) | {"name": "c"}):
        cfg = prepare(source if isinstance(source, Path) else _relative(source, config),
                      {section: new}).cfg
        assert _section(cfg, section)[changed] == new[changed]
        assert _section(cfg, section)[kept] == keys[kept]


def _relative(raw: dict, config: Path) -> dict:
    """A mapping's files are relative to the current folder: make them absolute."""
    for key in ("sumocfg",):
        if key in raw:
            raw[key] = str(config.parent / raw[key])
    return raw


def test_nested_sections_and_the_planner_shorthand_merge(tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump({"vehicles": VEHICLES, "planner": "mccfs"}))
    cfg, _ = load(config, {"planner": {"H": 12, "mccfs": {"tol": 0.01}}})
    assert (cfg.planner.kind, cfg.planner.H, cfg.planner.mccfs.tol) == ("mccfs", 12, 0.01)
    cfg, _ = load(config, {"planner": {"junction": {"standoff": 2.0}}, "planner.mccfs": {"max_iter": 7}})
    assert cfg.planner.kind == "mccfs" and cfg.planner.junction.standoff == 2.0
    assert cfg.planner.mccfs.max_iter == 7
    config.write_text(yaml.safe_dump({"vehicles": VEHICLES, "planner": {"kind": "mccfs", "H": 25}}))
    cfg, _ = load(config, {"planner": "orca"})  # a name sets the kind, the other keys stay
    assert (cfg.planner.kind, cfg.planner.H) == ("orca", 25)
    two = [*VEHICLES, {"id": "2", "x": 20, "y": 0}]
    cfg, _ = load(config, {"vehicles": two[1:]})  # a list replaces the list
    assert [v.id for v in cfg.vehicles] == ["2"]


def test_a_run_with_a_section_override_keeps_the_files_other_keys(tmp_path):
    """The reported case: sim={duration: 0.2} had reset platoon.yaml's T_r and tracking."""
    res = sumo_cfs.run(PLATOON, out=tmp_path / "api", sim={"duration": 0.2})
    cli = subprocess.run([sys.executable, "-m", "sumo_cfs", "run", str(PLATOON), "--out",
                          str(tmp_path / "cli"), "--set", "sim={duration: 0.2}", "--quiet"],
                         capture_output=True, text=True, timeout=120)
    assert cli.returncode == 0, cli.stderr
    for folder in (res.path, tmp_path / "cli"):
        cfg = yaml.safe_load((folder / "config.yaml").read_text())["sim"]
        assert (cfg["duration"], cfg["T_r"], cfg["tracking"]) == (0.2, 0.02, "controller")
    assert len(res.trajectories.time.unique()) == 11  # 0 to 0.2 s at T_r = 0.02
