"""Drawings of one grasp: the hand, the object, contact forces and the force history.

A grasp is drawn at one instant of its quasi-static trace
(:attr:`underact.simulate.GraspResult.trace`). :func:`grasp_scene` reduces
that instant to numbers (link end points, contact points and forces), which
the matplotlib drawings here, the animation (:mod:`underact.figures.animation`)
and the browser explorer (:mod:`underact.explore`) all draw from.
:func:`draw_summary` draws the grasp and its force history up to an instant:
the still ``--plot`` is its last instant, each animation frame one instant.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
from matplotlib.ticker import MaxNLocator, MultipleLocator

from ..core import geometry
from . import model_name

if TYPE_CHECKING:
    from ..simulate import GraspResult

FINGER_COLOURS = ("#1f4e79", "#7a2e8c")
LINK_COLOURS = ("#1f4e79", "#5b9bd5", "#7a2e8c", "#c39bd3")
FORCE_COLOUR = "#c0392b"
#: The smallest text of a grasp's drawing [pt]: 10 px at matplotlib's default 100 dpi.
SMALL_TEXT = 7.2
#: Length of the largest force arrow of a grasp [l].
ARROW_LENGTH = 0.4
#: Size of the summary figure (grasp beside force history) [in].
SUMMARY_SIZE = (10.0, 4.5)
#: Look of the object (a patch's keyword arguments).
OBJECT_STYLE: dict[str, Any] = {"fc": "#f2d7a6", "ec": "#8a6d3b", "lw": 1.5, "alpha": 0.9}


def hand_points(angles: np.ndarray, side: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Joint and tip positions of both fingers [l] for joint angles (psi1..psi4) [rad].

    Returns two (3, 2) arrays (base, joint, tip) for finger 1 and finger 2;
    ``side = -1`` mirrors the drawing (object offset towards ``-x``). Finger 2
    is finger 1's mirror image (:func:`underact.core.geometry.finger_points`
    gives each in its own finger frame).
    """
    psi1, psi2, psi3, psi4 = angles

    def finger(proximal: float, distal: float, sign: float) -> np.ndarray:
        joint, tip = geometry.finger_points(proximal, distal)
        pts = np.stack([np.zeros(2), joint, tip])
        pts[:, 0] *= sign
        return pts

    return finger(psi1, psi2, side), finger(psi3, psi4, -side)


@dataclass(frozen=True)
class GraspScene:
    """One instant of a grasp, as numbers to draw (lengths [l], forces [k1/l]).

    ``contacts`` holds, for each loaded link, its number (1-4), the contact
    point on the object and the link's force on the object; ``force`` is the
    unbalanced force ``F_Ru`` on the object; ``event`` the latest contact
    event reached at ``progress`` [k1].
    """

    finger1: np.ndarray  #: (3, 2) base, joint 2, tip of finger 1
    finger2: np.ndarray  #: (3, 2) base, joint 4, tip of finger 2
    centre: np.ndarray  #: (2,) object centre
    radius: float
    contacts: tuple[tuple[int, np.ndarray, np.ndarray], ...]
    force: np.ndarray  #: (2,)
    progress: float
    event: str


def _index(result: GraspResult, index: int) -> int:
    n = result.trace.progress.size
    if not -n <= index < n:
        raise IndexError(f"trace index {index} outside a trace of {n} samples")
    return index % n


def last_event(events: Sequence[tuple[float, str]], progress: float) -> str:
    """Name of the last of ``events`` (progress [k1], name) reached at ``progress`` ("" if none)."""
    reached = [name for p, name in events if p <= progress]
    return reached[-1] if reached else ""


def latest_event(result: GraspResult, progress: float) -> str:
    """Name of the last event of ``result`` reached at ``progress`` [k1] ("" if none)."""
    return last_event([(e.progress, e.name) for e in result.events], progress)


