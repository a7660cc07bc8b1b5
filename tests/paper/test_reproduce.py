"""``sumo_cfs reproduce`` end to end: the three tables beside the paper's values, and the figures."""

import pandas as pd
from click.testing import CliRunner

from sumo_cfs.cli import main
from sumo_cfs.paper import values


def test_reproduce_writes_the_three_tables_beside_the_papers_and_the_figures(tmp_path):
    out = tmp_path / "paper"
    result = CliRunner().invoke(main, ["reproduce", "--out", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    t1, t2, t3 = (pd.read_csv(out / f"table_{n}.csv") for n in ("i", "ii", "iii"))
    assert list(t1.N) == [2, 3, 4, 5] and list(t2.N) == [2, 3, 4, 5] and list(t3.N) == [2, 4, 6]
    # the paper's columns are the published numbers, ours are measured
    assert list(t1.centr_avg_paper) == [values.TABLE_I[n]["centr_avg"] for n in (2, 3, 4, 5)]
    assert list(t3.duration_mpc_paper) == [values.TABLE_III[n]["duration_mpc"] for n in (2, 4, 6)]
    assert (t1.distr_each > 0).all() and (t1.centr_avg > 0).all()
    assert (t2.w_centr < 0).all() and (t2.fine_ratio > 0).all()  # the paper's sign convention
    assert (t3.length_rvo >= 40.0).all() and (t3.length_mpc >= 40.0).all()  # 40 m: the diameter
    report = (out / "tables.md").read_text()
    for table in ("Table I", "Table II", "Table III"):
        assert table in report
    assert "paper" in (out / "table_i.md").read_text()
    assert "all runs collision-free" in report  # the paper's runs are collision-free here too
    for scenario in ("unstructured", "intersection", "crossing", "platoon", "merge", "overtake"):
        assert (out / "figures" / f"{scenario}.png").stat().st_size > 10_000
