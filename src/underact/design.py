"""Validated design objects: the hand and the object to grasp.

Both are frozen dataclasses in the paper's non-dimensional units (lengths in
link lengths ``l``, torques in ``k1``, forces in ``k1/l``); angles are given in
degrees at this level and converted to radians for the core. Defaults are
the Dollar & Howe (2011) hand (:mod:`underact.parameters.dollar_howe_2011`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .core import geometry
from .errors import InvalidParameterError
from .parameters import dollar_howe_2011 as paper
from .validation import Limit, check, check_fits, check_rest_angles


def check_number(name: str, value: float, *, low: float | None = None, high: float | None = None,
                 low_open: bool = False, high_open: bool = False) -> float:
    """Return ``value`` as a float, or raise :class:`InvalidParameterError`.

    For parameters without an entry in :data:`underact.validation.LIMITS`
    (counts, masses): rejects NaN, infinities and values outside
    ``[low, high]`` (open ends with ``low_open`` / ``high_open``).
    """
    limit = Limit(name, name, "", -math.inf if low is None else low,
                  math.inf if high is None else high,
                  low_open=low_open or low is None, high_open=high_open or high is None)
    return limit.check(value)


@dataclass(frozen=True)
class HandDesign:
    """A two-finger, two-link compliant underactuated hand (Section 2, Table 1).

    The ranges and their reasons are those of :mod:`underact.validation`.

    Parameters
    ----------
    rest_angles : (phi1, phi2) [deg]. ``phi1``: proximal link from the palm
        line, in (0, 90); ``phi2``: distal link relative to the proximal link,
        in [0, 180); the fingertips apart at rest, ``cos phi1 + cos(phi1 + phi2) > 0``.
    torque_ratio : ``tau_r/k_r`` [-], distal/proximal torque ratio over the
        stiffness ratio (Section 2.3), in [0.001, 1000].
    stiffness_ratio : ``k_r = k2/k1`` [-], in [0.001, 1000]. Matters only when
        a finger has both links on the object (or a contact held by both joints).
    skin_stiffness : ``k_s`` [k1/l^2], in [10, 1e9].
    friction : ``mu`` [-], in [0, 10].
    force_limit : limit on ``F_Ru l/k1`` [k1/l], in [1e-6, 1e6].
    """

    rest_angles: tuple[float, float] = paper.REST_ANGLES_DEG
    torque_ratio: float = 1.0
    stiffness_ratio: float = paper.STIFFNESS_RATIO
    skin_stiffness: float = paper.SKIN_STIFFNESS
    friction: float = paper.FRICTION
    force_limit: float = paper.FORCE_LIMIT

    def __post_init__(self) -> None:
        try:
            phi1, phi2 = self.rest_angles
        except (TypeError, ValueError):
            raise InvalidParameterError("rest_angles", self.rest_angles,
                                        "two angles (phi1, phi2) in degrees") from None
        object.__setattr__(self, "rest_angles", check_rest_angles(phi1, phi2))
        for name in ("torque_ratio", "stiffness_ratio", "skin_stiffness", "friction", "force_limit"):
            object.__setattr__(self, name, check(name, getattr(self, name)))

    @property
    def rest_radians(self) -> tuple[float, float]:
        """Rest angles (phi1, phi2) [rad]."""
        return (math.radians(self.rest_angles[0]), math.radians(self.rest_angles[1]))

    @property
    def fingertip_half_gap(self) -> float:
        """Half the distance between the fingertips at rest [l]: the largest graspable radius."""
        return float(geometry.tip_half_gap(*self.rest_radians))

    @property
    def reach(self) -> float:
        """Largest ``|x|`` of any point of the hand at rest [l]."""
        joint, tip = geometry.finger_points(*self.rest_radians)
        return float(max(joint[0], tip[0], 0.0))

    def core_parameters(self) -> dict[str, Any]:
        """Keyword arguments of :func:`underact.core.analytic.chain.plan`, in core units."""
        phi1, phi2 = self.rest_radians
        return {
            "rest1": phi1, "rest2": phi2, "stiffness_ratio": self.stiffness_ratio,
            "skin_stiffness": self.skin_stiffness, "friction": self.friction,
            "force_limit": self.force_limit,
        }


@dataclass(frozen=True)
class GraspObject:
    """A circular object (Section 2.1).

    Parameters
    ----------
    radius : ``r`` [l], in [0.001, 2).
    offset : ``x_c`` [l], the object's distance from the hand's centerline
        (positive towards finger 1; results are mirror-symmetric), in (-4, 4).
    """

    radius: float
    offset: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check("object_radius", self.radius))
        object.__setattr__(self, "offset", check("object_offset", self.offset))

    def check_fits(self, hand: HandDesign) -> None:
        """Raise :class:`InvalidParameterError` if this object cannot be grasped by ``hand`` at all.

        The object must pass between the fingertips (``r`` below half their gap)
        and must touch the hand while approaching (``|x_c| < reach + r``).
        """
        check_fits(self.radius, hand.fingertip_half_gap)
        limit = hand.reach + self.radius
        if abs(self.offset) >= limit:
            raise InvalidParameterError(
                "object_offset", self.offset,
                f"within (-{limit:.4g}, {limit:.4g}) l for radius {self.radius:g} (otherwise the object misses the hand)",
            )

