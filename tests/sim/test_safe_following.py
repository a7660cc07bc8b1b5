"""Executed-step bounds and safe following through real SUMO: on a two-lane road whose left lane
ends (netconvert), controlled cars drive behind a SUMO car that brakes hard to a stop while SUMO's
cars in the ending lane cut in among them. Every executed step of a controlled car, read back from
``trajectories.csv``, keeps its speed, acceleration, lateral acceleration and heading bounds and a
gap to its leader that it can stop within; where a cut-in breaks the gap, the car brakes within
its ``emergencyDecel`` and the emergency brake is in the events and counted in the summary."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sumo_cfs.planning.reference import Path as RefPath
from sumo_cfs.scenarios.routes import read_net
from sumo_cfs.vehicle.bounds import euler_stop_distance, stop_reserve
from tests.sim.roads import drive, lane_end, write_road

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

LIMIT = 20.0
ROAD = lane_end(400, 500, LIMIT)
AV = {"accel": 2.6, "decel": 4.5, "emergencyDecel": 9.0, "maxSpeed": 19.0}
HARD = {"decel": 7.5, "emergencyDecel": 9.0}  # the leader's braking, beyond the AVs' decel
DEMAND = f"""<routes>
    <vType id="av" length="4.5" width="1.8" sigma="0" {" ".join(f'{k}="{v}"' for k, v in AV.items())}/>
    <vType id="hard" length="4.5" width="1.8" sigma="0" accel="2.6" decel="{HARD['decel']}"
           emergencyDecel="{HARD['emergencyDecel']}"/>
    <vType id="slow" length="4.5" width="1.8" sigma="0" maxSpeed="10" lcAssertive="5"
           lcCooperative="0"/>
    <route id="r" edges="E1 E2"/>
    <vehicle id="lead" type="hard" route="r" depart="0" departLane="0" departPos="140"
             departSpeed="16">
        <stop lane="E2_0" endPos="120" duration="4"/>
    </vehicle>
    <vehicle id="av0" type="av" route="r" depart="0" departLane="0" departPos="95" departSpeed="16"/>
    <vehicle id="av1" type="av" route="r" depart="0" departLane="0" departPos="55" departSpeed="16"/>
    <vehicle id="av2" type="av" route="r" depart="0" departLane="0" departPos="15" departSpeed="16"/>
    <vehicle id="cut0" type="slow" route="r" depart="0" departLane="1" departPos="280"
             departSpeed="10"/>
    <vehicle id="cut1" type="slow" route="r" depart="0" departLane="1" departPos="220"
             departSpeed="10"/>
    <vehicle id="cut2" type="slow" route="r" depart="0" departLane="1" departPos="160"
             departSpeed="10"/>
