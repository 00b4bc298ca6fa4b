"""SIGINT and SIGTERM in the command-line program: stop within a second or two, say so, exit 130.

:func:`install` runs first in :func:`underact.cli.main`, before the heavy
imports. Outside an :func:`interruptible` block (start-up, printing) a
signal ends the program at once: nothing is being written there but under
temporary names. Inside one (a sweep, a reproduction) it raises
:class:`KeyboardInterrupt` and sets :data:`underact.backends.STOP` (checked
between kernel batches and while waiting for workers, in case the exception
is swallowed by a C callback), so the work in progress stops its worker
processes and reports what is kept; further signals are ignored (at the kernel:
:func:`_handler`) while it does.
A C callback that swallows it (the JIT compiler's object cache, say) would
have Python print it as "Exception ignored" with a traceback:
:func:`_unraisable` keeps that one quiet, since :data:`STOP` carries the stop on.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

from ..backends import STOP, emergency_stop, signals_deferred

#: Exit status of a program stopped by a signal (128 + SIGINT), whichever signal it was.
EXIT_INTERRUPTED = 130
#: Seconds the orderly stop may take before the workers are killed and the program exits.
FORCE_AFTER = 3.0
_state = {"raise": False, "seen": False, "reported": False}


def report(message: str = "interrupted") -> None:
    """Print the one line of a stopped program (``underact: MESSAGE``), once."""
    if not _state["reported"]:
        _state["reported"] = True
        sys.stderr.write(f"underact: {message}\n")
        sys.stderr.flush()


def _handler(signum: int, frame: FrameType | None) -> None:
    if _state["seen"]:
        return
    _state["seen"] = True
    # Further signals are ignored by the kernel from here: at its exit the interpreter puts
    # back the default action of every signal with a Python handler (not of an ignored one),
    # and a second SIGTERM in that moment would kill the program (-15) after its line.
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    if _state["raise"]:
        STOP.set()
        threading.Thread(target=_watchdog, daemon=True).start()
        if signals_deferred():
            return  # raised at the end of the deferring block
        raise KeyboardInterrupt
    report()
    os._exit(EXIT_INTERRUPTED)


def _watchdog() -> None:
    """If the orderly stop has not ended the program in time, kill the workers and exit."""
    time.sleep(FORCE_AFTER)
    emergency_stop()
    sys.stderr.write("underact: interrupted (workers killed: they did not stop in time)\n")
    sys.stderr.flush()
    os._exit(EXIT_INTERRUPTED)


def _unraisable(unraisable: sys.UnraisableHookArgs) -> None:
    """``sys.unraisablehook``: silent for this module's KeyboardInterrupt, lost in a C callback
    once :data:`STOP` is set (the stop goes on from there); the default hook otherwise."""
    if isinstance(unraisable.exc_value, KeyboardInterrupt) and STOP.is_set():
        return
    sys.__unraisablehook__(unraisable)


def install() -> None:
    """Handle SIGINT and SIGTERM as described in the module docstring."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _handler)
    sys.unraisablehook = _unraisable


@contextmanager
def interruptible() -> Iterator[None]:
    """A block in which a signal raises KeyboardInterrupt (once) instead of exiting at once."""
    _state["raise"] = True
    try:
        yield
    finally:
        _state["raise"] = False
