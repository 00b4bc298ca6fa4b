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


def check_number(name: str, value: float, *, low: float | None = None, high: float | None = None,
                 low_open: bool = False, high_open: bool = False) -> float:
    """Return ``value`` as a float, or raise :class:`InvalidParameterError`.

    Rejects NaN, infinities and values outside ``[low, high]`` (open ends with
    ``low_open`` / ``high_open``); the message names the parameter and the
    allowed range.
    """
    lo = "(" if low_open or low is None else "["
    hi = ")" if high_open or high is None else "]"
    allowed = f"a finite number in {lo}{'-inf' if low is None else f'{low:g}'}, {'inf' if high is None else f'{high:g}'}{hi}"
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidParameterError(name, value, allowed) from None
    if not math.isfinite(v):
        raise InvalidParameterError(name, value, allowed)
    if low is not None and (v < low or (low_open and v == low)):
        raise InvalidParameterError(name, value, allowed)
    if high is not None and (v > high or (high_open and v == high)):
        raise InvalidParameterError(name, value, allowed)
    return v


@dataclass(frozen=True)
class HandDesign:
    """A two-finger, two-link compliant underactuated hand (Section 2, Table 1).

    Parameters
    ----------
    rest_angles : (phi1, phi2) [deg]. ``phi1``: proximal link from the palm
        line; ``phi2``: distal link relative to the proximal link. Each in (0, 180).
    torque_ratio : ``tau_r/k_r`` [-], distal/proximal torque ratio over the
        stiffness ratio (Section 2.3). Must be > 0.
    stiffness_ratio : ``k_r = k2/k1`` [-], > 0. Matters only when a finger has
        both links on the object (scenario 2).
    skin_stiffness : ``k_s`` [k1/l^2], > 0.
    friction : ``mu`` [-], >= 0.
    force_limit : limit on ``F_Ru l/k1`` [-], > 0.
    """

    rest_angles: tuple[float, float] = paper.REST_ANGLES_DEG
    torque_ratio: float = 1.0
    stiffness_ratio: float = paper.STIFFNESS_RATIO
    skin_stiffness: float = paper.SKIN_STIFFNESS
    friction: float = paper.FRICTION
    force_limit: float = paper.FORCE_LIMIT

    def __post_init__(self) -> None:
        if len(self.rest_angles) != 2:
            raise InvalidParameterError("rest_angles", self.rest_angles, "two angles (phi1, phi2) in degrees")
        angles = tuple(
            check_number(n, v, low=0.0, high=180.0, low_open=True, high_open=True)
            for n, v in zip(("rest_angles[0] (phi1)", "rest_angles[1] (phi2)"), self.rest_angles, strict=True)
        )
        object.__setattr__(self, "rest_angles", angles)
        object.__setattr__(self, "torque_ratio", check_number("torque_ratio", self.torque_ratio, low=0.0, low_open=True))
        object.__setattr__(self, "stiffness_ratio", check_number("stiffness_ratio", self.stiffness_ratio, low=0.0, low_open=True))
        object.__setattr__(self, "skin_stiffness", check_number("skin_stiffness", self.skin_stiffness, low=0.0, low_open=True))
        object.__setattr__(self, "friction", check_number("friction", self.friction, low=0.0))
        object.__setattr__(self, "force_limit", check_number("force_limit", self.force_limit, low=0.0, low_open=True))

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
    radius : ``r`` [l], > 0.
    offset : ``x_c`` [l], the object's distance from the hand's centerline
        (positive towards finger 1; results are mirror-symmetric).
    """

    radius: float
    offset: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check_number("object_radius", self.radius, low=0.0, low_open=True))
        object.__setattr__(self, "offset", check_number("object_offset", self.offset))

    def check_fits(self, hand: HandDesign) -> None:
        """Raise :class:`InvalidParameterError` if this object cannot be grasped by ``hand`` at all.

        The object must pass between the fingertips (``r`` below half their gap)
        and must touch the hand while approaching (``|x_c| < reach + r``).
        """
        gap = hand.fingertip_half_gap
        if self.radius >= gap:
            raise InvalidParameterError(
                "object_radius", self.radius,
                f"< {gap:.4g} l (half the fingertip gap of this hand: a larger object cannot reach the proximal links)",
            )
        limit = hand.reach + self.radius
        if abs(self.offset) >= limit:
            raise InvalidParameterError(
                "object_offset", self.offset,
                f"within (-{limit:.4g}, {limit:.4g}) l for radius {self.radius:g} (otherwise the object misses the hand)",
            )

