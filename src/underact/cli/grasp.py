"""``underact grasp``: simulate one grasp and print, save or draw it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from ..core.options import DEFAULT_MECHANICS
from ..design import GraspObject, HandDesign
from ..errors import InvalidParameterError
from ..io import replacing, write_text
from ..parameters import dollar_howe_2011 as paper
from ..simulate import GraspResult, simulate
from ..units import HandHardware
from ..validation import check, parse_rest_angles
from ._app import (
    DistalForce,
    Mechanics,
    RestAngles,
    Scenario,
    SideContact,
    app,
    check_mechanics,
    cli_errors,
    number,
)


def summary(result: GraspResult, hardware: HandHardware | None = None) -> str:
    """A readable multi-line summary of a grasp result (forces also in newtons with ``hardware``)."""
    h, o = result.hand, result.obj
    force = "not simulated" if result.max_force is None else f"{result.max_force:.4g}"
    lines = [
        f"underact {result.version} - scenario {result.scenario} grasp (units: l, k1, k1/l)",
        f"  object       r/l = {o.radius:g}, x_c/l = {o.offset:g}"
        + (f", travel y/l = {result.travel:g}" if result.scenario == "1a" else ""),
        f"  hand         rest angles = {h.rest_angles[0]:g}/{h.rest_angles[1]:g} deg, "
        f"tau_r/k_r = {h.torque_ratio:g}, k_r = {h.stiffness_ratio:g}, "
        f"k_s = {h.skin_stiffness:g}, mu = {h.friction:g}",
        f"  first contact {result.first_contact}",
        f"  outcome      {result.outcome.name.lower()} ({'success' if result.success else 'failure'})",
        f"  max F_Ru l/k1 {force} (limit {h.force_limit:g})",
    ]
    if hardware is not None and result.max_force is not None:
        lines.append(
            f"  in hardware  l = {hardware.link_length * 1e3:g} mm, k1 = {hardware.proximal_stiffness:g} N m/rad: "
            f"r = {hardware.to_metres(o.radius) * 1e3:.4g} mm, x_c = {hardware.to_metres(o.offset) * 1e3:.4g} mm, "
            f"max F_Ru = {hardware.to_newtons(result.max_force):.4g} N "
            f"(limit {hardware.to_newtons(h.force_limit):.4g} N)")
    if result.events:
        lines.append("  events (tau1/k1, tau3/k1):")
        lines += [f"    {e.torques[0]:8.4f} {e.torques[1]:8.4f}  {e.name}" for e in result.events]
    return "\n".join(lines)


def hardware_of(hand: HandDesign, link_length: str | None,
                proximal_stiffness: str | None) -> HandHardware | None:
    """The SI hand of ``--link-length``/``--proximal-stiffness`` (either defaults to the
    paper's example, 0.075 m and 0.1 N m/rad); k2 and the SI skin stiffness follow from
    the hand's k_r and k_s, so the hardware is this hand."""
    if link_length is None and proximal_stiffness is None:
        return None
    length = paper_hardware.link_length if link_length is None else check("link_length", link_length)
    k1 = (paper_hardware.proximal_stiffness if proximal_stiffness is None
          else check("proximal_stiffness", proximal_stiffness))
    return HandHardware(link_length=length, proximal_stiffness=k1,
                        distal_stiffness=k1 * hand.stiffness_ratio,
                        skin_stiffness=hand.skin_stiffness * k1 / length**2)


paper_hardware = HandHardware()


@app.command(epilog="Examples:\n\n\b\n  underact grasp -r 0.5 --xc 0.1 --torque-ratio 1.5\n"
                    "  underact grasp -r 0.7 --scenario 2 --json\n"
                    "  underact grasp -r 0.5 --xc 0.1 --link-length 0.075 --proximal-stiffness 0.1")
def grasp(
    radius: Annotated[str, number("object_radius")] = "0.5",
    xc: Annotated[str, typer.Option("--xc", metavar="NUMBER",
                                    help="Object offset from the centerline x_c/l [l]; the object "
                                         "must touch the hand.")] = "0",
    torque_ratio: Annotated[str, number("torque_ratio")] = "1",
    scenario: Scenario = "1",
    mechanics: Mechanics = DEFAULT_MECHANICS,
    travel: Annotated[str, number("travel")] = "0",
    rest_angles: RestAngles = "25,45",
    stiffness_ratio: Annotated[str, number("stiffness_ratio")] = f"{paper.STIFFNESS_RATIO:g}",
    friction: Annotated[str, number("friction")] = f"{paper.FRICTION:g}",
    skin_stiffness: Annotated[str, number("skin_stiffness")] = f"{paper.SKIN_STIFFNESS:g}",
    force_limit: Annotated[str, number("force_limit")] = f"{paper.FORCE_LIMIT:g}",
    side_contact: SideContact = "fail",
    distal_force: DistalForce = "derived",
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
    out: Annotated[Path | None, typer.Option("--out", "-o", metavar="FILE",
                                             help="Write the result (with trace) to a JSON file.")] = None,
    plot: Annotated[Path | None, typer.Option("--plot", metavar="FILE",
                                              help="Draw the grasp and its force history (.png or .svg).")] = None,
    animate: Annotated[Path | None, typer.Option(
        "--animate", metavar="FILE",
        help="Animate the closing sequence (.gif, or .mp4 when ffmpeg is installed).")] = None,
    frames: Annotated[int, typer.Option("--frames", metavar="N", help="Number of frames of --animate.")] = 30,
    link_length: Annotated[str | None, typer.Option(
        "--link-length", metavar="NUMBER",
        help="Link length l [m], in [1e-4, 10], to report in SI units (default with "
             "--proximal-stiffness: 0.075).")] = None,
    proximal_stiffness: Annotated[str | None, typer.Option(
        "--proximal-stiffness", metavar="NUMBER",
        help="Proximal joint stiffness k1 [N m/rad], in [1e-6, 1e4], to report in SI units "
             "(default with --link-length: 0.1).")] = None,
) -> None:
    """Simulate one quasi-static grasp of a circular object (Dollar & Howe 2011, Section 2)."""
    with cli_errors():
        hand = HandDesign(
            rest_angles=parse_rest_angles(rest_angles), torque_ratio=check("torque_ratio", torque_ratio),
            stiffness_ratio=check("stiffness_ratio", stiffness_ratio),
            skin_stiffness=check("skin_stiffness", skin_stiffness),
            friction=check("friction", friction), force_limit=check("force_limit", force_limit),
        )
        obj = GraspObject(check("object_radius", radius), check("object_offset", xc))
        hardware = hardware_of(hand, link_length, proximal_stiffness)
        for name, path in (("out", out), ("plot", plot), ("animate", animate)):
            if path is not None and not path.parent.is_dir():
                raise InvalidParameterError(name, str(path), "a file in an existing folder")
        if plot is not None and plot.suffix.lower() not in (".png", ".svg"):
            raise InvalidParameterError("plot", str(plot), "a file name ending in .png or .svg")
        if animate is not None:
            from ..figures.animation import check_animation_file

            check_animation_file(animate, frames)
        result = simulate(hand, obj, scenario=scenario, travel=check("travel", travel),
                          side_contact=side_contact, distal_force=distal_force,
                          mechanics=check_mechanics(mechanics))
    if as_json:
        data = result.to_dict(trace=False)
        if hardware is not None and result.max_force is not None:
            data["hardware"] = {"link_length_m": hardware.link_length,
                                "proximal_stiffness_Nm_per_rad": hardware.proximal_stiffness,
                                "max_force_N": hardware.to_newtons(result.max_force)}
        typer.echo(json.dumps(data, indent=2, allow_nan=False))
    else:
        typer.echo(summary(result, hardware))
    if out is not None:
        write_text(json.dumps(result.to_dict(), indent=1, allow_nan=False), out)
    if plot is not None:
        from ..figures import metadata

        fig = result.plot()
        title = f"grasp, scenario {scenario}: {result.to_dict(trace=False)['parameters']}"
        with replacing(plot) as tmp:
            fig.savefig(tmp, metadata=metadata(plot.suffix.lstrip(".").lower(), title))
        if not as_json:
            typer.echo(f"  plot written to {plot}")
    if animate is not None:
        from ..figures.animation import animate_grasp

        animate_grasp(result, animate, frames=frames)
        if not as_json:
            typer.echo(f"  animation written to {animate}")
