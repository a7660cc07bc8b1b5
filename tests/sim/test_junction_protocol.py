"""The junction protocol in the co-simulation, on the bundled all-way stop with SUMO's traffic.

Also what it rests on, measured: SUMO's driver waits for a controlled vehicle (moved with
``moveToXY``) standing at its line that has waited longer, does not start into one crossing its
path, and the protocol holds a controlled vehicle for a SUMO one that stands at its line having
waited longer."""

import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from sumo_cfs.config import JunctionConfig
from sumo_cfs.planning.junction import Claim
from sumo_cfs.planning.reference import Path as RefPath
from sumo_cfs.scenarios.conflicts import movements
from sumo_cfs.scenarios.files import load
from sumo_cfs.scenarios.networks import BUNDLED_NETWORKS_DIR
from sumo_cfs.scenarios.routes import read_net
from sumo_cfs.sim.cosim import run
from sumo_cfs.sim.junction_reader import JunctionReader
from sumo_cfs.sim.sumo.options import SumoOptions
from sumo_cfs.sim.sumo.session import SumoSession

NET = BUNDLED_NETWORKS_DIR / "intersection" / "intersection.net.xml"


def _sumo_and_controlled_type(s: SumoSession):
    """SUMO's driver from the east (going west) 150 m along its approach at 10 m/s, and the
    controlled vehicles' vType (SUMO never brakes a moved vehicle itself)."""
    api = s.api
    t = s.define_controlled_type("ctl", length=3.8, width=2.0, decel=1000.0,
                                 emergency_decel=1000.0)
    api.route.add("r_sumo", ["E2C", "C2W"])
    api.vehicle.add("sumo", "r_sumo", departPos="150", departSpeed="10", depart="now")
    return api, t


def test_sumo_driver_waits_for_a_standing_controlled_vehicle_that_waited_longer():
    with SumoSession.start(SumoOptions(net_file=NET, step_length=0.1, seed=0)) as s:
        api, t = _sumo_and_controlled_type(s)
        s.add_controlled("ctl", ["S2C", "C2N"], 2.0, 14.6, math.pi / 2, 0.0, t)  # at its line
        s.step()
        for _ in range(200):  # 20 s
            s.move("ctl", 2.0, 14.6, math.pi / 2)
            s.step()
        assert api.vehicle.getLaneID("sumo") == "E2C_0"  # it stopped at its line and waits
        assert api.vehicle.getSpeed("sumo") < 0.1
        assert api.vehicle.getWaitingTime("ctl") > api.vehicle.getWaitingTime("sumo") > 5.0


def test_sumo_driver_does_not_start_into_a_controlled_vehicle_crossing():
    """The standoff release rests on this: a SUMO driver waiting at its line while a controlled
    vehicle (which waited longer) starts and crosses its path does not drive into it; it waits
    until that vehicle has passed its conflict point (S straight crosses E straight at y = 27)."""
    with SumoSession.start(SumoOptions(net_file=NET, step_length=0.1, seed=0)) as s:
        api, t = _sumo_and_controlled_type(s)
        y, v = 14.6, 0.0
        s.add_controlled("ctl", ["S2C", "C2N"], 2.0, y, math.pi / 2, 0.0, t)
        s.step()
        sumo_waited, entered_behind = False, None
        for _ in range(250):
            if api.simulation.getTime() >= 12.0:  # goes at 2 m/s^2
                v = min(10.0, v + 0.2)
                y += 0.1 * v
            s.move("ctl", 2.0, y, math.pi / 2)
            s.step()
            sumo_waited |= api.vehicle.getWaitingTime("sumo") > 5.0
            lane = api.vehicle.getLaneID("sumo")
            if entered_behind is None and lane == ":C_4_0":
                entered_behind = y
            if lane == ":C_4_0":  # its path crosses the controlled one's 6 m into :C_4_0
                x_sumo = api.vehicle.getPosition("sumo")[0]
                assert x_sumo > 2.0 + 1.0 + 1.9 or y - 3.8 > 27.0 + 1.0
        assert sumo_waited and entered_behind is not None and entered_behind > 17.0


def test_protocol_crossing_traffic_unstuck_and_collision_free(tmp_path):
    """300 veh/h per approach, half of them controlled: conflicting paths cross under the
    protocol, nothing is stuck at the end, no footprints overlap."""
    cfg, net = load("configs/traffic_intersection.yaml", {
        "traffic": {"demand": 300, "penetration": 0.5, "warmup": 20.0},
        "sim": {"duration": 60.0}})
    assert cfg.junction_protocol()
    summary = run(cfg, net, tmp_path / "out").values
    ev = pd.read_csv(tmp_path / "out" / "events.csv")
    holds = ev[ev.kind == "junction_hold"]
    assert len(holds) > 0  # vehicles waited for conflicting ones ...
    tr = pd.read_csv(tmp_path / "out" / "trajectories.csv")
    crossed = set(tr[tr.lane_id.astype(str).str.startswith(":C_")].vehicle_id)
    assert crossed & set(holds.vehicle_id) and crossed & set(holds.other_id)  # ... and crossed
    assert summary["vehicles_stuck_at_end"] == 0
    assert summary["collisions_own"] == 0


