"""Result files: NetCDF4 (``.nc``) and Zarr (``.zarr``) Datasets, JSON summaries.

Every file records the package version (``underact_version``) next to the
parameters it was computed with. NetCDF and Zarr attributes hold only
numbers, strings and arrays; other attribute values (dicts, lists of
strings, booleans, None) are written as JSON strings and listed in the
``underact_json_attrs`` attribute so :func:`read_dataset` restores them.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from . import __version__
from .errors import InvalidParameterError

JSON_ATTRS = "underact_json_attrs"
SUFFIXES = (".nc", ".zarr")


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


def _map_attrs(ds: xr.Dataset, func: Any) -> xr.Dataset:
    out = ds.copy()
    out.attrs = func(ds.attrs)
    for name in out.variables:
        out.variables[name].attrs = func(ds.variables[name].attrs)
    return out


def _suffix(path: Path) -> str:
    if path.suffix not in SUFFIXES:
        raise InvalidParameterError("path", str(path), "a file name ending in .nc or .zarr")
    return path.suffix


def write_dataset(ds: xr.Dataset, path: str | Path) -> Path:
    """Write a Dataset to NetCDF4 (``.nc``, h5netcdf engine) or Zarr format 2 (``.zarr``).

    Adds ``underact_version`` if missing; overwrites an existing file.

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
    out = _map_attrs(ds, _encode_attrs)
    out.attrs.setdefault("underact_version", __version__)
    if suffix == ".nc":
        out.to_netcdf(path, engine="h5netcdf")
    else:
        # Format 2: its string dtype and consolidated metadata are specified; in 3 not yet.
        out.to_zarr(path, mode="w", consolidated=True, zarr_format=2)
    return path


def read_dataset(path: str | Path) -> xr.Dataset:
    """Read a Dataset written by :func:`write_dataset`, loaded into memory.

    Parameters
    ----------
    path : str or Path
        A ``.nc`` or ``.zarr`` path.

    Returns
    -------
    xarray.Dataset
        With boolean variables and JSON-encoded attributes restored.
    """
    path = Path(path)
    suffix = _suffix(path)
    if not path.exists():
        raise FileNotFoundError(f"no such file: {path}")
    if suffix == ".nc":
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            loaded = ds.load()
    else:
        with xr.open_zarr(path, consolidated=True) as ds:
            loaded = ds.load()
    return _map_attrs(loaded, _decode_attrs)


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
    path = Path(path)
    path.write_text(json.dumps(data, indent=2) + "\n")
    return path
