"""Drawings of any hand: fingertips where the hand says, mirror symmetry, objects where placed,
forces where the rows put them, and the animation's last frame the still figure."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Annotation
from PIL import Image

from underact.design import Finger, Hand
from underact.figures.animation import animate_grasp, frame_indices
from underact.figures.grasp import ARROW_LENGTH, FORCE_COLOUR, LINK_COLOURS
from underact.figures.hand import (
    HandDrawing,
    draw_hand,
    draw_object,
    finger_joints,
    gallery,
    hand_scene,
    link_colours,
    plot_hand_grasp,
)
from underact.hands import grasp
from underact.objects import Circle, Ellipse, regular_polygon

THREE = Finger((25.0, 30.0, 30.0), (0.7, 0.7, 0.6), (1.0, 1.0, 1.0), (1.0, 1.0))
UNEVEN = Hand((Finger((25.0, 45.0)), Finger((35.0, 40.0), (1.2, 0.9), (1.0, 1.5), (1.3,))))
HANDS = {"paper": Hand(), "palm": Hand.symmetric(Finger(), 0.3), "uneven": UNEVEN,
         "three": Hand.symmetric(THREE, 0.2)}


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def finger_lines(artists):
    """Finger 1's and finger 2's lines of :func:`draw_hand` (its first and third artists)."""
    one, two = artists[0], artists[2]
    assert isinstance(one, Line2D) and one.get_label() == "finger 1"
    assert isinstance(two, Line2D) and two.get_label() == "finger 2"
    return np.asarray(one.get_xydata()), np.asarray(two.get_xydata())


@pytest.mark.parametrize("name", sorted(HANDS))
def test_fingertips_where_the_hand_says(name):
    hand = HANDS[name]
    one, two = finger_lines(draw_hand(hand))
    assert one.shape == two.shape == (hand.links + 1, 2)
    np.testing.assert_allclose(one[-1], hand.tips()[0], atol=1e-12)
    np.testing.assert_allclose(two[-1], hand.tips()[1], atol=1e-12)
    # base joints at (+-w/2, 0)
    np.testing.assert_allclose(one[0], (hand.palm_width / 2, 0.0), atol=1e-15)
    np.testing.assert_allclose(two[0], (-hand.palm_width / 2, 0.0), atol=1e-15)


def test_paper_fingertip_by_hand():
    """Unit links at 25 deg and 25 + 45 = 70 deg: tip (cos 25 + cos 70, sin 25 + sin 70)."""
    one, two = finger_lines(draw_hand(Hand()))
    c = math.radians
    tip = (math.cos(c(25)) + math.cos(c(70)), math.sin(c(25)) + math.sin(c(70)))
    np.testing.assert_allclose(one[-1], tip, atol=1e-12)  # (1.2483, 1.3623)
    np.testing.assert_allclose(two[-1], (-tip[0], tip[1]), atol=1e-12)


def test_joint_angles_are_cumulative():
    """q = (90, -90) deg: link 1 straight up, link 2 back along +x (finger 1), -x (finger 2)."""
    hand = Hand.symmetric(Finger((25.0, 45.0), (1.0, 0.5)), 0.4)
    q = np.radians([[90.0, -90.0], [90.0, -90.0]])
    one, two = finger_lines(draw_hand(hand, q))
    np.testing.assert_allclose(one, [[0.2, 0.0], [0.2, 1.0], [0.7, 1.0]], atol=1e-12)
    np.testing.assert_allclose(two, [[-0.2, 0.0], [-0.2, 1.0], [-0.7, 1.0]], atol=1e-12)


@pytest.mark.parametrize("name", ["paper", "palm", "three"])
def test_finger_two_mirrors_finger_one(name):
    hand = HANDS[name]
    rng = np.random.default_rng(3)
    q = np.tile(rng.uniform(0.1, 1.2, hand.links), (2, 1))
    one, two = finger_lines(draw_hand(hand, q))
    np.testing.assert_allclose(two, one * [-1.0, 1.0], atol=1e-12)


def test_palm_bar_between_the_base_joints():
    artists = draw_hand(Hand.symmetric(Finger(), 0.3))
    palm = artists[-1]
    assert palm.get_label() == "palm"
    np.testing.assert_allclose(palm.get_xydata(), [[-0.15, 0.0], [0.15, 0.0]])
    assert all(a.get_label() != "palm" for a in draw_hand(Hand()))  # one base joint: no bar


def test_bad_joint_angles_are_refused():
    from underact.errors import InvalidParameterError

    with pytest.raises(InvalidParameterError, match="q"):
        draw_hand(Hand(), np.zeros((2, 3)))


def test_circle_drawn_at_its_position():
    (patch,) = draw_object(Circle(0.4), 0.3, 0.8)
    xy = patch.get_xy()
    np.testing.assert_allclose(np.hypot(xy[:, 0] - 0.3, xy[:, 1] - 0.8), 0.4, atol=1e-12)


@pytest.mark.parametrize(("angle", "half"), [(0.0, (0.6, 0.3)), (90.0, (0.3, 0.6))])
def test_ellipse_outline_drawn_at_its_position(angle, half):
    """Semi-axes 0.6 and 0.3 at (0.2, 0.7): x within 0.2 +- 0.6 and y 0.7 +- 0.3, turned 90 deg swapped."""
    (patch,) = draw_object(Ellipse(0.6, 0.3, angle), 0.2, 0.7)
    xy = patch.get_xy()
    np.testing.assert_allclose(xy[:, 0].min(), 0.2 - half[0], atol=1e-4)
    np.testing.assert_allclose(xy[:, 0].max(), 0.2 + half[0], atol=1e-4)
    np.testing.assert_allclose(xy[:, 1].min(), 0.7 - half[1], atol=1e-4)
    np.testing.assert_allclose(xy[:, 1].max(), 0.7 + half[1], atol=1e-4)
    # every point on the ellipse: (X/a)^2 + (Y/b)^2 = 1 in its own frame
    t = math.radians(angle)
    d = xy - [0.2, 0.7]
    X, Y = d @ [math.cos(t), math.sin(t)], d @ [-math.sin(t), math.cos(t)]
    np.testing.assert_allclose((X / 0.6) ** 2 + (Y / 0.3) ** 2, 1.0, atol=1e-9)


def test_polygon_outline_at_its_position():
    """A hexagon of corners on radius 0.5, rounded by 0.01, at (-0.1, 0.6): every outline point
    is 0.01 from the sharp hexagon's sides (the rounded shape is the points within 0.01 of it)."""
    hexagon = regular_polygon(6, 0.5, 0.0, corner_radius=0.01)
    (patch,) = draw_object(hexagon, -0.1, 0.6)
    xy = patch.get_xy() - [-0.1, 0.6]
    corners = np.array(hexagon.vertices)
    a, b = corners, np.roll(corners, -1, axis=0)
    d = b - a
    u = np.clip(np.einsum("pkj,kj->pk", xy[:, None, :] - a, d) / np.einsum("kj,kj->k", d, d), 0.0, 1.0)
    nearest = a + u[..., None] * d
    gap = np.hypot(*(xy[:, None, :] - nearest).transpose(2, 0, 1)).min(axis=1)
    np.testing.assert_allclose(gap, 0.01, atol=1e-9)


