"""The end-of-route check by clearance releases exactly when projecting every step would."""

import numpy as np
import pytest

from sumo_cfs.planning.reference import Path
from sumo_cfs.sim.ends import EndWatch, clearance


def hairpin() -> Path:
    """Out along y = 0, a tight turn, back along y = 6: the nearest point jumps between the legs."""
    a = np.linspace(-np.pi / 2, np.pi / 2, 12)
    turn = np.column_stack([200 + 3 * np.cos(a), 3 + 3 * np.sin(a)])
    return np.vstack([[[0.0, 0.0]], turn, [[150.0, 6.0]]])


PATHS = {"straight": (np.array([[0.0, 0.0], [300.0, 0.0]]),),
         "hairpin": (hairpin(),),
         "zigzag": (np.column_stack([np.arange(0, 301, 20.0), 8.0 * (np.arange(16) % 2)]),),
         "short": (np.array([[0.0, 0.0], [10.0, 0.0]]),)}


@pytest.mark.parametrize("extend", [True, False])
@pytest.mark.parametrize("name", list(PATHS))
def test_done_equals_projecting_every_step(name, extend):
    path = Counting(PATHS[name][0], extend=extend)
    margin = 30.0 if extend else 0.5
    rng = np.random.default_rng(len(name) + extend)
    n = 40
    # vehicles near the path, wandering along it at different speeds with lateral noise
    s0 = rng.uniform(-20, path.length, n)
    pos = path.at(s0)[0] + rng.normal(0, 2, (n, 2))
    ids = [f"v{i}" for i in range(n)]
    vel = rng.uniform(0.0, 4.0, n)
    watch, released, sum_live = EndWatch(), [], 0
    s = s0.copy()
    for _ in range(150):
        live = [i for i in range(n) if ids[i] not in released]
        if not live:
            break
        x, y = pos[live, 0], pos[live, 1]
        sum_live += len(live)
        calls = path.calls
        want = [ids[i] for i, px, py in zip(live, x, y, strict=True)
                if path.length - path.project(np.array([[px, py]]))[0][0] < margin]
        path.calls = calls  # the reference's projections are not the watch's
        got = watch.done([ids[i] for i in live], x, y, [path] * len(live), [margin] * len(live))
        assert got == want
        released += got
        s += vel
        pos = path.at(s)[0] + rng.normal(0, 0.3, (n, 2)) + 0.1 * np.sin(s)[:, None]
    assert released  # the check was exercised
    if name != "short":  # and it projects far fewer times than every vehicle in every step
        assert path.calls < 0.5 * sum_live


class Counting(Path):
    """A path that counts its projections."""

    calls = 0

    def project(self, points):
        self.calls += 1
        return super().project(points)


def test_clearance_is_the_distance_gap_between_the_tail_and_the_rest():
    path = Path(np.array([[0.0, 0.0], [100.0, 0.0]]))
    # 50 m before the last 30 m, on the path: the tail is 20 m away, the rest 0 m
    assert clearance(path, 30.0, np.array([50.0, 0.0]), 50.0) == pytest.approx(20.0)
    # beside the path: both distances grow alike
    assert clearance(path, 30.0, np.array([50.0, 5.0]), 50.0) == pytest.approx(np.hypot(20, 5) - 5)
    assert clearance(Path(np.array([[0.0, 0.0], [10.0, 0.0]])), 30.0, np.array([1.0, 0.0]), 1.0) == 0


def test_a_new_route_is_projected_again():
    """A recovered vehicle's route is another path: its clearance is not carried over."""
    far, near = Path(np.array([[0.0, 0.0], [1000.0, 0.0]])), Path(np.array([[0.0, 0.0], [40.0, 0.0]]))
    watch = EndWatch()
    x, y = np.array([20.0]), np.array([0.0])
    assert watch.done(["a"], x, y, [far], [30.0]) == []
    assert watch.done(["a"], x, y, [near], [30.0]) == ["a"]
