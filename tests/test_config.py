"""The config's ranges, duplicate keys, undecodable files, ``--set``-style overrides and the error line."""

from pathlib import Path

import pytest
import yaml

from sumo_cfs.config import ConfigError, apply_override, read_mapping
from sumo_cfs.scenarios.files import load

ROOT = Path(__file__).resolve().parents[1]
MERGE = ROOT / "configs" / "merge.yaml"


@pytest.mark.parametrize("key, value, expected", [
    ("planner.r", float("inf"), "planner.r: Input should be a finite number"),
    ("planner.r", 1e6, "planner.r: Input should be less than or equal to 20"),
    ("planner.T_s", 1e9, "planner.T_s: Input should be less than or equal to 2"),
    ("planner.T_s", float("inf"), "planner.T_s: Input should be a finite number"),
    ("vehicles.0.v_des", float("inf"), "vehicles[0].v_des: Input should be a finite number"),
    ("vehicles.0.speed", 1e6, "vehicles[0].speed: Input should be less than or equal to 100"),
    ("vehicles.0.x", float("nan"), "vehicles[0].x: Input should be a finite number"),
    ("vehicles.0.heading_deg", float("inf"), "vehicles[0].heading_deg: Input should be a finite"),
    ("sim.wheelbase", 1e-9, "sim.wheelbase: Input should be greater than or equal to 0.5"),
    ("sim.T_r", 1e-9, "sim.T_r: Input should be greater than or equal to 0.001"),
    ("sim.T_r", float("inf"), "sim.T_r: Input should be a finite number"),
    ("sim.T_r", 0.0015, "sim.T_r: must be a multiple of 0.001 s"),
    ("sim.seed", 99999999999, "sim.seed: Input should be less than or equal to 2147483647"),
    ("sim.duration", float("inf"), "sim.duration: Input should be a finite number"),
    ("sim.duration", 1e12, "sim.duration: Input should be less than or equal to 1000000"),
    ("sim.duration", 0.01, "sim.duration: 0.01 s is shorter than one step T_r = 0.02 s"),
    ("planner.n", 30, "planner.n: n = 30 must not exceed the horizon H = 25"),
])
def test_a_nonsensical_number_is_refused_naming_the_key(key, value, expected):
    with pytest.raises(ConfigError) as exc:
        load(MERGE, {key: value})
    assert str(exc.value).startswith(f"{MERGE}: {expected}"), exc.value


def test_the_step_count_is_capped():
    with pytest.raises(ConfigError, match=r"sim.duration: 100000 s at T_r = 0.001 s is 1e\+08 steps"):
        load(MERGE, {"sim.duration": 1e5, "sim.T_r": 0.001})


def test_every_shipped_config_is_within_the_ranges():
    for path in sorted((ROOT / "configs").glob("*.yaml")):
        _, raw = read_mapping(path)
        if "base" not in raw:  # sweeps are checked by tests/test_cli_validate.py
            load(path)


@pytest.mark.parametrize("text, line, key", [
    ("network: highway\nsim: {T_r: 0.1}\nvehicles: []\nsim: {duration: 3}\n", 4, "sim"),
    ("vehicles:\n  - {id: a, x: 0, y: 0, x: 3}\n", 2, "x"),
    ("planner:\n  H: 10\n  T_s: 0.1\n  H: 20\n", 4, "H"),
])
def test_a_repeated_key_at_any_level_is_refused_with_its_line(tmp_path, text, line, key):
    path = tmp_path / "dup.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as exc:
        read_mapping(path)
    assert str(exc.value).startswith(f"{path} (line {line}): {key}: duplicate key (first on line"), exc.value


def test_anchors_and_merge_keys_are_not_duplicates(tmp_path):
    path = tmp_path / "anchors.yaml"
    path.write_text("a: &x {k: 1}\nb: *x\nc: {<<: *x, j: 2}\n")
    assert read_mapping(path)[1] == {"a": {"k": 1}, "b": {"k": 1}, "c": {"k": 1, "j": 2}}


