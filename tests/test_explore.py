"""The explorer without a browser: its model, its page's redraws, its exports and its server."""

from __future__ import annotations

import json
import math
import shlex
import subprocess
import sys
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from typing import Any
from urllib.parse import parse_qs

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from underact.core.outcomes import Outcome
from underact.design import GraspObject, HandDesign
from underact.errors import InvalidParameterError
from underact.explore.model import (
    MAP_OFFSETS,
    MAP_TORQUE_RATIOS,
    NUMERIC_FIELDS,
    PAPER_TRAVEL,
    Controls,
    cli_line,
    describe,
    design_json,
    design_mjcf,
    field_errors,
    fingers_overlap,
    force_map,
    frame_scenes,
    frames,
    from_query,
    quality_map,
    run_grasp,
    to_query,
)
from underact.figures.grasp import force_scale, grasp_scene
from underact.quality import quality
from underact.simulate import simulate
from underact.units import HandHardware

bokeh = pytest.importorskip("bokeh")

from bokeh.application import Application  # noqa: E402
from bokeh.document import Document  # noqa: E402

from underact.explore.app import Explorer, label_rows  # noqa: E402
from underact.explore.server import explorer_app, is_loopback, make_server  # noqa: E402


class Never(Executor):
    """An executor whose jobs never run: the page must answer without its maps."""

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> Future[Any]:
        return Future()


def page(**kw: Any) -> Explorer:
    return Explorer(Document(), **kw)


# -- the model -----------------------------------------------------------------------------
@pytest.mark.parametrize("mechanics", ["contacts", "paper"])
def test_default_view_succeeds_as_the_cli_does(mechanics):
    """The first view is a successful grasp under both mechanics (``underact grasp -r 0.7 --xc 0.1 --torque-ratio 2``)."""
    c = Controls(mechanics=mechanics)
    res = run_grasp(c)
    ref = simulate(HandDesign(torque_ratio=2.0), GraspObject(0.7, 0.1), mechanics=mechanics)
    assert res.outcome == ref.outcome == Outcome.SUCCESS
    assert res.max_force == pytest.approx(ref.max_force, rel=1e-12)
    fmap = force_map(c)
    assert np.any(fmap.outcome == Outcome.SUCCESS)  # the map is not all black


def test_scenario_1a_uses_the_paper_travel_and_the_others_none():
    assert Controls().travel == PAPER_TRAVEL == 0.09
    assert run_grasp(Controls(scenario="1a")).travel == pytest.approx(0.09)
    assert run_grasp(Controls(scenario="1")).travel == 0.0
    assert field_errors(Controls(scenario="1", travel=None)) == {}  # ignored outside 1a


@pytest.mark.parametrize(("change", "name"), [
    ({"torque_ratio": -1.0}, "torque_ratio"),
    ({"radius": 5.0}, "radius"),
    ({"radius": 1.9}, "radius"),  # in range, but too big for the hand
    ({"offset": float("nan")}, "offset"),
    ({"offset": 3.5}, "offset"),  # misses the hand
    ({"rest_distal": None}, "rest_distal"),
    ({"friction": -0.1}, "friction"),
    ({"scenario": "3"}, "scenario"),
    ({"mechanics": "magic"}, "mechanics"),
    ({"scenario": "1a", "travel": -0.1}, "travel"),
    ({"scenario": "1a", "travel": None}, "travel"),
    ({"link_length_mm": 0.0}, "link_length_mm"),
    ({"proximal_stiffness": None}, "proximal_stiffness"),
    ({"sigma": 0.0}, "sigma"),
])
def test_controls_refuse_bad_values_by_name(change, name):
    """Each bad field is named with its range; the model raises InvalidParameterError, not TypeError."""
    c = Controls().with_values(**change)
    assert list(field_errors(c)) == [name]
    with pytest.raises(InvalidParameterError):
        run_grasp(c)
    with pytest.raises(InvalidParameterError):
        force_map(c)


