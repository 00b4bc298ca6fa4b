"""Sweeps: agreement with the batch kernel, Dataset schema, ranges, validation, backends."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from underact import __version__
from underact.core.analytic.chain import grasp_batch
from underact.core.options import DEFAULT_MECHANICS
from underact.core.outcomes import FORCE_DEFINED, Outcome, is_enveloped
from underact.errors import InvalidParameterError
from underact.io import read_result
from underact.parameters import dollar_howe_2011 as dh
from underact.sweep import (
    CHOICES,
    DEFAULTS,
    REQUIRED,
    SweepParameters,
    parse_grid,
    plan,
    sweep,
    sweep_to_file,
)
from underact.validation import PARAMETERS

R = [0.1, 0.5, 0.9]
XC = np.round(np.arange(0.0, 0.9, 0.05), 10)
TAU = [0.3, 1.0, 2.5]


@pytest.fixture(scope="module")
def two_scenarios():
    """A sweep over scenario, a model option, size, offset, torque ratio and friction."""
    return sweep(R, XC, TAU, scenario=["1", "2"], side_contact=["fail", "wrap"], mechanics="paper",
                 friction=[0.5, 2.0],
                 chunk_size=37, backend="serial")


def test_matches_grasp_batch_on_random_points(two_scenarios):
    ds = two_scenarios
    rng = np.random.default_rng(2011)
    for _ in range(40):
        point = {d: ds[d].values[rng.integers(ds.sizes[d])] for d in ds.dims}
        res = grasp_batch(str(point["scenario"]), point["r"], point["x_c"], point["torque_ratio"],
                          rest1=np.radians(25.0), rest2=np.radians(45.0), stiffness_ratio=1.0,
                          skin_stiffness=1000.0, friction=point["friction"], force_limit=1.0,
                          travel=0.0, side_contact=str(point["side_contact"]), distal_force="derived")
        got = ds.sel(point)
        assert int(got["outcome"]) == int(res.outcome)
        np.testing.assert_equal(float(got["max_force"]), float(res.max_force))
        assert bool(got["success"]) == (int(res.outcome) == Outcome.SUCCESS)


def test_process_backend_equals_serial(two_scenarios):
    ds = sweep(R, XC, TAU, scenario=["1", "2"], side_contact=["fail", "wrap"], mechanics="paper",
                 friction=[0.5, 2.0],
               chunk_size=37, jobs=2, backend="process")
    assert ds.identical(two_scenarios)


def test_small_paper_grid_runs_in_process(two_scenarios, monkeypatch):
    """Below PROCESS_MIN_PAPER_GRASPS automatic chunks skip the pool; above, or with
    explicit chunks, workers run them; the result is the same."""
    from underact import backends
    from underact import sweep as sweep_module

    started = []
    pool = backends.process_pool
    monkeypatch.setattr(backends, "process_pool", lambda n: started.append(n) or pool(n))
    kwargs = dict(scenario=["1", "2"], side_contact=["fail", "wrap"], mechanics="paper",
                  friction=[0.5, 2.0], jobs=2, backend="process")
    assert sweep(R, XC, TAU, **kwargs).identical(two_scenarios)
    assert started == []
    assert sweep(R, XC, TAU, chunk_size=37, **kwargs).identical(two_scenarios)
    assert started == [2]
    monkeypatch.setattr(sweep_module, "PROCESS_MIN_PAPER_GRASPS", 100)
    assert sweep(R, XC, TAU, **kwargs).identical(two_scenarios)
    assert started == [2, 2]


def test_schema(two_scenarios):
    ds = two_scenarios
    assert ds["outcome"].dims == ("scenario", "side_contact", "r", "x_c", "torque_ratio", "friction")
    assert ds["x_cmax"].dims == ("scenario", "side_contact", "r", "torque_ratio", "friction")
    assert list(ds["scenario"].values) == ["1", "2"]
    assert ds["success"].dtype == bool and ds["outcome"].dtype == np.int8
    assert ds["outcome"].attrs["flag_meanings"].split()[0] == "success"
    for name in ds.variables:
        wanted = {"long_name"} if ds[name].dtype.kind == "U" else {"units", "long_name"}
        assert wanted <= set(ds[name].attrs), name
    assert ds.attrs["underact_version"] == __version__
    assert ds.attrs["citation"] == dh.CITATION
    assert ds.attrs["range_rule"] == "envelope"
    assert ds.attrs["rest_proximal"] == 25.0 and ds.attrs["force_limit"] == 1.0
    assert ds.attrs["distal_force"] == "derived"
    assert "friction" not in ds.attrs and "scenario" not in ds.attrs


def test_fixed_parameters_become_attributes():
    ds = sweep(0.5, XC, 1.0, scenario="1a", travel=0.05, backend="serial")
    assert ds["outcome"].dims == ("x_c",)
    assert ds["x_cmax"].dims == ()
    assert ds.attrs["scenario"] == "1a" and ds.attrs["r"] == 0.5 and ds.attrs["travel"] == 0.05


def test_max_force_nan_exactly_where_not_simulated(two_scenarios):
    ds = two_scenarios
    defined = np.isin(ds["outcome"].values, np.array(FORCE_DEFINED, dtype=np.int8))
    assert not np.isnan(ds["max_force"].values[ds["success"].values]).any()
    assert np.isnan(ds["max_force"].values[~defined]).all()


def _run_end(accepted: np.ndarray, x_c: np.ndarray) -> float:
    """x_cmax by a plain loop: last accepted offset before the first rejected one."""
    best = np.nan
    for ok, x in zip(accepted, x_c, strict=True):
        if not ok:
            break
        best = x
    return best


def test_x_cmax_is_contiguous_run_from_centre(two_scenarios):
    ds = two_scenarios.transpose(..., "x_c")
    x_c = ds["x_c"].values
    env, strict = is_enveloped(ds["outcome"].values), ds["success"].values
    for idx in np.ndindex(env.shape[:-1]):
        np.testing.assert_equal(ds["x_cmax"].values[idx], _run_end(env[idx], x_c))
        np.testing.assert_equal(ds["x_cmax_strict"].values[idx], _run_end(strict[idx], x_c))


def test_x_cmax_falls_as_torque_ratio_rises():
    """Section 3.1: "as torque ratios increase, the position range ... is decreased" (r/l = 0.5).

    The trend may step back up by at most one offset step: Fig. 9's "jagged edges are an
    artifact of the torque ratio and object location step size".
    """
    tau = np.round(np.arange(0.1, 3.0001, 0.1), 10)
    ds = sweep(0.5, dh.offsets(), tau, scenario="1", mechanics="paper")
    x_cmax = ds["x_cmax"].values
    assert np.isfinite(x_cmax).all()
    assert np.all(np.diff(x_cmax) <= dh.XC_STEP + 1e-12)
    assert x_cmax[-1] < 0.5 * x_cmax[0]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"r": 0.0}, "r"), ({"r": -0.2}, "r"), ({"r": np.nan}, "r"), ({"r": []}, "r"),
        ({"r": [[0.5]]}, "r"), ({"r": [0.5, 0.5]}, "r"), ({"r": "big"}, "r"),
        ({"x_c": [0.2, 0.1]}, "x_c"), ({"x_c": -0.1}, "x_c"),
        ({"torque_ratio": 0.0}, "torque_ratio"), ({"torque_ratio": [1.0, -1.0]}, "torque_ratio"),
        ({"friction": -0.1}, "friction"), ({"scenario": "3"}, "scenario"),
        ({"scenario": []}, "scenario"), ({"scenario": ["1", "1"]}, "scenario"),
        ({"side_contact": "roll"}, "side_contact"), ({"distal_force": ["paper", "x"]}, "distal_force"),
        ({"travel": -0.01}, "travel"),
        ({"rest_proximal": 90.0}, "rest_proximal"), ({"rest_distal": 180.0}, "rest_distal"),
        ({"skin_stiffness": 0.0}, "skin_stiffness"), ({"force_limit": np.inf}, "force_limit"),
        ({"stiffness_ratio": 0.0}, "stiffness_ratio"), ({"jobs": 0}, "jobs"),
        ({"chunk_size": 0}, "chunk_size"), ({"backend": "gpu"}, "backend"),
    ],
)
def test_invalid_parameters_are_named(kwargs, name):
    args = {"r": 0.5, "x_c": [0.0, 0.1], "torque_ratio": 1.0, **kwargs}
    with pytest.raises(InvalidParameterError, match=rf"^{name} = ") as err:
        sweep(args.pop("r"), args.pop("x_c"), args.pop("torque_ratio"), **args)
    assert err.value.name == name


def test_progress_bar_only_when_asked(capsys):
    sweep(0.5, XC, TAU, progress=True, backend="serial")
    assert "grasp" in capsys.readouterr().err
    sweep(0.5, XC, TAU, progress=False, backend="serial")
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("0.1,0.5,0.9", [0.1, 0.5, 0.9]),
        ("0.5", [0.5]),
        ("0.1:0.9:0.1", [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]),
        ("0:1:0.25", [0.0, 0.25, 0.5, 0.75, 1.0]),
        ("0:0.95:0.25", [0.0, 0.25, 0.5, 0.75]),
        ("2:2:1", [2.0]),
    ],
)
def test_parse_grid(text, expected):
    np.testing.assert_array_equal(parse_grid(text), expected)


def test_parse_grid_paper_ranges():
    np.testing.assert_array_equal(parse_grid("0.1:3.0:0.05"), dh.TORQUE_RATIOS)
    np.testing.assert_array_equal(parse_grid("0:0.85:0.05"), dh.TARGETS)


@pytest.mark.parametrize("text", ["", "a,b", "0.1,,0.2", "nan", "1,inf", "0:1", "0:1:0", "0:1:-0.1",
                                  "1:0:0.1", "0:1:x", "0:1:0.1:2"])
def test_parse_grid_rejects(text):
    with pytest.raises(InvalidParameterError, match=r"^--radius = .* is invalid"):
        parse_grid(text, "--radius")


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="dask.distributed not installed")
def test_dask_backend_equals_serial():
    """An in-memory sweep on a local Dask cluster is the serial one. Slow only: by default
    ``tests/test_backends.py`` pins the same (the in-memory Dask sweep of scenarios 1 and 2b
    in chunks identical to the serial one, and a local cluster started when no address is
    given), so this one would start a second local cluster for the same check."""
    kwargs = {"scenario": ["1", "2b"], "chunk_size": 50}
    serial = sweep(R, XC, TAU, backend="serial", **kwargs)
    dask = sweep(R, XC, TAU, backend="dask", jobs=2, **kwargs)
    assert dask.identical(serial)


@pytest.mark.parametrize("where", ["memory", "store, x_c in one chunk", "store, x_c cut"])
def test_range_variables_carry_their_own_attributes_only(where, tmp_path):
    """x_cmax and x_cmax_strict are ranges in l: their attributes say so, and they carry
    none of the outcome code's flags, in memory and in a store whether x_c is whole in a
    chunk or cut across chunks (the ranges then joined afterwards)."""
    from underact.io import read_dataset
    from underact.sweep import sweep_to_file

    x_c = np.round(np.arange(0.0, 0.4, 0.05), 10)
    if where == "memory":
        ds = sweep([0.5, 0.7], x_c, [0.5, 1.0], backend="serial")
    else:
        chunk = 16 if where == "store, x_c in one chunk" else 3
        ds = read_dataset(sweep_to_file(tmp_path / "s.zarr", [0.5, 0.7], x_c, [0.5, 1.0],
                                        chunk_size=chunk, backend="serial", progress=False).path)
    assert "flag_values" in ds["outcome"].attrs
    for name in ("x_cmax", "x_cmax_strict"):
        attrs = ds[name].attrs
        assert attrs["units"] == "l" and "x_cmax" in attrs["long_name"]
        assert not {"flag_values", "flag_meanings"} & set(attrs)


def test_one_parameter_spec():
    """:class:`SweepParameters` names every sweep parameter but the three required ones, once:
    the string ones of ``CHOICES`` and the numeric ones of ``validation.PARAMETERS``; their
    defaults are the paper's hand, and ``plan``/``sweep``/``sweep_to_file`` take nothing else."""
    numeric = [k for k in PARAMETERS if k not in REQUIRED]
    assert list(REQUIRED) == list(PARAMETERS)[:3]
    assert set(SweepParameters.__annotations__) == set(CHOICES) | set(numeric) == set(DEFAULTS)
    assert {k: DEFAULTS[k] for k in numeric} == {
        "travel": 0.0, "rest_proximal": dh.REST_ANGLES_DEG[0], "rest_distal": dh.REST_ANGLES_DEG[1],
        "stiffness_ratio": dh.STIFFNESS_RATIO, "skin_stiffness": dh.SKIN_STIFFNESS,
        "friction": dh.FRICTION, "force_limit": dh.FORCE_LIMIT}
    assert {k: DEFAULTS[k] for k in CHOICES} == {
        "scenario": "1", "mechanics": DEFAULT_MECHANICS, "contact_law": "skin",
        "side_contact": "fail", "distal_force": "derived"}


