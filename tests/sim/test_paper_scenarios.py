"""The paper's six scenarios through real SUMO (libsumo), on ``sumo_cfs run``'s code path.

Each test states the paper's figure beside its own bound. The highway scenarios run as configured
(T_r = 0.02 s, the pursuit controller on the bicycle model, with the softened along-track
acceleration rows ``planner.accel_bound``; the merge also ramps a restored deadlock speed,
``planner.restore_decel``). Without the acceleration rows the crossing's QP asks vehicle 1 to back
up and cut behind vehicle 2, and under the controller their footprints overlap; a test pins that
too.
"""

import math
from pathlib import Path

import numpy as np
import pandas as pd

from sumo_cfs.scenarios.files import load
from sumo_cfs.sim.cosim import run

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
IDEAL = {"sim.tracking": "ideal", "sim.T_r": 0.1}


def run_config(name: str, tmp_path: Path, overrides: dict | None = None):
    cfg, net = load(CONFIGS / f"{name}.yaml", overrides)
    out = tmp_path / name
    summary = run(cfg, net, out).values
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    return summary, traj, events


def assert_safe(summary: dict) -> None:
    """No footprints overlap, by SUMO's report and by our own check."""
    assert summary["collisions_sumo"] == 0 and summary["collisions_own"] == 0
    assert summary["fallback_plans"] >= 0 and summary["min_distance"] > 0.0


def detected(events: pd.DataFrame) -> pd.DataFrame:
    return events[events.kind == "deadlock_detected"]


def test_unstructured_all_reach_their_opposite_points(tmp_path):
    """Paper: three vehicles on a 20 m circle reach the opposite points; consensus in 6 T_r."""
    summary, traj, events = run_config("unstructured", tmp_path)
    assert_safe(summary)
    assert set(events[events.kind == "arrived"].vehicle_id) == {"1", "2", "3"}
    assert summary["consensus_tr"] != ""  # reported: ours 11 T_r (paper 6 T_r)
    for vid, (gx, gy) in {"1": (-20.0, 0.0), "2": (10.0, -17.320508), "3": (10.0, 17.320508)}.items():
        last = traj[traj.vehicle_id == vid].iloc[-1]
        assert abs(last.x - gx) < 0.5 and abs(last.y - gy) < 0.5


def test_intersection_all_four_cross_vehicles_3_and_4_first(tmp_path):
    """Paper: deadlock resolution is triggered at 20 T_r (by vehicles 3 and 4) and vehicles 3 and 4
    pass the intersection before vehicles 1 and 2. Here an opposite pair triggers at 20 T_r (it is
    1 and 2, which then yield: see docs/usage/reproduce.md), vehicles 3 and 4 pass first, and all
    four cross on their lane centres without collision."""
    summary, traj, events = run_config("intersection", tmp_path)
    assert_safe(summary)
    d = detected(events).sort_values("time")
    pair = set(d[d.time == d.time.min()].vehicle_id)
    assert pair in ({"1", "2"}, {"3", "4"})
    assert abs(d.time.min() / 0.1 - 20) <= 3  # paper: 20 T_r
    along = {"1": lambda r: r.y - 25, "2": lambda r: 25 - r.y, "3": lambda r: r.x,
             "4": lambda r: -r.x}
    passed = {}
    for vid, f in along.items():
        rows = traj[traj.vehicle_id == vid]
        assert (rows.apply(f, axis=1) > 10.0).any(), f"vehicle {vid} never crossed"
        passed[vid] = rows[rows.apply(f, axis=1) > 0.0].time.min()  # through the junction centre
    assert max(passed["3"], passed["4"]) < min(passed["1"], passed["2"]), passed
    assert summary["consensus_tr"] != ""
    # lane keeping: each stays on its lane centre
    for vid, col, value in (("1", "x", 2.0), ("2", "x", -2.0), ("3", "y", 23.0), ("4", "y", 27.0)):
        assert (traj[traj.vehicle_id == vid][col] - value).abs().max() < 1e-3


