"""The interrupt machinery on its own: OSQP's flag, the handlers, the deferred sections."""

import ctypes
import signal
import sys

import pytest
from osqp import ext_builtin

from sumo_cfs.interrupt import Interrupted, check_solver, checkpoint, deferred, stop_on_signals

OSQP = ctypes.CDLL(ext_builtin.__file__)


def test_a_sigint_osqp_caught_after_its_last_check_is_raised_although_the_status_says_solved():
    """What happens when a SIGINT lands in a solve's polishing: OSQP's handler takes it, the
    status is still ``solved``, and only OSQP's flag knows."""
    OSQP.osqp_start_interrupt_listener()
    signal.raise_signal(signal.SIGINT)  # handled by OSQP's handler: sets its flag, nothing else
    OSQP.osqp_end_interrupt_listener()
    with pytest.raises(Interrupted) as info:
        check_solver("solved")
    assert info.value.signum == signal.SIGINT and info.value.exit_status == 130
    OSQP.osqp_start_interrupt_listener()  # the next solve clears the flag
    OSQP.osqp_end_interrupt_listener()
    check_solver("solved")
    with pytest.raises(Interrupted):
        check_solver("interrupted")


def test_signals_raise_once_and_the_handlers_come_back():
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Interrupted) as info, stop_on_signals():
        signal.raise_signal(signal.SIGTERM)
    assert info.value.exit_status == 143
    assert signal.getsignal(signal.SIGTERM) is before
    with stop_on_signals():
        with pytest.raises(Interrupted):
            signal.raise_signal(signal.SIGINT)
        signal.raise_signal(signal.SIGINT)  # the clean-up after the first one is not cut short


def test_a_signal_in_a_deferred_section_arrives_at_its_end():
    done = []
    with pytest.raises(Interrupted) as info, stop_on_signals():
        with deferred():
            signal.raise_signal(signal.SIGTERM)
            done.append(1)  # still runs
        done.append(2)  # never runs
    assert done == [1] and info.value.signum == signal.SIGTERM
    with pytest.raises(KeyboardInterrupt), deferred():  # without stop_on_signals: Python's own
        signal.raise_signal(signal.SIGINT)
        done.append(3)
    assert done == [1, 3] and signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_an_interrupt_swallowed_in_a_finaliser_is_raised_again_at_the_next_checkpoint():
    """A handler that runs inside ``__del__`` raises there, where Python prints the exception as
    ignored and goes on; the stepping loop's checkpoint raises it again."""

    class Finalised:
        def __del__(self) -> None:
            signal.raise_signal(signal.SIGTERM)  # the handler runs here, inside the finaliser

    seen: list = []
    record = seen.append
    hook, sys.unraisablehook = sys.unraisablehook, record
    try:
        with stop_on_signals():
            checkpoint()  # nothing pending
            Finalised()  # collected at once: its Interrupted is swallowed, and not printed
            with pytest.raises(Interrupted) as info:
                checkpoint()
        assert sys.unraisablehook is record  # the hook in place before is back
    finally:
        sys.unraisablehook = hook
    assert info.value.signum == signal.SIGTERM and seen == []
    with stop_on_signals():
        checkpoint()  # a new run starts clean
