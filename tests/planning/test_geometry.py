"""Signed distance and footprint overlap against brute-force references."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sumo_cfs.planning.geometry import directions_along, rectangles_overlap, signed_distance, trail, unit

L, W = 1.9, 1.0
coord = st.floats(-8, 8, allow_nan=False)
angle = st.floats(-np.pi, np.pi, allow_nan=False)


def corners(c, theta, l=L, w=W):
    a = np.array([np.cos(theta), np.sin(theta)])
    b = np.array([-np.sin(theta), np.cos(theta)])
    return np.array([c + l * a + w * b, c - l * a + w * b, c - l * a - w * b, c + l * a - w * b])


def brute_sd(p, c, theta):
    """Distance to the four edges as segments; inside by the sign of the four cross products."""
    k = corners(c, theta)
    dists = []
    inside = True
    for i in range(4):
        a, b = k[i], k[(i + 1) % 4]
        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0, 1)
        dists.append(np.hypot(*(p - (a + t * (b - a)))))
        e, q = b - a, p - a
        inside &= e[0] * q[1] - e[1] * q[0] > 0  # counter-clockwise corners: left of every edge
    d = min(dists)
    return -d if inside else d


@settings(max_examples=400, deadline=None)
@given(coord, coord, coord, coord, angle)
def test_signed_distance_matches_brute_force(px, py, cx, cy, theta):
    p, c = np.array([px, py]), np.array([cx, cy])
    sd, grad = signed_distance(p, c, unit(theta), L, W)
    assert abs(sd - brute_sd(p, c, theta)) < 1e-9
    assert abs(np.hypot(*grad) - 1) < 1e-9


@settings(max_examples=300, deadline=None)
@given(coord, coord, angle, st.integers(0, 3), st.floats(0, 1), st.floats(-1e-9, 1e-9))
def test_points_on_edges_and_near_corners(cx, cy, theta, edge, t, eps):
    c = np.array([cx, cy])
    k = corners(c, theta)
    p = k[edge] + t * (k[(edge + 1) % 4] - k[edge])
    n = np.array([k[(edge + 1) % 4][1] - k[edge][1], k[edge][0] - k[(edge + 1) % 4][0]])
    p = p + eps * n / np.hypot(*n)
    sd, grad = signed_distance(p, c, unit(theta), L, W)
    assert abs(sd) < 1e-8
    assert abs(sd - brute_sd(p, c, theta)) < 1e-8
    # the gradient is an outward (sub)gradient: it never points into the rectangle
    assert np.dot(grad, p - c) > 0


@settings(max_examples=300, deadline=None)
@given(coord, coord, coord, coord, angle)
def test_gradient_is_a_subgradient_of_the_convex_signed_distance(px, py, qx, qy, theta):
    """sd to a convex set is convex: sd(q) >= sd(p) + g . (q - p). This is what makes every CFS
    iterate feasible for the original constraint."""
    c = np.zeros(2)
    p, q = np.array([px, py]), np.array([qx, qy])
    sd_p, g = signed_distance(p, c, unit(theta), L, W)
    sd_q, _ = signed_distance(q, c, unit(theta), L, W)
    assert sd_q >= sd_p + g @ (q - p) - 1e-9


def test_vectorised_over_horizon_and_neighbours():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-10, 10, (20, 2))
    centres = rng.uniform(-10, 10, (4, 20, 2))
    theta = rng.uniform(-np.pi, np.pi, (4, 20))
    sd, grad = signed_distance(pts[None], centres, unit(theta), L, W)
    assert sd.shape == (4, 20) and grad.shape == (4, 20, 2)
    for j in range(4):
        for h in range(20):
            assert abs(sd[j, h] - brute_sd(pts[h], centres[j, h], theta[j, h])) < 1e-9


def test_centre_gets_a_nonzero_gradient():
    _, g = signed_distance(np.zeros(2), np.zeros(2), unit(0.3), L, W)
    assert abs(np.hypot(*g) - 1) < 1e-12


def test_directions_follow_velocity_and_keep_last_when_stopped():
    plan = np.array([[[0, 0], [1, 1], [2, 2], [2, 2], [2, 2]]], dtype=float)
    d = directions_along(plan, unit([1.0]))
    assert np.allclose(d[0], unit(np.pi / 4))
    stopped = np.zeros((1, 5, 2))
    assert np.allclose(directions_along(stopped, unit([0.7])), unit(0.7))  # never axis-aligned
    late_start = np.array([[[0, 0], [0, 0], [0, 1], [0, 2], [0, 3]]], dtype=float)
    expected = unit([2.0, np.pi / 2, np.pi / 2, np.pi / 2, np.pi / 2])
    assert np.allclose(directions_along(late_start, unit([2.0]))[0], expected)


@settings(max_examples=300, deadline=None)
@given(coord, coord, angle, angle)
def test_rectangles_overlap_matches_sampling(cx, cy, t1, t2):
    c1, c2 = np.zeros(2), np.array([cx, cy]) / 2
    got = bool(rectangles_overlap(c1, np.array(t1), c2, np.array(t2), L, W, L, W))
    # brute force: some point of a fine grid of rectangle 2 lies inside rectangle 1 (or vice versa)
    u, v = np.meshgrid(np.linspace(-L, L, 61), np.linspace(-W, W, 33))
    a = np.array([np.cos(t2), np.sin(t2)])
    b = np.array([-np.sin(t2), np.cos(t2)])
    pts = c2 + u.reshape(-1, 1) * a + v.reshape(-1, 1) * b
    sd, _ = signed_distance(pts, c1, unit(t1), L, W)
    if sd.min() < -0.02:
        assert got
    if sd.min() > 0.02:
        assert not got


def test_trail_is_the_straight_stretch_on_a_straight_plan_and_ends_where_the_plan_turns():
    """``trail``: on a straight plan the old stretch straight back (``reach / 2`` along the
    heading); where the plan behind turns by more than 10 deg it stops at the turn."""
    straight = np.column_stack([np.arange(5.0), np.zeros(5)])[None]
    head = np.broadcast_to([1.0, 0.0], straight.shape)
    back, direction, extra = trail(straight, head, np.full((1, 5), 3.0))
    assert np.allclose(back, [[1.5, 0.0]]) and np.allclose(direction, head) and np.allclose(extra, 1.5)
    # a right angle at x = 2: the last point's stretch ends there, 2 m back, not 3
    bent = np.array([[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0]]])
    up = np.array([0.0, 1.0])
    head = np.array([[[1.0, 0.0]] * 3 + [up, up]])
    back, direction, extra = trail(bent, head, np.full((1, 5), 3.0))
    assert np.allclose(back[0, -1], [0.0, 1.0]) and np.allclose(direction[0, -1], up)
    assert np.isclose(extra[0, -1], 1.0)


TURN = np.radians(10.0)  # trail's default max_turn


def _trail_back_one_by_one(plans, heading, reach, max_turn=TURN):
    """The rectangles' far ends of ``trail`` plan by plan with ``np.interp`` (its definition)."""
    out = np.empty_like(plans)
    for k, (pts, hd) in enumerate(zip(plans, heading, strict=True)):
        seg = np.hypot(*np.diff(pts, axis=0).T)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        d = np.diff(pts, axis=0) / np.where(seg > 1e-9, seg, 1.0)[:, None] * (seg > 1e-9)[:, None]
        straight = np.full(len(pts), np.inf)
        for h in range(len(pts)):
            turned = [i for i in range(h) if seg[i] > 1e-9 and hd[h] @ d[i] < np.cos(max_turn)]
            if turned:
                straight[h] = s[h] - s[turned[-1] + 1]
            elif hd[h] @ hd[0] < np.cos(max_turn):
                straight[h] = s[h]
        far = reach[k].max() + 1.0
        b = s - np.minimum(reach[k], straight)
        sk = np.concatenate([[-far], s])
        for c in range(2):
            out[k, :, c] = np.interp(b, sk, np.concatenate([[pts[0, c] - far * hd[0, c]], pts[:, c]]))
    return out


