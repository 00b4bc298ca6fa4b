"""Chunked sweeps to files: identical to in-memory sweeps, resumable, refused when partial or changed."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import underact.sweep as sw
from underact import store
from underact.errors import Interrupted, InvalidParameterError, ResultFileError
from underact.io import read_dataset
from underact.quality import quality
from underact.store import partial_path
from underact.sweep import Reduction, plan, sweep, sweep_to_file

R = [0.1, 0.5, 0.9]
XC = np.round(np.arange(0.0, 0.9, 0.05), 10)
TAU = [0.3, 1.0, 2.5]
KW = {"scenario": ["1", "2"], "side_contact": ["fail", "wrap"], "friction": [0.5, 2.0],
      "mechanics": "paper"}
#: Attributes only a file has: the request it was made for and its chunk bookkeeping.
FILE_ATTRS = ("underact_request", "underact_chunks", "underact_complete")


@pytest.fixture(scope="module")
def reference() -> xr.Dataset:
    return sweep(R, XC, TAU, backend="serial", **KW)


def _same(got: xr.Dataset, want: xr.Dataset) -> None:
    """Bit-identical values, coordinates and attributes, beside the file's own attributes."""
    assert set(FILE_ATTRS) <= set(got.attrs)
    xr.testing.assert_identical(got.drop_attrs(deep=False).assign_attrs(
        {k: v for k, v in got.attrs.items() if k not in FILE_ATTRS}), want)


def test_x_cmax_joined_across_chunks_that_split_x_c(tmp_path):
    """Chunks of 4 grasps cut the x_c axis (18 offsets): x_cmax is joined afterwards."""
    kw = {"scenario": ["1", "2"], "backend": "serial"}
    out = sweep_to_file(tmp_path / "s.zarr", 0.5, XC, [0.3, 2.5], chunk_size=4, progress=False,
                        **kw).path
    assert not plan(0.5, XC, [0.3, 2.5], chunk_size=4).x_c_whole
    want = sweep(0.5, XC, [0.3, 2.5], **kw)
    assert np.isnan(want["x_cmax_strict"]).any() and np.isfinite(want["x_cmax"]).any()
    _same(read_dataset(out), want)


@pytest.mark.parametrize(("chunk_size", "suffix", "backend"),
                         [(None, ".zarr", "serial"), (37, ".nc", "serial"), (37, ".zarr", "process")])
def test_file_sweep_equals_memory_sweep(tmp_path, reference, chunk_size, suffix, backend):
    """Any chunk size, format and backend: bit-identical values."""
    out = tmp_path / f"s{suffix}"
    summary = sweep_to_file(out, R, XC, TAU, chunk_size=chunk_size, backend=backend, jobs=2,
                            progress=False, **KW)
    assert summary.grasps == reference["outcome"].size and summary.computed == summary.chunks
    _same(read_dataset(out), reference)
    assert not partial_path(out).exists()


def test_chunks_carry_their_own_slice_of_the_axes():
    p = plan(0.5, np.round(np.arange(0, 1, 1e-4), 10), 1.0, chunk_size=1000)
    assert p.n_chunks == 10 and not p.x_c_whole
    chunk = p.chunk(3)
    np.testing.assert_array_equal(chunk.values["x_c"], p.axes["x_c"][3000:4000])
    assert chunk.fixed["r"] == 0.5 and chunk.shape == (1000,)


def test_every_design_parameter_can_be_swept(tmp_path):
    axes = {"rest_proximal": [20.0, 30.0], "rest_distal": [40.0, 50.0], "stiffness_ratio": [0.5, 1.0],
            "skin_stiffness": [500.0, 1000.0], "friction": [1.0, 2.0], "force_limit": [0.5, 1.0],
            "travel": [0.0, 0.05]}
    out = sweep_to_file(tmp_path / "d.zarr", 0.5, XC[:6], 1.0, scenario="1a", backend="serial",
                        progress=False, **axes).path
    ds = read_dataset(out)
    assert {d: ds.sizes[d] for d in axes} == dict.fromkeys(axes, 2)
    _same(ds, sweep(0.5, XC[:6], 1.0, scenario="1a", backend="serial", **axes))


def test_mechanics_is_a_choice_recorded_and_passed_to_the_kernel(monkeypatch):
    seen = []
    real = sw.grasp_batch

    def spy(*args, **kwargs):
        seen.append(kwargs["mechanics"])
        return real(*args, **kwargs)

    monkeypatch.setattr(sw, "grasp_batch", spy)
    ds = sweep(0.5, XC, 1.0, mechanics="paper", backend="serial")
    assert ds.attrs["mechanics"] == "paper" and set(seen) == {"paper"}
    with pytest.raises(InvalidParameterError, match="^mechanics = "):
        sweep(0.5, XC, 1.0, mechanics="springs", backend="serial")


