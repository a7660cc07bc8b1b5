"""The paper's Tables I-III built from the runs' summaries, with the paper's values beside ours.

Input: the rows of the batches' ``summary.csv`` (one per run; the columns of each run's own
summary). Output per table: a DataFrame (written as CSV) and a Markdown table whose "paper" columns
are the published numbers (:mod:`.values`), followed by the checks a reviewer makes (who is faster,
whose cost is lower, who reaches the goals first, collisions), computed from the same numbers and
stated whichever way they come out.

Total cost, defined once: the sum over replannings and vehicles of the objective J of each new plan
without its constant term 1/2 c_o x_ref' x_ref, in world coordinates (the reading the paper implies
by its negative values). That constant depends on where the reference lies, so the number also
rewards distance travelled, not only optimality: compare it between runs of the same scenario,
duration and progress.
"""

from __future__ import annotations

import pandas as pd

from .values import TABLE_I, TABLE_II, TABLE_III


def _pick(runs: pd.DataFrame, scenario: str, planner: str, tracking: str | None = None) -> pd.Series:
    sel = (runs["scenario"] == scenario) & (runs["planner"] == planner)
    if tracking is not None:
        sel &= runs["tracking"] == tracking
    rows = runs[sel]
    if len(rows) != 1:
        raise KeyError(f"expected one run of {scenario} / {planner} / {tracking}, found {len(rows)}")
    return rows.iloc[0]


def _num(value: object) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")


def table_i(runs: pd.DataFrame) -> pd.DataFrame:
    """Computation time [s] per replanning: centralized round; distributed per vehicle and total."""
    out = []
    for N, paper in TABLE_I.items():
        c = _pick(runs, f"platoon-N{N}", "mccfs")
        d = _pick(runs, f"platoon-N{N}", "cfs-dmpc")
        ours = {"centr_avg": _num(c["round_ms_mean"]) / 1e3, "centr_max": _num(c["round_ms_max"]) / 1e3,
                "distr_each": _num(d["planning_ms_mean"]) / 1e3,
                "distr_total": _num(d["round_ms_mean"]) / 1e3,
                "distr_total_max": _num(d["round_ms_max"]) / 1e3}
        row = {"N": N}
        for k, v in ours.items():
            row[k] = v
            row[f"{k}_paper"] = paper[k]
        row["speedup"] = row["centr_avg"] / row["distr_total"]
        row["speedup_paper"] = paper["centr_avg"] / paper["distr_total"]
        out.append(row)
    return pd.DataFrame(out)


def table_ii(runs: pd.DataFrame) -> pd.DataFrame:
    """Total cost (see the module docstring) with (w/) and without (w/o) tracking errors."""
    out = []
    for N, paper in TABLE_II.items():
        ours = {
            "w_centr": _pick(runs, f"platoon-N{N}", "mccfs")["total_cost"],
            "w_distr": _pick(runs, f"platoon-N{N}", "cfs-dmpc")["total_cost"],
            "wo_centr": _pick(runs, f"platoon-N{N}-ideal", "mccfs")["total_cost"],
            "wo_distr": _pick(runs, f"platoon-N{N}-ideal", "cfs-dmpc")["total_cost"],
            "fine_w": _pick(runs, f"platoon-N{N}-fine", "cfs-dmpc", "controller")["total_cost"],
            "fine_wo": _pick(runs, f"platoon-N{N}-fine", "cfs-dmpc", "ideal")["total_cost"],
        }
        ours = {k: _num(v) for k, v in ours.items()}
        ours["fine_ratio"] = ours["fine_w"] / ours["fine_wo"]
        row = {"N": N}
        for k, v in ours.items():
            row[k] = v
            row[f"{k}_paper"] = paper[k]
        out.append(row)
    return pd.DataFrame(out)


