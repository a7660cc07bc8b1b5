"""The KD-tree perception against the loop over pairs it replaced: the same obstacles, in the
same order, with the same predicted plans, bit for bit (lanes of the bundled intersection, whose
turns are polylines, and vehicles off the road)."""

import math

import numpy as np

from sumo_cfs.planning.reference import Path as RefPath
from sumo_cfs.scenarios.networks import bundled_net
from sumo_cfs.scenarios.routes import read_net
from sumo_cfs.sim.perception import perceive
from sumo_cfs.sim.sumo_api import Traffic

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
    """The loop this replaced (``_Loop._perceived`` before the KD-tree)."""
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
    seen = 0
    for _ in range(20):
        n = int(rng.integers(1, 60))
        x, y = rng.uniform(-120, 120, n), rng.uniform(-120, 120, n)
        lane = [lanes[i] if rng.random() < 0.8 else "" for i in rng.integers(0, len(lanes), n)]
        bg = Traffic([f"b{k}" for k in range(n)], x, y, rng.uniform(-np.pi, np.pi, n),
                     rng.uniform(0, 20, n), lane, rng.uniform(4, 12, n), rng.uniform(1.6, 2.5, n))
        ego = rng.uniform(-100, 100, (int(rng.integers(1, 10)), 2))
        new = perceive(bg, ego, 60.0, lane_path, 1.5, T_S, H)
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
