"""Command-line options of any hand and any object, shared by the commands that take them.

A hand is given finger by finger: ``--rest-angles``, ``--link-lengths``,
``--stiffnesses`` and ``--torque-ratios`` describe finger 1 and, unless the
same option with ``2`` (``--rest-angles2``...) is given, finger 2 too (a
mirror image); ``--palm-width`` sets the base joints apart. Two values per
option give two-link fingers, three values three-link fingers. The object is
``--object`` (``circle:0.5``, ``ellipse:0.5,0.3,20``, ``polygon:6,0.5``,
``square:0.4``).
"""

from __future__ import annotations

from typing import Annotated

import typer

from ..design import Finger, Hand
from ..errors import InvalidParameterError
from ..objects import Shape, parse_shape
from ..parameters import dollar_howe_2011 as paper
from ..validation import LIMITS, check

FINGER_KEYS = ("rest_angles", "link_lengths", "stiffnesses", "torque_ratios")
#: The paper's rest angles as the text of ``--rest-angles`` [deg] (Section 2.3).
REST_ANGLES = ",".join(f"{a:g}" for a in paper.REST_ANGLES_DEG)
#: Flags of the hand's options, by API name (for error messages).
FLAGS = {**{f"{k}2": "--" + k.replace("_", "-") + "2" for k in FINGER_KEYS},
         "rest_angles": "--rest-angles", "link_lengths": "--link-lengths",
         "stiffnesses": "--stiffnesses", "torque_ratios": "--torque-ratios",
         "palm_width": "--palm-width", "object": "--object", "fingers": "--rest-angles",
         "a": "--object", "b": "--object", "angle": "--object", "vertices": "--object",
         "radius": "--object", "sides": "--object", "object_radius": "--object",
         "corner_radius": "--object"}


def _list(text: str, flag: str) -> tuple[float, ...]:
    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        raise InvalidParameterError(flag, text, "comma-separated numbers") from None


ObjectOption = Annotated[str, typer.Option(
    "--object", metavar="SHAPE",
    help="Object: circle:R, ellipse:A,B[,ANGLE_DEG], polygon:SIDES,R[,ANGLE_DEG] (regular, "
         "corners on radius R), square:HALF_WIDTH; lengths in l; a bare number is a circle's radius.")]
RestAngles = Annotated[str, typer.Option(
    "--rest-angles", metavar="PHI1,PHI2[,PHI3]",
    help=f"Finger 1's rest angles [deg]: proximal from the palm line in {LIMITS['phi1'].interval}, "
         f"each other relative to the link before it in {LIMITS['rest_distal'].interval}; "
         "three angles for a three-link finger.")]
LinkLengths = Annotated[str, typer.Option(
    "--link-lengths", metavar="L1,L2[,L3]",
    help=f"Finger 1's link lengths [l], each in {LIMITS['link_lengths'].interval}.")]
Stiffnesses = Annotated[str, typer.Option(
    "--stiffnesses", metavar="K1,K2[,K3]",
    help=f"Finger 1's joint stiffnesses [k1], each in {LIMITS['stiffnesses'].interval}.")]
TorqueRatios = Annotated[str, typer.Option(
    "--torque-ratios", metavar="RHO[,RHO3]",
    help=f"Finger 1's tau_r/k_r of each distal joint [-], each in {LIMITS['torque_ratios'].interval}.")]
PalmWidth = Annotated[str, typer.Option(
    "--palm-width", metavar="NUMBER",
    help=f"Distance between the two base joints [l], in {LIMITS['palm_width'].interval}.")]


def _second(name: str) -> object:
    return typer.Option(f"--{name}2", metavar="LIST",
                        help=f"Finger 2's --{name} (default: finger 1's, a mirror image).")


RestAngles2 = Annotated[str | None, _second("rest-angles")]
LinkLengths2 = Annotated[str | None, _second("link-lengths")]
Stiffnesses2 = Annotated[str | None, _second("stiffnesses")]
TorqueRatios2 = Annotated[str | None, _second("torque-ratios")]


