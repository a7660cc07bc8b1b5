"""``validate`` on a user's sumocfg finds what SUMO would stop on (options it does not know, times it
refuses, broken or special route files), accepts what SUMO accepts (gzipped files, multimodal
demand) and names every file SUMO would write outside the run folder. No SUMO run here."""

from __future__ import annotations

import gzip
import os
import tracemalloc
from pathlib import Path

import pytest
from click.testing import CliRunner

from sumo_cfs.cli import main
from sumo_cfs.scenarios.demand import read_demand
from sumo_cfs.scenarios.networks import bundled_net
from sumo_cfs.scenarios.routes import read_net
from sumo_cfs.scenarios.sumocfg import option_table, parse_time

from . import usercase


def validate(config: Path):
    return CliRunner().invoke(main, ["validate", str(config)])


def refused(res, config: Path, expected: str) -> None:
    lines = res.stderr.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert lines[0].startswith(f"sumo_cfs: error: {config}: ") and expected in lines[0], lines[0]


def test_gzipped_route_files_are_read(tmp_path):
    config = usercase.write(tmp_path, gz=True)
    res = validate(config)
    assert res.exit_code == 0, res.output
    broken = usercase.write(tmp_path / "broken", gz=True, routes="<routes><vehicle id='a'")
    refused(validate(broken), broken, "demand.rou.xml.gz is not valid XML")


@pytest.mark.parametrize("text, seconds", [("54000", 54000.0), ("54000.5", 54000.5),
                                           ("15:00:00", 54000.0), ("1:15:00:00", 140400.0)])
def test_sumo_times(text, seconds):
    assert parse_time(text) == seconds


@pytest.mark.parametrize("options, expected", [
    ('<time><begin value="15:00"/></time>', "begin '15:00' is not a SUMO time"),
    ('<time><begin value="100"/><end value="50"/></time>', "end '50' is not after begin '100'"),
    ('<gui_only><osg-view value="true"/></gui_only>', "option 'osg-view' is not known to the "
                                                      "installed SUMO"),
    ('<processing><frobnicate value="1"/></processing>', "option 'frobnicate' is not known"),
])
def test_what_sumo_refuses_in_the_sumocfg_is_refused_by_validate(tmp_path, options, expected):
    config = usercase.write(tmp_path, options=options)
    refused(validate(config), config, f"sumocfg: user.sumocfg: {expected}")


def test_an_end_too_far_is_refused_unless_sim_duration_ends_the_run_first(tmp_path):
    config = usercase.write(tmp_path, options='<time><end value="1e9"/></time>', sim={})
    refused(validate(config), config, "sumocfg: user.sumocfg: end '1e9' makes 1e+10 steps of T_r = "
                                      "0.1 s, more than 1e+07 (set sim.duration)")
    bounded = usercase.write(tmp_path / "bounded", options='<time><end value="1e9"/></time>')
    assert validate(bounded).exit_code == 0


def test_gui_only_options_are_known_from_the_installed_sumo_and_dropped_with_a_warning(tmp_path):
    table = option_table()
    assert all(table.gui_only(o) for o in ("gui-settings-file", "start", "quit-on-end", "delay",
                                           "window-size", "breakpoints", "demo", "game"))
    assert not table.gui_only("begin") and table.canonical("tripinfo") == "tripinfo-output"
    config = usercase.write(tmp_path, options='<gui_only><delay value="100"/>'
                                              '<window-size value="800,600"/></gui_only>')
    res = validate(config)
    assert res.exit_code == 0, res.output
    warned = [line for line in res.stderr.splitlines() if "GUI-only" in line]
    assert len(warned) == 2 and all(w.startswith("sumo_cfs: warning: ") for w in warned)
    assert "'delay' is dropped" in warned[0] and "'window-size'" in warned[1]


@pytest.mark.parametrize("special", ["fifo", "folder", "device"])
def test_a_route_file_that_is_not_a_regular_file_is_named_so(tmp_path, special):
    config = usercase.write(tmp_path)
    target = tmp_path / "special.rou.xml"
    if special == "fifo":
        os.mkfifo(target)
    elif special == "folder":
        target.mkdir()
    else:
        target = Path("/dev/zero")
    cfg = config.read_text() + f"route_files: [{target}]\n"
    config.write_text(cfg)
    res = validate(config)
    refused(res, config, f"{target} is not a regular file")