def test_link_colours_extend_the_paper_hand_colours():
    assert tuple(c.lower() for c in link_colours(2)) == tuple(c.lower() for c in LINK_COLOURS)
    assert len(set(link_colours(3))) == 6


@pytest.fixture(scope="module")
def palm_grasp():
    return grasp(HANDS["palm"], Circle(0.5), 0.1)


@pytest.fixture(scope="module")
def three_grasp():
    return grasp(HANDS["three"], Circle(0.5), 0.1)


def _arrows(ax):
    return [c for c in ax.get_children() if isinstance(c, Annotation)]


@pytest.mark.parametrize("which", ["palm_grasp", "three_grasp"])
def test_final_state_draws_the_rows(which, request):
    """Fingers at the last row's angles; one red arrow per loaded link from the object's boundary
    along its force, and F_Ru from the centre as their sum."""
    g = request.getfixturevalue(which)
    fig = plot_hand_grasp(g)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    ax = fig.axes[0]
    idx = {c: k for k, c in enumerate(g.columns)}
    n, last = g.hand.links, g.rows[-1]
    q = last[[idx[f"q{i}"] for i in range(1, 2 * n + 1)]].reshape(2, n)
    lines = [ln for ln in ax.get_lines() if ln.get_label() in ("finger 1", "finger 2")]
    final = [ln for ln in lines if ln.get_linewidth() == 4]
    expected = finger_joints(g.hand, q)
    for line, pts in zip(final, expected, strict=True):
        np.testing.assert_allclose(line.get_xydata(), pts, atol=1e-12)
    forces = last[[idx[f"f{i}{c}"] for i in range(1, 2 * n + 1) for c in "xy"]].reshape(2 * n, 2)
    loaded = [k for k in range(2 * n) if np.any(forces[k])]
    arrows = _arrows(ax)
    red = [a for a in arrows if a.arrow_patch.get_edgecolor()[:3] == to_rgb(FORCE_COLOUR)]
    assert len(red) == len(loaded) > 0
    centre = np.array([g.offset, last[idx["yc"]]])
    every = g.rows[:, [idx[f"f{i}{c}"] for i in range(1, 2 * n + 1) for c in "xy"]].reshape(-1, 2 * n, 2)
    biggest = max(np.hypot(every[..., 0], every[..., 1]).max(),
                  np.hypot(g.rows[:, idx["fx"]], g.rows[:, idx["fy"]]).max())
    scale = ARROW_LENGTH / biggest  # the largest force of the grasp is ARROW_LENGTH long
    for arrow, k in zip(red, loaded, strict=True):
        start, end = np.array(arrow.xyann), np.array(arrow.xy)
        assert np.hypot(*(start - centre)) == pytest.approx(0.5, abs=1e-9)  # on the circle
        np.testing.assert_allclose(end - start, scale * forces[k], atol=1e-12)
    total = last[[idx["fx"], idx["fy"]]]
    np.testing.assert_allclose(total, forces.sum(axis=0), atol=1e-9)


