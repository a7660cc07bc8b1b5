"""The package's import graph: no loop between modules, and no import from a lower layer to a higher.

Every ``import`` statement counts, at module level, inside a function or under ``TYPE_CHECKING``:
a deferred import is still a dependency. The layers, lowest first (docs/index.md, "Layers"), are
:data:`LAYERS`; a module may import its own layer's modules and lower layers' only.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

LAYERS: tuple[frozenset[str], ...] = (
    frozenset({"bool_numbers", "interrupt", "yaml_input"}),  # foundations: import nothing of the package
    frozenset({"vehicle", "planning"}),  # the vehicle model and the planners, free of SUMO
    frozenset({"config", "config_base", "config_sim", "config_vehicles"}),  # the typed config,
    # which embeds the planner's parameters
    frozenset({"scenarios"}),  # networks, vehicles, routes and the files a config names
    frozenset({"results"}),  # what a run writes and measures; the loop writes through it
    frozenset({"sim"}),  # the co-simulation loop; its sim/sumo/ is the only code that talks to SUMO
    frozenset({"batch", "bench", "paper"}),  # sweeps, benchmarks, the paper's tables
    # the entry points; "" is the package
    frozenset({"api", "cli", "cli_bench", "cli_errors", "docs_config", "__main__", ""}),
)


def modules(package: Path) -> dict[str, Path]:
    """Every module of ``package`` by dotted name (a package by its ``__init__``)."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def import_graph(package: Path) -> dict[str, set[str]]:
    """Each module's imports of the package's own modules (``from p import m`` names module ``m``
    when ``p.m`` is one, else ``p``)."""
    mods = modules(package)
    top = package.name
    graph: dict[str, set[str]] = {}
    for name, path in mods.items():
        here = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    base = ".".join(here[: len(here) - node.level + 1] + ([base] if base else []))
                found.update(f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base
                             for a in node.names)
        graph[name] = {m for m in found if m in mods and m != name and m.split(".")[0] == top}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while comp[-1:] != [v]:
                comp.append(stack.pop())
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def layer(module: str, layers: tuple[frozenset[str], ...] = LAYERS) -> int:
    """The layer of a module: that of its first name below the package."""
    part = (module.split(".") + [""])[1]
    return next(i for i, group in enumerate(layers) if part in group)


def upward(graph: dict[str, set[str]], layers: tuple[frozenset[str], ...] = LAYERS) -> list[str]:
    return sorted(f"{a} -> {b}" for a, targets in graph.items() for b in targets
                  if layer(b, layers) > layer(a, layers))


def test_every_module_has_a_layer():
    for name in modules(ROOT / "sumo_cfs"):
        layer(name)


def test_no_import_loop():
    assert cycles(import_graph(ROOT / "sumo_cfs")) == []


def test_no_import_from_a_lower_layer_to_a_higher():
    assert upward(import_graph(ROOT / "sumo_cfs")) == []


def test_the_checks_see_a_loop_and_an_upward_import(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "low").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "low" / "__init__.py").write_text("")
    (pkg / "low" / "a.py").write_text("from .b import x\n")
    (pkg / "low" / "b.py").write_text("def f():\n    from pkg.low import a\n")
    (pkg / "high.py").write_text("from .low import a\n")
    (pkg / "low" / "c.py").write_text("from typing import TYPE_CHECKING\n"
                                      "if TYPE_CHECKING:\n    from ..high import y\n")
    graph = import_graph(pkg)
    assert cycles(graph) == [["pkg.low.a", "pkg.low.b"]]
    layers = (frozenset({"low"}), frozenset({"high", ""}))
    assert upward(graph, layers) == ["pkg.low.c -> pkg.high"]
