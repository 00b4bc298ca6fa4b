"""Fault injection: SIGINT/SIGTERM at seeded random moments of ``underact sweep`` in subprocesses.

Each run must end within 5 s of the signal with exit code 130 and one line
on stderr (or finish normally if the signal came after the work), leave no
process of its session behind, leave the earlier result at ``--out``
intact, and a rerun with ``--resume`` must give the uninterrupted result.
The default suite runs :data:`DEFAULT_RUNS`, the slow suite :data:`SLOW_RUNS`
more; ``tests/paper/test_pipeline.py`` does the same for ``reproduce``.
"""

from __future__ import annotations

import importlib.util
import itertools
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
import xarray as xr

from underact.io import read_dataset
from underact.parameters import dollar_howe_2011 as dh
from underact.sweep import parse_grid, sweep_to_file

#: Seconds a run may take to stop after the signal (the issue's bound is 2 s on a quiet machine).
STOP_WITHIN = 5.0
#: A sweep of ~4 s on one core, in chunks of 20,000 grasps.
ARGS = ["--radius", "0.1:0.9:0.04", "--xc-step", "0.005", "--torque-ratio", "0.1:3:0.05",
        "--chunk-size", "20000", "--quiet"]
GRID = {"r": parse_grid("0.1:0.9:0.04"), "x_c": dh.offsets(0.005), "torque_ratio": parse_grid("0.1:3:0.05")}
HAS_DASK = importlib.util.find_spec("distributed") is not None


@dataclass(frozen=True)
class Stopped:
    code: int
    stderr: str
    seconds: float  #: from the signal to the exit
    left: list[int]  #: processes of the run's session still alive


def session_processes(sid: int) -> list[int]:
    """Processes (zombies included) of session ``sid``."""
    found = []
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                if os.getsid(int(name)) == sid:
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


def check_stopped(run: Stopped) -> None:
    assert run.left == [], f"processes left behind: {run.left}"
    assert "Traceback" not in run.stderr, run.stderr
    if run.code == 0:  # the signal came after the work
        return
    assert run.code == 130, (run.code, run.stderr)
    assert run.seconds < STOP_WITHIN, run.seconds
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("underact: interrupted"), run.stderr


#: (backend, signal, to the whole process group, seed of the moment). Even seeds count from the
#: start of the program (start-up included), odd ones from the moment the sweep's store appears.
CASES = [("serial", "SIGINT", False, 1), ("process", "SIGINT", True, 3)]
SLOW_CASES = [(b, s, g, 10 + i) for i, (b, (s, g), _) in enumerate(itertools.product(
    ("serial", "process", "dask"), (("SIGINT", True), ("SIGTERM", False), ("SIGINT", False)),
    range(2)))]
DEFAULT_RUNS, SLOW_RUNS = len(CASES), len(SLOW_CASES)


@pytest.fixture(scope="module")
def earlier(tmp_path_factory) -> tuple[Path, xr.Dataset]:
    """A complete earlier result of the same request, made in this process."""
    folder = tmp_path_factory.mktemp("earlier")
    path = sweep_to_file(folder / "s.zarr", GRID["r"], GRID["x_c"], GRID["torque_ratio"],
                         chunk_size=20000, backend="serial", progress=False).path
    return path, read_dataset(path)


def _fault(tmp_path: Path, earlier: tuple[Path, xr.Dataset], backend: str, sig: str, group: bool,
           seed: int) -> None:
    path, want = earlier
    out = tmp_path / "s.zarr"
    shutil.copytree(path, out)
    after = None if seed % 2 == 0 else out.with_name(out.name + ".partial")
    delay = random.Random(seed).uniform(0.0, 3.0) if after else random.Random(seed).uniform(0.3, 8.0)
    args = ["sweep", "--out", str(out), *ARGS, "--backend", backend, "--jobs", "2"]
    run = interrupt(args, delay, tmp_path, getattr(signal, sig), group, after)
    print(f"{backend} {sig} group={group} {delay:.2f} s after {'the store' if after else 'start'}: exit {run.code} "
          f"{run.seconds:.2f} s later, {run.stderr.strip()!r}")
    check_stopped(run)
    xr.testing.assert_identical(read_dataset(out), want)  # intact, or this run's identical result
    sweep_to_file(out, GRID["r"], GRID["x_c"], GRID["torque_ratio"], chunk_size=20000,
                  backend="serial", progress=False, resume=True)
    xr.testing.assert_identical(read_dataset(out), want)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.zarr"]


@pytest.mark.parametrize(("backend", "sig", "group", "seed"), CASES)
def test_interrupted_sweep_stops_cleanly_and_resumes(tmp_path, earlier, backend, sig, group, seed):
    _fault(tmp_path, earlier, backend, sig, group, seed)


@pytest.mark.slow
@pytest.mark.parametrize(("backend", "sig", "group", "seed"), SLOW_CASES)
def test_interrupted_sweep_stops_cleanly_and_resumes_slow(tmp_path, earlier, backend, sig, group,
                                                          seed):
    if backend == "dask" and not HAS_DASK:
        pytest.skip("dask.distributed not installed")
    _fault(tmp_path, earlier, backend, sig, group, seed)