def test_field_errors_name_every_bad_field_at_once():
    """An emptied travel and a too-big object: both fields are named (not only the first)."""
    errors = field_errors(Controls(scenario="1a", travel=None, radius=1.5, friction=20.0))
    assert set(errors) == {"travel", "radius", "friction"}
    assert "half the fingertip gap" in str(errors["radius"]) and "[0, 10]" in str(errors["friction"])
    crossed = field_errors(Controls(rest_proximal=80.0, rest_distal=170.0))
    assert set(crossed) == {"rest_proximal", "rest_distal"} and "fingers cross" in str(crossed["rest_distal"])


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


def test_quality_map_is_the_papers_q_of_the_force_maps():
    """Q at one size equals :func:`underact.quality.quality` over that size's force map."""
    import xarray as xr

    c = Controls(mechanics="paper", sigma=0.1)
    q = quality_map(c)
    assert q.sigma == 0.1 and q.radius.tolist() == pytest.approx([0.1 * k for k in range(1, 10)])
    fmap = force_map(c.with_values(radius=0.5))
    dims = ("x_c", "torque_ratio")
    ds = xr.Dataset({"outcome": (dims, fmap.outcome), "max_force": (dims, fmap.max_force),
                     "success": (dims, fmap.outcome == Outcome.SUCCESS)},
                    coords={"x_c": fmap.offset, "torque_ratio": fmap.torque_ratio})
    ref = quality(ds, sigma=[0.1], x_t=[0.0])["Q"].isel(sigma=0, x_t=0).values
    np.testing.assert_allclose(q.q[4], ref, rtol=1e-12)
    assert q.best(0.5) == pytest.approx(float(fmap.torque_ratio[int(np.nanargmax(ref))]))
    assert quality_map(c) is q  # cached


def test_frames_pass_through_every_state_and_interpolate_between():
    """The engine's states are frames; between two, angles are linear in τ/k1, and no contact force
    appears before the state where the contact is made."""
    res = run_grasp(Controls())
    t = res.trace
    fr = frames(res)
    assert fr.progress.size >= 120 > 10 * t.progress.size / 2
    assert np.all(np.diff(fr.progress) > 0) and fr.progress[0] == 0.0 and fr.progress[-1] == t.progress[-1]
    at = np.flatnonzero(fr.state)
    np.testing.assert_array_equal(fr.progress[at], t.progress)
    np.testing.assert_allclose(fr.angles[at], t.angles, rtol=0, atol=1e-15)
    np.testing.assert_allclose(fr.normal[at], t.normal, rtol=0, atol=0)
    mid = (t.progress[1] + t.progress[2]) / 2
    k = int(np.argmin(np.abs(fr.progress - mid)))
    w = (fr.progress[k] - t.progress[1]) / (t.progress[2] - t.progress[1])
    np.testing.assert_allclose(fr.angles[k], (1 - w) * t.angles[1] + w * t.angles[2], atol=1e-12)
    for link in range(4):
        made = np.flatnonzero(t.normal[:, link] > 0)
        if made.size:
            assert np.all(fr.normal[fr.progress < t.progress[made[0]], link] == 0)


def test_frame_drawing_is_the_figures_drawing_at_the_states():
    """At every state the browser's frame draws what :func:`grasp_scene` draws (fingers and forces)."""
    res = run_grasp(Controls(mechanics="paper"))
    fr = frames(res)
    s = force_scale(res)
    cols = frame_scenes(res, fr, s)
    for i in np.flatnonzero(fr.state)[::10]:
        k = int(np.searchsorted(res.trace.progress, fr.progress[i]))
        scene = grasp_scene(res, k)
        np.testing.assert_allclose(cols["f1x"][i], scene.finger1[:, 0], atol=1e-12)
        np.testing.assert_allclose(cols["f2y"][i], scene.finger2[:, 1], atol=1e-12)
        np.testing.assert_allclose(cols["cx"][i], [p[0] for _, p, _ in scene.contacts], atol=1e-12)
        np.testing.assert_allclose(cols["uy"][i], [p[1] + s * f[1] for _, p, f in scene.contacts], atol=1e-12)
        assert cols["event"][i] == scene.event


