"""The hand and its object as a MuJoCo model (MJCF): the one builder.

:func:`hand_mjcf` writes any :class:`~underact.design.Hand` (or the
paper's :class:`~underact.design.HandDesign`) and any object of
:mod:`underact.objects` (or a :class:`~underact.design.GraspObject`) as MJCF
text that MuJoCo loads as it is; ``underact export-mjcf`` saves it to a file
and :mod:`underact.crosscheck` simulates the same text. The model:

* two planar fingers of two or three capsule links each (the design's link
  lengths), finger 1's base joint at ``(+w/2, 0)`` towards ``+x`` and finger
  2's at ``(-w/2, 0)``, its mirror image (``w`` the palm width; the paper's
  hand has both at the origin); hinge joints named ``joint1`` ..
  ``joint{2n}``, finger 1's first, proximal first, in the paper's numbering
  for two links. Their positions are the paper's angles in each finger's
  frame (the proximal link's from the palm line, each other relative to the
  link before it, [rad]): the joint reference is the rest angle, so the model
  starts in its rest shape. With a palm width the palm is drawn as a capsule
  that takes no part in contacts (the object is fixed);
* joint springs ``k_j`` (the design's stiffnesses times ``k1``; ``k2 = k_r k1``
  for the paper's hand) at the rest angles (``springref``), with joint
  damping of a common time constant;
* the tendon coupling as MuJoCo fixed tendons: pulling a tendon with
  tension ``T`` gives joint ``j`` the torque ``T r_j`` (Fig. 2), with moment
  arms ``r_j = tau_r,j r1`` (:func:`underact.units.pulley_radii_of`; the
  paper's ``r2/r1 = tau_r = (tau_r/k_r) k_r``,
  :meth:`underact.units.HandHardware.pulley_radii`), so each joint gets
  ``tau_r,j`` times the proximal torque as in the model. Scenarios 1 and 1a
  have one tendon over all joints (equal proximal torques); scenarios 2 and
  2b one tendon per finger. Each tendon has one motor whose control is the
  tension (``ctrl >= 0`` pulls);
* the object, fixed where the approaching hand first touches it (Section
  2.1), shrunk by the capsule radius so that the link axes touch it as the
  model's line links do: a circle as a cylinder, an ellipse or a polygon as a
  convex mesh prism of its outline (:func:`underact.core.shapes.outline`),
  each point moved inwards along the shape's normal.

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
from numpy.typing import NDArray

from . import __version__
from .core import geometry
from .core import hand as core_hand
from .core import shapes as core_shapes
from .core.options import check_option
from .design import GraspObject, Hand, HandDesign, check_number
from .errors import InvalidParameterError
from .io import write_text
from .objects import Circle, Shape, as_shape
from .units import HandHardware, pulley_radii_of, tendon_ratios
from .validation import check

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
    distal_pulley_radius : the tendon's largest moment arm at a distal joint
        [l] (``r2`` of the paper's hand); ``r1`` and the others follow from
        the torque ratios.
    noslip_iterations : MuJoCo's no-slip pass (0: off). It removes the creep
        of sticking contacts, but along a proximal link, where a tangential
        force has no moment about the joint, it lets the force drift (by 20 %
        of the normal force at r/l = 0.1), so it is off.
    frictionless : contacts without friction (``condim`` 1) instead of the
        elliptic cone of the design's mu: the quasi-static limit of MuJoCo's
        creeping friction, for the cross-check of the engine's ``creep`` law
        (docs/crosscheck.md). Off in the exported file.
    mesh_points : points of the outline of an ellipse or a polygon in its
        mesh to start from (a circle is an exact cylinder), doubled until the
        outline is within ``mesh_tolerance`` (:func:`object_outline`).
    mesh_tolerance : largest gap [l] between the mesh's chords and the shape,
        a tenth of the contacts' softness width (``solimp`` 0.0005 l).
    """

    link_radius: float = 0.004
    link_mass: float = 3e-4
    damping_time: float = 0.027
    timestep: float = 0.001
    contact_time: float = 0.002
    distal_pulley_radius: float = 0.1
    noslip_iterations: int = 0
    frictionless: bool = False
    mesh_points: int = 256
    mesh_tolerance: float = 5e-5

    def __post_init__(self) -> None:
        for name in ("link_radius", "link_mass", "damping_time", "timestep", "contact_time",
                     "distal_pulley_radius", "mesh_tolerance"):
            check_number(name, getattr(self, name), low=0.0, low_open=True)
        if int(self.noslip_iterations) != self.noslip_iterations or self.noslip_iterations < 0:
            raise InvalidParameterError("noslip_iterations", self.noslip_iterations, "an integer >= 0")
        if int(self.mesh_points) != self.mesh_points or self.mesh_points < 8:
            raise InvalidParameterError("mesh_points", self.mesh_points, "an integer >= 8")
        if self.contact_time < 2.0 * self.timestep:
            raise InvalidParameterError("contact_time", self.contact_time,
                                        f">= 2 timestep = {2 * self.timestep:g} s (MuJoCo's soft-contact limit)")