def crossing_point_times(a: pd.DataFrame, b: pd.DataFrame) -> tuple[float, float]:
    """When two executed paths (time-indexed x, y) pass the point where they cross: the first
    pair of segments that intersect, each time interpolated along its segment."""
    pa, pb = a[["x", "y"]].to_numpy(), b[["x", "y"]].to_numpy()
    for i in range(len(pa) - 1):
        p, r = pa[i], pa[i + 1] - pa[i]
        q, s = pb[:-1], pb[1:] - pb[:-1]
        den = r[0] * s[:, 1] - r[1] * s[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = ((q[:, 0] - p[0]) * s[:, 1] - (q[:, 1] - p[1]) * s[:, 0]) / den
            w = ((q[:, 0] - p[0]) * r[1] - (q[:, 1] - p[1]) * r[0]) / den
        hit = np.flatnonzero((den != 0) & (u >= 0) & (u <= 1) & (w >= 0) & (w <= 1))
        if len(hit):
            j = hit[0]
            ta, tb = a.index.to_numpy(), b.index.to_numpy()
            return (ta[i] + u[j] * (ta[i + 1] - ta[i]), tb[j] + w[j] * (tb[j + 1] - tb[j]))
    raise AssertionError("the two paths never cross")


def test_crossing_under_the_controller_vehicle_2_crosses_first(tmp_path):
    """Paper: the deadlock is detected and broken; vehicle 2 speeds up and crosses first while
    vehicle 1 keeps its speed; consensus in 4 T_r. As configured (the tracking controller, the
    acceleration rows on): vehicle 2 passes the point where the two paths cross first."""
    summary, traj, events = run_config("crossing", tmp_path)
    assert_safe(summary)
    assert summary["min_distance"] > 2.0  # ours 2.26 m
    d = detected(events)
    assert list(d.vehicle_id) == ["2"] and d.time.min() <= 0.3
    assert summary["consensus_tr"] != "" and int(summary["consensus_tr"]) <= 4  # ours 2
    one, two = (traj[traj.vehicle_id == v].set_index("time") for v in ("1", "2"))
    t1, t2 = crossing_point_times(one, two)
    assert t2 < t1, (t1, t2)
    assert abs(one.iloc[-1].y - 4.0) < 0.05 and abs(two.iloc[-1].y + 4.0) < 0.05


def test_crossing_without_the_acceleration_rows_overlaps_under_the_controller(tmp_path):
    """The paper's QP alone: vehicle 1 is planned backing up behind vehicle 2, which the
    controller cannot follow, and the footprints overlap (the reason for ``accel_bound``)."""
    summary, _, _ = run_config("crossing", tmp_path, {"planner.accel_bound": False})
    assert summary["collisions_own"] >= 1 and summary["min_distance"] < 0.5


def test_crossing_ideal_tracking_deadlock_broken_vehicle_2_crosses_first(tmp_path):
    """Paper: the deadlock is detected and broken; vehicle 2 speeds up and crosses first while
    vehicle 1 keeps its speed; consensus in 4 T_r. The paper's QP in ideal tracking."""
    summary, traj, events = run_config("crossing", tmp_path,
                                       IDEAL | {"planner.accel_bound": False})
    assert_safe(summary)
    d = detected(events)
    assert list(d.vehicle_id) == ["2"] and d.time.min() <= 0.3
    assert summary["consensus_tr"] != "" and int(summary["consensus_tr"]) <= 4
    one, two = (traj[traj.vehicle_id == v].set_index("time") for v in ("1", "2"))
    t1 = one[one.y > 0].index.min()  # vehicle 1 crosses the middle of the road
    t2 = two[two.y < 0].index.min()
    assert t2 < t1 and two.loc[t1].x > one.loc[t1].x
    assert abs(one.iloc[-1].y - 4.0) < 0.05 and abs(two.iloc[-1].y + 4.0) < 0.05


def test_merge_vehicles_4_and_3_merge_in_front(tmp_path):
    """Paper: vehicle 4 speeds up to 25 m/s and vehicle 3 to 20 m/s; they merge into Lane 1 in front
    of vehicles 1 and 2, 4 first; consensus in 3 T_r."""
    summary, traj, events = run_config("merge", tmp_path)
    assert_safe(summary)
    # no slalom: once on its lane (within 0.2 m of y = 0) no vehicle leaves it by more than 0.5 m
    for vid, rows in traj.groupby("vehicle_id"):
        on = rows[rows.time >= rows[rows.y.abs() < 0.2].time.min()]
        assert on.y.abs().max() <= 0.5, (vid, on.y.abs().max())
    saturated = traj.steer.abs() >= math.radians(45) - 1e-9
    assert saturated.mean() < 0.01, saturated.mean()
    d = detected(events)
    speeds = dict(zip(d.vehicle_id, d.detail, strict=True))
    assert speeds == {"4": "v_des=25.000", "3": "v_des=20.000"}
    assert summary["consensus_tr"] != "" and int(summary["consensus_tr"]) <= 4  # ours 4, paper 3
    merged = {v: traj[(traj.vehicle_id == v) & (traj.y.abs() < 0.2)].time.min() for v in "34"}
    assert merged["4"] < merged["3"]
    end = traj[traj.time == traj.time.max()].set_index("vehicle_id")
    assert end.x["4"] > end.x["3"] > end.x["2"] > end.x["1"]
    assert (end.y.abs() < 0.05).all() and (end.lane_id == "highway_1").all()


def test_overtake_vehicle_1_passes_all_three_which_keep_their_lane(tmp_path):
    """Paper: vehicle 1 at 50 m/s changes lane to overtake; the others follow their references."""
    summary, traj, events = run_config("overtake", tmp_path)
    assert_safe(summary)
    assert summary["min_distance"] >= 2.0  # ours 2.48 m
    end = traj[traj.time == traj.time.max()].set_index("vehicle_id")
    assert end.x["1"] > max(end.x["2"], end.x["3"], end.x["4"]) + 3.8
    for vid, lane_y in {"2": 0.0, "3": -4.0, "4": 0.0}.items():
        assert (traj[traj.vehicle_id == vid].y - lane_y).abs().max() < 0.5
    assert (traj[traj.vehicle_id == "1"].y - 0.0).abs().max() > 2.0  # it did change lane


def test_platoon_forms_single_file_on_the_middle_lane(tmp_path):
    """Paper: four vehicles form a platoon on Lane 1 at safe distances; consensus in 1 T_r.
    This one runs as configured: the tracking controller at T_r = 0.02 s."""
    summary, traj, events = run_config("platoon", tmp_path)
    assert_safe(summary)
    assert summary["consensus_tr"] != "" and int(summary["consensus_tr"]) <= 1
    end = traj[traj.time == traj.time.max()].set_index("vehicle_id").sort_values("x")
    assert (end.y.abs() < 0.1).all() and (end.lane_id == "highway_1").all()
    assert (end.x.diff().dropna() > 2 * 1.9).all()  # single file, apart
    assert list(end.index) == ["1", "2", "3", "4"]
    assert not (tmp_path / "platoon.partial").exists()


def test_the_paper_tables_keep_the_papers_method_and_traffic_gets_the_extensions():
    """``sumo_cfs reproduce``'s table runs have every planner extension off (their base, the
    platoon config, has the acceleration rows on); traffic and user scenarios have the smooth
    restore, the keep-clear fallback and the car following on, the acceleration rows only where a
    config says so."""
    from sumo_cfs.batch.sweep import load_sweep

    for table in ("table1", "table2", "table3"):
        for r in load_sweep(CONFIGS / "paper" / f"{table}.yaml").runs:
            p = r.config["planner"]
            assert (p["accel_bound"], p["restore_decel"], p["fallback_keep_clear"],
                    p["gap_recovery"], p["follow_profile"], p["standstill_rows"]) == \
                (False, 0.0, False, 0.0, False, False), (table, r.id)
    cfg, _ = load(CONFIGS / "traffic_highway.yaml")
    p = cfg.planner.params(cfg.sim.T_r)
    assert not p.accel_bound and p.restore_decel == 3.0 and p.fallback_keep_clear
    assert p.gap_recovery == 2.0 and p.follow_profile and p.standstill_rows
    cfg, _ = load(CONFIGS / "traffic_highway.yaml", {"planner.accel_bound": True})
    assert cfg.planner.params(cfg.sim.T_r).accel_bound
    cfg, _ = load(CONFIGS / "unstructured.yaml")  # configured vehicles: the paper's method
    p = cfg.planner.params(cfg.sim.T_r)
    assert not p.accel_bound and p.restore_decel == 0.0 and not p.fallback_keep_clear
    assert p.gap_recovery == 0.0 and not p.follow_profile and not p.standstill_rows
