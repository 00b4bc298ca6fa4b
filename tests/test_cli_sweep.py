"""``underact sweep``, ``quality`` and ``best`` through the Typer app."""

from __future__ import annotations

import numpy as np
import pytest
import typer.main
from typer.testing import CliRunner

from conftest import refused
from underact.cli import app
from underact.io import read_dataset
from underact.sweep import SweepParameters

runner = CliRunner()
SMALL = ["--radius", "0.3,0.9", "--xc-step", "0.05", "--xc-stop", "0.6",
         "--torque-ratio", "0.5:2.0:0.5", "--quiet"]


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "sweep.nc"
    result = runner.invoke(app, ["sweep", "--out", str(path), *SMALL])
    assert result.exit_code == 0, result.output
    assert "grasps" in result.stdout
    return path


def test_sweep_writes_the_grid(sweep_file):
    ds = read_dataset(sweep_file)
    np.testing.assert_array_equal(ds["r"], [0.3, 0.9])
    np.testing.assert_array_equal(ds["torque_ratio"], [0.5, 1.0, 1.5, 2.0])
    assert ds.sizes["x_c"] == 13 and ds["x_c"].values[-1] == 0.6
    assert ds.attrs["scenario"] == "1" and ds.attrs["rest_distal"] == 45.0


def test_sweep_multiple_scenarios_options_and_friction(tmp_path):
    out = tmp_path / "s.zarr"
    result = runner.invoke(app, ["sweep", "--out", str(out), *SMALL, "--scenario", "1,2",
                                 "--side-contact", "fail,wrap", "--distal-force", "paper", "--mechanics", "paper",
                                 "--friction", "0.5,2", "--backend", "serial"])
    assert result.exit_code == 0, result.output
    ds = read_dataset(out)
    assert list(ds["scenario"].values) == ["1", "2"] and ds.sizes["friction"] == 2
    assert list(ds["side_contact"].values) == ["fail", "wrap"] and ds.attrs["distal_force"] == "paper"


def test_quality_and_best(sweep_file, tmp_path):
    out = tmp_path / "q.nc"
    result = runner.invoke(app, ["quality", str(sweep_file), "--out", str(out), "--sigma", "1.5,0.1",
                                 "--targets", "0:0.4:0.1", "--range-rule", "envelope"])
    assert result.exit_code == 0, result.output
    qds = read_dataset(out)
    np.testing.assert_array_equal(qds["sigma"], [1.5, 0.1])
    assert qds.sizes["x_t"] == 5 and qds.attrs["range_rule"] == "envelope"
    for source in (sweep_file, out):
        result = runner.invoke(app, ["best", str(source), "--sigma", "1.5"])
        assert result.exit_code == 0, result.output
        lines = result.stdout.splitlines()
        assert lines[0] == "sigma/l = 1.5" and lines[1].split() == ["r/l", "tau_r/k_r", "x_t/l", "Q"]
        assert [ln.split()[0] for ln in lines[2:4]] == ["0.3", "0.9"]


