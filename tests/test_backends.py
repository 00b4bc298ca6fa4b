"""Backends: a real ``dask scheduler`` + two ``dask worker`` processes on 127.0.0.1, a LocalCluster,
the process pool, and the one-line refusal of a scheduler that cannot be reached."""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from underact.backends import check_engine, run_tasks
from underact.cli import app
from underact.errors import InvalidParameterError, UnderactError
from underact.io import read_dataset
from underact.sweep import sweep, sweep_to_file

needs_dask = pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                                reason="dask.distributed not installed")
R, XC, TAU = [0.3, 0.9], np.round(np.arange(0.0, 0.9, 0.05), 10), [0.5, 2.0]
KW = {"scenario": ["1", "2b"], "chunk_size": 30, "progress": False}


def _same(got: xr.Dataset, want: xr.Dataset) -> None:
    """Identical but for the file's own attributes (its request and chunk bookkeeping)."""
    xr.testing.assert_identical(got.drop_attrs(deep=False).assign_attrs(want.attrs), want)
    assert set(want.attrs) < set(got.attrs)


def _start(args: list[str]) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory) -> Iterator[str]:
    """A scheduler and two single-thread workers on 127.0.0.1, stopped (whole sessions) after."""
    folder = tmp_path_factory.mktemp("dask")
    info = folder / "scheduler.json"
    procs = [_start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                     "--no-dashboard", "--scheduler-file", str(info)])]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(info.read_text())["address"]
        procs += [_start(["distributed.cli.dask_worker", address, "--host", "127.0.0.1",
                          "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                          "--local-directory", str(folder)]) for _ in range(2)]
        from dask.distributed import Client

        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in procs:
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@needs_dask
def test_dask_cluster_writes_the_same_store(tmp_path, scheduler):
    """Each task writes its own region from a worker process; the client holds no grid."""
    want = sweep(R, XC, TAU, backend="serial", **KW)
    out = sweep_to_file(tmp_path / "s.zarr", R, XC, TAU, backend="dask", dask_address=scheduler,
                        **KW).path
    _same(read_dataset(out), want)
    xr.testing.assert_identical(sweep(R, XC, TAU, backend="dask", dask_address=scheduler, **KW), want)


@needs_dask
def test_local_cluster_when_no_address(tmp_path):
    """Without an address: a scheduler and 2 workers started, used and stopped by the sweep."""
    want = sweep(R, XC, TAU, backend="serial", **KW)
    out = sweep_to_file(tmp_path / "s.nc", R, XC, TAU, backend="dask", jobs=2, **KW).path
    _same(read_dataset(out), want)
    marker = f"UNDERACT_DASK_OWNER={os.getpid()}".encode()
    left = [n for n in os.listdir("/proc") if n.isdigit() and _environ_has(n, marker)]
    assert left == []


def _environ_has(pid: str, marker: bytes) -> bool:
    try:
        return marker in Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    except OSError:
        return False


@needs_dask
def test_unreachable_scheduler_is_one_line_at_once(tmp_path):
    start = time.monotonic()
    result = CliRunner().invoke(app, ["sweep", "--out", str(tmp_path / "x.nc"), "--radius", "0.5",
                                      "--backend", "dask", "--dask-address", "tcp://127.0.0.1:1"])
    assert time.monotonic() - start < 10
    assert result.exit_code == 2 and result.stderr.count("\n") == 1
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:1" in result.stderr
    assert not (tmp_path / "x.nc").exists() and not (tmp_path / "x.nc.partial").exists()


def test_dask_address_needs_the_dask_backend():
    with pytest.raises(InvalidParameterError, match="^dask_address = .*backend='dask'"):
        check_engine("process", 2, "tcp://127.0.0.1:8786")
    result = CliRunner().invoke(app, ["sweep", "--out", "x.nc", "--dask-address", "tcp://h:1"])
    assert result.exit_code == 2 and "--dask-address" in result.stderr


def test_process_workers_never_exceed_the_chunks(tmp_path):
    """--jobs 16 on a one-chunk grid runs in this process: no pool is started."""
    s = sweep_to_file(tmp_path / "s.zarr", 0.5, XC, 1.0, jobs=16, progress=False)
    assert s.chunks == 1


def _boom(x: int) -> int:
    if x == 3:
        os.kill(os.getpid(), signal.SIGKILL)
    return x


def test_a_killed_worker_is_said_and_the_pool_stopped():
    with pytest.raises(UnderactError, match="a worker process died"):
        list(run_tasks(_boom, range(8), backend="process", jobs=2))


def test_closing_early_terminates_the_workers():
    import multiprocessing

    results = run_tasks(abs, range(100), backend="process", jobs=2)
    next(results)
    assert multiprocessing.active_children()
    results.close()
    deadline = time.monotonic() + 5.0  # reaped at once, or within seconds on a loaded machine
    while multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert multiprocessing.active_children() == []




#: A sweep of ~4 s on one core (the paper's chain), in chunks of 20,000 grasps.
SWEEP_ARGS = ["--radius", "0.1:0.9:0.04", "--xc-step", "0.005", "--torque-ratio", "0.1:3:0.05",
              "--chunk-size", "20000", "--quiet", "--mechanics", "paper"]


def _files(folder: Path) -> dict[str, tuple[int, int]]:
    """Every file under ``folder``: size and modification time [ns]."""
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in folder.rglob("*") if p.is_file()}


@pytest.mark.parametrize("backend", ["process", pytest.param("dask", marks=needs_dask)])
def test_workers_end_with_a_killed_parent_and_write_nothing_after(tmp_path, backend):
    """SIGKILL of ``underact sweep`` (2 local processes, or a local Dask cluster of 2) while
    it writes a .zarr store: within 5 s no process of the sweep is left, and not one file
    of the partial store changes after the parent died. Pins the death signal of the
    workers (:func:`process_pool`, :class:`LocalDask`): without it they lived on,
    re-parented, and wrote more chunks."""
    from conftest import session_processes

    out = tmp_path / "o.zarr"
    markers = tmp_path / "o.zarr.partial" / ".underact-chunks"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    proc = subprocess.Popen([sys.executable, "-m", "underact", "sweep", "-o", str(out), *SWEEP_ARGS,
                             "--backend", backend, "--jobs", "2"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not (markers.is_dir() and any(markers.iterdir())):
            assert proc.poll() is None and time.monotonic() < deadline, "no chunk written"
            time.sleep(0.01)
        assert len(session_processes(proc.pid)) >= 3  # the parent and two workers (+ scheduler)
        proc.kill()
        proc.wait()
        before = _files(out.with_name("o.zarr.partial"))
        deadline = time.monotonic() + 5.0
        while (left := session_processes(proc.pid)) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert left == [], f"processes of the killed sweep still alive: {left}"
        assert _files(out.with_name("o.zarr.partial")) == before
        assert not out.exists()
    finally:
        for pid in session_processes(proc.pid):
            os.kill(pid, signal.SIGKILL)
