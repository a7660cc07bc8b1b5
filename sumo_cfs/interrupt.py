"""SIGINT and SIGTERM as one exception, :class:`Interrupted`, that stops a run wherever it is.

Why not Python's default handling: SIGTERM kills the process without any clean-up (a ``.partial``
folder stays behind), and OSQP's C code installs its own SIGINT handler for the duration of every
solve, so a Ctrl-C that lands inside a solve only sets OSQP's flag (and the status ``interrupted``
if OSQP checks it in time), and Python never sees it. :func:`check_solver` turns that flag back
into the interrupt after every solve, and :func:`stop_on_signals` makes both signals raise
:class:`Interrupted` (the first one; later ones are ignored while the clean-up runs), and
:func:`checkpoint`, once a step, raises it again if it was swallowed on the way.
:func:`deferred` holds signals during a step that must not be cut in half (renaming a finished
run into place, removing a partial one).
"""

from __future__ import annotations

import ctypes
import functools
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived: the run stops, and the process exits with ``128 + signum``.

    ``t`` is the simulation time when it stopped, if a run set it; ``written`` is true when it
    came while a finished run's results were being moved into place (they are complete).
    """

    def __init__(self, signum: int, t: float | None = None) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum
        self.t = t
        self.written = False

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_status(self) -> int:
        return 128 + self.signum


class _State:
    active = False  # stop_on_signals is installed
    deferring = 0  # depth of deferred() sections
    held: int | None = None  # a signal that arrived while deferring
    raised = False  # Interrupted was raised once: later signals are ignored (clean-up runs)
    caught: int | None = None  # the signal the handler raised for, until checkpoint() sees it


def _handler(signum: int, frame: FrameType | None) -> None:
    if _State.deferring:
        _State.held = _State.held or signum
    elif not _State.raised:
        _State.raised, _State.caught = True, signum
        raise Interrupted(signum)


def checkpoint() -> None:
    """Raise :class:`Interrupted` again if a signal's came and was swallowed.

    Python runs a signal handler between any two bytecodes, also inside a finaliser (``__del__``
    of a SWIG or OSQP object, a weakref callback), where an exception is printed as "ignored" and
    lost; the run then went on to its end (1 in about 50 signals under load). The stepping loop
    calls this once a step: an interrupt that reached it this way stops the run there."""
    if _State.caught is not None and _State.active:
        raise Interrupted(_State.caught)


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """SIGINT and SIGTERM raise :class:`Interrupted` inside the block (main thread only; nested
    uses are no-ops); the previous handlers return afterwards."""
    if _State.active or not _main_thread():
        yield
        return
    previous = {s: signal.signal(s, _handler) for s in SIGNALS}
    hook = sys.unraisablehook
    sys.unraisablehook = functools.partial(_quiet_interrupt, hook)
    _State.active, _State.raised, _State.held, _State.caught = True, False, None, None
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        sys.unraisablehook = hook
        _State.active = False


def _quiet_interrupt(hook: Callable, unraisable) -> None:
    """An :class:`Interrupted` swallowed by a finaliser prints nothing (:func:`checkpoint`
    raises it again); anything else goes to ``hook``, the hook in place before."""
    if not isinstance(unraisable.exc_value, Interrupted):
        hook(unraisable)


@contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block ends, then deliver the first that came: as
    :class:`Interrupted` under :func:`stop_on_signals`, else to the handler in place before."""
    if not _main_thread():
        yield
        return
    previous = None if _State.active else {s: signal.signal(s, _handler) for s in SIGNALS}
    _State.deferring += 1
    try:
        yield
    finally:
        _State.deferring -= 1
        held = _State.held if not _State.deferring else None
        if held is not None:
            _State.held = None
        if previous is not None:
            for s, h in previous.items():
                signal.signal(s, h)
            if held is not None:
                signal.raise_signal(held)
        elif held is not None and not _State.raised:
            _State.raised, _State.caught = True, held
            raise Interrupted(held)


@functools.cache
def _osqp_caught() -> Callable[[], int] | None:
    """OSQP's own flag, set by its SIGINT handler during a solve and cleared when the next solve
    starts; None if this OSQP build does not export it."""
    try:
        from osqp import ext_builtin

        flag = ctypes.CDLL(ext_builtin.__file__).osqp_is_interrupted
    except (ImportError, OSError, AttributeError):
        return None
    flag.restype, flag.argtypes = ctypes.c_int, []
    return flag


def check_solver(status: str) -> None:
    """Raise :class:`Interrupted` (SIGINT) if a SIGINT came during the OSQP solve just made.

    OSQP reports ``interrupted`` only if the signal came before its last convergence check; one
    that came later (while polishing, say) is visible only in OSQP's flag, which is read too.
    Nothing is raised where SIGINT is ignored (a background process)."""
    flag = _osqp_caught()
    if (status == "interrupted" or (flag is not None and flag())) and \
            signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        _State.raised = _State.active
        _State.caught = signal.SIGINT if _State.active else None
        raise Interrupted(signal.SIGINT)