def test_model_options_sweep_comma_lists_and_best_selects_one(tmp_path):
    """``--scenario 1,2 --mechanics contacts,paper`` sweeps both options (each a dimension);
    ``best`` on that store needs one of each, names the flag that picks it when omitted, and
    with both given recommends from the selected slice."""
    out = tmp_path / "two.zarr"
    result = runner.invoke(app, ["sweep", "--out", str(out), "--radius", "0.5", "--xc-step", "0.1",
                                 "--xc-stop", "0.3", "--torque-ratio", "1,2", "--quiet",
                                 "--scenario", "1,2", "--mechanics", "contacts,paper",
                                 "--backend", "serial"])
    assert result.exit_code == 0, result.output
    ds = read_dataset(out)
    assert list(ds["scenario"].values) == ["1", "2"]
    assert list(ds["mechanics"].values) == ["contacts", "paper"]
    for args, flag in ((["--mechanics", "paper"], "--scenario"), (["--scenario", "2"], "--mechanics")):
        refused = runner.invoke(app, ["best", str(out), *args])
        assert refused.exit_code == 2
        assert refused.output.splitlines() == [
            f"underact: error: {flag} = 'omitted' is invalid: must be one of "
            f"{'1, 2' if flag == '--scenario' else 'contacts, paper'} (two.zarr sweeps the {flag[2:]})"]
    chosen = runner.invoke(app, ["best", str(out), "--scenario", "2", "--mechanics", "paper"])
    assert chosen.exit_code == 0, chosen.output
    assert chosen.stdout.splitlines()[2].split()[0] == "0.5"
    wrong = runner.invoke(app, ["best", str(out), "--scenario", "1a", "--mechanics", "paper"])
    assert wrong.exit_code == 2 and "--scenario = '1a'" in wrong.output and "1, 2" in wrong.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["sweep", "--out", "x.nc", "--mechanics", "contacts,chain"], "--mechanics"),
        (["sweep", "--out", "x.nc", "--scenario", "1,3"], "--scenario"),
        (["sweep", "--out", "x.nc", "--radius", "0.9:0.1:0.1"], "--radius"),
        (["sweep", "--out", "x.nc", "--radius", "big"], "--radius"),
        (["sweep", "--out", "x.nc", "--torque-ratio", "0:1:0.5"], "--torque-ratio"),
        (["sweep", "--out", "x.nc", "--friction", "-1"], "--friction"),
        (["sweep", "--out", "x.nc", "--scenario", "3"], "--scenario"),
        (["sweep", "--out", "x.nc", "--xc-step", "0"], "--xc-step"),
        (["sweep", "--out", "x.nc", "--rest-angles", "25"], "--rest-angles"),
        (["sweep", "--out", "x.nc", "--jobs", "0"], "--jobs"),
        (["sweep", "--out", "x.nc", "--jobs", "two"], "--jobs"),
        (["sweep", "--out", "x.nc", "--xc-stop", "far"], "--xc-stop"),
        (["sweep", "--out", "x.nc", "--backend", "gpu"], "--backend"),
        (["sweep", "--out", "x.nc", "--side-contact", "roll"], "--side-contact"),
        (["sweep", "--out", "x.txt", "--radius", "0.5"], ".nc or .zarr"),
        (["best", "missing.nc"], "no such file"),
        (["quality", "missing.nc", "--out", "q.nc"], "no such file"),
    ],
)
def test_bad_input_is_one_line(args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert result.exception is None or isinstance(result.exception, SystemExit)
    assert len(result.stderr.strip().splitlines()) == 1 and message in result.stderr
    assert "Traceback" not in result.output


def test_bad_quality_options(sweep_file, tmp_path):
    for option in (["--sigma", "0"], ["--targets", "a"], ["--range-rule", "loose"]):
        result = runner.invoke(app, ["quality", str(sweep_file), "--out", str(tmp_path / "q.nc"), *option])
        assert result.exit_code == 2 and option[0] in result.stderr
    result = runner.invoke(app, ["best", str(sweep_file), "--sigma", "0.3", "--targets", "0,0.2"])
    assert result.exit_code == 0  # sigma is computed on demand from a sweep file
    for sigma in ("-1", "wide"):
        result = runner.invoke(app, ["best", str(sweep_file), "--sigma", sigma])
        assert result.exit_code == 2 and "--sigma" in result.stderr


def test_sweep_over_both_contact_laws_and_robust_best(tmp_path):
    """``--contact-law skin,creep`` sweeps the law; quality and best read one law or
    ``robust``, and refuse a file over both laws without being told which."""
    path = tmp_path / "laws.nc"
    result = runner.invoke(app, ["sweep", "--out", str(path), "--radius", "0.5,0.8", "--xc-step", "0.05",
                                 "--xc-stop", "0.4", "--torque-ratio", "1.3,2.1", "--contact-law",
                                 "skin,creep", "--quiet"])
    assert result.exit_code == 0, result.output
    ds = read_dataset(path)
    assert list(ds["contact_law"].values) == ["skin", "creep"] and "friction_demand" in ds
    assert float(ds["friction_demand"].sel(contact_law="creep").max()) == 0.0
    for law in ("skin", "creep", "robust"):
        out = runner.invoke(app, ["best", str(path), "--sigma", "0.5", "--contact-law", law])
        assert out.exit_code == 0, out.output
        assert f"contact law {law}" in out.stdout
    refused = runner.invoke(app, ["best", str(path), "--sigma", "0.5"])
    assert refused.exit_code == 2 and "--contact-law" in refused.output
    q = runner.invoke(app, ["quality", str(path), "-o", str(tmp_path / "q.nc"), "--contact-law", "robust"])
    assert q.exit_code == 0, q.output
    assert read_dataset(tmp_path / "q.nc").attrs["contact_law"] == "robust"


def test_dask_address_without_the_dask_backend_names_the_flags(tmp_path):
    """--dask-address without --backend dask: one line naming both flags (it said "must be
    None unless backend is dask"), nothing written."""
    out = tmp_path / "d.nc"
    result = runner.invoke(app, ["sweep", "-o", str(out), "-r", "0.5", "--dask-address", "tcp://127.0.0.1:1"])
    assert result.exit_code == 2
    assert "--dask-address" in result.stderr and "--backend dask" in result.stderr
    assert "None" not in result.stderr and not out.exists()


@pytest.mark.parametrize("command", ["best", "quality"])
@pytest.mark.parametrize("bad", ["one", "all"])
def test_a_file_whose_offsets_are_nan_is_refused_by_name(sweep_file, tmp_path, command, bad):
    """A sweep file whose x_c coordinate holds NaN: one line naming the file (it named
    --xc-step/--xc-stop, flags best does not have, and dumped the array; one NaN was accepted)."""
    ds = read_dataset(sweep_file).load()
    x = ds["x_c"].values.copy()
    x[3 if bad == "one" else slice(None)] = np.nan
    path = tmp_path / "nan.nc"
    ds.assign_coords(x_c=("x_c", x, ds["x_c"].attrs)).to_netcdf(path)
    args = [command, str(path)] + (["-o", str(tmp_path / "q.nc")] if command == "quality" else [])
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.stdout
    line = result.stderr.strip()
    assert line.startswith(f"underact: error: {path}: its x_c coordinate") and "\n" not in line
    assert "--xc" not in line and "array(" not in line and "not finite" in line


# --- empty or degenerate results: quality and best say so, and recommend nothing ---------

#: A small grid without --radius (each test chooses its sizes).
GRID = ["--xc-step", "0.05", "--xc-stop", "0.6", "--torque-ratio", "0.5:2:0.5", "-q"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("degenerate")


@pytest.fixture(scope="module")
def no_range_file(folder):
    """tau_r/k_r = 1000: one success (at the centre), no grasp range from it."""
    path = folder / "norange.nc"
    result = runner.invoke(app, ["sweep", "-o", str(path), "-r", "0.5,0.9", "--torque-ratio", "1000",
                                 "--xc-step", "0.1", "-q"])
    assert result.exit_code == 0, result.output
    return path


@pytest.mark.parametrize("extra", [[], ["--range-rule", "strict"], ["--sigma", "0.1"]])
def test_best_recommends_nothing_from_nothing(no_range_file, extra):
    result = runner.invoke(app, ["best", str(no_range_file), *extra])
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "no recommendation" in out and "r/l = 0.5: no grasp range" in out
    assert "1000" not in out  # the only torque ratio is not recommended


def test_quality_file_flags_sizes_without_success(no_range_file, folder):
    out = folder / "norange-q.nc"
    result = runner.invoke(app, ["quality", str(no_range_file), "-o", str(out)])
    assert result.exit_code == 0 and "have no grasp range (no_range)" in result.stdout
    qds = read_dataset(out)
    assert qds["no_range"].values.tolist() == [True, True]
    assert qds["no_success"].dims == ("r",) and qds.attrs["grasps"] == 22
    assert (qds["Q"] == 0).all()


def test_force_limited_sizes_say_what_the_choice_rests_on(folder):
    """--force-limit 1e-6: every grasp exceeds it; the envelope rule still ranks them, and says so,
    the strict rule has nothing to rank."""
    path = folder / "limited.nc"
    assert runner.invoke(app, ["sweep", "-o", str(path), "-r", "0.5", *GRID,
                               "--force-limit", "1e-6"]).exit_code == 0
    envelope = runner.invoke(app, ["best", str(path)]).stdout
    assert "every grasp exceeds the force limit" in envelope
    strict = runner.invoke(app, ["best", str(path), "--range-rule", "strict"]).stdout
    assert "no recommendation" in strict and "no successful grasp" in strict


def test_quality_file_options_are_not_ignored(folder):
    sweep_file, qfile = folder / "s2.nc", folder / "s2-q.nc"
    assert runner.invoke(app, ["sweep", "-o", str(sweep_file), "-r", "0.3,0.9", *GRID]).exit_code == 0
    assert runner.invoke(app, ["quality", str(sweep_file), "-o", str(qfile), "--sigma", "1.5,0.1",
                               "--targets", "0:0.4:0.1"]).exit_code == 0
    refused(["best", str(qfile), "--range-rule", "strict", "--sigma", "1.5"], "--range-rule")
    refused(["best", str(qfile), "--targets", "0,0.2", "--sigma", "1.5"], "--targets")
    refused(["best", str(qfile), "--sigma", "0.5"], "--sigma")
    refused(["quality", str(qfile), "-o", str(folder / "qq.nc")], "quality measures")
    same = runner.invoke(app, ["best", str(qfile), "--sigma", "0.1", "--targets", "0:0.4:0.1",
                               "--range-rule", "envelope"])
    assert same.exit_code == 0, same.output


def test_centre_only_sweep_recommends_nothing(folder):
    """--xc-stop 0: one offset, so no range has a width (Q_xcmax = 0): nothing to recommend."""
    path = folder / "centre.nc"
    assert runner.invoke(app, ["sweep", "-o", str(path), "-r", "0.5", "--xc-stop", "0",
                               "--torque-ratio", "0.5,1", "-q"]).exit_code == 0
    result = runner.invoke(app, ["best", str(path)])
    assert result.exit_code == 0 and "no recommendation" in result.stdout
    refused(["best", str(path), "--sigma", "1e300"], "--sigma")


def test_every_sweep_parameter_is_the_option_of_its_name():
    """``underact sweep`` reads each model parameter of the API (:class:`SweepParameters`) from
    the option of the same name, so a new parameter needs its option and nothing else in the
    command; only the rest angles are one option, ``--rest-angles``, and ``r``/``x_c`` are
    ``--radius`` and ``--xc-step``/``--xc-stop``."""
    command = typer.main.get_command(app).commands["sweep"]  # type: ignore[attr-defined]
    options = {p.name for p in command.params}
    rest = {"rest_proximal", "rest_distal"}
    assert set(SweepParameters.__annotations__) - rest <= options
    assert "rest_angles" in options and not rest & options
    assert {"radius", "xc_step", "xc_stop", "torque_ratio"} <= options
