"""``sumo_cfs bench networks``: the judgement of a cfs-dmpc run against SUMO's drivers, the table,
the CSV and the JSON agree; the footprint distance it lists SUMO's collisions with."""

import csv
import json
import math

import pytest
from click.testing import CliRunner

from sumo_cfs.bench.judging import footprint_distance, judge
from sumo_cfs.bench.networks import COLUMNS, format_row
from sumo_cfs.cli import main


def test_footprint_distance():
    car = (5.0, 1.8)
    assert footprint_distance((0, 0, 0, *car), (10, 0, 0, *car)) == pytest.approx(5.0)
    assert footprint_distance((0, 0, 0, *car), (0, 3.2, 0, *car)) == pytest.approx(1.4)  # next lane
    assert footprint_distance((0, 0, 0, *car), (4, 0, 0, *car)) == pytest.approx(-1.0)  # overlap
    # a 12 m truck crossing at 90 deg, its corner nearest the car's front corner
    d = footprint_distance((0, 0, 0, *car), (2.5 + 1.2 + 1.0, 6.0 + 0.9 + 1.0, math.pi / 2, 12.0, 2.4))
    assert d == pytest.approx(math.hypot(1.0, 1.0))


def _measured(controlled, trips, **kw):
    return {"controlled": set(controlled), "hand_backs": 0, "trips": trips, "collisions_own": 0,
            "collisions_sumo": 0, "sumo_min_distance_m": None, "teleports": 0,
            "red_light_entries": 0, "stopped_30s": 0, "mean_speed_controlled": 10.0,
            "out_of_bounds": None, "real_time_factor": 1.0, **kw}


def test_judge_compares_with_sumos_drivers_on_the_same_vehicles():
    """Insertions and hand-backs against the taken-over vehicles, the time loss over the
    background vehicles with a trip in both runs (z finished only under SUMO's drivers, a is
    controlled), the speed ratio; each threshold decides ``done``."""
    sumo = _measured("abcd", {"a": (1.0, 11.0), "x": (2.0, 12.0), "y": (4.0, 14.0),
                              "z": (3.0, 13.0)})
    cfs = _measured("abcd", {"a": (9.0, 19.0), "x": (3.0, 13.0), "y": (5.0, 15.0)},
                    mean_speed_controlled=9.5)
    row = judge(cfs, sumo)
    assert row["insertions_pct"] == 100.0 and row["hand_backs_pct"] == 0.0
    assert row["background_matched"] == 2 and row["time_loss_ratio"] == round(4.0 / 3.0, 3)
    assert row["speed_ratio"] == 0.95 and row["done"] is False  # 1.33x the time loss
    assert row["sumo_loss_pct"] == 25.0  # 10 s lost over 40 s free flow
    assert judge(_measured("abcd", dict(sumo["trips"])), sumo)["done"] is True
    for change in ({"controlled": set("abc")}, {"hand_backs": 1}, {"collisions_sumo": 1},
                   {"stopped_30s": 1}, {"mean_speed_controlled": 8.9}, {"out_of_bounds": 3},
                   {"red_light_entries": 1}):
        row = judge(_measured("abcd", dict(sumo["trips"])) | change, sumo)
        assert row["done"] is False, change
    assert judge(_measured("abcd", dict(sumo["trips"])) | {"stopped_30s": 1},
                 sumo | {"stopped_30s": 1})["done"] is True


def test_a_failed_pair_prints_dashes():
    row = {"network": "wildau", "penetration": 0.3, "status": "cfs+sumo failed",
           "tracebacks": 2, "done": False}
    cells = format_row(row).split()
    assert cells[:5] == ["wildau", "0.30", "cfs+sumo", "failed", "2"]
    assert cells[-1] == "no" and cells.count("-") == 14  # all but the five given


def test_bench_networks_judges_a_corpus_network(tmp_path):
    out = tmp_path / "bench"
    res = CliRunner().invoke(main, ["bench", "networks", "--quick", "--duration", "10",
                                    "--networks", "rilsa2", "--penetrations", "0.3,0.5",
                                    "--out", str(out)])
    assert res.exit_code == 0, res.output + repr(res.exception)
    lines = res.stdout.strip().splitlines()
    data = json.loads(lines[-1])
    assert data["duration_s"] == 10.0 and data["networks"] == ["rilsa2"]
    assert data["penetrations"] == [0.3, 0.5] and data["grid_steps"] == 0
    table = [ln.split() for ln in lines if ln.startswith("rilsa2 ")]
    assert [t[1] for t in table] == ["0.30", "0.50"] and all(t[2] == "ok" for t in table)
    with open(out / "bench_networks.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == COLUMNS and len(rows) == len(data["rows"]) == 2
    for row, js in zip(rows, data["rows"], strict=True):
        assert row["tracebacks"] == "0" and int(row["departed"]) == js["departed"] >= 1
        assert int(row["departed_sumo"]) >= 1 and float(row["speed_ratio"]) > 0
        assert int(row["out_of_bounds"]) == js["out_of_bounds"] >= 0  # the run counts them
        assert row["done"] in ("True", "False")
    assert int(rows[1]["departed_sumo"]) > int(rows[0]["departed_sumo"])  # the larger cav share
    assert (out / "collisions_sumo.csv").is_file() and "red: red-light entries;" in res.stdout


@pytest.mark.parametrize("args, says", [(["--network", "nowhere"], "unknown corpus network"),
                                        (["--penetration", "1.5"], "in (0, 1]"),
                                        (["--penetration", "x"], "not a number")])
def test_bad_options_are_one_line_and_exit_2(args, says, tmp_path):
    res = CliRunner().invoke(main, ["bench", "networks", *args, "--out", str(tmp_path)])
    assert res.exit_code == 2 and says in res.stderr and len(res.stderr.splitlines()) == 1
