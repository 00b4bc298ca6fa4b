"""A gallery of single grasps drawn at their final state with
:func:`underact.figures.grasp.plot_grasp`."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from ..simulate import GraspResult
from . import STYLE, TITLE, model_name, panel_figure, titled
from .grasp import plot_grasp


def gallery(results: Sequence[GraspResult], *, fig: Figure | None = None, title: str = "") -> Figure:
    """Draw grasps side by side at their final state.

    Parameters
    ----------
    results : simulated grasps.
    fig : figure to draw on; a new one is made if None.
    title : figure title; the mechanics (and contact law) of the grasps follow it.

    Returns
    -------
    Figure
        One axes per grasp, titled with its outcome and parameters.
    """
    if fig is None:
        fig, axes = panel_figure(1, len(results), (3.4, 1.95), margins=(0.6, 0.2, 0.5, 1.0),
                                 gaps=(0.6, 0.0))
    else:
        axes = fig.subplots(1, len(results), squeeze=False)
    with plt.rc_context(STYLE):
        for ax, res in zip(axes[0], results, strict=True):
            plot_grasp(res, ax=ax)
            force = "no force" if res.max_force is None else f"max F_Ru l/k₁ = {res.max_force:.3g}"
            ax.set_title(f"{res.outcome.name.lower().replace('_', ' ')}\n"
                         f"r/l = {res.obj.radius:g}, x_c/l = {res.obj.offset:g}, "
                         f"τ_r/k_r = {res.hand.torque_ratio:g}\n{force}", fontsize=8, **TITLE)
        models = sorted({model_name({"mechanics": res.mechanics,
                                     "contact_law": getattr(res, "contact_law", None)})
                         for res in results})
        fig.suptitle(titled(title, ", ".join(models)))
    return fig
