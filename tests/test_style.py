"""The code base stays ruff clean and free of lab-notebook references."""

import ast
import io
import re
import shutil
import subprocess
import sys
import tokenize
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_clean():
    ruff = shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    out = subprocess.run([ruff, "check", "sumo_cfs", "tests"], cwd=ROOT, capture_output=True,
                         text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_planning_core_imports_nothing_from_sumo():
    for path in (ROOT / "sumo_cfs" / "planning").rglob("*.py"):
        text = path.read_text()
        for name in ("libsumo", "traci", "sumolib", "sumo_cfs.sim", "from ..sim"):
            assert f"import {name}" not in text and f"from {name}" not in text, (path, name)


# Words that belong in a lab notebook, not in the repository: numbered work periods, issue
# numbers, paths on a developer's machine, commit hashes in prose.
NOTEBOOK = re.compile(r"(?i)\bsession[\s-]+\d|\bsessions?\s+\d|\bissues?\s*#?\s*\d|\bissue-\d|/wor[k]/")
PROSE_ONLY = re.compile(r"/tm[p]/|(?<![\w./-])(?!0[bx])(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b")
SKIP_DIRS = {".git", "__pycache__", ".pytest_cache", ".ruff_cache", ".hypothesis", "build", "dist",
             ".venv", ".ci-venv", "site", "results"}


def _files() -> list[Path]:
    """Every text file of the repository (what git would commit: caches and outputs left out)."""
    out = []
    for path in ROOT.rglob("*"):
        rel = path.relative_to(ROOT).parts
        if not path.is_file() or rel[0] == ".git" \
                or any(p in SKIP_DIRS or p.endswith(".egg-info") for p in rel[:-1]):
            continue
        data = path.read_bytes()
        if b"\0" not in data:
            out.append(path)
    return out


def _prose(path: Path, text: str) -> str:
    """The prose of a file: all of a Markdown file, a Python file's comments and docstrings,
    the comments of YAML, TOML, shell and XML files; code and data are left out (a hex digest or
    a path a test passes on purpose is data)."""
    if path.suffix == ".md":
        return text
    if path.suffix == ".py":
        parts = []
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type == tokenize.COMMENT:
                parts.append(tok.string)
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) \
                    and isinstance(node.value.value, str):
                parts.append(node.value.value)
        return "\n".join(parts)
    if path.suffix in (".xml", ".sumocfg"):
        return "\n".join(re.findall(r"<!--(.*?)-->", text, flags=re.S))
    return "\n".join(line.split("#", 1)[1] for line in text.splitlines() if "#" in line)


def notebook_words(path: Path) -> list[str]:
    """The lab-notebook references in ``path`` (its relative name and the offending text)."""
    text = path.read_text(errors="replace")
    hits = [m.group(0) for m in NOTEBOOK.finditer(text)]
    hits += [m.group(0) for m in PROSE_ONLY.finditer(_prose(path, text))]
    return [f"{path.relative_to(ROOT)}: {h!r}" for h in hits]


def test_no_lab_notebook_references():
    files = _files()
    assert len(files) > 100
    assert [hit for path in files for hit in notebook_words(path)] == []


def test_the_notebook_check_finds_each_kind(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    cases = {"a.md": "measured in sess" + "ion 8", "b.py": "x = 1  # see iss" + "ue 11\n",
             "c.yaml": "a: 1  # from /wo" + "rk/dbg/probe.py\n", "d.md": "on c" + "c65d5c",
             "e.py": '"""Written to /t' + 'mp/x."""\n', "f.xml": "<!-- fixed in iss" + "ue #5 -->"}
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        assert notebook_words(tmp_path / name), name
    clean = {"g.py": 'DIGEST = "f43a45bd6c7f104a"\nBAD = "/t' + 'mp/victim"\n',
             "h.md": "mode 0b011111, a SumoSession, 1e6 steps, sessions of SUMO"}
    for name, text in clean.items():
        (tmp_path / name).write_text(text)
        assert notebook_words(tmp_path / name) == [], name


SUMO_MODULES = {"libsumo", "traci"}
SUMO_DOMAINS = {"vehicle", "simulation", "trafficlight", "lane", "route", "vehicletype", "edge",
                "junction", "person", "gui"}


def raw_sumo_uses(path: Path) -> list[str]:
    """Where ``path`` reaches SUMO past a session: an import of libsumo or traci, a session's
    ``.api``, or a call into one of the API's domains (``x.vehicle.getLeader(...)``)."""
    hits = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            hits += [n for n in names if n.split(".")[0] in SUMO_MODULES]
        elif isinstance(node, ast.Attribute):
            if node.attr == "api" and not (isinstance(node.value, ast.Name) and node.value.id == "pd"):
                hits.append(f"line {node.lineno}: .api")
            elif isinstance(node.value, ast.Attribute) and node.value.attr in SUMO_DOMAINS \
                    and re.match(r"[a-z]+[A-Z]", node.attr):
                hits.append(f"line {node.lineno}: .{node.value.attr}.{node.attr}")
    return hits


def test_only_the_sumo_adapter_touches_libsumo_traci_or_the_raw_api():
    """libsumo, traci and their API are reached in ``sim/sumo/`` only; the readers and the loop
    ask a :class:`~sumo_cfs.sim.sumo.session.SumoSession`."""
    adapter = ROOT / "sumo_cfs" / "sim" / "sumo"
    found = {str(p.relative_to(ROOT)): hits for p in sorted((ROOT / "sumo_cfs").rglob("*.py"))
             if adapter not in p.parents and (hits := raw_sumo_uses(p))}
    assert found == {}
    assert raw_sumo_uses(adapter / "session.py")  # the check sees the adapter's own calls


def test_the_raw_sumo_check_finds_each_kind(tmp_path):
    cases = {"a.py": "import traci\n", "b.py": "from libsumo import vehicle\n",
             "c.py": "def f(sumo):\n    return sumo.api\n",
             "d.py": "def f(self, vid):\n    return self.conn.vehicle.getLeader(vid, 50.0)\n"}
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        assert raw_sumo_uses(tmp_path / name), name
    (tmp_path / "e.py").write_text("def f(sumo, pd, s):\n    return sumo.leader('a', 5.0), pd.api.types\n")
    assert raw_sumo_uses(tmp_path / "e.py") == []
