"""Command-line interface: ``underact COMMAND``.

Each command lives in its own module and registers itself on :data:`app`
when imported. :func:`main` installs the signal handling before importing
anything else, so an interrupt during start-up is one line, not a traceback,
and imports only the module of the command that runs
(:data:`underact.cli._app.COMMAND_MODULES`); :data:`app` has every command.
"""

from __future__ import annotations

import os
import signal

#: typing costs milliseconds of the start-up, during which a signal cannot be handled yet.
TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any

__all__ = ["PROCESS_DEFAULTS", "app", "main", "set_process_defaults"]

#: Environment of a command-line run, each variable unless the user set it.
#: ``MPLBACKEND=Agg``: the command line draws into files only (the library leaves the
#: backend alone, so a notebook keeps its own). One BLAS thread: the parallel work runs
#: in processes, one per core, so a BLAS pool beside them competes for the same cores,
#: and a matrix product then rounds the same on any machine (the force quality's sums,
#: :func:`underact.core.quality.force_quality`, depend on the thread count in the last bit).
PROCESS_DEFAULTS = {"MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def set_process_defaults() -> None:
    """Set up a command-line process: :data:`PROCESS_DEFAULTS` in ``os.environ`` where
    unset, and the exit hook below. BLAS reads its thread count when NumPy is first
    imported, so this runs before (``import underact`` does not import NumPy).

    At the interpreter's exit every object is frozen out of the garbage collector
    (:func:`gc.freeze`, an :mod:`atexit` hook): the process is ending, and a last
    collection would only walk the objects that ending the process frees anyway.
    """
    import atexit
    import gc
    import os

    for name, value in PROCESS_DEFAULTS.items():
        os.environ.setdefault(name, value)
    atexit.unregister(gc.freeze)  # once, however often this runs in one interpreter
    atexit.register(gc.freeze)


def _stop_starting(signum: int, frame: Any) -> None:
    """SIGINT or SIGTERM before the signal handling is installed: one line, exit 130."""
    os.write(2, b"underact: interrupted\n")
    os._exit(130)


def main() -> None:
    """Console-script entry point: :func:`set_process_defaults`, the signal handling, the
    line printed when the kernels start compiling (:mod:`underact.cli._compile`), then the
    command.

    Until the full signal handling is in place (its module imports the worker backends) a
    signal ends the program at once with the usual line: nothing is written yet.
    """
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _stop_starting)
    set_process_defaults()
    from ._signals import install

    install()
    from ._app import run
    from ._compile import install as announce_compiling

    announce_compiling()

    try:
        run()
    except KeyboardInterrupt:
        # a stop that surfaced again while the command was already ending (a check of the
        # stop flag in cleanup code): still one line and the interrupt's exit status
        from ._signals import EXIT_INTERRUPTED, report

        report()
        raise SystemExit(EXIT_INTERRUPTED) from None


def __getattr__(name: str) -> Any:
    if name == "app":
        from . import _commands
        from ._app import app

        del _commands
        return app
    raise AttributeError(name)
