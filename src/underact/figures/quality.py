"""Quality-measure figures over torque ratio and target position (Figs. 10-13).

Contour maps put the torque ratio ``tau_r/k_r`` on the horizontal axis and the
target position ``x_t/l`` on the vertical axis and mark their optimum with a star
(never clipped at the axes' corners). Panels that are compared share one colour
scale (Fig. 13's scenarios); panels of different measures or sizes have their own
(Figs. 10 and 11, as in the paper), the force quality of Fig. 10 on a logarithmic
one, so that its few large values near the range's end do not flatten the rest.
Every title names the mechanics that computed the data. An optimum on the
grid's bound (the first or last torque ratio, or the largest target; the centre
``x_t = 0`` is the design space's own edge) is said so in its panel: the true
optimum may lie beyond the grid.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.ticker import FormatStrFormatter, LogLocator, MaxNLocator

from ..quality import normalised_average
from . import FORCE_CMAP, LABELS, QUALITY_CMAP, STYLE, TITLE, dataset_model, panel_figure, titled

#: Number of filled contour bands per panel.
LEVELS = 12
_STAR: dict[str, Any] = {"marker": "*", "s": 90, "color": "white", "edgecolors": "black", "linewidths": 0.7,
         "zorder": 3, "clip_on": False}
#: Quality drawn darker where it is higher, as the paper shades Q; forces keep
#: the colours of Figs. 9 and 14.
_Q_CMAP = QUALITY_CMAP + "_r"
#: Plain-text panel labels: mathtext parsing of many distinct strings is slow.
_Q_LABEL = "Q [l/k₁]"


def _log_levels(values: np.ndarray) -> np.ndarray | None:
    """Levels evenly spaced in the logarithm over the positive values; None without two
    distinct positive values."""
    positive = values[np.isfinite(values) & (values > 0)]
    if not positive.size or positive.max() <= positive.min():
        return None
    return np.geomspace(float(positive.min()), float(positive.max()), LEVELS + 1)


def on_bound(index: int, size: int) -> bool:
    """Whether grid index ``index`` of an axis of ``size`` points is its first or last."""
    return size > 1 and index in (0, size - 1)


def bound_note(ax: Axes, text: str) -> None:
    """Write a warning that an optimum lies on the grid's bound in the corner of ``ax``."""
    ax.text(0.03, 0.97, text, transform=ax.transAxes, ha="left", va="top", fontsize=7,
            color="#b30000", zorder=4,
            bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": "#b30000",
                  "linewidth": 0.6, "alpha": 0.9})


def levels(values: np.ndarray, *, log: bool = False) -> np.ndarray:
    """Contour levels spanning the finite values; a flat field gets one band.

    Parameters
    ----------
    values : the values of one or several panels to share the levels.
    log : levels evenly spaced in the logarithm, over the positive values (a field
        without two distinct positive values falls back to linear levels).

    Returns
    -------
    ndarray
        ``LEVELS + 1`` increasing levels.
    """
    geometric = _log_levels(values) if log else None
    if geometric is not None:
        return geometric
    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if hi <= lo:
        hi = lo + max(abs(lo), 1.0) * 1e-6
    return np.linspace(lo, hi, LEVELS + 1)


