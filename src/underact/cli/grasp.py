"""``underact grasp``: simulate one grasp and print, save or draw it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from ..core.options import SCENARIOS
from ..design import GraspObject, HandDesign
from ..errors import InvalidParameterError, UnderactError
from ..io import replacing, write_text
from ..parameters import dollar_howe_2011 as paper
from ..simulate import GraspResult, simulate
from ..units import HandHardware
from ._app import app, fail


def parse_pair(text: str, name: str) -> tuple[float, float]:
    """Parse ``"25,45"`` into two floats, or raise :class:`InvalidParameterError`."""
    parts = [p.strip() for p in text.split(",")]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise InvalidParameterError(name, text, "two comma-separated numbers, e.g. 25,45") from None
    if len(values) != 2:
        raise InvalidParameterError(name, text, "two comma-separated numbers, e.g. 25,45")
    return values  # type: ignore[return-value]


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


@app.command()
def grasp(
    radius: Annotated[float, typer.Option("--radius", "-r", help="Object radius r/l.")] = 0.5,
    xc: Annotated[float, typer.Option("--xc", help="Object offset from the centerline x_c/l.")] = 0.0,
    torque_ratio: Annotated[float, typer.Option("--torque-ratio", help="Torque ratio tau_r/k_r.")] = 1.0,
    scenario: Annotated[str, typer.Option("--scenario", help=f"Grasp scenario: {', '.join(SCENARIOS)}.")] = "1",
    travel: Annotated[float, typer.Option("--travel", help="Forward travel y/l after contact (scenario 1a).")] = 0.0,
    rest_angles: Annotated[str, typer.Option("--rest-angles", help="Rest angles phi1,phi2 in degrees.")] = "25,45",
    stiffness_ratio: Annotated[float, typer.Option("--stiffness-ratio", help="k_r = k2/k1.")] = paper.STIFFNESS_RATIO,
    friction: Annotated[float, typer.Option("--friction", help="Coefficient of friction mu.")] = paper.FRICTION,
    skin_stiffness: Annotated[float, typer.Option("--skin-stiffness", help="Skin stiffness k_s [k1/l^2].")] = paper.SKIN_STIFFNESS,
    force_limit: Annotated[float, typer.Option("--force-limit", help="Limit on F_Ru l/k1.")] = paper.FORCE_LIMIT,
    side_contact: Annotated[str, typer.Option("--side-contact", help="Link 4 side contact before link 3: fail or wrap.")] = "fail",
    distal_force: Annotated[str, typer.Option("--distal-force", help="Two-link distal force: derived or paper.")] = "derived",
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Write the result (with trace) to a JSON file.")] = None,
    plot: Annotated[Path | None, typer.Option("--plot", help="Draw the grasp and its force history (PNG/SVG).")] = None,
    link_length: Annotated[float | None, typer.Option("--link-length", help="Link length l [m], to report in SI units.")] = None,
    proximal_stiffness: Annotated[float | None, typer.Option("--proximal-stiffness", help="k1 [N m/rad], with --link-length.")] = None,
) -> None:
    """Simulate one quasi-static grasp of a circular object (Dollar & Howe 2011, Section 2)."""
    try:
        hand = HandDesign(
            rest_angles=parse_pair(rest_angles, "--rest-angles"), torque_ratio=torque_ratio,
            stiffness_ratio=stiffness_ratio, skin_stiffness=skin_stiffness, friction=friction,
            force_limit=force_limit,
        )
        result = simulate(hand, GraspObject(radius, xc), scenario=scenario, travel=travel,
                          side_contact=side_contact, distal_force=distal_force)
        hardware = None
        if link_length is not None or proximal_stiffness is not None:
            hardware = HandHardware(link_length=link_length or 0.075,
                                    proximal_stiffness=proximal_stiffness or 0.1)
    except UnderactError as exc:
        fail(str(exc))
        return
    if as_json:
        data = result.to_dict(trace=False)
        if hardware is not None and result.max_force is not None:
            data["hardware"] = {"link_length_m": hardware.link_length,
                                "proximal_stiffness_Nm_per_rad": hardware.proximal_stiffness,
                                "max_force_N": hardware.to_newtons(result.max_force)}
        typer.echo(json.dumps(data, indent=2))
    else:
        typer.echo(summary(result, hardware))
    if out is not None:
        write_text(json.dumps(result.to_dict(), indent=1), out)
    if plot is not None:
        from ..figures import metadata

        fig = result.plot()
        title = f"grasp, scenario {scenario}: {result.to_dict(trace=False)['parameters']}"
        with replacing(plot) as tmp:
            fig.savefig(tmp, metadata=metadata(plot.suffix.lstrip(".").lower(), title))
        if not as_json:
            typer.echo(f"  plot written to {plot}")
