"""``underact reproduce``: the paper's Figures 9-14 and Section 3 claims in one command."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..paper.pipeline import DEFAULT_OUT, reproduce, show_progress
from ._app import app, fail, stoppable


@app.command("reproduce")
def reproduce_command(
    out: Annotated[Path, typer.Option("--out", help="Output folder for figures, report and sweep caches.")] = DEFAULT_OUT,
    quick: Annotated[bool, typer.Option("--quick", help="Coarse grids (x_c step 0.01, every second torque ratio).")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bars.")] = False,
    jobs: Annotated[int | None, typer.Option("--jobs", help="Worker processes for the sweeps (default: all cores).")] = None,
) -> None:
    """Run the sweeps, draw Figs. 9-14 and a grasp gallery, check the claims, write report.md/html."""
    if jobs is not None and jobs < 1:
        fail(f"--jobs = {jobs} is invalid: must be an integer >= 1")
    with stoppable(f"interrupted; the sweeps finished so far are cached in {out}: "
                   "rerun to reuse them"):
        result = reproduce(out, quick=quick, jobs=jobs, progress=show_progress(quiet))
    held = sum(c.holds for c in result.claims)
    reused = [name for name, hit in result.reused.items() if hit]
    if reused:
        typer.echo(f"reused cached sweeps: {', '.join(reused)}")
    typer.echo(f"{len(result.figures)} figures and the report written to {result.out} "
               f"in {result.seconds:.1f} s")
    typer.echo(f"claims: {held} of {len(result.claims)} hold (envelope rule); see {result.report_md}")
