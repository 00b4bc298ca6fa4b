"""``underact export-mjcf``: the hand and its object as a MuJoCo model file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..core.options import SCENARIOS
from ..design import GraspObject, HandDesign
from ..errors import UnderactError
from ..parameters import dollar_howe_2011 as paper
from ..validation import parse_rest_angles
from ._app import app, fail


@app.command("export-mjcf")
def export_mjcf(
    out: Annotated[Path, typer.Argument(help="MJCF file to write (.xml).")],
    radius: Annotated[float | None, typer.Option("--radius", "-r", help="Object radius r/l (omit: no object).")] = None,
    xc: Annotated[float, typer.Option("--xc", help="Object offset x_c/l.")] = 0.0,
    torque_ratio: Annotated[float, typer.Option("--torque-ratio", help="Torque ratio tau_r/k_r.")] = 1.0,
    rest_angles: Annotated[str, typer.Option("--rest-angles", help="Rest angles phi1,phi2 [deg].")] = "25,45",
    stiffness_ratio: Annotated[float, typer.Option("--stiffness-ratio", help="k_r = k2/k1.")] = paper.STIFFNESS_RATIO,
    friction: Annotated[float, typer.Option("--friction", help="Friction coefficient mu.")] = paper.FRICTION,
    scenario: Annotated[str, typer.Option(
        "--scenario", help="1, 1a: one tendon; 2, 2b: one tendon per finger.")] = "1",
    link_length: Annotated[float | None, typer.Option(
        "--link-length", help="Link length l [m]: write the file in SI units.")] = None,
    proximal_stiffness: Annotated[float | None, typer.Option(
        "--proximal-stiffness", help="k1 [N m/rad], with --link-length (default 0.1).")] = None,
) -> None:
    """Write the hand (joint springs, tendons with the pulley ratios, motors) and a fixed cylinder as MJCF."""
    from ..mjcf import write_mjcf

    if scenario not in SCENARIOS:
        fail(f"--scenario = {scenario!r} is invalid: must be one of {', '.join(SCENARIOS)}")
    try:
        hand = HandDesign(rest_angles=parse_rest_angles(rest_angles, "--rest-angles"), torque_ratio=torque_ratio,
                          stiffness_ratio=stiffness_ratio, friction=friction)
        obj = None if radius is None else GraspObject(radius, xc)
        path = write_mjcf(out, hand, obj, scenario, link_length=link_length,
                          proximal_stiffness=proximal_stiffness)
    except UnderactError as exc:
        fail(str(exc))
        return
    units = "SI units" if link_length is not None else "units of l and k1"
    typer.echo(f"wrote {path} ({units}; load with mujoco.MjModel.from_xml_path)")
