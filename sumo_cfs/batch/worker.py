"""One run of a batch in its own process: ``python -m sumo_cfs.batch.worker BASE OUT OVERRIDES_JSON``.

libsumo holds one simulation per process, and a SUMO crash must not take the batch with it, so the
batch engine starts this module once per run. It loads ``BASE`` with the overrides (a JSON object
of dotted keys), resolves its files and co-simulates it without a progress bar; the results go to
``OUT`` through the run writer (``OUT.partial/`` renamed to ``OUT/`` at the end, so
``OUT/summary.csv`` exists only for a complete run).

Exit status 0 with the summary line on stdout. A known failure writes one line starting with
:data:`ERROR_MARK` to stderr and exits with 2 (a config the overrides make invalid), 1 (the run
failed: a vehicle that cannot be placed, SUMO) or 3 (bad arguments); anything else leaves its
traceback, whose last line the engine records.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ERROR_MARK = "sumo_cfs-worker: "  # starts the worker's own one-line failure reasons on stderr


def _fail(message: str, status: int) -> int:
    print(f"{ERROR_MARK}{message}", file=sys.stderr)
    return status


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 3:
        return _fail("usage: python -m sumo_cfs.batch.worker BASE OUT OVERRIDES_JSON", 3)
    base, out, text = Path(args[0]), Path(args[1]), args[2]
    try:
        overrides = json.loads(text)
    except json.JSONDecodeError as exc:
        return _fail(f"overrides are not valid JSON: {exc}", 3)
    if not isinstance(overrides, dict):
        return _fail("overrides must be a JSON object of dotted keys", 3)

    from ..config import ConfigError, load, resolve_files
    from ..scenarios.routes import ScenarioError
    from ..sim.cosim import run
    from ..sim.session import SumoError

    try:
        cfg, net = load(base, overrides)
        sumocfg, route_files = resolve_files(cfg, base)
    except ConfigError as exc:
        return _fail(f"config: {exc}", 2)
    try:
        summary = run(cfg, net, out, sumocfg=sumocfg, route_files=route_files)
    except ScenarioError as exc:
        return _fail(f"scenario: {exc}", 1)
    except SumoError as exc:
        return _fail(f"SUMO: {exc}", 1)
    print(summary.line())
    return 0


if __name__ == "__main__":
    sys.exit(main())