def test_a_file_that_is_not_utf8_is_one_line(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: café\nvehicles: []\n".encode("latin-1"))
    with pytest.raises(ConfigError, match=r"latin1.yaml \(line 1\): not UTF-8 text \(byte 0xe9\)"):
        read_mapping(path)


def test_overrides_go_into_lists_and_name_the_key_through_a_value():
    raw = yaml.safe_load(MERGE.read_text())
    apply_override(raw, "vehicles.1.x", 5)
    apply_override(raw, "planner.mccfs.tol", 0.01)  # a missing mapping is created
    assert raw["vehicles"][1]["x"] == 5 and raw["planner"]["mccfs"] == {"tol": 0.01}
    for key, message in [
        ("planner.H.x", "planner.H.x: planner.H is a value (25), not a mapping"),
        ("vehicles.4.x", "vehicles.4.x: vehicles has 4 entries, index 4 is out of range"),
        ("vehicles.x", "vehicles.x: vehicles is a list: give an index, e.g. vehicles.0"),
        ("vehicles.0.id.x", "vehicles.0.id.x: vehicles.0.id is a value ('1'), not a mapping"),
    ]:
        with pytest.raises(ConfigError) as exc:
            apply_override(raw, key, 3)
        assert str(exc.value) == message


def test_overrides_apply_in_order_in_load():
    cfg, _ = load(MERGE, {"vehicles.0.x": 5, "planner": "mccfs", "planner.H": 30})
    assert cfg.vehicles[0].x == 5 and cfg.planner.kind == "mccfs" and cfg.planner.H == 30
    with pytest.raises(ConfigError, match=r"merge.yaml: sim.duration: sim is a value \(5\), not a mapping"):
        load(MERGE, {"sim": 5, "sim.duration": 2})


def test_the_error_line_never_carries_a_whole_mapping_or_a_long_value():
    vehicles = [{"id": "a", "x": 0, "y": -4}, {"id": "a", "x": 20, "y": 4}]
    with pytest.raises(ConfigError) as exc:
        load(MERGE, {"vehicles": vehicles})
    assert str(exc.value) == f"{MERGE}: vehicles: vehicle ids must be unique, repeated: a"
    with pytest.raises(ConfigError) as exc:
        load(MERGE, {"planner.kind": "x" * 500})
    assert len(str(exc.value)) < len(str(MERGE)) + 160 and "..." in str(exc.value)


def test_keys_unset_by_kind_of_vehicle_resolve_in_one_place():
    """Every unset ``sim`` switch is on for taken-over vehicles and off for configured ones; a
    value given in the config holds for both."""
    from sumo_cfs.config import BY_KIND, BY_SCENARIO, SimConfig

    switches = {k for k, f in SimConfig.model_fields.items() if f.annotation == bool | None}
    assert switches == set(BY_KIND) | set(BY_SCENARIO)
    unset = SimConfig()
    assert all(getattr(unset.for_vehicles(True), k) is True for k in BY_KIND)
    assert all(getattr(unset.for_vehicles(False), k) is False for k in BY_KIND)
    given = SimConfig(speed_profile=False, merge_gaps=True)
    assert given.for_vehicles(True).speed_profile is False
    assert given.for_vehicles(False).merge_gaps is True
    assert given.for_vehicles(True).avoid_lane_drops is True


def test_unset_lateral_bounds_resolve_in_the_sim_section():
    """``a_lat_max`` unset: 3 m/s^2, or the network's turn-speed bound where one is given and
    lower; ``executed_a_lat`` unset: that bound, but at least 4 m/s^2; a value given holds."""
    from sumo_cfs.config import SimConfig

    unset = SimConfig()
    assert (unset.lateral_accel(), unset.lateral_accel(5.5), unset.lateral_accel(2.0),
            unset.lateral_accel(0.0)) == (3.0, 3.0, 2.0, 3.0)
    assert unset.executed_lateral_accel() == 4.0 > unset.lateral_accel(5.5)  # no network raises it
    given = SimConfig(a_lat_max=2.0, executed_a_lat=1.5)
    assert given.lateral_accel(5.5) == 2.0
    assert given.executed_lateral_accel() == 1.5
    assert SimConfig(a_lat_max=6.0).executed_lateral_accel() == 6.0
