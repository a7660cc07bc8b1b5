"""The documentation: the mkdocs site builds strictly, the generated config reference is current,
every config key is described, and the README stays a short entry point with CI's commands."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import typing
from pathlib import Path

from pydantic import BaseModel

from sumo_cfs import docs_config
from sumo_cfs.config import ScenarioConfig

ROOT = Path(__file__).resolve().parents[1]


def test_mkdocs_builds_strictly(tmp_path):
    """Broken links, missing anchors and pages left out of the nav fail the build."""
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                          str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True,
                         env={**os.environ, "NO_MKDOCS_2_WARNING": "1"}, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    assert (tmp_path / "site" / "config" / "index.html").is_file()


def test_the_config_reference_is_current():
    """docs/config.md is what ``sumo_cfs config-docs`` prints now (regenerate it if this fails:
    ``python -m sumo_cfs config-docs > docs/config.md``)."""
    assert (ROOT / "docs" / "config.md").read_text() == docs_config.markdown()


def _models(model: type[BaseModel], seen: set) -> None:
    seen.add(model)
    for field in model.model_fields.values():
        for arg in [field.annotation, *typing.get_args(field.annotation)]:
            for inner in [arg, *typing.get_args(arg)]:
                if isinstance(inner, type) and issubclass(inner, BaseModel) and inner not in seen:
                    _models(inner, seen)


def test_every_config_key_has_a_description():
    seen: set = set()
    _models(ScenarioConfig, seen)
    missing = [f"{m.__name__}.{name}" for m in seen for name, f in m.model_fields.items()
               if not (f.description or "").strip()]
    assert len(seen) >= 10 and not missing, missing


def test_the_reference_lists_every_key_with_its_range():
    text = docs_config.markdown()
    assert "| `planner.H` | int | `20` | [3, 200] |" in text
    assert "| `sim.seed` | int | `0` | [0, 2147483647] |" in text
    assert "| `traffic.mix[].share` | number | required | (0, 1e6] |" in text
    assert "| `planner.sensing_radius` | number | unset | (0, 10000] |" in text


def test_the_readme_is_short_and_has_cis_commands():
    """CI (``.ci/run``) installs and tests with the README's two commands."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    block = re.search(r"```bash\n(.*?)```", text, flags=re.S).group(1)
    assert block.splitlines() == ['pip install -e ".[test]"', "pytest"]
    for link in re.findall(r"\]\((docs/[^)#]+)", text):
        assert (ROOT / link).is_file(), link


def test_the_cli_prints_the_reference():
    from click.testing import CliRunner

    from sumo_cfs.cli import main

    res = CliRunner().invoke(main, ["config-docs"])
    assert res.exit_code == 0 and res.output == docs_config.markdown()
