"""``underact design``: a small search end to end, its files, and one-line errors."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from underact import __version__
from underact.cli import app

runner = CliRunner()
#: One size, only the torque ratio free: a search of a few seconds.
SMALL = ["design", "--radius", "0.5", "--sigma", "0.3", "--torque-ratio", "0.6:1.2",
         "--rest-proximal", "25", "--rest-distal", "45", "--link-ratio", "1",
         "--coarse", "4", "--budget", "10", "--quiet"]


def test_small_search_prints_and_writes(tmp_path):
    out = tmp_path / "hand"
    result = runner.invoke(app, [*SMALL, "--out", str(out)])
    assert result.exit_code == 0, result.stdout + result.stderr
    text = result.stdout
    assert "set quality" in text and "paper design (25/45 deg" in text and "circle r=0.5" in text
    d = json.loads((out / "design.json").read_text())
    assert d["underact_version"] == __version__
    assert d["parameters"]["space"]["torque_ratio"] == [0.6, 1.2]
    assert d["parameters"]["sigma"] == 0.3 and d["parameters"]["seed"] == 0
    assert len(d["evaluations"]) <= 11
    best = d["best"]["quality"]["value"]
    assert best >= max(e["value"] for e in d["evaluations"] if e["stage"] == "coarse")
    assert (out / "landscape.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"{best:.4g}" in text


def test_objects_and_weights():
    args = ["design", "--objects", "circle:0.4,circle:0.6", "--weights", "1,3", "--sigma", "0.3",
            "--torque-ratio", "1", "--rest-proximal", "25", "--rest-distal", "45", "--link-ratio", "1",
            "--coarse", "1", "--budget", "1", "-q"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.stdout + result.stderr
    assert "0.25" in result.stdout and "0.75" in result.stdout


@pytest.mark.parametrize(("args", "flag"), [
    (["--torque-ratio", "3:0.2"], "--torque-ratio"),
    (["--torque-ratio", "a:b"], "--torque-ratio"),
    (["--rest-proximal", "0:30"], "--rest-proximal"),
    (["--rest-distal", "1:2:3"], "--rest-distal"),
    (["--target", "0:9"], "--target"),
    (["--sigma", "0"], "--sigma"),
    (["--weights", "1,2"], "--weights"),
    (["--coarse", "0"], "--coarse"),
    (["--budget", "3"], "--budget"),
    (["--seed", "-1"], "--seed"),
    (["--range-weight", "2"], "--range-weight"),
    (["--xc-step", "0"], "--xc-step"),
    (["--method", "BFGS"], "--method"),
    (["--range-rule", "loose"], "--range-rule"),
    (["--scenario", "7"], "scenario"),
    (["--slices", "1"], "--slices"),
    (["--link-length", "0.05"], "--force-budget"),
    (["--link-length", "50", "--force-budget", "20"], "--link-length"),
    (["--backend", "cloud"], "--backend"),
    (["--dask-address", "tcp://127.0.0.1:1"], "--dask-address"),
    (["--jobs", "0"], "--jobs"),
])
def test_bad_input_is_one_line_naming_the_flag(args, flag):
    result = runner.invoke(app, [*SMALL, *args])
    assert result.exit_code == 2, result.stdout
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and flag in lines[0] and "Traceback" not in result.stderr


@pytest.mark.parametrize(("args", "flag"), [
    ([], "--objects"), (["--radius", "0.5", "--objects", "0.5"], "--objects"),
    (["--radius", "5"], "--radius"), (["--objects", "blob:1"], "--objects"),
    (["--objects", "circle:5"], "--objects")])
def test_objects_are_required_and_checked(args, flag):
    result = runner.invoke(app, ["design", "--sigma", "0.3", *args])
    assert result.exit_code == 2
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and flag in lines[0]


def test_spec_sheet_options():
    """With --link-length and --force-budget: the spec sheet when underact.hardware is there,
    otherwise one line saying it is missing (before any search)."""
    result = runner.invoke(app, [*SMALL, "--link-length", "0.05", "--force-budget", "20"])
    try:
        import underact.hardware  # noqa: F401
    except ImportError:
        assert result.exit_code == 2 and "underact.hardware" in result.stderr
        assert result.stdout == ""
    else:
        assert result.exit_code == 0, result.stdout + result.stderr


def test_a_space_without_a_feasible_design_exits_2():
    """80/100 deg: the fingers cross in every design. Exit 2, one line naming the bounds' flags,
    and no "best" design printed with the paper design's numbers (it exited 0 with them)."""
    result = runner.invoke(app, ["design", "--radius", "0.5", "--rest-proximal", "80", "--rest-distal",
                                 "100", "--coarse", "4", "--budget", "6", "-q"])
    assert result.exit_code == 2, result.stdout
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("underact: error: ") and "--rest-proximal" in lines[0]
    assert "phi1 80, phi2 100" in lines[0] and "infeasible" in lines[0]


def test_weights_of_huge_numbers_are_frequencies():
    """--weights 1e308,1e308: finite positive frequencies whose sum overflows a float are
    normalised (0.5 each), not an OverflowError traceback."""
    args = ["design", "--radius", "0.4,0.6", "--weights", "1e308,1e308", "--sigma", "0.3",
            "--torque-ratio", "1", "--rest-proximal", "25", "--rest-distal", "45", "--link-ratio", "1",
            "--coarse", "1", "--budget", "1", "-q"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.stderr
    same = runner.invoke(app, [*args[:4], "1,1", *args[5:]])
    assert result.stdout.split("\n")[1:] == same.stdout.split("\n")[1:]


def test_a_design_on_its_search_bound_is_said_in_one_line_and_recorded(tmp_path):
    """r/l = 0.5, sigma/l = 0.05: Q rises with the torque ratio to the bound 1.5, so the output
    has one line naming the flag and the bound, and design.json records it."""
    out = tmp_path / "edge"
    args = [*SMALL[:4], "0.05", "--torque-ratio", "0.5:1.5", *SMALL[7:], "--out", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.stdout + result.stderr
    lines = [ln for ln in result.stdout.splitlines() if "search bound" in ln]
    assert len(lines) == 1 and "tau_r/k_r" in lines[0] and "--torque-ratio 0.5:1.5" in lines[0]
    d = json.loads((out / "design.json").read_text())
    assert [b["variable"] for b in d["best"]["on_bounds"]] == ["torque_ratio"]
    assert d["best"]["on_bounds"][0]["bound"] == 1.5 and len(d["warnings"]) == 1


def test_processes_print_the_serial_design():
    """--jobs 2 (local processes) prints the design of the serial search."""
    serial = runner.invoke(app, SMALL)
    par = runner.invoke(app, [*SMALL, "--jobs", "2", "--backend", "process"])
    assert serial.exit_code == par.exit_code == 0, par.stdout + par.stderr
    table = [ln for ln in serial.stdout.splitlines() if not ln.startswith("design search")]
    assert table == [ln for ln in par.stdout.splitlines() if not ln.startswith("design search")]