def test_fingers_overlap_is_found_where_links_cross():
    """r/l 0.3, x_c 0.2, τr/kr 1.6: finger links cross in the drawing; the default grasp's do not."""
    res = run_grasp(Controls(radius=0.3, offset=0.2, torque_ratio=1.6))
    at = fingers_overlap(frame_scenes(res, frames(res)))
    assert at is not None and 0 < at <= res.trace.progress[-1]
    default = run_grasp(Controls())
    assert fingers_overlap(frame_scenes(default, frames(default))) is None


def test_label_rows_keep_labels_apart():
    """Labels at nearly the same τ go to different rows; in a row no two spans overlap."""
    events = [(0.0, "link 1 contact"), (0.24, "link 3 contact"), (0.284, "link 2 contact"),
              (0.285, "link 4 contact"), (0.285, "enveloped by links 1, 2, 3, 4")]
    placed = label_rows(events, 0.29, frame_px=390)
    assert [k for _, k, _ in placed][:1] == [0] and len({k for _, k, _ in placed[2:]}) == 3
    assert placed[-1][2] == "right"  # past the right edge: ends at its event
    per_px = 0.29 / 390
    spans: dict[int, list[tuple[float, float]]] = {}
    for (s, k, align), (_, name) in zip(placed, events, strict=True):
        w = (len(name) * 5.6 + 8) * per_px
        left = s if align == "left" else s - w
        assert left >= -1e-12 and left + w <= 0.29 + 1e-12
        for a, b in spans.get(k, []):
            assert left + w <= a or left >= b
        spans.setdefault(k, []).append((left, left + w))


def test_exports_reproduce_the_grasp():
    """The CLI line computes the same grasp; the JSON carries it in SI too; MJCF is a MuJoCo model."""
    from typer.testing import CliRunner

    from underact.cli import app

    c = Controls(scenario="1a", travel=0.05, friction=1.5, link_length_mm=60.0, proximal_stiffness=0.2)
    res = run_grasp(c)
    line = cli_line(c)
    assert line.startswith("underact grasp ") and "--travel 0.05" in line and "--friction 1.5" in line
    out = CliRunner().invoke(app, [*shlex.split(line)[1:], "--json"])
    assert out.exit_code == 0, out.output
    ref = json.loads(out.stdout)
    assert ref["max_force"] == pytest.approx(res.max_force, rel=1e-12) and ref["outcome"] == res.outcome.name.lower()
    data = json.loads(design_json(c, res))
    hw = HandHardware.of_hand(res.hand, 0.06, 0.2)
    assert data["hardware"]["max_force_N"] == pytest.approx(hw.to_newtons(res.max_force))
    assert data["hardware"]["max_force_N"] == pytest.approx(ref["hardware"]["max_force_N"])
    assert data["command"] == line
    mjcf = design_mjcf(c)
    assert mjcf.lstrip().startswith("<mujoco") and "0.06" in mjcf


def test_address_round_trip_and_ignored_arguments():
    c = Controls(radius=0.5, offset=-0.12, scenario="2b", mechanics="paper", sigma=0.1)
    back, ignored = from_query(parse_qs(to_query(c)))
    assert back == c and ignored == []
    bytes_args = {"radius": [b"0.6"], "offset": [b"abc"], "torque_ratio": [b"inf"], "colour": [b"red"]}
    got, ignored = from_query(bytes_args)
    assert got.radius == 0.6 and got.offset == Controls().offset and got.torque_ratio == Controls().torque_ratio
    assert len(ignored) == 3 and any("colour" in x for x in ignored)


def test_describe_names_the_failing_contact():
    res = run_grasp(Controls(radius=0.1, offset=0.3, torque_ratio=3.0))
    tip = describe(res)
    assert res.outcome == Outcome.TIP_CONTACT
    assert tip.startswith("Failure (tip contact)") and "link 4" in tip and "link 3" in tip
    limit = describe(run_grasp(Controls(radius=0.5, offset=0.2, torque_ratio=1.0, mechanics="paper")))
    assert limit.startswith("Failure (force limit)") and "2.069" in limit and "link 1" in limit


