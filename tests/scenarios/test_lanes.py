"""Routes that follow the network's lanes, on networks built by SUMO's tools: the lanes that
connect, smooth lane changes (never a step), merges off an acceleration lane before it ends, the
corridor along the lane actually driven, and the speed profile along the route."""

from __future__ import annotations

import gzip
import math

import numpy as np
import pytest

from sumo_cfs.config import ScenarioConfig
from sumo_cfs.planning.reference import Path as RefPath
from sumo_cfs.scenarios import lanes
from sumo_cfs.scenarios.routes import lane_route, read_net, turn_speed_limit

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

CFG = ScenarioConfig.model_validate({"controlled": {"id_prefix": "x"}, "route_files": ["x.rou.xml"]})
CHANGE_DEG_PER_M = 10.0  # a lane change's heading change per metre at most (L >= 15 m: 4 deg/m)


def routes_of(net, n: int) -> list[list]:
    """Every route of ``n`` edges without turnarounds or repeated edges."""
    out = []
    for e in net.getEdges():
        if e.isSpecial():
            continue
        stack = [[e]]
        while stack:
            r = stack.pop()
            if len(r) == n:
                out.append(r)
                continue
            for nxt, conns in r[-1].getOutgoing().items():
                if nxt not in r and not any(c.getDirection() in "tT" for c in conns):
                    stack.append([*r, nxt])
    return out


def heading_per_metre(points: np.ndarray) -> np.ndarray:
    """|heading change| [deg] between consecutive 1 m steps along a polyline."""
    path = RefPath(points, extend=False)
    pts = path.at(np.arange(0.0, path.length, 1.0))[0]
    d = np.diff(pts, axis=0)
    return np.degrees(np.abs(np.diff(np.unwrap(np.arctan2(d[:, 1], d[:, 0])))))


def check_no_step(net, edges: list, start: int) -> lanes.LaneGeometry:
    """The reference along ``edges`` from lane ``start``: on each lane or internal lane it lies on
    that lane's centreline; lane changes are dense, gentle and end on the next lane."""
    plan = lanes.lane_sequence(edges, start, None)
    geo = lanes.build(net, edges, plan, 1.0, lambda lane: max(15.0, 3 * lane.getSpeed()), 15.0)
    pts = np.array(geo.points)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    assert geo.pieces[0][2] == 0.0 and geo.pieces[-1][3] == pytest.approx(s[-1])
    for (kind, lane_id, a, b), nxt in zip(geo.pieces, [*geo.pieces[1:], None], strict=True):
        assert nxt is None or nxt[2] == b  # the pieces abut
        inside = pts[(s >= a - 1e-9) & (s <= b + 1e-9)]
        lane = RefPath(np.asarray(net.getLane(lane_id).getShape()), extend=False)
        if kind != "change":  # on the lane driven: on its centreline
            assert np.abs(lane.project(inside)[1]).max() < 1e-6, (kind, lane_id)
            continue
        assert np.hypot(*np.diff(inside, axis=0).T).max() <= 1.5
        assert heading_per_metre(inside).max() <= CHANGE_DEG_PER_M
        target = RefPath(np.asarray(net.getLane(nxt[1]).getShape()), extend=False)
        assert abs(target.project(inside[-1:])[1][0]) < 1e-6  # it ends on the next lane
        offset = np.abs(lane.project(inside)[1])
        assert offset[0] < 1e-6 and np.all(np.diff(offset) > -1e-6)  # a monotone blend
    return geo


@pytest.mark.parametrize("name", ["grid", "grid_tls", "rand", "motorway"])
def test_every_short_route_follows_connected_lanes_without_a_step(foreign_nets, name):
    net = read_net(foreign_nets[name])
    checked = changes = 0
    for n in (2, 3, 4):
        for edges in routes_of(net, n)[:: 1 if name != "rand" else 7]:
            for start in range(edges[0].getLaneNumber()):
                geo = check_no_step(net, edges, start)
                checked += 1
                changes += sum(p[0] == "change" for p in geo.pieces)
    # turns, the acceleration lane and the lane drop need lane changes on these networks
    assert (checked, changes) >= ((17, 7) if name == "motorway" else (50, 10))


def test_a_left_turn_changes_lanes_before_the_junction(foreign_nets):
    """On netgenerate's grid only the left lane turns left: from the right lane the reference
    changes to it on the approach, and the old 3.2 m sideways step at the stop line is gone."""
    net = read_net(foreign_nets["grid"])
    edges = [net.getEdge("A1B1"), net.getEdge("B1B2")]
    geo = check_no_step(net, edges, 0)
    kinds = [(k, lane) for k, lane, _, _ in geo.pieces]
    assert kinds[:3] == [("lane", "A1B1_0"), ("change", "A1B1_0"), ("lane", "A1B1_1")]
    assert kinds[3][0] == "internal" and kinds[-1] == ("lane", "B1B2_1")
    assert heading_per_metre(np.array(geo.points)).max() < 30.0  # the turn's own vertices


