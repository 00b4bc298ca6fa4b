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

from .core import geometry, kinematics
from .errors import InvalidParameterError
from .parameters import dollar_howe_2011 as paper
from .validation import Limit, check_arg, check_fits, check_rest_angles, refuse_non_number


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
        for angle in (phi1, phi2):
            refuse_non_number("rest_angles", angle, "two angles (phi1, phi2) in degrees")
        object.__setattr__(self, "rest_angles", check_rest_angles(phi1, phi2))
        for name in ("torque_ratio", "stiffness_ratio", "skin_stiffness", "friction", "force_limit"):
            object.__setattr__(self, name, check_arg(name, getattr(self, name)))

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
        object.__setattr__(self, "radius", check_arg("object_radius", self.radius))
        object.__setattr__(self, "offset", check_arg("object_offset", self.offset))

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
                f"within (-{limit:.4g}, {limit:.4g}) l for the circle r={self.radius:g} "
                "(otherwise the object misses the hand)",
            )



def _angles_deg(value: Any, name: str) -> tuple[float, ...]:
    allowed = "a sequence of angles in degrees"
    if isinstance(value, str | bytes):
        raise InvalidParameterError(name, value, allowed)
    try:
        for v in value:
            refuse_non_number(name, v, allowed)
        values = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise InvalidParameterError(name, value, allowed) from None
    return values


def _per_link(name: str, value: Any, count: int) -> tuple[float, ...]:
    if isinstance(value, str | bytes):
        raise InvalidParameterError(name, value, f"{count} numbers")
    try:
        values = tuple(value) if not isinstance(value, (int, float)) else (value,) * count
    except TypeError:
        raise InvalidParameterError(name, value, f"{count} numbers") from None
    if len(values) != count:
        raise InvalidParameterError(name, value, f"{count} numbers, one per "
                                    f"{'link' if name != 'torque_ratios' else 'distal joint'}")
    return tuple(check_arg(name, v) for v in values)


@dataclass(frozen=True)
class Finger:
    """One finger of two or three links on spring joints, driven by the hand's one tendon.

    The paper's finger is ``Finger()``: 25/45 deg, unit links, ``k_r = 1``,
    ``tau_r/k_r = 1``.

    Parameters
    ----------
    rest_angles : rest angle of each joint [deg]: the proximal link's from
        the palm line in (0, 90), each other link's relative to the link
        before it in [0, 180).
    link_lengths : [l], proximal first, each in [0.05, 20].
    stiffnesses : joint stiffnesses [k1], each in [0.001, 1000]; the paper's
        ``k_r`` is the second over the first.
    torque_ratios : the paper's ``tau_r/k_r`` of each distal joint [-], in
        [0.001, 1000]. Joint ``j`` gets ``rho_j k_j/k_1`` times the proximal torque.
    """

    rest_angles: tuple[float, ...] = paper.REST_ANGLES_DEG
    link_lengths: tuple[float, ...] = (1.0, 1.0)
    stiffnesses: tuple[float, ...] = (1.0, paper.STIFFNESS_RATIO)
    torque_ratios: tuple[float, ...] = (1.0,)

    def __post_init__(self) -> None:
        angles = _angles_deg(self.rest_angles, "rest_angles")
        n = len(angles)
        if n not in (2, 3):
            raise InvalidParameterError("rest_angles", self.rest_angles,
                                        "two or three angles (one per link) in degrees")
        checked = [check_arg("phi1", angles[0], as_name="rest_angles")]
        checked += [check_arg("rest_distal", a, as_name="rest_angles") for a in angles[1:]]
        object.__setattr__(self, "rest_angles", tuple(checked))
        object.__setattr__(self, "link_lengths", _per_link("link_lengths", self.link_lengths, n))
        object.__setattr__(self, "stiffnesses", _per_link("stiffnesses", self.stiffnesses, n))
        object.__setattr__(self, "torque_ratios",
                           _per_link("torque_ratios", self.torque_ratios, n - 1))

    @property
    def links(self) -> int:
        """Number of links."""
        return len(self.rest_angles)

    def joints_at_rest(self) -> Any:
        """(n + 1, 2) joint positions and fingertip at rest, finger frame [l]
        (:func:`underact.core.kinematics.forward` at the rest angles)."""
        import numpy as np

        return kinematics.forward(np.radians(self.rest_angles), self.link_lengths)


