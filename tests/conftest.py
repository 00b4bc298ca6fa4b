"""Shared fixtures: the paper's hand in core units; fault injection in subprocesses; the
hypothesis profiles of the default and the slow suite."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import settings

#: Hypothesis profiles: ``suite`` for the default suite, ``slow`` (loaded whenever the slow
#: tests are not deselected, or by ``--hypothesis-profile slow``) for the full counts. A test that takes its count from the
#: profile (no ``max_examples`` of its own) runs :data:`SUITE_EXAMPLES` examples by default and
#: :data:`SLOW_EXAMPLES` with the slow tests.
SUITE_EXAMPLES, SLOW_EXAMPLES = 100, 1000
settings.register_profile("suite", max_examples=SUITE_EXAMPLES)
settings.register_profile("slow", max_examples=SLOW_EXAMPLES)
settings.load_profile("suite")


def pytest_configure(config: pytest.Config) -> None:
    """The slow profile unless the slow tests are deselected (the default ``-m 'not slow'``),
    e.g. ``pytest -m 'slow or not slow'``; ``--hypothesis-profile`` chooses either."""
    chosen = config.getoption("hypothesis_profile", None)
    marks = (config.getoption("markexpr", "") or "").strip()
    if chosen is None and marks != "not slow":
        settings.load_profile("slow")


PHI1, PHI2 = np.radians(25.0), np.radians(45.0)


@pytest.fixture
def paper_grid() -> dict[str, np.ndarray]:
    """A coarse version of the paper's grid (r, x_c, tau_r/k_r) as broadcast arrays."""
    r = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    x_c = np.round(np.arange(0.0, 1.0001, 0.01), 10)
    rho = np.round(np.arange(0.1, 3.0001, 0.1), 10)
    R, X, P = np.meshgrid(r, x_c, rho, indexing="ij")
    return {"r": R, "x_c": X, "torque_ratio": P}


#: Seconds a run may take to stop after the signal (the issue's bound is 2 s on a quiet machine).
STOP_WITHIN = 5.0


@dataclass(frozen=True)
class Stopped:
    code: int
    stderr: str
    seconds: float  #: from the signal to the exit
    left: list[int]  #: processes of the run's session still alive


def refused(args: list[str], flag: str) -> str:
    """Run the CLI on ``args`` in-process; assert exit code 2 and one error line naming
    ``flag``, with no traceback; return that line."""
    from typer.testing import CliRunner

    from underact.cli import app

    result = CliRunner().invoke(app, args)
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 2, (result.exit_code, result.output)
    assert len(lines) == 1 and lines[0].startswith("underact: error: ") and flag in lines[0], lines
    assert "Traceback" not in result.output and "╭" not in result.output
    return lines[0]


def session_processes(sid: int) -> list[int]:
    """Processes (zombies included) of session ``sid``, and those of a local Dask cluster
    started by process ``sid`` (in sessions of their own, marked in their environment)."""
    marker = f"UNDERACT_DASK_OWNER={sid}".encode()
    found = []
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                if os.getsid(int(name)) == sid:
                    found.append(int(name))
                elif marker in Path(f"/proc/{name}/environ").read_bytes().split(b"\0"):
                    found.append(int(name))
            except OSError:
                pass
    return found


def interrupt(args: list[str], delay: float, cwd: Path, sig: int = signal.SIGINT,
              group: bool = False, after: Path | None = None) -> Stopped:
    """Run ``underact ARGS`` in a new session, send ``sig`` ``delay`` s after the start (or
    after ``after`` appears: the work has begun), wait for the end."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    proc = subprocess.Popen([sys.executable, "-m", "underact", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 60
    while after is not None and not after.exists() and proc.poll() is None \
            and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(delay)
    sent = time.monotonic()
    if proc.poll() is None:
        (os.killpg if group else os.kill)(proc.pid, sig)
    try:
        _, err = proc.communicate(timeout=STOP_WITHIN + 5)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"{args[0]} did not stop within {STOP_WITHIN + 5} s of the signal")
    seconds = time.monotonic() - sent
    deadline = time.monotonic() + 1.0
    while (left := session_processes(proc.pid)) and time.monotonic() < deadline:
        time.sleep(0.05)
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    return Stopped(proc.returncode, err, seconds, left)


def before_underact(run: Stopped) -> bool:
    """Whether the signal came while the interpreter itself started, before underact's first
    line ran: killed silently (before Python's handler exists), or a KeyboardInterrupt whose
    traceback has no frame of underact (the site hooks of the environment, runpy)."""
    if run.code == -signal.SIGINT and run.stderr == "":
        return True
    frames = [line for line in run.stderr.splitlines() if line.lstrip().startswith("File ")]
    return (run.code in (1, -signal.SIGINT) and run.stderr.rstrip().endswith("KeyboardInterrupt")
            and not any("underact" in line for line in frames))


def check_stopped(run: Stopped) -> None:
    assert run.left == [], f"processes left behind: {run.left}"
    if before_underact(run):
        return
    assert "Traceback" not in run.stderr, run.stderr
    if run.code == 0:  # the signal came after the work
        return
    assert run.code == 130, (run.code, run.stderr)
    assert run.seconds < STOP_WITHIN, run.seconds
    # the one line of the stop, after the first run's compile notice if the kernels compiled
    lines = [ln for ln in run.stderr.strip().splitlines()
             if not ln.startswith("underact: compiling the kernels")]
    assert len(lines) == 1 and lines[0].startswith("underact: interrupted"), run.stderr


@pytest.fixture
def faults() -> SimpleNamespace:
    """:func:`interrupt` and :func:`check_stopped` for fault-injection tests."""
    return SimpleNamespace(interrupt=interrupt, check=check_stopped)