def grasp_scene(result: GraspResult, index: int = -1) -> GraspScene:
    """The hand, object and forces of ``result`` at trace sample ``index`` (default: final state).

    A contact point is the object point nearest to the link's centre line;
    the force is ``F_N n - F_T e`` with ``n`` the link's inner normal towards
    the object and ``e`` the link direction (tangential force positive
    towards the joint, :class:`underact.core.analytic.chain.GraspState`).
    """
    i = _index(result, index)
    t = result.trace
    side = 1.0 if result.obj.offset >= 0 else -1.0
    centre = np.array(result.object_center, dtype=float)
    r = result.obj.radius
    f1, f2 = hand_points(t.angles[i], side)
    segments = [(f1[0], f1[1]), (f1[1], f1[2]), (f2[0], f2[1]), (f2[1], f2[2])]
    contacts = []
    for k, (p0, p1) in enumerate(segments):
        if t.normal[i, k] <= 0:
            continue
        e = (p1 - p0) / np.linalg.norm(p1 - p0)
        point = p0 + float(np.clip(np.dot(centre - p0, e), 0.0, 1.0)) * e
        n = (centre - point) / max(float(np.linalg.norm(centre - point)), 1e-12)
        contacts.append((k + 1, centre - r * n, t.normal[i, k] * n - t.tangential[i, k] * e))
    progress = float(t.progress[i])
    return GraspScene(f1, f2, centre, r, tuple(contacts), np.array(t.force[i], dtype=float),
                      progress, latest_event(result, progress))


def force_scale(result: GraspResult) -> float:
    """Arrow scale [l per k1/l]: the largest force of the whole trace is :data:`ARROW_LENGTH` long.

    One scale for every instant, so arrows grow as the forces do.
    """
    t = result.trace
    contact = np.hypot(t.normal, t.tangential)
    biggest = max(float(np.max(contact, initial=0.0)), float(np.max(t.force_magnitude, initial=0.0)))
    return ARROW_LENGTH / max(biggest, 1e-12)


def _title(result: GraspResult) -> str:
    peak = "n/a" if result.max_force is None else f"{result.max_force:.3g}"
    return (f"r/l={result.obj.radius:g}, x_c/l={result.obj.offset:g}, τr/kr={result.hand.torque_ratio:g}, "
            f"scenario {result.scenario}\n{result.outcome.name.lower()}, max F_Ru l/k1 = {peak} "
            f"({_model(result)})")


def _model(result: Any) -> str:
    """The mechanics (and contact law) of a grasp result, as its title says them."""
    return model_name({"mechanics": getattr(result, "mechanics", "contacts"),
                       "contact_law": getattr(result, "contact_law", None)})


