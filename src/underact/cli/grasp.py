"""``underact grasp``: simulate one grasp and print, save or draw it.

The paper's hand on a circle by default (:func:`underact.simulate.simulate`);
any hand on any object (:func:`underact.hands.grasp`, the contact engine)
when an option of :mod:`underact.cli._hand` is given (``--object``,
``--palm-width``, ``--link-lengths``, ``--stiffnesses``, ``--torque-ratios``,
finger 2's ``--rest-angles2``... or three rest angles).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, get_args

import typer

from ..core.options import DEFAULT_MECHANICS
from ..design import GraspObject, Hand, HandDesign
from ..errors import InvalidParameterError
from ..parameters import dollar_howe_2011 as paper
from ..simulate import GraspResult, simulate
from ..units import HandHardware
from ..validation import check, parse_rest_angles
from . import _hand
from ._app import (
    ContactLaw,
    DistalForce,
    Mechanics,
    Scenario,
    SideContact,
    app,
    check_contact_law,
    check_mechanics,
    cli_errors,
    number,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..hands import HandGrasp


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
        contact_line(result.mechanics, result.contact_law, result.friction_demand, h.friction),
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


def contact_line(mechanics: str, contact_law: str, demand: float | None, friction: float) -> str:
    """The summary line of what a grasp's forces rest on: contact law and friction demand."""
    if mechanics == "paper":
        return "  contact law  skin (the paper's chain; friction demand not computed)"
    if contact_law == "creep":
        return "  contact law  creep (no tangential force: the grasp needs no friction)"
    if demand is None or not math.isfinite(demand):
        return "  contact law  skin (no contact force simulated)"
    slid = demand >= friction * (1 - 1e-12)
    what = (f"a contact slid at mu = {friction:g}: the path depends on the friction" if slid else
            f"the same grasp for any mu >= {demand:.3g}")
    return f"  contact law  skin; friction demand |F_T|/F_N = {demand:.3g} ({what})"


def check_outputs(out: Path | None, plot: Path | None, animate: Path | None, frames: int) -> None:
    """Refuse ``--out``/``--plot``/``--animate`` files that cannot be written, before any work."""
    if plot is not None and plot.suffix.lower() not in (".png", ".svg"):
        raise InvalidParameterError("plot", str(plot), "a file name ending in .png or .svg")
    if out is None and plot is None and animate is None:
        return
    from ..io import check_output  # xarray's import, paid only by a grasp that writes a file

    for name, path in (("out", out), ("plot", plot), ("animate", animate)):
        if path is not None:
            check_output(path, name, ())
    if animate is not None:
        from ..figures.animation import check_animation_file

        check_animation_file(animate, frames)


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


#: Options of any hand and object, by parameter name: giving any runs :func:`underact.hands.grasp`.
HAND_OPTIONS = ("object_", "palm_width", "link_lengths", "stiffnesses", "torque_ratios",
                "rest_angles2", "link_lengths2", "stiffnesses2", "torque_ratios2")
#: The flags of :data:`HAND_OPTIONS` (for the messages that name them).
HAND_FLAGS = ("--object", "--palm-width", "--link-lengths", "--stiffnesses", "--torque-ratios",
              "--rest-angles2", "--link-lengths2", "--stiffnesses2", "--torque-ratios2")


def _values(values: tuple[float, ...], unit: str = "") -> str:
    return "/".join(f"{v:g}" for v in values) + unit


