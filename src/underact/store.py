"""Chunked sweep stores: a Zarr (format 2) folder written chunk by chunk, resumable.

A store is created with its full coordinates, its attributes and empty data
variables (:func:`create`); each task then writes its own region of every
variable (:func:`write_region`) and a completion marker
(``.underact-chunks/<index>``, :func:`mark_done`). The store's attributes
record the request it was made for (:func:`request_record`), the number of
chunks (``underact_chunks``) and, only once every chunk is written and the
metadata consolidated, ``underact_complete = True`` (:func:`finalize`).
:func:`underact.io.read_dataset` refuses a store without it.

A sweep to ``s.zarr`` is written to ``s.zarr.partial`` and moved into place
when complete, so an earlier result at ``s.zarr`` is replaced only by a
complete one; a sweep to ``x.nc`` is consolidated from ``x.nc.partial`` into
NetCDF under a temporary name, then moved into place. While a process writes a
sweep to ``out`` it holds ``out.lock`` (:func:`locked`), and a second writer is refused.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, cast

import numpy as np
import xarray as xr

from . import __version__
from .errors import ResultFileError
from .io import (
    CHECKSUM_ATTR,
    COMPLETE_ATTR,
    PARTIAL,
    STORE_ATTR,
    _decode_attrs,
    _encode_attrs,
    _map_attrs,
    _plain,
    _remove,
    digest,
    move_into_place,
    write_dataset,
)

#: Folder of completion markers inside a store, one empty file per finished chunk.
MARKERS = ".underact-chunks"
#: Attribute holding the request (JSON) a store was made for.
REQUEST_ATTR = "underact_request"


#: Suffix of the lock file beside a sweep's destination while a process writes it.
LOCK = ".lock"


def lock_path(out: Path) -> Path:
    """The lock file of a sweep to ``out``: ``out`` + :data:`LOCK`, holding the writer's PID."""
    return out.with_name(out.name + LOCK)


def _holder(fd: int) -> str:
    os.lseek(fd, 0, os.SEEK_SET)
    text = os.read(fd, 32).decode(errors="replace").strip()
    return text if text.isdigit() else "unknown"


@contextlib.contextmanager
def locked(out: Path) -> Iterator[Path]:
    """Hold the lock of the sweep to ``out`` while the block runs; refuse it if held.

    The lock is an advisory ``flock`` on :func:`lock_path`, which holds the PID of its
    holder. The kernel releases it when the holder ends however it ends, so a lock file
    left by a killed process (a stale lock of a dead PID) is taken over; the file is
    removed when the block ends.

    Raises
    ------
    ResultFileError
        At once, naming ``out`` and the holder's PID, while another process holds it.
    """
    path = lock_path(out)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise ResultFileError(out, f"is being written by another underact process "
                                       f"(PID {holder}, lock {path.name}); wait for it or "
                                       "stop it") from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # its holder removed that file as we opened it: lock the new one
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield path
    finally:
        path.unlink(missing_ok=True)
        os.close(fd)


def partial_path(out: Path) -> Path:
    """The store a sweep to ``out`` is written into before it is complete."""
    return out.with_name(out.name + PARTIAL)


def model_fingerprint() -> str:
    """SHA-256 of the model kernels' source, so a changed model never reuses a result."""
    from . import core

    digest = hashlib.sha256()
    for path in sorted(Path(core.__file__).parent.rglob("*.py")):
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def axis_digest(values: np.ndarray) -> dict[str, Any]:
    """Size, end points and SHA-256 of a grid axis: what identifies it in a request."""
    v = np.ascontiguousarray(values)
    return {"size": int(v.size), "first": _plain(v[0]), "last": _plain(v[-1]),
            "sha256": hashlib.sha256(v.tobytes()).hexdigest()[:16]}


def request_record(parameters: Mapping[str, Any]) -> dict[str, Any]:
    """The request a store is made for: ``parameters`` plus version and model fingerprint."""
    return {**_plain(dict(parameters)), "underact_version": __version__,
            "model_fingerprint": model_fingerprint()}


def _json_attrs(attrs: Mapping[str, Any]) -> dict[str, Any]:
    return {k: _plain(v) for k, v in _encode_attrs(attrs).items()}


def create(path: Path, schema: xr.Dataset, sizes: Mapping[str, int], coords: Mapping[str, Any],
           chunks: Mapping[str, int], request: Mapping[str, Any], n_chunks: int) -> None:
    """Create an empty store: coordinates, attributes and unwritten data variables.

    Parameters
    ----------
    path : the store folder (replaced if it exists).
    schema : a small Dataset with the variables (dims, dtype, attrs) and global attributes.
    sizes : full size of each dimension.
    coords : full coordinate of each dimension (a DataArray or (dim, values, attrs)).
    chunks : chunk length of each dimension (missing: whole).
    request : what the store is made for (:func:`request_record`).
    n_chunks : number of chunks (tasks) to write.
    """
    import zarr

    _remove(path)
    xr.Dataset(coords=dict(coords)).to_zarr(path, mode="w", zarr_format=2, consolidated=False)
    group = zarr.open_group(str(path), mode="r+", zarr_format=2)
    for name, var in schema.data_vars.items():
        dims = [str(d) for d in var.dims]
        group.create_array(
            str(name), shape=tuple(sizes[d] for d in dims),
            chunks=tuple(chunks.get(d, sizes[d]) for d in dims),
            dtype=var.dtype, fill_value=np.nan if var.dtype.kind == "f" else None,
            attributes={"_ARRAY_DIMENSIONS": dims, **_json_attrs(var.attrs)})
    attrs = {**schema.attrs, REQUEST_ATTR: json.dumps(request, sort_keys=True),
             STORE_ATTR: n_chunks, COMPLETE_ATTR: 0}
    group.attrs.update(_json_attrs(attrs))
    (path / MARKERS).mkdir()