def test_force_history_is_the_rows(palm_grasp):
    g = palm_grasp
    fig = plot_hand_grasp(g)
    history = fig.axes[1]
    idx = {c: k for k, c in enumerate(g.columns)}
    black = [ln for ln in history.get_lines() if ln.get_color() == "black" and ln.get_linewidth() == 2]
    assert len(black) == 1
    np.testing.assert_allclose(black[0].get_xdata(), g.rows[:, idx["progress"]])
    np.testing.assert_allclose(black[0].get_ydata(), np.hypot(g.rows[:, idx["fx"]], g.rows[:, idx["fy"]]))
    # one marker per distinct event progress, labelled with every event there
    distinct = sorted({round(p, 9) for p, _ in g.events})
    texts = [t.get_text() for t in history.texts]
    assert len(texts) == len(distinct)
    assert all(any(name in t for t in texts) for _, name in g.events)


def test_mirrored_offset_mirrors_the_drawing():
    """A symmetric hand at -x_c is the mirror image of the one at +x_c, fingers swapped."""
    hand = HANDS["palm"]
    a, b = (hand_scene(grasp(hand, Circle(0.45), x)) for x in (0.15, -0.15))
    np.testing.assert_allclose(b.fingers[1], a.fingers[0] * [-1.0, 1.0], atol=1e-9)
    np.testing.assert_allclose(b.fingers[0], a.fingers[1] * [-1.0, 1.0], atol=1e-9)
    np.testing.assert_allclose(b.force, a.force * [-1.0, 1.0], atol=1e-9)


