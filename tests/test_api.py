"""The plug-in from Python: a user's own libsumo / TraCI loop through ``Bridge``, and
``sumo_cfs.run`` for notebooks. A user loop that starts SUMO with ``run``'s options and steps it
as ``run`` does gives the same trajectories and events, bit for bit."""

import contextlib
import re
import threading
from pathlib import Path

import libsumo
import pandas as pd
import pytest
import traci

import sumo_cfs
from sumo_cfs import Bridge, ConfigError, SumoError
from sumo_cfs.scenarios.checks import prepare
from sumo_cfs.sim.cosim import run
from sumo_cfs.sim.sumo.options import SumoOptions, build_command
from tests.sim.test_user_scenario import make_scenario

ROOT = Path(__file__).resolve().parents[1]
SAME = ("trajectories.csv", "events.csv")


def sumo_command(config: Path) -> list[str]:
    """The SUMO argv ``sumo_cfs run`` uses for ``config``, without its output files."""
    sc = prepare(config)
    return build_command(SumoOptions(net_file=sc.net_file, sumocfg=sc.sumocfg,
                                     route_files=sc.route_files, step_length=sc.cfg.sim.T_r,
                                     seed=sc.cfg.sim.seed))


@contextlib.contextmanager
def libsumo_running(argv: list[str]):
    """SUMO started in libsumo with ``argv`` for the block, closed after it whatever happens, one
    step after the block (the bridge's last moves wait in libsumo for it: docs/usage/own-loop.md)."""
    libsumo.start(argv)
    try:
        yield
    finally:
        with contextlib.suppress(libsumo.TraCIException):
            libsumo.simulationStep()
        libsumo.close()


def own_loop(sumo, config: Path, out: Path, steps: int) -> Path:
    """The user's loop: ``steps`` simulationSteps, each followed by ``bridge.step()``."""
    with Bridge(sumo, config, out=out) as bridge:
        for _ in range(steps):
            sumo.simulationStep()
            bridge.step()
    return out


def same_tables(a: Path, b: Path) -> None:
    for table in SAME:
        assert (a / table).read_bytes() == (b / table).read_bytes(), table


def extra_round(ran: Path, bridged: Path) -> int:
    """planner.csv of the bridge: ``run``'s rounds (timings aside), then the vehicles planned
    after the last step (if any were left), at the last recorded time; their number."""
    cols = ["time", "vehicle_id", "status", "objective"]
    a, b = (pd.read_csv(f / "planner.csv")[cols] for f in (ran, bridged))
    pd.testing.assert_frame_equal(b.iloc[:len(a)], a)
    extra = b.iloc[len(a):]
    end = pd.read_csv(ran / "trajectories.csv").time.max()
    assert (extra.time == end).all()
    return len(extra)


def test_a_libsumo_and_a_traci_loop_on_a_user_scenario_give_runs_trajectories(tmp_path):
    """``run`` makes 1 + N SUMO steps for N steps (its start inserts and places the vehicles),
    the user's loop the same; planner.csv then has one round more where vehicles are left
    (planned after the last step, never applied)."""
    config = make_scenario(tmp_path)
    sc = prepare(config)
    summary = run(sc.cfg, sc.net_file, tmp_path / "run", sumocfg=sc.sumocfg,
                  route_files=sc.route_files).values
    n = int(round(sc.cfg.sim.duration / sc.cfg.sim.T_r))
    with libsumo_running(sumo_command(config)):
        own_loop(libsumo, config, tmp_path / "libsumo", n + 1)
    traci.start(sumo_command(config), label="test_api")
    try:
        own_loop(traci.getConnection("test_api"), config, tmp_path / "traci", n + 1)
    finally:
        traci.getConnection("test_api").close()
    events = pd.read_csv(tmp_path / "run" / "events.csv")
    assert set(events.kind) >= {"taken_over", "released"}  # the whole life cycle is compared
    for name in ("libsumo", "traci"):
        folder = tmp_path / name
        same_tables(tmp_path / "run", folder)
        assert (folder / ".sumo_cfs_run").is_file() and not (folder / "tripinfo.xml").exists()
        s = pd.read_csv(folder / "summary.csv", keep_default_na=False).iloc[0]
        assert s.vehicles_controlled == summary["vehicles_controlled"] == 2
        assert s.trips == 0 and s.mean_travel_time_s == ""  # the tripinfo is the user's
        assert extra_round(tmp_path / "run", folder) == 0  # all released before the end


def test_configured_vehicles_through_the_bridge_give_runs_trajectories(tmp_path):
    config = ROOT / "configs" / "merge.yaml"
    sc = prepare(config)
    run(sc.cfg, sc.net_file, tmp_path / "run", steps=100)
    with libsumo_running(sumo_command(config)):
        own_loop(libsumo, config, tmp_path / "bridge", 101)
    same_tables(tmp_path / "run", tmp_path / "bridge")
    assert extra_round(tmp_path / "run", tmp_path / "bridge") == 4  # one round, 4 vehicles


