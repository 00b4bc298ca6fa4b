"""Outcome codes of one simulated grasp."""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Outcome(IntEnum):
    """How a grasp ended. Stored as ``int8`` in batch results.

    Codes are stable: they are written into result files with CF-style
    ``flag_values`` / ``flag_meanings`` attributes.
    """

    #: All contacts placed, object enveloped, max unbalanced force <= limit.
    SUCCESS = 0
    #: Enveloped, but the unbalanced force exceeded the limit on the way
    #: (Section 2.1: "deemed unsuccessful if this force reaches a limit").
    FORCE_LIMIT = 1
    #: The distal link of finger 2 touched the object with its tip before
    #: link 3 touched (Section 2.1.2, Fig. 5).
    TIP_CONTACT = 2
    #: The distal link of finger 2 touched the object along its length before
    #: link 3 touched (OPEN-QUESTIONS 4; failure by default).
    SIDE_CONTACT = 3
    #: Joint 4 folded onto link 3 (relative angle reached pi) before contact.
    FOLD = 4
    #: The final contacts do not enclose more than 180 deg of the object.
    NO_ENVELOPE = 5
    #: First contact while approaching was on the distal link, its tip or
    #: joint 2, not on the proximal link (Section 3.1).
    DISTAL_FIRST_CONTACT = 6
    #: The object passes beside the hand without touching it.
    MISS = 7
    #: Scenario 1a: forward travel pushed a proximal link back to the palm line
    #: or the object onto the base joint (Section 3.1.2).
    BASE_CONTACT = 8
    #: A proximal contact would need a pulling (negative) normal force while
    #: its finger has both links on the object: the link lifts off.
    LIFTOFF = 9
    #: The two-link contact solve did not converge.
    NOT_CONVERGED = 10


#: Outcomes that reach the enveloping final state (counted inside the
#: successful range by the default ``range_rule="envelope"``).
ENVELOPED = (Outcome.SUCCESS, Outcome.FORCE_LIMIT)

#: Outcomes that end before actuation is simulated: their ``max_force`` is
#: NaN by design (the grasp never reaches the modelled contact sequence).
NOT_SIMULATED = (Outcome.DISTAL_FIRST_CONTACT, Outcome.MISS, Outcome.BASE_CONTACT)
#: Outcomes with a finite maximum unbalanced force.
FORCE_DEFINED = tuple(o for o in Outcome if o not in NOT_SIMULATED)


def flag_attributes() -> dict[str, object]:
    """CF-convention ``flag_values`` and ``flag_meanings`` for the outcome codes."""
    return {
        "flag_values": np.array([o.value for o in Outcome], dtype=np.int8),
        "flag_meanings": " ".join(o.name.lower() for o in Outcome),
    }


def is_enveloped(code: np.ndarray) -> np.ndarray:
    """Boolean mask of grasps whose contacts enveloped the object."""
    code = np.asarray(code)
    return (code == Outcome.SUCCESS) | (code == Outcome.FORCE_LIMIT)


def robust_outcome(skin: np.ndarray, creep: np.ndarray) -> np.ndarray:
    """Outcome of a grasp judged under both contact laws: friction-robust success.

    A grasp succeeds robustly when it succeeds under the elastic sticking skin
    *and* without tangential force (``creep``): it does not rest on friction
    holding (docs/model.md, "Friction-robust success"). The code is the skin's
    where the skin does not envelop, else the creep law's where that does not,
    else ``success`` if both succeed and ``force_limit`` otherwise.

    Parameters
    ----------
    skin, creep : array_like of int
        :class:`Outcome` codes of the same grasps under each law (broadcast).

    Returns
    -------
    ndarray of int8
    """
    skin, creep = np.broadcast_arrays(np.asarray(skin, dtype=np.int8), np.asarray(creep, dtype=np.int8))
    both = np.where((skin == Outcome.SUCCESS) & (creep == Outcome.SUCCESS), np.int8(Outcome.SUCCESS),
                    np.int8(Outcome.FORCE_LIMIT))
    return np.where(~is_enveloped(skin), skin, np.where(~is_enveloped(creep), creep, both)).astype(np.int8)