def hand_summary(result: HandGrasp, hardware: HandHardware | None = None, travel: float = 0.0) -> str:
    """A readable multi-line summary of a grasp of any hand (forces also in newtons with ``hardware``)."""
    h = result.hand
    simulated = math.isfinite(result.max_force)
    force = f"{result.max_force:.4g}" if simulated else "not simulated"
    mirror = "mirror images" if h.symmetric_hand else "two different fingers"
    lines = [
        f"underact {_version()} - scenario {result.scenario} grasp of any hand (units: l, k1, k1/l)",
        f"  object       {result.shape.label}, x_c/l = {result.offset:g}"
        + (f", travel y/l = {travel:g}" if result.scenario == "1a" else ""),
        f"  hand         {h.links} links per finger, palm width {h.palm_width:g} l, {mirror}"
        + (" (the paper's hand)" if h == Hand() else "")
        + f"; k_s = {h.skin_stiffness:g}, mu = {h.friction:g}",
    ]
    for k, f in enumerate(h.fingers if not h.symmetric_hand else h.fingers[:1]):
        name = f"finger {k + 1}" if not h.symmetric_hand else "each finger"
        lines.append(f"    {name:<12} rest angles {_values(f.rest_angles, ' deg')}, "
                     f"links {_values(f.link_lengths)} l, stiffnesses {_values(f.stiffnesses)} k1, "
                     f"tau_r/k_r {_values(f.torque_ratios)}")
    if math.isfinite(result.contact_height):
        touched = "the palm" if not result.rows.size else f"finger {result.first_finger + 1}"
        lines.append(f"  first contact {touched}, object at height y_c/l = {result.contact_height:.4g}")
    else:
        lines.append("  first contact none (the object misses the hand)")
    demand = result.friction_demand if math.isfinite(result.friction_demand) else None
    lines += [
        f"  outcome      {result.outcome.name.lower()} ({'success' if result.success else 'failure'})",
        f"  max F_Ru l/k1 {force} (limit {h.force_limit:g})",
        contact_line("contacts", result.contact_law, demand, h.friction),
    ]
    if hardware is not None and simulated:
        lines.append(
            f"  in hardware  l = {hardware.link_length * 1e3:g} mm, k1 = {hardware.proximal_stiffness:g} N m/rad: "
            f"x_c = {hardware.to_metres(result.offset) * 1e3:.4g} mm, "
            f"max F_Ru = {hardware.to_newtons(result.max_force):.4g} N "
            f"(limit {hardware.to_newtons(h.force_limit):.4g} N)")
    contacts = ", ".join(f"finger {f} link {j}" for f, j in result.final_contacts) or "none"
    lines.append(f"  final contacts {contacts}")
    if result.events:
        lines.append("  events (tau/k1):")
        lines += [f"    {p:8.4f}  {name}" for p, name in result.events]
    return "\n".join(lines)


def _version() -> str:
    from .. import __version__

    return __version__


def _law(mechanics: str, contact_law: str) -> str:
    """``--contact-law``, which the paper's chain takes at its default only."""
    check_contact_law(contact_law)
    if mechanics == "paper" and contact_law != "skin":
        raise InvalidParameterError("--contact-law", contact_law,
                                    "skin with --mechanics paper (the chain is built on the elastic skin)")
    return contact_law


def _given(ctx: typer.Context, name: str) -> bool:
    """Whether option ``name`` was given on the command line (not left at its default)."""
    source = ctx.get_parameter_source(name)
    return source is not None and source.name in ("COMMANDLINE", "ENVIRONMENT", "PROMPT")


def _refuse_both(ctx: typer.Context, name: str, flag: str, value: str, other: str, why: str) -> None:
    if _given(ctx, name):
        raise InvalidParameterError(flag, value, f"left out with {other} ({why})")


@app.command(epilog="Examples:\n\n\b\n  underact grasp -r 0.5 --xc 0.1 --torque-ratio 1.5\n"
                    "  underact grasp -r 0.7 --scenario 2 --json\n"
                    "  underact grasp -r 0.5 --xc 0.1 --link-length 0.075 --proximal-stiffness 0.1\n"
                    "  underact grasp --object ellipse:0.6,0.35,20 --palm-width 0.3 --xc 0.1\n"
                    "  underact grasp --rest-angles 25,30,30 --link-lengths 0.7,0.7,0.6 --object polygon:6,0.5\n"
                    "  underact grasp -r 0.45 --xc -0.25 --rest-angles2 35,40 --link-lengths2 1.2,0.9")
