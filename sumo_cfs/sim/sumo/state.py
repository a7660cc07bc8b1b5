"""The state a :class:`~sumo_cfs.sim.sumo.session.SumoSession`'s parts share, declared once: each
part (stepping, vehicles, hand-back, reading, queries, watching) derives from
:class:`SessionState`, and the session's ``__init__`` sets every attribute."""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any

from sumo_cfs.sim.sumo.sumo_api import Backend, Collision, SumoAPI, SumoError, Teleports, _Previous


class SessionState:
    """The attributes of a running session (see :meth:`SumoSession.__init__` for each one's
    meaning) and the methods its parts call on each other."""

    _api: SumoAPI
    _vehicle: Any
    _sim: Any
    _backend: Backend
    _errors: tuple[type[BaseException], ...]
    _closed: bool
    _owned: bool
    _advance: Callable[[], object]
    _time: float
    _lengths: dict[str, float]
    _widths: dict[str, float]
    _factors: dict[str, float]
    _type_lengths: dict[str, float]
    _added: dict[str, None]
    _parked: set[str]
    _moved: bool
    _taken_over: dict[str, _Previous]
    _handing_back: dict[str, tuple[tuple[str, ...], float | None]]
    _subscribed: set[str]
    _results: dict[str, dict[int, Any]]
    _gone: set[str]
    _route_ids: itertools.count
    _departed: tuple[str, ...]
    _arrived: tuple[str, ...]
    _teleports: Teleports
    _new_collisions: list[Collision]
    _collision_log: list[Collision]
    _overlapping: set[frozenset[str]]
    _poll: bool
    _commanded: dict[str, tuple[dict[int, Any], tuple[float, float]]]
    _route_id: dict[str, str]
    _vanished: tuple[str, ...]
    _jump_speed: dict[str, float]

    if TYPE_CHECKING:  # each defined by the session or one of its parts
        @property
        def step_length(self) -> float: ...
        def _check_open(self) -> None: ...
        def _error(self, what: str, vehicle: str | None, exc: BaseException) -> SumoError: ...
        def _length(self, vid: str) -> float: ...
        def _forget(self, vid: str) -> None: ...
        def _unsubscribe(self, vid: str) -> None: ...
        def _refresh(self, new: Iterable[str]) -> None: ...
        def _finish_hand_backs(self) -> None: ...
        def _note_vanished(self, before: dict[str, Any], left: Sequence[str]) -> None: ...
