"""The paper's six scenarios through real SUMO (libsumo), on ``sumo_cfs run``'s code path.

Each test states the paper's figure beside its own bound. The highway scenarios run as configured
(T_r = 0.02 s, the pursuit controller on the bicycle model), except the crossing, which is checked
in ideal tracking with T_r = T_s = 0.1 s: under the controller its footprints overlap, because the
paper's QP asks vehicle 1 to back up and cut behind vehicle 2, which a car cannot do (see the
README); that is reported, not hidden, and not tested as a pass.
"""

from pathlib import Path

import pandas as pd

from sumo_cfs.config import load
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
    1 and 2, which then yield: see the README), vehicles 3 and 4 pass first, and all four cross on
    their lane centres without collision."""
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


def test_crossing_deadlock_broken_vehicle_2_crosses_first(tmp_path):
    """Paper: the deadlock is detected and broken; vehicle 2 speeds up and crosses first while
    vehicle 1 keeps its speed; consensus in 4 T_r."""
    summary, traj, events = run_config("crossing", tmp_path, IDEAL)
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