def test_trail_ends_where_np_interp_puts_them_on_random_plans():
    """The vectorised ``trail`` against the plan-by-plan definition with ``np.interp``: straight,
    curving, sharply turning and stopping plans (repeated points)."""
    rng = np.random.default_rng(3)
    for case in range(400):
        n, H = int(rng.integers(1, 9)), int(rng.integers(2, 25))
        turn = [0.0, 0.05, 0.5, 0.0][case % 4]
        theta = rng.uniform(-np.pi, np.pi, (n, 1)) + np.cumsum(rng.normal(0, turn, (n, H)), axis=1)
        step = rng.uniform(0, 3, (n, 1)) * (rng.random((n, H)) > (0.4 if case % 4 == 3 else 0.0))
        plans = np.cumsum(unit(theta) * step[..., None], axis=1) + rng.uniform(-50, 50, (n, 1, 2))
        heading = directions_along(plans, unit(theta[:, 0]))
        reach = rng.uniform(0, 30, (n, H))
        back, direction, extra = trail(plans, heading, reach)
        far_end = plans - 2 * back
        assert np.allclose(far_end, _trail_back_one_by_one(plans, heading, reach), rtol=0, atol=1e-9)
        assert np.allclose(extra, np.hypot(*(back.transpose(2, 0, 1))), rtol=0, atol=1e-12)
