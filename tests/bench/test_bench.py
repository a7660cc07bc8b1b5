"""``sumo_cfs bench sim`` and ``bench batch`` with --quick: the structure of what they print (the
table rows, the JSON keys, positive numbers), never timings."""

import json
import math
import xml.etree.ElementTree as ET

import pytest
from click.testing import CliRunner

from sumo_cfs.bench import grid
from sumo_cfs.cli import main

STEP_KEYS = ("ms_per_step", "sumo_ms_per_step", "sumo_share", "planning_share", "bridge_share",
             "planning_ms_per_vehicle", "round_ms_mean", "vehicles_controlled",
             "vehicles_background", "background_waiting", "background_arrived", "steps")


def bench(*args: str) -> tuple[list[str], dict]:
    res = CliRunner().invoke(main, ["bench", *args])
    assert res.exit_code == 0, res.output + repr(res.exception)
    lines = res.stdout.strip().splitlines()
    return lines[:-1], json.loads(lines[-1])


def positive(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x) and x > 0


def check_step_figures(m: dict, controlled: int, asked: int = 0) -> None:
    for key in STEP_KEYS:
        assert key in m, key
    for key in ("ms_per_step", "planning_ms_per_vehicle", "round_ms_mean", "steps"):
        assert positive(m[key]), (key, m[key])
    shares = [m["sumo_share"], m["planning_share"], m["bridge_share"]]
    assert all(0 <= s <= 1 for s in shares) and abs(sum(shares) - 1) < 0.01, shares
    assert m["vehicles_controlled"] == controlled
    assert m["vehicles_background"] + m["background_waiting"] + m["background_arrived"] == asked


def row(lines: list[str], key: str) -> list[str]:
    hits = [ln.split() for ln in lines if ln.split()[:1] == [key]]
    assert hits, key
    return hits[-1]


@pytest.fixture(scope="module")
def sim() -> tuple[list[str], dict]:
    return bench("sim", "--quick", "--against", "HEAD")


def test_bench_sim_controlled_and_background_cases(sim):
    lines, out = sim
    assert out["quick"] is True
    runs = out["controlled"]["runs"]
    assert list(runs) == ["N4", "N8"]
    for n, m in runs.items():
        check_step_figures(m, int(n[1:]))
        assert m["vehicles_background"] == 0
        assert float(row(lines, n)[4]) == pytest.approx(m["ms_per_step"], abs=0.01)
    assert math.isfinite(out["controlled"]["slope_ms_per_vehicle"])
    batched = out["controlled"]["batched"]  # case 1 again with planner.batched
    assert list(batched["runs"]) == ["N4", "N8"] and math.isfinite(batched["slope_ms_per_vehicle"])
    for n, m in batched["runs"].items():
        check_step_figures(m, int(n[1:]))
        assert positive(m["real_time_factor"]) and positive(m["one_by_one_real_time_factor"])
        assert m["collisions_own"] == runs[n]["collisions_own"]
        assert m["fallback_plans"] == runs[n]["fallback_plans"]
    every = out["controlled"]["every_solve"]  # and with planner.free_first off
    assert list(every["runs"]) == ["N4", "N8"] and math.isfinite(every["slope_ms_per_vehicle"])
    assert all(m["collisions_own"] == 0 for m in every["runs"].values())
    assert any(ln.startswith("case 1 with planner.free_first off") for ln in lines)
    base = out["controlled"]["baseline"]  # None outside a git checkout
    if base is not None:
        assert list(base) == ["N4", "N8"]
        for n, b in base.items():
            assert b["now_us"] == runs[n]["bridge_us_per_vehicle"]
            assert positive(b["HEAD_us"])
            # both figures are rounded to 0.01 us: their ratio is the speedup within that rounding
            assert b["HEAD_speedup"] == pytest.approx(b["HEAD_us"] / b["now_us"], rel=0.02, abs=0.01)
            cells = row(lines, "N=" + n[1:])
            assert float(cells[1]) == pytest.approx(b["now_us"], abs=0.1)
            assert float(cells[2]) == pytest.approx(b["HEAD_us"], abs=0.1)
    assert "grid" not in out  # the large case is not in --quick
    for case in (out["background"], out["sublane"]["runs"]):
        assert list(case) == ["B0", "B20"]
        for b, m in case.items():
            check_step_figures(m, 10, m["asked"])
            assert m["asked"] == int(b[1:])
    assert out["background"]["B20"]["vehicles_background"] > 0


def test_bench_sim_sublane_comparison_and_scale(sim):
    lines, out = sim
    assert out["sublane"]["lateral_resolution"] == 0.8
    cmp = out["sublane"]["compare"]
    assert list(cmp) == ["B0", "B20"]
    for key, c in cmp.items():
        for k in ("off_ms_per_step", "on_ms_per_step", "ratio"):
            assert positive(c[k]), (key, k)
        assert c["ratio"] == pytest.approx(c["on_ms_per_step"] / c["off_ms_per_step"], rel=0.01)
        assert c["off_ms_per_step"] == out["background"][key]["ms_per_step"]
        assert c["on_ms_per_step"] == out["sublane"]["runs"][key]["ms_per_step"]
    s = out["scale"]
    for k in ("real_time_factor", "sim_time_s", "wall_s", "ms_per_step", "vehicles_controlled",
              "vehicles_background", "cores_used"):
        assert positive(s[k]), (k, s[k])
    assert s["steps"] == 300  # 30 s of T_r 0.1 with --quick
    assert any(ln.split()[:1] == [f"{s['real_time_factor']:.2f}x"] for ln in lines)


