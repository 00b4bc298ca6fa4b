"""Result files: NetCDF and Zarr round trips, attribute encoding, JSON records."""

from __future__ import annotations

import json
import math
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr
from typer.testing import CliRunner

from underact import __version__
from underact.cli import app
from underact.errors import InvalidParameterError, ResultFileError
from underact.io import (
    COMPLETE_ATTR,
    STORE_ATTR,
    check_output,
    read_dataset,
    read_result,
    replacing,
    write_dataset,
    write_json,
)
from underact.quality import best, quality
from underact.sweep import sweep


@pytest.fixture(scope="module")
def sweep_ds() -> xr.Dataset:
    ds = sweep([0.3, 0.7], np.round(np.arange(0, 0.5, 0.05), 10), [0.5, 2.0], scenario=["1", "2b"],
               backend="serial")
    ds.attrs.update(design={"rest_angles": [25.0, 45.0]}, note=None, checked=True)
    return ds


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_sweep_round_trip(tmp_path, sweep_ds, suffix):
    path = write_dataset(sweep_ds, tmp_path / f"sweep{suffix}")
    back = read_dataset(path)
    xr.testing.assert_identical(back, sweep_ds)
    assert back["success"].dtype == bool
    assert back.attrs["design"] == {"rest_angles": [25.0, 45.0]}
    assert back.attrs["note"] is None and back.attrs["checked"] is True
    assert back.attrs["underact_version"] == __version__


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_quality_round_trip(tmp_path, sweep_ds, suffix):
    qds = quality(sweep_ds.sel(scenario="1"), sigma=[1.5, 0.1])
    back = read_dataset(write_dataset(qds, tmp_path / f"quality{suffix}"))
    xr.testing.assert_identical(back, qds)


def test_version_added_when_missing(tmp_path):
    ds = xr.Dataset({"a": ("x", [1.0, 2.0])})
    assert read_dataset(write_dataset(ds, tmp_path / "a.nc")).attrs["underact_version"] == __version__
    assert "underact_version" not in ds.attrs


def test_bad_paths(tmp_path, sweep_ds):
    with pytest.raises(InvalidParameterError, match="path"):
        write_dataset(sweep_ds, tmp_path / "sweep.csv")
    with pytest.raises(ResultFileError, match=r"missing.nc: no such file"):
        read_dataset(tmp_path / "missing.nc")


@pytest.mark.parametrize(
    ("name", "allowed"),
    [("x.txt", "ending in .nc or .zarr"), ("nowhere/x.nc", "does not exist"),
     ("folder.nc", "a file name, not a folder")],
)
def test_check_output_before_any_work(tmp_path, name, allowed):
    (tmp_path / "folder.nc").mkdir()
    with pytest.raises(InvalidParameterError, match=rf"^--out = .* must be .*{allowed}"):
        check_output(tmp_path / name, "--out")
    assert check_output(tmp_path / "ok.zarr") == tmp_path / "ok.zarr"


def test_read_only_folder_is_refused(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        if os.access(folder, os.W_OK):
            pytest.skip("running as a user who can write anywhere")
        with pytest.raises(InvalidParameterError, match="writable"):
            check_output(folder / "x.nc")
    finally:
        folder.chmod(0o700)


def test_interrupted_write_keeps_the_earlier_file(tmp_path, sweep_ds, monkeypatch):
    """An exception (as an interrupt) inside the write leaves the earlier file whole, no temporary."""
    for suffix in (".nc", ".zarr"):
        path = write_dataset(sweep_ds, tmp_path / f"s{suffix}")

        def broken(*args, **kwargs):
            raise KeyboardInterrupt

        monkeypatch.setattr(xr.Dataset, "to_netcdf" if suffix == ".nc" else "to_zarr", broken)
        with pytest.raises(KeyboardInterrupt):
            write_dataset(sweep_ds.isel(r=[0]), path)
        monkeypatch.undo()
        xr.testing.assert_identical(read_dataset(path), sweep_ds)
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
            n for n in ("s.nc", "s.zarr") if (tmp_path / n).exists())