def test_an_acceleration_lane_merge_finishes_before_the_lane_ends(foreign_nets):
    net = read_net(foreign_nets["motorway"])
    edges = [net.getEdge(e) for e in ("ramp", "main2", "main3")]
    geo = check_no_step(net, edges, 0)
    change = [p for p in geo.pieces if p[0] == "change"]
    assert [p[1] for p in change] == ["main2_0"]
    accel = net.getLane("main2_0")
    start = next(p[2] for p in geo.pieces if p[1] == "main2_0")
    assert change[0][3] - start <= accel.getLength() - lanes.END_MARGIN + 1e-6
    # ... on a lane that continues: the next pieces are main2_1, a junction, main3_0
    after = [p[1] for p in geo.pieces[geo.pieces.index(change[0]) + 1:]]
    assert after[0] == "main2_1" and after[-1] == "main3_0"


def test_a_short_edge_compresses_the_change_but_never_below_the_minimum(foreign_nets):
    """At 33 m/s the nominal change is 100 m; with 250 m of acceleration lane it fits. Asked for
    300 m it is compressed into the lane's room, and with the edge too short for the minimum,
    into the whole room, which still leaves a gentle blend on the 264 m lane."""
    net = read_net(foreign_nets["motorway"])
    edges = [net.getEdge(e) for e in ("main2", "main3")]
    plan = lanes.lane_sequence(edges, 0, None)
    for nominal, expect in ((100.0, 100.0), (300.0, 264.0 - lanes.END_MARGIN)):
        geo = lanes.build(net, edges, plan, 1.0, lambda lane, n=nominal: n, 15.0)
        (_, _, a, b), = [p for p in geo.pieces if p[0] == "change"]
        assert b - a == pytest.approx(expect, abs=1.0)
    assert lanes._lengths([40.0, 40.0], 50.0, 15.0) == pytest.approx([25.0, 25.0], abs=1e-6)
    assert lanes._lengths([40.0, 20.0], 50.0, 15.0) == pytest.approx([33.33, 16.67], abs=0.01)
    assert lanes._lengths([40.0, 40.0], 20.0, 15.0) == [10.0, 10.0]  # the whole room, shared


def test_a_lane_drop_keeps_the_lane_that_continues(foreign_nets):
    net = read_net(foreign_nets["motorway"])
    edges = [net.getEdge(e) for e in ("main3", "main4")]
    (keep, _), _ = lanes.lane_sequence(edges, 0, None)
    assert keep == [0]  # the continuing lane: no change
    (drop, conn), _ = lanes.lane_sequence(edges, 1, None)
    assert drop == [1, 0] and conn.getToLane().getID() == "main4_0"
    check_no_step(net, edges, 1)


def test_a_preferred_lane_is_taken_where_it_connects(foreign_nets):
    net = read_net(foreign_nets["motorway"])
    edges = [net.getEdge(e) for e in ("main1", "main2", "main3", "main4")]
    seq = [s for s, _ in lanes.lane_sequence(edges, 0, 1)]
    # main1: change to lane 1; main2: lane 2 comes next (no change needed, 1 is not the
    # continuation but connects); the drop forces lane 0 on main3
    assert seq[0] == [0, 1] and seq[1] == [2, 1] and seq[2] == [0] and seq[3] == [0]


def test_the_corridor_follows_the_lane_driven(foreign_nets):
    """Road bounds along a route that changes lanes and edges: at each point the corridor spans
    the road of the edge it is on, around the lane actually driven."""
    net = read_net(foreign_nets["motorway"])
    edges = [net.getEdge(e) for e in ("ramp", "main2", "main3")]
    route = lane_route(net, edges, 0, None, CFG, 30.0, True)
    w = CFG.planner.w
    assert route.bounds_profile is not None
    path = route.path
    s = np.array([100.0, 240.0 + 120.0, path.length - 100.0])  # on the ramp, main2, main3
    pts, tangent = path.at(s)
    lo, hi = route.bounds_at(s)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    right, left = pts + normal * (lo - w)[:, None], pts + normal * (hi + w)[:, None]
    for k, edge in enumerate(("ramp", "main2", "main3")):
        e = net.getEdge(edge)
        lanes_y = [ln.getShape()[0][1] for ln in e.getLanes()]
        half = e.getLane(0).getWidth() / 2
        if edge != "ramp":  # straight, along x: the corridor is the road's edges
            assert right[k][1] == pytest.approx(min(lanes_y) - half, abs=1e-6)
            assert left[k][1] == pytest.approx(max(lanes_y) + half, abs=1e-6)
        else:  # one lane: its own edges
            assert hi[k] - lo[k] + 2 * w == pytest.approx(2 * half)