# -- the page ------------------------------------------------------------------------------
def test_page_redraws_in_one_patch_with_si_forces():
    p = page()
    assert p.doc.get_model_by_name("report") is p.report  # in the document, so it reaches the browser
    first = p.result
    p.inputs["torque_ratio"].value = 2.5
    assert p.result is not first and p.result.hand.torque_ratio == 2.5
    ref = simulate(HandDesign(torque_ratio=2.5), GraspObject(0.7, 0.1))
    assert p.result.max_force == pytest.approx(ref.max_force, rel=1e-12)
    assert np.nanmax(p.history.data["total"]) == pytest.approx(ref.max_force, rel=1e-12)
    newtons = HandHardware().to_newtons(ref.max_force)
    assert f"{ref.max_force:.4g}" in p.text("outcome") and f"{newtons:.3g} N" in p.text("outcome")
    assert p.newtons.end == pytest.approx(p.history_y.end * HandHardware().force_unit)
    assert p.marker.data == {"x": [2.5], "y": [0.1]} and p.q_marker.data == {"x": [2.5], "y": [0.7]}
    assert len(p.timings) == 2 and p.text("message") == ""
    p.inputs["link_length_mm"].value = 150.0
    assert f"{HandHardware(link_length=0.15).to_newtons(ref.max_force):.3g} N" in p.text("outcome")
    assert "--link-length 0.15" in p.text("command") and "link_length_mm=150" in p.report.data["query"][0]


def test_page_slider_is_in_torque_and_ends_at_the_final_state():
    p = page()
    res = p.result
    assert p.progress.start == 0 and p.progress.end == pytest.approx(res.trace.progress[-1])
    assert p.progress.value == p.progress.end
    assert len(p.frames.data["progress"]) >= 120
    final = grasp_scene(res)
    np.testing.assert_allclose(p.fingers.data["xs"][1], final.finger2[:, 0], atol=1e-12)
    assert len(p.contact_arrows.data["x0"]) == int(np.sum(res.trace.normal[-1] > 0))


def test_page_sends_the_frames_as_one_array_of_rows():
    """The frames source's ``xy`` holds one row per frame in the order of FRAME_COLUMNS (what the
    browser's drawing indexes): the fingers' points, each link's contact and arrow tip, and the
    unbalanced force arrow from the object's centre."""
    from underact.explore.app import FRAME_COLUMNS
    from underact.explore.model import frame_arrays

    p = page()
    res = p.result
    fr = frames(res)
    xy = np.asarray(p.frames.data["xy"])
    assert xy.shape == (fr.progress.size, len(FRAME_COLUMNS))
    col = {name: k for k, name in enumerate(FRAME_COLUMNS)}
    a = frame_arrays(res, fr, force_scale(res))
    i = fr.progress.size // 2
    np.testing.assert_allclose(xy[i, [col["p3x"], col["p4x"], col["p5x"]]], a["finger2"][i, :, 0], atol=1e-12)
    np.testing.assert_allclose(xy[i, [col["c2y"], col["u2y"]]], [a["contact"][i, 2, 1], a["tip"][i, 2, 1]],
                               atol=1e-12, equal_nan=True)
    assert xy[-1, col["tx0"]] == pytest.approx(res.object_center[0])


