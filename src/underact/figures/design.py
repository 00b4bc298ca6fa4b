"""The quality landscape of a design search (:func:`underact.optimize.optimise`).

One panel per pair of free design variables: every design evaluated,
coloured by its set quality (a projection: the other free variables vary
from point to point), optionally over a slice through the optimum
(:func:`underact.optimize.landscape_slice`, the others held at the best
design), the best design starred and the paper's design crossed. With one
free variable the panel is the quality against it, the paper design's
quality a dashed line.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from ..optimize import DesignResult, paper_value
from ..optimize import pairs as default_pairs
from . import QUALITY_CMAP, STYLE, TITLE, panel_figure

#: Axis labels of the design variables.
LABELS = {
    "torque_ratio": "torque ratio τᵣ/kᵣ",
    "rest_proximal": "proximal rest angle φ₁ [deg]",
    "rest_distal": "distal rest angle φ₂ [deg]",
    "stiffness_ratio": "stiffness ratio kᵣ",
    "link_ratio": "link ratio l₂/l₁",
    "palm_width": "palm width w/l",
    "target": "target xₜ/l",
    "torque_ratio2": "finger 2's torque ratio τᵣ/kᵣ",
    "rest_proximal2": "finger 2's φ₁ [deg]",
    "rest_distal2": "finger 2's φ₂ [deg]",
    "stiffness_ratio2": "finger 2's kᵣ",
    "link_ratio2": "finger 2's l₂/l₁",
}
_STAR: dict[str, Any] = {"marker": "*", "s": 140, "color": "white", "edgecolors": "black",
                         "linewidths": 0.8, "zorder": 5, "clip_on": False}
_PAPER: dict[str, Any] = {"marker": "X", "s": 60, "color": "tab:red", "edgecolors": "white",
                          "linewidths": 0.6, "zorder": 5, "clip_on": False}

Slices = Mapping[tuple[str, str], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _values(result: DesignResult) -> tuple[list[dict[str, float]], np.ndarray, np.ndarray]:
    evals = [e for e in result.evaluations if e.stage != "paper"]
    designs = [e.design for e in evals]
    values = np.array([e.value for e in evals])
    refine = np.array([e.stage == "refine" for e in evals])
    return designs, values, refine


def _pair_panel(ax: Axes, result: DesignResult, x: str, y: str, norm: Normalize,
                slices: Slices | None) -> Any:
    designs, values, refine = _values(result)
    cut = slices.get((x, y)) if slices else None
    sliced = cut is not None
    if cut is not None:
        xs, ys, grid = cut
        ax.contourf(xs, ys, grid, levels=12, cmap=QUALITY_CMAP, norm=norm)
    order = np.argsort(values, kind="stable")  # the best drawn on top
    px = np.array([designs[i][x] for i in order])
    py = np.array([designs[i][y] for i in order])
    marker_size = np.where(refine[order], 8.0, 14.0) if sliced else np.where(refine[order], 14.0, 26.0)
    art = ax.scatter(px, py, c=values[order], cmap=QUALITY_CMAP, norm=norm, s=marker_size,
                     edgecolors=["none" if r else "0.3" for r in refine[order]], linewidths=0.4,
                     zorder=3)
    ax.scatter([result.design[x]], [result.design[y]], **_STAR)
    bounds = result.space.bounds
    if all(bounds[v][0] <= paper_value(v) <= bounds[v][1] for v in (x, y)):
        ax.scatter([paper_value(x)], [paper_value(y)], **_PAPER)
    ax.set_xlim(*bounds[x])
    ax.set_ylim(*bounds[y])
    ax.set_xlabel(LABELS[x])
    ax.set_ylabel(LABELS[y])
    return art


def _line_panel(ax: Axes, result: DesignResult, x: str) -> None:
    designs, values, refine = _values(result)
    px = np.array([d[x] for d in designs])
    ax.scatter(px[~refine], values[~refine], s=22, color="0.55", label="coarse", zorder=3)
    ax.scatter(px[refine], values[refine], s=12, color="tab:blue", label="refinement", zorder=3)
    ax.scatter([result.design[x]], [result.quality.value], label="best", **_STAR)
    ax.axhline(result.paper.value, color="tab:red", ls="--", lw=1, label="paper design")
    ax.set_xlim(*result.space.bounds[x])
    ax.set_xlabel(LABELS[x])
    ax.set_ylabel("set quality")
    ax.legend(loc="best", frameon=False)


def landscape(result: DesignResult, ax: Axes | None = None, *,
              pairs: Sequence[tuple[str, str]] | None = None,
              slices: Slices | None = None) -> Figure:
    """Draw the quality landscape of a design search.

    Parameters
    ----------
    result : DesignResult
        Of :func:`underact.optimize.optimise`.
    ax : matplotlib Axes, optional
        Draw only the first pair (or the one free variable) on it; default a
        new figure with a panel per pair.
    pairs : sequence of (str, str), optional
        Pairs of free variables; default :func:`underact.optimize.pairs` (at most 6).
    slices : mapping, optional
        ``(x, y) -> (xs, ys, values)`` of :func:`underact.optimize.landscape_slice`,
        drawn as filled contours under the points.

    Returns
    -------
    Figure
    """
    free = result.space.free
    chosen = list(pairs) if pairs is not None else default_pairs(result.space)
    n = 1 if ax is not None or len(free) < 2 else len(chosen)
    own = ax is None
    if ax is None:
        cols = min(n, 3)
        rows = -(-n // cols)
        fig, axes = panel_figure(rows, cols, (2.8, 2.4), margins=(0.75, 0.9, 0.6, 0.6),
                                 gaps=(0.75, 0.8))
        flat = list(axes.ravel())
        for extra in flat[n:]:
            extra.set_visible(False)
    else:
        fig = ax.figure  # type: ignore[assignment]
        flat = [ax]
    with plt.rc_context(STYLE):
        best = result.quality.value
        if not free:
            flat[0].text(0.5, 0.5, f"no free variable\nset quality {best:.4g}", ha="center",
                         va="center", transform=flat[0].transAxes)
            flat[0].set_axis_off()
        elif len(free) == 1:
            _line_panel(flat[0], result, free[0])
        else:
            values = np.array([e.value for e in result.evaluations])
            top = max([float(values.max())] + [float(np.max(s[2])) for s in (slices or {}).values()])
            norm = Normalize(0.0, top if top > 0 else 1.0)
            art = None
            for panel, (x, y) in zip(flat[:n], chosen[:n], strict=True):
                art = _pair_panel(panel, result, x, y, norm, slices)
            if art is not None:
                fig.colorbar(art, ax=flat[:n], label="set quality", shrink=0.9, pad=0.02)
        p = result.problem
        count = len(p.object_set)
        title = (f"best {best:.4g}, paper design {result.paper.value:.4g} "
                 f"(σ/l = {p.sigma:g}, {count} object{'s' if count != 1 else ''})")
        if own:
            fig.suptitle("design landscape: " + title)
        else:
            flat[0].set_title(title, **TITLE)
    return fig  # type: ignore[return-value]


__all__ = ["LABELS", "landscape"]
