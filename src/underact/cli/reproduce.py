"""``underact reproduce``: the paper's Figures 9-14 and Section 3 claims in one command."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..paper import DEFAULT_OUT
from ._app import Jobs, Mechanics, Quiet, app, check_mechanics, cli_errors, jobs_option, stoppable


@app.command("reproduce", epilog="Examples:\n\n\b\n  underact reproduce --quick -q -o quick-results")
def reproduce_command(
    out: Annotated[Path, typer.Option("--out", "-o", metavar="FOLDER", help="Output folder for figures, report and sweep caches.")] = DEFAULT_OUT,
    quick: Annotated[bool, typer.Option("--quick", help="Coarse grids (x_c step 0.01, every second torque ratio).")] = False,
    quiet: Quiet = False,
    jobs: Jobs = None,
    mechanics: Mechanics = "paper",
) -> None:
    """Reproduce the paper: sweeps, Figures 9-14, a grasp gallery, the claims, report.md/html."""
    from ..io import check_output_folder
    from ..paper.pipeline import reproduce, show_progress
    from ..paper.report import tally

    with cli_errors():
        check_output_folder(out, "--out")
        with stoppable(f"interrupted; the sweeps finished so far are cached in {out}: "
                       "rerun to reuse them"):
            result = reproduce(out, quick=quick, jobs=jobs_option(jobs),
                               progress=show_progress(quiet), mechanics=check_mechanics(mechanics))
    reused = [name for name, hit in result.reused.items() if hit]
    if reused:
        typer.echo(f"reused cached sweeps: {', '.join(reused)}")
    typer.echo(f"{len(result.figures)} figures and the report written to {result.out} "
               f"in {result.seconds:.1f} s")
    typer.echo(f"{tally(result.claims)} (envelope rule); see {result.report_md}")