def test_a_user_scenario_turns_by_the_networks_own_bound_where_it_is_lower(foreign_nets, tmp_path):
    """Unset ``a_lat_max``: 3 m/s^2, or the network's limitTurnSpeed (read plain or gzipped) in a
    user's scenario where it is lower; a set value wins."""
    assert turn_speed_limit(foreign_nets["grid"]) == 5.5
    plain = tmp_path / "plain.net.xml"
    plain.write_text('<net version="1.20">\n</net>\n')
    assert turn_speed_limit(plain) is None
    packed = tmp_path / "grid.net.xml.gz"  # the same network gzipped: the same bound
    packed.write_bytes(gzip.compress(foreign_nets["grid"].read_bytes()))
    assert turn_speed_limit(packed) == 5.5
    sim = CFG.sim
    assert (sim.lateral_accel(5.5), sim.lateral_accel(None), sim.lateral_accel()) == (3.0, 3.0, 3.0)
    assert sim.model_copy(update={"a_lat_max": 2.0}).lateral_accel(5.5) == 2.0
    net = read_net(foreign_nets["grid"])
    edges = [net.getEdge("A1B1"), net.getEdge("B1B2")]
    default, netconvert, low = (
        lane_route(net, edges, 1, None, CFG, 20.0, True, turn_limit=a).path.profile[1]
        for a in (None, 5.5, 1.5))
    assert (netconvert == default).all()  # 5.5 does not raise the bound
    assert default.min() == pytest.approx(low.min() * math.sqrt(3.0 / 1.5), rel=0.02)


def test_the_speed_profile_respects_lane_limits_and_the_curvature_cap(foreign_nets):
    net = read_net(foreign_nets["grid"])
    edges = [net.getEdge("A1B1"), net.getEdge("B1B2")]
    route = lane_route(net, edges, 1, None, CFG, 20.0, True)
    grid, v = route.path.profile
    limit = max(ln.getSpeed() for e in edges for ln in e.getLanes())
    assert v.max() <= limit + 1e-9 and v[0] == pytest.approx(limit)  # 13.89 on the edges
    turn = net.getLane(lanes.lane_sequence(edges, 1, None)[0][1].getViaLaneID())
    shape = np.asarray(turn.getShape())
    s_turn = route.path.project(shape)[0]
    mid = float(np.mean(s_turn[[0, -1]]))
    kappa = (math.pi / 2) / turn.getLength()  # a quarter circle's mean curvature
    v_mid = float(np.interp(mid, grid, v))
    assert v_mid <= 1.1 * math.sqrt(CFG.sim.lateral_accel() / kappa) < turn.getSpeed()
    # the ramp down to it needs at most the comfortable deceleration
    dv2 = np.diff(v**2) / np.diff(grid)
    assert dv2.min() >= -2 * CFG.sim.decel_comfort - 1e-6
    # a slower lane ahead (the motorway's lane drop to 27.78 m/s) is reached at that speed
    mnet = read_net(foreign_nets["motorway"])
    medges = [mnet.getEdge(e) for e in ("main3", "main4")]
    mroute = lane_route(mnet, medges, 0, None, CFG, 40.0, True)
    grid, v = mroute.path.profile
    s4 = mroute.path.project(np.asarray(mnet.getLane("main4_0").getShape()[:1]))[0][0]
    assert np.all(v[grid >= s4 + 1] <= 27.78 + 1e-9) and v[0] == pytest.approx(33.33)


def test_avoid_drops_leaves_a_zipper_lane_drop_as_the_vehicle_enters_its_edge(tmp_path):
    """On the bench's motorway (``scenarios/foreign.py``) ``main_mid`` lanes 0 and 1 both lead into
    ``main_out_0`` at a zipper; lane 1 continues straight. From the ramp the reference kept lane 0
    into the zipper; with ``avoid_drops`` it changes to lane 1 from the start of ``main_mid``."""
    from sumo_cfs.scenarios import foreign

    net = read_net(foreign.build_net("motorway", tmp_path))
    edges = [net.getEdge(e) for e in ("ramp", "accel", "main_mid", "main_out")]
    assert lanes.drops(edges[2], edges[3], "passenger") == {0}
    assert lanes.drops(edges[1], edges[2], "passenger") == set()  # one lane into each
    kept = lanes.lane_sequence(edges, 0, None)
    assert kept[2][0] == [0] and kept[2][1].getFromLane().getID() == "main_mid_0"
    plan = lanes.lane_sequence(edges, 0, None, avoid_drops=True)
    assert plan[2][0] == [0, 1] and plan[2][1].getFromLane().getID() == "main_mid_1"
    geo = lanes.build(net, edges, plan, 0.9, lambda lane: 100.0, 15.0)
    change = next(p for p in geo.pieces if p[0] == "change" and p[1] == "main_mid_0")
    mid = next(p for p in geo.pieces if p[1] == "main_mid_0")
    assert change[2] == pytest.approx(mid[2]) and change[3] - change[2] == pytest.approx(100.0, abs=1)
    assert all(not p[1].startswith(":drop_0_0") for p in geo.pieces)
    # the lanes already off the drop keep theirs
    main = [net.getEdge(e) for e in ("main_in", "accel", "main_mid", "main_out")]
    assert [s for s, _ in lanes.lane_sequence(main, 1, None, avoid_drops=True)] == [[1], [2], [1], [0]]