def test_reduce_quality_keeps_only_the_quality(tmp_path):
    red = Reduction(sigma=(1.5, 0.1), x_t=(0.0, 0.2, 0.4), range_rule="strict")
    want = quality(sweep(R, XC, TAU, scenario=["1", "2"], backend="serial"), sigma=[1.5, 0.1],
                   x_t=[0.0, 0.2, 0.4], range_rule="strict")
    runs = [read_dataset(sweep_to_file(tmp_path / f"q{i}.zarr", R, XC, TAU, scenario=["1", "2"],
                                       reduce="quality", reduction=red, chunk_size=size,
                                       backend=backend, jobs=2, progress=False).path)
            for i, (size, backend) in enumerate([(2, "serial"), (2, "process"), (None, "serial")])]
    assert set(runs[0].data_vars) == set(want.data_vars) and "outcome" not in runs[0]
    assert runs[0].attrs["range_rule"] == "strict"
    xr.testing.assert_identical(runs[0], runs[1].assign_attrs(runs[0].attrs))  # bit for bit
    for name in want.data_vars:  # a chunk's matrix product may round differently: 1 ulp
        np.testing.assert_allclose(runs[2][name], want[name].transpose(*runs[2][name].dims),
                                   rtol=1e-14, atol=0)
    np.testing.assert_array_equal(runs[2]["x_cmax"], want["x_cmax"])


def test_reduce_needs_x_c_swept(tmp_path):
    with pytest.raises(InvalidParameterError, match="^x_c = "):
        sweep_to_file(tmp_path / "q.zarr", R, 0.1, TAU, reduce="quality", backend="serial")
    with pytest.raises(InvalidParameterError, match="^reduce = "):
        sweep_to_file(tmp_path / "q.zarr", R, XC, TAU, reduce="mean", backend="serial")


def _interrupt_after(monkeypatch, n: int) -> None:
    """Make the n+1-th chunk task raise KeyboardInterrupt (as a SIGINT would)."""
    calls = []
    real = sw.write_chunk

    def task(t):
        if len(calls) == n:
            raise KeyboardInterrupt
        calls.append(t)
        return real(t)

    monkeypatch.setattr(sw, "write_chunk", task)


def test_interrupt_then_resume_gives_the_uninterrupted_result(tmp_path, monkeypatch, reference):
    out = tmp_path / "s.zarr"
    earlier = sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", progress=False)
    before = read_dataset(earlier.path)
    _interrupt_after(monkeypatch, 5)
    with pytest.raises(Interrupted, match=r"^interrupted; 5 of 36 chunks done; rerun with --resume$"):
        sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", progress=False, **KW)
    monkeypatch.undo()
    xr.testing.assert_identical(read_dataset(out), before)  # the earlier result is intact
    with pytest.raises(ResultFileError, match="a partial sweep store"):
        read_dataset(partial_path(out))
    summary = sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", progress=False,
                            resume=True, **KW)
    assert (summary.chunks, summary.computed) == (36, 31)
    _same(read_dataset(out), reference)
    again = sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", progress=False,
                          resume=True, **KW)
    assert again.computed == 0


def test_resume_refuses_a_changed_request(tmp_path, monkeypatch):
    out = tmp_path / "s.nc"
    _interrupt_after(monkeypatch, 2)
    with pytest.raises(Interrupted):
        sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", progress=False)
    monkeypatch.undo()
    with pytest.raises(ResultFileError, match=r"s\.nc\.partial: was made for another request "
                                              r"\(differs in torque_ratio\)"):
        sweep_to_file(out, R, XC, [0.3, 1.0], chunk_size=40, backend="serial", resume=True)
    with pytest.raises(ResultFileError, match=r"differs in friction"):
        sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", resume=True, friction=1.0)
    sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", resume=True, progress=False)
    with pytest.raises(ResultFileError, match=r"s\.nc: was made for another request"):
        sweep_to_file(out, R, XC, [0.3], backend="serial", resume=True)


def test_memory_stays_bounded_on_a_grid_too_large_to_hold(tmp_path):
    """10^7 grasps (90 MB of results held whole) in a subprocess; a stand-in kernel keeps it quick.

    The store path holds one chunk (about 1.6e5 grasps, 1.4 MB of results)
    at a time, so its peak resident size grows by far less than the grid.
    """
    script = textwrap.dedent(f"""
        import json, resource, numpy as np
        import underact.sweep as sw
        def stand_in(choices, values):
            n = max(np.size(v) for v in values.values())
            return sw.Grasps(np.zeros(n, np.int8), np.ones(n), np.zeros(n, np.float32))
        sw.grasps = stand_in
        sw.sweep_to_file({str(tmp_path / 'w.zarr')!r}, [0.5], [0.0, 0.1], [1.0], backend="serial",
                         progress=False)
        base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        s = sw.sweep_to_file({str(tmp_path / 'm.zarr')!r}, np.linspace(0.1, 0.9, 100),
                             np.round(np.arange(0, 1.0, 0.001), 10), np.linspace(0.1, 3, 100),
                             backend="serial", progress=False)
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(json.dumps({{"grasps": s.grasps, "chunks": s.chunks, "growth": peak - base}}))
    """)
    out = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True, text=True)
    m = json.loads(out.stdout)
    whole = m["grasps"] * 9 / 2**20  # MiB of outcome + max_force held in memory
    assert m["grasps"] == 10**7 and m["chunks"] == 100
    assert m["growth"] < 40 < whole / 2