HandLike = Hand | HandDesign
ObjectLike = GraspObject | Shape | float

#: Body names of a finger's links, proximal first, by number of links.
BODY_NAMES = {2: ("proximal", "distal"), 3: ("proximal", "middle", "distal")}
#: Half-height of the object's cylinder or prism [l].
OBJECT_HALF_HEIGHT = 0.05


def paper_design(hand: HandLike) -> HandDesign | None:
    """The :class:`HandDesign` of a hand of the paper's form, else ``None``.

    The paper's form: two equal two-link fingers of unit links on one base
    joint, the proximal stiffness the unit ``k1``. Such a hand is written
    exactly as its :class:`HandDesign` (the same text).
    """
    if isinstance(hand, HandDesign):
        return hand
    f1, f2 = hand.fingers
    if (f1 != f2 or hand.links != 2 or hand.palm_width != 0.0 or f1.link_lengths != (1.0, 1.0)
            or f1.stiffnesses[0] != 1.0):
        return None
    try:
        design = HandDesign(rest_angles=(f1.rest_angles[0], f1.rest_angles[1]), torque_ratio=f1.torque_ratios[0],
                            stiffness_ratio=f1.stiffnesses[1], skin_stiffness=hand.skin_stiffness,
                            friction=hand.friction, force_limit=hand.force_limit)
    except InvalidParameterError:
        return None
    return design if Hand.from_design(design) == hand else None


def as_hand(hand: HandLike) -> Hand:
    """A :class:`Hand` from a hand or a :class:`HandDesign` (:meth:`Hand.from_design`)."""
    if isinstance(hand, HandDesign):
        return Hand.from_design(hand)
    if isinstance(hand, Hand):
        return hand
    raise InvalidParameterError("hand", hand, "a Hand or a HandDesign")


def object_shape(obj: ObjectLike | None, offset: float | None = None) -> tuple[Shape | None, float]:
    """The shape and offset ``x_c`` [l] of an object given as a :class:`GraspObject`,
    a shape or a radius (offset ``offset``, default 0), or ``None``."""
    if obj is None:
        if offset is not None:
            raise InvalidParameterError("offset", offset, "None without an object")
        return None, 0.0
    if isinstance(obj, GraspObject):
        if offset is not None and offset != obj.offset:
            raise InvalidParameterError("offset", offset, f"None or the GraspObject's offset {obj.offset:g}")
        return Circle(obj.radius), obj.offset
    return as_shape(obj), 0.0 if offset is None else check("object_offset", offset)


