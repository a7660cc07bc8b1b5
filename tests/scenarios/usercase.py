"""A small user scenario on the bundled intersection, written the way users write theirs: a
``.sumocfg`` with its own options, route files (plain or gzipped) and additional files, and the
config that takes its ``av`` vehicles over."""

from __future__ import annotations

import gzip
from pathlib import Path

import yaml

from sumo_cfs.scenarios.networks import bundled_net


def demand(offset: float = 0.0, extra: str = "") -> str:
    """Two ``av`` northbound and one car southbound, departing from ``offset`` [s] on."""
    return f"""<routes>
    <vType id="car" length="4.5" width="1.8" maxSpeed="15"/>
    <vType id="av" length="3.8" width="2.0" maxSpeed="15"/>
    <route id="north" edges="S2C C2N"/>
    <route id="south" edges="N2C C2S"/>
    <vehicle id="av0" type="av" route="north" depart="{offset}" departSpeed="10" departPos="20"/>
    <vehicle id="car0" type="car" route="south" depart="{offset + 2}" departSpeed="10"/>
    <vehicle id="av1" type="av" route="north" depart="{offset + 4}" departSpeed="10"/>
{extra}</routes>
"""


def write(folder: Path, *, routes: str | None = None, gz: bool = False, options: str = "",
          additional: str | None = None, sim: dict | None = None,
          controlled: dict | None = None) -> Path:
    """The scenario into ``folder``; ``options``: more XML inside the sumocfg's root. Returns the
    config's path."""
    folder.mkdir(parents=True, exist_ok=True)
    text = (routes if routes is not None else demand()).encode()
    name = "demand.rou.xml.gz" if gz else "demand.rou.xml"
    (folder / name).write_bytes(gzip.compress(text) if gz else text)
    inputs = f'<net-file value="{bundled_net("intersection")}"/><route-files value="{name}"/>'
    if additional is not None:
        (folder / "extra.add.xml").write_text(additional)
        inputs += '<additional-files value="extra.add.xml"/>'
    (folder / "user.sumocfg").write_text(f"<configuration><input>{inputs}</input>{options}"
                                         "</configuration>")
    cfg = {"sumocfg": "user.sumocfg", "planner": {"H": 10, "T_s": 0.1, "r": 2.5},
           "sim": {"T_r": 0.1, "tracking": "ideal", "road_bounds": False, "lane_keeping": True,
                   **({"duration": 10.0} if sim is None else sim)},
           "controlled": controlled or {"vtypes": ["av"], "v_des": 10.0},
           "outputs": {"plans": False}}
    path = folder / "user.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path
