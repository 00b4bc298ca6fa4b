"""Result files: NetCDF and Zarr round trips, attribute encoding, JSON records."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from underact import __version__
from underact.errors import InvalidParameterError
from underact.io import read_dataset, write_dataset, write_json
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
    with pytest.raises(FileNotFoundError, match="missing.nc"):
        read_dataset(tmp_path / "missing.nc")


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
