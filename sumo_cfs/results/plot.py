"""``sumo_cfs plot DIR``: a run's executed trajectories drawn like the paper's figures.

Each controlled vehicle's executed path, a circle at its start, a square at its end and a star every
5 ``T_r``; the plans at the round where consensus was reached dashed; SUMO's own vehicles thin and
grey; the network's lanes (centrelines dash-dotted, edges thin) in the background; a legend for all
of them. The view is the controlled vehicles' paths and plans (every vehicle's, if none is
controlled) widened to the full width of the lanes they drove on, plus :data:`MARGIN`; it is drawn
at equal aspect unless it is more than :data:`MAX_ASPECT` times longer than wide, when the short
axis is stretched to that ratio (and its label says by how much).

Every failure to read the run or write the figure is a :class:`PlotError`: one line for the user.
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from xml.sax import SAXException

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 (after choosing the non-interactive backend)
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402
from matplotlib.backend_bases import FigureCanvasBase  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

MARK_EVERY = 5  # stars every this many T_r, as in the paper
MARGIN = 2.0  # m of view around the lanes and the paths
MAX_ASPECT = 7.0  # longest view, length over width, drawn at equal aspect
AXES_IN = (10.0, 7.0)  # largest view width and height [in]
LABEL_IN = 0.5  # height of the x tick labels and label [in], which a legend below must clear
TRAJ_COLUMNS = ("time", "vehicle_id", "controlled", "x", "y", "lane_id")


class PlotError(Exception):
    """A run or batch folder that cannot be read, or an output that cannot be written."""


def image_format(out: Path) -> str:
    """The image format ``out``'s suffix names (matplotlib's list); checked before any drawing."""
    if out.is_dir():
        raise PlotError(f"--out {out}: is a folder; give a file name such as {out / 'fig.png'}")
    formats = FigureCanvasBase.get_supported_filetypes()
    fmt = out.suffix[1:].lower()
    if fmt not in formats:
        named = f"unknown image format '{out.suffix}'" if fmt else "no suffix naming the format"
        raise PlotError(f"--out {out}: {named} (one of: {', '.join(sorted(formats))})")
    return fmt


def save(fig: plt.Figure, out: Path, fmt: str, **kw) -> Path:
    """Write ``fig`` as ``fmt`` through ``out.partial`` beside it, renamed at once: no half image.

    Missing parent folders are made, as ``run --out`` does.
    """
    tmp = out.with_name(out.name + ".partial")
    try:
        for folder in (out.parent, *out.parent.parents):
            if folder.exists() and not folder.is_dir():
                raise PlotError(f"--out {out}: {folder} is a file, not a folder")
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(tmp, format=fmt, **kw)
        tmp.replace(out)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        where = f" ({exc.filename})" if exc.filename not in (None, str(tmp), str(out)) else ""
        raise PlotError(f"--out {out}: cannot write{where}: {exc.strerror or exc}") from None
    finally:
        plt.close(fig)
    return out


def read_csv(path: Path, columns: tuple[str, ...] = (), **kw) -> pd.DataFrame:
    """``path`` as a table with ``columns``, or a :class:`PlotError` naming the file."""
    try:
        df = pd.read_csv(path, **kw)
    except FileNotFoundError:
        raise PlotError(f"{path}: missing, so the run folder is incomplete") from None
    except OSError as exc:
        raise PlotError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, ValueError) as exc:
        raise PlotError(f"{path}: not a readable table: {str(exc).splitlines()[0]}") from None
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise PlotError(f"{path}: missing column{'s' if len(missing) > 1 else ''} "
                        f"{', '.join(missing)}")
    return df


def plot_run(run_dir: Path, out: Path | None = None) -> Path:
    """Draw ``run_dir``'s trajectories to ``out`` (default ``run_dir/trajectories.png``)."""
    run_dir = Path(run_dir)
    out = Path(out) if out else run_dir / "trajectories.png"
    fmt = image_format(out)
    if not run_dir.is_dir():
        raise PlotError(f"{run_dir}: {'not a folder' if run_dir.exists() else 'no such folder'}")
    if not (run_dir / "summary.csv").is_file():
        raise PlotError(f"{run_dir}: no summary.csv, so no complete run to plot")
    summary = read_csv(run_dir / "summary.csv", ("scenario", "planner", "min_distance")).iloc[0]
    cfg = _config(run_dir / "config.yaml")
    T_r = cfg["T_r"]
    path = run_dir / "trajectories.csv"
    traj = read_csv(path, TRAJ_COLUMNS, dtype={"vehicle_id": str, "lane_id": str})
    if traj.empty:
        why = (" (the run had outputs.trajectories: none; run it again with controlled or all)"
               if cfg["kept"] == "none" else "")
        raise PlotError(f"{path}: no rows, so nothing to draw{why}")
    consensus_at = summary.get("consensus_at_s")
    plans = None
    if (run_dir / "plans.csv").is_file() and pd.notna(consensus_at):
        plans = read_csv(run_dir / "plans.csv", ("time", "vehicle_id", "x", "y"),
                         dtype={"vehicle_id": str})
        plans = plans[(plans.time - float(consensus_at)).abs() < T_r / 2]
    ctrl = traj[traj.controlled == 1]
    lanes = _lanes(run_dir)
    focus = ctrl if not ctrl.empty else traj
    box = _view(focus, plans, lanes)
    w, h, stretch = _sizes(box)
    fig = plt.figure(figsize=(w, h), dpi=120)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))  # the view fills the figure; the rest grows around it
    handles, context = [], []  # legend: the vehicles, the markers, then the background
    if _draw_lanes(ax, lanes, box):
        context.append(Line2D([], [], color="0.75", lw=0.8, ls="-.", label="lane centrelines"))
    for _, rows in traj[traj.controlled == 0].groupby("vehicle_id"):
        ax.plot(rows.x, rows.y, color="0.7", lw=0.8)
    if (traj.controlled == 0).any():
        context.append(Line2D([], [], color="0.7", lw=0.8, label="SUMO's vehicles"))
    for i, (vid, rows) in enumerate(ctrl.groupby("vehicle_id", sort=False)):
        color = f"C{i % 10}"
        handles.append(ax.plot(rows.x, rows.y, color=color, lw=1.6, label=f"vehicle {vid}")[0])
        step = max(1, round(MARK_EVERY * T_r / max(rows.time.diff().median(), 1e-9)))
        ax.plot(rows.x.iloc[::step], rows.y.iloc[::step], "*", color=color, ms=5)
        ax.plot(rows.x.iloc[0], rows.y.iloc[0], "o", color=color, mfc="none", ms=9)
        ax.plot(rows.x.iloc[-1], rows.y.iloc[-1], "s", color=color, mfc="none", ms=9)
        if plans is not None:
            p = plans[plans.vehicle_id == vid]
            ax.plot(p.x, p.y, "--", color=color, lw=1.0)
    if not ctrl.empty:
        handles += [Line2D([], [], color="k", ls="none", marker="o", mfc="none", ms=9, label="start"),
                    Line2D([], [], color="k", ls="none", marker="s", mfc="none", ms=9, label="end"),
                    Line2D([], [], color="k", ls="none", marker="*", ms=6,
                           label=f"every {MARK_EVERY} T_r ({MARK_EVERY * T_r:g} s)")]
        if plans is not None and not plans.empty:
            handles.append(Line2D([], [], color="k", ls="--", lw=1.0,
                                  label=f"plans at consensus (t = {float(consensus_at):g} s)"))
    handles += context
    x0, x1, y0, y1 = box
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect(stretch, adjustable="box")
    ax.set_xlabel("x [m]" + (f" (stretched \u00d7{1 / stretch:.1f})" if stretch < 1 else ""))
    ax.set_ylabel("y [m]" + (f" (stretched \u00d7{stretch:.1f})" if stretch > 1 else ""))
    consensus = summary.get("consensus_tr")
    reached = "no consensus" if pd.isna(consensus) else f"consensus in {int(consensus)} T_r"
    ax.set_title(f"{summary['scenario']}: {summary['planner']}, {reached}, "
                 f"min distance {float(summary['min_distance']):.2f} m")
    if w >= h:  # below the x label, in rows; else right of the view, in a column
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -LABEL_IN / h),
                  fontsize=8, frameon=False, ncol=min(len(handles), max(1, round(w / 1.8))))
    else:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1 + 0.15 / w, 1),
                  fontsize=8, frameon=False)
    return save(fig, out, fmt, bbox_inches="tight", pad_inches=0.1)