def test_bench_batch_quick_on_one_and_two_workers():
    lines, out = bench("batch", "--quick")
    assert out["runs"] == 4 and out["sim_duration_s"] > 0
    for w in (1, 2):
        m = out[f"workers_{w}"]
        assert m["workers"] == w and m["runs"] == 4 and m["ok"] == 4 and m["failed"] == 0
        assert positive(m["wall_s"]) and positive(m["run_wall_mean_s"])
        r = row(lines, str(w))
        assert r[:4] == [str(w), "4", "4", "0"]
    assert out["ratio"] == pytest.approx(out["workers_2"]["wall_s"] / out["workers_1"]["wall_s"],
                                         rel=0.01)
    assert any("2 workers / 1 worker" in ln for ln in lines)


def test_grid_case_builds_the_demand_and_measures_a_small_size(tmp_path):
    """The large case's network and demand (every third vehicle a cav, all departing at t = 0),
    and its measurement at a small size: the vehicles are in after the warm-up."""
    net, demand = grid.build(tmp_path, 6, 12)
    vehicles = ET.parse(demand).getroot().findall("vehicle")
    assert len(vehicles) == 18 and {v.get("depart") for v in vehicles} == {"0"}
    assert sum(v.get("type") == "cav" for v in vehicles) == 6
    m = grid.measure(6, 12, 2)
    assert (m["controlled_at_start"], m["background_at_start"], m["steps"]) == (6, 12, 2)
    assert m["controlled"] + m["handed_back"] == 6 and m["background"] >= 12
    assert positive(m["ms_per_step"]) and positive(m["max_rss_mb"]) and positive(m["rss_mb"])
    assert m["sumo_share"] + m["planning_share"] + m["bridge_share"] == pytest.approx(1, abs=0.01)
    # the floor: SUMO's step and the solves are parts of the step, so its factor is the higher
    assert positive(m["solver_ms_per_step"]) and positive(m["sumo_ms_per_step"])
    assert m["sumo_ms_per_step"] + m["solver_ms_per_step"] <= m["ms_per_step"]
    assert m["floor_real_time_factor"] >= m["real_time_factor"]


def test_bench_planner_quick_sets_the_solvers_side_by_side():
    lines, out = bench("planner", "--quick", "--repeats", "1")
    assert set(out) == {"osqp", "daqp"}
    for name in ("osqp", "daqp"):
        m = out[name]["platoon"]["N5"]
        assert m["not_solved"] == 0 and m["overlaps"] == 0 and m["replannings"] == 150
        assert positive(m["median_ms"]) and positive(m["solver_median_ms"])
        assert set(out[name]["centralized_vs_distributed"]) == {"platoon", "interacting"}
    # the exact solver holds the crossing's active rows to 1e-9 m
    assert out["daqp"]["interacting"]["crossing_N2"]["row_violation_max_m"] < 1e-9
    # every QP above was the solver's; the free optimum's table answers the platoon's without one
    assert out["osqp"]["platoon"]["N5"]["iterations_0_share"] == 0.0
    free = out["osqp"]["free_first"]
    assert set(free) == {"platoon N5", "interacting crossing_N2"}
    assert free["platoon N5"]["iterations_0_share"] > 0.5 and free["platoon N5"]["not_solved"] == 0
    assert any(ln.startswith("planner.free_first") for ln in lines)
    side = lines[lines.index(next(ln for ln in lines if ln.startswith("solvers side by side"))):
                 lines.index(next(ln for ln in lines if ln.startswith("planner.free_first")))]
    cells = row(side, "platoon")
    assert cells[1] == "N5" and float(cells[2]) == pytest.approx(out["osqp"]["platoon"]["N5"]
                                                                 ["median_ms"], abs=1e-3)
    assert float(cells[-1]) == pytest.approx(out["osqp"]["platoon"]["N5"]["median_ms"]
                                             / out["daqp"]["platoon"]["N5"]["median_ms"], abs=0.01)


def test_grid_case_prints_each_size_the_memory_line_and_the_floor():
    """Two small sizes, each in its own process, and the larger again with free_first off: a row
    each, the resident memory's straight line over the sizes, and the floor table whose factor
    is at least the measured one."""
    lines: list[str] = []
    out = grid.grid_case(lines.append, sizes=((6, 12), (9, 18)), steps=2)
    assert [m["controlled_at_start"] for m in out] == [6, 9, 9]
    assert [m["free_first"] for m in out] == [True, True, False]
    assert sum(ln.startswith("memory: resident") and "kB per vehicle" in ln for ln in lines) == 1
    floor = lines[lines.index(next(ln for ln in lines if ln.startswith("the floor"))) + 2:]
    assert len(floor) == 3 and floor[2].endswith("planner.free_first off")
    assert not floor[0].endswith("off") and not floor[1].endswith("off")
    for ln, m in zip(floor, out, strict=True):
        assert ln.split()[:2] == [str(m["controlled_at_start"]), str(m["background_at_start"])]
        assert float(ln.split()[4].rstrip("x")) >= float(ln.split()[5].rstrip("x"))
