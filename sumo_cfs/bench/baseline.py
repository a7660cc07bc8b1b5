"""``bench sim --against REV`` case 1's bridge time with the code of other git revisions of this
repository (each a ``git archive`` run in a subprocess, right after this code's runs on the same
machine), and the ratios to this code's."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
_BASELINE_SCRIPT = """
import json, sys, tempfile
from pathlib import Path
from sumo_cfs.bench.sim import scene
from sumo_cfs.scenarios.networks import bundled_net
from sumo_cfs.sim.cosim import run
sizes, steps, out = json.loads(sys.argv[1]), int(sys.argv[2]), {}
with tempfile.TemporaryDirectory() as d:
    for n in sizes:
        v = run(scene(n, steps), bundled_net("highway"), Path(d) / str(n), steps=steps).values
        out[n] = 1e6 * v["time_bridge_s"] / steps / n
print(json.dumps(out))
"""


def _bridge_at(commit: str, sizes: tuple[int, ...], steps: int, tmp: Path) -> dict[str, float]:
    """Case 1's bridge us per controlled vehicle with the code of ``commit`` (a ``git archive``
    of it, run in a subprocess)."""
    src = tmp / f"code_{len(list(tmp.glob('code_*')))}"
    src.mkdir()
    tar = subprocess.run(["git", "-C", str(REPO), "archive", commit], capture_output=True,
                         check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(src)], input=tar, check=True)
    res = subprocess.run([sys.executable, "-c", _BASELINE_SCRIPT, json.dumps(list(sizes)),
                          str(steps)], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(src)}, cwd=src)
    return json.loads(res.stdout.strip().splitlines()[-1])


def baseline_bridge(sizes: tuple[int, ...], steps: int, tmp: Path, now: dict, echo,
                    against: tuple[str, ...] = ()) -> dict | None:
    """Case 1's bridge time per controlled vehicle with the code of each revision in ``against``
    (run right after this code's runs, same machine), and the ratios to this code's; None when
    none could be measured."""
    old = {}
    for rev in against:
        try:
            old[rev] = _bridge_at(rev, sizes, steps, tmp)
        except (OSError, subprocess.CalledProcessError) as exc:
            echo(f"bridge against {rev}: not measured ({exc})")
    if not old:
        return None
    echo("bridge per controlled vehicle and step [us], this code against "
         + ", ".join(old) + ", same machine, same run")
    echo(f"{'N':<10}{'now':>9}" + "".join(f"{n:>10}{'ratio':>8}" for n in old))
    out = {}
    for n in sizes:
        a = now[f"N{n}"]["bridge_us_per_vehicle"]
        row = {"now_us": a}
        line = f"{'N=' + str(n):<10}{a:>9.1f}"
        for name, b in old.items():
            row[f"{name}_us"] = round(b[str(n)], 2)
            row[f"{name}_speedup"] = float(f"{b[str(n)] / a:.3g}")  # 3 digits also below 0.1
            line += f"{b[str(n)]:>10.1f}{b[str(n)] / a:>7.2f}x"
        out[f"N{n}"] = row
        echo(line)
    echo("target: at most 15 us per controlled vehicle and step")
    return out
