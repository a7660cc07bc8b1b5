"""The compiled speed profiles (planning/compiled/profiles.py) against the numpy loops they
replace, bit for bit: the references below are the planner's code before the kernels."""

from __future__ import annotations

import math

import numpy as np

from sumo_cfs.planning.following import GAP_EASE, SIDE_GAP, eased_reach, follow_cap
from sumo_cfs.planning.reference import Path
from sumo_cfs.planning.stopline import StopLine, cap_reference


def _eased_reach_numpy(reach, cap_now, rate, T_s):
    out = np.minimum(reach, cap_now[:, None])
    g = out[:, 0].copy()
    for h in range(1, reach.shape[1]):
        missing = np.maximum(reach[:, h - 1] - g, 0.0)
        g = np.minimum(g + T_s * np.minimum(rate, np.sqrt(2.0 * GAP_EASE * missing)), reach[:, h])
        out[:, h] = np.where(np.isfinite(cap_now), np.maximum(g, out[:, h]), reach[:, h])
    return out


def _follow_cap_numpy(x_ref, path, obs, half_l, half_w, own_w, clear, T_s, b):
    if not len(obs):
        return x_ref
    H = len(x_ref)
    s_ref, _ = path.project(x_ref)
    s, off = path.project(obs.reshape(-1, 2))
    s, off = s.reshape(obs.shape[:2]), off.reshape(obs.shape[:2])
    ahead = (np.abs(off) < own_w + np.broadcast_to(half_w, s.shape) + SIDE_GAP) & \
        (s[:, :1] > s_ref[0])
    if not ahead.any():
        return x_ref
    rear = np.where(ahead, s - np.broadcast_to(half_l, s.shape) - clear, np.inf)
    v_lead = np.maximum(np.diff(s, axis=1, append=2 * s[:, -1:] - s[:, -2:-1]) / T_s, 0.0)
    capped = s_ref.copy()
    for h in range(1, H):
        d = np.maximum(rear[:, h - 1] - capped[h - 1], 0.0)
        v = min(float(s_ref[h] - s_ref[h - 1]) / T_s,
                float(np.min(v_lead[:, h - 1] + np.sqrt(2.0 * b * d))))
        capped[h] = capped[h - 1] + T_s * max(v, 0.0)
    if np.all(capped >= s_ref - 1e-9):
        return x_ref
    return path.at(capped)[0]


def _cap_reference_numpy(x_ref, stop, T_s, b=3.0):
    steps = np.hypot(*np.diff(x_ref, axis=0).T)
    if not np.any(steps > 1e-9):
        return x_ref
    out = x_ref.copy()
    s_ref = np.concatenate([[0.0], np.cumsum(steps)])
    s = 0.0
    for h in range(1, len(x_ref)):
        k = min(int(np.searchsorted(s_ref, s, side="right")) - 1, len(steps) - 1)
        seg = x_ref[k + 1] - x_ref[k]
        pos = x_ref[k] + (s - s_ref[k]) / max(steps[k], 1e-12) * seg
        d = max(float(stop.distance(pos)), 0.0)
        s = min(s_ref[h], s + min(T_s * math.sqrt(2.0 * b * d), d))
        k = min(int(np.searchsorted(s_ref, s, side="right")) - 1, len(steps) - 1)
        if s < s_ref[h]:
            out[h] = x_ref[k] + (s - s_ref[k]) / max(steps[k], 1e-12) * (x_ref[k + 1] - x_ref[k])
    return out


def _bends(rng, H, speed):
    """A plan of H points from a random start, turning a little each step at ``speed`` [m/s]."""
    turn = np.cumsum(rng.normal(scale=0.05, size=H))
    step = np.stack([np.cos(turn), np.sin(turn)], axis=-1) * speed * 0.1
    return rng.normal(size=2) * 50 + np.cumsum(step, axis=0)


def test_eased_reach_is_the_numpy_loop_bit_for_bit():
    """Reaches from 0 to 40 m, caps below, above and beyond them and infinite ones."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        M, H = rng.integers(1, 12), 20
        reach = rng.choice([0.0, 1.0, 15.0, 40.0], size=(M, 1)) * rng.uniform(0, 1, size=(M, H))
        cap = rng.choice([0.0, 0.7, 5.0, 30.0, np.inf], size=M) * rng.uniform(0, 1.2, size=M)
        rate = float(rng.choice([0.5, 2.0, 8.0]))
        got, want = eased_reach(reach, cap, rate, 0.1), _eased_reach_numpy(reach, cap, rate, 0.1)
        assert np.array_equal(got, want)
        assert np.array_equal(got[np.isinf(cap)], reach[np.isinf(cap)])  # no cap: no easing


def test_follow_cap_is_the_numpy_loop_bit_for_bit():
    """Leaders ahead, beside, behind and standing on straight and bent paths: the same reference
    to the bit, and at least one case in five actually capped (so the loop is exercised)."""
    rng = np.random.default_rng(5)
    H, capped = 20, 0
    for k in range(150):
        path = Path(np.array([[0.0, 0.0], [60.0, 0.0], [120.0, 10.0 * (k % 3)], [400.0, 30.0]]))
        v = float(rng.uniform(0, 20))
        x_ref = path.reference(np.array([rng.uniform(0, 40), rng.normal()]), v, 0.1, H)
        M = int(rng.integers(1, 8))
        starts = np.array([[rng.uniform(-20, 90), rng.choice([0.0, 0.8, 3.2, 6.0])]
                           for _ in range(M)])
        speeds = rng.choice([0.0, 3.0, 10.0, 25.0], size=M)
        obs = np.stack([s + np.outer(np.arange(H) * 0.1 * u, [1.0, 0.0])
                        for s, u in zip(starts, speeds, strict=True)])
        half_l = 2.5 + rng.uniform(0, 10, size=(M, 1)) * np.ones((M, H))
        half_w = np.full((M, 1), 1.0)
        args = (x_ref, path, obs, half_l, half_w, 1.0, 0.5, 0.1, 3.0)
        got, want = follow_cap(*args), _follow_cap_numpy(*args)
        assert np.array_equal(got, want)
        capped += not np.array_equal(got, x_ref)
    assert capped >= 30


def test_cap_reference_is_the_numpy_loop_bit_for_bit():
    """Lines far ahead, close, at and behind the reference's start, on bent and standing
    references: the same points to the bit, and the loop caps in most cases."""
    rng = np.random.default_rng(7)
    changed = 0
    for _ in range(200):
        x_ref = _bends(rng, 20, float(rng.choice([0.0, 2.0, 14.0, 30.0])))
        t = x_ref[-1] - x_ref[0]
        n = t / np.hypot(*t) if np.hypot(*t) > 0 else np.array([1.0, 0.0])
        point = x_ref[0] + n * float(rng.choice([-3.0, 0.0, 0.4, 5.0, 20.0, 80.0]))
        stop = StopLine(point, n)
        got, want = cap_reference(x_ref, stop, 0.1), _cap_reference_numpy(x_ref, stop, 0.1)
        assert np.array_equal(got, want)
        changed += not np.array_equal(got, x_ref)
    assert changed >= 80
