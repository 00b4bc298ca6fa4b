"""Drawings of any hand, any object and any hand's grasps.

A hand is a :class:`underact.design.Hand`: two fingers of ``n`` links, whose
base joints sit at ``(+w/2, 0)`` (finger 1) and ``(-w/2, 0)`` (finger 2) on
the palm line, ``w`` the palm width (docs/model.md, "Any hand"). Each finger
is described in its own frame, finger 2's mirrored: the finger-frame point
``(X, Y)`` of finger 1 is at ``(w/2 + X, Y)`` in the hand frame, finger 2's
at ``(-w/2 - X, Y)``. Joint angles are relative: link ``j``'s angle from the
palm line is ``q_0 + ... + q_j`` in its finger's frame.

A grasp is a :class:`underact.hands.HandGrasp`: its rows are the engine's
states (joint angles, each link's force on the object, the object's height)
in the hand frame. :func:`hand_scene` reduces one row to numbers to draw, and
:class:`HandDrawing` draws it beside its force history in the look of
:mod:`underact.figures.grasp`, for the still figure (:func:`plot_hand_grasp`,
``HandGrasp.plot()``, ``underact grasp --plot``) and the animation
(:func:`underact.figures.animation.animate_grasp`).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.colors import to_hex, to_rgb
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.patches import Polygon as PolygonPatch
from numpy.typing import ArrayLike

from ..core import shapes as core_shapes
from ..core.kinematics import forward
from ..design import Finger, Hand
from ..errors import InvalidParameterError
from ..objects import Circle, Ellipse, Shape, regular_polygon
from . import STYLE, TITLE, model_name, panel_figure, titled
from .grasp import (
    FINGER_COLOURS,
    FORCE_COLOUR,
    LINK_COLOURS,
    OBJECT_STYLE,
    SUMMARY_SIZE,
    EventMarks,
    SummaryDrawing,
    draw_arrows,
    draw_fingers,
    history_frame,
    instant_label,
    last_event,
    mark_events,
    scene_axes,
)

if TYPE_CHECKING:
    from ..hands import HandGrasp

#: Look of the approach: the hand at rest and the object where the approach stopped.
GHOST_COLOUR = "0.7"
#: Points of an object's outline.
OUTLINE_POINTS = 256


def link_colours(n: int) -> tuple[str, ...]:
    """Colours of the ``2 n`` links, finger 1's then finger 2's, each from the finger's colour
    (proximal) to a light tint (distal); those of :data:`underact.figures.grasp.LINK_COLOURS`
    for two links."""
    out = []
    for f in range(2):
        dark, light = np.array(to_rgb(LINK_COLOURS[2 * f])), np.array(to_rgb(LINK_COLOURS[2 * f + 1]))
        for j in range(n):
            t = j / (n - 1) if n > 1 else 0.0
            r, g, b = ((1 - t) * dark + t * light).tolist()
            out.append(to_hex((r, g, b)))
    return tuple(out)


def finger_joints(hand: Hand, q: ArrayLike | None = None) -> np.ndarray:
    """Joints and tip of each finger in the hand frame [l].

    Parameters
    ----------
    hand : the hand.
    q : (2, n) joint angles [rad] of finger 1 and finger 2, each in its finger's
        frame and relative to the link before (the rows' ``q1..q2n``); the rest
        angles if None.

    Returns
    -------
    ndarray, shape (2, n + 1, 2)
        Per finger: its base joint, each distal joint, its tip. At rest the
        tips are :meth:`underact.design.Hand.tips`.
    """
    n = hand.links
    if q is None:
        q = np.radians([f.rest_angles for f in hand.fingers])
    q = np.asarray(q, dtype=float)
    if q.shape != (2, n):
        raise InvalidParameterError("q", q.tolist(), f"(2, {n}) joint angles in radians")
    # Each finger in its own frame, then finger 2 mirrored (x -> -x) and both
    # shifted out by half the palm to the hand frame.
    out = forward(q, [f.link_lengths for f in hand.fingers])
    out[..., 0] = np.array([1.0, -1.0])[:, None] * (0.5 * hand.palm_width + out[..., 0])
    return out


def _new_axes(ax: Axes | None) -> Axes:
    if ax is None:
        with plt.rc_context(STYLE):
            _, ax = plt.subplots(figsize=(5, 4.5))
        ax.set_aspect("equal")
    return ax


def draw_hand(hand: Hand, q: ArrayLike | None = None, ax: Axes | None = None, *,
              colours: Sequence[str] = FINGER_COLOURS, **style: Any) -> list[Artist]:
    """Draw ``hand`` with joint angles ``q`` (:func:`finger_joints`; default: at rest).

    Each finger is a thick line through its joints (with a white dot on each
    joint, as :func:`underact.figures.grasp.draw_fingers`), the palm a grey
    bar between the base joints when the palm width is not 0. ``style``
    overrides the fingers' line look (e.g. ``lw``, ``alpha``).

    Returns
    -------
    list of Artist
        Finger 1's line, its joints, finger 2's line, its joints, then the palm
        bar if any; all on ``ax`` (a new axes if None: ``artists[0].axes``).
    """
    ax = _new_axes(ax)
    pts = finger_joints(hand, q)
    artists = draw_fingers(ax, pts, colours, **style)
    if hand.palm_width > 0:
        w = 0.5 * hand.palm_width
        artists += ax.plot([-w, w], [0.0, 0.0], color="0.35", lw=6, solid_capstyle="butt",
                           zorder=style.get("zorder", 1.9), alpha=style.get("alpha"), label="palm")
    if ax.get_autoscale_on():
        ax.autoscale_view()
    return artists


def outline(shape: Shape, x: float = 0.0, y: float = 0.0, n: int = OUTLINE_POINTS) -> np.ndarray:
    """``n`` points [l] of ``shape``'s boundary, counter-clockwise, with its reference point at (x, y)."""
    return core_shapes.outline(int(shape.kind), shape.params, n) + np.array([x, y], dtype=float)


def draw_object(shape: Shape, x: float, y: float, ax: Axes | None = None, **style: Any) -> list[Artist]:
    """Draw ``shape`` with its reference point at ``(x, y)`` [l] as a closed outline.

    ``style`` overrides the patch's look (:data:`underact.figures.grasp.OBJECT_STYLE`).
    Returns the artists: the one patch, whose ``get_xy()`` is the outline.
    """
    ax = _new_axes(ax)
    patch = ax.add_patch(PolygonPatch(outline(shape, x, y), closed=True, **{**OBJECT_STYLE, **style}))
    if ax.get_autoscale_on():
        ax.autoscale_view()
    return [patch]


# --------------------------------------------------------------------------- grasps


def _columns(result: HandGrasp) -> dict[str, int]:
    return {c: k for k, c in enumerate(result.columns)}


def _resting_height(result: HandGrasp) -> float:
    """Where to draw an object that never touched a finger: where the approach stopped, or
    (a miss) resting on the palm line."""
    if np.isfinite(result.contact_height):
        return float(result.contact_height)
    return -float(outline(result.shape)[:, 1].min())


def instants(result: HandGrasp) -> np.ndarray:
    """The rows to draw: the grasp's, or one row of the hand at rest and the object where the
    approach stopped when the grasp has none (a miss, or an object that touched the palm first)."""
    if result.rows.shape[0]:
        return result.rows
    n, idx = result.hand.links, _columns(result)
    row = np.zeros(len(result.columns))
    row[idx["phase"]] = 1.0
    q = np.radians([f.rest_angles for f in result.hand.fingers]).ravel()
    row[[idx[f"q{i}"] for i in range(1, 2 * n + 1)]] = q
    row[idx["yc"]] = _resting_height(result)
    return row[None, :]


def _row(result: HandGrasp, index: int) -> tuple[np.ndarray, np.ndarray]:
    rows = instants(result)
    m = rows.shape[0]
    if not -m <= index < m:
        raise IndexError(f"row index {index} outside a grasp of {m} rows")
    return rows, rows[index]


def link_forces(result: HandGrasp, rows: np.ndarray | None = None) -> np.ndarray:
    """(m, 2 n, 2) force of each link on the object [k1/l, hand frame] in each row."""
    rows = instants(result) if rows is None else np.atleast_2d(rows)
    idx, n = _columns(result), result.hand.links
    cols = [idx[f"f{i}{c}"] for i in range(1, 2 * n + 1) for c in "xy"]
    return rows[:, cols].reshape(rows.shape[0], 2 * n, 2)


def unbalanced_force(result: HandGrasp) -> np.ndarray:
    """(m, 2) unbalanced force on the object ``F_Ru`` [k1/l] in each row."""
    idx = _columns(result)
    return instants(result)[:, [idx["fx"], idx["fy"]]]


@dataclass(frozen=True)
class HandScene:
    """One instant of a grasp of any hand, as numbers to draw (lengths [l], forces [k1/l]).

    ``contacts`` holds, for each loaded link, its finger and link (1-based),
    the contact point on the object and the link's force on the object;
    ``force`` is the unbalanced force ``F_Ru``; ``event`` the latest event
    reached at ``progress`` [k1].
    """

    fingers: np.ndarray  #: (2, n + 1, 2) joints and tips (:func:`finger_joints`)
    centre: np.ndarray  #: (2,) the object's reference point
    outline: np.ndarray  #: (m, 2) the object's boundary
    contacts: tuple[tuple[int, int, np.ndarray, np.ndarray], ...]
    force: np.ndarray  #: (2,)
    progress: float
    event: str


def hand_scene(result: HandGrasp, index: int = -1) -> HandScene:
    """The hand, object and forces of ``result`` at row ``index`` (default: final state).

    A contact point is the object's boundary point nearest to the link's
    closest (deepest) point, as the engine finds them
    (:func:`underact.core.shapes.segment_gap`, :func:`~underact.core.shapes.project`).
    """
    rows, row = _row(result, index)
    idx, n = _columns(result), result.hand.links
    q = row[[idx[f"q{i}"] for i in range(1, 2 * n + 1)]].reshape(2, n)
    pts = finger_joints(result.hand, q)
    centre = np.array([result.offset, row[idx["yc"]]])
    kind, params = int(result.shape.kind), np.asarray(result.shape.params, dtype=float)
    forces = link_forces(result, row)[0]
    contacts = []
    for f in range(2):
        for j in range(n):
            force = forces[f * n + j]
            if not np.any(force):
                continue
            p0, p1 = pts[f, j], pts[f, j + 1]
            _, u = core_shapes.segment_gap(kind, params, centre[0], centre[1], p0[0], p0[1], p1[0], p1[1])
            near = p0 + u * (p1 - p0)
            point = np.array(core_shapes.project(kind, params, centre[0], centre[1], near[0], near[1]))
            contacts.append((f + 1, j + 1, point, force.copy()))
    progress = float(row[idx["progress"]])
    return HandScene(pts, centre, outline(result.shape, *centre), tuple(contacts),
                     row[[idx["fx"], idx["fy"]]].copy(), progress, last_event(result.events, progress))


def hand_force_scale(result: HandGrasp) -> float:
    """Arrow scale [l per k1/l]: the largest force of the whole grasp (a link's or ``F_Ru``) is
    :data:`underact.figures.grasp.ARROW_LENGTH` long."""
    from .grasp import ARROW_LENGTH

    biggest = max(float(np.max(np.hypot(*link_forces(result).T), initial=0.0)),
                  float(np.max(np.hypot(*unbalanced_force(result).T), initial=0.0)))
    return ARROW_LENGTH / max(biggest, 1e-12)


def hand_label(hand: Hand) -> str:
    """A short name of ``hand``: ``paper hand`` (with its torque and stiffness ratios where not
    the paper's 1) or its links, palm width and asymmetry."""
    f = hand.fingers[0]
    if (hand.symmetric_hand and hand.palm_width == 0 and f.rest_angles == Finger().rest_angles
            and f.link_lengths == (1.0, 1.0) and f.stiffnesses[0] == 1.0):
        extra = [f"τr/kr = {f.torque_ratios[0]:g}"] if f.torque_ratios[0] != 1 else []
        extra += [f"kr = {f.stiffnesses[1]:g}"] if f.stiffnesses[1] != 1 else []
        return ", ".join(["paper hand", *extra])
    label = f"{hand.links} links, palm {hand.palm_width:g} l"
    return label if hand.symmetric_hand else label + ", asymmetric"


def _peak(result: HandGrasp) -> str:
    return "n/a" if not np.isfinite(result.max_force) else f"{result.max_force:.3g}"


def _title(result: HandGrasp) -> str:
    return (f"{result.shape.label}, x_c/l={result.offset:g}, {hand_label(result.hand)}, "
            f"scenario {result.scenario}\n{result.outcome.name.lower()}, max F_Ru l/k1 = {_peak(result)}")


def _limits(result: HandGrasp) -> tuple[tuple[float, float], tuple[float, float]]:
    """Axes limits [l] holding the hand and the object at every instant and at rest."""
    idx, n = _columns(result), result.hand.links
    rows = instants(result)
    pts = [finger_joints(result.hand).reshape(-1, 2)]
    qcols = [idx[f"q{i}"] for i in range(1, 2 * n + 1)]
    pts += [finger_joints(result.hand, row[qcols].reshape(2, n)).reshape(-1, 2) for row in rows]
    shape = outline(result.shape, result.offset, 0.0)
    for y in (rows[:, idx["yc"]].min(), rows[:, idx["yc"]].max()):
        pts.append(shape + [0.0, y])
    allpts = np.vstack(pts)
    half = max(float(np.abs(allpts[:, 0]).max()) + 0.15, 1.0)
    top = max(float(allpts[:, 1].max()) + 0.15, 1.0)
    return (-half, half), (-0.15, top)


def hand_axes(ax: Axes, result: HandGrasp) -> None:
    """The parts of a drawing of ``result`` that stay put: the frame
    (:func:`underact.figures.grasp.scene_axes`) and the approach, ghosted: the hand at rest, the
    object where the approach stopped and an arrow of its way in."""
    xlim, ylim = _limits(result)
    scene_axes(ax, _title(result), xlim, ylim)
    draw_hand(result.hand, None, ax, colours=(GHOST_COLOUR, GHOST_COLOUR), lw=2.5, alpha=0.6, zorder=0.5)
    y0 = float(instants(result)[0, _columns(result)["yc"]])
    draw_object(result.shape, result.offset, y0, ax, fc="none", ec=GHOST_COLOUR, ls="--", lw=1.0,
                alpha=1.0, zorder=0.5)
    top = float(outline(result.shape, result.offset, y0)[:, 1].max())
    ax.annotate("", xy=(result.offset, top + 0.04), xytext=(result.offset, top + 0.3),
                arrowprops={"arrowstyle": "-|>", "color": GHOST_COLOUR, "lw": 1.2}, zorder=0.5)


def hand_instant(ax: Axes, result: HandGrasp, index: int, scale: float) -> list[Artist]:
    """Draw the hand, the object and the forces at row ``index``; return the artists."""
    scene = hand_scene(result, index)
    artists: list[Artist] = [ax.add_patch(PolygonPatch(scene.outline, closed=True, **OBJECT_STYLE))]
    artists += draw_fingers(ax, scene.fingers)
    arrows = [(point, force, FORCE_COLOUR, 1.5) for _, _, point, force in scene.contacts]
    if np.linalg.norm(scene.force) > 0:
        arrows.append((scene.centre, scene.force, "black", 2.0))
    artists += draw_arrows(ax, arrows, scale)
    artists.append(instant_label(ax, scene.progress, scene.event))
    return artists


def _history_top(result: HandGrasp) -> float:
    return max(float(np.max(np.hypot(*unbalanced_force(result).T))),
               float(np.max(np.hypot(*link_forces(result).T))), result.hand.force_limit)


def _loaded_links(result: HandGrasp) -> list[int]:
    return [k for k in range(2 * result.hand.links) if np.any(link_forces(result)[:, k])]


def hand_history_axes(ax: Axes, result: HandGrasp) -> Legend:
    """The parts of the force history that stay put (limits of the whole grasp, the force limit,
    labels, the legend, which is returned)."""
    n, colours = result.hand.links, link_colours(result.hand.links)
    curves = [("|F_Ru| l/k1", "black", 2.0)]
    curves += [(f"|F| finger {k // n + 1} link {k % n + 1}", colours[k], 1.0) for k in _loaded_links(result)]
    xlabel = "actuator torque τ/k1 [rad]"
    if result.scenario == "1a":
        xlabel = "travel y/l (dashed), then actuator torque τ/k1 [rad]"
    return history_frame(ax, curves, result.hand.force_limit,
                         float(instants(result)[:, _columns(result)["progress"]].max()),
                         _history_top(result), xlabel)


def hand_history_instant(ax: Axes, result: HandGrasp, index: int,
                         marks: EventMarks | None = None) -> list[Artist]:
    """Draw ``|F_Ru|`` and each loaded link's ``|F|`` against progress up to row ``index`` and the
    events reached (``marks``: see :func:`underact.figures.grasp.mark_events`); return the
    artists. A travel (scenario 1a, phase 0) is dashed."""
    rows, row = _row(result, index)
    idx, n = _columns(result), result.hand.links
    i = index % rows.shape[0]
    upto = rows[: i + 1]
    total = np.hypot(*unbalanced_force(result)[: i + 1].T)
    links = np.hypot(*link_forces(result, upto).T).T  # (rows, 2n)
    colours = link_colours(n)
    artists = mark_events(ax, result.events, float(row[idx["progress"]]), 1.08 * _history_top(result),
                          marks)
    for phase in np.unique(upto[:, idx["phase"]]):
        sel = upto[:, idx["phase"]] == phase
        ls = "--" if phase == 0 else "-"
        x = upto[sel, idx["progress"]]
        artists += ax.plot(x, total[sel], color="black", lw=2, ls=ls)
        for k in _loaded_links(result):
            artists += ax.plot(x, links[sel, k], lw=1, color=colours[k], ls=ls)
    return artists


class HandDrawing(SummaryDrawing):
    """A grasp of any hand beside its force history, redrawn at any of its rows
    (:class:`underact.figures.grasp.SummaryDrawing` for :class:`~underact.hands.HandGrasp`)."""

    result: HandGrasp

    @property
    def progress(self) -> np.ndarray:
        return instants(self.result)[:, _columns(self.result)["progress"]]

    def comment(self) -> str:
        from .. import __version__

        record = {k: v for k, v in self.result.to_dict().items() if k not in ("trace", "events")}
        return f"underact {__version__} grasp animation: {json.dumps(record)}"

    def default_scale(self) -> float:
        return hand_force_scale(self.result)

    def draw_fixed(self) -> Legend:
        hand_axes(self.grasp_ax, self.result)
        return hand_history_axes(self.history_ax, self.result)

    def draw_instant(self, index: int) -> list[Artist]:
        return (hand_instant(self.grasp_ax, self.result, index, self.scale)
                + hand_history_instant(self.history_ax, self.result, index, self.marks))


def plot_hand_grasp(result: HandGrasp, ax: Axes | Sequence[Axes] | None = None, *,
                    scale: float | None = None) -> Figure:
    """Draw ``result`` at its final state: the hand, the object, each link's force on the object
    (red arrows from the contact points), ``F_Ru`` (black, from the object's reference point),
    the approach ghosted, and beside it the force history with the events.

    Parameters
    ----------
    result : the grasp (:func:`underact.hands.grasp`).
    ax : None (a new figure of both panels), one axes (the grasp alone) or two
        (the grasp, the history).
    scale : arrow length per force [l per k1/l]; by default the largest force
        of the grasp is :data:`underact.figures.grasp.ARROW_LENGTH` long.

    Returns
    -------
    Figure
        The figure drawn on.
    """
    if isinstance(ax, Axes):
        hand_axes(ax, result)
        hand_instant(ax, result, -1, hand_force_scale(result) if scale is None else scale)
        return ax.figure  # type: ignore[return-value]
    if ax is None:
        fig = plt.figure(figsize=SUMMARY_SIZE)
        HandDrawing(fig, result, scale).show(-1)
        return fig
    axes = tuple(ax)
    HandDrawing(axes[0].figure, result, scale, axes=axes).show(-1)  # type: ignore[arg-type]
    return axes[0].figure  # type: ignore[return-value]


# --------------------------------------------------------------------------- gallery


def gallery_grasps() -> list[HandGrasp]:
    """The grasps of the docs' gallery (docs/img/any-hand.png), each a success: the paper hand
    (τr/kr = 1.6) on a circle, a palm of 0.3 l on an ellipse, an asymmetric hand off centre, a
    three-link hand on a hexagon."""
    from ..design import HandDesign
    from ..hands import grasp

    uneven = Hand((Finger((25.0, 45.0), torque_ratios=(2.0,)),
                   Finger((35.0, 45.0), (1.2, 0.8), torque_ratios=(2.0,))))
    palm = Hand.symmetric(Finger(torque_ratios=(2.5,)), 0.3)
    three = Hand.symmetric(Finger((25.0, 30.0, 30.0), (0.7, 0.7, 0.6), (1.0, 1.0, 1.0), (1.0, 1.0)))
    return [grasp(Hand.from_design(HandDesign(torque_ratio=1.6)), Circle(0.5), 0.3),
            grasp(palm, Ellipse(0.7, 0.45, -20.0), 0.15),
            grasp(uneven, Circle(0.5), -0.25),
            grasp(three, regular_polygon(6, 0.6), 0.2)]


def gallery(results: Sequence[HandGrasp] | None = None, *, fig: Figure | None = None,
            title: str = "", ncols: int = 2) -> Figure:
    """Grasps of any hands drawn at their final state, ``ncols`` to a row.

    Parameters
    ----------
    results : the grasps; :func:`gallery_grasps` if None.
    fig : figure to draw on; a new one is made if None.
    title : figure title.
    ncols : panels per row.

    Returns
    -------
    Figure
        One axes per grasp (:func:`plot_hand_grasp`), titled with its outcome, object and hand.
    """
    results = gallery_grasps() if results is None else list(results)
    nrows = -(-len(results) // ncols)
    if fig is None:
        fig, axes = panel_figure(nrows, ncols, (3.6, 2.6), margins=(0.6, 0.2, 0.5, 0.9),
                                 gaps=(0.6, 1.0))
    else:
        axes = fig.subplots(nrows, ncols, squeeze=False)
    with plt.rc_context(STYLE):
        for ax, res in zip(axes.ravel(), results, strict=False):
            plot_hand_grasp(res, ax=ax)
            ax.set_title(f"{res.outcome.name.lower().replace('_', ' ')}, max F_Ru l/k₁ = {_peak(res)}\n"
                         f"{hand_label(res.hand)}; {res.shape.label}, x_c/l = {res.offset:g}",
                         fontsize=8, **TITLE)
        for ax in axes.ravel()[len(results):]:
            ax.set_visible(False)
        models = sorted({model_name({"mechanics": "contacts",
                                     "contact_law": getattr(res, "contact_law", None)})
                         for res in results})
        fig.suptitle(titled(title, ", ".join(models)))
    return fig


__all__ = ["HandDrawing", "HandScene", "draw_hand", "draw_object", "finger_joints", "gallery",
           "gallery_grasps", "hand_scene", "link_colours", "outline", "plot_hand_grasp"]
