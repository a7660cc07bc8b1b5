"""``sumo_cfs bench inputs``: how fast, and in how much memory, a large route file is validated.

Writes a route file of ``size_mb`` MB (vehicles with inline routes on the bundled intersection, as
duarouter writes them; ``--quick``: 10 MB) into a temporary folder, plain and gzipped, and reads
each with the demand check of ``validate`` (:func:`~sumo_cfs.scenarios.demand.read_demand`). It
reports the seconds per 10 MB of XML and the growth of the resident memory while reading (the
process's peak resident set after the read minus the resident set before it: an upper bound, the
peak counts every earlier read too; targets: under 2 s per 10 MB and under 100 MB). Prints the
table, then one line of JSON.
"""

from __future__ import annotations

import gzip
import json
import resource
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from ..scenarios.demand import read_demand
from ..scenarios.networks import bundled_net
from ..scenarios.routes import read_net

TARGET_S_PER_10MB = 2.0
TARGET_RSS_MB = 100.0
_ROW = ('    <vehicle id="v{i}" type="car" depart="{t:.2f}" departLane="best" departSpeed="max">\n'
        '        <route edges="S2C C2N"/>\n    </vehicle>\n')


def write_routes(path: Path, size_mb: float) -> int:
    """A route file of about ``size_mb`` MB, gzipped if its name ends in ``.gz``, written in
    chunks; returns its number of vehicles."""
    target = int(size_mb * 1e6)
    opener = gzip.open if path.suffix == ".gz" else open
    written, i = 0, 0
    with opener(path, "wt", encoding="utf-8") as out:
        head = '<routes>\n    <vType id="car"/>\n'
        out.write(head)
        written += len(head)
        while written < target:
            chunk = "".join(_ROW.format(i=k, t=k * 0.1) for k in range(i, i + 10_000))
            out.write(chunk)
            written += len(chunk)
            i += 10_000
        out.write("</routes>\n")
    return i


def _rss_mb() -> float:
    """The resident set now [MB] (Linux: /proc/self/statm)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * resource.getpagesize() / 1e6


def _peak_mb() -> float:
    """The resident set's peak so far [MB] (ru_maxrss is in kB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3


def measure(path: Path, xml_mb: float) -> dict:
    """Read ``path`` as ``validate`` does; seconds per 10 MB of XML and resident memory growth."""
    net = read_net(bundled_net("intersection"))
    before = _rss_mb()
    t0 = time.perf_counter()
    demand = read_demand([("route_files[0]", path)], net, "intersection.net.xml")
    wall = time.perf_counter() - t0
    return {"file": path.name, "file_mb": round(path.stat().st_size / 1e6, 1),
            "vehicles": demand.count, "wall_s": round(wall, 2),
            "s_per_10mb": round(wall / xml_mb * 10, 3),
            "rss_growth_mb": round(max(0.0, _peak_mb() - before), 1)}


def run(size_mb: float = 100.0, echo: Callable[[str], None] = print) -> dict:
    """Both files; prints the table as it goes and returns the JSON-able results."""
    out: dict = {"xml_mb": size_mb, "target_s_per_10mb": TARGET_S_PER_10MB,
                 "target_rss_growth_mb": TARGET_RSS_MB}
    echo(f"validating a {size_mb:g} MB route file (peak resident set before: {_peak_mb():.0f} MB)")
    echo(f"{'file':<22}{'MB':>8}{'vehicles':>10}{'wall s':>9}{'s/10MB':>9}{'RSS +MB':>9}")
    with tempfile.TemporaryDirectory(prefix="sumo_cfs_bench_inputs_") as d:
        for name in ("routes.rou.xml", "routes.rou.xml.gz"):
            path = Path(d) / name
            write_routes(path, size_mb)
            m = measure(path, size_mb)
            out[name] = m
            echo(f"{m['file']:<22}{m['file_mb']:>8.1f}{m['vehicles']:>10d}{m['wall_s']:>9.2f}"
                 f"{m['s_per_10mb']:>9.3f}{m['rss_growth_mb']:>9.1f}")
            path.unlink()
    return out


def main(size_mb: float = 100.0) -> None:
    print(json.dumps(run(size_mb)))


if __name__ == "__main__":
    main()