def hardware_of(hand: HandLike, link_length: float | None = None,
                proximal_stiffness: float | None = None) -> HandHardware:
    """The :class:`HandHardware` of ``hand`` at a physical scale.

    Without ``link_length`` [m] the hand is at unit scale (``l = 1``,
    ``k1 = 1``: the paper's units). ``proximal_stiffness`` [N m/rad] defaults
    to the :class:`HandHardware` default; the distal and skin stiffnesses
    follow from the design's (:meth:`HandHardware.of_hand`).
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
    return HandHardware.of_hand(hand, length, k1)


def tendon_arms(hand: HandLike, hardware: HandHardware,
                settings: MujocoSettings | None = None) -> NDArray[np.float64]:
    """(2, n) tendon moment arms of every joint at the scale of ``hardware`` [m, or l at unit scale].

    The largest distal arm is the settings' ``distal_pulley_radius``; the
    others follow from ``r_j = tau_r,j r1`` (:func:`underact.units.pulley_radii_of`).
    """
    s = settings or MujocoSettings()
    top = s.distal_pulley_radius * hardware.link_length
    design = paper_design(hand)
    if design is not None:
        r1, r2 = hardware.pulley_radii(design.torque_ratio, top)
        return np.array([[r1, r2], [r1, r2]])
    ratios = tendon_ratios(hand)
    largest = float(ratios[:, 1:].max())
    arms = pulley_radii_of(hand, top / largest)
    arms[:, 1:][ratios[:, 1:] == largest] = top  # exactly the settings' arm
    return arms


def pulley_radii(hand: HandLike, hardware: HandHardware,
                 settings: MujocoSettings | None = None) -> tuple[float, float]:
    """Tendon moment arms ``(r1, r2)`` of ``hand`` at the scale of ``hardware``
    [m, or l at unit scale]: ``r2`` from the settings, ``r2/r1 = tau_r`` (Fig. 2).

    For any hand, ``r1`` (every proximal joint) and the largest distal arm
    (:func:`tendon_arms`).
    """
    arms = tendon_arms(hand, hardware, settings)
    return float(arms[0, 0]), float(arms[:, 1:].max())


def object_centre(hand: HandLike, obj: ObjectLike, offset: float | None = None) -> tuple[float, float]:
    """Centre (reference point) of the object where the approaching hand first touches it [l].

    The object moves towards the palm along ``x = x_c`` (Section 2.1); raises
    :class:`InvalidParameterError` if it cannot be grasped by the hand: for
    the paper's hand and a circle, if it does not pass between the fingertips
    (:meth:`GraspObject.check_fits`); for any hand, if it misses the hand or
    lands on the palm first.
    """
    shape, x = object_shape(obj, offset)
    if shape is None:
        raise InvalidParameterError("obj", obj, "an object")
    design = paper_design(hand)
    if design is not None and isinstance(shape, Circle):
        grasp_object = obj if isinstance(obj, GraspObject) else GraspObject(shape.radius, x)
        grasp_object.check_fits(design)
        _, y0 = geometry.first_contact(abs(grasp_object.offset), grasp_object.radius, *design.rest_radians)
        y = float(y0)
    else:
        arrays, base, _ = as_hand(hand).core_arrays()
        rows, _ = core_hand.shape_rows(shape.kind, shape.params)
        joints = np.empty((arrays.shape[1] + 1, 2))
        y, _, feature = core_hand.first_touch(int(shape.kind), rows, np.ascontiguousarray(arrays), base,
                                              float(x), joints)
        if feature == core_hand.PALM:
            raise InvalidParameterError("object_offset", x, "an offset at which the object touches a finger "
                                        "before the palm (here it lands on the palm: base contact)")
    if not np.isfinite(y):
        raise InvalidParameterError("object_offset", x, "an offset at which the object touches the hand")
    return float(x), float(y)


def object_outline(shape: Shape, inset: float = 0.0, points: int = 256,
                   tolerance: float = 5e-5) -> NDArray[np.float64]:
    """Boundary of ``shape`` [l] relative to its reference point, moved inwards
    by ``inset`` [l] along the shape's outward normal at each point.

    Starts from ``points`` points of :func:`underact.core.shapes.outline` and
    doubles them (up to 16 times as many) until the middle of every chord is
    within ``tolerance`` [l] of the boundary, so the mesh's hull, which lies
    inside the shape, is at most that much smaller (sharply rounded polygon
    corners need more points than their sides). Where a corner is rounded by
    less than ``inset`` the moved points cross over and the hull cuts that
    corner by at most ``inset``.
    """
    from .core.shapes import outline

    kind, params = int(shape.kind), np.asarray(shape.params, dtype=float)
    n = int(points)
    while True:
        pts = np.asarray(outline(kind, params, n), dtype=float)
        mid = 0.5 * (pts + np.roll(pts, -1, axis=0))
        sag = -min(core_shapes.signed_distance(kind, params, 0.0, 0.0, px, py) for px, py in mid)
        if sag <= tolerance or n >= 16 * int(points):
            break
        n *= 2
    if inset:
        normals = np.array([core_shapes.outward_normal(kind, params, 0.0, 0.0, px, py) for px, py in pts])
        pts = pts - inset * normals
    return pts


def _header(hand: Hand, design: HandDesign | None, scenario: str, shape: Shape | None,
            offset: float) -> str:
    """The comment that records the hand's and the object's parameters."""
    if shape is None:
        what = ""
    elif isinstance(shape, Circle):
        what = f", object r/l = {shape.radius:g}, x_c/l = {offset:g}"
    else:
        what = f", object {shape.label}, x_c/l = {offset:g}"
    if design is not None:
        return (f"Dollar & Howe (2011) hand, scenario {scenario}, torque ratio\n"
                f"       tau_r/k_r = {design.torque_ratio:g}, rest angles "
                f"{design.rest_angles[0]:g}/{design.rest_angles[1]:g} deg,\n"
                f"       k_r = {design.stiffness_ratio:g}, mu = {design.friction:g}{what}.")

    def numbers(values: tuple[float, ...]) -> str:
        return "/".join(f"{v:g}" for v in values)

    fingers = "".join(
        f"\n       finger {f + 1}: rest angles {numbers(fg.rest_angles)} deg, link lengths "
        f"{numbers(fg.link_lengths)} l, stiffnesses {numbers(fg.stiffnesses)} k1, "
        f"tau_r/k_r {numbers(fg.torque_ratios)};" for f, fg in enumerate(hand.fingers))
    return (f"a hand of the Dollar & Howe (2011) model, scenario {scenario}, {hand.links}-link fingers, "
            f"palm width {hand.palm_width:g} l;{fingers}\n       mu = {hand.friction:g}{what}.")


def _finger(hand: Hand, f: int, hw: HandHardware, s: MujocoSettings) -> str:
    """The bodies, joints and links of finger ``f`` (0 or 1)."""
    finger, n, sign = hand.fingers[f], hand.links, 1 if f == 0 else -1
    length, k1 = hw.link_length, hw.proximal_stiffness
    rest = [math.radians(a) for a in finger.rest_angles]
    lengths = [v * length for v in finger.link_lengths]
    stiffness = [v * k1 for v in finger.stiffnesses]
    cr, mass = s.link_radius * length, s.link_mass * k1 / length**2
    base = sign * 0.5 * hand.palm_width * length
    out = []
    for j in range(n):
        ind = "    " + "  " * j
        number = n * f + j + 1
        if j == 0:
            place = f' pos="{base} 0 0"' if hand.palm_width else ""
            yaw = rest[0] if f == 0 else math.pi - rest[0]
        else:
            place, yaw = f' pos="{lengths[j - 1]} 0 0"', sign * rest[j]
        out.append(f"""
{ind}<body name="finger{f + 1}_{BODY_NAMES[n][j]}"{place} euler="0 0 {yaw}">
{ind}  <joint name="joint{number}" type="hinge" axis="0 0 {sign}" ref="{rest[j]}" springref="{rest[j]}"
{ind}         stiffness="{stiffness[j]}" damping="{stiffness[j] * s.damping_time}"/>
{ind}  <geom name="link{number}" type="capsule" fromto="0 0 0 {lengths[j]} 0 0" size="{cr}" mass="{mass}"/>""")
    out += [f"\n{'    ' + '  ' * j}</body>" for j in reversed(range(n))]
    return "".join(out)


def hand_mjcf(hand: HandLike, obj: ObjectLike | None = None, scenario: str = "1", *,
              offset: float | None = None, link_length: float | None = None,
              proximal_stiffness: float | None = None, centre: tuple[float, float] | None = None,
              settings: MujocoSettings | None = None) -> str:
    """MJCF text of the hand, its tendons and motors, and the object.

    Parameters
    ----------
    hand : any :class:`~underact.design.Hand` or a :class:`~underact.design.HandDesign`
        (rest angles, links, stiffnesses, torque ratios, palm width, friction).
        A hand of the paper's form is written exactly as its ``HandDesign``.
    obj : the object, fixed: a :class:`~underact.design.GraspObject` (a circle
        and its offset), a shape of :mod:`underact.objects` or a radius [l];
        ``None`` for the hand alone.
    scenario : "1", "1a" (one tendon) or "2", "2b" (one tendon per finger).
    offset : the object's ``x_c`` [l] when ``obj`` is a shape (default 0).
    link_length : ``l`` [m]; given, the file is in SI units.
    proximal_stiffness : ``k1`` [N m/rad], with ``link_length`` only
        (default 0.1, the paper's example).
    centre : object centre (reference point) [l] in the hand frame; default
        :func:`object_centre` (first contact while approaching).
    settings : numerical choices, :class:`MujocoSettings`.
    """
    check_option("scenario", scenario)
    s = settings or MujocoSettings()
    model = as_hand(hand)
    design = paper_design(hand)
    shape, x_c = object_shape(obj, offset)
    hw = hardware_of(model, link_length, proximal_stiffness)
    length, k1 = hw.link_length, hw.proximal_stiffness
    arms = tendon_arms(hand, hw, s)
    r1 = float(arms[0, 0])
    cr = s.link_radius * length
    units = ("SI (m, kg, s, N, N m/rad)" if link_length is not None
             else "the paper's: lengths in l, torques in k1, forces in k1/l, time in s")
    n = model.links

    tendons, motors = [], []
    # Tendons only pull. Upper bound: the tension for tau1 = 100 k1, far
    # beyond any grasp of the paper's grid (the chain's largest distal-contact
    # torque there is about 12 k1).
    tension_max = 100.0 * k1 / r1
    for name, fingers in TENDONS[scenario]:
        # Coefficients -r: the tendon shortens as the finger closes; a motor of
        # gear -1 pulls it with tension ctrl, so tau = (-r)(-ctrl) = r ctrl.
        joints = "".join("\n      " + "".join(
            f'<joint joint="joint{n * (f - 1) + j + 1}" coef="{-float(arms[f - 1, j])}"/>' for j in range(n))
            for f in fingers)
        tendons.append(f'    <fixed name="{name}">{joints}\n    </fixed>')
        motors.append(f'    <motor name="{name}" tendon="{name}" gear="-1" ctrllimited="true" '
                      f'ctrlrange="0 {tension_max}"/>')
    obj_geom, asset = "", ""
    if shape is not None:
        x, y = centre if centre is not None else object_centre(model if design is None else design,
                                                             shape, x_c)
        half = OBJECT_HALF_HEIGHT * length
        if isinstance(shape, Circle):
            obj_geom = (f'\n    <geom name="object" type="cylinder" pos="{x * length} {y * length} 0" '
                        f'size="{shape.radius * length - cr} {half}" contype="0" conaffinity="1"/>')
        else:
            ring = object_outline(shape, s.link_radius, s.mesh_points, s.mesh_tolerance) * length
            vertex = " ".join(f"{px:.10g} {py:.10g} {z:.10g}" for z in (-half, half) for px, py in ring)
            asset = f'\n  <asset>\n    <mesh name="object" vertex="{vertex}"/>\n  </asset>'
            obj_geom = (f'\n    <geom name="object" type="mesh" mesh="object" pos="{x * length} {y * length} 0" '
                        f'contype="0" conaffinity="1"/>')
    palm = ""
    if model.palm_width:
        w = 0.5 * model.palm_width * length
        palm = (f'\n    <geom name="palm" type="capsule" fromto="{-w} 0 0 {w} 0 0" size="{cr}" '
                f'contype="0" conaffinity="0"/>')
    if design is not None:
        radii = f"r1 = {r1:.6g}, r2 = {float(arms[0, 1]):.6g}"
    else:
        radii = "; ".join(f"finger {f + 1} " + ", ".join(f"r{j + 1} = {float(arms[f, j]):.6g}" for j in range(n))
                          for f in range(2))
    mu = model.friction
    return f"""<mujoco model="underact-hand">
  <!-- underact {__version__}: {_header(model, design, scenario, shape, x_c)}
       Units: {units}. Pulley radii {radii}; motor ctrl = tendon tension. -->
  <compiler angle="radian"/>
  <option timestep="{s.timestep}" gravity="0 0 0" cone="elliptic" noslip_iterations="{s.noslip_iterations}"/>
  <default>
    <geom contype="1" conaffinity="0" condim="{1 if s.frictionless else 3}" friction="{mu} {0.005 * length} {0.0001 * length}"
          solref="{s.contact_time} 1" solimp="0.99 0.999 {0.0005 * length}"/>
  </default>{asset}
  <worldbody>{obj_geom}{palm}{_finger(model, 0, hw, s)}{_finger(model, 1, hw, s)}
  </worldbody>
  <tendon>
{chr(10).join(tendons)}
  </tendon>
  <actuator>
{chr(10).join(motors)}
  </actuator>
</mujoco>
"""


def write_mjcf(path: str | Path, hand: HandLike, obj: ObjectLike | None = None, scenario: str = "1", *,
               offset: float | None = None, link_length: float | None = None,
               proximal_stiffness: float | None = None,
               settings: MujocoSettings | None = None) -> Path:
    """Write :func:`hand_mjcf` to ``path`` (atomically) and return the path."""
    return write_text(hand_mjcf(hand, obj, scenario, offset=offset, link_length=link_length,
                                proximal_stiffness=proximal_stiffness, settings=settings), path)