</routes>
"""
T_R = 0.1
A_LAT = 4.0
MIN_GAP = 1.0  # sim.follow_min_gap's default
TOL = 1e-3


def run(folder: Path, bounds: bool) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    write_road(folder, *ROAD.texts(), DEMAND)
    out = drive(folder, "road.sumocfg", {"vtypes": ["av"]}, 45.0, T_r=T_R,
                executed_bounds=bounds, executed_a_lat=A_LAT).path
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str})
    summary = pd.read_csv(out / "summary.csv").iloc[0].to_dict()
    return traj, events, summary


def leaders(traj: pd.DataFrame, net_file: Path) -> pd.DataFrame:
    """Per controlled row: the nearest vehicle ahead on the through lane (E1_0, the junction,
    E2_0; a car in the ending lane leads once it has changed), its bumper-to-bumper gap along
    that lane and its speed."""
    net = read_net(net_file)
    lane = net.getLane("E1_0")
    via = lane.getOutgoing()[0].getViaLaneID()
    shape = [p for ln in (lane, net.getLane(via), net.getLane("E2_0")) for p in ln.getShape()]
    s, _ = RefPath(np.asarray(shape, dtype=float)).project(traj[["x", "y"]].to_numpy())
    traj = traj.assign(s=s)
    rows = []
    for t, now in traj[traj.lane_id != "E1_1"].groupby("time"):
        order = now.sort_values("s")
        ids, pos, speed = order.vehicle_id.tolist(), order.s.to_numpy(), order.speed.to_numpy()
        for k, (vid, ctrl) in enumerate(zip(ids, order.controlled, strict=True)):
            if ctrl == 1 and k + 1 < len(ids):
                rows.append((t, vid, ids[k + 1], pos[k + 1] - pos[k] - 4.5, speed[k],
                             speed[k + 1]))
    return pd.DataFrame(rows, columns=["time", "ego", "leader", "gap", "v", "v_leader"])


def test_executed_steps_keep_their_bounds_and_a_gap_they_can_stop_within(tmp_path):
    traj, events, summary = run(tmp_path, bounds=True)
    ctrl = traj[traj.controlled == 1].sort_values(["vehicle_id", "time"])
    assert set(ctrl.vehicle_id) == {"av0", "av1", "av2"}
    assert summary["collisions_own"] == 0 and summary["collisions_sumo"] == 0
    brakes = events[events.kind == "emergency_brake"]
    assert summary["emergency_brakes"] == len(brakes) >= 1  # the cut-ins made some
    assert summary["bound_violations"] == 0
    # speed, acceleration, lateral acceleration and heading on every executed step
    step = ctrl.groupby("vehicle_id")
    dt = step.time.diff()
    nxt = (dt - T_R).abs() < 1e-6
    a = step.speed.diff()[nxt] / T_R
    assert (ctrl.speed <= 1.05 * min(LIMIT, AV["maxSpeed"]) + TOL).all()
    assert (a <= AV["accel"] + TOL).all() and (a >= -AV["emergencyDecel"] - TOL).all()
    hard = ctrl.loc[a[a < -AV["decel"] - TOL].index]
    for row in hard.itertuples():  # beyond decel only in an emergency brake begun by then
        begun = brakes[(brakes.vehicle_id == row.vehicle_id) & (brakes.time <= row.time + TOL)]
        assert not begun.empty, (row.vehicle_id, row.time)
    dx, dy = step.x.diff()[nxt], step.y.diff()[nxt]
    turn = np.abs(np.remainder(step.heading.diff()[nxt] + np.pi, 2 * np.pi) - np.pi)
    heading = ctrl.heading.loc[nxt[nxt].index]
    assert (turn * np.hypot(dx, dy) / T_R**2 <= A_LAT + TOL).all()  # lateral acceleration
    forward = dx * np.cos(heading) + dy * np.sin(heading)
    assert (forward >= -TOL).all()  # no reversing
    assert (np.abs(np.remainder(ctrl.heading + np.pi, 2 * np.pi) - np.pi) < np.radians(60)).all()
    # safe following: the gap (less the standstill gap) plus the leader's least stopping distance
    # at its decel covers the ego's reserve at min(decel, the leader's decel) ...
    lead = leaders(traj, tmp_path / "road.net.xml")
    decel = {vid: AV["decel"] for vid in ("av0", "av1", "av2")} | {"lead": HARD["decel"]}
    b_l = lead.leader.map(decel).fillna(4.5).to_numpy()  # SUMO's default passenger car: 4.5
    room = lead.gap - MIN_GAP + [euler_stop_distance(v, b, T_R)
                                 for v, b in zip(lead.v_leader, b_l, strict=True)]
    need = [stop_reserve(v, min(AV["decel"], b), T_R) for v, b in zip(lead.v, b_l, strict=True)]
    lead["safe"] = room.to_numpy() >= np.array(need) - 0.05
    # ... at every step where it held one step before behind the same leader (which braked at
    # no more than its decel): it is kept, not just restored
    prev = lead.groupby("ego").shift()
    kept = (prev.leader == lead.leader) & prev.safe.astype(bool) & \
        ((lead.time - prev.time - T_R).abs() < 1e-6) & (prev.v_leader - lead.v_leader <= b_l * T_R + TOL)
    broken = lead[kept & ~lead.safe]
    assert broken.empty, broken.head()
    cut_ins = lead[(prev.leader != lead.leader) & ~lead.safe & prev.leader.notna()]
    assert not cut_ins.empty  # the scenario has cut-ins that break the gap
    assert lead.safe.mean() > 0.9
