"""Real units at the edge: a hand built in metres and newton-metres.

The model works in the paper's non-dimensional units (lengths in the link
length ``l``, torques in the proximal stiffness ``k1``, forces in ``k1/l``).
:class:`HandHardware` describes a physical hand and converts both ways; the
paper's own example (Section 2.1) is ``l = 75 mm``, ``k1 = 0.1 N m/rad``, for
which the force limit 1.0 is about 1.33 N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .design import GraspObject, Hand, HandDesign, check_number
from .errors import InvalidParameterError
from .validation import check

#: Standard gravity [m/s^2], for converting a force limit from an object mass.
GRAVITY = 9.80665


@dataclass(frozen=True)
class HandHardware:
    """Physical scale of a hand: link length and joint stiffnesses.

    Parameters
    ----------
    link_length : ``l`` [m], both links, in [1e-4, 10].
    proximal_stiffness : ``k1`` [N m/rad], in [1e-6, 1e4].
    distal_stiffness : ``k2`` [N m/rad], in [1e-6, 1e4]; ``k_r = k2/k1``.
    skin_stiffness : ``k_s`` [N/m], the fingerpad's linear stiffness, > 0.

    Defaults are the paper's example hand (Section 2.1). Ranges: :mod:`underact.validation`.
    """

    link_length: float = 0.075
    proximal_stiffness: float = 0.1
    distal_stiffness: float = 0.1
    skin_stiffness: float = 1000.0 * 0.1 / 0.075**2

    def __post_init__(self) -> None:
        for name in ("link_length", "proximal_stiffness", "distal_stiffness"):
            object.__setattr__(self, name, check(name, getattr(self, name)))
        object.__setattr__(self, "skin_stiffness",
                           check("skin_stiffness_si", self.skin_stiffness, as_name="skin_stiffness"))

    @classmethod
    def of_hand(cls, hand: Hand | HandDesign, link_length: float,
                proximal_stiffness: float) -> HandHardware:
        """The hardware of any hand at the scale ``l`` [m], ``k1`` [N m/rad].

        ``k1`` is the unit of the design's stiffnesses (for the paper's hand
        the proximal joints'); ``distal_stiffness`` is finger 1's second
        joint, ``k_2 k1``, and the skin is ``k_s k1 / l^2`` [N/m].
        """
        hand = Hand.from_design(hand) if isinstance(hand, HandDesign) else hand
        return cls(link_length=link_length, proximal_stiffness=proximal_stiffness,
                   distal_stiffness=hand.fingers[0].stiffnesses[1] * proximal_stiffness,
                   skin_stiffness=hand.skin_stiffness * proximal_stiffness / link_length**2)

    @property
    def force_unit(self) -> float:
        """One non-dimensional force ``k1/l`` in newtons [N]."""
        return self.proximal_stiffness / self.link_length

    def to_newtons(self, force: float) -> float:
        """Convert a non-dimensional force ``F l/k1`` to newtons."""
        return force * self.force_unit

    def from_newtons(self, force: float) -> float:
        """Convert a force in newtons to ``F l/k1``."""
        return force / self.force_unit

    def to_metres(self, length: float) -> float:
        """Convert a length in ``l`` to metres."""
        return length * self.link_length

    def object(self, radius: float, offset: float = 0.0) -> GraspObject:
        """A :class:`GraspObject` from a radius and offset in metres."""
        return GraspObject(radius / self.link_length, offset / self.link_length)

    def design(self, torque_ratio: float, *, rest_angles: tuple[float, float] = (25.0, 45.0),
               friction: float = 2.0, force_limit_newtons: float | None = None) -> HandDesign:
        """The non-dimensional :class:`HandDesign` of this hardware.

        ``torque_ratio`` is ``tau_r/k_r``; ``force_limit_newtons`` [N] defaults
        to one force unit.
        """
        limit = 1.0 if force_limit_newtons is None else self.from_newtons(force_limit_newtons)
        return HandDesign(
            rest_angles=rest_angles, torque_ratio=torque_ratio,
            stiffness_ratio=self.distal_stiffness / self.proximal_stiffness,
            skin_stiffness=self.skin_stiffness * self.link_length**2 / self.proximal_stiffness,
            friction=friction, force_limit=limit,
        )

    def pulley_radii(self, torque_ratio: float, distal_pulley_radius: float) -> tuple[float, float]:
        """Pulley radii ``(r1, r2)`` [m] that give ``tau_r/k_r`` (Fig. 2).

        The tendon's tension ``T`` gives ``tau1 = T r1`` and ``tau2 = T r2``
        (generalised forces of ``s = r1 psi1 + r2 psi2``), so ``tau_r = r2/r1``
        and ``r1 = r2 / (torque_ratio k_r)``.
        """
        k_r = self.distal_stiffness / self.proximal_stiffness
        check("torque_ratio", torque_ratio)
        check_number("distal_pulley_radius", distal_pulley_radius, low=0.0, low_open=True)
        return distal_pulley_radius / (torque_ratio * k_r), distal_pulley_radius


def tendon_ratios(hand: Hand | HandDesign) -> NDArray[np.float64]:
    """(2, n) torque of each joint per unit actuator torque [-], per finger.

    The model's one tendon (:mod:`underact.core.hand`): 1 at every proximal
    joint, ``tau_r,j = rho_j k_j / k_0`` at distal joint ``j`` of a finger
    (the paper's ``tau_r = (tau_r/k_r) k_r``, Section 2.3).
    """
    from .core.engine import _RATIO

    hand = Hand.from_design(hand) if isinstance(hand, HandDesign) else hand
    return hand.core_arrays()[0][:, :, _RATIO].copy()


def pulley_radii_of(hand: Hand | HandDesign, proximal_pulley_radius: float) -> NDArray[np.float64]:
    """(2, n) pulley radii of every joint [m, or the unit of ``proximal_pulley_radius``].

    One tendon of tension ``T`` over pulleys of radius ``r_j`` gives joint
    ``j`` the torque ``T r_j`` (Fig. 2), so ``r_j = tau_r,j r1``
    (:func:`tendon_ratios`); every proximal joint has ``r1``. The two-link
    special case is :meth:`HandHardware.pulley_radii`.
    """
    r1 = check_number("proximal_pulley_radius", proximal_pulley_radius, low=0.0, low_open=True)
    return tendon_ratios(hand) * r1


def sliding_force(mass: float, friction: float) -> float:
    """Force [N] that slides an object of ``mass`` [kg] on a surface of friction
    ``friction``: ``mu m g`` (Section 2.1)."""
    check_number("mass", mass, low=0.0, low_open=True)
    check("friction", friction)
    if friction == 0:
        raise InvalidParameterError("friction", friction, "> 0 (without friction nothing holds the object)")
    return friction * mass * GRAVITY


def force_limit_for(mass: float, friction: float, hardware: HandHardware) -> float:
    """Non-dimensional force limit to slide an object of ``mass`` [kg] on a
    surface of friction ``friction``: ``mu m g / (k1/l)`` (Section 2.1)."""
    return hardware.from_newtons(sliding_force(mass, friction))
