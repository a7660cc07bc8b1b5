"""``sumo_cfs reproduce``: the paper's three comparisons and its section IV figures, re-run.

The runs are the sweep files under ``configs/paper/`` (``table1.yaml``, ``table2.yaml``,
``table3.yaml``), executed by the batch engine (one process per run) into ``OUT/<table>/``; the
tables are built from their summaries by :mod:`.tables` and written as ``OUT/table_<n>.csv`` and
``.md``, all three together with their checks in ``OUT/tables.md``. The figures are the six paper
scenarios (``configs/*.yaml``) run as configured and drawn like the paper's into
``OUT/figures/<scenario>.png``. One worker by default: the tables report computation times, and
runs sharing the cores would inflate each other's.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..batch.engine import run_batch
from ..batch.sweep import load_sweep
from . import tables

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
SWEEPS = ("table1", "table2", "table3")
FIGURES = ("unstructured", "intersection", "crossing", "platoon", "merge", "overtake")
TITLES = {
    "table_i": "Table I: computation time [s] per replanning",
    "table_ii": "Table II: total cost (sum over replannings and vehicles of J without its constant)",
    "table_iii": "Table III: RVO (ORCA) vs CFS-DMPC on the unstructured road",
}


def _summaries(out: Path, names: tuple[str, ...]) -> pd.DataFrame:
    frames = [pd.read_csv(out / n / "summary.csv") for n in names]
    runs = pd.concat(frames, ignore_index=True)
    failed = runs[runs["status"] != "ok"]
    if not failed.empty:
        raise RuntimeError("runs failed: " + ", ".join(failed["run_id"]) + f" (see {out}/*/logs/)")
    return runs


def figures(out: Path, quiet: bool) -> list[Path]:
    """Run the six paper scenarios as configured and draw each like the paper's figures."""
    from ..results.plot import plot_run
    from ..scenarios.files import load
    from ..sim.cosim import run

    pngs = []
    for name in FIGURES:
        cfg, net = load(CONFIGS / f"{name}.yaml")
        summary = run(cfg, net, out / "figures" / name)
        if not quiet:
            print(summary.line())
        pngs.append(plot_run(out / "figures" / name, out / "figures" / f"{name}.png"))
    return pngs


def reproduce(out: Path, workers: int = 1, resume: bool = False, quiet: bool = False) -> list[Path]:
    """Run the paper's comparisons into ``out``; returns the files written."""
    out = Path(out)
    for name in SWEEPS:
        result = run_batch(load_sweep(CONFIGS / "paper" / f"{name}.yaml"), out / name,
                           workers=workers, resume=resume, progress=not quiet)
        if not quiet:
            print(f"{name}: {result.line()}")
    built = {
        "table_i": (tables.table_i, ("table1",)),
        "table_ii": (tables.table_ii, ("table1", "table2")),
        "table_iii": (tables.table_iii, ("table3",)),
    }
    written, report = [], ["# The paper's comparisons, reproduced", ""]
    for key, (build, sources) in built.items():
        runs = _summaries(out, sources)
        df = build(runs)
        df.to_csv(out / f"{key}.csv", index=False)
        md = tables.markdown(df)
        (out / f"{key}.md").write_text(f"## {TITLES[key]}\n\n{md}")
        report += [f"## {TITLES[key]}", "", md] + [f"- {c}" for c in tables.checks(key, df, runs)] + [""]
        written += [out / f"{key}.csv", out / f"{key}.md"]
    (out / "tables.md").write_text("\n".join(report))
    written.append(out / "tables.md")
    return written + figures(out, quiet)
