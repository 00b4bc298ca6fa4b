"""One entry point for a batch of grasps, whichever the mechanics.

``mechanics="paper"`` is the closed-form event chain of Section 2.2
(:mod:`underact.core.analytic.chain`); ``mechanics="contacts"`` is the
quasi-static contact engine. Both return a
:class:`~underact.core.analytic.chain.BatchResult`.
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from .analytic import chain
from .analytic.chain import BatchResult
from .options import check_option


def grasp_batch(scenario: str, r: ArrayLike, x_c: ArrayLike, torque_ratio: ArrayLike, *,
                mechanics: str = "paper", **params: Any) -> BatchResult:
    """Outcome and maximum unbalanced force of a batch of grasps.

    Parameters are those of :func:`underact.core.analytic.chain.plan`
    (lengths [l], angles [rad], torques [k1]), plus ``mechanics``, one of
    :data:`underact.core.options.MECHANICS`.
    """
    check_option("mechanics", mechanics)
    if mechanics == "paper":
        return chain.grasp_batch(scenario, r, x_c, torque_ratio, **params)
    raise NotImplementedError("the contact engine is not built yet")
