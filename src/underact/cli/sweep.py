"""``underact sweep``, ``underact quality`` and ``underact best``.

Grid options take a comma list (``0.1,0.5,0.9``) or a range
``start:stop:step`` (stop included); a single value fixes the parameter.
Defaults are the grids of Dollar & Howe (2011), Section 2.3.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, cast

import numpy as np
import typer
import xarray as xr

from ..core.options import MECHANICS
from ..errors import InvalidParameterError, UnderactError
from ..io import check_output, read_result, write_dataset
from ..parameters import dollar_howe_2011 as dh
from ..quality import RANGE_RULES, RangeRule, best, quality
from ..sweep import BACKENDS, REDUCTIONS, Backend, Reduction, parse_grid, sweep_to_file
from ._app import app, fail, stoppable
from .grasp import parse_pair


def _spec(values: np.ndarray) -> str:
    """Default grid as a ``start:stop:step`` string."""
    step = float(np.round(values[1] - values[0], 10))
    return f"{values[0]:g}:{values[-1]:g}:{step:g}"


DEFAULT_RADII = _spec(dh.RADII)
DEFAULT_TORQUE_RATIOS = _spec(dh.TORQUE_RATIOS)
DEFAULT_TARGETS = _spec(dh.TARGETS)
DEFAULT_SIGMA = ",".join(f"{s:g}" for s in dh.SIGMAS)


def _grid_or_scalar(text: str, flag: str) -> np.ndarray | float:
    values = parse_grid(text, flag)
    return float(values[0]) if values.size == 1 else values


def _choices(text: str) -> str | list[str]:
    """A comma list of names: one name fixes the option, several sweep it."""
    names = text.split(",")
    return names[0] if len(names) == 1 else names


def _number(text: str, flag: str) -> float:
    """One number; parsed here so that bad input gets the one-line error."""
    try:
        value = float(text)
    except ValueError:
        raise InvalidParameterError(flag, text, "a number") from None
    if not np.isfinite(value):
        raise InvalidParameterError(flag, text, "a finite number")
    return value


def _offsets(step_text: str, stop_text: str) -> np.ndarray:
    step, stop = _number(step_text, "--xc-step"), _number(stop_text, "--xc-stop")
    if step <= 0:
        raise InvalidParameterError("--xc-step", step, "> 0, in l")
    if stop < 0:
        raise InvalidParameterError("--xc-stop", stop, ">= 0, in l")
    return dh.offsets(step, stop)


def _jobs(text: str | None) -> int | None:
    if text is None:
        return None
    if not text.isdigit() or int(text) < 1:
        raise InvalidParameterError("--jobs", text, "an integer >= 1")
    return int(text)


#: Command-line flag of each library parameter, for error messages.
FLAGS = {"r": "--radius", "x_c": "--xc-step/--xc-stop", "rest_proximal": "--rest-angles",
         "rest_distal": "--rest-angles", "x_t": "--targets", "path": "file"}
#: Chunked-sweep options that take a number.
CHUNK_HELP = "Most grasps per chunk (a task and a Zarr chunk); default about 1/64 of the grid."


def _count(text: str | None, flag: str) -> int | None:
    if text is None:
        return None
    if not text.isdigit() or int(text) < 1:
        raise InvalidParameterError(flag, text, "an integer >= 1")
    return int(text)


@contextmanager
def _clean_errors() -> Iterator[None]:
    """Turn bad input into a one-line error naming the flag, and exit code 2."""
    try:
        yield
    except InvalidParameterError as exc:
        flag = FLAGS.get(exc.name, exc.name if exc.name.startswith("-") else
                         "--" + exc.name.replace("_", "-"))
        fail(str(InvalidParameterError(flag, exc.value, exc.allowed)))
    except (UnderactError, FileNotFoundError, ImportError) as exc:
        fail(str(exc))


Out = Annotated[Path, typer.Option("--out", "-o", help="Output file, .nc or .zarr.")]


@app.command("sweep")
def sweep_command(
    out: Out,
    scenario: Annotated[str, typer.Option(help="Scenario(s): 1, 1a, 2, 2b, or a comma list.")] = "1",
    radius: Annotated[str, typer.Option(help="Object radii r/l, in l.")] = DEFAULT_RADII,
    xc_step: Annotated[str, typer.Option(help="Step of the offsets x_c/l from 0, in l.")] = f"{dh.XC_STEP:g}",
    xc_stop: Annotated[str, typer.Option(help="Largest offset x_c/l, in l.")] = f"{dh.XC_STOP:g}",
    torque_ratio: Annotated[str, typer.Option(help="Torque ratios tau_r/k_r [-].")] = DEFAULT_TORQUE_RATIOS,
    travel: Annotated[str, typer.Option(help="Forward travel y/l after contact (scenario 1a), in l.")] = "0",
    rest_angles: Annotated[str, typer.Option(help="Rest angles PROXIMAL,DISTAL, in degrees.")] = "25,45",
    stiffness_ratio: Annotated[str, typer.Option(help="Stiffness ratio k_r = k2/k1 [-].")] = "1",
    friction: Annotated[str, typer.Option(help="Coefficient of friction mu [-].")] = "2",
    skin_stiffness: Annotated[str, typer.Option(help="Skin stiffness k_s, in k1/l^2.")] = "1000",
    force_limit: Annotated[str, typer.Option(help="Limit on F_Ru l/k1, in k1/l.")] = "1",
    side_contact: Annotated[str, typer.Option(help="Link 4 side contact before link 3: fail, wrap or both.")] = "fail",
    distal_force: Annotated[str, typer.Option(help="Two-link distal force: derived, paper or both.")] = "derived",
    mechanics: Annotated[str, typer.Option(help=f"Mechanics: {', '.join(MECHANICS)}, or a comma list.")] = MECHANICS[0],
    jobs: Annotated[str | None, typer.Option(help="Worker processes (default: all cores).")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
    backend: Annotated[str, typer.Option(help=f"One of {', '.join(BACKENDS)}.")] = "process",
    dask_address: Annotated[str | None, typer.Option(help="Dask scheduler address (with --backend dask).")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Complete the partial store of an interrupted run of the same sweep.")] = False,
    reduce: Annotated[str | None, typer.Option(help=f"Keep only a reduction per design and size: {', '.join(REDUCTIONS)}.")] = None,
    sigma: Annotated[str, typer.Option(help="With --reduce quality: sigma/l of the object position, in l.")] = DEFAULT_SIGMA,
    targets: Annotated[str, typer.Option(help="With --reduce quality: target positions x_t/l, in l.")] = DEFAULT_TARGETS,
    range_rule: Annotated[str, typer.Option(help=f"With --reduce quality: grasps inside the range, {' or '.join(RANGE_RULES)}.")] = "envelope",
    chunk_size: Annotated[str | None, typer.Option(help=CHUNK_HELP)] = None,
) -> None:
    """Simulate the grasp over a grid of object sizes, offsets and torque ratios.

    Chunks are written as they finish; an interrupted sweep is completed by
    the same command with --resume.
    """
    with _clean_errors():
        check_output(out, "--out")
        proximal, distal = parse_pair(rest_angles, "--rest-angles")
        reduction = Reduction(tuple(parse_grid(sigma, "--sigma")),
                              tuple(parse_grid(targets, "--targets")), range_rule)
        with stoppable():
            summary = sweep_to_file(
                out, _grid_or_scalar(radius, "--radius"), _offsets(xc_step, xc_stop),
                _grid_or_scalar(torque_ratio, "--torque-ratio"),
                scenario=_choices(scenario), mechanics=_choices(mechanics),
                side_contact=_choices(side_contact), distal_force=_choices(distal_force),
                travel=_grid_or_scalar(travel, "--travel"), rest_proximal=proximal,
                rest_distal=distal,
                stiffness_ratio=_grid_or_scalar(stiffness_ratio, "--stiffness-ratio"),
                friction=_grid_or_scalar(friction, "--friction"),
                skin_stiffness=_grid_or_scalar(skin_stiffness, "--skin-stiffness"),
                force_limit=_grid_or_scalar(force_limit, "--force-limit"),
                jobs=_jobs(jobs), progress=False if quiet else None, backend=cast(Backend, backend),
                dask_address=dask_address, resume=resume, reduce=reduce,
                reduction=reduction if reduce else None, chunk_size=_count(chunk_size, "--chunk-size"),
            )
    resumed = summary.chunks - summary.computed
    note = f" ({resumed} of {summary.chunks} chunks kept from before)" if resume else ""
    kept = " (quality measures only)" if summary.reduced else ""
    typer.echo(f"wrote {out}{kept}: {summary.grasps:,} grasps in {summary.seconds:.2f} s{note}")


def _quality(path: Path, sigma: str, targets: str, range_rule: str) -> xr.Dataset:
    ds = read_result(path)
    if "Q" in ds:
        return ds
    return quality(ds, sigma=parse_grid(sigma, "--sigma"), x_t=parse_grid(targets, "--targets"),
                   range_rule=cast(RangeRule, range_rule))


Sigma = Annotated[str, typer.Option(help="Standard deviations sigma/l of the object position, in l.")]
Targets = Annotated[str, typer.Option(help="Target positions x_t/l, in l.")]
Rule = Annotated[str, typer.Option(help=f"Grasps inside the range: {' or '.join(RANGE_RULES)}.")]
SweepFile = Annotated[Path, typer.Argument(help="A sweep file (.nc or .zarr).")]


@app.command("quality")
def quality_command(
    sweep_file: SweepFile,
    out: Out,
    sigma: Sigma = DEFAULT_SIGMA,
    targets: Targets = DEFAULT_TARGETS,
    range_rule: Rule = "envelope",
) -> None:
    """Compute the quality measures Q_FRu, Q_xcmax and Q of a sweep (Section 3.1.1)."""
    with _clean_errors():
        check_output(out, "--out")
        write_dataset(_quality(sweep_file, sigma, targets, range_rule), out)
    typer.echo(f"wrote {out}")


@app.command("best")
def best_command(
    sweep_file: Annotated[Path, typer.Argument(help="A sweep or quality file (.nc or .zarr).")],
    sigma: Annotated[str, typer.Option(help="Standard deviation sigma/l, in l.")] = f"{dh.SIGMAS[0]:g}",
    targets: Targets = DEFAULT_TARGETS,
    range_rule: Rule = "envelope",
) -> None:
    """Print the recommended torque ratio and target per object size."""
    with _clean_errors():
        value = _number(sigma, "--sigma")
        recommendation = best(_quality(sweep_file, sigma, targets, range_rule), value)
    typer.echo(str(recommendation))