def test_a_second_writer_is_refused_naming_the_holder(tmp_path):
    """While one holder has the lock of a destination, another is refused at once with the
    path and the holder's PID (flock locks open files: a second open in this process
    conflicts as another process would); once released, the file is gone and it is free."""
    out = tmp_path / "cc.zarr"
    with store.locked(out) as lock:
        assert lock.read_text() == f"{os.getpid()}\n"
        with pytest.raises(ResultFileError, match=rf"cc\.zarr: .*PID {os.getpid()}"):
            with store.locked(out):
                pass
    assert not lock.exists()
    with store.locked(out):
        pass


def test_a_stale_lock_of_a_dead_process_is_taken_over(tmp_path):
    """A lock file left by a killed writer (its PID dead, nothing holding the lock) does not
    block a sweep, which takes it over and removes it when done."""
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    out = tmp_path / "s.zarr"
    store.lock_path(out).write_text(f"{dead.pid}\n")
    sweep_to_file(out, R, XC, TAU, backend="serial", progress=False, mechanics="paper")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.zarr"]


def test_two_sweeps_of_one_destination_at_once(tmp_path):
    """Two ``underact sweep -o cc.zarr`` (or ``.nc``) at once: the second is refused before
    any work, exit 2, one line naming the path and the first one's PID; the first completes.
    The first is paused (SIGSTOP) once its store exists, so it is surely still writing."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    # 5 x 201 x 59 grasps in 3 chunks: the store exists well before the first chunk is done
    args = ["--radius", "0.1:0.9:0.2", "--xc-step", "0.005", "--torque-ratio", "0.1:3:0.05",
            "--chunk-size", "20000", "--quiet", "--mechanics", "paper", "--backend", "serial"]
    for name in ("cc.zarr", "cc.nc"):
        out = tmp_path / name
        first = subprocess.Popen([sys.executable, "-m", "underact", "sweep", "-o", str(out),
                                  *args], env=env, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 120
        while not (out.with_name(name + ".partial") / ".underact-chunks").is_dir():
            assert first.poll() is None and time.monotonic() < deadline, first.stderr
            time.sleep(0.01)
        first.send_signal(signal.SIGSTOP)
        second = subprocess.run([sys.executable, "-m", "underact", "sweep", "-o", str(out), *args],
                                env=env, capture_output=True, text=True, timeout=60)
        first.send_signal(signal.SIGCONT)
        assert second.returncode == 2, second.stderr
        assert second.stderr.count("\n") == 1 and str(out) in second.stderr, second.stderr
        assert f"PID {first.pid}" in second.stderr, second.stderr
        assert first.wait(timeout=120) == 0, first.stderr.read() if first.stderr else ""
        got = read_dataset(out)
        assert int(got["success"].sum()) > 0 and got.attrs["underact_complete"] == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cc.nc", "cc.zarr"]


@pytest.mark.parametrize("where", ["label", "request"])
def test_resume_refuses_a_store_of_another_version(tmp_path, monkeypatch, where):
    """A partial store written by another underact version, by its label (the attribute the
    finished file keeps) or by the version in its request, is refused by name; before, the
    label was not compared and the finished store was labelled with the other version."""
    import zarr

    from underact import __version__

    out = tmp_path / "s.zarr"
    _interrupt_after(monkeypatch, 2)
    with pytest.raises(Interrupted):
        sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", progress=False)
    monkeypatch.undo()
    group = zarr.open_group(str(partial_path(out)), mode="r+", zarr_format=2)
    if where == "label":
        group.attrs["underact_version"] = "0.3.0"
    else:
        request = json.loads(str(group.attrs["underact_request"]))
        group.attrs["underact_request"] = json.dumps({**request, "underact_version": "0.3.0"})
    with pytest.raises(ResultFileError, match=rf"s\.zarr\.partial: was written by underact "
                                              rf"0\.3\.0, this is {re.escape(__version__)}"):
        sweep_to_file(out, R, XC, TAU, chunk_size=40, backend="serial", resume=True)
    assert not out.exists()
