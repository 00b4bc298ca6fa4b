"""The hand and its object as a MuJoCo model (MJCF): the one builder.

:func:`hand_mjcf` writes any :class:`~underact.design.HandDesign` and
:class:`~underact.design.GraspObject` as MJCF text that MuJoCo loads as it
is; ``underact export-mjcf`` saves it to a file and
:mod:`underact.crosscheck` simulates the same text. The model:

* two planar fingers of two capsule links each (length ``l``), both base
  joints at the origin, finger 1 towards ``+x``; hinge joints named
  ``joint1`` .. ``joint4`` in the paper's numbering whose positions are the
  paper's angles (``psi1``, ``psi3`` from the palm line, ``psi2``, ``psi4``
  relative, [rad]): the joint reference is the rest angle, so the model
  starts in its rest shape;
* joint springs ``k1`` (proximal) and ``k2 = k_r k1`` (distal) at the rest
  angles ``phi1``, ``phi2`` (``springref``), with joint damping of a common
  time constant;
* the tendon coupling as MuJoCo fixed tendons: pulling a tendon with
  tension ``T`` gives ``tau1 = T r1`` and ``tau2 = T r2`` (Fig. 2), the
  pulley radii ``r2/r1 = tau_r = (tau_r/k_r) k_r`` from
  :meth:`underact.units.HandHardware.pulley_radii`. Scenarios 1 and 1a have
  one tendon over all four joints (``tau1 = tau3``); scenarios 2 and 2b one
  tendon per finger. Each tendon has one motor whose control is the tension
  (``ctrl >= 0`` pulls);
* the object as a fixed cylinder where the approaching hand first touches
  it (Section 2.1), shrunk by the capsule radius so that the link axes touch
  it as the model's line links do.

Units: with ``link_length`` given the file is in SI (m, kg, s, N, N m/rad),
built from :class:`underact.units.HandHardware`; otherwise in the paper's
units (lengths in ``l``, torques in ``k1``, forces in ``k1/l``; time in s
in both). The SI file is the non-dimensional one scaled (lengths by ``l``,
torques by ``k1``, masses by ``k1/l**2``, time unchanged), so both move
identically. The link mass, the damping and the contact softness are
numerical choices for a quasi-static torque ramp (:class:`MujocoSettings`),
not estimates of a real hand's inertia.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .core import geometry
from .core.options import check_option
from .design import GraspObject, HandDesign, check_number
from .errors import InvalidParameterError
from .units import HandHardware

#: Fixed tendons of each scenario: (tendon name, fingers it spans).
TENDONS: dict[str, tuple[tuple[str, tuple[int, ...]], ...]] = {
    "1": (("tendon", (1, 2)),),
    "1a": (("tendon", (1, 2)),),
    "2": (("tendon1", (1,)), ("tendon2", (2,))),
    "2b": (("tendon1", (1,)), ("tendon2", (2,))),
}


@dataclass(frozen=True)
class MujocoSettings:
    """Numerical choices of the MuJoCo model, in the paper's units.

    Parameters
    ----------
    link_radius : radius of the capsule links [l]; the object cylinder is
        shrunk by it.
    link_mass : mass of each link [k1 s^2 / l^2]; small, so that a heavily
        damped joint settles fast (the hand is quasi-static).
    damping_time : joint damping over joint stiffness [s], the same for every
        joint (damping ``k1 * damping_time`` proximal, ``k2 * damping_time``
        distal); it is also the lag of a free joint behind a torque ramp.
    timestep : integration step [s].
    contact_time : MuJoCo ``solref`` time constant of the contacts [s]
        (critically damped); MuJoCo needs at least two time steps.
    distal_pulley_radius : the tendon's moment arm ``r2`` at the distal
        joints [l]; ``r1`` follows from the torque ratio.
    noslip_iterations : MuJoCo's no-slip pass (0: off). It removes the creep
        of sticking contacts, but along a proximal link, where a tangential
        force has no moment about the joint, it lets the force drift (by 20 %
        of the normal force at r/l = 0.1), so it is off.
    """

    link_radius: float = 0.004
    link_mass: float = 3e-4
    damping_time: float = 0.027
    timestep: float = 0.001
    contact_time: float = 0.002
    distal_pulley_radius: float = 0.1
    noslip_iterations: int = 0

    def __post_init__(self) -> None:
        for name in ("link_radius", "link_mass", "damping_time", "timestep", "contact_time",
                     "distal_pulley_radius"):
            check_number(name, getattr(self, name), low=0.0, low_open=True)
        if int(self.noslip_iterations) != self.noslip_iterations or self.noslip_iterations < 0:
            raise InvalidParameterError("noslip_iterations", self.noslip_iterations, "an integer >= 0")
        if self.contact_time < 2.0 * self.timestep:
            raise InvalidParameterError("contact_time", self.contact_time,
                                        f">= 2 timestep = {2 * self.timestep:g} s (MuJoCo's soft-contact limit)")


def hardware_of(hand: HandDesign, link_length: float | None = None,
                proximal_stiffness: float | None = None) -> HandHardware:
    """The :class:`HandHardware` of ``hand`` at a physical scale.

    Without ``link_length`` [m] the hand is at unit scale (``l = 1``,
    ``k1 = 1``: the paper's units). ``proximal_stiffness`` [N m/rad] defaults
    to the :class:`HandHardware` default; the distal and skin stiffnesses
    follow from the design's ``k_r`` and ``k_s``.
    """
    if link_length is None:
        if proximal_stiffness is not None:
            raise InvalidParameterError("proximal_stiffness", proximal_stiffness,
                                        "given only together with link_length")
        length, k1 = 1.0, 1.0
    else:
        length = check_number("link_length", link_length, low=0.0, low_open=True)
        k1 = HandHardware.proximal_stiffness if proximal_stiffness is None else check_number(
            "proximal_stiffness", proximal_stiffness, low=0.0, low_open=True)
    return HandHardware(link_length=length, proximal_stiffness=k1,
                        distal_stiffness=hand.stiffness_ratio * k1,
                        skin_stiffness=hand.skin_stiffness * k1 / length**2)


def pulley_radii(hand: HandDesign, hardware: HandHardware,
                 settings: MujocoSettings | None = None) -> tuple[float, float]:
    """Tendon moment arms ``(r1, r2)`` of ``hand`` at the scale of ``hardware``
    [m, or l at unit scale]: ``r2`` from the settings, ``r2/r1 = tau_r`` (Fig. 2)."""
    s = settings or MujocoSettings()
    return hardware.pulley_radii(hand.torque_ratio, s.distal_pulley_radius * hardware.link_length)


def object_centre(hand: HandDesign, obj: GraspObject) -> tuple[float, float]:
    """Centre of the object where the approaching hand first touches it [l].

    The object moves towards the palm along ``x = x_c`` (Section 2.1); raises
    :class:`InvalidParameterError` if it cannot be grasped by the hand.
    """
    obj.check_fits(hand)
    _, y0 = geometry.first_contact(abs(obj.offset), obj.radius, *hand.rest_radians)
    if not np.isfinite(y0):
        raise InvalidParameterError("object_offset", obj.offset, "an offset at which the object touches the hand")
    return float(obj.offset), float(y0)


def hand_mjcf(hand: HandDesign, obj: GraspObject | None, scenario: str = "1", *,
              link_length: float | None = None, proximal_stiffness: float | None = None,
              centre: tuple[float, float] | None = None,
              settings: MujocoSettings | None = None) -> str:
    """MJCF text of the hand, its tendons and motors, and the object.

    Parameters
    ----------
    hand : the hand design (rest angles, torque ratio, stiffness ratio, friction).
    obj : the object, a fixed cylinder; ``None`` for the hand alone.
    scenario : "1", "1a" (one tendon) or "2", "2b" (one tendon per finger).
    link_length : ``l`` [m]; given, the file is in SI units.
    proximal_stiffness : ``k1`` [N m/rad], with ``link_length`` only
        (default 0.1, the paper's example).
    centre : object centre [l] in the hand frame; default
        :func:`object_centre` (first contact while approaching).
    settings : numerical choices, :class:`MujocoSettings`.
    """
    check_option("scenario", scenario)
    s = settings or MujocoSettings()
    hw = hardware_of(hand, link_length, proximal_stiffness)
    length, k1, k2 = hw.link_length, hw.proximal_stiffness, hw.distal_stiffness
    r1, r2 = pulley_radii(hand, hw, s)
    phi1, phi2 = hand.rest_radians
    cr = s.link_radius * length
    mass = s.link_mass * k1 / length**2
    units = ("SI (m, kg, s, N, N m/rad)" if link_length is not None
             else "the paper's: lengths in l, torques in k1, forces in k1/l, time in s")

    def finger(n: int, yaw: float, sign: int) -> str:
        jp, jd = 2 * n - 1, 2 * n
        return f"""
    <body name="finger{n}_proximal" euler="0 0 {yaw}">
      <joint name="joint{jp}" type="hinge" axis="0 0 {sign}" ref="{phi1}" springref="{phi1}"
             stiffness="{k1}" damping="{k1 * s.damping_time}"/>
      <geom name="link{jp}" type="capsule" fromto="0 0 0 {length} 0 0" size="{cr}" mass="{mass}"/>
      <body name="finger{n}_distal" pos="{length} 0 0" euler="0 0 {sign * phi2}">
        <joint name="joint{jd}" type="hinge" axis="0 0 {sign}" ref="{phi2}" springref="{phi2}"
               stiffness="{k2}" damping="{k2 * s.damping_time}"/>
        <geom name="link{jd}" type="capsule" fromto="0 0 0 {length} 0 0" size="{cr}" mass="{mass}"/>
      </body>
    </body>"""

    tendons, motors = [], []
    # Tendons only pull. Upper bound: the tension for tau1 = 100 k1, far
    # beyond any grasp of the paper's grid (the chain's largest distal-contact
    # torque there is about 12 k1).
    tension_max = 100.0 * k1 / r1
    for name, fingers in TENDONS[scenario]:
        # Coefficients -r: the tendon shortens as the finger closes; a motor of
        # gear -1 pulls it with tension ctrl, so tau = (-r)(-ctrl) = r ctrl.
        joints = "".join(f'\n      <joint joint="joint{2 * f - 1}" coef="{-r1}"/>'
                         f'<joint joint="joint{2 * f}" coef="{-r2}"/>' for f in fingers)
        tendons.append(f'    <fixed name="{name}">{joints}\n    </fixed>')
        motors.append(f'    <motor name="{name}" tendon="{name}" gear="-1" ctrllimited="true" '
                      f'ctrlrange="0 {tension_max}"/>')
    obj_geom = ""
    if obj is not None:
        x, y = centre if centre is not None else object_centre(hand, obj)
        obj_geom = (f'\n    <geom name="object" type="cylinder" pos="{x * length} {y * length} 0" '
                    f'size="{obj.radius * length - cr} {0.05 * length}" contype="0" conaffinity="1"/>')
    mu = hand.friction
    return f"""<mujoco model="underact-hand">
  <!-- underact {__version__}: Dollar & Howe (2011) hand, scenario {scenario}, torque ratio
       tau_r/k_r = {hand.torque_ratio:g}, rest angles {hand.rest_angles[0]:g}/{hand.rest_angles[1]:g} deg,
       k_r = {hand.stiffness_ratio:g}, mu = {mu:g}{"" if obj is None else f", object r/l = {obj.radius:g}, x_c/l = {obj.offset:g}"}.
       Units: {units}. Pulley radii r1 = {r1:.6g}, r2 = {r2:.6g}; motor ctrl = tendon tension. -->
  <compiler angle="radian"/>
  <option timestep="{s.timestep}" gravity="0 0 0" cone="elliptic" noslip_iterations="{s.noslip_iterations}"/>
  <default>
    <geom contype="1" conaffinity="0" condim="3" friction="{mu} {0.005 * length} {0.0001 * length}"
          solref="{s.contact_time} 1" solimp="0.99 0.999 {0.0005 * length}"/>
  </default>
  <worldbody>{obj_geom}{finger(1, phi1, 1)}{finger(2, math.pi - phi1, -1)}
  </worldbody>
  <tendon>
{chr(10).join(tendons)}
  </tendon>
  <actuator>
{chr(10).join(motors)}
  </actuator>
</mujoco>
"""


def write_mjcf(path: str | Path, hand: HandDesign, obj: GraspObject | None, scenario: str = "1", *,
               link_length: float | None = None, proximal_stiffness: float | None = None,
               settings: MujocoSettings | None = None) -> Path:
    """Write :func:`hand_mjcf` to ``path`` and return the path."""
    path = Path(path)
    path.write_text(hand_mjcf(hand, obj, scenario, link_length=link_length,
                              proximal_stiffness=proximal_stiffness, settings=settings))
    return path
