"""``validate`` stops where SUMO would on a demand's vTypes: a vehicle naming a vType that no
demand file defines, and a vType defined twice (in one file or across the sumocfg's files); one
line naming the file, exit status 2. SUMO's own default types need no definition."""

from __future__ import annotations

import pytest
import yaml
from click.testing import CliRunner

from sumo_cfs.cli import main

from . import nets

pytestmark = pytest.mark.filterwarnings("ignore:Module 'rtree' not available")

CARS = ('<routes><vType id="cav"/><vehicle id="c0" type="{t}" depart="0"><route edges="AB BC CD"/>'
        '</vehicle><vehicle id="d0" depart="1"><route edges="AB BC CD"/></vehicle>'
        '<person id="p0" depart="0"><walk edges="AB BC"/></person></routes>')
MORE = '<routes><vType id="{t}" vClass="bus"/></routes>'


@pytest.mark.parametrize(("vtype", "more", "message"), [
    ("cav", "bus", None),
    ("DEFAULT_VEHTYPE", "bus", None),
    ("car", "bus", "cars.rou.xml: <vehicle id='c0'> names vType 'car', which no demand file "
                   "defines"),
    ("cav", "cav", "more.rou.xml: <vType id='cav'>: vType 'cav' is defined twice"),
])
def test_validate_checks_the_demands_vtypes(tmp_path, vtype, more, message):
    net = nets.artefacts(tmp_path)
    (tmp_path / "cars.rou.xml").write_text(CARS.format(t=vtype))
    (tmp_path / "more.rou.xml").write_text(MORE.format(t=more))
    (tmp_path / "s.sumocfg").write_text(
        f'<configuration><input><net-file value="{net.name}"/>'
        '<route-files value="cars.rou.xml,more.rou.xml"/></input></configuration>')
    config = tmp_path / "s.yaml"
    config.write_text(yaml.safe_dump({"sumocfg": "s.sumocfg", "controlled": {"ids": ["c0"]}}))
    result = CliRunner().invoke(main, ["validate", str(config)])
    if message is None:
        assert result.exit_code == 0, result.output
        return
    assert result.exit_code == 2 and isinstance(result.exception, (SystemExit, type(None)))
    lines = [ln for ln in result.stderr.splitlines() if ln.startswith("sumo_cfs:")]
    assert len(lines) == 1 and message in lines[0], result.stderr
