"""``underact crosscheck``: the model against the MuJoCo physics engine."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..core.options import MECHANICS, check_option
from ..design import GraspObject, HandDesign
from ..errors import InvalidParameterError, UnderactError
from ._app import app, fail

if TYPE_CHECKING:
    from ..crosscheck import CrosscheckResult


def _mechanics(text: str) -> tuple[str, ...]:
    names = tuple(m.strip() for m in text.split(",") if m.strip())
    if not names:
        raise InvalidParameterError("--mechanics", text, f"a comma-separated list of {', '.join(MECHANICS)}")
    for m in names:
        try:
            check_option("mechanics", m)
        except InvalidParameterError:
            raise InvalidParameterError("--mechanics", text, f"a comma-separated list of {', '.join(MECHANICS)}") from None
    return names


def _print_sample(result: CrosscheckResult) -> None:
    """Confusion matrices, agreement and disagreements of a :class:`CrosscheckResult`."""
    n = len(result.rows)
    typer.echo(f"scenario {result.scenario}: {n} cells of the paper's grid, stratified by the paper chain's outcome "
               f"(seed {result.seed}); MuJoCo ramp to {result.ramp.end_factor:g} x the chain's distal-contact progress")
    typer.echo("strata: " + ", ".join(f"{s.outcome.name.lower()} {s.drawn}/{s.grid_cells}" for s in result.strata))
    for m in result.mechanics:
        for judgement in ("success", "enveloped"):
            c = result.confusion(m, judgement)
            typer.echo(f"\nmechanics {m}, {judgement}: model (rows) vs MuJoCo (columns)")
            typer.echo(f"{'':>12}{'MuJoCo yes':>12}{'MuJoCo no':>12}")
            typer.echo(f"{'model yes':>12}{c.both:>12}{c.model_only:>12}")
            typer.echo(f"{'model no':>12}{c.engine_only:>12}{c.neither:>12}")
            typer.echo(f"agreement {c.agreement:.1%} ({c.both + c.neither}/{c.total}); "
                       f"weighted to the grid {result.weighted_agreement(m, judgement):.1%}")
        short = min(1.1, result.ramp.end_factor)
        c = result.confusion(m, "success", end_factor=short)
        typer.echo(f"success agreement had actuation ended at {short:g} x (about the chain's own end): "
                   f"{c.agreement:.1%}; MuJoCo successes {c.both + c.engine_only}")
        classes = result.disagreement_classes(m)
        typer.echo(f"\ndisagreements on success, mechanics {m}: {sum(classes.values())}")
        for key, count in classes.items():
            typer.echo(f"  {count:>4}  {key}")
        typer.echo(f"{'r/l':>5}{'x_c/l':>8}{'tau_r/k_r':>10}  {'model':<14}{'MuJoCo':<14}{'links':<10}"
                   f"{'F model':>9}{'F MuJoCo':>10}{'s end':>8}")
        for row in result.disagreements(m):
            e, mo = row["engine"], row["model"][m]
            links = ",".join(str(k) for k in e["links"])
            fm = "-" if mo["max_force"] is None else f"{mo['max_force']:.3f}"
            typer.echo(f"{row['radius']:>5.1f}{row['offset']:>8.4f}{row['torque_ratio']:>10.2f}  "
                       f"{mo['outcome']:<14}{e['outcome']:<14}{links:<10}{fm:>9}{e['max_force']:>10.3f}"
                       f"{e['end_progress']:>8.3f}")


@app.command()
def crosscheck(
    radius: Annotated[float, typer.Option("--radius", "-r", help="Object radius r/l.")] = 0.5,
    xc: Annotated[float, typer.Option("--xc", help="Object offset x_c/l.")] = 0.1,
    torque_ratio: Annotated[float, typer.Option("--torque-ratio", help="Torque ratio tau_r/k_r.")] = 2.0,
    sample: Annotated[int, typer.Option(
        "--sample", help="Instead: N cells of the paper's grid, stratified by outcome, model vs MuJoCo.")] = 0,
    seed: Annotated[int, typer.Option("--seed", help="Random seed of --sample / --side-contact-survey.")] = 0,
    mechanics: Annotated[str, typer.Option(
        "--mechanics", help="Mechanics to judge with --sample, comma-separated: paper, contacts.")] = "paper",
    scenario: Annotated[str, typer.Option("--scenario", help="Scenario of --sample: 1, 2 or 2b.")] = "1",
    end_factor: Annotated[float, typer.Option(
        "--end-factor", help="End of actuation, times the chain's distal-contact progress.")] = 3.0,
    jobs: Annotated[int, typer.Option("--jobs", "-j", help="Processes for the MuJoCo runs.")] = 2,
    out: Annotated[Path | None, typer.Option("--out", help="Save the sample's rows as JSON.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
    side_contact_survey: Annotated[int, typer.Option(
        "--side-contact-survey", help="Instead: N side-contact cells of scenario 1 and how they end in MuJoCo.")] = 0,
) -> None:
    """Compare the model with a MuJoCo simulation of the same hand.

    Default: the scenario-1 contact events and forces of one grasp. With
    --sample N: the success of N grid cells, model against MuJoCo's
    first-envelopment rule, as confusion matrices with the disagreements.
    """
    from .. import crosscheck as cc

    try:
        if jobs < 1:
            raise InvalidParameterError("--jobs", jobs, "an integer >= 1")
        if scenario not in cc.ENGINE_SCENARIOS:
            raise InvalidParameterError("--scenario", scenario, f"one of {', '.join(cc.ENGINE_SCENARIOS)}")
        ramp = cc.RampSettings(end_factor=end_factor)
        progress = False if quiet else None
        if sample > 0 or side_contact_survey > 0:
            if side_contact_survey > 0:
                result = cc.side_contact_survey(side_contact_survey, seed, ramp=ramp, jobs=jobs, progress=progress)
            else:
                result = cc.crosscheck_sample(sample, seed, scenario, _mechanics(mechanics), ramp=ramp,
                                              jobs=jobs, progress=progress)
            _print_sample(result)
            if out is not None:
                out.write_text(json.dumps(result.to_dict(), indent=1))
                typer.echo(f"\nwrote {out}")
            return
        result_one = cc.compare(HandDesign(torque_ratio=torque_ratio), GraspObject(radius, xc))
    except NotImplementedError as exc:
        fail(f"--mechanics {mechanics}: {exc}")
        return
    except UnderactError as exc:
        fail(str(exc))
        return
    typer.echo(f"scenario 1, r/l = {radius:g}, x_c/l = {xc:g}, tau_r/k_r = {torque_ratio:g}")
    typer.echo(f"{'quantity':<22}{'model':>10}{'MuJoCo':>10}{'rel. diff':>11}")
    for name, m, e, d in result_one.rows():
        typer.echo(f"{name:<22}{m:>10.4f}{e:>10.4f}{d:>10.2%}")
