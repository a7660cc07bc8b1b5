"""The running SUMO against the libsumo / traci package's release: a major.minor difference is
refused in one line, a patch difference warns; the versions go into the run's manifest."""

import json
import sys
from pathlib import Path

import pytest

from sumo_cfs.sim.sumo.session import SumoError
from sumo_cfs.sim.sumo.versions import VersionMismatchError, check_release, release

ROOT = Path(__file__).resolve().parents[2]
PLATOON = ROOT / "configs" / "platoon.yaml"


def test_release_is_read_from_sumo_and_package_strings():
    assert release("SUMO 1.28.0") == release("1.28.0") == (1, 28, 0)
    assert release("SUMO v1_29_0+0123-abc") == (1, 29, 0)  # a build from git
    assert release("SUMO (a build of its own)") is None


def test_a_minor_release_apart_is_refused_a_patch_apart_warns():
    """The case the pins are for: the sumo binary 1.29.0 beside libsumo and traci 1.28.0."""
    with pytest.raises(VersionMismatchError) as exc:
        check_release("SUMO 1.29.0", "1.28.0", "traci")
    assert isinstance(exc.value, SumoError) and "\n" not in str(exc.value)
    assert str(exc.value).startswith("the running SUMO is 1.29.0 but the traci package is 1.28.0: "
                                     "install the same release")
    with pytest.raises(VersionMismatchError):
        check_release("SUMO 2.28.0", "1.28.0", "libsumo")
    assert check_release("SUMO 1.28.1", "1.28.0", "libsumo") == (
        "sumo_cfs: warning: the running SUMO is 1.28.1 but the libsumo package is 1.28.0 (a "
        "different patch release)")
    assert check_release("SUMO 1.28.0", "1.28.0", "traci") is None
    assert check_release("SUMO (a build of its own)", "1.28.0", "traci") is None


@pytest.mark.parametrize("gui_free_backend", ["libsumo", "traci"])
def test_the_manifest_records_the_running_sumo_and_the_packages(tmp_path, gui_free_backend):
    from sumo_cfs.scenarios.files import load
    from sumo_cfs.sim.cosim import run

    cfg, net = load(PLATOON, {"sim.duration": 0.1})
    run(cfg, net, tmp_path / "r", backend=gui_free_backend)
    body = json.loads((tmp_path / "r" / "manifest.json").read_text())
    from importlib.metadata import version

    assert body["backend"] == gui_free_backend
    assert body["versions"] == {"sumo": f"SUMO {version('eclipse-sumo')}",
                                **{p: version(p) for p in ("sumo-cfs", "eclipse-sumo", "libsumo",
                                                           "traci", "sumolib")}}
    assert body["command"] == sys.orig_argv


def _installed_as(monkeypatch, package: str, release: str) -> None:
    """importlib.metadata reports ``release`` for ``package``: an environment whose client
    package is of another release than the SUMO that runs."""
    import importlib.metadata

    real = importlib.metadata.version
    monkeypatch.setattr(importlib.metadata, "version",
                        lambda name: release if name == package else real(name))


@pytest.mark.parametrize("backend", ["libsumo", "traci"])
def test_a_run_refuses_a_sumo_of_another_release_than_its_client(tmp_path, monkeypatch, backend):
    from sumo_cfs.scenarios.files import load
    from sumo_cfs.sim.cosim import run

    _installed_as(monkeypatch, backend, "1.27.0")
    cfg, net = load(PLATOON, {"sim.duration": 0.1})
    with pytest.raises(SumoError) as exc:
        run(cfg, net, tmp_path / "r", backend=backend)
    assert str(exc.value) == (
        "the running SUMO is 1.28.0 but the " + backend + " package is 1.27.0: install the same "
        "release of eclipse-sumo, libsumo, traci and sumolib (pip install eclipse-sumo==1.27.0 "
        "libsumo==1.27.0 traci==1.27.0 sumolib==1.27.0)")
    assert not list(tmp_path.iterdir())  # no run folder, no partial one


SCRIPT = """
import importlib.metadata, sys
real = importlib.metadata.version
importlib.metadata.version = lambda name: "1.28.9" if name == "libsumo" else real(name)
from sumo_cfs.cli import main
sys.argv = ["sumo_cfs", *sys.argv[1:]]
main()
"""


def test_a_patch_release_apart_warns_and_runs(tmp_path):
    import subprocess

    res = subprocess.run([sys.executable, "-c", SCRIPT, "run", str(PLATOON), "--out",
                          str(tmp_path / "r"), "--set", "sim.duration=0.1", "--quiet"],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert ("sumo_cfs: warning: the running SUMO is 1.28.0 but the libsumo package is 1.28.9 (a "
            "different patch release)") in res.stderr.splitlines()
    body = json.loads((tmp_path / "r" / "manifest.json").read_text())
    assert body["versions"]["libsumo"] == "1.28.9"
