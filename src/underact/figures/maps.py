"""Unbalanced-force maps over object position and torque ratio (Figs. 9 and 14).

Each panel shows, for one object radius, the maximum unbalanced force
``F_Ru l/k1`` of every enveloping grasp over torque ratio (horizontal) and
object position ``x_c/l`` (vertical). Grasps that never envelop the object are
hatched; enveloping grasps whose force exceeded the limit are black. All panels
share one colour scale, from 0 to the force limit, and one vertical scale (so a
small successful range looks small beside a large one), and the figure's title
names the mechanics that computed the sweep.

With ``outcomes=True`` a second row colours every cell by its
:class:`~underact.core.outcomes.Outcome`, with a legend of the outcome names, so
that each feature of a map (a hatched pocket, an island, stripes) can be traced to
how those grasps ended.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.colors import BoundaryNorm, ListedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle

from ..core.outcomes import Outcome, is_enveloped
from . import FORCE_CMAP, LABELS, STYLE, TITLE, dataset_model, panel_figure, titled

#: Headroom above the largest enveloped position in each panel [fraction].
_HEADROOM = 0.15
_HATCH = "////"
_LIMIT_COLOUR = "black"
_RANGE_COLOUR = "tab:blue"
#: One colour per outcome, the same in every figure: force-limited grasps black as in
#: the force panels, the failures without envelopment in hues apart from the range line.
OUTCOME_COLOURS: dict[Outcome, str] = {
    Outcome.SUCCESS: "#fdb863",
    Outcome.FORCE_LIMIT: "black",
    Outcome.TIP_CONTACT: "#80cdc1",
    Outcome.SIDE_CONTACT: "#018571",
    Outcome.FOLD: "#c2a5cf",
    Outcome.NO_ENVELOPE: "#a6dba0",
    Outcome.DISTAL_FIRST_CONTACT: "#bababa",
    Outcome.MISS: "#f0f0f0",
    Outcome.BASE_CONTACT: "#7b3294",
    Outcome.LIFTOFF: "#ffff99",
    Outcome.NOT_CONVERGED: "#d7191c",
}
_OUTCOME_CMAP = ListedColormap([OUTCOME_COLOURS[o] for o in Outcome])
_OUTCOME_NORM = BoundaryNorm(np.arange(len(Outcome) + 1) - 0.5, len(Outcome))


def outcome_label(outcome: Outcome) -> str:
    """An outcome's name as a legend says it: ``"no envelope"``."""
    return outcome.name.lower().replace("_", " ")


def _cells(ds_r: xr.Dataset, key: str) -> np.ndarray:
    """A (x_c, torque_ratio) array of one radius, x_c along the first axis."""
    return ds_r[key].transpose("x_c", "torque_ratio").values


def _top(ds_r: xr.Dataset) -> float:
    """The upper end of the y range of one radius's panel [l]: the largest enveloped
    position with :data:`_HEADROOM`, within the grid (the whole grid if nothing envelops)."""
    xc = ds_r["x_c"].values
    top = xc[is_enveloped(_cells(ds_r, "outcome")).any(axis=1)].max(initial=0.0)
    step = xc[1] - xc[0] if xc.size > 1 else 0.0
    return float(min(xc[-1], top * (1 + _HEADROOM) + step) or xc[-1])


