"""A bool is not a number in a config: pydantic would read ``true`` as 1 (``sim.duration: true``
ran for 1 s), so the config models refuse a bool for a numeric field."""

from __future__ import annotations

from typing import get_args


def _admits(annotation: object, kinds: tuple[type, ...]) -> bool:
    """Whether a field's type admits one of ``kinds`` (in a union, a tuple, a list)."""
    return annotation in kinds or any(_admits(a, kinds) for a in get_args(annotation))


def _has_bool(value: object) -> bool:
    return isinstance(value, bool) or (isinstance(value, list | tuple)
                                       and any(isinstance(v, bool) for v in value))


def refuse_bool_number(value: object, annotation: object) -> object:
    """``value`` unchanged; ValueError if it is (or holds) a bool where ``annotation`` wants a
    number and no bool."""
    if _has_bool(value) and _admits(annotation, (int, float)) and not _admits(annotation, (bool,)):
        raise ValueError("expected a number, not true/false")
    return value