def _config(path: Path) -> dict:
    """From the run's resolved config: ``T_r`` and what ``outputs.trajectories`` kept."""
    try:
        cfg = yaml.safe_load(path.read_text())
        T_r = float(cfg["sim"]["T_r"])
        kept = (cfg.get("outputs") or {}).get("trajectories", "all")
    except FileNotFoundError:
        raise PlotError(f"{path}: missing, so the run folder is incomplete") from None
    except OSError as exc:
        raise PlotError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except (yaml.YAMLError, UnicodeDecodeError):
        raise PlotError(f"{path}: not readable YAML, so not a run's config") from None
    except (KeyError, TypeError, ValueError, AttributeError):
        raise PlotError(f"{path}: no number at sim.T_r, so not a run's config") from None
    return {"T_r": T_r, "kept": kept}


Lanes = dict[str, tuple[np.ndarray, float]]  # lane id -> (centreline points, width)


def _lanes(run_dir: Path) -> Lanes:
    """The run's network lanes from ``sumo_command.txt``; none (with a warning) if unreadable."""
    import sumolib

    cmd_file = run_dir / "sumo_command.txt"
    try:
        cmd = shlex.split(cmd_file.read_text(), comments=True)
        if "-n" not in cmd:
            return {}
        net_file = cmd[cmd.index("-n") + 1]
        net = sumolib.net.readNet(net_file)
    except (OSError, IndexError, ValueError, SAXException) as exc:
        why = getattr(exc, "strerror", None) or exc
        print(f"sumo_cfs: warning: {cmd_file}: no readable network ({why}); lanes not drawn",
              file=sys.stderr)
        return {}
    return {lane.getID(): (np.asarray(lane.getShape(), float), float(lane.getWidth()))
            for edge in net.getEdges() for lane in edge.getLanes()}


