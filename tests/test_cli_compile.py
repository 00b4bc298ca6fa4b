"""The line a command prints when Numba starts compiling (:mod:`underact.cli._compile`)."""

from __future__ import annotations

import numba
import pytest

from underact.cli import _compile


@pytest.fixture
def listener():
    """The notice's listener, installed for a ``grasp --mechanics paper`` run, removed after."""
    notice = _compile.install(["grasp", "--radius", "0.5", "--mechanics", "paper"])
    yield notice
    _compile.uninstall()


def test_a_compile_prints_the_notice_once(listener, capsys):
    """The first compile of the process prints the line on stderr, with the estimate of the
    command and mechanics; a second kernel compiled, or the first called again, prints nothing."""
    first = numba.njit(lambda x: x + 1)
    assert first(1) == 2
    assert capsys.readouterr().err == _compile.notice("grasp", "paper") + "\n"
    assert first(2) == 3
    assert numba.njit(lambda x: 2 * x)(2) == 4
    assert capsys.readouterr().err == ""


def test_installing_again_replaces_the_listener(listener, capsys):
    """Two commands run in one interpreter register one listener, the second's."""
    second = _compile.install(["sweep"])
    assert _compile._installed == [second]
    numba.njit(lambda x: x - 1)(1)
    assert capsys.readouterr().err.count("compiling the kernels") == 1


@pytest.mark.parametrize(("argv", "expected"), [
    (["grasp", "--radius", "0.5"], ("grasp", None)),
    (["sweep", "--mechanics", "contacts,paper", "-o", "x.nc"], ("sweep", "contacts")),
    (["sweep", "--mechanics=paper"], ("sweep", "paper")),
    (["--version"], (None, None)),
    (["not-a-command"], (None, None)),
])
def test_the_command_and_mechanics_are_read_from_the_arguments(argv, expected):
    """A comma list that includes the engine compiles the engine: its estimate is the one."""
    assert _compile.command_of(argv) == expected


def test_the_estimate_follows_command_and_mechanics():
    """The engine's kernels take longer than the chain's; reproduce runs both; a command not
    measured takes grasp's time under its mechanics."""
    seconds = _compile.COMPILE_SECONDS
    assert seconds["grasp", "paper"] < seconds["grasp", "contacts"] <= seconds["reproduce", "paper"]
    assert f"about {seconds['design', 'contacts']} s" in _compile.notice("design")
    assert f"about {seconds['grasp', 'contacts']} s" in _compile.notice("crosscheck")
    assert f"about {seconds['grasp', 'paper']} s" in _compile.notice("explore", "paper")
    assert f"about {round(seconds['reproduce', 'paper'] / 60)} min" in _compile.notice("reproduce")
