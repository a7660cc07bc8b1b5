"""numpy's scalar arithmetic compiled (planning/compiled/numeric.py) against numpy's own."""

from __future__ import annotations

import numpy as np

from sumo_cfs.planning import compiled


def test_interp_is_numpys_bit_for_bit():
    """Outside, on and between knots, repeated knots, NaN, a two-knot grid."""
    rng = np.random.default_rng(6)
    for k in range(300):
        n = 2 if k % 5 == 0 else int(rng.integers(3, 12))
        xp = np.sort(rng.choice([0.0, 1.0, 2.5, 7.0], size=n) if k % 3 == 0
                     else rng.uniform(-10, 10, size=n))
        fp = rng.normal(size=n) * 10 ** rng.uniform(-3, 3)
        xs = np.concatenate([rng.uniform(-12, 12, size=20), xp, [np.nan, xp[0], xp[-1]]])
        got = np.array([compiled.numeric.interp(x, xp, fp) for x in xs])
        assert np.array_equal(got, np.interp(xs, xp, fp), equal_nan=True)
