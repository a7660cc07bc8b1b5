"""``sumo_cfs bench inputs``: how fast, and in how much memory, a large route file is validated.

Writes a route file of ``size_mb`` MB (vehicles with inline routes on the bundled intersection, as
duarouter writes them; ``--quick``: 10 MB) into a temporary folder, plain and gzipped, and reads
each with the demand check of ``validate`` (:func:`~sumo_cfs.scenarios.demand.read_demand`). It
reports the seconds per 10 MB of XML (wall clock, and the process's CPU time, which other
processes on the machine do not inflate) and the growth of the resident memory while reading (the
highest resident set sampled during the read minus the resident set before it). Targets: under
2 s per 10 MB and under 100 MB. Prints the table, then one line of JSON.
"""

from __future__ import annotations

import gzip
import json
import resource
import tempfile
import threading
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


def write_routes(path: Path, size_mb: float) -> tuple[int, float]:
    """A route file of about ``size_mb`` MB of XML, gzipped if its name ends in ``.gz``, written in
    chunks; returns its number of vehicles and its MB of XML."""
    target = int(size_mb * 1e6)
    opener = gzip.open if path.suffix == ".gz" else open
    written, i = 0, 0
    with opener(path, "wt", encoding="utf-8") as out:
        head = '<routes>\n    <vType id="car"/>\n'
        out.write(head)
        written += len(head)
        while written < target:
            chunk = "".join(_ROW.format(i=k, t=k * 0.1) for k in range(i, i + 1_000))
            out.write(chunk)
            written += len(chunk)
            i += 1_000
        out.write("</routes>\n")
    return i, (written + len("</routes>\n")) / 1e6


def _rss_mb() -> float:
    """The resident set now [MB] (Linux: /proc/self/statm)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * resource.getpagesize() / 1e6


class _RssSampler(threading.Thread):
    """The highest resident set seen while it runs, sampled every 5 ms (the process's own peak,
    ``ru_maxrss``, would hide a growth under an earlier, higher peak)."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.peak = _rss_mb()
        self._done = threading.Event()

    def run(self) -> None:
        while not self._done.wait(0.005):
            self.peak = max(self.peak, _rss_mb())

    def stop(self) -> float:
        self._done.set()
        self.join()
        return max(self.peak, _rss_mb())


def measure(path: Path, xml_mb: float) -> dict:
    """Read ``path`` as ``validate`` does; seconds per 10 MB of XML and resident memory growth."""
    net = read_net(bundled_net("intersection"))
    before = _rss_mb()
    sampler = _RssSampler()
    sampler.start()
    t0, c0 = time.perf_counter(), time.process_time()
    demand = read_demand([("route_files[0]", path)], net, "intersection.net.xml")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = sampler.stop()
    return {"file": path.name, "xml_mb": round(xml_mb, 1),
            "file_mb": round(path.stat().st_size / 1e6, 1),
            "vehicles": demand.count, "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "s_per_10mb": round(wall / xml_mb * 10, 3), "cpu_s_per_10mb": round(cpu / xml_mb * 10, 3),
            "rss_growth_mb": round(max(0.0, peak - before), 1)}


def run(size_mb: float = 100.0, echo: Callable[[str], None] = print) -> dict:
    """Both files; prints the table as it goes and returns the JSON-able results."""
    out: dict = {"xml_mb": size_mb, "target_s_per_10mb": TARGET_S_PER_10MB,
                 "target_rss_growth_mb": TARGET_RSS_MB}
    echo(f"validating a {size_mb:g} MB route file (resident set before: {_rss_mb():.0f} MB)")
    echo(f"{'file':<22}{'XML MB':>8}{'file MB':>8}{'vehicles':>10}{'wall s':>9}{'s/10MB':>9}"
         f"{'cpu s/10MB':>11}{'RSS +MB':>9}")
    with tempfile.TemporaryDirectory(prefix="sumo_cfs_bench_inputs_") as d:
        for name in ("routes.rou.xml", "routes.rou.xml.gz"):
            path = Path(d) / name
            _, xml_mb = write_routes(path, size_mb)
            m = measure(path, xml_mb)
            out[name] = m
            echo(f"{m['file']:<22}{m['xml_mb']:>8.1f}{m['file_mb']:>8.1f}{m['vehicles']:>10d}{m['wall_s']:>9.2f}"
                 f"{m['s_per_10mb']:>9.3f}"
                 f"{m['cpu_s_per_10mb']:>11.3f}{m['rss_growth_mb']:>9.1f}")
            path.unlink()
    return out


def main(size_mb: float = 100.0) -> None:
    print(json.dumps(run(size_mb)))


if __name__ == "__main__":
    main()
