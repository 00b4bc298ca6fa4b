"""The console script imports only the module of the command that runs.

``underact --help`` lists the commands from :data:`underact.cli._app.SUMMARIES`
without importing them; these tests check that the list, the errors and the
help read the same as with every command imported, and that a command's
start-up leaves the heavy libraries of the others unimported.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import typer.main

from underact.cli import app
from underact.cli._app import COMMAND_MODULES, ORDER, SUMMARIES


def _console(args: list[str], *, preload: bool = False, report: tuple[str, ...] = ()) -> str:
    """Output and exit code of ``underact args`` in a new interpreter (every command module
    imported first with ``preload``); then the names of ``report`` that were imported."""
    code = (
        "import atexit, sys\n"
        f"sys.argv = ['underact', *{args!r}]\n"
        f"atexit.register(lambda: print('imported:', [m for m in {report!r} if m in sys.modules]))\n"
        + ("import underact.cli._commands\n" if preload else "")
        + "from underact.cli import main\nmain()\n"
    )
    env = {**os.environ, "COLUMNS": "100", "TERM": "dumb"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          timeout=120)
    return f"{done.stdout}{done.stderr}exit {done.returncode}"


def test_every_command_has_a_module_and_its_summary():
    commands = typer.main.get_command(app).commands  # type: ignore[attr-defined]
    assert set(commands) == set(COMMAND_MODULES) == set(SUMMARIES) == set(ORDER)
    for name, command in commands.items():
        first = command.help.split("\n\n")[0]
        assert " ".join(first.split()) == SUMMARIES[name], name


@pytest.mark.parametrize("args", [["--help"], [], ["reproduce", "--help"], ["reprodcue"],
                                  ["sweep", "--bogus"], ["--version"]])
def test_lazy_console_reads_as_the_full_one(args):
    lazy, full = _console(args), _console(args, preload=True)
    assert lazy.split("imported:")[0] == full.split("imported:")[0]


def test_a_command_imports_only_its_module():
    heavy = ("matplotlib", "xarray", "scipy.stats", "underact.cli.design", "underact.cli.sweep",
             "underact.paper.pipeline")
    out = _console(["reproduce", "--bogus"], report=heavy)
    assert "No such option: --bogus" in out and out.endswith("exit 2")
    assert "imported: []" in out
    out = _console(["--help"], report=heavy)
    assert "reproduce" in out and "imported: []" in out