def test_a_miss_draws_the_hand_at_rest(monkeypatch):
    """The engine's trace of an object beside the hand (which hands.grasp refuses: it is
    built here past that check) draws the hand at rest and the object on the palm line."""
    from underact import hands

    monkeypatch.setattr(hands, "check_touches", lambda *args, **kwargs: None)
    g = grasp(Hand(), Circle(0.5), 1.9)
    assert g.rows.shape[0] == 0
    fig = g.plot()
    one = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "finger 1" and ln.get_linewidth() == 4]
    np.testing.assert_allclose(one[0].get_xydata()[-1], Hand().tips()[0], atol=1e-12)
    # the object resting on the palm line, at its offset
    patch = fig.axes[0].patches[-1]
    assert patch.get_xy()[:, 1].min() == pytest.approx(0.0, abs=1e-12)


def test_plot_on_one_axes_or_two():
    g = grasp(Hand(), Circle(0.5), 0.1)
    fig, ax = plt.subplots()
    assert plot_hand_grasp(g, ax=ax) is fig and len(fig.axes) == 1
    fig2, axes = plt.subplots(1, 2)
    assert plot_hand_grasp(g, ax=axes) is fig2
    assert axes[1].get_xlabel().startswith("actuator torque")


def test_animation_last_frame_is_the_still(tmp_path, three_grasp):
    g = three_grasp
    still = tmp_path / "still.png"
    g.plot().savefig(still)
    gif = animate_grasp(g, tmp_path / "grasp.gif", frames=5)
    with Image.open(gif) as im:
        assert im.n_frames == 5
        assert b"underact" in im.info.get("comment", b"")
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"), dtype=float)
    ref = np.asarray(Image.open(still).convert("RGB"), dtype=float)
    assert last.shape == ref.shape
    d = np.abs(last - ref)
    # the GIF's one octree palette: each channel about one level in 255 off, none by more than 32
    assert d.mean() < 2.0 and np.mean(d.max(axis=-1) > 32) < 0.001  # measured: 1.1 and 0
    index = frame_indices(g, 5)
    assert index[0] == 0 and index[-1] == g.rows.shape[0] - 1


def test_drawing_progress_of_a_travel_is_increasing():
    """Scenario 1a: the travel then the actuation each count from 0; the frames still run forward."""
    g = grasp(Hand(), Circle(0.5), 0.1, "1a", travel=0.2)
    fig = plt.figure()
    drawing = HandDrawing(fig, g)
    index = frame_indices(drawing.progress, 6)
    assert np.all(np.diff(index) >= 0) and index[-1] == g.rows.shape[0] - 1


def test_gallery_has_four_panels():
    fig = gallery()
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert len(shown) == 4
    titles = [ax.get_title() for ax in shown]
    assert "paper hand" in titles[0] and "ellipse" in titles[1]
    assert "asymmetric" in titles[2] and "6-gon" in titles[3] and "3 links" in titles[3]


def test_contact_arrows_start_on_an_ellipse():
    """The palm hand on an ellipse 0.7 x 0.45 turned -20 deg: each red arrow starts on it."""
    shape = Ellipse(0.7, 0.45, -20.0)
    g = grasp(Hand.symmetric(Finger(torque_ratios=(2.5,)), 0.3), shape, 0.15)
    fig, ax = plt.subplots()
    plot_hand_grasp(g, ax=ax)
    red = [a for a in _arrows(ax) if a.arrow_patch.get_edgecolor()[:3] == to_rgb(FORCE_COLOUR)]
    forces = g.rows[-1, [g.columns.index(f"f{i}{c}") for i in range(1, 5) for c in "xy"]].reshape(4, 2)
    assert len(red) == np.count_nonzero(np.any(forces, axis=1)) > 0  # a link made at the end has no force yet
    yc = g.rows[-1, g.columns.index("yc")]
    t = math.radians(shape.angle)
    for arrow in red:
        d = np.array(arrow.xyann) - [g.offset, yc]
        X, Y = d @ [math.cos(t), math.sin(t)], d @ [-math.sin(t), math.cos(t)]
        assert (X / 0.7) ** 2 + (Y / 0.45) ** 2 == pytest.approx(1.0, abs=1e-6)
