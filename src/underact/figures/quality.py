"""Quality-measure figures over torque ratio and target position (Figs. 10-13).

Contour maps put the torque ratio ``tau_r/k_r`` on the horizontal axis and the
target position ``x_t/l`` on the vertical axis; every panel has its own colour
scale (as in the paper) and marks its optimum with a star.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FormatStrFormatter, MaxNLocator

from ..quality import normalised_average
from . import FORCE_CMAP, LABELS, QUALITY_CMAP, STYLE, TITLE, panel_figure

#: Number of filled contour bands per panel.
LEVELS = 12
_STAR: dict[str, Any] = {"marker": "*", "s": 90, "color": "white", "edgecolors": "black", "linewidths": 0.7,
         "zorder": 3, "clip_on": False}
#: Quality drawn darker where it is higher, as the paper shades Q; forces keep
#: the colours of Figs. 9 and 14.
_Q_CMAP = QUALITY_CMAP + "_r"
#: Plain-text panel labels: mathtext parsing of many distinct strings is slow.
_Q_LABEL = "Q [l/k₁]"


def _levels(values: np.ndarray) -> np.ndarray:
    """Contour levels spanning the finite values; a flat field gets one band."""
    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if hi <= lo:
        hi = lo + max(abs(lo), 1.0) * 1e-6
    return np.linspace(lo, hi, LEVELS + 1)


def quality_panel(q: xr.DataArray, ax: Axes | None = None, *, title: str = "",
                  label: str = "", cmap: str = _Q_CMAP,
                  optimum: str | None = "max") -> Axes:
    """Filled contours of one measure over torque ratio and target position.

    Parameters
    ----------
    q : xarray.DataArray
        Values over dims ``torque_ratio`` and ``x_t`` only.
    ax : axes to draw on; a new figure is made if None.
    title : panel title.
    label : colour-bar label.
    cmap : colour map name.
    optimum : ``"max"`` or ``"min"`` marks that extreme with a star; None marks nothing.

    Returns
    -------
    Axes
        The axes; its first collection is the filled contour set.
    """
    if ax is None:
        _, ax = plt.subplots()
    z = q.transpose("x_t", "torque_ratio").values
    tr, xt = q["torque_ratio"].values, q["x_t"].values
    cs = ax.contourf(tr, xt, z, levels=_levels(z), cmap=cmap)
    bar = ax.figure.colorbar(cs, cax=ax.inset_axes((1.03, 0.0, 0.05, 1.0)))
    bar.set_label(label)
    bar.ax.yaxis.set_major_locator(MaxNLocator(4))
    bar.ax.yaxis.set_major_formatter(FormatStrFormatter("%.3g"))
    bar.ax.tick_params(labelsize=7)
    if optimum is not None and np.isfinite(z).any():
        pick = np.nanargmax if optimum == "max" else np.nanargmin
        i, j = np.unravel_index(int(pick(z)), z.shape)
        ax.scatter([tr[j]], [xt[i]], **_STAR)
    # Few ticks: creating tick artists is most of the cost of drawing many panels.
    ax.xaxis.set_major_locator(MaxNLocator(4, steps=[1, 2, 5, 10]))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel(LABELS["torque_ratio"])
    ax.set_ylabel(LABELS["x_t"])
    ax.set_title(title, **TITLE)
    return ax


def _axes(fig: Figure | None, nrows: int, ncols: int) -> np.ndarray:
    """A ``(nrows, ncols)`` array of axes on ``fig``, or on a new figure sized for colour bars."""
    if fig is None:
        return panel_figure(nrows, ncols, (2.7, 2.1), margins=(0.65, 0.9, 0.55, 0.75),
                            gaps=(1.3, 0.65))[1]
    return fig.subplots(nrows, ncols, squeeze=False)


def _at(qds: xr.Dataset, var: str, **sel: float) -> xr.DataArray:
    return qds[var].sel(sel).transpose("torque_ratio", "x_t")


def figure10(qds: xr.Dataset, *, r: float, sigma: float, fig: Figure | None = None) -> Figure:
    """Force quality ``Q_FRu`` and range quality ``Q_xcmax`` for one size and spread (Fig. 10).

    Parameters
    ----------
    qds : quality Dataset (:func:`underact.quality.quality`) of one scenario.
    r : object radius [l].
    sigma : standard deviation of the object position [l].
    fig : figure to draw on; a new one is made if None.

    Returns
    -------
    Figure
        Two axes (a) ``Q_FRu`` with its minimum starred, (b) ``Q_xcmax`` with
        its maximum starred, each followed by its colour bar.
    """
    ax_f, ax_x = _axes(fig, 1, 2)[0]
    fig = ax_f.figure
    with plt.rc_context(STYLE):
        quality_panel(_at(qds, "Q_FRu", r=r, sigma=sigma), ax_f, cmap=FORCE_CMAP,
                      title=r"(a) force quality $Q_{F_{Ru}}$ (lower is better)",
                      label=r"$Q_{F_{Ru}}$ [$k_1/l$]", optimum="min")
        quality_panel(_at(qds, "Q_xcmax", r=r, sigma=sigma), ax_x,
                      title=r"(b) range quality $Q_{x_{c\,max}}$", label=r"$Q_{x_{c\,max}}$ [-]")
        ax_x.set_ylabel("")
        fig.suptitle(f"Fig. 10 - quality measures, r/l = {r:g}, σ/l = {sigma:g}")
    return fig


def figure11(qds: xr.Dataset, *, radii: Sequence[float], sigmas: Sequence[float],
             fig: Figure | None = None) -> Figure:
    """Overall quality ``Q`` per size and spread, plus the normalised average (Fig. 11).

    Parameters
    ----------
    qds : quality Dataset of one scenario; the average is taken over all its ``r``.
    radii : object radii of the first rows [l].
    sigmas : standard deviations of the columns [l].
    fig : figure to draw on; a new one is made if None.

    Returns
    -------
    Figure
        ``len(radii) + 1`` rows by ``len(sigmas)`` columns of axes, each
        followed by its colour bar (each panel has its own scale).
    """
    average = normalised_average(qds)
    nrows, ncols = len(radii) + 1, len(sigmas)
    axes = _axes(fig, nrows, ncols)
    fig = axes[0, 0].figure
    with plt.rc_context(STYLE):
        sizes = ", ".join(f"{v:g}" for v in qds["r"].values)
        for j, s in enumerate(sigmas):
            for i, r in enumerate(radii):
                quality_panel(_at(qds, "Q", r=r, sigma=s), axes[i, j],
                              title=f"r/l = {r:g}, σ/l = {s:g}", label=_Q_LABEL)
            quality_panel(average.sel(sigma=s).transpose("torque_ratio", "x_t"), axes[-1, j],
                          title=f"normalised average, σ/l = {s:g}", label="normalised Q [-]")
        for ax in axes[:-1].ravel():
            ax.set_xlabel("")
        for ax in axes[:, 1:].ravel():
            ax.set_ylabel("")
        fig.suptitle(f"Fig. 11 - overall quality Q (last row: normalised average over r/l = {sizes})")
    return fig


def figure12(curves: xr.Dataset, *, radii: Sequence[float], ax: Axes | None = None) -> Axes:
    """Normalised best-target quality against torque ratio (Fig. 12).

    Parameters
    ----------
    curves : output of :func:`underact.quality.figure12_curves`.
    radii : sizes drawn as solid curves [l]; mean and minimum use all sizes.
    ax : axes to draw on; a new figure is made if None.

    Returns
    -------
    Axes
        Solid lines for ``radii``, then the mean (dotted) and minimum (dashed).
    """
    with plt.rc_context(STYLE):
        if ax is None:
            ax = panel_figure(1, 1, (4.8, 3.0), margins=(0.7, 0.2, 0.55, 0.4))[1][0, 0]
        tr = curves["torque_ratio"].values
        for r in radii:
            ax.plot(tr, curves["normalised"].sel(r=r).values, "-", label=f"r/l = {r:g}")
        ax.plot(tr, curves["mean"].values, ":", color="black", linewidth=1.6, label="mean over sizes")
        ax.plot(tr, curves["minimum"].values, "--", color="black", label="minimum over sizes")
        ax.set_xlim(tr[0], tr[-1])
        ax.set_ylim(0.0, 1.05)
        ax.set_xlabel(LABELS["torque_ratio"])
        ax.set_ylabel(r"normalised best-target quality $Q$ [-]")
        ax.set_title(f"Fig. 12 - normalised quality, σ/l = {curves.attrs['sigma']:g}")
        ax.grid(alpha=0.3)
        ax.legend(frameon=False, fontsize=8, loc="best")
    return ax


def figure13(panels: Mapping[str, xr.Dataset], *, r: float, sigma: float,
             fig: Figure | None = None) -> Figure:
    """Overall quality of one size and spread for several scenarios side by side (Fig. 13).

    Parameters
    ----------
    panels : panel title -> quality Dataset, drawn left to right.
    r : object radius [l].
    sigma : standard deviation of the object position [l].
    fig : figure to draw on; a new one is made if None.

    Returns
    -------
    Figure
        One axes per panel, each followed by its colour bar.
    """
    axes = _axes(fig, 1, len(panels))[0]
    fig = axes[0].figure
    with plt.rc_context(STYLE):
        for ax, (title, qds) in zip(axes, panels.items(), strict=True):
            quality_panel(_at(qds, "Q", r=r, sigma=sigma), ax, title=title, label=_Q_LABEL)
        for ax in axes[1:]:
            ax.set_ylabel("")
        fig.suptitle(f"Fig. 13 - forward travel after contact, r/l = {r:g}, σ/l = {sigma:g}")
    return fig
