"""Result files: NetCDF4 (``.nc``) and Zarr (``.zarr``) Datasets, JSON summaries.

Every file records the package version (``underact_version``) next to the
parameters it was computed with. NetCDF and Zarr attributes hold only
numbers, strings and arrays; other attribute values (dicts, lists of
strings, booleans, None) are written as JSON strings and listed in the
``underact_json_attrs`` attribute so :func:`read_dataset` restores them.

Every file is written under a temporary name beside its destination and
moved into place when complete (:func:`replacing`), so an interrupted write
never leaves a file that looks finished nor damages an earlier result.
Readers refuse missing, empty, truncated, foreign, partial and chunk-missing
files with a :class:`~underact.errors.ResultFileError` naming the file.
"""

from __future__ import annotations

import errno
import hashlib
import json
import math
import os
import resource
import shutil
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from . import __version__
from .errors import InvalidParameterError, ResultFileError

JSON_ATTRS = "underact_json_attrs"
SUFFIXES = (".nc", ".zarr")
#: Attribute of a chunked sweep store (:mod:`underact.store`): 1 once every chunk is written, else 0.
COMPLETE_ATTR = "underact_complete"
#: Attribute naming a chunked sweep store and how many chunks it has.
STORE_ATTR = "underact_chunks"
#: Suffix of a sweep store still being written, beside its destination.
PARTIAL = ".partial"


def _plain(value: Any) -> Any:
    """JSON-compatible copy of ``value`` (NumPy scalars and arrays, dataclasses)."""
    if is_dataclass(value) and not isinstance(value, type):
        return _plain(asdict(value))
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def _needs_json(value: Any) -> bool:
    if isinstance(value, bool | np.bool_) or value is None:
        return True
    if isinstance(value, str | int | float | np.number):
        return False
    return not (isinstance(value, np.ndarray) and value.dtype.kind in "iuf")


def _encode_attrs(attrs: Mapping[str, Any]) -> dict[str, Any]:
    out = {k: (json.dumps(_plain(v)) if _needs_json(v) else v) for k, v in attrs.items()}
    names = [k for k, v in attrs.items() if _needs_json(v)]
    if names:
        out[JSON_ATTRS] = " ".join(names)
    return out


def _decode_attrs(attrs: Mapping[str, Any]) -> dict[str, Any]:
    names = str(attrs.get(JSON_ATTRS, "")).split()
    return {k: (json.loads(v) if k in names else v) for k, v in attrs.items() if k != JSON_ATTRS}


#: The CF attribute of a flag variable listing its codes: a numeric array of the variable's
#: dtype in every file (older files hold a JSON string, or a list in a sweep's NetCDF).
FLAG_VALUES = "flag_values"


