"""Reading a YAML input file (a config, a sweep) and reporting its problems in one line.

A repeated key in any mapping is an error; a pydantic validation error becomes one line naming the
file and the first key at fault; ``--set`` overrides are applied to the raw mapping by dotted key.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError


class ConfigError(Exception):
    """A configuration problem, as one line naming the file and the key."""


class AtKeyError(ValueError):
    """A cross-field check's failure, naming the key (relative to the model) that it is about."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(message)
        self.key = key



def _key(loc: tuple) -> str:
    out = ""
    for part in loc:
        part = int(part) if isinstance(part, str) and part.isdigit() else part
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _message(err: dict) -> str:
    kind, msg = err["type"], err["msg"]
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "required key is missing"
    return msg.removeprefix("Value error, ")


def _shown(value: object, limit: int = 60) -> str:
    """``value`` for an error line: a scalar's repr, abbreviated; nothing for a mapping or list."""
    if isinstance(value, dict | list | tuple):
        return ""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


class _DuplicateKey(yaml.MarkedYAMLError):
    """A mapping that repeats a key (PyYAML's safe loader keeps the last one silently)."""


class _UniqueKeyLoader(yaml.SafeLoader):
    """The safe loader, refusing a repeated key in any mapping."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.get(key)
            except TypeError:
                continue  # an unhashable key: the safe loader reports it
            if first is not None:
                raise _DuplicateKey(problem=f"{key}: duplicate key (first on line {first + 1})",
                                    problem_mark=key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)
def read_mapping(path: Path, error: type[Exception] = ConfigError,
                 what: str = "config") -> tuple[str, dict]:
    """The YAML file ``path`` as text and as a mapping; any problem raises ``error`` with one line.

    A key repeated in any mapping is an error (plain YAML loaders keep the last one silently)."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{path}: no such {what} file") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, not a {what} file") from None
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        line = exc.object[:exc.start].count(b"\n") + 1
        raise error(f"{path} (line {line}): not UTF-8 text (byte 0x{exc.object[exc.start]:02x})") \
            from None
    try:
        raw = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or exc
        kind = "" if isinstance(exc, _DuplicateKey) else "not valid YAML: "
        raise error(f"{path}{where}: {kind}{problem}") from None
    if not isinstance(raw, dict):
        raise error(f"{path}: expected a mapping of keys at the top level")
    return text, raw


def validation_line(path: Path, exc: ValidationError) -> str:
    """A pydantic error as one line: the file, the first key at fault, what is expected, and the
    offending value when it is a short scalar."""
    err = exc.errors()[0]
    more = f" (and {len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
    loc = tuple(err["loc"])
    cause = (err.get("ctx") or {}).get("error")
    if isinstance(cause, AtKeyError):
        loc += tuple(cause.key.split("."))
    shown = "" if err["type"] in ("missing", "extra_forbidden") or isinstance(cause, AtKeyError) \
        else _shown(err["input"])
    got = f", got {shown}" if shown else ""
    return f"{path}: {_key(loc)}: {_message(err)}{got}{more}"


def _index(node: list, part: str, where: str) -> int:
    if not part.isdigit():
        raise ValueError(f"{where} is a list: give an index, e.g. {where}.0")
    if int(part) >= len(node):
        raise ValueError(f"{where} has {len(node)} entries, index {part} is out of range")
    return int(part)


def _merged(old: object, new: object, planner: bool = False) -> object:
    """``new`` deep-merged into ``old`` where both are mappings (key by key, recursively), else
    ``new``; ``planner``: a name on either side is the ``planner: NAME`` shorthand for a kind."""
    if planner:
        old = {"kind": old} if isinstance(old, str) else old
        new = {"kind": new} if isinstance(new, str) and isinstance(old, dict) else new
    if not isinstance(old, dict) or not isinstance(new, dict):
        return new
    out = dict(old)
    for k, v in new.items():
        out[k] = _merged(out.get(k), v)
    return out


def apply_override(raw: dict, key: str, value: object) -> None:
    """Set the dotted ``key`` (``sim.duration``, ``vehicles.0.x``) of the raw config to ``value``;
    a mapping merges into a mapping there key by key (``sim={duration: 5}`` keeps the other
    ``sim`` keys), anything else replaces it (a list, a value, ``null``).

    Missing mappings on the way are created; a list is entered by an index within its range; a
    path through a plain value raises :class:`ConfigError` (without the file) naming the key."""
    parts = key.split(".")
    node: Any = raw
    try:
        for depth, part in enumerate(parts):
            where = ".".join(parts[:depth])
            if isinstance(node, list):
                idx: int | str = _index(node, part, where)
            elif isinstance(node, dict):
                idx = part
                if part == "planner" and isinstance(node.get(part), str) and depth < len(parts) - 1:
                    node[part] = {"kind": node[part]}  # the ``planner: NAME`` shorthand
            else:
                raise ValueError(f"{where} is a value ({_shown(node) or type(node).__name__}), "
                                 "not a mapping")
            if depth == len(parts) - 1:
                if isinstance(node, dict):
                    value = _merged(node.get(idx), value, idx == "planner")
                node[idx] = value
            else:
                if isinstance(node, dict) and part not in node:
                    node[part] = {}
                node = node[idx]
    except ValueError as exc:
        raise ConfigError(f"{key}: {exc}") from None