def force_panel(ds_r: xr.Dataset, ax: Axes | None = None, *,
                norm: Normalize | None = None, range_var: str = "x_cmax",
                ymax: float | None = None) -> Axes:
    """Draw the force map of one object radius.

    Parameters
    ----------
    ds_r : sweep Dataset of one radius, dims ``x_c`` and ``torque_ratio``,
        with variables ``outcome``, ``max_force`` [k1/l] and ``range_var`` [l].
    ax : axes to draw on; a new figure is made if None.
    norm : colour normalisation of the force; 0 to ``ds_r.force_limit`` if None.
    range_var : the successful-range variable drawn as a step line.
    ymax : upper end of the y axis [l]; a little above this radius's largest enveloped
        position if None.

    Returns
    -------
    Axes
        The axes drawn on; its first QuadMesh holds the in-limit forces, its second the
        grasps over the limit, each over the rows of ``x_c`` up to two beyond the y range
        (above it every grasp is outside the enveloped range).
    """
    if ax is None:
        _, ax = plt.subplots()
    norm = norm or Normalize(0.0, float(ds_r.attrs["force_limit"]))
    tr = ds_r["torque_ratio"].values
    xc = ds_r["x_c"].values
    code = _cells(ds_r, "outcome")
    force = _cells(ds_r, "max_force")
    ylim = (0.0, _top(ds_r) if ymax is None else ymax)
    # The cells above the y range are clipped away: the meshes leave them out but for two
    # rows, so that every cell in view has the edges it has in the whole grid.
    rows = slice(0, int(np.searchsorted(xc, ylim[1], side="right")) + 2)
    xc, code, force = xc[rows], code[rows], force[rows]
    ax.add_patch(Rectangle((0, 0), 1, 1, transform=ax.transAxes, facecolor="white",
                           edgecolor="0.6", hatch=_HATCH, linewidth=0, zorder=0))
    ax.pcolormesh(tr, xc, np.ma.masked_where(code != Outcome.SUCCESS, force),
                  cmap=FORCE_CMAP, norm=norm, shading="nearest", rasterized=True)
    ax.pcolormesh(tr, xc, np.ma.masked_where(code != Outcome.FORCE_LIMIT, np.ones_like(force)),
                  cmap=ListedColormap([_LIMIT_COLOUR]), shading="nearest", rasterized=True)
    return _range_axes(ax, ds_r, range_var, ylim)


def _range_axes(ax: Axes, ds_r: xr.Dataset, range_var: str, ylim: tuple[float, float],
                suffix: str = "") -> Axes:
    """Draw the successful range of one radius as a step line over its torque ratios and
    label the panel (axes, limits, ``r/l`` title with ``suffix``)."""
    tr = ds_r["torque_ratio"].values
    ax.step(tr, ds_r[range_var].values, where="mid", color=_RANGE_COLOUR, linewidth=0.9)
    ax.set_ylim(*ylim)
    ax.set_xlim(tr[0], tr[-1])
    ax.set_xlabel(LABELS["torque_ratio"])
    ax.set_ylabel(LABELS["x_c"])
    ax.set_title(f"r/l = {float(ds_r['r']):g}{suffix}", **TITLE)
    return ax


def outcome_panel(ds_r: xr.Dataset, ax: Axes | None = None, *, range_var: str = "x_cmax",
                  ymax: float | None = None) -> Axes:
    """Colour every cell of one radius by the outcome of its grasp.

    Parameters
    ----------
    ds_r : sweep Dataset of one radius, dims ``x_c`` and ``torque_ratio``, with
        ``outcome`` and ``range_var`` [l].
    ax : axes to draw on; a new figure is made if None.
    range_var : the successful-range variable drawn as a step line.
    ymax : upper end of the y axis [l]; as :func:`force_panel` if None.

    Returns
    -------
    Axes
        Its first QuadMesh holds the outcome codes (:data:`OUTCOME_COLOURS`).
    """
    if ax is None:
        _, ax = plt.subplots()
    tr = ds_r["torque_ratio"].values
    xc = ds_r["x_c"].values
    code = _cells(ds_r, "outcome")
    ylim = (0.0, _top(ds_r) if ymax is None else ymax)
    rows = slice(0, int(np.searchsorted(xc, ylim[1], side="right")) + 2)
    ax.pcolormesh(tr, xc[rows], code[rows], cmap=_OUTCOME_CMAP, norm=_OUTCOME_NORM,
                  shading="nearest", rasterized=True)
    return _range_axes(ax, ds_r, range_var, ylim, ": outcome")


