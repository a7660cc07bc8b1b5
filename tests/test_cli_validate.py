"""``validate`` and ``run`` refuse what cannot be right before SUMO starts, in one line with exit 2:
nonsensical numbers, overlapping starts, selectors and lanes that match nothing, malformed files;
and SUMO's own start errors come back as one line."""

from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from sumo_cfs.cli import main
from sumo_cfs.scenarios.networks import bundled_net
from sumo_cfs.sim.sumo.options import SumoOptions
from sumo_cfs.sim.sumo.session import SumoError, SumoSession

ROOT = Path(__file__).resolve().parents[1]
MERGE = ROOT / "configs" / "merge.yaml"


def cli(*args: object):
    return CliRunner().invoke(main, [str(a) for a in args])


def refused(res, config: Path, expected: str) -> None:
    lines = res.stderr.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert lines[0].startswith(f"sumo_cfs: error: {config}: ") and expected in lines[0], lines[0]
    assert "Traceback" not in res.output


def write(path: Path, cfg: dict) -> Path:
    path.write_text(yaml.safe_dump(cfg))
    return path


@pytest.mark.parametrize("sets, expected", [
    (["planner.r=.inf"], "planner.r: Input should be a finite number"),
    (["planner.r=1e6"], "planner.r: Input should be less than or equal to 20"),
    (["planner.solver=cvxopt"], "planner.solver: Input should be 'osqp' or 'daqp'"),
    (["planner.T_s=1e9"], "planner.T_s:"),
    (["vehicles.0.v_des=.inf"], "vehicles[0].v_des:"),
    (["sim.wheelbase=1e-9"], "sim.wheelbase:"),
    (["vehicles.1.speed=1e6"], "vehicles[1].speed:"),
    (["sim.T_r=1e-9"], "sim.T_r:"),
    (["sim.duration=1e12"], "sim.duration:"),
    (["sim.duration=0.01"], "sim.duration: 0.01 s is shorter than one step"),
    (["sim=5", "sim.duration=2"], "sim.duration: sim is a value (5), not a mapping"),
    (["planner.H.x=3"], "planner.H.x: planner.H is a value (25), not a mapping"),
    (["vehicles.7.x=3"], "vehicles.7.x: vehicles has 4 entries, index 7 is out of range"),
    (["vehicles.1.x=0.5"], "vehicles[1]: vehicle 2 overlaps vehicle 1 (vehicles[0]) at the start"),
    (["vehicles.0.target_lane=9"], "vehicles[0]: vehicle 1: target_lane 9: edge highway has 3 lanes"),
])
def test_run_refuses_before_sumo_starts(tmp_path, sets, expected):
    out = tmp_path / "out"
    args = [a for s in sets for a in ("--set", s)]
    refused(cli("run", MERGE, "--out", out, "--quiet", "--steps", 2, *args), MERGE, expected)
    assert not out.exists() and not Path(f"{out}.partial").exists()


@pytest.mark.parametrize("args, expected", [
    (["--seed", "99999999999"], "sim.seed: Input should be less than or equal to 2147483647"),
    (["--seed", "-1"], "sim.seed: Input should be greater than or equal to 0"),
    (["--steps", "100000000"], "--steps 100000000: more than the 300 steps of sim.duration"),
])
def test_seed_and_steps_are_checked_like_the_config(tmp_path, args, expected):
    refused(cli("run", MERGE, "--out", tmp_path / "out", "--quiet", *args), MERGE, expected)
    assert not (tmp_path / "out").exists()


def test_set_into_a_list_reaches_the_run(tmp_path):
    res = cli("run", MERGE, "--out", tmp_path / "out", "--quiet", "--steps", 1, "--set", "vehicles.3.x=8")
    assert res.exit_code == 0, res.output
    assert yaml.safe_load((tmp_path / "out" / "config.yaml").read_text())["vehicles"][3]["x"] == 8


@pytest.mark.parametrize("dy, expected", [(0.0, True), (1.0, True), (2.0, False)])
def test_overlapping_starts(tmp_path, dy, expected):
    """Rectangles 3.8 x 2 m: side by side 2 m apart they touch, which is not an overlap."""
    cfg = write(tmp_path / "c.yaml", {"vehicles": [{"id": "a", "x": 0, "y": 0},
                                                   {"id": "b", "x": 1.0, "y": dy}]})
    res = cli("validate", cfg)
    if expected:
        refused(res, cfg, "vehicles[1]: vehicle b overlaps vehicle a (vehicles[0]) at the start")
    else:
        assert res.exit_code == 0, res.output


DEMAND = """<routes>
    <vType id="av"/>
    <vTypeDistribution id="mix"><vType id="m1"/><vType id="m2"/></vTypeDistribution>
    <route id="north" edges="S2C C2N"/>
    <vehicle id="av0" type="av" route="north" depart="0"/>
    <flow id="f" type="mix" from="S2C" to="C2N" begin="0" end="10" number="3"/>
</routes>
"""


