"""Rows given as buffered columns (or buffered rows, in between) make the same bytes as the same
rows written one by one, also across chunk boundaries and at the end of the run; an aborted run
writes none of them."""

import csv
import io
import math

import numpy as np
import pytest

from sumo_cfs.results import writer as writer_mod
from sumo_cfs.results.writer import RunWriter, _round4_fast, csv_text, round4


def steps(rng):
    for k in range(40):
        n = int(rng.integers(0, 7))
        x = rng.normal(0, 100, n) * 10.0 ** rng.integers(-8, 8, n)
        lanes = [f"e{j}_{j % 2}" if j % 3 else "" for j in range(n)]
        accel = [float(a) for a in rng.normal(0, 1, n)] if k % 2 else [""] * n
        yield (round(0.1 * k, 6), [f"v{j}" for j in range(n)], x, rng.normal(0, 1, n), lanes, accel)


@pytest.mark.parametrize("chunk", [1, 7, 10_000])
def test_columns_write_the_bytes_rows_write(tmp_path, monkeypatch, chunk):
    monkeypatch.setattr(writer_mod, "CHUNK_ROWS", chunk)
    for how in ("rows", "columns", "mixed"):
        with RunWriter(tmp_path / how) as w:
            for t, ids, x, y, lanes, accel in steps(np.random.default_rng(1)):
                n = len(ids)
                if how == "rows":
                    w.rows("trajectories", [(t, ids[j], 1, x[j], y[j], x[j], y[j], lanes[j],
                                             accel[j], accel[j]) for j in range(n)])
                elif how == "mixed" and int(t * 10) % 2:  # buffered rows between the columns
                    w.buffered("trajectories", [(t, ids[j], 1, x[j], y[j], x[j], y[j], lanes[j],
                                                 accel[j], accel[j]) for j in range(n)])
                else:
                    w.columns("trajectories", ([t] * n, ids, [1] * n, x, y, x.tolist(), y, lanes,
                                               accel, accel))
            w.commit({"a": 1})
    a = (tmp_path / "rows" / "trajectories.csv").read_bytes()
    assert a == (tmp_path / "columns" / "trajectories.csv").read_bytes()
    assert a == (tmp_path / "mixed" / "trajectories.csv").read_bytes()
    assert a.count(b"\n") > 50


def test_an_aborted_run_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError), RunWriter(tmp_path / "out") as w:
        w.columns("trajectories", ([0.0], ["a"], [1], [1.0], [2.0], [3.0], [4.0], ["l"], [0], [0]))
        raise RuntimeError
    assert not (tmp_path / "out").exists() and not (tmp_path / "out.partial").exists()


def test_round4_equals_pythons_round():
    """round4 gives Python's round(v, 4) bit for bit (its repr is what planner.csv holds): random
    values of every scale and sign, the halves (left to Python's round, asserted exercised),
    signed zeros, the non-finite, the huge."""
    rng = np.random.default_rng(4)
    vals = [*rng.uniform(0.0, 10.0, 20000), *rng.uniform(-1e-3, 1e-3, 5000),
            *(10.0 ** rng.uniform(-9.0, 9.0, 20000)), *-(10.0 ** rng.uniform(-9.0, 9.0, 2000)),
            *(k / 1e4 + 0.5e-4 for k in range(-3000, 3000)), *np.round(rng.uniform(0, 100, 5000), 5),
            0.0, -0.0, -1e-9, math.nan, math.inf, -math.inf, 2.5e-5, -2.5e-5, 1e300, 1.00005, 0.00015]
    got, want = round4(vals), [round(float(v), 4) for v in vals]
    assert [repr(g) for g in got] == [repr(w) for w in want]
    fast = np.empty(len(vals))
    _round4_fast(np.array(vals), fast)
    left = np.isnan(fast)
    assert 1000 < left.sum() < len(vals) // 2  # the fallback and the fast path both taken


def _csv_module_text(cols) -> str:
    buf = io.StringIO(newline="")
    csv.writer(buf).writerows(zip(*cols, strict=True))
    return buf.getvalue()


@pytest.mark.parametrize("odd", [None, ["a,b"], ['q"'], ["x\ny"], ["cr\r"], [np.float64(0.1)],
                                 [None], [np.int64(3)], [object()]])
def test_csv_text_is_the_csv_modules(odd, tmp_path):
    """csv_text writes what the csv module writes (a float's repr, str of the rest, "\\r\\n"), on
    plain columns of every kind (NaN, infinities, signed zeros, bools, big ints, empty strings,
    unicode, floats and strings mixed), and leaves to it the columns it would write otherwise
    (quoted fields, numpy scalars, None, other objects)."""
    rng = np.random.default_rng(3)
    n = 300
    floats = [*rng.normal(0.0, 1e3, n - 6).tolist(), math.nan, math.inf, -math.inf, -0.0, 1e-320, 1e300]
    cols = [[repr(0.1 * k) for k in range(n)], [f"veh_ü{k}" for k in range(n)], [k % 2 for k in range(n)],
            floats, [bool(k % 3) for k in range(n)], [10**30 + k for k in range(n)],
            ["" if k % 4 else f"E{k}_0" for k in range(n)], [1.5 if k % 2 else "" for k in range(n)]]
    assert csv_text(cols) == _csv_module_text(cols)
    if odd is not None:
        cols[1] = odd + cols[1][1:]
        assert csv_text(cols) is None
        with RunWriter(tmp_path / "out") as w:  # the csv module writes this chunk
            w.columns("events", cols[:5])
            w._flush("events")
            w._files["events"].flush()
            body = (w.tmp / "events.csv").read_bytes().decode().split("\r\n", 1)[1]
            assert body == _csv_module_text(cols[:5])