def _damage(tmp_path: Path, sweep_ds: xr.Dataset, case: str) -> Path:
    """A damaged or foreign file of each kind the readers must refuse."""
    nc, store = tmp_path / "d.nc", tmp_path / "d.zarr"
    if case == "empty":
        nc.write_bytes(b"")
        return nc
    if case == "text":
        nc.write_text("r,x_c\n0.5,0.1\n")
        return nc
    if case == "truncated":
        data = write_dataset(sweep_ds, nc).read_bytes()
        nc.write_bytes(data[: len(data) // 2])
        return nc
    if case == "foreign":
        xr.Dataset({"a": ("x", [1.0])}).to_netcdf(nc, engine="h5netcdf")
        return nc
    write_dataset(sweep_ds, store)
    if case == "chunk missing":
        next((store / "max_force").glob("0.*")).unlink()
    elif case == "no metadata":
        (store / ".zmetadata").unlink()
    elif case == "partial":
        zarr.open_group(str(store), mode="r+").attrs.update({STORE_ATTR: 4, COMPLETE_ATTR: 0})
        zarr.consolidate_metadata(str(store))
    elif case == "a file":
        shutil.rmtree(store)
        store.write_text("not a store")
    return store


DAMAGE = {"empty": "an empty file", "text": "not a readable NetCDF4 file",
          "truncated": "not a readable NetCDF4 file", "foreign": "not an underact result",
          "chunk missing": "chunk files missing in 'max_force'",
          "no metadata": "no consolidated metadata", "partial": "a partial sweep store",
          "a file": "not a Zarr store"}


@pytest.mark.parametrize("case", list(DAMAGE))
def test_damaged_files_are_refused_naming_the_file(tmp_path, sweep_ds, case):
    path = _damage(tmp_path, sweep_ds, case)
    with pytest.raises(ResultFileError) as err:
        read_dataset(path)
    assert str(err.value).startswith(f"{path}: ") and DAMAGE[case] in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("case", ["empty", "truncated", "chunk missing", "partial"])
def test_cli_readers_refuse_damaged_files(tmp_path, sweep_ds, case):
    path = _damage(tmp_path, sweep_ds, case)
    for args in (["best", str(path)], ["quality", str(path), "--out", str(tmp_path / "q.nc")]):
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 2, result.output
        assert result.stderr.count("\n") == 1 and str(path) in result.stderr
        assert DAMAGE[case] in result.stderr and "Traceback" not in result.output


def test_a_file_without_outcome_is_not_a_sweep(tmp_path, sweep_ds):
    path = write_dataset(sweep_ds.drop_vars("outcome"), tmp_path / "no-outcome.nc")
    with pytest.raises(ResultFileError, match="not an underact sweep or quality file"):
        read_result(path)
    assert read_result(write_dataset(sweep_ds, tmp_path / "ok.nc"))["outcome"].size


def test_write_json(tmp_path, sweep_ds):
    rec = best(quality(sweep_ds.sel(scenario="1")), 1.5)
    path = write_json(rec, tmp_path / "best.json")
    data = json.loads(path.read_text())
    assert data["underact_version"] == __version__
    assert data["sigma"] == 1.5 and len(data["per_size"]) == 2
    data = json.loads(write_json({"x": np.float32(0.5), "a": np.arange(2), "n": math.nan},
                                 tmp_path / "x.json").read_text())
    assert data["x"] == 0.5 and data["a"] == [0, 1] and math.isnan(data["n"])
    with pytest.raises(InvalidParameterError, match="obj"):
        write_json([1, 2], tmp_path / "list.json")


def _limited_sweep(out: Path, limit: int) -> subprocess.CompletedProcess[str]:
    """``underact sweep -o OUT`` with the file-size limit (``ulimit -f``) at ``limit`` bytes."""
    def limit_files() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[1] / "src")}
    return subprocess.run([sys.executable, "-m", "underact", "sweep", "-o", str(out),
                           "--radius", "0.1:0.9:0.1", "--torque-ratio", "0.1:3:0.05",
                           "--mechanics", "paper", "-q"], env=env, preexec_fn=limit_files,
                          capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize(("name", "limit"), [("x.nc", 100 * 1024), ("x.nc", 4096),
                                             ("x.zarr", 4096)])
def test_a_file_size_limit_is_one_line_and_keeps_the_earlier_result(tmp_path, sweep_ds, name,
                                                                     limit):
    """A sweep under ``ulimit -f`` (100 kB, 4 kB) into .nc and .zarr: exit 2, one line naming
    the user's file (not a temporary name), no segfault (HDF5 crashed on a failed write of
    the NetCDF file: exit 139), the earlier result at the path intact, no temporary file."""
    out = write_dataset(sweep_ds, tmp_path / name)
    before = read_dataset(out)
    done = _limited_sweep(out, limit)
    assert done.returncode == 2, (done.returncode, done.stderr[-2000:])
    line = done.stderr.strip()
    assert "\n" not in line and line.startswith(f"underact: error: {out}: cannot be written"), line
    assert ".tmp" not in line and ("File too large" in line or "file-size limit" in line), line
    xr.testing.assert_identical(read_dataset(out), before)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([name, name + ".partial"])


def test_replacing_names_the_destination_when_a_write_fails(tmp_path):
    """An OSError inside :func:`underact.io.replacing` (here: the block's write into a name
    that is a folder) is a ResultFileError naming the destination, and no temporary is left."""
    with pytest.raises(ResultFileError, match=r"h\.txt: cannot be written") as info:
        with replacing(tmp_path / "h.txt") as tmp:
            tmp.mkdir()
            (tmp / "x").mkdir()
            tmp.write_text("x")
    assert ".tmp" not in str(info.value)
    assert list(tmp_path.iterdir()) == []


#: Every command that writes, with each output option: its arguments around the path, and
#: whether the path is a file (else a folder of files).
WRITERS = {
    "grasp --out": (["grasp", "-r", "0.5", "--out"], [], "g.json", True),
    "grasp --plot": (["grasp", "-r", "0.5", "--plot"], [], "g.png", True),
    "grasp --animate": (["grasp", "-r", "0.5", "--frames", "3", "--animate"], [], "g.gif", True),
    "sweep --out": (["sweep", "--radius", "0.5", "--mechanics", "paper", "-q", "--out"], [],
                    "s.nc", True),
    "quality --out": (["quality", "SWEEP", "--out"], [], "q.nc", True),
    "design --out": (["design", "--radius", "0.5", "--coarse", "3", "--budget", "3", "-q",
                      "--out"], [], "d", False),
    "export-mjcf": (["export-mjcf"], ["--radius", "0.5"], "h.xml", True),
    "reproduce --out": (["reproduce", "--quick", "-q", "--out"], [], "r", False),
}
BAD_FILE_PATHS = ["missing/NAME", "readonly/NAME", "folder", "", "/", ".."]
BAD_FOLDER_PATHS = ["missing/NAME", "readonly/NAME", "file.txt", "/"]


@pytest.mark.parametrize("writer", WRITERS)
def test_every_writer_refuses_an_unwritable_path_before_the_work(writer, tmp_path, monkeypatch,
                                                                 sweep_ds):
    """Each output path of each command that writes, into a missing or read-only folder, a
    folder, '' or '/' (a file wanted), or a file or '/' where a folder is wanted: exit 2,
    one line naming the user's path, nothing printed on stdout (no work done) and nothing
    written. ``export-mjcf h.txt`` is refused too (XML in a .txt name). The read-only
    folder is one ``os.access`` says is not writable (these tests may run as root)."""
    before, after, name, is_file = WRITERS[writer]
    (tmp_path / "folder").mkdir()
    (tmp_path / "readonly").mkdir()
    (tmp_path / "file.txt").write_text("")
    sweep_file = write_dataset(sweep_ds, tmp_path / "given.nc")
    readonly, access = (tmp_path / "readonly").resolve(), os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if Path(p).resolve() == readonly
                        else access(p, mode, **kw))
    monkeypatch.chdir(tmp_path)
    bad = BAD_FILE_PATHS if is_file else BAD_FOLDER_PATHS
    cases = [p.replace("NAME", name) for p in bad] + (["h.txt"] if writer == "export-mjcf" else [])
    for path in cases:
        args = [str(sweep_file) if a == "SWEEP" else a for a in before] + [path, *after]
        listing = sorted(p.name for p in tmp_path.iterdir())
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 2, (path, result.output)
        assert result.stdout == "", (path, result.stdout)
        line = result.stderr.strip()
        assert "\n" not in line and line.startswith("underact: error: "), (path, line)
        assert repr(str(Path(path))) in line and ".tmp" not in line, (path, line)
        assert sorted(p.name for p in tmp_path.iterdir()) == listing, path