def finger(rest_angles: str, link_lengths: str | None, stiffnesses: str | None,
           torque_ratios: str | None, *, torque_ratio: float = 1.0,
           stiffness_ratio: float = paper.STIFFNESS_RATIO) -> Finger:
    """A :class:`~underact.design.Finger` from option texts, for as many links as rest angles.

    Without ``--link-lengths`` each link is 1 l long; without ``--stiffnesses``
    the joints are ``1, k_r, k_r...`` [k1] (``stiffness_ratio``, the paper's
    ``k_r`` unless ``--stiffness-ratio`` is given); without ``--torque-ratios``
    each distal joint's ``tau_r/k_r`` is ``torque_ratio`` (``--torque-ratio``).
    """
    angles = _list(rest_angles, "rest_angles")
    n = len(angles)
    lengths = _list(link_lengths, "link_lengths") if link_lengths else (1.0,) * n
    stiff = (_list(stiffnesses, "stiffnesses") if stiffnesses
             else (1.0,) + (stiffness_ratio,) * (n - 1))
    ratios = _list(torque_ratios, "torque_ratios") if torque_ratios else (torque_ratio,) * (n - 1)
    return Finger(angles, lengths, stiff, ratios)


def build_hand(rest_angles: str = REST_ANGLES, link_lengths: str | None = None,
               stiffnesses: str | None = None, torque_ratios: str | None = None,
               palm_width: str | None = "0", *, second: dict[str, str | None] | None = None,
               torque_ratio: float = 1.0, stiffness_ratio: float = paper.STIFFNESS_RATIO,
               skin_stiffness: str | float = paper.SKIN_STIFFNESS,
               friction: str | float = paper.FRICTION,
               force_limit: str | float = paper.FORCE_LIMIT) -> Hand:
    """The :class:`~underact.design.Hand` of a command's option texts.

    Parameters
    ----------
    rest_angles, link_lengths, stiffnesses, torque_ratios : str or None
        Finger 1's comma-separated lists ([deg], [l], [k1], [-]); None: the
        defaults of :func:`finger`.
    palm_width : str or None
        Distance between the base joints [l]; None: 0 (one base joint).
    second : dict, optional
        Finger 2's texts under the same four keys; a key that is missing or None
        takes finger 1's text (the mirror image). A bad value of finger 2's own
        is named by its ``...2`` option.
    torque_ratio, stiffness_ratio : float
        The per-link defaults of :func:`finger` (``--torque-ratio``,
        ``--stiffness-ratio``).
    skin_stiffness, friction, force_limit : str or float
        As :class:`~underact.design.Hand` [k1/l^2], [-], [k1/l].
    """
    scalars = {"torque_ratio": torque_ratio, "stiffness_ratio": stiffness_ratio}
    first: dict[str, str | None] = dict(rest_angles=rest_angles, link_lengths=link_lengths,
                                        stiffnesses=stiffnesses, torque_ratios=torque_ratios)
    f1 = finger(rest_angles, link_lengths, stiffnesses, torque_ratios, **scalars)
    given = {k: v for k, v in (second or {}).items() if v is not None}
    f2 = f1
    if given:
        texts = {**first, **given}
        try:
            f2 = finger(given.get("rest_angles", rest_angles), texts["link_lengths"],
                        texts["stiffnesses"], texts["torque_ratios"], **scalars)
        except InvalidParameterError as exc:
            if exc.name in given:
                raise InvalidParameterError(exc.name + "2", exc.value, exc.allowed) from None
            raise
    width = 0.0 if palm_width is None else check("palm_width", palm_width)
    try:
        return Hand((f1, f2), width, check("skin_stiffness", skin_stiffness),
                    check("friction", friction), check("force_limit", force_limit))
    except InvalidParameterError as exc:
        # Fingers of different link counts: finger 2's own rest angles are the ones to fix.
        if exc.name == "fingers" and f1.links != f2.links and "rest_angles" in given:
            raise InvalidParameterError("rest_angles2", given["rest_angles"],
                                        f"{f1.links} angles, as many as finger 1's links") from None
        raise


def build_object(text: str) -> Shape:
    """The shape of ``--object``."""
    return parse_shape(text)


__all__ = ["FLAGS", "REST_ANGLES", "LinkLengths", "LinkLengths2", "ObjectOption", "PalmWidth", "RestAngles",
           "RestAngles2", "Stiffnesses", "Stiffnesses2", "TorqueRatios", "TorqueRatios2",
           "build_hand", "build_object", "finger"]
