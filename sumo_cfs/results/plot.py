"""``sumo_cfs plot DIR``: a run's executed trajectories drawn like the paper's figures.

Each controlled vehicle's executed path, a circle at its start, a square at its end and a star every
5 ``T_r``; the plans at the round where consensus was reached dashed; SUMO's own vehicles thin and
grey; the lane centrelines of the network in the background.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (after choosing the non-interactive backend)
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

MARK_EVERY = 5  # stars every this many T_r, as in the paper


class PlotError(Exception):
    """A folder that holds no complete run."""


def plot_run(run_dir: Path, out: Path | None = None) -> Path:
    """Draw ``run_dir``'s trajectories to ``out`` (default ``run_dir/trajectories.png``)."""
    run_dir = Path(run_dir)
    if not (run_dir / "summary.csv").is_file():
        raise PlotError(f"{run_dir}: no summary.csv, so no complete run to plot")
    traj = pd.read_csv(run_dir / "trajectories.csv", dtype={"vehicle_id": str, "lane_id": str})
    summary = pd.read_csv(run_dir / "summary.csv").iloc[0]
    cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
    T_r = float(cfg["sim"]["T_r"])
    fig, ax = plt.subplots(figsize=(10, 5), dpi=120)
    _lanes(ax, run_dir, traj)
    for _, rows in traj[traj.controlled == 0].groupby("vehicle_id"):
        ax.plot(rows.x, rows.y, color="0.7", lw=0.8)
    plans = None
    if (run_dir / "plans.csv").is_file() and pd.notna(summary.get("consensus_at_s")):
        plans = pd.read_csv(run_dir / "plans.csv", dtype={"vehicle_id": str})
        plans = plans[(plans.time - float(summary["consensus_at_s"])).abs() < T_r / 2]
    ctrl = traj[traj.controlled == 1]
    for i, (vid, rows) in enumerate(ctrl.groupby("vehicle_id", sort=False)):
        color = f"C{i % 10}"
        ax.plot(rows.x, rows.y, color=color, lw=1.6, label=f"vehicle {vid}")
        step = max(1, round(MARK_EVERY * T_r / max(rows.time.diff().median(), 1e-9)))
        ax.plot(rows.x.iloc[::step], rows.y.iloc[::step], "*", color=color, ms=5)
        ax.plot(rows.x.iloc[0], rows.y.iloc[0], "o", color=color, mfc="none", ms=9)
        ax.plot(rows.x.iloc[-1], rows.y.iloc[-1], "s", color=color, mfc="none", ms=9)
        if plans is not None:
            p = plans[plans.vehicle_id == vid]
            ax.plot(p.x, p.y, "--", color=color, lw=1.0)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    consensus = summary.get("consensus_tr")
    ax.set_title(f"{summary['scenario']}: {summary['planner']}, consensus in "
                 f"{'never' if pd.isna(consensus) else int(consensus)} T_r, "
                 f"min distance {summary['min_distance']:.2f} m")
    ax.legend(loc="best", fontsize=8)
    out = Path(out) if out else run_dir / "trajectories.png"
    tmp = out.with_name(out.name + ".partial.png")
    fig.savefig(tmp, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(out)
    return out


def _lanes(ax, run_dir: Path, traj: pd.DataFrame) -> None:
    """Lane centrelines of the run's network near the trajectories, if the network is readable."""
    cmd = (run_dir / "sumo_command.txt").read_text().split()
    if "-n" not in cmd:
        return
    import sumolib

    net = sumolib.net.readNet(cmd[cmd.index("-n") + 1])
    x0, x1, y0, y1 = traj.x.min() - 20, traj.x.max() + 20, traj.y.min() - 20, traj.y.max() + 20
    for edge in net.getEdges():
        for lane in edge.getLanes():
            shape = [(x, y) for x, y in lane.getShape() if x0 <= x <= x1 and y0 <= y <= y1]
            if len(shape) < 2:
                shape = _clip(lane.getShape(), x0, x1, y0, y1)
            if len(shape) >= 2:
                xs, ys = zip(*shape, strict=True)
                ax.plot(xs, ys, color="0.85", lw=0.8, ls="-.", zorder=0)


def _clip(shape, x0, x1, y0, y1):
    """A straight lane clipped to the box, sampled densely enough to draw."""
    import numpy as np

    pts = []
    for (ax_, ay), (bx, by) in zip(shape[:-1], shape[1:], strict=True):
        for u in np.linspace(0, 1, 200):
            x, y = ax_ + u * (bx - ax_), ay + u * (by - ay)
            if x0 <= x <= x1 and y0 <= y <= y1:
                pts.append((x, y))
    return pts