def write_region(path: str | Path, region: Mapping[str, slice], ds: xr.Dataset) -> None:
    """Write every data variable of ``ds`` into its region of the store (a pure task's output)."""
    import zarr

    with zarr.config.set({"array.write_empty_chunks": True}):
        group = zarr.open_group(str(path), mode="r+", zarr_format=2)
        for name, var in ds.data_vars.items():
            array = cast(zarr.Array, group[str(name)])
            array[tuple(region.get(str(d), slice(None)) for d in var.dims)] = var.values


def discard(path: Path) -> None:
    """Remove a store (or file) if it exists."""
    _remove(path)


def mark_done(path: str | Path, index: int) -> None:
    """Record chunk ``index`` as complete (after its data are written)."""
    (Path(path) / MARKERS / str(index)).touch()


def done(path: Path) -> set[int]:
    """Indices of the chunks recorded complete (all, once the store is marked complete)."""
    import zarr

    folder = path / MARKERS
    if folder.is_dir():
        return {int(p) for p in os.listdir(folder) if p.isdigit()}
    attrs = zarr.open_group(str(path), mode="r", zarr_format=2).attrs.asdict()
    return set(range(int(cast(int, attrs[STORE_ATTR])))) if attrs.get(COMPLETE_ATTR) == 1 else set()


def _attributes(path: Path) -> dict[str, Any]:
    if path.suffix == ".nc":
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            return _decode_attrs(ds.attrs)
    import zarr

    return dict(zarr.open_group(str(path), mode="r", zarr_format=2).attrs.asdict())


def stored_request(path: Path) -> dict[str, Any] | None:
    """The request a store (or a NetCDF file made from one) was made for; None if none."""
    try:
        return dict(json.loads(_attributes(path)[REQUEST_ATTR]))
    except Exception:  # missing, foreign or damaged: not a result to resume
        return None


def differences(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """Names of the request entries that differ (parameters one level down)."""
    names = []
    for key in sorted(set(old) | set(new)):
        a, b = old.get(key), new.get(key)
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            names += [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
        elif a != b:
            names.append(key)
    return names


def resumable(path: Path, request: Mapping[str, Any]) -> bool:
    """Whether ``path`` is a partial store to resume for ``request``.

    False if there is none, or only a store interrupted before its metadata
    were written (it is started again).

    Raises
    ------
    ResultFileError
        For a store made for another request, naming what differs.
    """
    return _made_for(path, request, "start again")


def is_complete_for(path: Path, request: Mapping[str, Any]) -> bool:
    """Whether ``path`` is a complete result made for ``request``.

    Raises
    ------
    ResultFileError
        For a result made for another request, naming what differs.
    """
    return _made_for(path, request, "replace it") and _attributes(path).get(COMPLETE_ATTR) == 1


def _made_for(path: Path, request: Mapping[str, Any], rerun: str) -> bool:
    """Whether ``path`` records ``request`` (False if it records none); another request is refused."""
    old = stored_request(path)
    if old is None:
        return False
    # The version is in the request and, as the label the finished file keeps, in the
    # attributes: either differing from this version's refuses the file.
    versions = {str(old.get("underact_version")), str(_attributes(path).get("underact_version"))}
    if versions != {__version__}:
        other = ", ".join(sorted(versions - {__version__}))
        raise ResultFileError(path, f"was written by underact {other}, this is {__version__}; "
                                    f"rerun without --resume to {rerun}")
    changed = differences(old, dict(request))
    if changed:
        raise ResultFileError(path, f"was made for another request (differs in {', '.join(changed)}); "
                                    f"rerun without --resume to {rerun}")
    return True


def finalize(path: Path, out: Path) -> None:
    """Mark a fully written store complete and move it to ``out`` (``.zarr`` or ``.nc``).

    Raises
    ------
    ResultFileError
        If some chunk is not recorded complete.
    """
    import zarr

    group = zarr.open_group(str(path), mode="r+", zarr_format=2)
    total, finished = int(cast(int, group.attrs[STORE_ATTR])), len(done(path))
    if finished < total:
        raise ResultFileError(path, f"{finished} of {total} chunks done")
    group.attrs[COMPLETE_ATTR] = 1
    _remove(path / MARKERS)
    if out.suffix == ".zarr":  # a NetCDF file gets its checksums as it is written
        for name, array in group.arrays():
            if name not in cast(list[str], array.attrs.get("_ARRAY_DIMENSIONS", [])):  # data
                array.attrs[CHECKSUM_ATTR] = digest(array)
    zarr.consolidate_metadata(str(path), zarr_format=2)
    if out.suffix == ".zarr":
        move_into_place(path, out)
        return
    with xr.open_zarr(path, consolidated=True) as ds:
        write_dataset(_map_attrs(ds, _decode_attrs), out)
    _remove(path)