def _cf_outcomes(ds: xr.Dataset) -> dict[int, str]:
    """The outcome names of a file's codes as a CF reader takes them from the attributes."""
    attrs = ds["outcome"].attrs
    return dict(zip(attrs["flag_values"].tolist(), attrs["flag_meanings"].split(), strict=True))


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
@pytest.mark.parametrize("writer", ["write_dataset", "sweep_to_file"])
def test_outcome_flags_are_cf_numeric_arrays(tmp_path, suffix, writer):
    """``outcome``'s CF ``flag_values`` in a written file (read raw, without underact) is a
    numeric array of the variable's dtype, not a JSON string with underact's own marker: a
    CF reader (cf-xarray, or ``zip(flag_values, flag_meanings.split())``) names the
    outcomes. Before, a sweep consolidated into NetCDF held the JSON string '[0, 1, ...]'."""
    from underact import Outcome
    from underact.sweep import sweep_to_file

    path = tmp_path / f"s{suffix}"
    grid = ([0.3, 0.7], np.round(np.arange(0, 0.5, 0.05), 10), [0.5, 2.0])
    if writer == "write_dataset":
        write_dataset(sweep(*grid, mechanics="paper", backend="serial"), path)
    else:
        sweep_to_file(path, *grid, mechanics="paper", backend="serial", progress=False)
    raw = (xr.open_dataset(path, engine="h5netcdf") if suffix == ".nc" else xr.open_zarr(path))
    with raw:
        flags = raw["outcome"].attrs["flag_values"]
        if suffix == ".nc":  # Zarr keeps attributes as JSON, where a list is its array
            assert isinstance(flags, np.ndarray) and flags.dtype == raw["outcome"].dtype
        assert "flag_values" not in str(raw.attrs.get("underact_json_attrs", ""))
        names = dict(zip(np.asarray(flags).tolist(), raw["outcome"].attrs["flag_meanings"].split(),
                         strict=True))
        assert names == {o.value: o.name.lower() for o in Outcome}
        cf_xarray = pytest.importorskip("cf_xarray")
        assert cf_xarray is not None
        decoded = raw["outcome"].load().cf == "success"
        np.testing.assert_array_equal(decoded, raw["success"].values)
    assert _cf_outcomes(read_dataset(path)) == names


