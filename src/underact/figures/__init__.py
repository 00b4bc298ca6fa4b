"""Figures: the paper's result plots and drawings of single grasps.

Every plot function takes ``ax=None`` or ``fig=None`` and returns the
figure or axes it drew on, so tests can inspect it. matplotlib is imported
only inside this package, with the non-interactive Agg backend.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.typing import RcKeyType

from ..io import replacing

#: Axis labels of the swept quantities, in the paper's normalised units. Unicode
#: sub-scripts where they exist: mathtext parsing is a large share of drawing time.
LABELS = {
    "r": "object radius r/l",
    "x_c": r"object position $x_c/l$",
    "torque_ratio": "torque ratio τᵣ/kᵣ",
    "x_t": "target position xₜ/l",
    "sigma": "position spread σ/l",
    "max_force": r"max unbalanced force $F_{Ru}\,l/k_1$",
}

#: Shared look of every figure (applied with ``matplotlib.rc_context``).
STYLE: dict[RcKeyType, Any] = {
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "figure.dpi": 110,
    "savefig.dpi": 110,
    "svg.fonttype": "none",
    "hatch.linewidth": 0.6,
}

#: Fixed title placement: matplotlib's automatic placement measures every
#: axes of the row on each draw, which dominates the cost of a multi-panel save.
TITLE: dict[str, Any] = {"y": 1.0, "pad": 5.0}

#: Extra arguments of ``savefig`` by format: PNG files compressed at zlib's fastest level
#: (the same pixels as the default level 6 in a fifth more bytes, a third less encoding time).
SAVE_OPTIONS: dict[str, dict[str, Any]] = {"png": {"pil_kwargs": {"compress_level": 1}}}

#: Colour maps: forces (low is good) and quality measures (high is good).
FORCE_CMAP = "YlOrRd"
QUALITY_CMAP = "viridis"


#: How a title names each mechanics (:data:`underact.core.options.MECHANICS`).
MECHANICS_NAMES = {"paper": "paper's chain", "contacts": "contact engine"}


def model_name(attrs: Mapping[str, Any]) -> str:
    """The mechanics, and the contact law where ``attrs`` name one, as a title says them.

    Parameters
    ----------
    attrs : a result's attributes (a Dataset's ``attrs``, or its scalar coordinates):
        ``mechanics`` (a file without it was computed with the paper's chain) and, if
        present, ``contact_law``.

    Returns
    -------
    str
        ``"contact engine"``, ``"paper's chain"``, or ``"contact engine, LAW contact law"``.
    """
    mechanics = str(attrs.get("mechanics", "paper"))
    name = MECHANICS_NAMES.get(mechanics, mechanics)
    law = attrs.get("contact_law") if mechanics != "paper" else None  # the chain has one law
    return f"{name}, {law} contact law" if law else name


def dataset_model(ds: Any) -> str:
    """:func:`model_name` of a Dataset: its attributes, and the scalar coordinates
    ``mechanics`` and ``contact_law`` left by a selection (``ds.sel(mechanics=...)``)."""
    found = dict(getattr(ds, "attrs", {}))
    for key in ("mechanics", "contact_law"):
        if key in getattr(ds, "coords", {}) and ds[key].size == 1:
            found[key] = str(ds[key].values.item())
    return model_name(found)


def titled(title: str, model: str) -> str:
    """``title`` followed by the name of the model that computed the figure's data."""
    return f"{title} ({model})" if title else model


def panel_figure(nrows: int, ncols: int, panel: tuple[float, float], *,
                 margins: tuple[float, float, float, float] = (0.7, 0.3, 0.6, 0.6),
                 gaps: tuple[float, float] = (0.6, 0.7)) -> tuple[Figure, np.ndarray]:
    """A figure with a fixed grid of equal panels, sized in inches.

    Fixed margins instead of a layout engine keep saving fast: a layout
    engine measures every tick label of every panel each time.

    Parameters
    ----------
    nrows, ncols : grid shape.
    panel : (width, height) of one panel [in].
    margins : (left, right, bottom, top) around the grid [in].
    gaps : (horizontal, vertical) space between panels [in].

    Returns
    -------
    (Figure, ndarray of Axes)
        The axes in a ``(nrows, ncols)`` array.
    """
    (w, h), (left, right, bottom, top), (wgap, hgap) = panel, margins, gaps
    width = left + right + ncols * w + (ncols - 1) * wgap
    height = bottom + top + nrows * h + (nrows - 1) * hgap
    with plt.rc_context(STYLE):
        fig = plt.figure(figsize=(width, height))
        axes = fig.subplots(nrows, ncols, squeeze=False)
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height,
                        top=1 - top / height, wspace=wgap / w, hspace=hgap / h)
    return fig, axes


def metadata(fmt: str, title: str) -> dict[str, str]:
    """File metadata naming the figure, the underact version and the paper, for ``fmt``."""
    from .. import __version__
    from ..parameters.dollar_howe_2011 import CITATION

    if fmt == "svg":
        return {"Title": title, "Creator": f"underact {__version__}", "Source": CITATION}
    if fmt == "png":
        return {"Title": title, "Software": f"underact {__version__}", "Source": CITATION}
    return {}


def save_figure(fig: Figure, directory: Path, stem: str,
                formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Write ``fig`` as ``directory/stem.<format>`` for each format, then close it.

    Closing releases pyplot's reference; the figure object stays inspectable.

    Parameters
    ----------
    fig : the figure to write.
    directory : output folder; created if missing.
    stem : file name without suffix.
    formats : file formats understood by matplotlib.

    Returns
    -------
    list of Path
        The files written, in the order of ``formats``.
    """
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    with matplotlib.rc_context(STYLE):
        for fmt in formats:
            path = directory / f"{stem}.{fmt}"
            with replacing(path) as tmp:  # an interrupted write leaves the earlier figure
                fig.savefig(tmp, format=fmt, metadata=metadata(fmt, stem), **SAVE_OPTIONS.get(fmt, {}))
            paths.append(path)
    plt.close(fig)
    return paths