def _view(focus: pd.DataFrame, plans: pd.DataFrame | None, lanes: Lanes) -> tuple:
    """(x0, x1, y0, y1): the paths and plans, each lane driven on at full width where driven."""
    pts = [focus[["x", "y"]].to_numpy(float)]
    if plans is not None:
        pts.append(plans[["x", "y"]].to_numpy(float))
    for lane_id, rows in focus.groupby("lane_id"):
        if lane_id in lanes:
            shape, width = lanes[lane_id]
            foot, normal = _project(rows[["x", "y"]].to_numpy(float), shape)
            pts += [foot + normal * width / 2, foot - normal * width / 2]
    xy = np.vstack(pts)
    (x0, y0), (x1, y1) = xy.min(axis=0) - MARGIN, xy.max(axis=0) + MARGIN
    return float(x0), float(x1), float(y0), float(y1)


def _project(p: np.ndarray, shape: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each point's nearest point on the polyline ``shape`` and the unit normal there."""
    a, d = shape[:-1], np.diff(shape, axis=0)  # segments: start, direction
    length2 = np.maximum((d**2).sum(axis=1), 1e-12)
    u = np.clip(((p[:, None, :] - a) * d).sum(axis=2) / length2, 0.0, 1.0)  # points x segments
    foot = a + u[..., None] * d
    best = ((p[:, None, :] - foot) ** 2).sum(axis=2).argmin(axis=1)
    n = np.stack([-d[:, 1], d[:, 0]], axis=1) / np.sqrt(length2)[:, None]
    return foot[np.arange(len(p)), best], n[best]


def _sizes(box: tuple) -> tuple[float, float, float]:
    """Figure width and height [in] for the view, and the y-over-x scale (1: equal aspect)."""
    x0, x1, y0, y1 = box
    ratio = (x1 - x0) / max(y1 - y0, 1e-9)
    shown = min(max(ratio, 1 / MAX_ASPECT), MAX_ASPECT)
    w, h = AXES_IN
    w, h = (w, w / shown) if shown >= w / h else (h * shown, h)
    return w, h, ratio / shown


def _draw_lanes(ax: plt.Axes, lanes: Lanes, box: tuple) -> bool:
    """Centrelines dash-dotted and lane edges thin, for the lanes that reach into the view; False
    if none does."""
    x0, x1, y0, y1 = box
    centres, edges = [], []
    for shape, width in lanes.values():
        lo, hi = shape.min(axis=0), shape.max(axis=0)
        if hi[0] + width < x0 or lo[0] - width > x1 or hi[1] + width < y0 or lo[1] - width > y1:
            continue
        centres.append(shape)
        d = np.diff(shape, axis=0)
        n = np.stack([-d[:, 1], d[:, 0]], axis=1)
        n /= np.maximum(np.linalg.norm(n, axis=1), 1e-12)[:, None]
        vertex_n = np.vstack([n[:1], n[:-1] + n[1:], n[-1:]])
        vertex_n /= np.maximum(np.linalg.norm(vertex_n, axis=1), 1e-12)[:, None]
        edges += [shape + vertex_n * width / 2, shape - vertex_n * width / 2]
    ax.add_collection(LineCollection(edges, colors="0.85", linewidths=0.6, zorder=0))
    ax.add_collection(LineCollection(centres, colors="0.75", linewidths=0.8, linestyles="-.",
                                     zorder=0))
    return bool(centres)
