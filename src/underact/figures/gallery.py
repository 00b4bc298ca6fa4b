"""A gallery of single grasps drawn at their final state with
:func:`underact.figures.grasp.plot_grasp`."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from ..simulate import GraspResult
from . import STYLE
from .grasp import plot_grasp


def gallery(results: Sequence[GraspResult], *, fig: Figure | None = None, title: str = "") -> Figure:
    """Draw grasps side by side at their final state.

    Parameters
    ----------
    results : simulated grasps.
    fig : figure to draw on; a new one is made if None.
    title : figure title.

    Returns
    -------
    Figure
        One axes per grasp, titled with its outcome and parameters.
    """
    with plt.rc_context(STYLE):
        fig = fig or plt.figure(figsize=(3.4 * len(results), 3.8), layout="constrained")
        axes = fig.subplots(1, len(results), squeeze=False)[0]
        for ax, res in zip(axes, results, strict=True):
            plot_grasp(res, ax=ax)
            force = "no force" if res.max_force is None else f"max $F_{{Ru}}l/k_1$ = {res.max_force:.3g}"
            ax.set_title(f"{res.outcome.name.lower().replace('_', ' ')}\n"
                         f"$r/l$ = {res.obj.radius:g}, $x_c/l$ = {res.obj.offset:g}, "
                         f"$\\tau_r/k_r$ = {res.hand.torque_ratio:g}\n{force}", fontsize=8)
        if title:
            fig.suptitle(title)
    return fig
