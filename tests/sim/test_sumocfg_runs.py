"""A user's sumocfg in real SUMO runs: its begin and end are the run's, its GUI-only options do not
stop it, vehicles still driving at the end are no trips, the throughput counts arrivals, a bus
serving its stops or a bicycle stays SUMO's, and ``run`` names the files SUMO writes elsewhere."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from sumo_cfs.cli import main
from sumo_cfs.scenarios.files import load, resolve_files
from sumo_cfs.scenarios.networks import sumo_binary
from sumo_cfs.sim.cosim import run

from ..scenarios import usercase
from ..scenarios.test_sumocfg_inputs import MULTIMODAL

BEGIN = 54000.0  # 15:00:00


def run_config(path: Path, out: Path) -> dict:
    cfg, net = load(path)
    sumocfg, routes = resolve_files(cfg, path)
    return run(cfg, net, out, sumocfg=sumocfg, route_files=routes).values


def test_the_sumocfgs_begin_and_end_are_the_runs(tmp_path):
    options = '<time><begin value="15:00:00"/><end value="15:00:12"/></time>'
    config = usercase.write(tmp_path, routes=usercase.demand(offset=BEGIN), options=options,
                            sim={})  # sim.duration unset: to the end
    out = tmp_path / "out"
    s = run_config(config, out)
    assert s["vehicles_controlled"] == 2 and s["begin_s"] == BEGIN and s["sim_time_s"] == 12.0
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    assert traj.time.min() == BEGIN and traj.time.max() == BEGIN + 12.0
    taken = pd.read_csv(out / "events.csv").query("kind == 'taken_over'")
    assert sorted(taken.time) == [BEGIN, BEGIN + 4.0]
    assert "--begin 54000.0" in (out / "sumo_command.txt").read_text()
    # sim.duration set: whichever comes first
    config.write_text(config.read_text().replace("sim:", "sim:\n  duration: 5.0", 1))
    assert run_config(config, tmp_path / "short")["sim_time_s"] == 5.0


def test_gui_only_options_are_dropped_from_a_copy_and_a_gzipped_demand_runs(tmp_path):
    options = ('<gui_only><gui-settings-file value="missing.view.xml"/><delay value="100"/>'
               '</gui_only>')
    config = usercase.write(tmp_path, gz=True, options=options)
    out = tmp_path / "out"
    s = run_config(config, out)
    assert s["vehicles_controlled"] == 2 and s["sim_time_s"] == 10.0
    assert "user.nogui.sumocfg" in (out / "sumo_command.txt").read_text()
    copy = (out / "user.nogui.sumocfg").read_text()
    assert all(o not in copy for o in ("<gui_only", "<gui-settings-file", "<delay"))
    assert str(tmp_path / "demand.rou.xml.gz") in copy  # the files named from the copy's folder


def test_vehicles_still_driving_at_the_end_are_no_trips(tmp_path):
    options = ('<output><tripinfo-output.write-unfinished value="true"/>'
               '<tripinfo-output.write-undeparted value="true"/></output>')
    config = usercase.write(tmp_path, options=options, sim={"duration": 8.0})
    out = tmp_path / "out"
    s = run_config(config, out)
    assert (out / "tripinfo.xml").read_text().count("<tripinfo ") == 3  # SUMO wrote all three
    assert s["vehicles_controlled"] == 2 and s["vehicles_arrived"] == 0
    assert s["vehicles_without_trip"] == 2 and s["trips"] == 0


GRID_ROUTES = """<routes>
    <vType id="av"/>
    <vType id="car"/>
{}</routes>
"""


def test_the_default_throughput_counts_arrivals_on_a_network_without_dead_ends(tmp_path):
    net = tmp_path / "grid.net.xml"  # netgenerate's defaults: every edge leads on
    subprocess.run([sumo_binary("netgenerate"), "--grid", "--grid.number", "2", "--grid.length",
                    "100", "-o", str(net)], check=True, capture_output=True)
    rows = "".join(f'    <vehicle id="{t}{i}" type="{t}" depart="{i * 2}" departSpeed="max">'
                   '<route edges="A0B0 B0B1"/></vehicle>\n'
                   for i in range(4) for t in ("av", "car"))
    config = usercase.write(tmp_path, routes=GRID_ROUTES.format(rows), sim={"duration": 40.0})
    (tmp_path / "user.sumocfg").write_text((tmp_path / "user.sumocfg").read_text().replace(
        str(usercase.bundled_net("intersection")), str(net)))
    cfg = yaml.safe_load(config.read_text())
    cfg["planner"]["kind"] = "sumo"
    config.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "out"
    s = run_config(config, out)
    arrived = s["trips"]
    assert arrived == 8 and s["count_edges"] == ""
    assert s["throughput_veh_h"] == pytest.approx(arrived * 3600 / s["sim_time_s"], rel=0.01)


def test_a_bus_with_stops_and_a_bicycle_stay_sumos(tmp_path):
    config = usercase.write(tmp_path, routes=usercase.demand(extra=MULTIMODAL),
                            controlled={"vtypes": ["av", "bus", "lorry"]}, sim={"duration": 12.0})
    out = tmp_path / "out"
    s = run_config(config, out)
    events = pd.read_csv(out / "events.csv", dtype={"vehicle_id": str}, keep_default_na=False)
    taken = set(events.vehicle_id[events.kind == "taken_over"])
    assert taken == {"av0", "av1", "lorry0"} and s["vehicles_controlled"] == 3
    skipped = events[events.kind == "not_taken_over"]
    assert list(skipped.vehicle_id) == ["bus0"] and "stops=1" in skipped.detail.iloc[0]
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    assert set(traj[traj.vehicle_id.isin(["bike0", "bus0"])].controlled) == {0}


def test_run_names_the_files_sumo_writes_outside_the_run_folder_and_where_tripinfo_goes(tmp_path):
    options = ('<output><fcd-output value="fcd.xml"/><tripinfo-output value="mine.xml"/>'
               '</output>')
    config = usercase.write(tmp_path, options=options, sim={"duration": 2.0})
    for k, verb in enumerate(("note: SUMO writes", "warning: SUMO overwrites")):
        res = CliRunner().invoke(main, ["run", str(config), "--out", str(tmp_path / f"out{k}")])
        assert res.exit_code == 0, res.output
        assert (f"sumo_cfs: {verb} {tmp_path / 'fcd.xml'} (sumocfg fcd-output), outside the run "
                "folder") in res.stderr.splitlines()
        assert ("sumo_cfs: note: the sumocfg's tripinfo-output mine.xml is not written: the run "
                "writes tripinfo.xml into the run folder instead") in res.stderr.splitlines()
        assert (tmp_path / "fcd.xml").stat().st_size > 0 and not (tmp_path / "mine.xml").exists()
        assert (tmp_path / f"out{k}" / "tripinfo.xml").exists()


def test_the_sumocfgs_output_prefix_leaves_the_runs_own_files_their_names(tmp_path):
    plain = run_config(usercase.write(tmp_path / "plain", sim={"duration": 40.0}),
                       tmp_path / "plain" / "out")
    options = '<output><output-prefix value="p_"/><fcd-output value="fcd.xml"/></output>'
    config = usercase.write(tmp_path, options=options, sim={"duration": 40.0})
    out = tmp_path / "out"
    s = run_config(config, out)
    assert (out / "tripinfo.xml").is_file() and not list(out.glob("p_*"))
    for key in ("vehicles_arrived", "vehicles_without_trip", "trips"):
        assert s[key] == plain[key], key
    assert s["vehicles_arrived"] == 1 and s["trips"] == 2
    assert (tmp_path / "p_fcd.xml").is_file() and not (tmp_path / "fcd.xml").exists()


def test_a_sumocfg_asking_for_random_seeds_still_runs_the_same_twice(tmp_path):
    flow = ('    <vType id="dev" speedDev="0.3"/>\n    <flow id="f" type="dev" route="south" '
            'begin="5" end="20" probability="0.5" departSpeed="max"/>\n')
    options = '<random_number><random value="true"/></random_number>'
    config = usercase.write(tmp_path, routes=usercase.demand(extra=flow), options=options,
                            sim={"duration": 20.0})
    runs = []
    for k in range(2):
        run_config(config, tmp_path / f"out{k}")
        runs.append((tmp_path / f"out{k}" / "trajectories.csv").read_bytes())
    assert runs[0] == runs[1] and b"f.3" in runs[0]


def test_the_api_runs_the_sumocfgs_window_and_names_the_outside_outputs(tmp_path, capsys):
    """``sumo_cfs.run`` takes its steps from the sumocfg's begin and end, as ``sumo_cfs run`` does,
    and prints the same notes on the files SUMO writes outside the run folder."""
    from sumo_cfs import api
    from sumo_cfs.config import ConfigError

    options = ('<time><begin value="15:00:00"/><end value="15:00:04"/></time>'
               '<output><fcd-output value="fcd.xml"/></output>')
    config = usercase.write(tmp_path, routes=usercase.demand(offset=BEGIN), options=options,
                            sim={})
    with pytest.raises(ConfigError, match="the 40 steps of the run from the sumocfg's begin 54000 s"):
        api.run(config, out=tmp_path / "out", steps=41)
    res = api.run(config, out=tmp_path / "out", steps=40)
    assert res.summary["begin_s"] == BEGIN and res.summary["sim_time_s"] == 4.0
    assert (f"sumo_cfs: note: SUMO writes {tmp_path / 'fcd.xml'} (sumocfg fcd-output), outside the "
            "run folder") in capsys.readouterr().err.splitlines()
