"""Progress on stderr: a bar on a terminal, plain lines elsewhere (:mod:`underact.progress`)."""

from __future__ import annotations

import io

import pytest
from tqdm.auto import tqdm

from underact import progress


class Clock:
    """A monotonic clock that moves only when told."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def clock(monkeypatch: pytest.MonkeyPatch) -> Clock:
    clock = Clock()
    monkeypatch.setattr(progress.time, "monotonic", clock)
    return clock


def test_short_work_writes_no_line(clock):
    """Work that ends within the interval stays silent, its close included."""
    out = io.StringIO()
    with progress.LogLines(10, "sweep", "grasp", file=out) as bar:
        clock.now += progress.INTERVAL / 2
        bar.update(10)
    assert out.getvalue() == ""


def test_long_work_writes_a_line_per_interval_and_a_last_one(clock):
    """A line when the interval has passed since the last, counting the units and naming the
    step under way, and ``done`` at the close."""
    out = io.StringIO()
    with progress.LogLines(40, "reproduce", "step", file=out) as bar:
        bar.set_postfix_str("sweep-1")
        clock.now += 4
        bar.update(3)
        clock.now += progress.INTERVAL
        bar.update(2)
        clock.now += 1
        bar.update(1)
        clock.now += progress.INTERVAL
        bar.set_postfix_str("report")
        bar.update(34)
    assert out.getvalue().splitlines() == [
        "underact: reproduce 5/40 steps (sweep-1), 14 s",
        "underact: reproduce 40/40 steps (report), 25 s",
        "underact: reproduce 40/40 steps (done), 25 s",
    ]


def test_the_default_is_lines_off_a_terminal_and_a_bar_on_one(monkeypatch):
    """``show=None``: plain lines when stderr is no terminal, a tqdm bar when it is; True and
    False a bar shown or hidden whatever stderr is."""
    monkeypatch.setattr(progress.sys.stderr, "isatty", lambda: False, raising=False)
    assert isinstance(progress.progress_bar(5, "sweep", "grasp", None), progress.LogLines)
    shown = progress.progress_bar(5, "sweep", "grasp", True)
    hidden = progress.progress_bar(5, "sweep", "grasp", False)
    assert isinstance(shown, tqdm) and not shown.disable
    assert isinstance(hidden, tqdm) and hidden.disable
    shown.close()
    hidden.close()
    monkeypatch.setattr(progress.sys.stderr, "isatty", lambda: True, raising=False)
    bar = progress.progress_bar(5, "sweep", "grasp", None)
    assert isinstance(bar, tqdm) and not bar.disable
    bar.close()
