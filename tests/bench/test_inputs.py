"""``sumo_cfs bench inputs`` on a small file: the structure of what it prints (a row per file, the
JSON keys, the vehicles read), never timings."""

import json

from click.testing import CliRunner

from sumo_cfs.cli import main


def test_bench_inputs_reads_every_vehicle_of_the_plain_and_the_gzipped_file():
    res = CliRunner().invoke(main, ["bench", "inputs", "--size-mb", "0.5"])
    assert res.exit_code == 0, res.output + repr(res.exception)
    lines = res.stdout.strip().splitlines()
    out = json.loads(lines[-1])
    assert out["target_s_per_10mb"] == 2.0 and out["target_rss_growth_mb"] == 100.0
    plain, gz = out["routes.rou.xml"], out["routes.rou.xml.gz"]
    assert plain["vehicles"] == gz["vehicles"] > 3000 and plain["xml_mb"] == gz["xml_mb"] == 0.5
    assert gz["file_mb"] < plain["file_mb"]
    for m in (plain, gz):
        assert m["wall_s"] > 0 and m["s_per_10mb"] > 0 and m["rss_growth_mb"] >= 0
    assert [ln.split()[0] for ln in lines[2:4]] == ["routes.rou.xml", "routes.rou.xml.gz"]