def test_outputs_outside_the_run_folder_are_listed_and_an_existing_one_warned(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "fcd.xml").write_text("old")
    additional = """<additional>
    <edgeData id="ed" file="elsewhere/edges.xml" period="60"/>
    <e1Detector id="loop" lane="S2C_0" pos="10" period="60" file="loops.xml"/>
    <laneData id="ld" file="/dev/null"/>
</additional>"""
    options = ('<output><fcd-output value="elsewhere/fcd.xml"/><summary-output value="sum.xml"/>'
               '<tripinfo-output value="mine.xml"/></output><report><log value="log.txt"/></report>')
    config = usercase.write(tmp_path, options=options, additional=additional)
    res = validate(config)
    assert res.exit_code == 0, res.output
    lines = res.stderr.splitlines()
    expected = {f"warning: SUMO overwrites {elsewhere / 'fcd.xml'} (sumocfg fcd-output)",
                f"note: SUMO writes {tmp_path / 'sum.xml'} (sumocfg summary-output)",
                f"note: SUMO writes {tmp_path / 'log.txt'} (sumocfg log)",
                f"note: SUMO writes {elsewhere / 'edges.xml'} (<edgeData id='ed'> in extra.add.xml)",
                f"note: SUMO writes {tmp_path / 'loops.xml'} (<e1Detector id='loop'> in "
                "extra.add.xml)",
                "warning: SUMO overwrites /dev/null (<laneData id='ld'> in extra.add.xml)"}
    for text in expected:
        assert any(line.startswith(f"sumo_cfs: {text}") for line in lines), (text, lines)
    assert any("tripinfo-output mine.xml is not written: the run writes tripinfo.xml into the run "
               "folder" in line for line in lines)
    assert len(lines) == len(expected) + 1


@pytest.mark.parametrize("options, additional, expected", [
    ('<output><fcd-output value="nodir/fcd.xml"/></output>', None,
     "sumocfg (fcd-output): SUMO cannot write {d}/nodir/fcd.xml: its folder {d}/nodir does not exist"),
    ("", '<additional><edgeData id="ed" file="nodir/e.xml"/></additional>',
     "sumocfg (<edgeData id='ed'> in extra.add.xml): SUMO cannot write {d}/nodir/e.xml: its folder "
     "{d}/nodir does not exist"),
    ('<output><summary-output value="."/></output>', None,
     "sumocfg (summary-output): SUMO cannot write {d}: {d} is a folder"),
])
def test_an_output_sumo_cannot_create_is_refused(tmp_path, options, additional, expected):
    config = usercase.write(tmp_path, options=options, additional=additional)
    refused(validate(config), config, expected.format(d=tmp_path))


def test_standard_streams_and_sockets_are_no_output_files(tmp_path):
    config = usercase.write(tmp_path, options='<report><log value="stdout"/><error-log '
                                              'value="stderr"/></report><output><fcd-output '
                                              'value="localhost:9000"/></output>')
    res = validate(config)
    assert res.exit_code == 0 and res.stderr == "", res.output


MULTIMODAL = """    <vType id="bike" vClass="bicycle"/>
    <vType id="bus" vClass="bus"/>
    <vType id="lorry" vClass="trailer" length="16"/>
    <person id="p0" depart="4"><walk edges="S2C C2N"/></person>
    <personFlow id="pf" begin="4" end="20" number="3"><walk edges="N2C C2S"/></personFlow>
    <container id="k0" depart="4"><transport from="S2C" to="C2N"/></container>
    <vehicle id="bike0" type="bike" route="north" depart="4.5"/>
    <vehicle id="bus0" type="bus" route="south" depart="5"><stop lane="C2S_0" duration="5"/></vehicle>
    <vehicle id="lorry0" type="lorry" route="south" depart="7"/>
"""


def test_multimodal_demand_is_background_and_a_selection_of_only_bicycles_is_refused(tmp_path):
    config = usercase.write(tmp_path, routes=usercase.demand(extra=MULTIMODAL))
    res = validate(config)
    assert res.exit_code == 0, res.output
    bikes = usercase.write(tmp_path / "bikes", routes=usercase.demand(extra=MULTIMODAL),
                           controlled={"vtypes": ["bike"]})
    refused(validate(bikes), bikes, "controlled: selects only vehicles the planners do not drive "
                                    "(vType 'bike' has vClass bicycle")


def big_routes(vehicles: int) -> str:
    """The usercase demand and ``vehicles`` more with inline routes, as duarouter writes them."""
    return usercase.demand(extra="".join(
        f'    <vehicle id="v{i}" type="av" depart="{i * 0.5:.2f}" departSpeed="10">'
        '<route edges="S2C C2N"/></vehicle>\n' for i in range(vehicles)))


@pytest.mark.parametrize("gz", [False, True])
def test_validate_reads_a_large_demand_file_in_bounded_memory(tmp_path, gz):
    config = usercase.write(tmp_path, routes=big_routes(60_000), gz=gz)  # 6 MB of XML
    validate(config)  # the option table and the network's caches, read once per process
    tracemalloc.start()
    try:
        res = validate(config)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert res.exit_code == 0, res.output
    # the whole tree takes about 80 MB; streamed, memory is that of one vehicle and the counts
    assert peak < 5e6, peak


def test_the_demand_check_counts_every_departure_of_a_streamed_file(tmp_path):
    path = tmp_path / "big.rou.xml.gz"
    path.write_bytes(gzip.compress(big_routes(20_000).encode()))
    net = read_net(bundled_net("intersection"))
    demand = read_demand([("route_files[0]", path)], net, "intersection.net.xml")
    assert demand.count == 20_003 and demand.groups[("av", "S2C")] == [20_000, 0]
    assert demand.routes == {"north": ("S2C",), "south": ("N2C",)}
