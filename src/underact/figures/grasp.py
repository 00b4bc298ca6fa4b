"""Drawings of one grasp: the hand, the object, contact forces and the force history."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

if TYPE_CHECKING:
    from ..simulate import GraspResult

FINGER_COLOURS = ("#1f4e79", "#7a2e8c")
FORCE_COLOUR = "#c0392b"


def hand_points(angles: np.ndarray, side: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Joint and tip positions of both fingers [l] for joint angles (psi1..psi4) [rad].

    Returns two (3, 2) arrays (base, joint, tip) for finger 1 and finger 2;
    ``side = -1`` mirrors the drawing (object offset towards ``-x``).
    """
    psi1, psi2, psi3, psi4 = angles
    def finger(p: float, d: float, sign: float) -> np.ndarray:
        j = np.array([np.cos(p), np.sin(p)])
        t = j + np.array([np.cos(p + d), np.sin(p + d)])
        pts = np.stack([np.zeros(2), j, t])
        pts[:, 0] *= sign
        return pts
    return finger(psi1, psi2, side), finger(psi3, psi4, -side)


def _contact_points(result: GraspResult, angles: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Contact point and force vector of each loaded link at the final state."""
    side = 1.0 if result.obj.offset >= 0 else -1.0
    centre = np.array(result.object_center)
    r = result.obj.radius
    f1, f2 = hand_points(angles, side)
    out = []
    normal = result.trace.normal[-1]
    tangential = result.trace.tangential[-1]
    segments = [(f1[0], f1[1]), (f1[1], f1[2]), (f2[0], f2[1]), (f2[1], f2[2])]
    for k, (p0, p1) in enumerate(segments):
        if normal[k] <= 0:
            continue
        e = (p1 - p0) / np.linalg.norm(p1 - p0)
        s = float(np.clip(np.dot(centre - p0, e), 0.0, 1.0))
        point = p0 + s * e
        n = (centre - point) / max(np.linalg.norm(centre - point), 1e-12)
        out.append((centre - r * n, normal[k] * n - tangential[k] * e))
    return out


def plot_grasp(result: GraspResult, ax: Axes | None = None, force_scale: float | None = None) -> Axes:
    """Draw the hand and the object at the end of the grasp sequence.

    Links are drawn as lines (finger 1, the first touched, dark blue), the
    object as a circle, each contact's force on the object as a red arrow and
    the unbalanced force ``F_Ru`` from the object's centre. Arrows are scaled
    so the largest is 0.4 l unless ``force_scale`` [l per k1/l] is given.
    Returns the axes.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4.5))
    angles = result.final_angles
    side = 1.0 if result.obj.offset >= 0 else -1.0
    f1, f2 = hand_points(angles, side)
    ax.axhline(0.0, color="0.6", lw=1, zorder=0)
    ax.fill_between([-2.2, 2.2], -0.12, 0.0, color="0.9", zorder=0)
    for pts, colour, label in ((f1, FINGER_COLOURS[0], "finger 1"), (f2, FINGER_COLOURS[1], "finger 2")):
        ax.plot(pts[:, 0], pts[:, 1], "-", color=colour, lw=4, solid_capstyle="round", label=label)
        ax.plot(pts[:2, 0], pts[:2, 1], "o", color="white", mec=colour, ms=7, mew=2)
    centre = np.array(result.object_center)
    ax.add_patch(Circle(tuple(centre), result.obj.radius, fc="#f2d7a6", ec="#8a6d3b", lw=1.5, alpha=0.9))
    contacts = _contact_points(result, angles)
    total = np.array(result.trace.force[-1])
    biggest = max([float(np.linalg.norm(f)) for _, f in contacts] + [float(np.linalg.norm(total)), 1e-12])
    scale = force_scale if force_scale is not None else 0.4 / biggest
    for point, force in contacts:
        ax.annotate("", xy=tuple(point + scale * force), xytext=tuple(point),
                    arrowprops={"arrowstyle": "-|>", "color": FORCE_COLOUR, "lw": 1.5})
    if np.linalg.norm(total) > 0:
        ax.annotate("", xy=tuple(centre + scale * total), xytext=tuple(centre),
                    arrowprops={"arrowstyle": "-|>", "color": "black", "lw": 2})
    peak = "n/a" if result.max_force is None else f"{result.max_force:.3g}"
    ax.set_title(
        f"r/l={result.obj.radius:g}, x_c/l={result.obj.offset:g}, τr/kr={result.hand.torque_ratio:g}, "
        f"scenario {result.scenario}\n{result.outcome.name.lower()}, max F_Ru l/k1 = {peak}",
        fontsize=9,
    )
    ax.set_aspect("equal")
    ax.set_xlim(-2.1, 2.1)
    ax.set_ylim(-0.15, max(2.1, centre[1] + result.obj.radius + 0.1))
    ax.set_xlabel("x / l")
    ax.set_ylabel("y / l")
    return ax


def plot_force_history(result: GraspResult, ax: Axes | None = None) -> Axes:
    """Unbalanced force ``|F_Ru| l/k1`` against the actuator torque, with events and the limit."""
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5))
    t = result.trace
    ax.plot(t.progress, t.force_magnitude, color="black", lw=2, label="|F_Ru| l/k1")
    for k, colour in zip(range(4), ("#1f4e79", "#5b9bd5", "#7a2e8c", "#c39bd3"), strict=True):
        if np.any(t.normal[:, k] > 0):
            ax.plot(t.progress, t.normal[:, k], lw=1, color=colour, label=f"F_N link {k + 1}")
    ax.axhline(result.hand.force_limit, color=FORCE_COLOUR, ls="--", lw=1, label="force limit")
    for e in result.events:
        ax.axvline(e.progress, color="0.7", lw=0.8)
        ax.text(e.progress, ax.get_ylim()[1], " " + e.name, rotation=90, va="top", fontsize=7, color="0.4")
    ax.set_xlabel("actuator torque τ/k1 (finger 2 proximal) [rad]")
    ax.set_ylabel("force [k1/l]")
    ax.legend(fontsize=7, loc="upper left")
    return ax


def plot_grasp_summary(result: GraspResult, fig: Figure | None = None, **kwargs: Any) -> Figure:
    """The grasp drawing beside its force history, in one figure."""
    if fig is None:
        fig = plt.figure(figsize=(10, 4.5))
    ax1, ax2 = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.1, 1]})
    plot_grasp(result, ax=ax1, **kwargs)
    plot_force_history(result, ax=ax2)
    fig.tight_layout()
    return fig
