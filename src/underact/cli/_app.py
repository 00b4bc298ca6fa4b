"""The shared Typer application and its error handling."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Annotated

import typer

from .. import __version__
from ..backends import STOP
from ..errors import Interrupted, UnderactError
from ._signals import EXIT_INTERRUPTED, interruptible

app = typer.Typer(
    name="underact",
    help="Design compliant, underactuated robot hands (Dollar & Howe 2011 grasp model).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"underact {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """underact: grasp simulation, sweeps, quality measures and the paper's figures."""


def fail(message: str, code: int = 2) -> None:
    """Print ``message`` on one line to stderr and exit with ``code``."""
    typer.echo(f"underact: error: {message}", err=True)
    raise typer.Exit(code)


@contextmanager
def stoppable(message: str = "interrupted") -> Iterator[None]:
    """Run a command's work so that SIGINT/SIGTERM stop it cleanly: one line, exit 130.

    The work's own cleanup (terminating worker processes) runs first; an
    :class:`~underact.errors.Interrupted` carries the line to print.
    """
    try:
        with interruptible():
            yield
    except KeyboardInterrupt as exc:
        typer.echo(f"underact: {exc if isinstance(exc, Interrupted) else message}", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except Exception:
        # A KeyboardInterrupt raised inside library code can come out as another error
        # (a SystemError from a compiled callback, a RuntimeError from class creation);
        # once a stop was requested, any error is the interrupt's.
        if not STOP.is_set():
            raise
        typer.echo(f"underact: {message}", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None


def run() -> None:
    """Run the app: bad input is one line on stderr and exit code 2."""
    try:
        app()
    except UnderactError as exc:
        typer.echo(f"underact: error: {exc}", err=True)
        sys.exit(2)


def main() -> None:
    """Console-script entry point (see :func:`underact.cli.main`)."""
    from . import main as cli_main

    cli_main()
