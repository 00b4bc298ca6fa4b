"""The explorer without a browser: its model, its page's redraws and its server's address."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from underact.core.outcomes import Outcome
from underact.design import GraspObject, HandDesign
from underact.errors import InvalidParameterError
from underact.explore.model import (
    MAP_OFFSETS,
    MAP_TORQUE_RATIOS,
    Controls,
    describe,
    force_map,
    run_grasp,
)
from underact.simulate import simulate

bokeh = pytest.importorskip("bokeh")

from bokeh.document import Document  # noqa: E402

from underact.explore.app import Explorer  # noqa: E402
from underact.explore.server import is_loopback, make_server  # noqa: E402


def test_controls_simulate_like_the_cli_defaults():
    """Default controls are the paper's hand, as ``underact grasp --radius 0.5 --xc 0.2``."""
    res = run_grasp(Controls())
    ref = simulate(HandDesign(), GraspObject(0.5, 0.2))
    assert res.outcome == ref.outcome == Outcome.FORCE_LIMIT
    assert res.max_force == pytest.approx(ref.max_force, rel=1e-12)


@pytest.mark.parametrize(("change", "name"), [
    ({"torque_ratio": -1.0}, "torque_ratio"),
    ({"radius": 5.0}, "object_radius"),
    ({"offset": float("nan")}, "object_offset"),
    ({"rest_angles": (25.0, None)}, "phi2"),
    ({"friction": -0.1}, "friction"),
    ({"scenario": "3"}, "scenario"),
    ({"mechanics": "magic"}, "mechanics"),
    ({"scenario": "1a", "travel": -0.1}, "travel"),
])
def test_controls_refuse_bad_values_by_name(change, name):
    with pytest.raises(InvalidParameterError, match=name):
        run_grasp(Controls().with_values(**change))


def test_force_map_is_the_batch_of_single_grasps():
    """Each map cell is the grasp simulated alone at that point (same kernel, same inputs)."""
    c = Controls(radius=0.3)
    fmap = force_map(c)
    assert fmap.max_force.shape == (MAP_OFFSETS.size, MAP_TORQUE_RATIOS.size)
    assert force_map(c) is fmap  # cached
    for j, i in [(0, 0), (5, 9), (10, 20), (3, 29)]:
        one = run_grasp(c.with_values(offset=float(fmap.offset[j]), torque_ratio=float(fmap.torque_ratio[i])))
        assert one.outcome == fmap.outcome[j, i]
        if one.max_force is not None:
            assert one.max_force == pytest.approx(fmap.max_force[j, i], rel=1e-9)
    assert fmap.nearest(1.52, 0.109) == (1.5, 0.1)


def test_describe_names_the_failing_contact():
    tip = describe(run_grasp(Controls(radius=0.1, offset=0.3, torque_ratio=3.0)))
    res = run_grasp(Controls(radius=0.1, offset=0.3, torque_ratio=3.0))
    assert res.outcome == Outcome.TIP_CONTACT
    assert tip.startswith("Failure (tip contact)") and "link 4" in tip and "link 3" in tip
    limit = describe(run_grasp(Controls(mechanics="paper")))
    assert limit.startswith("Failure (force limit)") and "2.069" in limit and "link 1" in limit


def test_page_redraws_on_a_control_change():
    page = Explorer(Document())
    first = page.result
    page.inputs["torque_ratio"].value = 2.0
    assert page.result is not first and page.result.hand.torque_ratio == 2.0
    ref = simulate(HandDesign(torque_ratio=2.0), GraspObject(0.5, 0.2))
    assert page.result.max_force == pytest.approx(ref.max_force, rel=1e-12)
    assert np.nanmax(page.history.data["total"]) == pytest.approx(ref.max_force, rel=1e-12)
    assert f"{ref.max_force:.4g}" in page.outcome.text
    assert page.marker.data == {"x": [2.0], "y": [0.2]}
    assert len(page.timings) == 2 and page.message.text == ""


def test_page_shows_bad_values_and_keeps_the_last_grasp():
    page = Explorer(Document())
    good = page.result
    page.inputs["torque_ratio"].value = -1.0
    assert "torque_ratio" in page.message.text and "invalid" in page.message.text
    assert page.result is good and page.outcome.text == ""
    page.inputs["torque_ratio"].value = 1.5
    assert page.message.text == "" and page.result.hand.torque_ratio == 1.5


def test_page_reports_mechanics_it_cannot_run():
    """A mechanics the package cannot run yet is a message on the page, not a crash."""
    page = Explorer(Document())
    page.mechanics.value = "contacts"
    if page.message.text:
        assert "contact" in page.message.text and page.controls.mechanics == "paper"
    else:
        assert page.controls.mechanics == "contacts" and page.outcome.text


def test_progress_slider_redraws_the_hand_at_that_instant():
    page = Explorer(Document())
    res = page.result
    page.progress.value = 0
    # At the start of actuation finger 2 is still open: its joint is at its rest angle.
    joint = np.array([page.joints.data["x"][3], page.joints.data["y"][3]])
    phi1 = np.radians(25.0)
    assert joint == pytest.approx([-np.cos(phi1), np.sin(phi1)], abs=1e-12)
    assert page.now.location == 0.0
    page.progress.value = page.progress.end
    assert page.now.location == pytest.approx(res.trace.progress[-1])
    assert len(page.contact_arrows.data["x0"]) == int(np.sum(res.trace.normal[-1] > 0))


def test_map_tap_selects_the_nearest_grid_grasp():
    from bokeh.events import Tap

    page = Explorer(Document())
    page._on_tap(Tap(page.map_plot, x=2.04, y=0.31))
    assert page.inputs["torque_ratio"].value == 2.0 and page.inputs["offset"].value == 0.3
    assert page.result.hand.torque_ratio == 2.0 and page.result.obj.offset == 0.3
    assert len(page.timings) == 2  # one redraw for both controls


def test_server_binds_loopback_by_default():
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.0.2.1")
    server = make_server(port=0)
    try:
        assert server.address == "127.0.0.1" and server.port > 0
    finally:
        server.stop()


def test_package_does_not_import_the_explorer():
    """The CLI (and everything under it) loads without Bokeh."""
    code = "import sys, underact.cli, underact.sweep, underact.paper.pipeline; print('bokeh' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_play_runs_the_grasp_to_its_end_and_stops():
    page = Explorer(Document())
    page.progress.value = 0
    page._on_play()
    assert page.play.label.startswith("❚❚")
    for _ in range(200):
        if page.play.label.startswith("▶"):
            break
        page._step()
    assert page.progress.value == page.progress.end
    assert page.now.location == pytest.approx(page.result.trace.progress[-1])


@pytest.mark.parametrize("host", ["", " ", " 127.0.0.1"])
def test_cli_refuses_an_empty_or_padded_host(host, monkeypatch):
    """``--host ''`` served on every interface without saying so: now one line naming --host,
    exit 2, and no server started."""
    from typer.testing import CliRunner

    from underact.cli import app
    from underact.explore import server

    def no_serve(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise AssertionError("serve() must not run")

    monkeypatch.setattr(server, "serve", no_serve)
    result = CliRunner().invoke(app, ["explore", "--host", host, "--no-browser"])
    assert result.exit_code == 2
    assert result.stderr.startswith("underact: error: --host = ") and "0.0.0.0" in result.stderr
