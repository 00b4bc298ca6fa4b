"""``underact grasp`` end to end through the console entry point."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "underact", *args], capture_output=True, text=True)


def test_grasp_json_keys():
    out = run("grasp", "--radius", "0.5", "--xc", "0.2", "--torque-ratio", "1.0", "--json",
              "--mechanics", "paper")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert {"outcome", "success", "max_force"} <= set(d)
    assert d["outcome"] == "force_limit" and d["max_force"] == pytest.approx(2.0693, rel=1e-4)


def test_grasp_summary_and_plot(tmp_path):
    png = tmp_path / "grasp.png"
    out = run("grasp", "--radius", "0.7", "--xc", "0.05", "--torque-ratio", "2", "--scenario", "2", "--plot", str(png))
    assert out.returncode == 0, out.stderr
    assert "outcome" in out.stdout
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"underact " in data and b"object_radius" in data  # version and parameters recorded


@pytest.mark.parametrize(
    ("args", "name"),
    [
        (["--radius", "-1"], "--radius"),
        (["--radius", "nan"], "--radius"),
        (["--radius", "abc"], "--radius"),
        (["--torque-ratio", "0"], "--torque-ratio"),
        (["--xc", "5"], "--xc"),
        (["--xc", "1.8"], "--xc"),
        (["--radius", "1.3"], "--radius"),
        (["--rest-angles", "100,0.5"], "--rest-angles"),
        (["--scenario", "7"], "scenario"),
        (["--rest-angles", "25"], "--rest-angles"),
        (["--friction", "-1"], "--friction"),
        (["--mechanics", "newton"], "--mechanics"),
        (["--bogus"], "--bogus"),
    ],
)
def test_grasp_bad_input_is_one_line(args, name):
    out = run("grasp", *args)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and name in lines[0]


def test_version():
    out = run("--version")
    assert out.returncode == 0 and out.stdout.startswith("underact ")


def test_grasp_in_hardware_units():
    """With l = 75 mm and k1 = 0.1 N m/rad one force unit is k1/l = 1.3333 N."""
    out = run("grasp", "--radius", "0.7", "--xc", "0.1", "--torque-ratio", "2", "--json",
              "--link-length", "0.075", "--proximal-stiffness", "0.1")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert d["hardware"]["max_force_N"] == pytest.approx(d["max_force"] * 0.1 / 0.075, rel=1e-12)