def test_paper_intersection_keeps_the_protocol_off():
    cfg, _ = load("configs/intersection.yaml")
    assert not cfg.junction_protocol()


def _path(net, lanes):
    """A reference path along the centrelines of ``lanes`` (joined where they meet)."""
    pts = []
    for lane in lanes:
        shape = [tuple(p[:2]) for p in net.getLane(lane).getShape()]
        pts += shape if not pts or pts[-1] != shape[0] else shape[1:]
    return RefPath(np.asarray(pts, dtype=float), extend=True)


def _queue_behind_a_controlled_leader(hold_queued: bool):
    """The lock at 600 veh/h, 50 %, seed 2, rebuilt: a SUMO driver going straight from the
    west has entered the junction; a controlled vehicle from the east stands at its line (straight
    on: no foe of that driver), a controlled left-turner (a foe) queued 0.4 m behind it. What the
    protocol makes of it: the held vehicles and their stop lines."""
    with SumoSession.start(SumoOptions(net_file=NET, step_length=0.1, seed=0)) as s:
        api = s.api
        t = s.define_controlled_type("ctl", length=3.8, width=2.0, decel=1000.0,
                                     emergency_decel=1000.0)
        api.route.add("r_w", ["W2C", "C2E"])
        api.vehicle.add("sumo", "r_w", departPos="80", departSpeed="5", depart="now")
        for _ in range(200):
            s.step()
            if api.vehicle.getLaneID("sumo") == ":C_10_0":
                break
        assert api.vehicle.getLaneID("sumo") == ":C_10_0"
        reader = JunctionReader(s, movements(NET), JunctionConfig(hold_queued=hold_queued,
                                                                     sumo_near=False))
        net = read_net(NET)
        poses = {"lead": (["E2C", "C2W"], ["E2C_0", ":C_4_0", "C2W_0"], 10.4),
                 "follow": (["E2C", "C2S"], ["E2C_0", ":C_5_0", "C2S_0"], 14.6)}
        for vid, (edges, lanes, x) in poses.items():
            s.add_controlled(vid, edges, x, 27.0, math.pi, 0.0, t)
            reader.add(vid, edges, _path(net, lanes))
        s.step()
        states = {vid: SimpleNamespace(x=x, y=27.0, v=0.0) for vid, (_, _, x) in poses.items()}
        for vid, (_, _, x) in poses.items():
            s.move(vid, x, 27.0, math.pi)
        s.step()
        lines, _ = reader.read(api.simulation.getTime(), states, {"lead": 1.9, "follow": 1.9},
                               s.background_states())
        return dict(reader.held), lines, reader.tickets.of("lead"), reader.tickets.of("follow")


def test_a_controlled_vehicle_queued_behind_a_controlled_leader_is_held():
    """With ``hold_queued`` the queued left-turner (no ticket) waits for the SUMO driver inside
    (a stop line at its entry: when its leader goes in the same round it cannot follow it from
    standing to 8 m/s and commit itself); without, it had no line at all. The leader, at the
    head of the queue, holds its ticket and waits for nobody."""
    held, lines, lead, follow = _queue_behind_a_controlled_leader(hold_queued=True)
    assert lead is not None and follow is None
    assert held == {"follow": "sumo"}
    assert set(lines) == {"follow"} and np.allclose(lines["follow"].point, (8.0 + 1.9, 27.0))
    held, lines, _, _ = _queue_behind_a_controlled_leader(hold_queued=False)
    assert held == {} and lines == {}


def test_a_standoff_is_declared_after_the_configured_standstill():
    """A controlled vehicle held at its line by a SUMO driver standing at its own (who waits for
    it): the standoff releases it once nobody has moved in or at a line for ``standoff`` s, not
    a step before, and a vehicle moving at a line starts the count again."""
    for standoff in (0.5, 1.0):
        reader = JunctionReader(None, movements(NET), JunctionConfig(standoff=standoff))
        ours = Claim("a", ":C_7_0", 0.5, -4.3, 0.0, waiting=3.0)  # S straight, at its line
        sumo = Claim("s", ":C_10_0", 0.5, -5.0, 0.0, waiting=9.0, controlled=False)  # W straight
        reader.tickets.update([ours], reader.moves)
        reader.held = {"a": "s"}
        released = []
        for k in range(20):
            t = round(0.1 * k, 10)
            mover = [Claim("m", ":C_4_0", 1.0, -5.0, 2.0, controlled=False)] if k == 2 else []
            if reader._standoffs(t, [ours, sumo, *mover]):
                released.append(t)
        assert released == [pytest.approx(0.2 + standoff)], (standoff, released)