def table_iii(runs: pd.DataFrame) -> pd.DataFrame:
    """ORCA (RVO) vs CFS-DMPC on the unstructured swap: path length, time to goals, time/step."""
    out = []
    for N, paper in TABLE_III.items():
        r = _pick(runs, f"circle-N{N}", "orca")
        m = _pick(runs, f"circle-N{N}", "cfs-dmpc")
        ours = {"length_rvo": r["mean_path_length_m"], "length_mpc": m["mean_path_length_m"],
                "duration_rvo": r["all_arrived_s"], "duration_mpc": m["all_arrived_s"],
                "time_rvo": _num(r["planning_ms_mean"]) / 1e3,
                "time_mpc": _num(m["planning_ms_mean"]) / 1e3}
        row = {"N": N}
        for k, v in ours.items():
            row[k] = _num(v)
            row[f"{k}_paper"] = paper[k]
        out.append(row)
    return pd.DataFrame(out)


HEADERS = {
    "centr_avg": "Centr. avg", "centr_max": "Centr. max", "distr_each": "Distr. avg (each)",
    "distr_total": "Distr. avg (total)", "distr_total_max": "Distr. max (total)",
    "speedup": "Centr./distr. avg",
    "w_centr": "w/ Centr.", "w_distr": "w/ Distr.", "wo_centr": "w/o Centr.",
    "wo_distr": "w/o Distr.", "fine_w": "Distr. 0.02 s w/", "fine_wo": "Distr. 0.02 s w/o",
    "fine_ratio": "Ratio w/ / w/o",
    "length_rvo": "Length RVO [m]", "length_mpc": "Length MPC [m]",
    "duration_rvo": "Duration RVO [s]", "duration_mpc": "Duration MPC [s]",
    "time_rvo": "Time RVO (each) [s]", "time_mpc": "Time MPC (each) [s]",
}


def markdown(df: pd.DataFrame, digits: int = 4) -> str:
    """``df`` as a Markdown table, each metric as "ours" then "paper" columns."""
    cols = [c for c in df.columns if c != "N" and not c.endswith("_paper")]
    head = ["N"] + [f"{HEADERS.get(c, c)} {who}" for c in cols for who in ("ours", "paper")]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, row in df.iterrows():
        cells = [str(int(row["N"]))]
        for c in cols:
            for v in (row[c], row[f"{c}_paper"]):
                cells.append("n/a" if pd.isna(v) else f"{v:.{digits}g}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def checks(name: str, df: pd.DataFrame, runs: pd.DataFrame) -> list[str]:
    """What a reviewer checks against the paper's claims, computed from our numbers."""
    out = []
    if name == "table_i":
        for _, r in df.iterrows():
            out.append(f"N = {int(r.N)}: centralized / distributed time per replanning "
                       f"{r.speedup:.2f}x (paper {r.speedup_paper:.1f}x)")
        out.append("paper's claim, distributed more than 10x faster: "
                   + ("holds" if (df.speedup > 10).all() else "does not hold here"))
    elif name == "table_ii":
        lower = [int(r.N) for _, r in df.iterrows() if r.w_centr < r.w_distr and r.wo_centr < r.wo_distr]
        out.append("paper's claim, centralized cost lower than distributed (w/ and w/o): holds for N = "
                   + (", ".join(map(str, lower)) if lower else "none"))
        out.append("paper's claim, tracking errors cost optimality (|w/| < |w/o| at 0.02 s): holds for N = "
                   + ", ".join(str(int(r.N)) for _, r in df.iterrows() if r.fine_ratio < 1))
    elif name == "table_iii":
        faster = [int(r.N) for _, r in df.iterrows() if r.duration_mpc < r.duration_rvo]
        out.append("paper's claim, CFS-DMPC reaches the goals sooner than RVO: holds for N = "
                   + (", ".join(map(str, faster)) if faster else "none"))
    bad = runs[(runs["collisions_own"].astype(float) > 0) | (runs["collisions_sumo"].astype(float) > 0)]
    out.append("all runs collision-free (own footprint check and SUMO's)" if bad.empty else
               "collisions in: " + ", ".join(f"{r.scenario} [{r.planner}]" for _, r in bad.iterrows()))
    return out