def test_old_json_string_flags_still_read(tmp_path, sweep_ds):
    """A file of an earlier version, with ``flag_values`` a JSON string listed in
    ``underact_json_attrs``, reads with the numeric array of the outcome dtype."""
    old = sweep_ds.copy()
    old["outcome"].attrs.update(flag_values=json.dumps(old["outcome"].attrs["flag_values"].tolist()),
                                underact_json_attrs="flag_values")
    path = tmp_path / "old.nc"
    old.attrs = {"underact_version": "0.3.0"}
    old.to_netcdf(path, engine="h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as raw:
        assert isinstance(raw["outcome"].attrs["flag_values"], str)
    back = read_dataset(path)
    assert back["outcome"].attrs["flag_values"].dtype == np.int8
    assert _cf_outcomes(back)[0] == "success"


DAMAGE_GRID = ([0.3, 0.7], np.round(np.arange(0, 0.5, 0.05), 10), [0.5, 2.0])


@pytest.fixture(scope="module")
def stores(tmp_path_factory) -> dict[str, Path]:
    """A sweep written chunk by chunk to .zarr and to .nc (with checksums)."""
    from underact.sweep import sweep_to_file

    folder = tmp_path_factory.mktemp("stores")
    return {s: sweep_to_file(folder / f"s{s}", *DAMAGE_GRID, mechanics="paper", backend="serial",
                             progress=False, chunk_size=20).path for s in (".zarr", ".nc")}


def _damaged(values: np.ndarray, how: str) -> np.ndarray | None:
    """``values`` damaged as ``how`` says; None where that damage does not apply to the dtype."""
    out = values.copy()
    if how == "nan" and out.dtype.kind == "f" and np.isfinite(out).any():
        out.flat[np.flatnonzero(np.isfinite(out))[0]] = np.nan
    elif how == "code" and out.dtype.kind in "iu":
        out.flat[0] = 99
    elif how == "invert" and out.dtype.kind == "b":
        out = ~out
    else:
        return None
    return out


def _damage_zarr(path: Path, name: str, how: str) -> bool:
    array = zarr.open_array(str(path / name), mode="r+", zarr_format=2)
    if how == "flip":
        chunk = sorted(f for f in (path / name).iterdir() if not f.name.startswith("."))[-1]
        data = bytearray(chunk.read_bytes())
        data[-1] ^= 0xFF
        chunk.write_bytes(bytes(data))
        return True
    damaged = _damaged(array[...], how)
    if damaged is not None:
        array[...] = damaged
    return damaged is not None


def _damage_netcdf(path: Path, name: str, how: str) -> bool:
    import h5py

    with h5py.File(path, "r+") as f:
        data = f[name]
        if how == "flip":
            offset = data.id.get_offset()
            size = data.id.get_storage_size()
        else:
            damaged = _damaged(data[...].astype(bool) if data.attrs.get("dtype") == b"bool"
                              or data.attrs.get("dtype") == "bool" else data[...], how)
            if damaged is None:
                return False
            data[...] = damaged
            return True
    raw = bytearray(path.read_bytes())
    raw[offset + size - 1] ^= 0xFF
    path.write_bytes(bytes(raw))
    return True


def _variables(path: Path) -> list[str]:
    return list(read_dataset(path).data_vars)


@pytest.mark.parametrize("suffix", [".zarr", ".nc"])
@pytest.mark.parametrize("how", ["flip", "nan", "code", "invert"])
def test_damaged_content_is_refused_naming_the_variable(stores, tmp_path, suffix, how):
    """Each data variable of a sweep file, damaged in turn: its last byte flipped, a NaN, an
    unknown outcome code (99), ``success`` inverted. Every one is refused with a
    ResultFileError naming the file and the variable (its checksum, or the invariants);
    before, ``underact best`` read them (a flipped ``success`` byte changed its warnings)."""
    tried = 0
    for name in _variables(stores[suffix]):
        path = tmp_path / f"{name}-{how}{suffix}"
        (shutil.copytree if suffix == ".zarr" else shutil.copy)(stores[suffix], path)
        if not (_damage_zarr if suffix == ".zarr" else _damage_netcdf)(path, name, how):
            continue
        tried += 1
        with pytest.raises(ResultFileError) as info:
            read_dataset(path)
        message = str(info.value)
        assert message.startswith(f"{path}: ") and repr(name) in message, message
    assert tried >= 1


@pytest.mark.parametrize("how", ["nan", "code", "invert", "incomplete"])
def test_old_files_without_checksums_still_checked_by_invariants(stores, tmp_path, how):
    """A file of an earlier version (no checksums) still reads when intact, and is refused
    when its content breaks a sweep's invariants: a NaN ``max_force`` where the grasp
    enveloped, an unknown outcome code, ``success`` inverted, ``underact_complete = 0``."""
    import h5py

    path = tmp_path / "old.nc"
    shutil.copy(stores[".nc"], path)
    with h5py.File(path, "r+") as f:
        for name in f:
            f[name].attrs.pop("underact_sha256", None)
    intact = read_dataset(path)
    target = {"nan": "max_force", "code": "outcome", "invert": "success"}.get(how)
    with h5py.File(path, "r+") as f:
        if target is None:
            f.attrs["underact_complete"] = 0
        else:
            values = intact[target].values
            if how == "nan":  # where the grasp enveloped the object
                values = values.copy()
                values[intact["success"].values] = np.nan
            else:
                values = _damaged(values, how)
            f[target][...] = values
    with pytest.raises(ResultFileError, match=rf"old\.nc: .*{target or 'underact_complete'}"):
        read_dataset(path)


def test_best_refuses_a_damaged_store_in_one_line(stores, tmp_path):
    """``underact best`` on a store whose ``success`` chunk has a flipped byte: exit 2, one
    line naming the store and the variable (before: exit 0)."""
    path = tmp_path / "s.zarr"
    shutil.copytree(stores[".zarr"], path)
    _damage_zarr(path, "success", "flip")
    result = CliRunner().invoke(app, ["best", str(path)])
    assert result.exit_code == 2
    line = result.stderr.strip()
    assert "\n" not in line and str(path) in line and "'success'" in line, line
