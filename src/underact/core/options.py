"""Model options: the one home of every choice a grasp computation takes.

Each option is a tuple of allowed values whose first entry is the default.
``docs/model.md`` gives the reason for each default.
"""

from __future__ import annotations

from typing import Any

from ..errors import InvalidParameterError

#: Grasp scenarios (Section 2.2): one actuator, one actuator with forward
#: travel, one actuator per finger, and the alternative two-actuator sequence.
SCENARIOS = ("1", "1a", "2", "2b")
#: Mechanics: the quasi-static contact engine that follows a grasp through any
#: sequence of contacts, or the paper's closed-form event chain.
MECHANICS = ("contacts", "paper")
#: The mechanics a simulation uses when none is named: the engine, which a hand
#: designer should get (docs/model.md, "The default mechanics"); the paper's
#: figures and claims are computed with "paper" (underact.paper.pipeline).
DEFAULT_MECHANICS = "contacts"
#: Contact engine: the tangential law of the fingerpad skin (docs/model.md,
#: "The contact law"). ``skin``: the paper's elastic skin spring, which sticks
#: inside its Coulomb cone and slides on it; ``creep``: the quasi-static limit of
#: regularised friction (MuJoCo's soft contacts), in which a contact's tangential
#: force relaxes to zero: every contact is frictionless.
CONTACT_LAWS = ("skin", "creep")
#: CF attributes of the per-grasp friction demand variable of result files.
FRICTION_DEMAND_ATTRS = {
    "long_name": "friction demand: largest |F_T|/F_N of any contact up to the end of the grasp",
    "units": "1",
    "description": "the path is the same for every friction above it; equal to the friction "
                   "once a contact slid; NaN under the paper's chain and where no force was simulated",
}
#: Paper chain: how a side contact of link 4 before link 3 is treated (OPEN-QUESTIONS 4).
SIDE_CONTACT_RULES = ("fail", "wrap")
#: Paper chain: the distal normal force with two links in contact (OPEN-QUESTIONS 9).
DISTAL_FORCE_RULES = ("derived", "paper")

#: Allowed values of each option, by keyword.
OPTIONS: dict[str, tuple[str, ...]] = {
    "scenario": SCENARIOS,
    "mechanics": MECHANICS,
    "contact_law": CONTACT_LAWS,
    "side_contact": SIDE_CONTACT_RULES,
    "distal_force": DISTAL_FORCE_RULES,
}


def check_option(name: str, value: object) -> str:
    """Return ``value`` if it is an allowed value of option ``name``, else raise."""
    allowed = OPTIONS[name]
    if value not in allowed:
        raise InvalidParameterError(name, value, f"one of {', '.join(allowed)}")
    return str(value)


def law_friction(contact_law: str, friction: Any) -> Any:
    """The friction coefficient [-] (a number or an array) the engine's skin uses under ``contact_law``.

    ``creep`` is the skin without tangential force, exactly ``friction = 0``:
    the engine then makes every contact sliding and never sticks it again.
    """
    check_option("contact_law", contact_law)
    return 0.0 if contact_law == "creep" else friction
