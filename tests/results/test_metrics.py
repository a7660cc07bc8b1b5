"""The vectorised footprint checks against the per-pair loops they replace (same pairs, same
minimum, bit for bit)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sumo_cfs.planning.geometry import rectangles_overlap, signed_distance, unit
from sumo_cfs.results.metrics import Footprints, _circle_to_rectangle, min_circle_to_rectangle, overlaps


def overlaps_per_pair(fp: Footprints, radius: float) -> list[tuple[str, str]]:
    """The loop over controlled vehicles this module had before the KD-tree."""
    out = []
    for i in np.flatnonzero(fp.controlled):
        d = np.hypot(*(fp.centres - fp.centres[i]).T)
        near = np.flatnonzero((d <= radius) & (np.arange(len(fp.ids)) != i))
        near = near[~fp.controlled[near] | (near > i)]
        if len(near) == 0:
            continue
        hit = rectangles_overlap(fp.centres[i], fp.theta[i], fp.centres[near], fp.theta[near],
                                 fp.half_length[i], fp.half_width[i], fp.half_length[near],
                                 fp.half_width[near])
        out += [(fp.ids[i], fp.ids[j]) for j in near[hit]]
    return out


def min_all_pairs(fp: Footprints) -> float:
    ctrl = np.flatnonzero(fp.controlled)
    if len(ctrl) < 2:
        return float("inf")
    c, th = fp.centres[ctrl], fp.theta[ctrl]
    sd, _ = signed_distance(c[:, None], c[None], unit(th)[None], fp.half_length[ctrl][None],
                            fp.half_width[ctrl][None], with_grad=False)
    np.fill_diagonal(sd, np.inf)
    return float(sd.min())


@st.composite
def footprints(draw) -> Footprints:
    n = draw(st.integers(0, 25))
    span = draw(st.sampled_from([5.0, 15.0, 60.0]))  # dense scenes overlap often, sparse rarely
    coord = st.floats(-span, span, allow_nan=False)
    centres = np.array([[draw(coord), draw(coord)] for _ in range(n)]).reshape(-1, 2)
    theta = np.array([draw(st.floats(-np.pi, np.pi)) for _ in range(n)])
    hl = np.array([draw(st.floats(0.5, 6.0)) for _ in range(n)])
    hw = np.array([draw(st.floats(0.4, 1.3)) for _ in range(n)])
    ctrl = np.array([draw(st.booleans()) for _ in range(n)], dtype=bool)
    if n >= 2 and draw(st.booleans()):
        centres[1] = centres[0]  # coincident centres
    return Footprints([f"v{k}" for k in range(n)], centres, theta, hl, hw, ctrl)


@settings(max_examples=300, deadline=None)
@given(footprints(), st.sampled_from([3.0, 10.0, 30.0]))
def test_kd_tree_overlaps_are_the_per_pair_ones(fp, radius):
    assert overlaps(fp, radius) == overlaps_per_pair(fp, radius)


@settings(max_examples=300, deadline=None)
@given(footprints())
def test_kd_tree_min_distance_is_the_all_pairs_one(fp):
    assert min_circle_to_rectangle(fp) == min_all_pairs(fp)


def test_a_dense_scene_has_overlaps_to_compare():
    """The comparison is not vacuous: a dense random scene has overlapping pairs."""
    rng = np.random.default_rng(0)
    n = 200
    fp = Footprints([f"v{k}" for k in range(n)], rng.uniform(-40, 40, (n, 2)),
                    rng.uniform(-np.pi, np.pi, n), np.full(n, 2.5), np.full(n, 1.0),
                    rng.random(n) < 0.5)
    pairs = overlaps(fp, 30.0)
    assert len(pairs) > 5 and pairs == overlaps_per_pair(fp, 30.0)
    assert min_circle_to_rectangle(fp) == min_all_pairs(fp)


@pytest.mark.parametrize("spread", [30.0, 3000.0])
def test_min_distance_near_and_far_apart(spread):
    """Both searches of the smallest distance: pairs within a few metres (dense), and the nearest
    centres where no pair is that close (sparse)."""
    rng = np.random.default_rng(1)
    n = 60
    fp = Footprints([f"v{k}" for k in range(n)], rng.uniform(-spread, spread, (n, 2)),
                    rng.uniform(-np.pi, np.pi, n), rng.uniform(1, 6, n), rng.uniform(0.5, 1.5, n),
                    np.ones(n, dtype=bool))
    assert min_circle_to_rectangle(fp) == min_all_pairs(fp)


def circle_to_rectangle_numpy(c, th, hl, hw, a, b) -> float:
    """The numpy columns the compiled pair loop replaced (the reference)."""
    sd, _ = signed_distance(c[a], c[b], unit(th[b]), hl[b], hw[b], with_grad=False)
    return float(sd.min(initial=np.inf))


def test_compiled_pair_minimum_is_the_numpy_one():
    """Random pairs of dense and sparse scenes (inside and outside the rectangles), a NaN centre,
    no pairs: the same minimum bit for bit."""
    rng = np.random.default_rng(5)
    inside = outside = 0
    for trial in range(300):
        n = int(rng.integers(2, 60))
        span = (2.0, 10.0, 80.0)[trial % 3]
        c = rng.uniform(-span, span, (n, 2))
        th = rng.uniform(-4.0, 4.0, n)
        hl, hw = rng.uniform(0.5, 6.0, n), rng.uniform(0.4, 1.3, n)
        a, b = rng.integers(0, n, 4 * n), rng.integers(0, n, 4 * n)
        a, b = a[a != b], b[a != b]
        want = circle_to_rectangle_numpy(c, th, hl, hw, a, b)
        assert _circle_to_rectangle(c, th, hl, hw, a, b) == want
        inside += want < 0.0
        outside += want > 0.0
    assert inside > 20 and outside > 20
    c[0] = np.nan
    a, b = np.array([0, 1]), np.array([1, 0])
    assert np.isnan(_circle_to_rectangle(c, th, hl, hw, a, b))
    assert np.isnan(circle_to_rectangle_numpy(c, th, hl, hw, a, b))
    empty = np.zeros(0, dtype=np.int64)
    assert _circle_to_rectangle(c, th, hl, hw, empty, empty) == np.inf
