"""Every example of the README runs as written.

A ``console`` block is commands (``$ ...``) with the output they print: each command
runs and its output must be the block's, line for line. A ``bash`` block is commands
run in order in one folder (a later one reads what an earlier one wrote), each of which
must succeed. A ``python`` block runs in a fresh namespace in its own folder. The
commands that install, serve or test are not run here (:data:`NOT_RUN`, each with the
test that covers it); those that take longer than 30 s run only with ``-m slow``
(:data:`SLOW`), and so do those that read their files.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCK = re.compile(r"^```(console|bash|python)\n(.*?)^```", re.MULTILINE | re.DOTALL)
#: Commands of the README the test does not run, by their first words, and why.
NOT_RUN = {
    "pip install": "installs the package (the tests run in an installed environment)",
    "pytest": "the test suite itself",
    "python -m sphinx": "tests/test_docs.py builds the site",
    "underact explore": "serves until stopped; tests/test_explore_browser.py drives it",
}
#: Commands that take longer than 30 s on a 2-core machine, by their first words.
SLOW = ("underact reproduce", "underact design", "python -m underact.studies",
        "underact sweep --scenario 1 --out sweep.nc")
#: The process's environment for the examples: the file backend of matplotlib, and this
#: interpreter's package first on the path.
ENV = {**os.environ, "MPLBACKEND": "Agg", "COLUMNS": "100",
       "PYTHONPATH": os.pathsep.join([str(Path(__file__).resolve().parents[1] / "src"),
                                      os.environ.get("PYTHONPATH", "")])}


def _blocks(kind: str) -> list[str]:
    return [body for lang, body in BLOCK.findall(README.read_text()) if lang == kind]


def _commands(text: str) -> list[str]:
    """The commands of a shell block: continuation lines joined, ``&&`` chains split."""
    joined = re.sub(r"\\\n\s*", " ", text)
    return [part.strip() for line in joined.splitlines() if line.strip() and not line.startswith("#")
            for part in line.split("&&")]


def _skipped(command: str) -> bool:
    return any(command.startswith(prefix) for prefix in NOT_RUN)


def _argv(command: str) -> list[str]:
    """The command as this interpreter runs it (``underact`` and ``python`` its own)."""
    words = shlex.split(command, comments=True)
    if words[0] == "underact":
        return [sys.executable, "-m", "underact", *words[1:]]
    if words[0] == "python":
        return [sys.executable, *words[1:]]
    raise AssertionError(f"a README command this test does not know how to run: {command}")


def _run(command: str, cwd: Path) -> str:
    done = subprocess.run(_argv(command), cwd=cwd, env=ENV, capture_output=True, text=True,
                          timeout=900)
    assert done.returncode == 0, f"{command}\n{done.stdout}{done.stderr}"
    return done.stdout


def _outputs(command: str) -> list[str]:
    """The files a command writes (``--out``/``-o`` and ``--animate``)."""
    words = shlex.split(command, comments=True)
    return [after for flag, after in zip(words, words[1:], strict=False)
            if flag in ("--out", "-o", "--animate", "--plot")]


def _fast(commands: list[str]) -> list[str]:
    """The commands of a block run by default: the slow ones left out, and those that read
    what a slow one writes."""
    kept, missing = [], set()
    for command in commands:
        words = set(shlex.split(command, comments=True))
        if command.startswith(SLOW) or words & missing:
            missing.update(_outputs(command))
        else:
            kept.append(command)
    return kept


def _bash_cases() -> list[object]:
    """Each bash block's fast commands as a case, and the whole block as a ``slow`` case
    where that leaves any out."""
    cases = []
    for i, body in enumerate(_blocks("bash")):
        commands = [c for c in _commands(body) if not _skipped(c)]
        fast = _fast(commands)
        if fast:
            cases.append(pytest.param(fast, id=f"bash{i}"))
        if fast != commands:
            cases.append(pytest.param(commands, id=f"bash{i}-all", marks=[pytest.mark.slow]))
    return cases


def _console_cases() -> list[tuple[str, list[str]]]:
    """Each ``$`` command of the console blocks and the output lines under it."""
    cases: list[tuple[str, list[str]]] = []
    for body in _blocks("console"):
        for line in body.splitlines():
            if line.startswith("$ "):
                cases.append((line[2:], []))
            else:
                cases[-1][1].append(line)
    return cases


def test_the_readme_has_examples_of_each_kind():
    """The parser finds the README's examples (a renamed fence would otherwise skip them)."""
    assert len(_console_cases()) >= 2 and len(_blocks("python")) >= 4 and len(_blocks("bash")) >= 5
    assert all(c.startswith(("underact", "python", *NOT_RUN))
               for body in _blocks("bash") for c in _commands(body))


@pytest.mark.parametrize(("command", "output"), [pytest.param(*case, id=f"console{i}")
                                                 for i, case in enumerate(_console_cases())])
def test_console_example_prints_what_the_readme_shows(command, output, tmp_path):
    """The command's output, version line included (the README shows this version's)."""
    assert _run(command, tmp_path).splitlines() == output


@pytest.mark.parametrize("commands", _bash_cases())
def test_bash_example_runs(commands, tmp_path):
    """Every command of the block succeeds, in order, in one folder."""
    for command in commands:
        _run(command, tmp_path)


@pytest.mark.parametrize("body", [pytest.param(b, id=f"python{i}")
                                  for i, b in enumerate(_blocks("python"))])
def test_python_example_runs(body, tmp_path, monkeypatch):
    """The block runs without an error (the files it saves go to its own folder)."""
    import matplotlib

    if "output_notebook" in body:
        pytest.skip("a Jupyter example (IPython and a notebook); explorer_app's document is "
                    "tested in tests/test_explore.py")
    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    exec(compile(body, "README.md", "exec"), {"__name__": "readme"})
