"""The five foreign scenarios: built by SUMO's tools with SUMO's default lanes, the layouts the
issue names, randomTrips demand with 12 m trucks and a seeded cav share, deterministic."""

import xml.etree.ElementTree as ET

import pytest
import sumolib

from sumo_cfs.scenarios import foreign


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("foreign")
    return {n: foreign.build(n, root / n, penetration=0.5, end=120.0) for n in foreign.NAMES}


def net_of(sumocfg):
    return sumolib.net.readNet(str(sumocfg.with_suffix(".net.xml")))


def vehicles(sumocfg):
    return ET.parse(sumocfg.with_suffix(".rou.xml")).getroot().findall("vehicle")


def test_every_lane_has_sumos_default_width(built):
    for name, cfg in built.items():
        widths = {round(lane.getWidth(), 3) for e in net_of(cfg).getEdges() for lane in e.getLanes()}
        assert widths == {3.2}, (name, widths)


def test_the_layouts(built):
    assert len(net_of(built["grid"]).getTrafficLights()) == 9
    assert len(net_of(built["roundabout"]).getRoundabouts()) == 1
    mw = net_of(built["motorway"])
    assert [mw.getEdge(e).getLaneNumber() for e in ("main_in", "accel", "main_mid", "main_out")] \
        == [3, 4, 3, 2]
    assert not mw.getEdge("accel").getLane(0).getOutgoing()  # the acceleration lane ends
    assert mw.getEdge("ramp").getOutgoing()
    spider = net_of(built["spider"])
    assert len(spider.getNodes()) > 10 and len(net_of(built["random"]).getEdges()) > 20


def test_mixed_demand_with_trucks_and_a_seeded_cav_share(built):
    for name, cfg in built.items():
        vs = vehicles(cfg)
        types = [v.get("type") for v in vs]
        assert types.count("truck") >= 1 and types.count("car") >= 1, name
        assert types.count(foreign.CAV) == round(0.5 * len(vs)), name
        assert all(v.get("id").startswith("c") for v in vs if v.get("type") == foreign.CAV)
        departs = [float(v.get("depart")) for v in vs]
        assert departs == sorted(departs) and max(departs) < 120.0
    vtypes = {t.get("id"): t.attrib for t in ET.parse(built["grid"].with_suffix(".rou.xml"))
              .getroot().findall("vType")}
    assert vtypes["truck"]["length"] == "12.0"
    # cav and car are SUMO's default passenger car: nothing but the class is set
    assert vtypes[foreign.CAV] == {"id": foreign.CAV, "vClass": "passenger"}
    assert vtypes["car"] == {"id": "car", "vClass": "passenger"}
    routes = [v.find("route").get("edges").split()[0] for v in vehicles(built["motorway"])]
    ramp_share = routes.count("ramp") / len(routes)
    assert 0.08 < ramp_share < 0.3  # 400 of 2400 veh/h from the on-ramp


def test_the_same_arguments_give_the_same_files(built, tmp_path):
    again = foreign.build("random", tmp_path, penetration=0.5, end=120.0)
    assert again.with_suffix(".rou.xml").read_bytes() == built["random"].with_suffix(".rou.xml").read_bytes()
    edges = [(e.getID(), e.getShape()) for e in net_of(again).getEdges()]
    assert edges == [(e.getID(), e.getShape()) for e in net_of(built["random"]).getEdges()]
    other = foreign.write_demand("random", again.with_suffix(".net.xml"), tmp_path / "p20.rou.xml",
                                 0.2, end=120.0)[1]
    assert 0 < len(other) < sum(v.get("type") == foreign.CAV for v in vehicles(again))
