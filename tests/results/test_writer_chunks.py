"""Rows given as buffered columns (or buffered rows, in between) make the same bytes as the same
rows written one by one, also across chunk boundaries and at the end of the run; an aborted run
writes none of them."""

import numpy as np
import pytest

from sumo_cfs.results import writer as writer_mod
from sumo_cfs.results.writer import RunWriter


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