def test_history_legend_draws_from_lines_no_answer_changes():
    """The legend names renderers of its own, styled as the curves, each on a source of one point
    (a legend draws no sample of an empty line) that no answer changes (a legend rebuilds its
    items whenever its renderers' data change)."""
    p = page()
    items = p.history_plot.legend[0].items
    assert [i.label.value for i in items] == ["|F_Ru| l/k1", "F_N 1", "F_N 2", "F_N 3", "F_N 4", "pinned"]
    shown = [i.renderers[0] for i in items]
    changed: list[str] = []
    for r in shown:
        r.data_source.on_change("data", lambda attr, old, new: changed.append(attr))
    p.inputs["torque_ratio"].value = 2.5
    p._on_pin()
    assert changed == [] and p.history.data["s"] is not None
    assert all(len(r.data_source.data["s"]) == 1 and math.isnan(r.data_source.data["s"][0]) for r in shown)
    curves = [r for r in p.history_plot.renderers if r.data_source in (p.history, p.pinned_history)
              and r not in shown and hasattr(r.glyph, "line_color")][:6]
    assert [c.glyph.line_color for c in curves] == [r.glyph.line_color for r in shown]


def test_page_names_every_bad_field_and_greys_the_stale_drawing():
    """Emptying 1a's travel (a TypeError in an earlier explorer) and a too-big object: both fields
    are highlighted and named, the plots greyed, the last grasp kept; fixing them clears it all."""
    p = page()
    good = p.result
    p.selects["scenario"].value = "1a"
    assert p.result.travel == pytest.approx(0.09)
    kept = p.result
    p.set_controls(travel=None, radius=1.5)
    assert "forward travel y/l (scenario 1a) (travel) = empty is invalid" in p.text("message")
    assert "object radius r/l (radius) = 1.5 is invalid" in p.text("message")
    assert p.report.data["bad"] == [["radius", "travel"]] and p.report.data["stale"] == [True]
    assert p.result is kept and "stale" in p.grasp_title.text
    p.set_controls(travel=0.09, radius=0.7)
    assert p.text("message") == "" and p.report.data["bad"] == [[]] and p.report.data["stale"] == [False]
    assert good.travel == 0.0


#: Fuzzed control sequences: a tenth of the hypothesis profile's count (10 in the default suite,
#: 100 with the slow tests); each example builds a page (about 0.4 s on a loaded machine).
FUZZ_EXAMPLES = settings.default.max_examples // 10


@settings(max_examples=FUZZ_EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(
    st.sampled_from(list(NUMERIC_FIELDS) + ["scenario", "mechanics", "contact_law"]),
    st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
              st.sampled_from(["1", "1a", "2", "2b", "paper", "contacts", "skin", "creep", "", "x", "3"]))),
    min_size=1, max_size=6))
def test_fuzzed_controls_never_raise_on_the_server(changes):
    """Any value in any control: the page answers with a grasp or names the bad fields; no exception."""
    p = page(executor=Never())
    for name, value in changes:
        widget = p.selects.get(name) or p.inputs[name]
        if name in p.selects and not isinstance(value, str):
            continue
        if name in p.inputs and isinstance(value, str):
            continue
        widget.value = value
        if p.errors:
            assert p.text("message") and p.report.data["bad"] == [sorted(p.errors)]
        else:
            assert p.text("message") == "" and p.result is not None
            assert p.result.hand.torque_ratio == pytest.approx(float(p.inputs["torque_ratio"].value))


def test_map_tap_selects_the_nearest_grid_grasp():
    from bokeh.events import Tap

    p = page()
    p._on_tap(Tap(p.map_plot, x=2.04, y=0.31))
    assert p.inputs["torque_ratio"].value == 2.0 and p.inputs["offset"].value == 0.3
    assert p.result.hand.torque_ratio == 2.0 and p.result.obj.offset == 0.3
    assert len(p.timings) == 2  # one redraw for both controls


def test_pin_compares_two_designs():
    p = page()
    p._on_pin()
    assert p.pinned is not None and not p.unpin_button.disabled
    p.inputs["torque_ratio"].value = 1.0
    text = p.text("compare")
    assert "torque ratio τr/kr" in text and "<td>2</td><td>1</td>" in text
    assert p.pinned_history.data["s"] is not None and len(p.pinned_history.data["s"]) > 0
    assert p.pinned_marker.data == {"x": [2.0], "y": [0.1]}
    assert p.pinned_fingers.data["xs"] and p.history_y.end >= np.max(p.pinned_history.data["total"])
    p._on_unpin()
    assert p.text("compare") == "" and p.pinned_fingers.data["xs"] == []