def grasp(
    ctx: typer.Context,
    radius: Annotated[str, number("object_radius")] = "0.5",
    xc: Annotated[str, typer.Option("--xc", metavar="NUMBER",
                                    help="Object offset from the centerline x_c/l [l]; the object "
                                         "must touch the hand.")] = "0",
    torque_ratio: Annotated[str, number("torque_ratio")] = "1",
    scenario: Scenario = "1",
    mechanics: Mechanics = DEFAULT_MECHANICS,
    contact_law: ContactLaw = "skin",
    travel: Annotated[str, number("travel")] = "0",
    rest_angles: _hand.RestAngles = _hand.REST_ANGLES,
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
    object_: Annotated[str | None, get_args(_hand.ObjectOption)[1]] = None,
    palm_width: Annotated[str | None, get_args(_hand.PalmWidth)[1]] = None,
    link_lengths: Annotated[str | None, get_args(_hand.LinkLengths)[1]] = None,
    stiffnesses: Annotated[str | None, get_args(_hand.Stiffnesses)[1]] = None,
    torque_ratios: Annotated[str | None, get_args(_hand.TorqueRatios)[1]] = None,
    rest_angles2: _hand.RestAngles2 = None,
    link_lengths2: _hand.LinkLengths2 = None,
    stiffnesses2: _hand.Stiffnesses2 = None,
    torque_ratios2: _hand.TorqueRatios2 = None,
) -> None:
    """Simulate one quasi-static grasp (Dollar & Howe 2011, Section 2): the paper's hand on a
    circle, or any hand on any object with --object, --palm-width, --link-lengths,
    --stiffnesses, --torque-ratios, finger 2's --rest-angles2... or three rest angles (the
    contact engine)."""
    options = locals()
    if any(options[name] is not None for name in HAND_OPTIONS) or len(rest_angles.split(",")) == 3:
        _grasp_any_hand(ctx, options)
        return
    with cli_errors():
        hand = HandDesign(
            rest_angles=parse_rest_angles(rest_angles), torque_ratio=check("torque_ratio", torque_ratio),
            stiffness_ratio=check("stiffness_ratio", stiffness_ratio),
            skin_stiffness=check("skin_stiffness", skin_stiffness),
            friction=check("friction", friction), force_limit=check("force_limit", force_limit),
        )
        obj = GraspObject(check("object_radius", radius), check("object_offset", xc))
        hardware = hardware_of(hand, link_length, proximal_stiffness)
        check_outputs(out, plot, animate, frames)
        result = simulate(hand, obj, scenario=scenario, travel=check("travel", travel),
                          side_contact=side_contact, distal_force=distal_force,
                          mechanics=check_mechanics(mechanics),
                          contact_law=_law(mechanics, contact_law))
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
        _write_json(result.to_dict(), out)
    if plot is not None:
        _write_plot(result.plot(), plot,
                    f"grasp, scenario {scenario}: {result.to_dict(trace=False)['parameters']}")
        if not as_json:
            typer.echo(f"  plot written to {plot}")
    if animate is not None:
        from ..figures.animation import animate_grasp

        animate_grasp(result, animate, frames=frames)
        if not as_json:
            typer.echo(f"  animation written to {animate}")


def _write_json(record: dict[str, Any], out: Path) -> None:
    """Write ``record`` as JSON to ``out`` (the file replaced whole or not at all)."""
    from ..io import write_text  # xarray's import, paid only by a grasp that writes a file

    write_text(json.dumps(record, indent=1, allow_nan=False), out)


def _write_plot(fig: Figure, plot: Path, title: str) -> None:
    """Save ``fig`` to ``plot`` with ``title`` in the file's metadata."""
    from ..figures import metadata
    from ..io import replacing

    with replacing(plot) as tmp:
        fig.savefig(tmp, metadata=metadata(plot.suffix.lstrip(".").lower(), title))