def test_the_bridge_works_in_the_callers_thread(tmp_path):
    """No thread of the bridge's own: it plans in the caller's ``bridge.step()`` and between two
    steps nothing of it runs, so the moves it set are in SUMO when the step returns."""
    config = ROOT / "configs" / "merge.yaml"
    with libsumo_running(sumo_command(config)):
        before = threading.enumerate()
        with Bridge(libsumo, config, out=tmp_path / "bridge") as bridge:
            for _ in range(5):
                libsumo.simulationStep()
                bridge.step()
                assert threading.enumerate() == before
                assert bridge.loop.fleet.states  # the configured vehicles, planned and moved
                assert bridge.loop.fleet.command_columns is not None


def nothing_left(out: Path) -> bool:
    return not out.exists() and not out.with_name(out.name + ".partial").exists()


def test_a_wrong_step_length_a_missed_step_or_an_error_leave_nothing(tmp_path):
    config = ROOT / "configs" / "merge.yaml"  # T_r = 0.02 s
    out = tmp_path / "out"
    argv = sumo_command(config)
    argv[argv.index("--step-length") + 1] = "0.1"
    with libsumo_running(argv):
        with pytest.raises(SumoError, match=r"step length is 0.1 s but .*merge.yaml has "
                                            r"sim.T_r = 0.02 s: start SUMO with --step-length 0.02"):
            Bridge(libsumo, config, out=out)
        assert nothing_left(out)
    with libsumo_running(sumo_command(config)):
        with pytest.raises(SumoError, match="expected one simulationStep"), \
                Bridge(libsumo, config, out=out) as bridge:
            libsumo.simulationStep()
            bridge.step()
            bridge.step()  # no simulationStep in between
        assert nothing_left(out)
    with libsumo_running(sumo_command(config)):
        with pytest.raises(RuntimeError, match="the user's own"), \
                Bridge(libsumo, config, out=out) as bridge:
            for _ in range(3):
                libsumo.simulationStep()
                bridge.step()
            raise RuntimeError("the user's own error")
        assert nothing_left(out)


def test_run_returns_the_tables_as_dataframes_and_takes_both_override_forms(tmp_path):
    config = ROOT / "configs" / "merge.yaml"
    res = sumo_cfs.run(config, out=tmp_path / "a", sim__duration=0.5, outputs__plans=True)
    assert res.path == tmp_path / "a" and (res.path / "summary.csv").is_file()
    assert res.summary["vehicles_controlled"] == 4 and res.summary["sim_time_s"] == 0.5
    assert set(res.trajectories.vehicle_id) == {"1", "2", "3", "4"}
    assert res.trajectories.time.max() == 0.5
    assert len(res.plans) and len(res.planner) and "kind" in res.events.columns
    dotted = sumo_cfs.run(config, out=tmp_path / "b", **{"sim.duration": 0.5})
    pd.testing.assert_frame_equal(res.trajectories, dotted.trajectories)
    cfg = prepare(config).cfg  # a ScenarioConfig, its files relative to the current folder
    obj = sumo_cfs.run(cfg, out=tmp_path / "c", steps=25)
    pd.testing.assert_frame_equal(res.trajectories, obj.trajectories)


@pytest.mark.parametrize(("keys", "message"), [
    ({"planner__H": 1}, r"merge.yaml: planner.H: "),
    ({"sim__durration": 1}, r"merge.yaml: sim.durration"),
    ({"steps": 10_000}, r"steps=10000: give 1 to the 300 steps"),
])
def test_run_raises_config_errors_with_one_line(tmp_path, keys, message):
    with pytest.raises(ConfigError, match=message) as info:
        sumo_cfs.run(ROOT / "configs" / "merge.yaml", out=tmp_path / "x", **keys)
    assert "\n" not in str(info.value) and nothing_left(tmp_path / "x")
    with pytest.raises(ConfigError, match="no such config file"):
        sumo_cfs.run(tmp_path / "missing.yaml")


DOCS_PAGE = ROOT / "docs" / "usage" / "own-scenario.md"


def docs_blocks() -> list[str]:
    """The python blocks of the docs' section "From your own TraCI loop or a notebook"."""
    text = DOCS_PAGE.read_text()
    section = text.split("## From your own TraCI loop or a notebook", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def test_the_documented_examples_run(tmp_path, monkeypatch):
    """Run as printed, from the repository's folder; only their output folders are moved."""
    blocks = docs_blocks()
    assert len(blocks) == 2
    monkeypatch.chdir(ROOT)
    for block in blocks:
        code = block.replace('"results/', f'"{tmp_path}/')
        assert code != block
        exec(compile(code, str(DOCS_PAGE), "exec"), {})  # noqa: S102 - the docs' own example
    s = pd.read_csv(tmp_path / "own_loop" / "summary.csv").iloc[0]
    assert s.vehicles_controlled >= 3 and s.collisions_own == 0 and s.red_light_entries == 0
    assert (tmp_path / "merge_notebook" / "summary.csv").is_file()