def test_export_source_holds_the_design_files():
    """The export buttons save what the page holds: the design's JSON and its MJCF (SI units)."""
    p = page()
    assert json.loads(p.export.data["json"][0])["outcome"] == "success"
    assert p.export.data["mjcf"][0] == design_mjcf(p.controls)
    p.inputs["link_length_mm"].value = 100.0
    assert p.export.data["mjcf"][0] == design_mjcf(p.controls.with_values(link_length_mm=100.0))


def test_maps_come_from_the_executor_and_follow_the_grasp():
    """A new size answers with its grasp at once; its maps follow when the worker has them."""
    with ThreadPoolExecutor(1) as pool:
        doc = Document()
        p = Explorer(doc, executor=pool)
        p.inputs["radius"].value = 0.45
        assert p.result.obj.radius == 0.45 and "computing" in p.map_title.text
        pool.shutdown(wait=True)
        for _ in range(4):  # the done callbacks hand the results to the document's next tick
            for cb in list(doc.session_callbacks):
                doc.remove_next_tick_callback(cb)  # type: ignore[arg-type]
                cb.callback()
        assert p.fmap is not None and p.fmap is force_map(p.controls)
        assert "r/l = 0.45" in p.map_title.text and p.cells.data["image"]


def test_overlap_note_on_the_page():
    p = page(controls=Controls(radius=0.3, offset=0.2, torque_ratio=1.6))
    assert "out of the plane" in p.text("note")
    p.inputs["radius"].value = 0.7
    p.inputs["offset"].value = 0.1
    p.inputs["torque_ratio"].value = 2.0
    assert p.text("note") == ""


def test_notebook_app_builds_the_explorer():
    """``bokeh.io.show(explorer_app())`` in a notebook: the application builds the page into a document."""
    app = explorer_app()
    assert isinstance(app, Application)
    doc = app.create_document()
    assert doc.get_model_by_name("explorer") is not None
    assert "Success" in doc.get_model_by_name("outcome").text


def test_the_map_worker_ends_with_the_server():
    """``underact explore`` stopped by SIGTERM (it exits at once): its map worker process ends too."""
    import os
    import signal
    import time

    proc = subprocess.Popen([sys.executable, "-m", "underact", "explore", "--port", "0", "--no-browser"],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and "serving http://127.0.0.1:" in proc.stdout.readline()
        children = [int(p) for p in subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True,
                                                   text=True).stdout.split()]
        assert len(children) == 1
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
    end = time.monotonic() + 10
    while time.monotonic() < end and os.path.exists(f"/proc/{children[0]}"):
        time.sleep(0.1)
    assert not os.path.exists(f"/proc/{children[0]}")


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


def test_timing_is_a_model_number():
    p = page()
    assert all(math.isfinite(t.total_ms) and t.total_ms > 0 for t in p.timings)
    assert f"{p.timings[-1].total_ms:.0f} ms" in p.text("status")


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


def test_the_contact_law_is_a_control():
    """The engine's contact law is a select: the issue's cell (0.8, 0.1725, 1.3) succeeds with
    the sticking skin (its friction demand said) and fails under creep; the paper's chain
    takes skin only (a field error naming it); the CLI line carries the law."""
    from underact.explore import model

    cell = model.Controls(radius=0.8, offset=0.1725, torque_ratio=1.3)
    skin = model.run_grasp(cell)
    assert skin.success and "friction demand 0.52" in model.describe(skin)
    creep_controls = cell.with_values(contact_law="creep")
    creep = model.run_grasp(creep_controls)
    assert not creep.success and "creep" in model.describe(creep)
    assert "--contact-law creep" in model.cli_line(creep_controls)
    errors = model.field_errors(cell.with_values(mechanics="paper", contact_law="creep"))
    assert set(errors) == {"contact_law"}
    assert model.field_errors(cell.with_values(contact_law="glue"))["contact_law"].name == "contact_law"
