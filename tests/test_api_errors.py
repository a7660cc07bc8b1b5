"""``sumo_cfs.run``'s bad input as one-line errors of the project's own types, a mapping as a
config, and SIGTERM's clean-up as on the command line."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import libsumo
import pytest
import traci
import yaml

import sumo_cfs
from sumo_cfs import Bridge, ConfigError, SumoError
from tests.test_api import libsumo_running, sumo_command

ROOT = Path(__file__).resolve().parents[1]
PLATOON = ROOT / "configs" / "platoon.yaml"


def _one_line(exc: pytest.ExceptionInfo) -> str:
    text = str(exc.value)
    assert "\n" not in text and text
    return text


@pytest.mark.parametrize(("kwargs", "said"), [
    ({"steps": "5"}, "steps='5': expected a whole number of steps, got str"),
    ({"steps": 2.5}, "steps=2.5: expected a whole number of steps, got float"),
    ({"steps": True}, "steps=True: expected a whole number of steps, got bool"),
    ({"out": 5}, "out=5: expected a folder's path (a str or Path), got int"),
    ({"sim__duration": True}, "sim.duration: expected a number, not true/false, got True"),
    ({"planner__H": False}, "planner.H: expected a number, not true/false, got False"),
])
def test_bad_arguments_are_one_line_config_errors(tmp_path, monkeypatch, kwargs, said):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as exc:
        sumo_cfs.run(PLATOON, **kwargs)
    assert _one_line(exc).endswith(said)
    assert not (tmp_path / "results").exists()


def test_a_config_of_another_type_is_refused(tmp_path):
    with pytest.raises(ConfigError) as exc:
        sumo_cfs.run(5, out=tmp_path / "x")
    assert _one_line(exc) == ("config: expected a YAML file's path, a mapping of config keys or "
                              "a ScenarioConfig, got int")


def test_a_nameless_config_needs_an_out_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    raw = yaml.safe_load(PLATOON.read_text())
    for config in (raw, sumo_cfs.ScenarioConfig.model_validate(raw)):
        with pytest.raises(ConfigError) as exc:
            sumo_cfs.run(config, steps=1)
        assert _one_line(exc) == ("<config>: name: the config has no name, so no default folder "
                                  "results/<name>: give out= or a name")
    assert not (tmp_path / "results").exists()
    with pytest.raises(ConfigError) as exc:  # a mapping is validated like a file
        sumo_cfs.run({**raw, "sim": {"duration": -1}}, out=tmp_path / "x")
    assert _one_line(exc).startswith("<config>: sim.duration: ")


def test_a_mapping_runs_like_its_file(tmp_path):
    raw = yaml.safe_load(PLATOON.read_text()) | {"name": "mapped"}
    res = sumo_cfs.run(raw, out=tmp_path / "m", steps=5)
    ran = yaml.safe_load((res.path / "config.yaml").read_text())
    assert ran["name"] == "mapped" and ran["sim"]["T_r"] == 0.02
    assert sorted(res.trajectories.time.unique()) == pytest.approx([0, 0.02, 0.04, 0.06, 0.08, 0.1])


def test_a_bridge_refuses_a_traci_not_started_and_other_wrong_arguments(tmp_path):
    assert not traci.isLoaded()
    with pytest.raises(SumoError) as exc:
        Bridge(traci, PLATOON, out=tmp_path / "b")
    assert _one_line(exc) == "traci has no connection: call traci.start([...]) first"
    with pytest.raises(ConfigError) as exc:
        Bridge(5, PLATOON, out=tmp_path / "b")
    assert _one_line(exc) == ("conn=5: expected the libsumo module, the traci module or a traci "
                              "connection, got int")
    with pytest.raises(ConfigError) as exc:
        Bridge(libsumo, PLATOON, out=5)
    assert _one_line(exc) == "out=5: expected a folder's path (a str or Path), got int"
    assert not list(tmp_path.iterdir())


def test_a_bridge_closed_twice_gives_its_folder_again(tmp_path):
    with libsumo_running(sumo_command(PLATOON)):
        bridge = Bridge(libsumo, PLATOON, out=tmp_path / "b")
        for _ in range(3):
            libsumo.simulationStep()
            bridge.step()
        assert bridge.close() == bridge.close() == tmp_path / "b"
        with bridge:  # and a with block around a closed bridge leaves it as it is
            pass
    assert (tmp_path / "b" / "manifest.json").is_file()


SCRIPT = """
import sys
import sumo_cfs
try:
    sumo_cfs.run(sys.argv[1], out=sys.argv[2], sim__duration=60)
except sumo_cfs.Interrupted as exc:
    print(f"interrupted {exc.name}", flush=True)
    sys.exit(exc.exit_status)
"""


def test_sigterm_during_an_api_run_leaves_no_partial_folder(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT, str(PLATOON), str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=ROOT)
    started = out.with_name("run.partial") / "sumo_command.txt"  # the stepping loop is next
    deadline = time.monotonic() + 120
    while not started.is_file():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.02)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 143, stderr
    assert stdout.strip() == "interrupted SIGTERM"
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no run.partial, no run
