"""``sumo_cfs plot DIR`` on a batch folder: each metric against a swept key, one line per planner.

Reads ``DIR/summary.csv`` (from ``sumo_cfs batch``) and the swept keys (``DIR/batch.json``; else the
dotted columns of the summary). Only runs with status ``ok`` are drawn; an ok run without its
summary values (a damaged run folder) is refused, naming the run, rather than drawn around.

- x: ``x`` if given, else the first swept key whose name contains ``demand``, else the first numeric
  swept key that is not a seed, else the first other non-seed key (drawn as categories), else the
  seed. A seed key is one whose last part contains ``seed`` (``sim.seed``).
- Lines: one per ``planner.kind`` and per combination of the other swept non-seed keys (named in the
  label); the runs of a line at one x (the seeds) give the median (line) and the min-max band.
- Subplots: one per metric, by default those of :data:`DEFAULT_METRICS` the summary has finite
  values for (``inf``, e.g. the min distance of a run where no two vehicles met, counts as missing).

Written to ``DIR/summary.png`` unless ``out`` is given, in the format its suffix names (through a
temporary file, replaced at once).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (after choosing the non-interactive backend)
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .plot import PlotError, image_format, read_csv, save  # noqa: E402

DEFAULT_METRICS = ("collisions_own", "min_distance", "mean_speed", "throughput_veh_h",
                   "mean_travel_time_s", "time_loss_s", "planning_ms_mean", "real_time_factor")
LABELS = {
    "collisions_own": "own collisions", "collisions_sumo": "SUMO collisions",
    "min_distance": "min distance [m]", "mean_speed": "mean speed [m/s]",
    "throughput_veh_h": "throughput [veh/h]", "mean_travel_time_s": "mean travel time [s]",
    "time_loss_s": "time loss [s]", "planning_ms_mean": "planning time, mean [ms]",
    "planning_ms_max": "planning time, max [ms]", "real_time_factor": "real-time factor",
    "consensus_tr": "consensus [T_r]", "wall_s": "wall time [s]",
}
COLS = 3  # subplots per row at most


def _is_seed(key: str) -> bool:
    return "seed" in key.rsplit(".", 1)[-1]


def _swept(batch_dir: Path, df: pd.DataFrame) -> list[str]:
    manifest = batch_dir / "batch.json"
    if manifest.is_file():
        try:
            keys = json.loads(manifest.read_text()).get("swept")
        except (OSError, json.JSONDecodeError, AttributeError):
            keys = None
        if isinstance(keys, list):
            return [k for k in keys if k in df.columns]
    cols = list(df.columns)
    start = cols.index("error") + 1 if "error" in cols else 0
    return [c for c in cols[start:] if "." in c]


def _numeric(s: pd.Series) -> pd.Series | None:
    """``s`` as numbers if every present value is one (booleans stay categories), else None."""
    if pd.api.types.is_bool_dtype(s):
        return None
    num = pd.to_numeric(s, errors="coerce")
    return num if num.notna().sum() == s.notna().sum() and num.notna().any() else None


def _finite(s: pd.Series) -> pd.Series:
    """Numbers with inf (a min distance when no two vehicles met, say) as missing."""
    return pd.to_numeric(s, errors="coerce").replace([np.inf, -np.inf], np.nan)


def _default_x(swept: list[str], ok: pd.DataFrame) -> str:
    non_seed = [k for k in swept if not _is_seed(k)]
    for pick in ([k for k in swept if "demand" in k],
                 [k for k in non_seed if _numeric(ok[k]) is not None],
                 [k for k in non_seed if k != "planner.kind"], non_seed, swept):
        if pick:
            return pick[0]
    raise PlotError("the batch swept no key to plot against")


def _label(keys: Sequence[str], values: tuple) -> str:
    if len(keys) == 1 and keys[0] == "planner.kind":
        return str(values[0])
    return ", ".join(f"{k}={v}" for k, v in zip(keys, values, strict=True))


def _refuse_damaged(batch_dir: Path, ok: pd.DataFrame, swept: list[str]) -> None:
    """:class:`PlotError` naming the first run with status ok whose own summary values (its
    planner above all) are missing: its run folder was damaged and the batch summary took that
    in. Such a run is not drawn around: the batch is checked and resumed first."""
    own = [c for c in ok.columns if c not in ("run_id", "status", "error", *swept)]
    key = ["planner"] if "planner" in own else own
    damaged = ok[ok[key].isna().all(axis=1)] if key else ok.iloc[:0]
    if not damaged.empty:
        rid = damaged["run_id"].iloc[0]
        raise PlotError(f"{batch_dir / 'summary.csv'}: run {rid}: status ok but no summary values "
                        f"(a damaged run folder); find such runs with sumo_cfs check {batch_dir} "
                        "and re-run them with sumo_cfs batch SWEEP --resume")


def plot_batch(batch_dir: Path, out: Path | None = None, x: str | None = None,
               metrics: Sequence[str] = ()) -> Path:
    """Draw the batch folder's metrics against a swept key; returns the image's path."""
    batch_dir = Path(batch_dir)
    out = Path(out) if out else batch_dir / "summary.png"
    fmt = image_format(out)
    path = batch_dir / "summary.csv"
    if not path.is_file():
        raise PlotError(f"{batch_dir}: no summary.csv, so no batch to plot")
    df = read_csv(path, ("status",), dtype={"run_id": str, "status": str, "error": str})
    swept = _swept(batch_dir, df)
    ok = df[df.status == "ok"]
    if ok.empty:
        raise PlotError(f"{path}: no run with status ok to plot")
    _refuse_damaged(batch_dir, ok, swept)
    if x is None:
        x = _default_x(swept, ok)
    elif x not in swept:
        raise PlotError(f"{batch_dir}: --x {x}: not a swept key (swept: {', '.join(swept) or 'none'})")
    numeric_cols = [c for c in df.columns if c not in ("run_id", "status", "error", *swept)
                    and _numeric(ok[c]) is not None and _finite(ok[c]).notna().any()]
    if metrics:
        for m in metrics:
            if m not in numeric_cols:
                raise PlotError(f"{batch_dir}: --metric {m}: not a numeric column with values "
                                f"(numeric: {', '.join(numeric_cols)})")
        chosen = list(dict.fromkeys(metrics))
    else:
        chosen = [m for m in DEFAULT_METRICS if m in numeric_cols]
        if not chosen:
            raise PlotError(f"{path}: none of the default metrics ({', '.join(DEFAULT_METRICS)}) "
                            f"has values; pass --metric")
    seeds = [k for k in swept if _is_seed(k) and k != x]
    groups = sorted((k for k in swept if k != x and not _is_seed(k)),
                    key=lambda k: k != "planner.kind")

    ok = ok.copy()
    xnum = _numeric(ok[x])
    if xnum is not None:
        ok["_x"] = xnum
        ticks = None
    else:
        cats = list(dict.fromkeys(df[x].astype(str)))  # in run order, failed runs' values too
        ok["_x"] = ok[x].astype(str).map({c: i for i, c in enumerate(cats)}).astype(float)
        ticks = cats
    parts = list(ok.groupby(groups, sort=False, dropna=False)) if groups else [((), ok)]
    single = (", ".join(dict.fromkeys(ok["planner"].astype(str)))
              if "planner" in ok.columns and x != "planner.kind" else None)  # one line's label
    xs = np.sort(ok["_x"].dropna().unique())

    n = len(chosen)
    ncols = min(COLS, n)
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, 3.4 * nrows), dpi=110,
                             squeeze=False)
    for ax, metric in zip(axes.flat, chosen, strict=False):
        for i, (values, rows) in enumerate(parts):
            values = values if isinstance(values, tuple) else (values,)
            y = _finite(rows[metric])
            stats = y.groupby(rows["_x"]).agg(["median", "min", "max"]).sort_index()
            stats = stats.dropna(subset=["median"])
            if stats.empty:
                continue
            color = f"C{i % 10}"
            label = _label(groups, values) if groups else single
            if ticks is None:
                ax.plot(stats.index, stats["median"], "o-", color=color, lw=1.5, ms=4, label=label)
                if (stats["max"] > stats["min"]).any():
                    ax.fill_between(stats.index, stats["min"], stats["max"], color=color,
                                    alpha=0.18, lw=0)
            else:  # categories: no line between them; the band as an error bar
                shift = (i - (len(parts) - 1) / 2) * 0.08
                med = stats["median"].to_numpy()
                ax.errorbar(stats.index + shift, med,
                            yerr=[med - stats["min"].to_numpy(), stats["max"].to_numpy() - med],
                            fmt="o", color=color, ms=5, capsize=3, label=label)
        ax.set_title(LABELS.get(metric, metric), fontsize=10)
        ax.set_xlabel(x)
        ax.grid(True, alpha=0.3)
        if ticks is not None:
            ax.set_xticks(np.arange(len(ticks)), ticks, rotation=30 if len(ticks) > 3 else 0,
                          ha="right" if len(ticks) > 3 else "center")
            ax.set_xlim(-0.5, len(ticks) - 0.5)
        elif len(xs) <= 12:
            ax.set_xticks(xs)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        axes.flat[0].legend(handles, labels, fontsize=8, loc="best")
    over = f"median over {', '.join(seeds)}, band min-max" if seeds else "one run per point"
    dropped = len(df) - len(ok)
    note = f"; {dropped} run{'s' if dropped != 1 else ''} not ok left out" if dropped else ""
    fig.suptitle(f"{batch_dir.resolve().name}: {len(ok)} runs, {over}{note}", fontsize=11)
    fig.tight_layout()
    return save(fig, out, fmt)


def median_table(batch_dir: Path) -> Path:
    """``DIR/summary_median.csv``: per point of the sweep (the swept keys but the seeds), the number
    of ok runs and the median over the seeds of every numeric summary column."""
    batch_dir = Path(batch_dir)
    df = pd.read_csv(batch_dir / "summary.csv")
    ok = df[df["status"] == "ok"]
    swept = _swept(batch_dir, df)
    keys = [k for k in swept if not _is_seed(k)]
    skip = set(swept) | {"run_id", "status", "error"}
    metrics = {c: _finite(ok[c]) for c in ok.columns
               if c not in skip and _numeric(ok[c]) is not None}
    table = pd.DataFrame({**{k: ok[k] for k in keys}, **metrics})
    grouped = table.groupby(keys, sort=False, dropna=False) if keys else table.groupby(lambda _: 0)
    out = grouped.median()
    out.insert(0, "runs", grouped.size())
    path = batch_dir / "summary_median.csv"
    out.reset_index(drop=not keys).to_csv(path, index=False)
    return path