def scenario(tmp_path: Path, controlled: dict, demand: str | None = DEMAND,
             routes: str = "demand.rou.xml") -> Path:
    if demand is not None:
        (tmp_path / "demand.rou.xml").write_text(demand)
    (tmp_path / "user.sumocfg").write_text(
        f'<configuration><input><net-file value="{bundled_net("intersection")}"/>'
        f'<route-files value="{routes}"/></input></configuration>')
    return write(tmp_path / "user.yaml", {"sumocfg": "user.sumocfg", "controlled": controlled})


@pytest.mark.parametrize("controlled", [{"vtypes": ["av"]}, {"vtypes": ["m2"]}, {"ids": ["f.2"]},
                                        {"id_prefix": "f."}, {"ids": ["av0"], "target_lane": 0}])
def test_a_selector_that_matches_passes(tmp_path, controlled):
    res = cli("validate", scenario(tmp_path, controlled))
    assert res.exit_code == 0 and "ok" in res.stdout, res.output


@pytest.mark.parametrize("controlled, demand, routes, expected", [
    ({"vtypes": ["car"]}, DEMAND, "demand.rou.xml", "controlled: selects none of the 2 vehicles"),
    ({"vtypes": ["mix"]}, DEMAND, "demand.rou.xml", "(mix is a vTypeDistribution: name its member"),
    ({"vtypes": ["av"], "target_lane": 9}, DEMAND, "demand.rou.xml",
     "controlled.target_lane: lane index 9 does not exist: the selected vehicles' start edges have"),
    ({"vtypes": ["av"]}, DEMAND[:150], "demand.rou.xml", "demand.rou.xml is not valid XML"),
    ({"vtypes": ["av"]}, DEMAND.replace("C2N", "C2X"), "demand.rou.xml",
     "<route id='north'> names edge 'C2X', which is not in intersection.net.xml"),
    ({"vtypes": ["av"]}, DEMAND.replace('route="north"', 'route="south"'), "demand.rou.xml",
     "<vehicle id='av0'> names route 'south', which no demand file defines"),
    ({"vtypes": ["av"]}, None, "missing.rou.xml", "sumocfg (route-files): no such file"),
])
def test_a_user_scenario_is_checked_file_by_file(tmp_path, controlled, demand, routes, expected):
    cfg = scenario(tmp_path, controlled, demand, routes)
    refused(cli("validate", cfg), cfg, expected)
    refused(cli("run", cfg, "--out", tmp_path / "out", "--quiet"), cfg, expected)
    assert not (tmp_path / "out").exists()


def test_controlled_needs_a_demand(tmp_path):
    cfg = write(tmp_path / "c.yaml", {"network": "highway", "controlled": {"vtypes": ["av"]}})
    refused(cli("validate", cfg), cfg, "controlled: selects vehicles of your own scenario's demand, "
                                       "but there is no sumocfg or route_files")


@pytest.mark.parametrize("net", ["truncated", "no version"])
def test_a_malformed_network_is_one_line(tmp_path, net):
    text = bundled_net("highway").read_text()
    (tmp_path / "bad.net.xml").write_text(text[:300] if net == "truncated" else "<net></net>")
    cfg = write(tmp_path / "c.yaml", {"network": "bad.net.xml",
                                      "vehicles": [{"id": "a", "x": 0, "y": 0}]})
    for command in ("validate", "run"):
        refused(cli(command, cfg, *(["--out", tmp_path / "out"] if command == "run" else [])), cfg,
                f"network: {tmp_path / 'bad.net.xml'} is not a valid SUMO network")
    assert not (tmp_path / "out").exists()


def test_a_config_that_is_not_utf8_is_one_line(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_bytes(b"name: caf\xe9\n")
    for command in ("validate", "run"):
        res = cli(command, cfg)
        assert res.exit_code == 2 and res.stderr.strip() == \
            f"sumo_cfs: error: {cfg} (line 1): not UTF-8 text (byte 0xe9)", res.output


def test_every_shipped_config_and_sweep_validates():
    for path in sorted([*(ROOT / "configs").glob("*.yaml"), *(ROOT / "configs" / "paper").glob("*.yaml")]):
        res = cli("validate", path)
        assert res.exit_code == 0, res.output


@pytest.mark.parametrize("backend", ["libsumo", "traci"])
def test_sumo_start_errors_are_its_first_error_line(backend):
    opts = SumoOptions(net_file=bundled_net("highway"), step_length=0.1, seed=0,
                       extra_args=("--no-such-option", "1"))
    with pytest.raises(SumoError) as exc:
        SumoSession.start(opts, backend=backend)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("SUMO could not start") and msg.endswith(
        "On processing option '--no-such-option': No option with the name 'no-such-option' exists."), msg
    assert "--collision.action" in exc.value.detail and "--no-such-option" in exc.value.detail
