"""The command line's shared rules (:mod:`underact.cli._app`, :mod:`underact.validation`).

One validation for every command and the API: an input outside its range, or one the chosen
scenario would ignore, is one error line naming the flag and the allowed range (exit code 2),
never a silent replacement. And the help: units on every number, the commands in order, one
vocabulary of flags, and examples that run.
"""

from __future__ import annotations

import re
import shlex
import time

import pytest
from typer.testing import CliRunner

from conftest import refused
from underact import validation
from underact.cli import app
from underact.design import HandDesign
from underact.errors import InvalidParameterError
from underact.sweep import sweep

runner = CliRunner()
SMALL = ["--xc-step", "0.05", "--xc-stop", "0.6", "--torque-ratio", "0.5:2:0.5", "-q"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("cli")


# --- one validation -------------------------------------------------------------

def test_travel_ignored_by_scenario_is_refused(folder):
    refused(["sweep", "-o", str(folder / "t.nc"), "--scenario", "1", "--travel", "0.1", *SMALL], "--travel")
    refused(["grasp", "--scenario", "2", "--travel", "0.1"], "--travel")
    with pytest.raises(InvalidParameterError, match="^travel"):
        sweep(0.5, [0.0, 0.1], 1.0, scenario=["1", "1a"], travel=0.1)


@pytest.mark.parametrize("args", [["grasp", "--link-length", "0"], ["grasp", "--proximal-stiffness", "0"],
                                  ["grasp", "--link-length", "-0.1"]])
def test_zero_hardware_is_refused_not_replaced(args):
    refused(args, args[1])


@pytest.mark.parametrize(("args", "flag"), [
    (["grasp", "--radius", "1e-300"], "--radius"),
    (["grasp", "--friction", "1e100"], "--friction"),
    (["grasp", "--skin-stiffness", "1e-3"], "--skin-stiffness"),
    (["grasp", "--torque-ratio", "1e-9"], "--torque-ratio"),
    (["sweep", "-o", "x.nc", "--radius", "1e-300"], "--radius"),
    (["sweep", "-o", "x.nc", "--friction", "1e100"], "--friction"),
])
def test_meaningless_extremes_are_refused_with_the_range(args, flag, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert "must be a finite number in [" in refused(args, flag)


def test_huge_grid_is_refused_before_any_work(folder):
    """0.1:0.9:1e-12 is 8e11 radii: refused with its cost, before any allocation."""
    start = time.perf_counter()
    line = refused(["sweep", "-o", str(folder / "h.nc"), "--radius", "0.1:0.9:1e-12"], "--radius")
    assert time.perf_counter() - start < 5
    assert re.search(r"about .* on 1 core and .* TiB of memory", line)
    line = refused(["sweep", "-o", str(folder / "h.nc"), "--radius", "0.1:0.9:0.0001",
                    "--torque-ratio", "0.1:3:0.001"], "grid")
    assert "100,000,000 grasps" in line


def test_targets_outside_the_hand_are_refused(folder):
    path = folder / "s.nc"
    assert runner.invoke(app, ["sweep", "-o", str(path), "-r", "0.3,0.9", *SMALL]).exit_code == 0
    assert "1.248" in refused(["best", str(path), "--targets", "5"], "--targets")
    refused(["quality", str(path), "-o", str(folder / "q5.nc"), "--targets", "0,1.3"], "--targets")


def test_dask_address_needs_the_dask_backend(folder):
    start = time.perf_counter()
    refused(["sweep", "-o", str(folder / "d.nc"), "--dask-address", "tcp://127.0.0.1:1", *SMALL],
            "--dask-address")
    refused(["sweep", "-o", str(folder / "d.nc"), "--backend", "dask", "--dask-address",
             "tcp://127.0.0.1:1", "--jobs", "2", *SMALL], "--jobs")
    assert time.perf_counter() - start < 5


def test_jobs_above_the_cores_are_capped_with_a_note(folder):
    cores = validation.available_cores()
    result = runner.invoke(app, ["sweep", "-o", str(folder / "j.nc"), "-r", "0.5", *SMALL,
                                 "--jobs", str(cores + 14)])
    assert result.exit_code == 0, result.output
    assert f"capped to the {cores} available core" in result.stderr
    assert validation.check_jobs(cores + 14) == (cores, f"jobs = {cores + 14} capped to the {cores} "
                                                 f"available core{'s' if cores > 1 else ''}")


def test_one_radius_limit_in_grasp_and_sweep(folder):
    """r = 2 cannot pass between the fingertips (half gap 1.248 l): refused by both."""
    refused(["grasp", "--radius", "2"], "--radius")
    refused(["sweep", "-o", str(folder / "r.nc"), "--radius", "2", *SMALL], "--radius")
    line = refused(["sweep", "-o", str(folder / "r.nc"), "--radius", "1.3", *SMALL], "--radius")
    assert "1.248" in line
    with pytest.raises(InvalidParameterError, match="^r = "):
        sweep([0.5, 1.3], [0.0, 0.1], 1.0)


@pytest.mark.parametrize("angles", ["100,0.5", "0,45", "25,180", "89,89", "80,170"])
def test_one_rest_angle_range_everywhere(angles, folder):
    """(100, 0.5) leans past the centerline; 89/89 and 80/170 cross the fingers."""
    refused(["grasp", "--rest-angles", angles], "--rest-angles")
    refused(["sweep", "-o", str(folder / "a.nc"), "--rest-angles", angles, *SMALL], "--rest-angles")
    phi = tuple(float(a) for a in angles.split(","))
    with pytest.raises(InvalidParameterError, match="^rest_angles"):
        HandDesign(rest_angles=phi)
    with pytest.raises(InvalidParameterError, match="^rest_proximal|^rest_distal"):
        sweep(0.3, [0.0, 0.1], 1.0, rest_proximal=phi[0], rest_distal=phi[1])


def test_rest_angles_accepted_everywhere_alike(folder):
    HandDesign(rest_angles=(60.0, 20.0))
    assert runner.invoke(app, ["grasp", "--rest-angles", "60,20", "-r", "0.3"]).exit_code == 0
    result = runner.invoke(app, ["sweep", "-o", str(folder / "ok.nc"), "--rest-angles", "60,20",
                                 "-r", "0.3", *SMALL])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize(("args", "flag"), [
    (["grasp", "--radius", "abc"], "--radius"),
    (["grasp", "--xc", "1.8"], "--xc"),
    (["grasp", "--rest-angles", "100,0.5"], "--rest-angles"),
    (["grasp", "--jobs", "2"], "--jobs"),
    (["sweep", "-o", "x.nc", "--jobs", "two"], "--jobs"),
    (["sweep", "-o", "x.nc", "--side-contact", "both"], "--side-contact"),
    (["sweep", "-o", "x.nc", "--distal-force", "both"], "--distal-force"),
    (["grasp", "--mechanics", "newton"], "--mechanics"),
    (["sweep", "-o", "x.nc", "--mechanics", "contacts", "--side-contact", "wrap", "-r", "0.5",
      "--xc-step", "0.5", "-q"], "--side-contact"),
])
def test_errors_name_the_flag_on_one_line(args, flag, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    line = refused(args, flag)
    assert "object_radius" not in line and "rest_angles[0]" not in line


# --- help -------------------------------------------------------------------------

def help_text(*command: str) -> str:
    result = runner.invoke(app, [*command, "--help"])
    assert result.exit_code == 0
    return result.stdout


def test_help_shows_units_and_no_bool_metavar():
    for command in ("grasp", "sweep"):
        text = help_text(command)
        assert "[k1/l^2]" in text and "[k1/l]" in text and "[deg]" in text
        assert "<bool>" not in text and "both" not in text
    assert "<bool>" not in help_text("reproduce")


def test_commands_listed_in_order():
    text = help_text()
    names = [ln.split()[0] for ln in text.split("Commands:")[1].strip().splitlines()]
    assert names == ["grasp", "sweep", "quality", "best", "design", "reproduce", "crosscheck", "export-mjcf",
                     "explore"]


@pytest.mark.parametrize(("command", "options"), [
    ("grasp", ["-r, --radius", "--rest-angles PHI1,PHI2", "--mechanics", "-o, --out"]),
    ("sweep", ["-r, --radius", "--rest-angles PHI1,PHI2", "--mechanics", "-o, --out",
               "-q, --quiet", "-j, --jobs N"]),
    ("quality", ["--mechanics", "-o, --out"]),
    ("best", ["--mechanics"]),
    ("reproduce", ["--mechanics", "-o, --out", "-q, --quiet", "-j, --jobs N"]),
])
def test_one_vocabulary_and_short_flags(command, options):
    text = " ".join(help_text(command).split())
    for option in options:
        assert option in text, option


def examples(command: str) -> list[list[str]]:
    """Command lines listed under "Examples:" in a command's help."""
    text = help_text(command).split("Examples:")[1]
    return [shlex.split(line)[1:] for line in text.splitlines() if line.strip().startswith("underact ")]


@pytest.mark.parametrize("command", ["grasp", "sweep", "quality", "best"])
def test_help_examples_run(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    lines = examples(command)
    assert lines
    for args in lines:
        result = runner.invoke(app, args)
        assert result.exit_code == 0, (args, result.output)
        assert not re.search(r"\bnan\b", result.stdout)


@pytest.mark.slow
def test_reproduce_help_example_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for args in examples("reproduce"):
        result = runner.invoke(app, args)
        assert result.exit_code == 0, (args, result.output)


def test_mechanics_default_comes_from_the_options():
    from underact.core.options import DEFAULT_MECHANICS

    for command in ("grasp", "sweep"):
        assert f"[default: {DEFAULT_MECHANICS}]" in " ".join(help_text(command).split())
    # the paper's figures are the paper's chain; the engine is drawn beside them
    assert "[default: paper]" in " ".join(help_text("reproduce").split())
