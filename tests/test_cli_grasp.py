"""``underact grasp`` end to end through the console entry point."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner, Result

from underact.cli import app


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "underact", *args], capture_output=True, text=True)


def invoke(*args: str) -> Result:
    """The command in this process (no interpreter start-up): for the many refusals."""
    return CliRunner().invoke(app, list(args))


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
    """In process; one case also through the console entry point."""
    out = invoke("grasp", *args)
    assert out.exit_code == 2
    assert "Traceback" not in out.output
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and name in lines[0]


def test_bad_input_through_the_console_entry_point():
    out = run("grasp", "--radius", "-1")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "--radius" in lines[0]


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


# --------------------------------------------------------------------------- any hand


def test_palm_width_ellipse_grasp(tmp_path):
    png = tmp_path / "palm.png"
    out = run("grasp", "--palm-width", "0.3", "--object", "ellipse:0.6,0.35,20", "--xc", "0.1",
              "--plot", str(png))
    assert out.returncode == 0, out.stderr
    assert "any hand" in out.stdout and "palm width 0.3 l" in out.stdout
    assert "ellipse 0.6x0.35 at 20 deg" in out.stdout
    for key in ("outcome", "max F_Ru", "first contact finger", "final contacts", "events"):
        assert key in out.stdout
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and b"underact " in data and b"palm_width" in data


def test_three_link_grasp_json():
    out = run("grasp", "--rest-angles", "25,30,30", "--link-lengths", "0.7,0.7,0.6",
              "--object", "polygon:6,0.5", "--xc", "0.1", "--json")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    fingers = json.loads(d["hand"]["fingers"])
    assert [f["rest_angles_deg"] for f in fingers] == [[25.0, 30.0, 30.0]] * 2
    assert fingers[0]["torque_ratios"] == [1.0, 1.0] and fingers[0]["stiffnesses"] == [1.0, 1.0, 1.0]
    assert d["object"] == "6-gon" and d["mechanics"] == "contacts" and "trace" not in d
    assert d["success"] == (d["outcome"] == "success")


def test_json_file_round_trips(tmp_path):
    """The file holds what the grasp of its own parameters gives again, trace included."""
    from underact.design import Finger, Hand
    from underact.hands import grasp

    path = tmp_path / "grasp.json"
    out = run("grasp", "--palm-width", "0.2", "--rest-angles2", "30,40", "--link-lengths2", "1.1,0.9",
              "-r", "0.45", "--xc", "-0.1", "--torque-ratio", "1.5", "--out", str(path))
    assert out.returncode == 0, out.stderr
    d = json.loads(path.read_text())
    fingers = [Finger(f["rest_angles_deg"], f["link_lengths"], f["stiffnesses"], f["torque_ratios"])
               for f in json.loads(d["hand"]["fingers"])]
    assert [f.torque_ratios for f in fingers] == [(1.5,), (1.5,)]  # --torque-ratio sets both fingers
    h = d["hand"]
    hand = Hand(tuple(fingers), h["palm_width"], h["skin_stiffness"], h["friction"], h["force_limit"])
    again = json.loads(json.dumps(grasp(hand, d["shape_params"][0], d["offset"], d["scenario"]).to_dict()))
    assert {k: v for k, v in d.items() if k not in ("travel", "mechanics", "success")} == again
    assert d["trace"]["rows"] and d["underact_version"]


def test_paper_hand_through_either_path_agrees():
    """--palm-width 0 is the paper's hand: the same engine result as the paper path's contacts."""
    old = json.loads(run("grasp", "-r", "0.5", "--xc", "0.1", "--json").stdout)
    new = json.loads(run("grasp", "-r", "0.5", "--xc", "0.1", "--palm-width", "0", "--json").stdout)
    assert new["outcome"] == old["outcome"]
    assert new["max_unbalanced_force"] == pytest.approx(old["max_force"], rel=1e-12)


def test_torque_ratio_is_the_distal_ratio():
    one = json.loads(run("grasp", "--palm-width", "0.1", "--torque-ratio", "1.7", "--json").stdout)
    many = json.loads(run("grasp", "--palm-width", "0.1", "--torque-ratios", "1.7", "--json").stdout)
    assert one == many


def test_any_hand_animation(tmp_path):
    gif = tmp_path / "grasp.gif"
    out = run("grasp", "--palm-width", "0.3", "--xc", "0.1", "--animate", str(gif), "--frames", "3")
    assert out.returncode == 0, out.stderr
    assert "animation written" in out.stdout and gif.read_bytes()[:3] == b"GIF"


@pytest.mark.parametrize(
    ("args", "name"),
    [
        (["--palm-width", "-1"], "--palm-width"),
        (["--palm-width", "x"], "--palm-width"),
        (["--object", "ellipse:0.5"], "--object"),
        (["--object", "blob:1"], "--object"),
        (["--object", "ellipse:0.5,-0.3"], "--object"),
        (["--palm-width", "0.2", "--mechanics", "paper"], "--mechanics"),
        (["--object", "circle:0.5", "--radius", "0.4"], "--radius"),
        (["--torque-ratios", "1", "--torque-ratio", "2"], "--torque-ratio"),
        (["--stiffnesses", "1,1", "--stiffness-ratio", "2"], "--stiffness-ratio"),
        (["--link-lengths", "1,0"], "--link-lengths"),
        (["--link-lengths2", "1,x"], "--link-lengths2"),
        (["--rest-angles2", "25,45,10"], "--rest-angles2"),
        (["--rest-angles", "25,30,30", "--link-lengths", "1,1"], "--link-lengths"),
        (["--rest-angles", "25,30,30,30"], "--rest-angles"),
        (["--palm-width", "0.2", "--xc", "9"], "--xc"),
        (["--palm-width", "0.2", "--side-contact", "wrap"], "--side-contact"),
        (["--palm-width", "0.2", "--travel", "0.2"], "travel"),
        (["--palm-width", "0.2", "--plot", "x.pdf"], "--plot"),
    ],
)
def test_any_hand_bad_input_is_one_line(args, name):
    """In process (the console entry point's path is tested above): exit 2, one line."""
    out = invoke("grasp", *args)
    assert out.exit_code == 2, out.output
    assert "Traceback" not in out.output and "╭" not in out.output
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("underact: error: ") and name in lines[0], lines


def test_grasp_says_what_it_rests_on():
    """The summary names the contact law and the friction the grasp needs; under creep the
    issue's cell loses link 1 (0.8, 0.1725, 1.3: success with the sticking skin)."""
    cell = ("--radius", "0.8", "--xc", "0.1725", "--torque-ratio", "1.3")
    skin = invoke("grasp", *cell)
    assert skin.exit_code == 0, skin.output
    assert "success" in skin.stdout and "friction demand |F_T|/F_N = 0.52" in skin.stdout
    creep = invoke("grasp", *cell, "--contact-law", "creep", "--json")
    assert creep.exit_code == 0, creep.output
    d = json.loads(creep.stdout)
    assert d["outcome"] == "no_envelope" and d["parameters"]["contact_law"] == "creep"
    assert d["friction_demand"] == 0.0
    bad = invoke("grasp", *cell, "--contact-law", "glue")
    assert bad.exit_code == 2 and "--contact-law" in bad.output
    chain = invoke("grasp", *cell, "--mechanics", "paper", "--contact-law", "creep")
    assert chain.exit_code == 2 and "--contact-law" in chain.output


@pytest.mark.parametrize("xc", ["1.9", "-1.75", "3"])
def test_a_circle_that_misses_is_refused_by_either_path(xc):
    """``--object 0.5`` and ``-r 0.5`` are the same circle: an offset at which it misses the
    hand is refused by both with the same line (the any-hand path printed "miss", exit 0)."""
    paper = invoke("grasp", "-r", "0.5", "--xc", xc)
    any_hand = invoke("grasp", "--object", "0.5", "--xc", xc)
    assert paper.exit_code == any_hand.exit_code == 2, any_hand.output
    assert paper.stderr == any_hand.stderr
    assert any_hand.stderr.startswith("underact: error: --xc = ") and "misses the hand" in any_hand.stderr


@pytest.mark.parametrize("text", ["polygon:3.99,0.5", "polygon:100000,0.5", "polygon:1e400,0.5"])
def test_polygon_side_counts_are_refused(text):
    """Exit 2 and one line naming --object and the range, before any work."""
    out = invoke("grasp", "--object", text)
    assert out.exit_code == 2
    assert out.stderr.startswith(f"underact: error: --object = '{text}' is invalid")
    assert "an integer in [3, 1000]" in out.stderr and len(out.stderr.strip().splitlines()) == 1
