"""A vehicle of a user's scenario on netgenerate's grid, taken over on departure in the right
lane of a route that turns left: it changes to the left lane, follows the turn's internal lane and
slows for it, all with a smooth heading (the old reference stepped 3.2 m sideways at the stop
line: 37-48 deg per 0.1 s)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from tests.sim.roads import run_yaml, write_sumocfg

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

DEMAND = """<routes>
    <vType id="av" length="3.8" width="2.0" maxSpeed="20"/>
    <route id="left" edges="A1B1 B1B2"/>
    <vehicle id="av0" type="av" route="left" depart="0" departLane="0" departPos="10"
             departSpeed="8"/>
</routes>
"""


def test_a_taken_over_vehicle_turns_left_smoothly(foreign_nets, tmp_path):
    write_sumocfg(tmp_path, "user", foreign_nets["grid"], DEMAND)
    cfg = {"sumocfg": "user.sumocfg", "planner": {"H": 20, "T_s": 0.1, "r": 2.5},
           "sim": {"T_r": 0.1, "tracking": "controller", "duration": 14.0, "road_bounds": False,
                   "lane_keeping": True, "a_lat_max": 3.0},  # not the network's 5.5
           "controlled": {"ids": ["av0"]}}
    out = tmp_path / "out"
    summary = run_yaml(tmp_path / "user.yaml", cfg, out)
    assert summary["vehicles_controlled"] == 1 and summary["collisions_own"] == 0
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    av = traj[(traj.vehicle_id == "av0") & (traj.controlled == 1)]
    lanes = [str(ln) for ln in av.lane_id.dropna().unique()]
    assert "A1B1_1" in lanes and any(ln.startswith(":B1_") for ln in lanes)  # changed, turned
    assert av.y.max() > 115.0  # out of the junction, northwards on B1B2
    turn = np.degrees(np.abs(np.diff(np.unwrap(av.heading.to_numpy()))))
    assert turn.max() < 15.0
    heading = np.unwrap(av.heading.to_numpy())
    assert heading[-1] - heading[0] == pytest.approx(np.pi / 2, abs=0.2)
    # it slowed for the turn: the profile's curvature cap (3 m/s^2) is below the lane limit
    in_turn = av[av.lane_id.astype(str).str.startswith(":B1_")]
    assert in_turn.speed.max() < 9.0 < av.speed.max()
