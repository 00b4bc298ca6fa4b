"""``underact export-mjcf``: the hand and its object as a MuJoCo model file.

The paper's options (``--radius``, ``--torque-ratio``, ``--stiffness-ratio``,
two ``--rest-angles``) write the paper's hand
(:class:`~underact.design.HandDesign`). The options of any hand and object
(:mod:`underact.cli._hand`: ``--object``, ``--link-lengths``,
``--stiffnesses``, ``--torque-ratios``, ``--palm-width``, finger 2's ``...2``,
three rest angles) write any :class:`~underact.design.Hand`; the paper's
options then fill in what they leave out (``--torque-ratio`` for every distal
joint, ``--stiffness-ratio`` for every distal stiffness, ``--radius`` for a
circle).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, get_args

import typer

from ..core.options import SCENARIOS
from ..design import GraspObject, Hand, HandDesign
from ..errors import InvalidParameterError
from ..objects import Circle
from ..parameters import dollar_howe_2011 as paper
from ..validation import check, parse_rest_angles
from ._app import app, cli_errors, fail, number
from ._hand import (
    FLAGS,
    REST_ANGLES,
    LinkLengths,
    LinkLengths2,
    ObjectOption,
    PalmWidth,
    RestAngles,
    RestAngles2,
    Stiffnesses,
    Stiffnesses2,
    TorqueRatios,
    TorqueRatios2,
    build_hand,
    build_object,
)


def _optional(option: object) -> object:
    """The typer option of an ``Annotated[str, option]``, for an optional ``str | None`` value."""
    return get_args(option)[1]


@app.command("export-mjcf", epilog="Examples:\n\n\b\n"
                                   "  underact export-mjcf hand.xml --radius 0.5 --xc 0.1 --torque-ratio 2\n"
                                   "  underact export-mjcf hand.xml --object ellipse:0.5,0.3,20 "
                                   "--palm-width 0.3 --rest-angles2 35,30\n"
                                   "  underact export-mjcf hand.xml --rest-angles 25,30,30 "
                                   "--link-lengths 1,0.8,0.6 --link-length 0.05")
def export_mjcf(
    out: Annotated[Path, typer.Argument(help="MJCF file to write (.xml).")],
    radius: Annotated[str | None, number("object_radius")] = None,
    xc: Annotated[str, typer.Option("--xc", metavar="NUMBER",
                                    help="Object offset x_c/l [l] (of its reference point).")] = "0",
    obj: Annotated[str | None, _optional(ObjectOption)] = None,
    torque_ratio: Annotated[str | None, number("torque_ratio")] = None,
    rest_angles: RestAngles = REST_ANGLES,
    stiffness_ratio: Annotated[str | None, number("stiffness_ratio")] = None,
    link_lengths: Annotated[str | None, _optional(LinkLengths)] = None,
    stiffnesses: Annotated[str | None, _optional(Stiffnesses)] = None,
    torque_ratios: Annotated[str | None, _optional(TorqueRatios)] = None,
    palm_width: Annotated[str | None, _optional(PalmWidth)] = None,
    rest_angles2: RestAngles2 = None,
    link_lengths2: LinkLengths2 = None,
    stiffnesses2: Stiffnesses2 = None,
    torque_ratios2: TorqueRatios2 = None,
    friction: Annotated[str, number("friction")] = f"{paper.FRICTION:g}",
    scenario: Annotated[str, typer.Option(
        "--scenario", help="1, 1a: one tendon; 2, 2b: one tendon per finger.")] = "1",
    link_length: Annotated[str | None, typer.Option(
        "--link-length", metavar="NUMBER",
        help="Link length l [m], in [1e-4, 10]: write the file in SI units.")] = None,
    proximal_stiffness: Annotated[str | None, typer.Option(
        "--proximal-stiffness", metavar="NUMBER",
        help="k1 [N m/rad], in [1e-6, 1e4], with --link-length (default 0.1).")] = None,
) -> None:
    """Write the hand (joint springs, tendons with the pulley ratios, motors) and its fixed object as MJCF."""
    from ..io import check_output
    from ..mjcf import write_mjcf

    if scenario not in SCENARIOS:
        fail(f"--scenario = {scenario!r} is invalid: must be one of {', '.join(SCENARIOS)}")
    second = {"rest_angles": rest_angles2, "link_lengths": link_lengths2, "stiffnesses": stiffnesses2,
              "torque_ratios": torque_ratios2}
    general = (any(v is not None for v in (obj, link_lengths, stiffnesses, torque_ratios, palm_width,
                                           *second.values()))
               or len(rest_angles.split(",")) != 2)
    flags = dict(FLAGS) if obj is not None else {k: v for k, v in FLAGS.items() if v != "--object"}
    try:  # the positional argument, named as the help shows it
        check_output(out, "OUT", ())  # the folder; the .xml suffix (any case) below
    except InvalidParameterError as exc:
        fail(str(exc))
    with cli_errors(flags if general else None):
        if radius is not None and obj is not None:
            raise InvalidParameterError("--object", obj, "left out with --radius (give a circle as circle:R)")
        if torque_ratio is not None and torque_ratios is not None:
            raise InvalidParameterError("--torque-ratios", torque_ratios, "left out with --torque-ratio (one of the two)")
        if stiffness_ratio is not None and stiffnesses is not None:
            raise InvalidParameterError("--stiffnesses", stiffnesses, "left out with --stiffness-ratio (one of the two)")
        if out.suffix.lower() != ".xml":
            raise InvalidParameterError("OUT", str(out), "a file name ending in .xml (an MJCF model)")
        if proximal_stiffness is not None and link_length is None:
            raise InvalidParameterError("--proximal-stiffness", proximal_stiffness,
                                        "given only with --link-length (the two set the file's SI scale)")
        length = None if link_length is None else check("link_length", link_length)
        k1 = None if proximal_stiffness is None else check("proximal_stiffness", proximal_stiffness)
        offset = check("object_offset", xc)
        if not general:
            hand: Hand | HandDesign = HandDesign(
                rest_angles=parse_rest_angles(rest_angles, "--rest-angles"),
                torque_ratio=1.0 if torque_ratio is None else check("torque_ratio", torque_ratio),
                stiffness_ratio=(paper.STIFFNESS_RATIO if stiffness_ratio is None
                                 else check("stiffness_ratio", stiffness_ratio)),
                friction=check("friction", friction))
            grasped = None if radius is None else GraspObject(check("object_radius", radius), offset)
            path = write_mjcf(out, hand, grasped, scenario, link_length=length, proximal_stiffness=k1)
        else:
            hand = build_hand(
                rest_angles, link_lengths, stiffnesses, torque_ratios, palm_width, second=second,
                torque_ratio=1.0 if torque_ratio is None else check("torque_ratio", torque_ratio),
                stiffness_ratio=(paper.STIFFNESS_RATIO if stiffness_ratio is None
                                 else check("stiffness_ratio", stiffness_ratio)),
                friction=friction)
            shape = (build_object(obj) if obj is not None
                     else None if radius is None else Circle(check("object_radius", radius)))
            path = write_mjcf(out, hand, shape, scenario, offset=None if shape is None else offset,
                              link_length=length, proximal_stiffness=k1)
    units = "SI units" if link_length is not None else "units of l and k1"
    typer.echo(f"wrote {path} ({units}; load with mujoco.MjModel.from_xml_path)")