def quality_panel(q: xr.DataArray, ax: Axes | None = None, *, title: str = "",
                  label: str = "", cmap: str = _Q_CMAP,
                  optimum: str | None = "max", contour_levels: np.ndarray | None = None,
                  log: bool = False) -> Axes:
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
    contour_levels : the levels of the colour scale (:func:`levels`), to share one scale
        between panels; this panel's own if None.
    log : a logarithmic colour scale (levels evenly spaced in the logarithm, and a
        logarithmic colour bar) when ``contour_levels`` is None.

    Returns
    -------
    Axes
        The axes; its first collection is the filled contour set. An optimum on the
        torque-ratio bound or the largest target carries a note (:func:`bound_note`); a
        field with one value everywhere has no star and says so.
    """
    if ax is None:
        _, ax = plt.subplots()
    z = q.transpose("x_t", "torque_ratio").values
    tr, xt = q["torque_ratio"].values, q["x_t"].values
    geometric = _log_levels(z) if log and contour_levels is None else None
    logarithmic = geometric is not None
    if geometric is not None:
        bands = geometric
    else:
        bands = levels(z) if contour_levels is None else np.asarray(contour_levels)
    norm = LogNorm(bands[0], bands[-1]) if logarithmic else None
    # a value at or below zero has no place on a log scale: it is drawn in the lowest band
    cs = ax.contourf(tr, xt, np.clip(z, bands[0], None) if logarithmic else z, levels=bands,
                     cmap=cmap, norm=norm)
    bar = ax.figure.colorbar(cs, cax=ax.inset_axes((1.03, 0.0, 0.05, 1.0)))
    bar.set_label(label + (" (log scale)" if logarithmic else ""))
    if logarithmic:
        bar.ax.set_yscale("log")
        bar.ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    else:
        bar.ax.yaxis.set_major_locator(MaxNLocator(4))
    bar.ax.yaxis.set_major_formatter(FormatStrFormatter("%.3g"))
    bar.ax.tick_params(labelsize=7)
    flat = not np.isfinite(z).any() or np.nanmax(z) <= np.nanmin(z)
    if optimum is not None and flat:
        # every value alike (Q = 0 where no grasp range exists): there is no optimum to mark
        ax.text(0.5, 0.5, "no optimum: the same value everywhere" if np.isfinite(z).any()
                else "no value", transform=ax.transAxes, ha="center", va="center", fontsize=8,
                color="0.3")
    elif optimum is not None:
        pick = np.nanargmax if optimum == "max" else np.nanargmin
        i, j = np.unravel_index(int(pick(z)), z.shape)
        ax.scatter([tr[j]], [xt[i]], **_STAR)
        where = ([f"τᵣ/kᵣ = {tr[j]:g}"] if on_bound(int(j), tr.size) else []) + (
            [f"xₜ/l = {xt[i]:g}"] if xt.size > 1 and i == xt.size - 1 else [])
        if where:
            bound_note(ax, "optimum on the grid's bound\n" + ", ".join(where))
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
        Two axes (a) ``Q_FRu`` with its minimum starred, on a logarithmic colour
        scale, (b) ``Q_xcmax`` with its maximum starred, each followed by its colour bar.
    """
    ax_f, ax_x = _axes(fig, 1, 2)[0]
    fig = ax_f.figure
    with plt.rc_context(STYLE):
        quality_panel(_at(qds, "Q_FRu", r=r, sigma=sigma), ax_f, cmap=FORCE_CMAP,
                      title=r"(a) force quality $Q_{F_{Ru}}$ (lower is better)",
                      label=r"$Q_{F_{Ru}}$ [$k_1/l$]", optimum="min", log=True)
        quality_panel(_at(qds, "Q_xcmax", r=r, sigma=sigma), ax_x,
                      title=r"(b) range quality $Q_{x_{c\,max}}$", label=r"$Q_{x_{c\,max}}$ [-]")
        ax_x.set_ylabel("")
        fig.suptitle(titled(f"Fig. 10 - quality measures, r/l = {r:g}, σ/l = {sigma:g}",
                            dataset_model(qds)))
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
        fig.suptitle(titled(f"Fig. 11 - overall quality Q (last row: normalised average over "
                            f"r/l = {sizes})", dataset_model(qds)))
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
        Solid lines for ``radii``, then the mean (dotted) and minimum (dashed); the
        legend outside the axes, on their right. A curve that peaks at the grid's
        bound says so in its label, and a note below the legend explains it.
    """
    with plt.rc_context(STYLE):
        if ax is None:  # room on the right for the legend, which then hides no curve
            ax = panel_figure(1, 1, (4.8, 3.0), margins=(0.7, 2.3, 0.55, 0.4))[1][0, 0]
        tr = curves["torque_ratio"].values

        hit: set[float] = set()  # the bounds at which a curve peaks

        def label(name: str, values: np.ndarray) -> str:
            k = int(np.nanargmax(values)) if np.isfinite(values).any() else -1
            if k < 0 or not on_bound(k, tr.size):
                return name
            hit.add(float(tr[k]))
            return f"{name} (max on bound)"

        for r in radii:
            values = curves["normalised"].sel(r=r).values
            ax.plot(tr, values, "-", label=label(f"r/l = {r:g}", values))
        for key, style, name in (("mean", {"linestyle": ":", "linewidth": 1.6}, "mean over sizes"),
                                 ("minimum", {"linestyle": "--"}, "minimum over sizes")):
            values = curves[key].values
            ax.plot(tr, values, color="black", label=label(name, values), **style)
        if hit:  # beside the legend, outside the axes, where it hides no curve
            where = " and ".join(f"{v:g}" for v in sorted(hit))
            ax.text(1.02, 0.0, f"max on bound: the curve\npeaks at the grid's bound\n"
                               f"τᵣ/kᵣ = {where}; its optimum\nmay lie beyond the grid",
                    transform=ax.transAxes, ha="left", va="bottom", fontsize=7, color="#b30000")
        ax.set_xlim(tr[0], tr[-1])
        ax.set_ylim(0.0, 1.05)
        ax.set_xlabel(LABELS["torque_ratio"])
        ax.set_ylabel(r"normalised best-target quality $Q$ [-]")
        ax.set_title(titled(f"Fig. 12 - normalised quality, σ/l = {curves.attrs['sigma']:g}",
                            dataset_model(curves)))
        ax.grid(alpha=0.3)
        ax.legend(frameon=False, fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                  borderaxespad=0.0)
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
        One axes per panel, each followed by its colour bar, all on one colour scale.
    """
    axes = _axes(fig, 1, len(panels))[0]
    fig = axes[0].figure
    values = {title: _at(qds, "Q", r=r, sigma=sigma) for title, qds in panels.items()}
    shared = levels(np.concatenate([q.values.ravel() for q in values.values()]))
    with plt.rc_context(STYLE):
        for ax, (title, q) in zip(axes, values.items(), strict=True):
            quality_panel(q, ax, title=title, label=_Q_LABEL, contour_levels=shared)
        for ax in axes[1:]:
            ax.set_ylabel("")
        models = sorted({dataset_model(qds) for qds in panels.values()})
        fig.suptitle(titled(f"Fig. 13 - forward travel after contact, r/l = {r:g}, σ/l = {sigma:g}",
                            ", ".join(models)))
    return fig
