"""``sumo_command.txt`` is one shell-quoted command line: pasted into a shell it gives SUMO exactly
the argv the run used, and a ``;`` or ``$(...)`` in an output path runs nothing."""

import shlex
import subprocess
from pathlib import Path

import sumo_cfs

ROOT = Path(__file__).resolve().parents[2]
PLATOON = ROOT / "configs" / "platoon.yaml"


def test_the_sumo_command_round_trips_through_a_shell(tmp_path):
    out = tmp_path / "run dir; touch INJECTED; $(touch INJECTED2) `touch INJECTED3`"
    sumo_cfs.run(PLATOON, out=out, steps=1)
    text = (out / "sumo_command.txt").read_text()
    argv = shlex.split(text)
    assert argv[argv.index("--tripinfo-output") + 1] == str(out / "tripinfo.xml")
    assert argv[argv.index("--collision-output") + 1] == str(out / "sumo_collisions.xml")
    assert argv[argv.index("-n") + 1] == str(ROOT / "networks" / "highway" / "highway.net.xml")
    assert Path(argv[0]).name == "sumo"
    # pasted into sh with printf in front of it: the words sh passes on are exactly argv
    shown = subprocess.run(["sh", "-c", "printf '%s\\0' " + text], cwd=tmp_path,
                           capture_output=True, check=True)
    assert shown.stdout.decode().split("\0")[:-1] == argv
    assert not list(tmp_path.glob("INJECTED*"))
    # and SUMO itself, pasted as is (with an early end), loads the network and writes where argv says
    subprocess.run(["sh", "-c", text.strip() + " --end 0.1"], cwd=tmp_path, capture_output=True,
                   check=True, timeout=60)
    assert not list(tmp_path.glob("INJECTED*")) and (out / "tripinfo.xml").is_file()