def _grasp_any_hand(ctx: typer.Context, o: dict[str, Any]) -> None:
    """``underact grasp`` for any hand (:func:`underact.hands.grasp`) from its options ``o``."""
    from ..hands import grasp as hand_grasp
    from ..objects import Circle

    flags = {**_hand.FLAGS, "x_c": "--xc", "object_offset": "--xc", "offset": "--xc"}
    if o["object_"] is None:
        flags.update(object_radius="--radius", radius="--radius")
    out, plot, animate = o["out"], o["plot"], o["animate"]
    with cli_errors(flags):
        if o["mechanics"] != "contacts":
            check_mechanics(o["mechanics"])
            given = [f for n, f in zip(HAND_OPTIONS, HAND_FLAGS, strict=True) if o[n] is not None]
            raise InvalidParameterError(
                "--mechanics", o["mechanics"],
                f"contacts with {', '.join(given) or 'three rest angles'} (the paper's chain "
                "grasps a circle with the paper's hand only)")
        for name, flag in (("side_contact", "--side-contact"), ("distal_force", "--distal-force")):
            if _given(ctx, name) and o[name] != {"side_contact": "fail", "distal_force": "derived"}[name]:
                raise InvalidParameterError(flag, o[name], "left at its default with the contact engine "
                                            "(a rule of the paper's chain)")
        if o["object_"] is not None:
            _refuse_both(ctx, "radius", "--radius", o["radius"], "--object", "the object is --object's")
        if o["torque_ratios"] is not None:
            _refuse_both(ctx, "torque_ratio", "--torque-ratio", o["torque_ratio"], "--torque-ratios",
                         "which sets each distal joint's ratio")
        if o["stiffnesses"] is not None:
            _refuse_both(ctx, "stiffness_ratio", "--stiffness-ratio", o["stiffness_ratio"],
                         "--stiffnesses", "which sets each joint's stiffness")
        scenario = o["scenario"]
        travel = check("travel", o["travel"])
        offset = check("object_offset", o["xc"])
        hand = _hand.build_hand(
            o["rest_angles"], o["link_lengths"], o["stiffnesses"], o["torque_ratios"],
            o["palm_width"], second={k: o[k + "2"] for k in _hand.FINGER_KEYS},
            torque_ratio=check("torque_ratio", o["torque_ratio"]),
            stiffness_ratio=check("stiffness_ratio", o["stiffness_ratio"]),
            skin_stiffness=check("skin_stiffness", o["skin_stiffness"]),
            friction=check("friction", o["friction"]), force_limit=check("force_limit", o["force_limit"]))
        shape = (_hand.build_object(o["object_"]) if o["object_"] is not None
                 else Circle(check("object_radius", o["radius"])))
        hardware = hardware_of(HandDesign(stiffness_ratio=check("stiffness_ratio", o["stiffness_ratio"]),
                                          skin_stiffness=hand.skin_stiffness),
                               o["link_length"], o["proximal_stiffness"])
        check_outputs(out, plot, animate, o["frames"])
        result = hand_grasp(hand, shape, offset, scenario, travel=travel,
                            contact_law=_law("contacts", o["contact_law"]))
    record = {**result.to_dict(), "travel": travel, "mechanics": "contacts", "success": result.success}
    if hardware is not None and record["max_unbalanced_force"] is not None:
        record["hardware"] = {"link_length_m": hardware.link_length,
                              "proximal_stiffness_Nm_per_rad": hardware.proximal_stiffness,
                              "max_force_N": hardware.to_newtons(result.max_force)}
    if o["as_json"]:
        typer.echo(json.dumps({k: v for k, v in record.items() if k != "trace"}, indent=2, allow_nan=False))
    else:
        typer.echo(hand_summary(result, hardware, travel))
    if out is not None:
        _write_json(record, out)
    if plot is not None:
        parameters = {k: v for k, v in record.items() if k not in ("trace", "events")}
        _write_plot(result.plot(), plot, f"grasp of any hand: {json.dumps(parameters)}")
        if not o["as_json"]:
            typer.echo(f"  plot written to {plot}")
    if animate is not None:
        from ..figures.animation import animate_grasp

        animate_grasp(result, animate, frames=o["frames"])
        if not o["as_json"]:
            typer.echo(f"  animation written to {animate}")
