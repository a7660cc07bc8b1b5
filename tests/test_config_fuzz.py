"""Property: any mutation of a shipped config ends in ``validate`` either with ok (exit 0) or with
exit 2 and exactly one line naming the file and a key, never a traceback; the first config of each
shipped scenario that validates also runs 2 steps to a complete result, and a refused run leaves
nothing on disk.

Mutations (1-3 per example): a key dropped or added at any level, a value replaced by a wrong type,
0, a negative, NaN, +-inf or a huge number, a duplicated key, vehicles moved onto each other.
"""

import copy
import math
import re
import tempfile
from pathlib import Path

import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from sumo_cfs.cli import main
from sumo_cfs.config import ScenarioConfig

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {p.stem: yaml.safe_load(p.read_text()) for p in sorted((ROOT / "configs").glob("*.yaml"))}
SCENARIOS = {k: v for k, v in SCENARIOS.items() if "base" not in v}  # not the sweeps
BAD = [0, -1, -0.5, 1e12, -1e12, 1e308, math.nan, math.inf, -math.inf, 2**40, 3, 0.7, "abc", "",
       True, None, [], {}, [1, 2], {"x": 1}]
NEW_KEYS = ["extra", "x", "H", "T_r", "duration", "seed", "id", "vehicles", "sim", "r"]
TOP_KEYS = set(ScenarioConfig.model_fields)
RUN_ONCE: set[str] = set()  # scenarios whose first valid mutation was also run


def paths(node, prefix=()):
    """Every path below ``node``, as tuples of keys and indices."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        yield (*prefix, k)
        yield from paths(v, (*prefix, k))


def at(node, path):
    for part in path:
        node = node[part]
    return node


@st.composite
def mutated(draw):
    name = draw(st.sampled_from(sorted(SCENARIOS)))
    raw = yaml.safe_load(yaml.safe_dump(SCENARIOS[name]))
    tail = ""
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["drop", "add", "replace", "replace", "dup", "overlap"]))
        every = list(paths(raw))
        if kind == "drop" and every:
            path = draw(st.sampled_from(every))
            del at(raw, path[:-1])[path[-1]]
        elif kind == "add":
            holders = [()] + [p for p in every if isinstance(at(raw, p), dict | list)]
            holder = at(raw, draw(st.sampled_from(holders)))
            value = copy.deepcopy(draw(st.sampled_from(BAD)))
            if isinstance(holder, dict):
                holder[draw(st.sampled_from(NEW_KEYS))] = value
            else:
                holder.append(value)
        elif kind == "replace" and every:
            path = draw(st.sampled_from(every))
            at(raw, path[:-1])[path[-1]] = copy.deepcopy(draw(st.sampled_from(BAD)))
        elif kind == "dup":
            key = draw(st.sampled_from(sorted(raw)))
            tail += f"{key}: {draw(st.sampled_from(['1', '{}', '[]', '{T_r: 0.1, T_r: 0.2}']))}\n"
        elif kind == "overlap":
            cars = raw.get("vehicles")
            if isinstance(cars, list) and len(cars) > 1 and all(isinstance(c, dict) for c in cars[:2]):
                dy = draw(st.sampled_from([0.0, 0.5, 1.0]))
                cars[1].update(x=cars[0].get("x", 0), y=cars[0].get("y", 0) + dy)
    return name, yaml.safe_dump(raw, sort_keys=False) + tail, bool(tail)


def one_line_naming_a_key(res, cfg: Path, duplicate: bool) -> None:
    """Exit 2, one line: the file, then a key of the schema or of the file (or ``(top level)``)."""
    lines = res.stderr.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1, res.output
    m = re.match(rf"sumo_cfs: error: {re.escape(str(cfg))}( \(line \d+\))?: (\S+)", lines[0])
    assert m, lines[0]
    if not (duplicate or m.group(1)):  # a YAML-level error names the key of its line
        first = re.split(r"[.\[:]", m.group(2))[0]
        written = yaml.safe_load(cfg.read_text())
        assert first in TOP_KEYS | set(written) or m.group(2) == "(top", lines[0]


@settings(max_examples=200, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_a_mutated_config_is_ok_or_one_line(case):
    name, text, duplicate = case
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cfg = tmp / f"{name}.yaml"
        cfg.write_text(text)
        runner = CliRunner()
        res = runner.invoke(main, ["validate", str(cfg)])
        event(f"validate: exit {res.exit_code}")
        assert "Traceback" not in res.output, res.output
        assert res.exception is None or isinstance(res.exception, SystemExit), res.output
        if res.exit_code == 2:
            one_line_naming_a_key(res, cfg, duplicate)
        else:
            assert res.exit_code == 0 and ": ok (" in res.stdout, res.output
        if res.exit_code == 0 and name not in RUN_ONCE:
            RUN_ONCE.add(name)
            out = tmp / "out"
            ran = runner.invoke(main, ["run", str(cfg), "--out", str(out), "--quiet", "--steps", "2"])
            event(f"run: exit {ran.exit_code}")
            assert "Traceback" not in ran.output and ran.exit_code in (0, 2), ran.output
            if ran.exit_code == 0:
                assert (out / "summary.csv").is_file()
            else:
                one_line_naming_a_key(ran, cfg, duplicate)
                assert not out.exists()
        left = {p.name for p in tmp.iterdir()} - {cfg.name, "out"}
        assert not left and not Path(f"{tmp / 'out'}.partial").exists(), left
