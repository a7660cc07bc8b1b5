"""The config reference (docs/config.md), generated from the config models.

Every key of :class:`~sumo_cfs.config.ScenarioConfig` and of the models under it, with its type,
default, allowed range and the field's own description, so the reference cannot drift from the
code (``python -m sumo_cfs config-docs > docs/config.md``; a test checks the file is current).
"""

from __future__ import annotations

import re
import types
import typing
from typing import Any, Literal

from annotated_types import Ge, Gt, Le, Lt
from pydantic import BaseModel
from pydantic.fields import FieldInfo
from pydantic_core import PydanticUndefined

from .config import ScenarioConfig

HEADER = """# Configuration reference

Generated from the config models (`sumo_cfs/config.py`) by `python -m sumo_cfs config-docs >
docs/config.md`; do not edit by hand. A config is YAML; unknown and repeated keys are errors. Units
are m, s, m/s and rad unless a description says otherwise. Every number must be finite and within
its range: `(a, b]` excludes `a`, `[a, b]` includes it. *unset* means the key is absent (or
`null`): the description says what applies then. Any key can be set on the command line,
`sumo_cfs run CONFIG --set planner.H=30`, also inside a list by its index (`--set vehicles.0.x=5`).
"""


def _parts(annotation: Any) -> tuple[Any, list[Any], bool]:
    """The annotation's base type, its constraint metadata and whether it may be unset (None)."""
    optional = False
    meta: list[Any] = []
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        optional = len(args) < len(typing.get_args(annotation))
        annotation = args[0] if len(args) == 1 else annotation
    if typing.get_origin(annotation) is typing.Annotated:
        annotation, *extra = typing.get_args(annotation)
        for item in extra:
            meta.extend(item.metadata if isinstance(item, FieldInfo) else [item])
    return annotation, meta, optional


def _type_name(annotation: Any) -> str:
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is Literal:
        return " \\| ".join(f"`{a}`" for a in args)
    if origin is list:
        return f"list of {_type_name(_parts(args[0])[0])}"
    if origin is tuple:
        return f"({', '.join(_type_name(_parts(a)[0]) for a in args)})"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "mapping"
    return {bool: "bool", int: "int", float: "number", str: "string"}.get(annotation, str(annotation))


def _number(x: float) -> str:
    """``x`` as the docs write it: ``0.001``, ``1e6`` for a power of ten, whole numbers in full."""
    if abs(x) < 1e6 or x != int(x):
        return f"{x:g}"
    digits = str(abs(int(x)))
    return f"{'-' if x < 0 else ''}1e{len(digits) - 1}" if digits.rstrip("0") == "1" else str(int(x))


def _range(meta: list[Any]) -> str:
    """``(lo, hi]``-style text of the Gt/Ge/Lt/Le constraints, or an empty string."""
    lo = hi = None
    for m in meta:
        if isinstance(m, Gt):
            lo = f"({_number(m.gt)}"
        elif isinstance(m, Ge):
            lo = f"[{_number(m.ge)}"
        elif isinstance(m, Lt):
            hi = f"{_number(m.lt)})"
        elif isinstance(m, Le):
            hi = f"{_number(m.le)}]"
    if lo is None and hi is None:
        return ""
    return f"{lo or '(-inf'}, {hi or 'inf)'}"


def _constraint(annotation: Any, meta: list[Any]) -> str:
    own = _range(meta)
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin in (list, tuple):
        inner = {_range(_parts(a)[1]) for a in args} - {""}
        return own or (f"each {inner.pop()}" if len(inner) == 1 else "")
    return own


def _value(value: Any) -> str:
    if isinstance(value, BaseModel):
        fields = value.model_dump(exclude_defaults=True)
        return "{" + ", ".join(f"{k}: {_value(v)}" for k, v in fields.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return _number(value)
    return str(value)


def _default(field: FieldInfo, optional: bool) -> str:
    if field.is_required():
        return "required"
    value = field.get_default(call_default_factory=True)
    if value is PydanticUndefined or (value is None and optional):
        return "unset"
    if isinstance(value, BaseModel):
        return ""
    return f"`{_value(value)}`"


def _model(annotation: Any) -> type[BaseModel] | None:
    """The config model a field holds (itself, in a list, or unset), if any."""
    annotation, _, _ = _parts(annotation)
    if typing.get_origin(annotation) is list:
        annotation = _parts(typing.get_args(annotation)[0])[0]
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    return None


def _plain(docstring: str) -> str:
    """A class docstring as one Markdown paragraph (reST roles and double backticks made plain)."""
    text = " ".join(docstring.split())
    text = re.sub(r":\w+:`~?(?:[\w.]+\.)?(\w+)`", r"`\1`", text)
    return text.replace("``", "`")


def sections(model: type[BaseModel] = ScenarioConfig, prefix: str = "") -> list[tuple[str, str, list[str]]]:
    """(title, the model's docstring, table rows) for ``model`` and every model under it."""
    rows, nested = [], []
    for name, field in model.model_fields.items():
        annotation, meta, optional = _parts(field.annotation)
        meta = [*field.metadata, *meta]
        key = f"{prefix}{name}"
        sub = _model(field.annotation)
        is_list = typing.get_origin(annotation) is list
        if sub is not None:
            nested.append((f"{key}[]" if is_list else key, sub))
        desc = (field.description or "").replace("\n", " ").replace("|", "\\|")
        rows.append(f"| `{key}` | {_type_name(annotation)} | {_default(field, optional)} | "
                    f"{_constraint(annotation, meta)} | {desc} |")
    doc = _plain(model.__doc__ or "") if model.__doc__ != BaseModel.__doc__ else ""
    out = [(prefix.rstrip(".") or "Top level", doc, rows)]
    for key, sub in nested:
        out.extend(sections(sub, f"{key}."))
    return out


def markdown() -> str:
    """The whole of docs/config.md."""
    parts = [HEADER]
    for title, doc, rows in sections():
        parts.append(f"\n## `{title}`\n" if title != "Top level" else f"\n## {title}\n")
        if doc:
            parts.append(f"\n{doc}\n")
        parts.append("\n| key | type | default | range | description |\n|---|---|---|---|---|\n")
        parts.append("\n".join(rows) + "\n")
    return "".join(parts)
