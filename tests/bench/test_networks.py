"""``sumo_cfs bench networks --quick``: every row of the table, the baseline ratio columns, the CSV
and the JSON agree; the footprint distance it lists SUMO's collisions with."""

import csv
import json
import math

import pytest
from click.testing import CliRunner

from sumo_cfs.bench.networks import (
    COLUMNS,
    OK,
    PENETRATIONS,
    PLANNERS,
    compare,
    footprint_distance,
    format_row,
)
from sumo_cfs.cli import main
from sumo_cfs.scenarios import foreign


def test_footprint_distance():
    car = (5.0, 1.8)
    assert footprint_distance((0, 0, 0, *car), (10, 0, 0, *car)) == pytest.approx(5.0)
    assert footprint_distance((0, 0, 0, *car), (0, 3.2, 0, *car)) == pytest.approx(1.4)  # next lane
    assert footprint_distance((0, 0, 0, *car), (4, 0, 0, *car)) == pytest.approx(-1.0)  # overlap
    # a 12 m truck crossing at 90 deg, its corner nearest the car's front corner
    d = footprint_distance((0, 0, 0, *car), (2.5 + 1.2 + 1.0, 6.0 + 0.9 + 1.0, math.pi / 2, 12.0, 2.4))
    assert d == pytest.approx(math.hypot(1.0, 1.0))


def test_compare_counts_vehicles_in_time_and_matches_the_background():
    """In time: SUMO's driver arrived with the slack to spare (arrival + 0.15 x travel time, as
    ``_trips`` stores it, within the run); the time loss is over the background vehicles with a
    trip in both runs; the ones only the baseline finished are late."""
    base = {"controlled": {"a", "b", "c"}, "back": None,
            "trips": {"a": (1.0, 100.0), "b": (1.0, 119.0), "c": (1.0, 121.0),
                      "x": (2.0, 50.0), "y": (4.0, 60.0), "z": (3.0, 90.0)}}
    run = {"controlled": {"a", "b", "c"}, "back": {"a", "c"},
           "trips": {"a": (9.0, 110.0), "c": (9.0, 125.0), "x": (3.0, 50.0), "y": (7.0, 60.0)}}
    row: dict = {}
    compare(row, run, base, 120.0)
    assert (row["in_time"], row["handed_back"], row["trips"]) == (2, 1, 1)  # a, b; a; a
    assert row["background_matched"] == 2 and row["background_late"] == 1  # x, y; z
    assert row["time_loss_background_s"] == 5.0 and row["_base_loss"] == 3.0


def test_a_row_whose_baseline_failed_prints_dashes():
    """The planned run is ok, SUMO's drivers' run of the same network failed: its row has no
    baseline columns (in time, ratios) and shows them as ``-`` (it raised KeyError before)."""
    row = {"network": "spider", "penetration": 0.2, "planner": "cfs-dmpc", "status": OK,
           "departed": 5, "collisions_own": 0, "collisions_sumo": 0, "sumo_min_distance_m": "",
           "teleports": 0, "red_light_entries": 0, "stopped_30s": 0, "stopped_30s_signal": 0,
           "mean_speed_controlled": 6.5, "speed_ratio": "", "time_loss_ratio": "",
           "real_time_factor": 3.0}
    line = format_row(row)
    assert line.startswith("spider") and "6.50" in line and line.split().count("-") == 9
    failed = {"network": "spider", "penetration": 0.2, "planner": "sumo", "status": "failed"}
    assert format_row(failed).split()[-1] == "failed"


def test_bench_networks_quick_prints_every_row_with_the_baseline_ratios(tmp_path):
    out = tmp_path / "bench"
    res = CliRunner().invoke(main, ["bench", "networks", "--quick", "--duration", "10",
                                    "--network", "motorway", "--out", str(out)])
    assert res.exit_code == 0, res.output + repr(res.exception)
    lines = res.stdout.strip().splitlines()
    data = json.loads(lines[-1])
    assert data["quick"] is True and data["duration_s"] == 10.0 and data["networks"] == ["motorway"]
    table = [ln.split() for ln in lines if ln.startswith("motorway ")]
    expected = [(f"{p:.2f}", k) for p in PENETRATIONS for k in PLANNERS]
    assert [(t[1], t[2]) for t in table] == expected
    with open(out / "bench_networks.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == COLUMNS and len(rows) == len(data["rows"]) == 4
    for row, js in zip(rows, data["rows"], strict=True):
        assert row["status"] == "ok" and int(row["red_light_entries"]) >= 0
        assert int(row["departed"]) == js["departed"] >= 1
        assert int(row["stopped_30s"]) == int(row["stopped_30s_signal"]) == 0  # 10 s
        assert 0 <= int(row["trips"]) <= int(row["in_time"]) <= int(row["departed"])
        assert row["speed_ratio"] != "" and float(row["speed_ratio"]) > 0
        if row["planner"] == "sumo":
            assert float(row["speed_ratio"]) == 1.0 and row["handed_back"] == ""
        else:
            assert int(row["handed_back"]) >= 0
    sumo = {r["penetration"]: int(r["departed"]) for r in rows if r["planner"] == "sumo"}
    assert sumo["0.5"] > sumo["0.2"]  # the larger cav share of the same departures
    assert (out / "collisions_sumo.csv").is_file()
    assert "red: red-light entries;" in res.stdout


def test_the_cli_knows_every_foreign_network():
    opt = next(p for p in main.commands["bench"].commands["networks"].params if p.name == "names")
    assert tuple(opt.type.choices) == foreign.NAMES
