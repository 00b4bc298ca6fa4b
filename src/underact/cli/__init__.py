"""Command-line interface: ``underact COMMAND``.

Each command lives in its own module and registers itself on :data:`app`
when imported. :func:`main` installs the signal handling before importing
anything else, so an interrupt during start-up is one line, not a traceback,
and imports only the module of the command that runs
(:data:`underact.cli._app.COMMAND_MODULES`); :data:`app` has every command.
"""

from __future__ import annotations

from typing import Any

__all__ = ["app", "main"]


def main() -> None:
    """Console-script entry point.

    The command line draws into files: it picks matplotlib's file backend
    unless the user chose one (the library itself leaves the backend alone,
    so a notebook keeps its own).
    """
    import os

    os.environ.setdefault("MPLBACKEND", "Agg")
    from ._signals import install

    install()
    from ._app import run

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
