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
import random
import shutil
import signal
from pathlib import Path

import pytest
import xarray as xr

from underact.io import read_dataset
from underact.parameters import dollar_howe_2011 as dh
from underact.sweep import parse_grid, sweep_to_file

#: A sweep of ~4 s on one core (the paper's chain), in chunks of 20,000 grasps.
ARGS = ["--radius", "0.1:0.9:0.04", "--xc-step", "0.005", "--torque-ratio", "0.1:3:0.05",
        "--chunk-size", "20000", "--quiet", "--mechanics", "paper"]
GRID = {"r": parse_grid("0.1:0.9:0.04"), "x_c": dh.offsets(0.005), "torque_ratio": parse_grid("0.1:3:0.05")}
HAS_DASK = importlib.util.find_spec("distributed") is not None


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
                         chunk_size=20000, backend="serial", progress=False,
                         mechanics="paper").path
    return path, read_dataset(path)


def _fault(faults, tmp_path: Path, earlier: tuple[Path, xr.Dataset], backend: str, sig: str,
           group: bool, seed: int) -> None:
    path, want = earlier
    out = tmp_path / "s.zarr"
    shutil.copytree(path, out)
    after = None if seed % 2 == 0 else out.with_name(out.name + ".partial")
    delay = random.Random(seed).uniform(0.0, 3.0) if after else random.Random(seed).uniform(0.3, 8.0)
    args = ["sweep", "--out", str(out), *ARGS, "--backend", backend, "--jobs", "2"]
    run = faults.interrupt(args, delay, tmp_path, getattr(signal, sig), group, after)
    print(f"{backend} {sig} group={group} {delay:.2f} s after {'the store' if after else 'start'}: exit {run.code} "
          f"{run.seconds:.2f} s later, {run.stderr.strip()!r}")
    faults.check(run)
    xr.testing.assert_identical(read_dataset(out), want)  # intact, or this run's identical result
    sweep_to_file(out, GRID["r"], GRID["x_c"], GRID["torque_ratio"], chunk_size=20000,
                  backend="serial", progress=False, resume=True, mechanics="paper")
    xr.testing.assert_identical(read_dataset(out), want)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.zarr"]


@pytest.mark.parametrize(("backend", "sig", "group", "seed"), CASES)
def test_interrupted_sweep_stops_cleanly_and_resumes(faults, tmp_path, earlier, backend, sig, group,
                                                     seed):
    _fault(faults, tmp_path, earlier, backend, sig, group, seed)


@pytest.mark.slow
@pytest.mark.parametrize(("backend", "sig", "group", "seed"), SLOW_CASES)
def test_interrupted_sweep_stops_cleanly_and_resumes_slow(faults, tmp_path, earlier, backend, sig,
                                                          group, seed):
    if backend == "dask" and not HAS_DASK:
        pytest.skip("dask.distributed not installed")
    _fault(faults, tmp_path, earlier, backend, sig, group, seed)


@pytest.mark.parametrize("stopping", [True, False])
def test_an_interrupt_lost_in_a_c_callback_is_not_printed_as_a_traceback(stopping):
    """A signal that raises KeyboardInterrupt inside a C callback (the JIT compiler's object
    cache calls back into Python) cannot propagate: Python reports it as "Exception ignored"
    with a traceback. Once the stop is under way (``STOP`` set) that report is noise, and the
    installed hook keeps it quiet; any other lost exception is still reported."""
    import subprocess
    import sys

    code = (
        "import ctypes\n"
        "from underact.backends import STOP\n"
        "from underact.cli import _signals\n"
        "_signals.install()\n"
        f"if {stopping}: STOP.set()\n"
        "def callback(): raise KeyboardInterrupt\n"
        "ctypes.CFUNCTYPE(None)(callback)()\n"
        "print('went on')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.stdout == "went on\n"
    if stopping:
        assert done.stderr == ""
    else:
        assert "Exception ignored" in done.stderr and "KeyboardInterrupt" in done.stderr


#: Seeds of the start-up moments, each a delay in [0, 2) s from the program's start: the
#: default suite's (two rounds of four at a time), and the slow suite's further ones.
STARTUP_SEEDS, SLOW_STARTUP_SEEDS = range(8), range(8, 20)


def _interrupted_start_ups(faults, tmp_path: Path, seeds: range) -> None:
    """SIGINT at the seeded moments of ``seeds`` in the first 2 s of ``underact sweep`` (four
    at a time, so start-up is slow as on a loaded machine): while ``underact.cli`` imports,
    the command loads or the sweep runs, every run ends with the one line and exit 130 (or
    finishes, exit 0), no traceback, no process left. Only a signal before underact's first
    line (the interpreter's own start) may end it otherwise, and even then no frame of
    underact shows."""
    from concurrent.futures import ThreadPoolExecutor

    def one(seed: int):
        folder = tmp_path / str(seed)
        folder.mkdir()
        delay = random.Random(seed).uniform(0.0, 2.0)
        args = ["sweep", "--radius", "0.5", "--mechanics", "paper", "-q", "--out", "x.nc"]
        return delay, faults.interrupt(args, delay, folder)

    with ThreadPoolExecutor(4) as pool:
        runs = list(pool.map(one, seeds))
    for delay, run in runs:
        print(f"SIGINT {delay:.2f} s after start: exit {run.code}, {run.stderr.strip()[-60:]!r}")
    for _, run in runs:
        faults.check(run)
    assert sum(run.code == 130 for _, run in runs) >= len(runs) // 2  # the moments hit the work


def test_an_interrupt_during_start_up_is_one_line(faults, tmp_path):
    """:func:`_interrupted_start_ups` at the eight default moments (0.27 to 1.91 s after the
    start). Pins the start-up window:
    until :func:`underact.cli.main` installed the handlers, the import of
    :mod:`importlib.metadata` by the package printed a KeyboardInterrupt traceback."""
    _interrupted_start_ups(faults, tmp_path, STARTUP_SEEDS)


@pytest.mark.slow
def test_an_interrupt_during_start_up_is_one_line_at_more_moments(faults, tmp_path):
    """:func:`_interrupted_start_ups` at 12 further moments of the first 2 s."""
    _interrupted_start_ups(faults, tmp_path, SLOW_STARTUP_SEEDS)


@pytest.mark.parametrize("backend", ["process", "serial"])
def test_repeated_sigterm_is_still_one_line_and_130(tmp_path, backend):
    """SIGTERM once the sweep has written a chunk, then again every 5 ms until the program
    ends: exit 130 with the one line, not killed by a later SIGTERM (-15) while the
    interpreter shuts down (it restores the default action of handled signals then)."""
    import os
    import subprocess
    import sys
    import time

    from conftest import session_processes

    out = tmp_path / "s.zarr"
    markers = tmp_path / "s.zarr.partial" / ".underact-chunks"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    proc = subprocess.Popen([sys.executable, "-m", "underact", "sweep", "--out", str(out), *ARGS,
                             "--backend", backend, "--jobs", "2"], env=env,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while not (markers.is_dir() and any(markers.iterdir())):
        assert proc.poll() is None and time.monotonic() < deadline, "no chunk written"
        time.sleep(0.01)
    sent = 0
    while proc.poll() is None and sent < 2000:
        proc.send_signal(signal.SIGTERM)
        sent += 1
        time.sleep(0.005)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, (proc.returncode, sent, err)
    assert err.startswith("underact: interrupted") and len(err.splitlines()) == 1, err
    assert session_processes(proc.pid) == []