def _cf_flags(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` (a shallow copy) with every ``flag_values`` an array of its variable's dtype
    (of integers, as they are, on a variable that is not of integers)."""
    out = ds.copy()
    for name, var in out.variables.items():
        values = var.attrs.get(FLAG_VALUES)
        if values is not None:
            codes = np.asarray(json.loads(values) if isinstance(values, str) else values,
                               dtype=var.dtype if var.dtype.kind in "iu" else None)
            out.variables[name].attrs = {**var.attrs, FLAG_VALUES: codes}
    return out


#: Attribute of every data variable of a file: :func:`digest` of its values when written.
CHECKSUM_ATTR = "underact_sha256"
#: Elements hashed at a time, so a variable larger than memory is read piece by piece.
HASH_SLAB = 2**22


def digest(values: Any) -> str:
    """SHA-256 (16 hex digits) of an array's dtype, shape and values in C order.

    ``values`` is anything sliced like a NumPy array (a NumPy, Dask or Zarr array), read in
    slabs along its first axis: the slabs' bytes in order are the whole array's.
    """
    h = hashlib.sha256(f"{np.dtype(values.dtype).str} {tuple(values.shape)}".encode())
    if len(values.shape) == 0:
        h.update(np.ascontiguousarray(np.asarray(values[()])).tobytes())
        return h.hexdigest()[:16]
    step = max(1, HASH_SLAB // max(1, math.prod(values.shape[1:])))
    for start in range(0, values.shape[0], step):
        h.update(np.ascontiguousarray(np.asarray(values[start:start + step])).tobytes())
    return h.hexdigest()[:16]


def _check_content(path: Path, ds: xr.Dataset) -> xr.Dataset:
    """Refuse damaged content: a data variable that does not match its checksum (files of
    this version), then the invariants of a sweep (old files too). Drops the checksums.

    The invariants: ``underact_complete`` is 1 where recorded; the outcome codes are among
    ``flag_values``; ``success`` is ``outcome == success``; ``max_force`` is finite wherever
    the grasp enveloped the object (outcomes ``success`` and ``force_limit``).
    """
    for name, var in ds.data_vars.items():
        want = var.attrs.pop(CHECKSUM_ATTR, None)
        if want is not None and digest(var.data) != want:
            raise ResultFileError(path, f"variable {name!r} does not match the checksum written "
                                        "with it: the file is damaged")
    if COMPLETE_ATTR in ds.attrs and ds.attrs[COMPLETE_ATTR] != 1:
        raise ResultFileError(path, f"{COMPLETE_ATTR} = {ds.attrs[COMPLETE_ATTR]!r}: a partial "
                                    "sweep store, not a result")
    if "outcome" in ds and FLAG_VALUES in ds["outcome"].attrs:
        _check_outcomes(path, ds)
    return ds


def _check_outcomes(path: Path, ds: xr.Dataset) -> None:
    outcome = ds["outcome"]
    flags = np.asarray(outcome.attrs[FLAG_VALUES])
    unknown = np.setdiff1d(np.unique(outcome.values), flags)
    if unknown.size:
        raise ResultFileError(path, f"variable 'outcome' holds codes outside its flag_values "
                                    f"({', '.join(str(c) for c in unknown[:5])}): the file is damaged")
    code = dict(zip(str(outcome.attrs.get("flag_meanings", "")).split(), flags.tolist(),
                    strict=False))
    if "success" not in code:
        return
    if "success" in ds and not bool((ds["success"] == (outcome == code["success"])).all()):
        raise ResultFileError(path, "variable 'success' disagrees with 'outcome' (it must be "
                                    "outcome == success): the file is damaged")
    enveloped = outcome.isin([code["success"], code.get("force_limit", code["success"])])
    if "max_force" in ds and not bool((~enveloped | np.isfinite(ds["max_force"])).all()):
        raise ResultFileError(path, "variable 'max_force' is not finite where the grasp enveloped "
                                    "the object: the file is damaged")


def _map_attrs(ds: xr.Dataset, func: Any) -> xr.Dataset:
    out = ds.copy()
    out.attrs = func(ds.attrs)
    for name in out.variables:
        out.variables[name].attrs = func(ds.variables[name].attrs)
    return out


def _suffix(path: Path, name: str = "path") -> str:
    if path.suffix not in SUFFIXES:
        raise InvalidParameterError(name, str(path), "a file name ending in .nc or .zarr")
    return path.suffix


def check_output(path: str | Path, name: str = "out",
                 suffixes: Sequence[str] = SUFFIXES) -> Path:
    """Check, before any work, that ``path`` can be written: known suffix, writable folder.

    Parameters
    ----------
    path : str or Path
        The destination.
    name : str
        Parameter (or CLI flag) named in the error.
    suffixes : sequence of str
        Allowed suffixes; empty for any.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InvalidParameterError
        For an unknown suffix, a missing or read-only folder, or a path that is a folder
        where a file is wanted (``.``, ``/``, ``..``, an existing folder).
    """
    path = Path(path)
    if suffixes and path.suffix not in suffixes:
        raise InvalidParameterError(name, str(path), f"a file name ending in {' or '.join(suffixes)}")
    if path.name in ("", "..") or (path.suffix != ".zarr" and path.is_dir()):
        raise InvalidParameterError(name, str(path), "a file name, not a folder")
    _check_folder(path.parent, path, name)
    return path


def _check_folder(folder: Path, path: Path, name: str) -> None:
    if not folder.is_dir():
        raise InvalidParameterError(name, str(path), f"in an existing folder ({folder} does not exist)")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InvalidParameterError(name, str(path), f"in a writable folder ({folder} is not)")


def check_output_folder(path: str | Path, name: str = "out") -> Path:
    """Check, before any work, that files can be written into folder ``path``: an existing
    writable folder, or a new name in one.

    Raises
    ------
    InvalidParameterError
        For a file, the root folder, a missing parent folder, or a folder that is not
        writable.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InvalidParameterError(name, str(path), "a folder, not a file")
    if path.resolve() == Path(path.anchor or "/").resolve() and path.is_absolute():
        # dozens of figures, caches and reports spread over the top of the file system
        raise InvalidParameterError(name, str(path), "a folder of its own, not the root folder")
    if path.is_dir():
        _check_folder(path, path, name)
    else:
        _check_folder(path.parent, path, name)
    return path


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    elif path.exists() or path.is_symlink():
        path.unlink(missing_ok=True)


def temporary_name(path: Path, tag: str = "tmp") -> Path:
    """A hidden sibling of ``path`` that keeps its suffix (``.name.<pid>.tmp.suffix``)."""
    return path.with_name(f".{path.stem}.{os.getpid()}.{tag}{path.suffix}")


def move_into_place(tmp: Path, path: Path) -> None:
    """Replace ``path`` by ``tmp``; for folders the old one is moved aside first, then removed."""
    if tmp.is_dir() and path.exists():
        old = temporary_name(path, "old")
        _remove(old)
        os.replace(path, old)
        os.replace(tmp, path)
        _remove(old)
    else:
        os.replace(tmp, path)


#: errno of a write that found no room: a full disk, a file-size limit (``ulimit -f``), a quota.
NO_ROOM = frozenset({errno.ENOSPC, errno.EFBIG, errno.EDQUOT})


def unwritable(path: Path, exc: OSError, kept: str = "an earlier file there is left as it was"
               ) -> ResultFileError:
    """The error of a failed write of ``path`` (the user's name, never the temporary one)."""
    reason = exc.strerror or type(exc).__name__
    if exc.errno in NO_ROOM:
        reason += " (a full disk or a file-size limit)"
    return ResultFileError(path, f"cannot be written: {reason}; {kept}")


def check_room(path: Path, size: int) -> None:
    """Refuse, before writing, a file of about ``size`` bytes that the file-size limit
    (``ulimit -f``) or the free space of its disk cannot hold.

    HDF5 (NetCDF) does not survive a write that fails for want of room: it prints an error
    stack per block and can crash the process, so a NetCDF file is checked first.

    Raises
    ------
    ResultFileError
        Naming ``path``, the size needed and the room there is.
    """
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    free = shutil.disk_usage(path.parent).free
    for room, what in ((limit, "the file-size limit (ulimit -f)"), (free, "the free space")):
        if room != resource.RLIM_INFINITY and size > room:
            raise ResultFileError(path, f"cannot be written: it needs about {size / 1e6:.3g} MB, "
                                        f"more than {what} of {room / 1e6:.3g} MB; an earlier "
                                        "file there is left as it was")


def _netcdf_size(ds: xr.Dataset) -> int:
    """An upper bound of the size of ``ds`` as an uncompressed NetCDF4 file [byte]: the data,
    twice the attribute text, and HDF5's headers (measured: 15 kB for a sweep's 8 variables)."""
    owners: list[Mapping[str, Any]] = [ds.attrs, *(v.attrs for v in ds.variables.values())]
    text = sum(len(str(value)) for attrs in owners for value in attrs.values())
    return int(ds.nbytes) + 2 * text + 65536 + 8192 * len(ds.variables)


@contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """Write a file or folder under a temporary name; move it to ``path`` when complete.

    An exception (or an interrupt) inside the block removes the temporary and
    leaves whatever was at ``path`` untouched; an :class:`OSError` (no room, no
    permission, a busy name) becomes a :class:`~underact.errors.ResultFileError`
    naming ``path``.

    Examples
    --------
    >>> with replacing(out) as tmp:  # doctest: +SKIP
    ...     tmp.write_text(text)
    """
    path = Path(path)
    tmp = temporary_name(path)
    _remove(tmp)
    try:
        yield tmp
        move_into_place(tmp, path)
    except OSError as exc:
        _remove(tmp)
        raise unwritable(path, exc) from None
    except BaseException:
        _remove(tmp)
        raise


def write_text(text: str, path: str | Path) -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`replacing`)."""
    path = Path(path)
    with replacing(path) as tmp:
        tmp.write_text(text)
    return path


def write_dataset(ds: xr.Dataset, path: str | Path) -> Path:
    """Write a Dataset to NetCDF4 (``.nc``, h5netcdf engine) or Zarr format 2 (``.zarr``).

    Adds ``underact_version`` if missing and a checksum to every data variable
    (:data:`CHECKSUM_ATTR`, checked by :func:`read_dataset`); replaces an existing file only once
    the new one is complete (:func:`replacing`). A NetCDF file that would not fit
    (:func:`check_room`) is refused before it is begun.

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep or quality Dataset.
    path : str or Path
        Destination ending in ``.nc`` or ``.zarr``.

    Returns
    -------
    Path
        The path written.
    """
    path = Path(path)
    suffix = _suffix(path)
    out = _map_attrs(_cf_flags(ds), _encode_attrs)
    out.attrs.setdefault("underact_version", __version__)
    for var in out.data_vars.values():
        var.attrs[CHECKSUM_ATTR] = digest(var.data)
    if suffix == ".nc":
        check_room(path, _netcdf_size(out))
    with replacing(path) as tmp:
        if suffix == ".nc":
            out.to_netcdf(tmp, engine="h5netcdf")
        else:
            # Format 2: its string dtype and consolidated metadata are specified; in 3 not yet.
            # Empty chunks are written too, so a missing chunk file always means damage.
            out.to_zarr(tmp, mode="w", consolidated=True, zarr_format=2, write_empty_chunks=True)
    return path


def _check_zarr(path: Path) -> None:
    """Refuse a Zarr folder that is not a complete result: partial, chunk-missing, foreign."""
    import zarr

    try:
        group = zarr.open_group(str(path), mode="r", zarr_format=2)
    except Exception as exc:  # zarr raises several types for a damaged hierarchy
        raise ResultFileError(path, f"not a readable Zarr store ({type(exc).__name__})") from None
    attrs = group.attrs.asdict()
    if "underact_version" not in attrs:
        raise ResultFileError(path, "not an underact result (no underact_version attribute)")
    if STORE_ATTR in attrs and attrs.get(COMPLETE_ATTR) != 1:
        raise ResultFileError(path, "a partial sweep store (an interrupted sweep); rerun the same "
                                    "underact sweep with --resume to complete it")
    for name, array in group.arrays():
        if array.nchunks_initialized < array.nchunks:
            raise ResultFileError(path, f"chunk files missing in {name!r} "
                                        f"({array.nchunks - array.nchunks_initialized} of "
                                        f"{array.nchunks}); the store is damaged")
    if not (path / ".zmetadata").is_file():
        raise ResultFileError(path, "no consolidated metadata (.zmetadata): an interrupted write")


def _open(path: Path, suffix: str) -> xr.Dataset:
    if suffix == ".nc":
        if not path.is_file():
            raise ResultFileError(path, "not a NetCDF file (a folder)")
        if path.stat().st_size == 0:
            raise ResultFileError(path, "an empty file")
        try:
            with xr.open_dataset(path, engine="h5netcdf") as ds:
                return ds.load()
        except Exception as exc:  # h5py/h5netcdf raise OSError, ValueError, KeyError...
            raise ResultFileError(path, "not a readable NetCDF4 file (truncated, damaged or "
                                        f"another format: {type(exc).__name__})") from None
    if not path.is_dir():
        raise ResultFileError(path, "not a Zarr store (a file, not a folder)")
    _check_zarr(path)
    try:
        with xr.open_zarr(path, consolidated=True) as ds:
            return ds.load()
    except Exception as exc:
        raise ResultFileError(path, f"not a readable Zarr store ({type(exc).__name__})") from None


def read_dataset(path: str | Path) -> xr.Dataset:
    """Read a Dataset written by :func:`write_dataset` or a sweep store, loaded into memory.

    Parameters
    ----------
    path : str or Path
        A ``.nc`` or ``.zarr`` path.

    Returns
    -------
    xarray.Dataset
        With boolean variables and JSON-encoded attributes restored.

    Raises
    ------
    ResultFileError
        For a missing, empty, truncated or foreign file, a partial sweep store
        (``underact_complete`` not set), a Zarr store with chunk files missing, or damaged
        content: a variable that does not match its checksum, or a sweep whose outcome
        codes, ``success`` or ``max_force`` break their invariants (:func:`_check_content`).
    """
    path = Path(path)
    if path.suffix == PARTIAL:
        raise ResultFileError(path, "a partial sweep store (an interrupted sweep); rerun the same "
                                    "underact sweep with --resume to complete it")
    suffix = _suffix(path)
    if not path.exists():
        raise ResultFileError(path, "no such file")
    loaded = _open(path, suffix)
    if "underact_version" not in loaded.attrs:
        raise ResultFileError(path, "not an underact result (no underact_version attribute)")
    return _check_content(path, _cf_flags(_map_attrs(loaded, _decode_attrs)))


#: Variables of a sweep and of a quality Dataset.
SWEEP_VARIABLES = ("outcome", "max_force", "success")
QUALITY_VARIABLES = ("Q", "Q_FRu", "Q_xcmax")


def read_result(path: str | Path) -> xr.Dataset:
    """Read a sweep or quality file (see :func:`read_dataset`), refusing any other Dataset.

    Raises
    ------
    ResultFileError
        As :func:`read_dataset`, and for a Dataset with neither the sweep
        variables (``outcome``, ``max_force``, ``success`` over ``x_c``) nor
        the quality ones (``Q``, ``Q_FRu``, ``Q_xcmax``).
    """
    ds = read_dataset(path)
    if all(v in ds for v in QUALITY_VARIABLES):
        return ds
    if all(v in ds for v in SWEEP_VARIABLES) and "x_c" in ds.dims:
        return ds
    raise ResultFileError(path, "not an underact sweep or quality file (needs outcome, max_force "
                                "and success over x_c, or Q, Q_FRu and Q_xcmax)")


def write_json(obj: Mapping[str, Any] | Any, path: str | Path) -> Path:
    """Write a mapping or dataclass as indented JSON, adding ``underact_version``.

    Parameters
    ----------
    obj : mapping or dataclass instance
        The record, e.g. :meth:`underact.quality.Recommendation.to_dict`.
        NumPy scalars and arrays are converted; NaN is written as ``NaN``.
    path : str or Path
        Destination file.

    Returns
    -------
    Path
        The path written.
    """
    data = _plain(obj)
    if not isinstance(data, dict):
        raise InvalidParameterError("obj", type(obj).__name__, "a mapping or a dataclass instance")
    data.setdefault("underact_version", __version__)
    return write_text(json.dumps(data, indent=2) + "\n", path)
