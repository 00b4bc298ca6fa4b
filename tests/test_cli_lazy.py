"""The console script imports only the module of the command that runs.

``underact --help`` lists the commands from :data:`underact.cli._app.SUMMARIES`
without importing them; these tests check that the list, the errors and the
help read the same as with every command imported, and that a command's
start-up leaves the heavy libraries of the others unimported.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
import typer.main

from underact.cli import app
from underact.cli._app import COMMAND_MODULES, ORDER, SUMMARIES

CASES = [["--help"], [], ["reproduce", "--help"], ["reprodcue"], ["sweep", "--bogus"],
         ["--version"]]
ENV = {**os.environ, "COLUMNS": "100", "TERM": "dumb"}


def _console(args: list[str], *, report: tuple[str, ...] = ()) -> str:
    """Output and exit code of ``underact args`` in a new interpreter; then the names of
    ``report`` that were imported."""
    code = (
        "import atexit, sys\n"
        f"sys.argv = ['underact', *{args!r}]\n"
        + (f"atexit.register(lambda: print('imported:', [m for m in {report!r} "
           "if m in sys.modules]))\n" if report else "")
        + "from underact.cli import main\nmain()\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV,
                          timeout=120)
    return f"{done.stdout}{done.stderr}exit {done.returncode}"


def _full_console(cases: list[list[str]]) -> list[str]:
    """:func:`_console` of each of ``cases`` with every command module imported first, all
    in one new interpreter (importing is what differs; the output of each case is caught
    as a process's would be)."""
    code = (
        "import contextlib, io, json, sys\n"
        "import underact.cli._commands\n"
        "from underact.cli import main\n"
        "outs = []\n"
        f"for args in {cases!r}:\n"
        "    sys.argv = ['underact', *args]\n"
        "    out, err, status = io.StringIO(), io.StringIO(), 0\n"
        "    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):\n"
        "        try:\n"
        "            main()\n"
        "        except SystemExit as stop:\n"
        "            status = stop.code if isinstance(stop.code, int) else (stop.code is not None)\n"
        "    outs.append(f'{out.getvalue()}{err.getvalue()}exit {status}')\n"
        "print(json.dumps(outs))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV,
                          timeout=120, check=True)
    return json.loads(done.stdout)


@pytest.fixture(scope="module")
def full_outputs() -> dict[str, str]:
    return dict(zip((" ".join(c) for c in CASES), _full_console(CASES), strict=True))


def test_every_command_has_a_module_and_its_summary():
    commands = typer.main.get_command(app).commands  # type: ignore[attr-defined]
    assert set(commands) == set(COMMAND_MODULES) == set(SUMMARIES) == set(ORDER)
    for name, command in commands.items():
        first = command.help.split("\n\n")[0]
        assert " ".join(first.split()) == SUMMARIES[name], name


@pytest.mark.parametrize("args", CASES)
def test_lazy_console_reads_as_the_full_one(args, full_outputs):
    assert _console(args) == full_outputs[" ".join(args)]


def test_a_command_imports_only_its_module():
    heavy = ("matplotlib", "xarray", "scipy.stats", "underact.cli.design", "underact.cli.sweep",
             "underact.paper.pipeline")
    out = _console(["reproduce", "--bogus"], report=heavy)
    assert "No such option: --bogus" in out and out.endswith("exit 2")
    assert "imported: []" in out
    out = _console(["--help"], report=heavy)
    assert "reproduce" in out and "imported: []" in out


def test_the_console_script_sets_one_blas_thread_before_numpy_loads():
    """BLAS reads its thread count when NumPy is first imported, so the console script sets it
    first (``import underact`` imports no NumPy); a value the user set is kept."""
    code = (
        "import os, sys\n"
        "sys.argv = ['underact', '--version']\n"
        "import underact, underact.cli\n"
        "print('numpy before:', 'numpy' in sys.modules)\n"
        "try:\n"
        "    underact.cli.main()\n"
        "except SystemExit:\n"
        "    pass\n"
        "print('blas:', os.environ.get('OPENBLAS_NUM_THREADS'), os.environ.get('MPLBACKEND'))\n"
    )
    env = {k: v for k, v in ENV.items() if k not in ("OPENBLAS_NUM_THREADS", "MPLBACKEND")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         timeout=120, check=True).stdout
    assert "numpy before: False" in out and "blas: 1 Agg" in out
    env["OPENBLAS_NUM_THREADS"] = "2"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         timeout=120, check=True).stdout
    assert "blas: 2 Agg" in out


@pytest.mark.parametrize("hooked", [False, True])
def test_the_console_script_leaves_the_last_garbage_collection_out(hooked):
    """At exit the objects are frozen out of the collector: a garbage cycle left at exit is
    then not walked (its finaliser does not run); without the hook Python's last collection
    finds it."""
    code = (
        "import underact.cli\n"
        + ("underact.cli.set_process_defaults()\n" if hooked else "")
        + "class Cycle:\n"
        "    def __del__(self):\n"
        "        print('collected at exit', flush=True)\n"
        "a, b = Cycle(), Cycle()\n"
        "a.other, b.other = b, a\n"
        "del a, b\n"
        "import gc; gc.disable()\n"  # no collection before the exit's
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV,
                         timeout=120, check=True).stdout
    assert ("collected at exit" in out) is not hooked
