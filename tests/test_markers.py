"""The ``sumo`` marker's module list and the guard that keeps ``-m "not sumo"`` free of SUMO."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from .conftest import SLOW_MODULES, SUMO_MODULES, _starts_sumo

TESTS = Path(__file__).resolve().parent
# names in a test module's source that mean it talks to SUMO or runs one of its tools
SUMO_WORDS = re.compile(r"\b(libsumo|traci|netconvert|netgenerate|randomTrips|SumoSession|cosim|sim\.loop)\b")


def test_listed_modules_exist():
    for rel in SUMO_MODULES | SLOW_MODULES:
        assert (TESTS / rel).is_file(), rel
    assert SLOW_MODULES <= SUMO_MODULES


def test_modules_that_name_sumo_are_listed():
    unlisted = [f.relative_to(TESTS).as_posix() for f in sorted(TESTS.rglob("test_*.py"))
                if f.name not in ("test_style.py", "test_markers.py")
                and SUMO_WORDS.search(f.read_text())
                and f.relative_to(TESTS).as_posix() not in SUMO_MODULES]
    assert unlisted == []


def test_the_guard_knows_what_starts_sumo():
    assert _starts_sumo(["sumo", "-c", "x.sumocfg"]) and _starts_sumo(["/opt/bin/netconvert"])
    assert _starts_sumo([sys.executable, "tools/randomTrips.py", "-n", "x.net.xml"])
    assert _starts_sumo([sys.executable, "-m", "sumo_cfs.batch.worker", "cfg.yaml"])
    assert _starts_sumo("netgenerate")
    assert not _starts_sumo(["ruff", "check", "sumo_cfs"])
    assert not _starts_sumo([sys.executable, "-m", "mkdocs", "build"])