def force_map(ds: xr.Dataset, *, radii: Sequence[float] | None = None,
              fig: Figure | None = None, title: str = "", range_var: str = "x_cmax",
              sharey: bool = True, outcomes: bool = False) -> Figure:
    """Force maps of several radii side by side with one colour bar (Fig. 9, Fig. 14).

    Parameters
    ----------
    ds : sweep Dataset with dims ``r``, ``x_c``, ``torque_ratio`` and a
        ``force_limit`` attribute [k1/l].
    radii : object radii to draw [l]; all of ``ds.r`` if None.
    fig : figure to draw on; a new one is made if None.
    title : figure title; the mechanics (and contact law) of ``ds`` follow it
        (:func:`underact.figures.dataset_model`).
    range_var : successful-range variable drawn as a step line in each panel.
    sharey : one y scale for all panels (the largest panel's); if False each panel
        has its own, and its title says so.
    outcomes : a second row of panels colouring each cell by its outcome
        (:func:`outcome_panel`), with a legend of the outcomes present.

    Returns
    -------
    Figure
        One axes per radius (then, with ``outcomes``, one outcome axes per radius)
        followed by the colour-bar axes.
    """
    radii = [float(r) for r in (ds["r"].values if radii is None else radii)]
    nrows = 2 if outcomes else 1
    if fig is None:
        bottom = 1.95 if outcomes else 1.0
        fig, grid = panel_figure(nrows, len(radii), (2.5, 2.5), margins=(0.65, 1.05, bottom, 0.6),
                                 gaps=(0.6, 0.75))
    else:
        grid = fig.subplots(nrows, len(radii), squeeze=False)
    axes = grid[0]
    with plt.rc_context(STYLE):
        norm = Normalize(0.0, float(ds.attrs["force_limit"]))
        ymax = max(_top(ds.sel(r=r)) for r in radii) if sharey else None
        for ax, r in zip(axes, radii, strict=True):
            force_panel(ds.sel(r=r), ax, norm=norm, range_var=range_var, ymax=ymax)
            if not sharey:
                ax.set_title(f"{ax.get_title()} (own y scale)", **TITLE)
        if outcomes:
            for ax, r in zip(grid[1], radii, strict=True):
                outcome_panel(ds.sel(r=r), ax, range_var=range_var, ymax=ymax)
            for ax in axes:
                ax.set_xlabel("")
        for row in grid:
            for ax in row[1:]:
                ax.set_ylabel("")
                if sharey:
                    ax.tick_params(labelleft=False)
        pos = axes[-1].get_position()
        width = fig.get_figwidth()
        cax = fig.add_axes((pos.x1 + 0.2 / width, pos.y0, 0.12 / width, pos.height))
        bar = fig.colorbar(axes[0].collections[0], cax=cax)
        bar.set_label(LABELS["max_force"])
        handles = [
            Patch(facecolor=_LIMIT_COLOUR, label=f"enveloped, force > {norm.vmax:g}"),
            Patch(facecolor="white", edgecolor="0.6", hatch=_HATCH, label="not enveloped"),
            plt.Line2D([], [], color=_RANGE_COLOUR, label=r"successful range $x_{c\,max}$"),
        ]
        height = fig.get_figheight()
        if outcomes:
            present = set(np.unique(ds["outcome"].sel(r=radii).values).tolist())
            shown = [o for o in Outcome if int(o) in present]
            fig.legend(handles=[Patch(facecolor=OUTCOME_COLOURS[o], edgecolor="0.5", linewidth=0.4,
                                      label=outcome_label(o)) for o in shown],
                       loc="lower center", ncols=min(len(shown), 8), frameon=False,
                       title="outcome (lower row)", bbox_to_anchor=(0.5, 0.0))
            fig.legend(handles=handles, loc="lower center", ncols=3, frameon=False,
                       bbox_to_anchor=(0.5, 0.85 / height))
        else:
            fig.legend(handles=handles, loc="lower center", ncols=3, frameon=False)
        fig.suptitle(titled(title, dataset_model(ds)))
    return fig