@dataclass(frozen=True)
class Hand:
    """Any two-finger hand of the contact engine (:mod:`underact.core.hand`).

    ``Hand()`` is the paper's hand; :meth:`from_design` converts a :class:`HandDesign`.

    Parameters
    ----------
    fingers : (finger 1, finger 2), each a :class:`Finger` with the same
        number of links; finger 1 is on the ``+x`` side, finger 2 described
        in its mirrored frame (equal fingers are mirror images).
    palm_width : distance between the two base joints [l], in [0, 4]; the
        paper's hand has one base joint (0).
    skin_stiffness, friction, force_limit : as :class:`HandDesign`.
    """

    fingers: tuple[Finger, Finger] = (Finger(), Finger())
    palm_width: float = 0.0
    skin_stiffness: float = paper.SKIN_STIFFNESS
    friction: float = paper.FRICTION
    force_limit: float = paper.FORCE_LIMIT

    def __post_init__(self) -> None:
        fingers = tuple(self.fingers)
        if len(fingers) != 2 or not all(isinstance(f, Finger) for f in fingers):
            raise InvalidParameterError("fingers", self.fingers, "two Finger objects")
        if fingers[0].links != fingers[1].links:
            raise InvalidParameterError("fingers", f"{fingers[0].links} and {fingers[1].links} links",
                                        "fingers of the same number of links")
        object.__setattr__(self, "fingers", fingers)
        for name in ("palm_width", "skin_stiffness", "friction", "force_limit"):
            object.__setattr__(self, name, check_arg(name, getattr(self, name)))
        if self.fingertip_gap <= 0:
            raise InvalidParameterError(
                "fingers", self.fingers, "fingers whose tips stay apart at rest "
                f"(here the fingertips are {self.fingertip_gap:.3g} l apart: the fingers cross)")

    @classmethod
    def from_design(cls, design: HandDesign, palm_width: float = 0.0) -> Hand:
        """The paper's symmetric hand of a :class:`HandDesign`."""
        finger = Finger(design.rest_angles, (1.0, 1.0), (1.0, design.stiffness_ratio),
                        (design.torque_ratio,))
        return cls((finger, finger), palm_width, design.skin_stiffness, design.friction,
                   design.force_limit)

    @classmethod
    def symmetric(cls, finger: Finger, palm_width: float = 0.0, **kwargs: float) -> Hand:
        """Two mirror-image fingers ``finger``."""
        return cls((finger, finger), palm_width, **kwargs)

    @property
    def links(self) -> int:
        """Links per finger."""
        return self.fingers[0].links

    @property
    def symmetric_hand(self) -> bool:
        """Whether the two fingers are mirror images (results then mirror-symmetric in ``x_c``)."""
        return self.fingers[0] == self.fingers[1]

    def tips(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Fingertips at rest, hand frame [l]."""
        out = []
        for f, sign in ((0, 1.0), (1, -1.0)):
            tip = self.fingers[f].joints_at_rest()[-1]
            out.append((sign * (0.5 * self.palm_width + tip[0]), float(tip[1])))
        return out[0], out[1]

    @property
    def fingertip_gap(self) -> float:
        """Distance in ``x`` between the fingertips at rest [l]."""
        (x1, _), (x2, _) = self.tips()
        return x1 - x2

    @property
    def reach(self) -> float:
        """Largest ``|x|`` of any point of the hand at rest [l]."""
        reach = 0.5 * self.palm_width
        for finger in self.fingers:
            reach = max(reach, 0.5 * self.palm_width + float(finger.joints_at_rest()[:, 0].max()))
        return reach

    def core_arrays(self) -> tuple[Any, Any, Any]:
        """``(hand, base, rho)`` of :func:`underact.core.hand.hand_batch` (radians, core units)."""
        import numpy as np

        from .core import hand as core_hand

        lengths = [f.link_lengths for f in self.fingers]
        rest = np.radians([f.rest_angles for f in self.fingers])
        stiff = [f.stiffnesses for f in self.fingers]
        rho = np.array([f.torque_ratios for f in self.fingers])
        hand, base = core_hand.hand_arrays(lengths, rest, stiff, rho, self.palm_width)
        return hand, base, rho

    def engine_options(self) -> dict[str, float]:
        """Skin, friction and force limit as keyword arguments of the core."""
        return {"skin_stiffness": self.skin_stiffness, "friction": self.friction,
                "force_limit": self.force_limit}
