"""netconvert's plain-XML input (``.nod.xml``, ``.edg.xml``, ``.con.xml``) written from tables, so
that every network built from plain XML, in the package and in the tests, states only its data."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any
from xml.sax.saxutils import quoteattr

__all__ = ["PlainNet", "element", "root", "row"]

Attrs = Mapping[str, Any]
NODE_FIELDS = ("x", "y", "type")
EDGE_FIELDS = ("from", "to", "numLanes", "speed", "priority")


def _text(value: Any) -> str:
    """An attribute's value as written by hand: a whole float without its ``.0``."""
    return str(int(value)) if isinstance(value, float) and value.is_integer() else str(value)


def element(tag: str, attrs: Attrs, children: Iterable[str] = (), indent: str = "    ") -> str:
    """``<tag a="v" .../>`` on one line, or with the ``children`` (elements' texts) inside, indented."""
    head = f"<{tag}" + "".join(f" {k}={quoteattr(_text(v))}" for k, v in attrs.items())
    inner = [f"{indent}{line}" for child in children for line in child.splitlines()]
    return "\n".join([f"{head}>", *inner, f"</{tag}>"]) if inner else f"{head}/>"


def row(fields: tuple[str, ...], values: tuple[Any, ...]) -> dict[str, Any]:
    """A table row as attributes: the leading values named by ``fields``, a mapping last adds more."""
    extra = values[-1] if values and isinstance(values[-1], Mapping) else None
    plain = values[:-1] if extra is not None else values
    if len(plain) > len(fields):
        raise ValueError(f"{values!r}: at most {len(fields)} values ({', '.join(fields)})")
    return dict(zip(fields, plain, strict=False)) | dict(extra or {})


def root(tag: str, children: Iterable[str]) -> str:
    """A file's text: the root element ``tag`` holding ``children``, ending in a newline."""
    return element(tag, {}, children) + "\n"


@dataclass(frozen=True)
class PlainNet:
    """A network as tables: ``nodes`` id -> ``(x, y[, type])``; ``edges`` id -> ``(from, to,
    numLanes[, speed[, priority]])``; ``connections`` ``(from, to)`` -> {fromLane: toLane};
    ``lanes`` edge id -> {index: attributes}. A node or edge row may end in a mapping of further
    attributes (``shape``, ``length``, ``allow``, ...)."""

    nodes: Mapping[str, tuple[Any, ...]]
    edges: Mapping[str, tuple[Any, ...]]
    connections: Mapping[tuple[str, str], Mapping[int, int]] = field(default_factory=dict)
    lanes: Mapping[str, Mapping[int, Attrs]] = field(default_factory=dict)

    def nod(self) -> str:
        """The node file's text."""
        return root("nodes", [element("node", {"id": k} | row(NODE_FIELDS, v))
                              for k, v in self.nodes.items()])

    def edg(self) -> str:
        """The edge file's text, each edge's lane attributes inside it."""
        return root("edges", [element("edge", {"id": k} | row(EDGE_FIELDS, v),
                                      [element("lane", {"index": i} | dict(a))
                                       for i, a in self.lanes.get(k, {}).items()])
                              for k, v in self.edges.items()])

    def con(self) -> str:
        """The connections' text, ``""`` without any (netconvert then guesses them all)."""
        return root("connections", [
            element("connection", {"from": a, "to": b, "fromLane": i, "toLane": j})
            for (a, b), lanes in self.connections.items() for i, j in lanes.items()
        ]) if self.connections else ""

    def texts(self) -> tuple[str, str, str]:
        """The node, edge and connection files' texts, as :func:`~.foreign.netconvert` takes them."""
        return self.nod(), self.edg(), self.con()
