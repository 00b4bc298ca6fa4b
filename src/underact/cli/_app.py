"""The shared Typer application and its error handling."""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from .. import __version__
from ..errors import UnderactError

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


def main() -> None:
    """Console-script entry point: bad input is one line on stderr and exit code 2."""
    try:
        app()
    except UnderactError as exc:
        typer.echo(f"underact: error: {exc}", err=True)
        sys.exit(2)
