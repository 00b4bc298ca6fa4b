"""``underact sweep``, ``underact quality`` and ``underact best``.

Grid options take a comma list (``0.1,0.5,0.9``) or a range
``start:stop:step`` (stop included); a single value fixes the parameter.
Defaults are the grids of Dollar & Howe (2011), Section 2.3.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, cast

import numpy as np
import typer
import xarray as xr

from ..core.options import DEFAULT_MECHANICS, OPTIONS, SCENARIOS
from ..errors import InvalidParameterError, ResultFileError
from ..io import check_output, read_result, write_dataset
from ..parameters import dollar_howe_2011 as dh
from ..quality import RANGE_RULES, RangeRule, best, quality, robust
from ..sweep import BACKENDS, CHOICES, REDUCTIONS, REQUIRED, Backend, Reduction, sweep_to_file
from ..validation import (
    LIMITS,
    PARAMETERS,
    check,
    check_points,
    grid_points,
    parse_grid,
    parse_rest_angles,
)
from ._app import (
    DistalForce,
    Jobs,
    Out,
    Quiet,
    RestAngles,
    SideContact,
    app,
    check_contact_law,
    cli_errors,
    jobs_option,
    number,
    stoppable,
)
from ._hand import REST_ANGLES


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


def _choices(text: str, option: str) -> str | list[str]:
    """A comma list of names of model option ``option`` (:data:`underact.core.options.OPTIONS`),
    each checked: one name fixes the option, several sweep it."""
    names = text.split(",")
    for name in names:
        if name not in OPTIONS[option]:
            raise InvalidParameterError(f"--{option.replace('_', '-')}", text,
                                        f"one of {', '.join(OPTIONS[option])}, or a comma list of them")
    return names[0] if len(names) == 1 else names


def _offsets(step_text: str, stop_text: str) -> np.ndarray:
    """The offsets ``0, step, ... stop`` [l], checked before they are allocated."""
    step = check("object_offset", step_text, as_name="--xc-step")
    stop = check("object_offset", stop_text, as_name="--xc-stop")
    if step <= 0:
        raise InvalidParameterError("--xc-step", step_text, "> 0, in l")
    if stop < 0:
        raise InvalidParameterError("--xc-stop", stop_text, ">= 0, in l")
    check_points(grid_points(0.0, stop, step), "--xc-step", step_text)
    return dh.offsets(step, stop)


def _count(text: str | None, flag: str) -> int | None:
    if text is None:
        return None
    if not text.isdigit() or int(text) < 1:
        raise InvalidParameterError(flag, text, "an integer >= 1")
    return int(text)


#: Flags of the sweep API's parameter names in ``underact sweep``.
SWEEP_FLAGS = {"object_offset": "--xc-step/--xc-stop", "dask_address": "--dask-address"}


@app.command("sweep", epilog="Examples:\n\n\b\n"
                             "  underact sweep -r 0.3,0.9 --torque-ratio 0.5:2:0.5 --xc-step 0.05 -q -o small.nc\n"
                             "  underact sweep -r 0.5 --scenario 1,2 --xc-step 0.01 -q -o two.zarr")
def sweep_command(
    out: Out,
    scenario: Annotated[str, typer.Option(metavar="NAMES", help=f"Scenario(s) (Section 2.2): {', '.join(SCENARIOS)}, or a comma list.")] = "1",
    mechanics: Annotated[str, typer.Option(
        metavar="NAMES", help=f"Grasp mechanics: {', '.join(OPTIONS['mechanics'])}, or a comma list.")] = DEFAULT_MECHANICS,
    contact_law: Annotated[str, typer.Option(
        "--contact-law", metavar="NAMES",
        help="Contact law(s) of the contact engine: skin, creep, or the list skin,creep (what "
             "--contact-law robust of quality and best reads).")] = "skin",
    radius: Annotated[str, number("object_radius", "GRID")] = DEFAULT_RADII,
    xc_step: Annotated[str, typer.Option(metavar="NUMBER", help="Step of the offsets x_c/l from 0 [l].")] = f"{dh.XC_STEP:g}",
    xc_stop: Annotated[str, typer.Option(metavar="NUMBER", help="Largest offset x_c/l [l].")] = f"{dh.XC_STOP:g}",
    torque_ratio: Annotated[str, number("torque_ratio", "GRID")] = DEFAULT_TORQUE_RATIOS,
    travel: Annotated[str, number("travel", "GRID")] = "0",
    rest_angles: RestAngles = REST_ANGLES,
    stiffness_ratio: Annotated[str, number("stiffness_ratio", "GRID")] = f"{dh.STIFFNESS_RATIO:g}",
    friction: Annotated[str, number("friction", "GRID")] = f"{dh.FRICTION:g}",
    skin_stiffness: Annotated[str, number("skin_stiffness", "GRID")] = f"{dh.SKIN_STIFFNESS:g}",
    force_limit: Annotated[str, number("force_limit", "GRID")] = f"{dh.FORCE_LIMIT:g}",
    side_contact: SideContact = "fail",
    distal_force: DistalForce = "derived",
    jobs: Jobs = None,
    quiet: Quiet = False,
    backend: Annotated[str, typer.Option(metavar="NAME", help=f"One of {', '.join(BACKENDS)}.")] = "process",
    dask_address: Annotated[str | None, typer.Option(metavar="ADDRESS",
        help="Dask scheduler address, with --backend dask (its workers replace --jobs).")] = None,
    resume: Annotated[bool, typer.Option(
        "--resume", help="Complete the partial store of an interrupted run of the same sweep.")] = False,
    reduce: Annotated[str | None, typer.Option(
        metavar="NAME", help=f"Keep only a reduction per design and size: {', '.join(REDUCTIONS)}.")] = None,
    sigma: Annotated[str, typer.Option(metavar="GRID", help="With --reduce quality: sigma/l of the "
                                                            "object position [l].")] = DEFAULT_SIGMA,
    targets: Annotated[str, typer.Option(metavar="GRID", help="With --reduce quality: target positions "
                                                              "x_t/l [l].")] = DEFAULT_TARGETS,
    range_rule: Annotated[str, typer.Option(metavar="RULE", help="With --reduce quality: grasps inside "
                                                                 f"the range, {' or '.join(RANGE_RULES)}.")] = "envelope",
    chunk_size: Annotated[str | None, typer.Option(
        metavar="N", help="Most grasps per chunk (a task and a Zarr chunk); default about 1/64 of the grid.")] = None,
) -> None:
    """Simulate the grasp over a grid of object sizes, offsets and torque ratios.

    Grid options take one value, a comma list (0.1,0.5,0.9) or a range
    start:stop:step (stop included). Model options (--scenario, --mechanics,
    --side-contact, --distal-force) take a name or a comma list to sweep them.
    Chunks are written as they finish; an interrupted sweep is completed by
    the same command with --resume.
    """
    options = locals()
    with cli_errors(SWEEP_FLAGS):
        if dask_address is not None and backend != "dask":
            raise InvalidParameterError("--dask-address", dask_address,
                                        "given only with --backend dask (the address of a Dask "
                                        "scheduler, whose workers run the sweep)")
        check_output(out, "--out")
        proximal, distal = parse_rest_angles(rest_angles, "--rest-angles")
        reduction = Reduction(tuple(parse_grid(sigma, "--sigma")),
                              tuple(parse_grid(targets, "--targets")), range_rule)
        with stoppable():
            grid = (_grid_or_scalar(radius, "--radius"), _offsets(xc_step, xc_stop),
                    _grid_or_scalar(torque_ratio, "--torque-ratio"))
            # Each other model parameter is the option of its own name (the rest angles
            # are one option, --rest-angles).
            model: dict[str, Any] = {name: _choices(options[name], name) for name in CHOICES}
            model.update({name: _grid_or_scalar(options[name], "--" + name.replace("_", "-"))
                          for name in PARAMETERS if name not in REQUIRED and name in options})
            summary = sweep_to_file(
                out, *grid, **model, rest_proximal=proximal, rest_distal=distal,
                jobs=jobs_option(jobs), progress=False if quiet else None,
                backend=cast(Backend, backend), dask_address=dask_address, resume=resume,
                reduce=reduce, reduction=reduction if reduce else None,
                chunk_size=_count(chunk_size, "--chunk-size"),
            )
    resumed = summary.chunks - summary.computed
    kept = f" ({resumed} of {summary.chunks} chunks kept from before)" if resume else ""
    reduced = " (quality measures only)" if summary.reduced else ""
    successes = "" if summary.successes is None else (
        f", {summary.successes:,} successful" + ("" if summary.successes else " (no grasp succeeds)"))
    typer.echo(f"wrote {out}{reduced}: {summary.grasps:,} grasps in {summary.seconds:.2f} s"
               f"{successes}{kept}")


def _select(ds: xr.Dataset, option: str, value: str | None, path: Path) -> xr.Dataset:
    """Select or check model option ``option`` (``scenario``, ``mechanics``) of a file: a swept
    option is selected, a fixed one must match (files without the attribute were computed with
    the paper's chain, and the scenario is then unknown)."""
    if value is None:
        return ds
    flag = f"--{option}"
    if value not in OPTIONS[option]:
        raise InvalidParameterError(flag, value, f"one of {', '.join(OPTIONS[option])}")
    if option in ds.dims:
        present = [str(m) for m in ds[option].values]
        if value not in present:
            raise InvalidParameterError(flag, value, f"one of {', '.join(present)} (in {path.name})")
        return ds.sel({option: value}).drop_vars(option).assign_attrs({option: value})
    recorded = ds.attrs.get(option, "paper" if option == "mechanics" else None)
    if recorded is not None and value != str(recorded):
        raise InvalidParameterError(flag, value, f"{recorded}, the {option} {path.name} was computed with")
    return ds


def _contact_law(ds: xr.Dataset, law: str | None, path: Path) -> xr.Dataset:
    """Select the contact law of a sweep file: ``robust`` judges a sweep over both
    (:func:`underact.quality.robust`); a swept law is selected, a fixed one must match
    (files without the attribute were computed with the skin)."""
    if law is None:
        if "contact_law" in ds.dims:
            raise InvalidParameterError("--contact-law", "omitted", f"one of skin, creep, robust "
                                        f"({path.name} sweeps the contact law)")
        return ds
    check_contact_law(law, robust=True)
    if law == "robust":
        return robust(ds)
    if "contact_law" in ds.dims:
        present = [str(v) for v in ds["contact_law"].values]
        if law not in present:
            raise InvalidParameterError("--contact-law", law, f"one of {', '.join(present)} (in {path.name})")
        return ds.sel(contact_law=law, drop=True).assign_attrs(contact_law=law)
    recorded = str(ds.attrs.get("contact_law", "skin"))
    if law != recorded:
        raise InvalidParameterError("--contact-law", law,
                                    f"{recorded}, the contact law {path.name} was computed with")
    return ds


def _one_design_space(ds: xr.Dataset, path: Path) -> xr.Dataset:
    """``ds`` if it sweeps no model option, else an error naming the flag that picks one."""
    for option in ("scenario", "mechanics"):
        if option in ds.dims:
            present = ", ".join(str(v) for v in ds[option].values)
            raise InvalidParameterError(f"--{option}", "omitted",
                                        f"one of {present} ({path.name} sweeps the {option})")
    return ds


def _read(path: Path, mechanics: str | None, scenario: str | None = None) -> xr.Dataset:
    """The result file at ``path`` with ``--mechanics`` and ``--scenario`` selected."""
    return _select(_select(read_result(path), "mechanics", mechanics, path), "scenario", scenario, path)


def _from_quality_file(qds: xr.Dataset, path: Path, targets: str | None,
                       range_rule: str | None) -> xr.Dataset:
    """A quality file cannot be recomputed: --targets and --range-rule must match it or be omitted."""
    if targets is not None:
        given = parse_grid(targets, "--targets")
        have = qds["x_t"].values
        if given.shape != have.shape or not np.allclose(given, have, rtol=1e-9, atol=1e-12):
            raise InvalidParameterError("--targets", targets, f"omitted or the targets of {path.name} "
                                        f"({_fmt(have)}); give the sweep file to use others")
    if range_rule is not None and range_rule != qds.attrs.get("range_rule"):
        raise InvalidParameterError("--range-rule", range_rule,
                                    f"omitted or {qds.attrs.get('range_rule')}, the rule of {path.name}; "
                                    "give the sweep file to use another")
    return qds


def _fmt(values: np.ndarray) -> str:
    return ",".join(f"{v:g}" for v in values)


Sigma = Annotated[str, typer.Option(metavar="GRID", help="Standard deviations sigma/l of the object "
                                                        "position [l], in [0.001, 1000].")]
Targets = Annotated[str | None, typer.Option(metavar="GRID", help=f"Target positions x_t/l [l], on the "
                                                                 "hand (|x_t| up to its reach at rest) "
                                                                 f"[default: {DEFAULT_TARGETS}].")]
Rule = Annotated[str | None, typer.Option(metavar="RULE", help=f"Grasps inside the range: {' or '.join(RANGE_RULES)} "
                                               "[default: envelope].")]
ReadMechanics = Annotated[str | None, typer.Option(
    "--mechanics", metavar="NAME", help="Mechanics to read: selects it in a file that sweeps it, else must be the "
                        "file's [default: the file's].")]
ReadContactLaw = Annotated[str | None, typer.Option(
    "--contact-law", metavar="NAME",
    help="Contact law to read: skin or creep (selected in a file that sweeps it), or robust: "
         "success under both, of a file swept with --contact-law skin,creep [default: the file's].")]
ReadScenario = Annotated[str | None, typer.Option(
    "--scenario", metavar="NAME", help="Scenario to read: selects it in a file that sweeps it, else must be the "
                        "file's [default: the file's].")]
SweepFile = Annotated[Path, typer.Argument(metavar="SWEEP_FILE", help="A sweep file (.nc or .zarr).")]


def _check_file_offsets(x_c: np.ndarray, path: Path) -> None:
    """Refuse a sweep file whose ``x_c`` coordinate is not a grid of offsets, naming the file
    (the offsets are the file's, not an option of the command)."""
    x = np.asarray(x_c, dtype=float)
    bad = int(np.count_nonzero(~np.isfinite(x)))
    if bad or x.ndim != 1 or x.size == 0 or x[0] != 0 or np.any(np.diff(x) <= 0):
        found = (f"{bad} of {x.size} not finite" if bad
                 else "not increasing from 0" if x.size else "none")
        raise ResultFileError(path, f"its x_c coordinate must be offsets increasing from 0 [l] "
                                    f"({found}): the file is damaged; run the sweep again")


def _quality(path: Path, sigma: str, targets: str | None, range_rule: str | None,
             mechanics: str | None, scenario: str | None = None,
             best_of: bool = False, contact_law: str | None = None) -> tuple[xr.Dataset, bool]:
    """The quality of a sweep file, or the content of a quality file; and which it was.
    ``best_of``: for a recommendation, which needs one scenario and one mechanics."""
    ds = _read(path, mechanics, scenario)
    if "Q" not in ds and "x_c" in ds.coords:
        _check_file_offsets(ds["x_c"].values, path)
    if contact_law is not None or "contact_law" in ds.dims:
        ds = _contact_law(ds, contact_law, path)
    if best_of:
        ds = _one_design_space(ds, path)
    if "Q" in ds:
        return _from_quality_file(ds, path, targets, range_rule), True
    rule = range_rule or "envelope"
    if rule not in RANGE_RULES:
        raise InvalidParameterError("--range-rule", rule, f"one of {', '.join(RANGE_RULES)}")
    return quality(ds, sigma=parse_grid(sigma, "--sigma"),
                   x_t=parse_grid(targets or DEFAULT_TARGETS, "--targets"),
                   range_rule=cast(RangeRule, rule)), False


@app.command("quality", epilog="Examples:\n\n\b\n"
                               "  underact sweep -r 0.3,0.9 --torque-ratio 0.5:2:0.5 --xc-step 0.05 -q -o small.nc\n"
                               "  underact quality small.nc --sigma 1.5,0.1 -o small-q.nc")
def quality_command(
    sweep_file: SweepFile,
    out: Out,
    sigma: Sigma = DEFAULT_SIGMA,
    targets: Targets = None,
    range_rule: Rule = None,
    mechanics: ReadMechanics = None,
    contact_law: ReadContactLaw = None,
) -> None:
    """Compute the quality measures Q_FRu, Q_xcmax and Q of a sweep (Section 3.1.1).

    Sizes where no grasp succeeds, or with no grasp range at any torque
    ratio, are flagged in the file (variables no_success, no_range).
    """
    with cli_errors({"x_t": "--targets", "sigma": "--sigma"}):
        check_output(out, "--out")
        qds, was_quality = _quality(sweep_file, sigma, targets, range_rule, mechanics,
                                    contact_law=contact_law)
        if was_quality:
            raise InvalidParameterError("path", str(sweep_file),
                                        "a sweep file (this one already holds quality measures)")
        write_dataset(qds, out)
    notes = [f"{int(qds[v].sum())} of {qds[v].size} sizes have {what} ({v})"
             for v, what in (("no_success", "no successful grasp"), ("no_range", "no grasp range"))
             if int(qds[v].sum())]
    typer.echo("; ".join([f"wrote {out}", *notes]))


@app.command("best", epilog="Examples:\n\n\b\n"
                            "  underact sweep -r 0.3,0.9 --torque-ratio 0.5:2:0.5 --xc-step 0.05 -q -o small.nc\n"
                            "  underact best small.nc --sigma 0.1")
def best_command(
    sweep_file: Annotated[Path, typer.Argument(metavar="FILE", help="A sweep or quality file (.nc or .zarr).")],
    sigma: Annotated[str, typer.Option(metavar="NUMBER", help="Standard deviation sigma/l [l], in "
                                                              "[0.001, 1000]; one of a quality file's.")] = f"{dh.SIGMAS[0]:g}",
    targets: Targets = None,
    range_rule: Rule = None,
    mechanics: ReadMechanics = None,
    scenario: ReadScenario = None,
    contact_law: ReadContactLaw = None,
) -> None:
    """Print the recommended torque ratio and target per object size.

    Sizes without a grasp range get no recommendation, and say so.
    """
    with cli_errors({"x_t": "--targets", "sigma": "--sigma"}):
        value = LIMITS["sigma"].check(sigma, "--sigma")
        qds = _quality(sweep_file, sigma, targets, range_rule, mechanics, scenario,
                       best_of=True, contact_law=contact_law)[0]
        recommendation = best(qds, value)
    mech = str(qds.attrs.get("mechanics", "paper"))
    law = "" if mech == "paper" else f", contact law {qds.attrs.get('contact_law', 'skin')}"
    typer.echo(str(recommendation))
    typer.echo(f"(mechanics {mech}{law})")