@pytest.mark.parametrize("function", ["plan", "sweep", "sweep_to_file"])
def test_unknown_keyword_is_refused(function, tmp_path):
    """A misspelt parameter is a TypeError naming it, as for any Python keyword."""
    call = {"plan": lambda **kw: plan(0.5, 0.0, 1.0, **kw),
            "sweep": lambda **kw: sweep(0.5, 0.0, 1.0, backend="serial", **kw),
            "sweep_to_file": lambda **kw: sweep_to_file(tmp_path / "s.nc", 0.5, [0.0], 1.0, **kw)}
    with pytest.raises(TypeError, match=rf"^{function}\(\) got an unexpected keyword argument 'frictoin'"):
        call[function](frictoin=0.5)


def test_dimensions_are_the_keywords(tmp_path):
    """Every swept parameter is a dimension named as its keyword (string ones first, then the
    numeric ones in ``PARAMETERS`` order), in memory and read back from a file; the file's
    coordinates given back as keywords sweep the same grid to the same values."""
    # travel > 0 needs every scenario to be 1a
    swept = {"scenario": ["1a"], "mechanics": ["paper"], "travel": [0.0, 0.02],
             "rest_proximal": [20.0, 25.0], "rest_distal": [45.0], "stiffness_ratio": [1.0],
             "skin_stiffness": [1000.0], "friction": [2.0], "force_limit": [1.0, 2.0]}
    ds = sweep([0.5], [0.0, 0.1], [1.0], backend="serial", progress=False, **swept)
    assert list(ds.dims) == ["scenario", "mechanics", "r", "x_c", "torque_ratio", *list(swept)[2:]]
    sweep_to_file(tmp_path / "s.nc", [0.5], [0.0, 0.1], [1.0], backend="serial", progress=False,
                  **swept)
    back = read_result(tmp_path / "s.nc")
    assert list(back.dims) == list(ds.dims)
    again = sweep(*(back[k].values for k in REQUIRED), backend="serial", progress=False,
                  **{k: [str(v) for v in back[k].values] if k in CHOICES else back[k].values
                     for k in back.dims if k not in REQUIRED})
    np.testing.assert_array_equal(again["outcome"].values, back["outcome"].values)
    np.testing.assert_array_equal(again["max_force"].values, back["max_force"].values)
