"""The corpus (``sumo_cfs.scenarios.corpus``): every network loads and runs a short while under
cfs-dmpc with the real SUMO; every shipped folder carries its license and 300 s of demand; the
demand cut and the penetration draw are SUMO's departures, seeded."""

from __future__ import annotations

import gzip
import xml.etree.ElementTree as ET

import pytest
import yaml

from sumo_cfs import api
from sumo_cfs.bench.networks import SIM_KEYS, TRAFFIC
from sumo_cfs.scenarios import corpus
from sumo_cfs.scenarios.corpus_build import cut_demand, expand_flow

SECONDS = 10.0
PENETRATION = 0.3


def _departures(entry: corpus.Entry) -> list[float]:
    out = []
    for path in entry.routes:
        with (gzip.open(path) if path.suffix == ".gz" else open(path, "rb")) as f:
            out += [float(e.get("depart")) for e in ET.parse(f).getroot()
                    if e.tag in ("vehicle", "trip", "person")]
    return out


def test_the_corpus_has_at_least_twelve_shipped_networks():
    assert len(corpus.shipped()) >= 12
    assert corpus.names()[:5] == ("grid", "spider", "random", "motorway", "roundabout")


@pytest.mark.parametrize("name", corpus.shipped())
def test_a_shipped_network_has_its_license_and_300_s_of_demand(name):
    entry = corpus.load(name)
    meta = entry.meta
    assert meta["name"] == name and meta["source"] and meta["license"]
    attribution = (entry.folder / "ATTRIBUTION.md").read_text()
    assert meta["license"].split(" ")[0] in attribution
    if "OpenStreetMap" in meta["license"] or "OSM" in meta["description"]:
        assert "ODbL" in attribution
    departs = _departures(entry)
    assert min(departs) >= 0.0 and 290.0 <= max(departs) <= 300.0, (min(departs), max(departs))


@pytest.mark.parametrize("name", corpus.names())
def test_a_corpus_network_runs_under_cfs_dmpc(name, tmp_path):
    """Built at 30 %, 10 s with the bench's planner and sim keys: no exception, and only the
    drawn ``cav`` vehicles are taken over (at least one of them in the time)."""
    traffic = yaml.safe_load(TRAFFIC.read_text())
    base = {"planner": traffic["planner"], "sim": {k: traffic["sim"][k] for k in SIM_KEYS},
            "outputs": {"plans": False, "trajectories": "none"}}
    cfg = corpus.run_config(name, tmp_path / "scenario", PENETRATION, "cfs-dmpc", 0, SECONDS,
                            base)
    path = tmp_path / "run.yaml"
    path.write_text(yaml.safe_dump(cfg))
    res = api.run(path, out=tmp_path / "out")
    events = res.events
    taken = set(events.vehicle_id[events.kind == "taken_over"])
    drawn = set(corpus.build(name, tmp_path / "again", PENETRATION, 0, SECONDS).controlled)
    assert taken and taken <= drawn
    assert res.summary["sim_time_s"] == pytest.approx(SECONDS)


def test_the_penetration_draw_is_seeded_and_only_among_the_cars(tmp_path):
    a = corpus.build("rilsa1", tmp_path / "a", 0.3, seed=4)
    b = corpus.build("rilsa1", tmp_path / "b", 0.3, seed=4)
    c = corpus.build("rilsa1", tmp_path / "c", 0.3, seed=5)
    assert a.controlled == b.controlled != c.controlled
    with gzip.open(corpus.CORPUS / "rilsa1" / "demand.rou.xml.gz") as f:
        cars = [v for v in ET.parse(f).getroot() if v.get("type") == "PKW"]
    assert len(a.controlled) == round(0.3 * len(cars))
    assert set(a.controlled) <= {v.get("id") for v in cars}
    assert all(a.sizes[v] == (5.0, 1.8) for v in a.controlled)


def test_flows_expand_into_sumos_departures_and_the_cut_shifts_them(tmp_path):
    flow = ET.fromstring('<flow id="f" from="a" to="b" begin="0" end="100" number="4" '
                         'type="PKW" departLane="best"/>')
    trips = expand_flow(flow)
    assert [t.tag for t in trips] == ["trip"] * 4
    assert [float(t.get("depart")) for t in trips] == [0.0, 25.0, 50.0, 75.0]
    assert trips[1].get("id") == "f.1" and trips[1].get("departLane") == "best"
    assert "number" not in trips[0].attrib and "end" not in trips[0].attrib
    src = tmp_path / "src.rou.xml"
    src.write_text('<routes><vType id="t"/><flow id="g" route="r" begin="10" end="40" '
                   'period="10"><route edges="x y"/></flow>'
                   '<vehicle id="v" depart="55" route="r"/></routes>')
    root = ET.parse(cut_demand(src, tmp_path / "cut.rou.xml", 20.0, 50.0)).getroot()
    kept = [(e.tag, e.get("id"), e.get("depart")) for e in root if e.tag != "vType"]
    assert kept == [("vehicle", "g.1", "0.00"), ("vehicle", "g.2", "10.00")]
    assert root.find("vehicle/route").get("edges") == "x y"
