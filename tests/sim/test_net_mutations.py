"""A seeded property test: the network of ``tests/scenarios/nets.artefacts`` mutated the ways
real-world networks differ (``<request>`` rows dropped, lane shapes one point twice, other
junction types, other lane and lane-change permissions, ``length`` unlike the shape) either runs
a short co-simulation under ``planner: sumo`` and ``cfs-dmpc`` or ends in one line with exit
status 2."""

from __future__ import annotations

import random
import xml.etree.ElementTree as ET

import pytest
import yaml
from click.testing import CliRunner

from sumo_cfs.cli import main
from tests.scenarios import nets
from tests.sim.roads import route_file, write_sumocfg

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

CASES = 12
TYPES = ("unregulated", "internal", "zipper", "rail_crossing", "traffic_light_unregulated",
         "allway_stop", "priority_stop", "right_before_left", "left_before_right", "dead_end",
         "priority")
ALLOW = ("pedestrian", "bicycle", "bus", "passenger", "")
# vehicles placed to reach both junctions within the run's few seconds
DEMAND = route_file({"car": {"vClass": "passenger"}, "cav": {"vClass": "passenger"}},
                    {"c0": ("AB BC CD", "cav", 0, "best", 70), "c1": ("BC CS", "cav", 0, "best", 45),
                     "s0": ("NC CD", "car", 0, "best", 75), "c2": ("NC CS", "cav", 1, "best", 60)},
                    departSpeed="max")


def _mutate(root: ET.Element, rng: random.Random) -> list[str]:
    """Apply one to three random mutations to a net.xml tree; what was done, for the message."""
    done = []
    junctions = [j for j in root.iter("junction") if j.get("type") != "internal"]
    lanes = list(root.iter("lane"))
    normal = [e for e in root.iter("edge") if e.get("function") != "internal"]
    for kind in rng.sample(["rows", "degenerate", "type", "allow", "length", "change"],
                           rng.randint(1, 3)):
        if kind == "rows":
            j = rng.choice([j for j in junctions if j.find("request") is not None])
            for r in j.findall("request"):
                j.remove(r)
            if rng.random() < 0.5:  # SUMO refuses rows missing elsewhere: one line, exit 2
                j.set("type", "unregulated")
            done.append(f"no requests at {j.get('id')} ({j.get('type')})")
        elif kind == "degenerate":
            ln = rng.choice(lanes)
            p = ln.get("shape").split()[0]
            ln.set("shape", f"{p} {p}")
            done.append(f"{ln.get('id')} one point")
        elif kind == "type":
            j = rng.choice(junctions)
            j.set("type", rng.choice(TYPES))
            done.append(f"{j.get('id')} {j.get('type')}")
        elif kind == "allow":
            ln = rng.choice([ln for e in normal for ln in e.iter("lane")])
            ln.attrib.pop("disallow", None)
            ln.attrib.pop("allow", None)
            if (allow := rng.choice(ALLOW)):
                ln.set("allow", allow)
            done.append(f"{ln.get('id')} allow={allow or 'all'}")
        elif kind == "change":
            ln = rng.choice([ln for e in normal for ln in e.iter("lane")])
            side = rng.choice(("changeLeft", "changeRight"))
            ln.set(side, rng.choice(("bus", "", "passenger", "all")))
            done.append(f"{ln.get('id')} {side}={ln.get(side)!r}")
        else:
            e = rng.choice(normal)
            scale = rng.uniform(0.5, 1.6)
            for ln in e.iter("lane"):
                ln.set("length", f"{float(ln.get('length')) * scale:.2f}")
            done.append(f"{e.get('id')} length x{scale:.2f}")
    return done


def test_mutated_networks_run_or_end_in_one_line(tmp_path):
    base = ET.parse(nets.artefacts(tmp_path))
    (tmp_path / "demand.rou.xml").write_text(DEMAND)
    rng = random.Random(7)
    outcomes = []
    for case in range(CASES):
        root = ET.fromstring(ET.tostring(base.getroot()))
        done = _mutate(root, rng)
        net = tmp_path / f"m{case}.net.xml"
        ET.ElementTree(root).write(net, encoding="UTF-8", xml_declaration=True)
        write_sumocfg(tmp_path, f"m{case}", net.name)
        for planner in ("sumo", "cfs-dmpc"):
            config = tmp_path / f"m{case}_{planner}.yaml"
            config.write_text(yaml.safe_dump({
                "sumocfg": f"m{case}.sumocfg", "controlled": {"vtypes": ["cav"]},
                "planner": {"kind": planner}, "sim": {"duration": 5.0}}))
            result = CliRunner().invoke(main, ["run", str(config), "--out",
                                               str(tmp_path / f"out{case}_{planner}"), "--quiet"])
            what = f"case {case} ({'; '.join(done)}) under {planner}"
            assert result.exit_code in (0, 2), f"{what}: exit {result.exit_code}\n{result.output}"
            assert isinstance(result.exception, (SystemExit, type(None))), \
                f"{what}: {result.exception!r}"
            assert "Traceback" not in result.output, f"{what}:\n{result.output}"
            if result.exit_code == 2:
                errors = [ln for ln in result.stderr.splitlines() if ln.startswith("sumo_cfs:")]
                assert len(errors) == 1 and config.name in errors[0], f"{what}:\n{result.stderr}"
            outcomes.append(result.exit_code)
    assert 0 in outcomes  # the mutations leave most networks runnable
