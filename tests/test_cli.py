"""Bad input: one line naming the file and the key, exit status 2, no traceback, no results."""

import subprocess
import sys
from pathlib import Path

import pytest

CASES = {
    "unknown key": ("vehicles:\n  - {id: a, x: 0, y: 0, sped: 3}\n", "vehicles[0].sped: unknown key"),
    "wrong type": ("planner: {H: two}\nvehicles:\n  - {id: a, x: 0, y: 0}\n", "planner.H:"),
    "out of range": ("planner: {T_s: -1}\nvehicles:\n  - {id: a, x: 0, y: 0}\n", "planner.T_s:"),
    "missing network": ("network: nope.net.xml\nvehicles:\n  - {id: a, x: 0, y: 0}\n",
                        "network: no such network file"),
    "missing key": ("vehicles:\n  - {x: 0, y: 0}\n", "vehicles[0].id: required key is missing"),
    "off the road": ("vehicles:\n  - {id: a, x: 500, y: 300}\n", "vehicles[0]: vehicle a"),
    "not yaml": ("vehicles: [\n", "not valid YAML"),
}


def sumo_cfs(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sumo_cfs.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("command", ["validate", "run"])
def test_bad_config_fails_with_one_line(tmp_path, case, command):
    text, expected = CASES[case]
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    out = sumo_cfs(command, str(cfg), *(["--out", str(tmp_path / "res")] if command == "run"
                                        else []), cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    assert str(cfg) in lines[0] and expected in lines[0], lines[0]
    assert not (tmp_path / "res").exists() and not (tmp_path / "res.partial").exists()


def test_validate_accepts_the_bundled_scenarios(tmp_path):
    root = Path(__file__).resolve().parents[1]
    for cfg in sorted((root / "configs").glob("*.yaml")):
        out = sumo_cfs("validate", str(cfg), cwd=tmp_path)
        assert out.returncode == 0, out.stderr
