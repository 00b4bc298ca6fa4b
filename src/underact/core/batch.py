"""One entry point for a batch of grasps, whichever the mechanics.

``mechanics="paper"`` is the closed-form event chain of Section 2.2
(:mod:`underact.core.analytic.chain`); ``mechanics="contacts"`` is the
quasi-static contact engine. Both return a
:class:`~underact.core.analytic.chain.BatchResult`.
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from ..errors import InvalidParameterError
from . import engine
from .analytic import chain
from .analytic.chain import BatchResult
from .options import (
    CONTACT_LAWS,
    DEFAULT_MECHANICS,
    DISTAL_FORCE_RULES,
    SIDE_CONTACT_RULES,
    check_option,
)

#: Options of the paper's chain alone: the engine follows side contacts and
#: two-link contacts itself, so it takes only their defaults.
CHAIN_ONLY = {"side_contact": SIDE_CONTACT_RULES[0], "distal_force": DISTAL_FORCE_RULES[0]}


def grasp_batch(scenario: str, r: ArrayLike, x_c: ArrayLike, torque_ratio: ArrayLike, *,
                mechanics: str = DEFAULT_MECHANICS, **params: Any) -> BatchResult:
    """Outcome and maximum unbalanced force of a batch of grasps.

    Parameters are those of :func:`underact.core.analytic.chain.plan`
    (lengths [l], angles [rad], torques [k1]), plus ``mechanics``, one of
    :data:`underact.core.options.MECHANICS`, and the engine's ``contact_law``
    (:data:`underact.core.options.CONTACT_LAWS`; the chain takes ``skin`` only).
    """
    check_option("mechanics", mechanics)
    if mechanics == "paper":
        law = check_option("contact_law", params.pop("contact_law", CONTACT_LAWS[0]))
        if law != CONTACT_LAWS[0]:
            raise InvalidParameterError("contact_law", law, f"{CONTACT_LAWS[0]} with mechanics=paper "
                                        "(the paper's chain is built on the elastic skin)")
        return chain.grasp_batch(scenario, r, x_c, torque_ratio, **params)
    for name, default in CHAIN_ONLY.items():
        value = params.pop(name, default)
        if value != default:
            raise InvalidParameterError(name, value, f"{default} with mechanics=contacts (an option of the paper's chain)")
    return engine.grasp_batch(scenario, r, x_c, torque_ratio, **params)