def test_defer_puts_a_forced_change_at_the_lane_end_and_merge_now_from_the_vehicle(tmp_path):
    """With ``defer`` the change off the motorway's acceleration lane (no onward connection) ends
    ``END_MARGIN`` before the lane does, at its nominal length, instead of starting as the vehicle
    enters the edge; ``defer_first=False`` (the gap is accepted) starts it where the vehicle is."""
    from sumo_cfs.scenarios import foreign

    net = read_net(foreign.build_net("motorway", tmp_path))
    edges = [net.getEdge(e) for e in ("ramp", "accel", "main_mid", "main_out")]
    accel = net.getLane("accel_0")
    assert lanes.forced(accel, edges[2]) and not lanes.forced(net.getLane("accel_1"), edges[2])
    plan = lanes.lane_sequence(edges, 0, None)
    geo = lanes.build(net, edges, plan, 0.9, lambda lane: 60.0, 15.0, defer=True)
    change = next(p for p in geo.pieces if p[0] == "change" and p[1] == "accel_0")
    start = next(p for p in geo.pieces if p[1] == "accel_0")[2]
    assert change[3] - change[2] == pytest.approx(60.0, abs=1)
    assert change[3] - start == pytest.approx(accel.getLength() - lanes.END_MARGIN, abs=1)
    now = lanes.build(net, edges[1:], plan[1:], 0.9, lambda lane: 60.0, 15.0, s_start=50.0,
                      defer=True, defer_first=False)
    change = next(p for p in now.pieces if p[0] == "change")
    assert change[2] == pytest.approx(50.0, abs=1)  # from the vehicle's position


def test_zipper_change_replaces_the_drops_sideways_internal_lane_with_a_late_change(tmp_path):
    """A kept dropping lane (``main_mid_0``, no gap accepted before the zipper) drove the zipper's
    internal lane ``:drop_0_0``, a 3.2 m sideways S in 8 m that the speed profile's curvature cap
    slowed to about 7 m/s (the motorway bench's background delay). With ``zipper_change`` the edge
    ends in a change into ``main_mid_1`` that ends ``END_MARGIN`` before the lane does, then the
    straight ``:drop_0_1``; the profile keeps the lane limit through the zipper."""
    from sumo_cfs.scenarios import foreign

    net = read_net(foreign.build_net("motorway", tmp_path))
    edges = [net.getEdge(e) for e in ("ramp", "accel", "main_mid", "main_out")]
    plan = lanes.lane_sequence(edges, 0, None)
    assert plan[2][0] == [0]
    geo = lanes.build(net, edges, plan, 0.9, lambda lane: 100.0, 15.0, defer=True,
                      zipper_change=True)
    change = next(p for p in geo.pieces if p[0] == "change" and p[1] == "main_mid_0")
    start = next(p for p in geo.pieces if p[1] == "main_mid_0")[2]
    mid = net.getLane("main_mid_0").getLength()
    assert change[3] - change[2] == pytest.approx(100.0, abs=1)
    assert change[3] - start == pytest.approx(mid - lanes.END_MARGIN, abs=1)
    vias = [p[1] for p in geo.pieces if p[0] == "internal"]
    assert ":drop_0_1" in vias and ":drop_0_0" not in vias
    exit_xy = np.array([net.getLane("main_out_0").getShape()[0]], dtype=float)

    def slowest(zipper_change: bool) -> float:
        route = lane_route(net, edges, 0, None, CFG, 33.33, True, defer=True,
                           zipper_change=zipper_change)
        s_out = float(route.path.project(exit_xy)[0][0])
        grid, v = route.path.profile
        return float(v[(grid > s_out - 60.0) & (grid < s_out + 10.0)].min())

    assert slowest(False) < 12.0
    assert slowest(True) > 30.0