def scene_axes(ax: Axes, title: str, xlim: tuple[float, float], ylim: tuple[float, float]) -> None:
    """The fixed frame of a drawing of a hand: the palm line (``y = 0``) with the palm's side
    shaded below it, equal scales, limits [l], ticks every link length, labels and ``title``."""
    ax.axhline(0.0, color="0.6", lw=1, zorder=0)
    ax.fill_between([xlim[0] - 0.1, xlim[1] + 0.1], -0.12, 0.0, color="0.9", zorder=0)
    ax.set_title(title, fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    # Ticks every link length: drawing tick labels is most of a frame's cost.
    ax.xaxis.set_major_locator(MultipleLocator(1.0))
    ax.yaxis.set_major_locator(MultipleLocator(1.0))
    ax.set_xlabel("x / l")
    ax.set_ylabel("y / l")


def grasp_axes(ax: Axes, result: GraspResult) -> None:
    """The parts of the grasp drawing that stay put: palm line, limits, ticks, labels, title."""
    scene_axes(ax, _title(result), (-2.1, 2.1),
               (-0.15, max(2.1, result.object_center[1] + result.obj.radius + 0.1)))


def draw_fingers(ax: Axes, fingers: Sequence[np.ndarray] | np.ndarray, colours: Sequence[str] = FINGER_COLOURS,
                 labels: Sequence[str] = ("finger 1", "finger 2"), **style: Any) -> list[Artist]:
    """Each finger's links as one thick line through its (m, 2) joints and tip [l], with a white
    dot on each joint; ``style`` overrides the line's look. Returns the artists, each finger's
    line then its joints."""
    artists: list[Artist] = []
    line = {"lw": 4, "solid_capstyle": "round", **style}
    for pts, colour, label in zip(fingers, colours, labels, strict=True):
        artists += ax.plot(pts[:, 0], pts[:, 1], "-", color=colour, label=label, **line)
        artists += ax.plot(pts[:-1, 0], pts[:-1, 1], "o", color="white", mec=colour, ms=7, mew=2,
                           alpha=style.get("alpha"), zorder=style.get("zorder"))
    return artists


def draw_arrows(ax: Axes, arrows: Sequence[tuple[np.ndarray, np.ndarray, str, float]],
                scale: float) -> list[Artist]:
    """Force arrows ``(start [l], force [k1/l], colour, line width)``, ``scale`` [l per k1/l] long."""
    return [ax.annotate("", xy=tuple(start + scale * force), xytext=tuple(start),
                        arrowprops={"arrowstyle": "-|>", "color": colour, "lw": width})
            for start, force, colour, width in arrows]


def instant_label(ax: Axes, progress: float, event: str) -> Artist:
    """The instant's progress [k1] and latest event, in the top left corner."""
    return ax.text(0.02, 0.98, f"τ/k1 = {progress:.3f}\n{event}", transform=ax.transAxes,
                   va="top", ha="left", fontsize=8, color="0.25")


def grasp_instant(ax: Axes, result: GraspResult, index: int, scale: float) -> list[Artist]:
    """Draw the hand, the object and the forces at trace sample ``index``; return the artists."""
    scene = grasp_scene(result, index)
    artists: list[Artist] = [ax.add_patch(Circle(tuple(scene.centre), scene.radius, **OBJECT_STYLE))]
    artists += draw_fingers(ax, (scene.finger1, scene.finger2))
    arrows = [(point, force, FORCE_COLOUR, 1.5) for _, point, force in scene.contacts]
    if np.linalg.norm(scene.force) > 0:
        arrows.append((scene.centre, scene.force, "black", 2.0))
    artists += draw_arrows(ax, arrows, scale)
    artists.append(instant_label(ax, scene.progress, scene.event))
    return artists


def draw_grasp(ax: Axes, result: GraspResult, index: int = -1, scale: float | None = None) -> Axes:
    """Draw the hand, the object and the forces of ``result`` at trace sample ``index`` on ``ax``.

    Links are lines (finger 1, the first touched, dark blue), the object a
    circle, each contact's force on the object a red arrow and the unbalanced
    force ``F_Ru`` a black arrow from the object's centre; ``scale`` [l per
    k1/l] defaults to :func:`force_scale`. The latest event is written in the
    top left corner. Returns ``ax``.
    """
    grasp_axes(ax, result)
    grasp_instant(ax, result, index, force_scale(result) if scale is None else scale)
    return ax


def plot_grasp(result: GraspResult, ax: Axes | None = None, force_scale: float | None = None) -> Axes:
    """Draw the hand and the object at the end of the grasp sequence (see :func:`draw_grasp`).

    Returns the axes.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4.5))
    return draw_grasp(ax, result, -1, force_scale)


def _history_top(result: GraspResult) -> float:
    t = result.trace
    return max(float(np.max(t.force_magnitude)), float(np.max(t.normal)), result.hand.force_limit)


def history_frame(ax: Axes, curves: Sequence[tuple[str, str, float]], force_limit: float,
                  end: float, top: float, xlabel: str) -> Legend:
    """The fixed frame of a force history: limits (progress up to ``end`` [k1], forces up to
    ``top`` [k1/l]), the force limit, labels and a legend of ``curves`` (label, colour, line
    width), which is returned."""
    handles: list[Artist] = [Line2D([], [], color=colour, lw=width, label=label)
                             for label, colour, width in curves]
    handles.append(ax.axhline(force_limit, color=FORCE_COLOUR, ls="--", lw=1, label="force limit"))
    end = max(end, 1e-3)
    ax.set_xlim(-0.02 * end, end * 1.02)
    ax.set_ylim(-0.03 * top, 1.08 * top)
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("force [k1/l]")
    # Middle left: below the event labels hanging from the top, left of the curves' rise
    return ax.legend(handles=handles, fontsize=SMALL_TEXT, loc="center left", bbox_to_anchor=(0.03, 0.5))


#: The event marks of a drawing, kept from one instant to the next: (progress [k1], label,
#: top [k1/l]) -> the line and the label drawn (:func:`mark_events`).
EventMarks = dict[tuple[float, str, float], tuple[Artist, Artist]]


def mark_events(ax: Axes, events: Sequence[tuple[float, str]], progress: float,
                top: float, marks: EventMarks | None = None) -> list[Artist]:
    """A vertical line and a label at each of ``events`` (progress [k1], name) reached at
    ``progress``, labels hanging from ``top`` [k1/l]; events at the same progress share one
    line and one label (their names one a line).

    With ``marks``, the line and label of an event drawn before and still on ``ax`` are
    returned again, unchanged, instead of new ones; new ones are added to ``marks``.
    """
    groups: list[tuple[float, list[str]]] = []
    for p, name in events:
        if p > progress:
            continue
        if groups and abs(p - groups[-1][0]) <= 1e-9 * max(1.0, abs(p)):
            groups[-1][1].append(name)
        else:
            groups.append((p, [name]))
    artists: list[Artist] = []
    lo, hi = ax.get_xlim()
    for p, names in groups:
        # one name a line, so that a group's label is short; on the line's left in the right
        # half of the axes, so that a label at the end stays inside them
        label = "\n".join(f" {name} " for name in names)
        key = (p, label, top)
        pair = None if marks is None else marks.get(key)
        if pair is None or any(a.axes is not ax for a in pair):
            pair = (ax.axvline(p, color="0.7", lw=0.8),
                    ax.text(p, top, label, rotation=90, va="top", fontsize=SMALL_TEXT, color="0.4",
                            ha="right" if p > (lo + hi) / 2 else "left"))
            if marks is not None:
                marks[key] = pair
        artists += pair
    return artists


def history_axes(ax: Axes, result: GraspResult) -> Legend:
    """The parts of the force history that stay put: limits of the whole grasp, the force limit,
    labels and the legend (returned)."""
    t = result.trace
    curves = [("|F_Ru| l/k1", "black", 2.0)]
    curves += [(f"F_N link {k + 1}", colour, 1.0)
               for k, colour in enumerate(LINK_COLOURS) if np.any(t.normal[:, k] > 0)]
    return history_frame(ax, curves, result.hand.force_limit, float(t.progress[-1]),
                         _history_top(result), "actuator torque τ/k1 (finger 2 proximal) [rad]")


def history_instant(ax: Axes, result: GraspResult, index: int,
                    marks: EventMarks | None = None) -> list[Artist]:
    """Draw the forces up to trace sample ``index`` and the events reached (``marks``: see
    :func:`mark_events`); return the artists."""
    i = _index(result, index)
    t = result.trace
    upto = slice(0, i + 1)
    artists = mark_events(ax, [(e.progress, e.name) for e in result.events], float(t.progress[i]),
                          1.08 * _history_top(result), marks)
    artists += ax.plot(t.progress[upto], t.force_magnitude[upto], color="black", lw=2)
    for k, colour in enumerate(LINK_COLOURS):
        if np.any(t.normal[:, k] > 0):
            artists += ax.plot(t.progress[upto], t.normal[upto, k], lw=1, color=colour)
    return artists


def draw_force_history(ax: Axes, result: GraspResult, index: int = -1) -> Axes:
    """Draw ``|F_Ru| l/k1`` and the normal forces against actuator torque up to trace sample ``index``.

    The axes limits are those of the whole grasp, and only the events reached
    by ``index`` are marked, so successive instants draw a growing history
    on fixed axes. Returns ``ax``.
    """
    history_axes(ax, result)
    history_instant(ax, result, index)
    return ax


def plot_force_history(result: GraspResult, ax: Axes | None = None) -> Axes:
    """Unbalanced force ``|F_Ru| l/k1`` against the actuator torque, with events and the limit."""
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5))
    return draw_force_history(ax, result)


class SummaryDrawing:
    """The grasp beside its force history on ``fig``, redrawn at any instant of the grasp.

    The axes, limits, labels and legend are drawn once (fixed layout, no
    layout engine); :meth:`show` replaces the artists of one instant. The
    still figure is one instant (the last); an animation shows one per frame
    (:mod:`underact.figures.animation` animates any subclass: one that
    overrides :attr:`progress`, :meth:`comment`, :meth:`default_scale`,
    :meth:`draw_fixed` and :meth:`draw_instant` draws another kind of grasp,
    as :class:`underact.figures.hand.HandDrawing` does).
    """

    def __init__(self, fig: Figure, result: Any, scale: float | None = None,
                 axes: Sequence[Axes] | None = None) -> None:
        self.fig, self.result = fig, result
        self.scale = self.default_scale() if scale is None else scale
        if axes is None:
            axes = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.1, 1]})
            fig.subplots_adjust(left=0.06, right=0.98, bottom=0.12, top=0.88, wspace=0.2)
        #: The grasp's axes and the force history's (``axes``, or two new ones beside each other).
        self.grasp_ax: Axes = axes[0]
        self.history_ax: Axes = axes[1]
        #: Drawn above the instant's curves, so redrawn after them when only those are drawn.
        self.legend = self.draw_fixed()
        self.artists: list[Artist] = []
        #: The event marks drawn, kept from one instant to the next (:func:`mark_events`).
        self.marks: EventMarks = {}

    @property
    def progress(self) -> np.ndarray:
        """Progress [k1] of each instant that :meth:`show` can draw."""
        return np.asarray(self.result.trace.progress)

    def comment(self) -> str:
        """What an animation file records about the grasp: version and parameters."""
        from .. import __version__

        parameters = self.result.to_dict(trace=False)["parameters"]
        return f"underact {__version__} grasp animation, scenario {self.result.scenario}: {parameters}"

    def default_scale(self) -> float:
        """Arrow scale [l per k1/l] of the whole grasp (:func:`force_scale`)."""
        return force_scale(self.result)

    def draw_fixed(self) -> Legend:
        """Draw what stays put on both axes; return the history's legend."""
        grasp_axes(self.grasp_ax, self.result)
        return history_axes(self.history_ax, self.result)

    def draw_instant(self, index: int) -> list[Artist]:
        """Draw instant ``index`` on both axes; return its artists."""
        return (grasp_instant(self.grasp_ax, self.result, index, self.scale)
                + history_instant(self.history_ax, self.result, index, self.marks))

    def show(self, index: int) -> list[Artist]:
        """Replace the instant drawn by trace sample ``index``; return its artists, in drawing order.

        The artists of the instant shown before that this one returns again (the marks of
        the events reached by both, :attr:`marks`) stay as they were: an artist returned
        again draws what it drew before.
        """
        previous = self.artists
        self.artists = self.draw_instant(index)
        kept = set(self.artists)
        for artist in previous:
            if artist not in kept:
                artist.remove()
        return sorted(self.artists, key=lambda a: a.get_zorder()) + [self.legend]


def draw_summary(fig: Figure, result: GraspResult, index: int = -1, scale: float | None = None) -> Figure:
    """Draw the grasp at trace sample ``index`` beside its force history up to it, on ``fig``.

    Returns ``fig``.
    """
    SummaryDrawing(fig, result, scale).show(index)
    return fig


def plot_grasp_summary(result: GraspResult, fig: Figure | None = None, **kwargs: Any) -> Figure:
    """The grasp drawing at its final state beside its force history, in one figure.

    ``kwargs`` go to :func:`draw_summary` (``scale``).
    """
    if fig is None:
        fig = plt.figure(figsize=SUMMARY_SIZE)
    return draw_summary(fig, result, -1, **kwargs)
