"""``underact crosscheck``: the model against the MuJoCo physics engine."""

from __future__ import annotations

from typing import Annotated, cast

import typer

from ..design import GraspObject, HandDesign
from ..errors import UnderactError
from ._app import app, fail


@app.command()
def crosscheck(
    radius: Annotated[float, typer.Option("--radius", "-r", help="Object radius r/l.")] = 0.5,
    xc: Annotated[float, typer.Option("--xc", help="Object offset x_c/l.")] = 0.1,
    torque_ratio: Annotated[float, typer.Option("--torque-ratio", help="Torque ratio tau_r/k_r.")] = 2.0,
    side_contact_survey: Annotated[int, typer.Option(
        "--side-contact-survey", help="Instead: run N random side-contact grasps and report how they end.")] = 0,
) -> None:
    """Compare scenario-1 contact events and forces with a MuJoCo simulation of the same hand."""
    from ..crosscheck import compare
    from ..crosscheck import side_contact_survey as survey

    if side_contact_survey > 0:
        rows = survey(side_contact_survey)
        typer.echo(f"{'r/l':>5}{'x_c/l':>8}{'tau_r/k_r':>10}  final contacts  enveloped")
        for row in rows:
            links = ",".join(str(k) for k in cast(tuple[int, ...], row["final_links"]))
            typer.echo(f"{row['r']:>5.1f}{row['x_c']:>8.3f}{row['torque_ratio']:>10.2f}  links {links:<8}  {row['enveloped']}")
        typer.echo(f"enveloped: {sum(bool(r['enveloped']) for r in rows)} of {len(rows)}")
        return

    try:
        result = compare(HandDesign(torque_ratio=torque_ratio), GraspObject(radius, xc))
    except UnderactError as exc:
        fail(str(exc))
        return
    typer.echo(f"scenario 1, r/l = {radius:g}, x_c/l = {xc:g}, tau_r/k_r = {torque_ratio:g}")
    typer.echo(f"{'quantity':<22}{'model':>10}{'MuJoCo':>10}{'rel. diff':>11}")
    for name, m, e, d in result.rows():
        typer.echo(f"{name:<22}{m:>10.4f}{e:>10.4f}{d:>10.2%}")
