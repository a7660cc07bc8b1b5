"""The KD-tree perception against the loop over pairs it replaced: the same obstacles, in the
same order, with the same predicted plans, bit for bit (lanes of the bundled intersection, whose
turns are polylines, and vehicles off the road)."""

import math

import numpy as np
from scipy.spatial import cKDTree

from sumo_cfs.planning.reference import Path as RefPath
from sumo_cfs.scenarios.networks import bundled_net
from sumo_cfs.scenarios.routes import read_net
from sumo_cfs.sim.perception import LaneTable, perceive
from sumo_cfs.sim.sumo.sumo_api import Traffic

T_S, H = 0.1, 30


def lane_paths():
    net = read_net(bundled_net("intersection"))
    cache = {}

    def path(lane):
        if not lane:
            return None
        if lane not in cache:
            cache[lane] = RefPath(np.asarray(net.getLane(lane).getShape(), float), extend=True)
        return cache[lane]

    lanes = [ln.getID() for e in net.getEdges(withInternal=True) for ln in e.getLanes()]
    return path, lanes


def perceive_per_pair(bg: dict, ego: np.ndarray, radius: float, lane_path, t: float):
    """The loop this replaced (``Loop._perceived`` before the KD-tree)."""
    ids = list(bg)
    pos = np.array([(b["x"], b["y"]) for b in bg.values()])
    near = np.hypot(pos[:, None, 0] - ego[None, :, 0], pos[:, None, 1] - ego[None, :, 1]).min(axis=1)
    tau = T_S * np.arange(H)
    out = []
    for k in np.flatnonzero(near <= radius):
        b = bg[ids[k]]
        path = lane_path(b["lane"])
        if path is None:
            pts = pos[k] + np.outer(b["speed"] * tau, (math.cos(b["theta"]), math.sin(b["theta"])))
        else:
            s0 = path.project(pos[k][None])[0][0]
            pts = path.at(s0 + b["speed"] * tau)[0]
            pts = pts - pts[0] + pos[k]
        out.append((ids[k], pts, pos[k], b["theta"], b["length"] / 2, b["width"] / 2))
    return out


def test_kd_tree_perception_sees_what_the_pair_loop_saw():
    lane_path, lanes = lane_paths()
    rng = np.random.default_rng(3)
    seen, table = 0, LaneTable()  # a run's table, growing as new lanes are met (or a new one)
    for i in range(20):
        n = int(rng.integers(1, 60))
        x, y = rng.uniform(-120, 120, n), rng.uniform(-120, 120, n)
        lane = [lanes[i] if rng.random() < 0.8 else "" for i in rng.integers(0, len(lanes), n)]
        bg = Traffic([f"b{k}" for k in range(n)], x, y, rng.uniform(-np.pi, np.pi, n),
                     rng.uniform(0, 20, n), lane, rng.uniform(4, 12, n), rng.uniform(1.6, 2.5, n))
        ego = rng.uniform(-100, 100, (int(rng.integers(1, 10)), 2))
        new = perceive(bg, ego, 60.0, lane_path, 1.5, T_S, H, table if i % 3 else None)
        old = perceive_per_pair({v: {"x": bg.x[k], "y": bg.y[k], "theta": float(bg.theta[k]),
                                     "speed": float(bg.speed[k]), "lane": bg.lanes[k],
                                     "length": float(bg.length[k]), "width": float(bg.width[k])}
                                 for k, v in enumerate(bg.ids)}, ego, 60.0, lane_path, 1.5)
        assert [o.id for o in new] == [o[0] for o in old]
        for o, (_, pts, pos, theta, hl, hw) in zip(new, old, strict=True):
            assert np.array_equal(o.plan.points, pts) and o.plan.t0 == 1.5
            assert np.array_equal(o.position, pos)
            assert (o.heading, o.l, o.w) == (theta, hl, hw)
        seen += len(new)
    assert seen > 50  # the comparison is not vacuous


def test_the_box_around_the_controlled_vehicles_drops_none_the_kd_tree_finds():
    """Controlled vehicles in one corner, SUMO's all over (most outside the padded box), some
    exactly at the radius along an axis or a diagonal, some not placed yet (NaN): the vehicles
    seen are those a KD-tree over all of them finds (its own rounding at the radius included)."""
    lane_path, lanes = lane_paths()
    rng = np.random.default_rng(7)
    radius, seen, outside = 60.0, 0, 0
    for _ in range(20):
        ego = rng.uniform(-20, 20, (int(rng.integers(1, 6)), 2)) + rng.uniform(-100, 100, 2)
        n = int(rng.integers(20, 120))
        x, y = rng.uniform(-400, 400, n), rng.uniform(-400, 400, n)
        edge = [(ego[0, 0] + radius, ego[0, 1]), (ego[0, 0], ego[0, 1] - radius),
                tuple(ego[-1] + radius / math.sqrt(2)), (math.nan, math.nan)]
        x[:4], y[:4] = [e[0] for e in edge], [e[1] for e in edge]
        lane = [lanes[i] if rng.random() < 0.8 else "" for i in rng.integers(0, len(lanes), n)]
        bg = Traffic([f"b{k}" for k in range(n)], x, y, rng.uniform(-np.pi, np.pi, n),
                     rng.uniform(0, 20, n), lane, rng.uniform(4, 12, n), rng.uniform(1.6, 2.5, n))
        pos = np.column_stack([x, y])
        placed = np.flatnonzero(np.isfinite(pos).all(axis=1))
        hits = cKDTree(pos[placed]).query_ball_point(ego, radius)
        want = [bg.ids[k] for k in placed[sorted({i for h in hits for i in h})]]
        assert [o.id for o in perceive(bg, ego, radius, lane_path, 1.5, T_S, H)] == want
        seen += len(want)
        lo, hi = ego.min(axis=0) - radius, ego.max(axis=0) + radius
        outside += int((~((pos >= lo) & (pos <= hi)).all(axis=1)).sum())
    assert seen > 20 and outside > 500  # both sides of the box are exercised
