"""``underact crosscheck``: the model against the MuJoCo physics engine."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..core.options import CONTACT_LAWS, MECHANICS
from ..design import GraspObject, HandDesign
from ..errors import InvalidParameterError
from ..validation import check
from ._app import app, cli_errors

if TYPE_CHECKING:
    from ..crosscheck import CrosscheckResult

#: Flags of this command where the API's names differ.
FLAGS = {"object_radius": "--radius", "object_offset": "--xc", "torque_ratio": "--torque-ratio",
         "end_factor": "--end-factor", "sample": "--sample", "family": "--family"}


def _names(flag: str, text: str, allowed: tuple[str, ...]) -> tuple[str, ...]:
    """A comma-separated list of names, each one of ``allowed``."""
    names = tuple(dict.fromkeys(m.strip() for m in text.split(",") if m.strip()))
    if not names or any(m not in allowed for m in names):
        raise InvalidParameterError(flag, text, f"a comma-separated list of {', '.join(allowed)}")
    return names


def _count(flag: str, value: int | None) -> int | None:
    if value is not None and value < 1:
        raise InvalidParameterError(flag, value, "an integer >= 1")
    return value


def _writable(out: Path) -> None:
    """Refuse an output file whose directory does not exist or is not writable, before any run."""
    parent = out.expanduser().resolve().parent
    if not parent.is_dir():
        raise InvalidParameterError("--out", str(out), f"a file in an existing directory ({parent} does not exist)")
    if not os.access(parent, os.W_OK):
        raise InvalidParameterError("--out", str(out), f"a file in a writable directory ({parent} is not)")


def _print_sample(result: CrosscheckResult) -> None:
    """Confusion matrices, accuracy, overlap and disagreement classes of a :class:`CrosscheckResult`."""
    from ..crosscheck import FAMILIES, disagreement_class

    n = len(result.rows)
    what = ("the paper's grid" if result.family not in FAMILIES
            else f"family {result.family} ({FAMILIES[result.family].description})")
    regime = ("no-slip pass on (rigid stick)" if result.settings.noslip_iterations
              else "frictionless contacts (the creep's limit)" if result.settings.frictionless
              else "no-slip pass off (creeping friction)")
    typer.echo(f"\n=== contact law {result.contact_law}: MuJoCo {regime}, step {result.settings.timestep:g} s ===")
    typer.echo(f"scenario {result.scenario}: {n} cells of {what}, stratified by the contact engine's outcome, "
               f"friction demand and size (seed {result.seed}); MuJoCo ramp to {result.ramp.end_factor:g} x "
               "the reference progress")
    typer.echo("strata (drawn/grid): " + "; ".join(f"{s.key} {s.drawn}/{s.grid_cells}" for s in result.strata))
    for m in result.mechanics:
        for judgement in ("success", "enveloped"):
            c = result.confusion(m, judgement)
            typer.echo(f"\nmechanics {m}, {judgement}: model (rows) vs MuJoCo (columns)")
            typer.echo(f"{'':>12}{'MuJoCo yes':>12}{'MuJoCo no':>12}")
            typer.echo(f"{'model yes':>12}{c.both:>12}{c.model_only:>12}")
            typer.echo(f"{'model no':>12}{c.engine_only:>12}{c.neither:>12}")
            typer.echo(f"agreement {c.agreement:.1%} ({c.both + c.neither}/{c.total}); "
                       f"weighted to the grid {result.weighted_agreement(m, judgement):.1%}")
        o = result.overlap(m)
        typer.echo(f"success IoU (|both|/|either|): {o.estimate:.3f} weighted to the grid, "
                   f"{o.level:.0%} CI [{o.low:.3f}, {o.high:.3f}] (stratified bootstrap); {o.raw:.3f} on the sample")
        classes = result.disagreement_classes(m)
        typer.echo(f"\ndisagreements on success, mechanics {m}: {sum(classes.values())}")
        for key, count in classes.items():
            typer.echo(f"  {count:>4}  {key}")
        typer.echo(f"{'size':>5}{'x_c/l':>8}{'tau_r/k_r':>10}  {'model':<14}{'MuJoCo':<14}{'links':<12}"
                   f"{'F model':>9}{'F MuJoCo':>10}{'s end':>8}  class")
        for row in result.disagreements(m):
            e, mo = row["engine"], row["model"][m]
            links = ",".join(str(k) for k in e["links"])
            fm = "-" if mo["max_force"] is None else f"{mo['max_force']:.3f}"
            typer.echo(f"{row['size']:>5.2f}{row['offset']:>8.4f}{row['torque_ratio']:>10.2f}  "
                       f"{mo['outcome']:<14}{e['outcome']:<14}{links:<12}{fm:>9}{e['max_force']:>10.3f}"
                       f"{e['end_progress']:>8.3f}  {disagreement_class(mo, e)}")
    if result.step_checked:
        flips = result.step_flips()
        typer.echo(f"\nhalf the time step ({0.5 * result.settings.timestep:g} s): {len(flips)} of {n} cells "
                   "change MuJoCo's success")
        for row in flips:
            typer.echo(f"  {row['size']:.2f} {row['offset']:.4f} {row['torque_ratio']:.2f}: "
                       f"{row['engine']['outcome']} -> {row['engine_half_step']['outcome']}")


@app.command()
def crosscheck(
    radius: Annotated[float, typer.Option("--radius", "-r", metavar="NUMBER", help="Object radius r/l.")] = 0.5,
    xc: Annotated[float, typer.Option("--xc", metavar="NUMBER", help="Object offset x_c/l.")] = 0.1,
    torque_ratio: Annotated[float, typer.Option("--torque-ratio", metavar="NUMBER",
                                                help="Torque ratio tau_r/k_r.")] = 2.0,
    sample: Annotated[int | None, typer.Option(
        "--sample", metavar="N", help="Instead: N stratified cells of the paper's grid (or of --family), "
        "model vs MuJoCo under each --contact-law.")] = None,
    seed: Annotated[int, typer.Option("--seed", metavar="N",
                                      help="Random seed of --sample / --side-contact-survey.")] = 0,
    family: Annotated[str, typer.Option(
        "--family", metavar="NAME", help="Cells of --sample: paper (the paper's grid), palm, ellipse0, ellipse45, "
        "ellipse90, square, asymmetric, three_link.")] = "paper",
    mechanics: Annotated[str, typer.Option(
        "--mechanics", metavar="NAME", help="Mechanics to judge with --sample, comma-separated: contacts, paper "
        "(the chain: the skin law only).")] = "contacts",
    contact_law: Annotated[str, typer.Option(
        "--contact-law", metavar="NAME", help="Laws of --sample, comma-separated: skin (MuJoCo's no-slip pass "
        "on), creep (off).")] = ",".join(CONTACT_LAWS),
    scenario: Annotated[str, typer.Option("--scenario", metavar="NAME",
                                          help="Scenario of --sample: 1, 2 or 2b (1 for a --family).")] = "1",
    end_factor: Annotated[float | None, typer.Option(
        "--end-factor", metavar="NUMBER", help="End of MuJoCo's actuation, times the reference progress (the "
        "chain's distal-contact progress, default 3; a family's: the engine's end, default 1).")] = None,
    mujoco_frictionless: Annotated[bool, typer.Option(
        "--mujoco-frictionless", help="With --contact-law creep: MuJoCo's contacts without friction (the "
        "creep's quasi-static limit) instead of its creeping friction.")] = False,
    timestep: Annotated[float | None, typer.Option(
        "--timestep", metavar="NUMBER", help="MuJoCo's time step [s] of --sample (default 0.001), sampled every "
        "4 ms as at the default.")] = None,
    step_check: Annotated[bool, typer.Option(
        "--step-check", help="Run every cell of --sample again at half the time step; count the flips.")] = False,
    jobs: Annotated[int, typer.Option("--jobs", "-j", metavar="N", help="Processes for the MuJoCo runs.")] = 2,
    out: Annotated[Path | None, typer.Option("--out", metavar="FILE",
                                             help="Save the sample's rows and statistics as JSON.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
    side_contact_survey: Annotated[int | None, typer.Option(
        "--side-contact-survey", metavar="N",
        help="Instead: N side-contact cells of scenario 1 and how they end in MuJoCo.")] = None,
) -> None:
    """Compare the model with a MuJoCo simulation of the same hand.

    Default: the scenario-1 contact events and forces of one grasp. With
    --sample N: the success of N stratified cells, model against MuJoCo's
    first-envelopment rule, under each contact law paired with its MuJoCo
    regime: confusion matrices, accuracy, the overlap (IoU) of the success
    sets with its interval, and the disagreement classes.
    """
    from .. import crosscheck as cc

    results: dict[str, Any] = {}
    with cli_errors(FLAGS):
        _count("--sample", sample)
        _count("--side-contact-survey", side_contact_survey)
        if sample is not None and side_contact_survey is not None:
            raise InvalidParameterError("--side-contact-survey", side_contact_survey, "left out when --sample is given")
        if out is not None:
            if sample is None and side_contact_survey is None:
                raise InvalidParameterError("--out", str(out), "given only with --sample or --side-contact-survey")
            _writable(out)
        if jobs < 1:
            raise InvalidParameterError("--jobs", jobs, "an integer >= 1")
        judged = _names("--mechanics", mechanics, MECHANICS)
        laws = _names("--contact-law", contact_law, CONTACT_LAWS)
        if family != cc.PAPER and family not in cc.FAMILIES:
            raise InvalidParameterError("--family", family, f"one of {', '.join((cc.PAPER, *cc.FAMILIES))}")
        allowed = cc.ENGINE_SCENARIOS if family == cc.PAPER else ("1",)
        if scenario not in allowed:
            raise InvalidParameterError("--scenario", scenario, f"one of {', '.join(allowed)}" if family == cc.PAPER
                                        else f"1 for --family {family}")
        if family != cc.PAPER and judged != ("contacts",):
            raise InvalidParameterError("--mechanics", mechanics, f"contacts for --family {family}")
        if judged == ("paper",) and "creep" in laws and sample is not None:
            raise InvalidParameterError("--mechanics", mechanics, "contacts with --contact-law creep "
                                        "(the paper's chain has the skin law only)")
        if mujoco_frictionless and (laws != ("creep",) or sample is None):
            raise InvalidParameterError("--mujoco-frictionless", True, "given only with --sample and "
                                        "--contact-law creep")
        settings = None
        if mujoco_frictionless or timestep is not None:
            if timestep is not None and (sample is None or not 0 < timestep <= cc.MujocoSettings.timestep):
                raise InvalidParameterError("--timestep", timestep, f"a step in (0, {cc.MujocoSettings.timestep:g}] s, "
                                            "given with --sample")
            settings = cc.MujocoSettings(frictionless=mujoco_frictionless,
                                         timestep=cc.MujocoSettings.timestep if timestep is None else timestep)
        ramp = None
        if end_factor is not None or timestep is not None:
            every = 1 if timestep is None else max(round(4 * cc.MujocoSettings.timestep / timestep), 1)
            ramp = cc.RampSettings(end_factor=end_factor if end_factor is not None else
                                   (3.0 if family == cc.PAPER else 1.0),
                                   sample_every=cc.RampSettings.sample_every if timestep is None else every)
        progress = False if quiet else None
        if sample is None and side_contact_survey is None:
            check("object_radius", radius)
            check("object_offset", xc)
            check("torque_ratio", torque_ratio)
            result_one = cc.compare(HandDesign(torque_ratio=torque_ratio), GraspObject(radius, xc))
        elif side_contact_survey is not None:
            results["skin"] = cc.side_contact_survey(side_contact_survey, seed, ramp=ramp, jobs=jobs,
                                                     progress=progress)
        elif sample is not None:
            for law in laws:
                chosen = tuple(m for m in judged if law == "skin" or m != "paper")
                results[law] = cc.crosscheck_sample(sample, seed, scenario, chosen, contact_law=law, family=family,
                                                    ramp=ramp, settings=settings, jobs=jobs, progress=progress,
                                                    step_check=step_check)
    if results:
        for result in results.values():
            _print_sample(result)
        if out is not None:
            out.write_text(json.dumps({"contact_laws": list(results),
                                       "results": {law: r.to_dict() for law, r in results.items()}}, indent=1))
            typer.echo(f"\nwrote {out}")
        return
    typer.echo(f"scenario 1, r/l = {radius:g}, x_c/l = {xc:g}, tau_r/k_r = {torque_ratio:g}")
    typer.echo(f"{'quantity':<22}{'model':>10}{'MuJoCo':>10}{'rel. diff':>11}")
    for name, m, e, d in result_one.rows():
        typer.echo(f"{name:<22}{m:>10.4f}{e:>10.4f}{d:>10.2%}")
