"""``underact design``: search the hand design that grasps an object set best.

The objects are ``--objects`` (shapes) or ``--radius`` (circles), with
``--weights`` (how often each comes); the position error is ``--sigma``.
Each design variable takes bounds ``LOW:HIGH`` or one value (fixed). The
result is printed next to the paper's design on the same objects and, with
``--out``, written as ``design.json`` (parameters, version, every design
evaluated) and ``landscape.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from ..errors import InvalidParameterError, UnderactError
from ..io import check_output_folder
from ..objects import Shape
from ..objectset import ObjectSet, parse_objects
from ..optimize import METHODS, VARIABLES, DesignResult, DesignSpace
from ..quality import RANGE_RULES
from ..validation import BACKENDS, LIMITS, check, parse_grid, to_float
from ._app import Quiet, Scenario, app, check_contact_law, cli_errors, jobs_option, stoppable

#: Flags of the API names (the design variables and the search's arguments).
FLAGS = {"torque_ratio": "--torque-ratio", "rest_proximal": "--rest-proximal",
         "rest_distal": "--rest-distal", "stiffness_ratio": "--stiffness-ratio",
         "link_ratio": "--link-ratio", "palm_width": "--palm-width", "target": "--target",
         "x_t": "--target", "sigma": "--sigma", "x_c_step": "--xc-step", "coarse": "--coarse",
         "refine": "--budget", "seed": "--seed", "weights": "--weights", "objects": "--objects",
         "range_weight": "--range-weight", "range_rule": "--range-rule", "method": "--method",
         "jobs": "--jobs", "contact_law": "--contact-law", "backend": "--backend",
         "dask_address": "--dask-address",
         "link_length": "--link-length", "force_budget": "--force-budget", "n": "--slices",
         "a": "--objects", "b": "--objects", "angle": "--objects", "vertices": "--objects",
         "radius": "--objects", "sides": "--objects", "corner_radius": "--objects",
         "object": "--objects",
         "space": "--torque-ratio/--rest-proximal/--rest-distal/--stiffness-ratio/--link-ratio/"
                  "--palm-width/--target (the design bounds)"}

#: Help of each design variable's bounds.
BOUNDS_HELP = {
    "torque_ratio": "Torque ratio tau_r/k_r [-]",
    "rest_proximal": "Proximal rest angle phi1 [deg] from the palm line",
    "rest_distal": "Distal rest angle phi2 [deg] relative to the proximal link",
    "stiffness_ratio": "Stiffness ratio k_r = k2/k1 [-]",
    "link_ratio": "Distal/proximal link length ratio [-] (proximal link 1 l)",
    "palm_width": "Palm width between the base joints [l]",
    "target": "Target position x_t/l [l] (the mean of the object position)",
}


def _default(name: str) -> str:
    lo, hi = DesignSpace().bounds[name]
    return f"{lo:g}" if lo == hi else f"{lo:g}:{hi:g}"


def _bounds_option(name: str) -> Any:
    limit = LIMITS[VARIABLES[name].limit]
    return typer.Option(FLAGS[name], metavar="LOW:HIGH",
                        help=f"{BOUNDS_HELP[name]}: bounds LOW:HIGH, or one value to fix it; "
                             f"each in {limit.interval}.")


def parse_bounds(text: str, name: str) -> tuple[float, float] | float:
    """``LOW:HIGH`` or one number."""
    parts = str(text).split(":")
    if len(parts) not in (1, 2):
        raise InvalidParameterError(name, text, "bounds LOW:HIGH or one value")
    values = [to_float(p, name, "bounds LOW:HIGH or one value") for p in parts]
    return values[0] if len(values) == 1 else (values[0], values[1])


def _count(text: str, name: str, low: int) -> int:
    if not text.strip().isdigit() or int(text) < low:
        raise InvalidParameterError(name, text, f"an integer >= {low}")
    return int(text)


def object_set(objects: str | None, radius: str | None, weights: str | None) -> ObjectSet:
    """The object set of ``--objects`` or ``--radius`` with ``--weights``."""
    if (objects is None) == (radius is None):
        raise InvalidParameterError("--objects", objects if objects is not None else "none",
                                    "given, or --radius, but not both (the objects to design for)")
    shapes: list[Shape]
    if objects is not None:
        shapes = parse_objects(objects)
    elif radius is not None:
        from ..objects import Circle

        try:
            shapes = [Circle(float(r)) for r in parse_grid(radius, "--radius")]
        except InvalidParameterError as exc:
            raise InvalidParameterError("--radius", exc.value, exc.allowed) from None
    if weights is None:
        return ObjectSet(tuple(shapes))
    w = tuple(to_float(v, "weights", "comma-separated positive numbers") for v in weights.split(","))
    return ObjectSet(tuple(shapes), w)


def _spec_sheet() -> Any:
    """:func:`underact.hardware.spec_sheet`, or a one-line error if this version lacks it."""
    try:
        from ..hardware import spec_sheet  # type: ignore[import-not-found,unused-ignore]
    except ImportError:
        raise UnderactError("--link-length/--force-budget need the hardware spec sheet "
                            "(underact.hardware), which this version of underact does not have") from None
    return spec_sheet


def write_outputs(result: DesignResult, folder: Path, slices: int, jobs: int) -> list[Path]:
    """``design.json`` and ``landscape.png`` in ``folder``."""
    from ..figures import save_figure
    from ..figures.design import landscape
    from ..io import write_json
    from ..optimize import landscape_slice, pairs

    folder.mkdir(exist_ok=True)
    written = [write_json(result.to_dict(), folder / "design.json")]
    cut = {}
    if slices and len(result.space.free) >= 2:
        backend = "process" if jobs > 1 else "serial"
        cut = {p: landscape_slice(result, *p, n=slices, jobs=jobs, backend=backend)
               for p in pairs(result.space)}
    fig = landscape(result, slices=cut)
    written += save_figure(fig, folder, "landscape", formats=("png",))
    return written


@app.command("design", epilog="Examples:\n\n\b\n"
                              "  underact design --radius 0.4:0.8:0.1 --sigma 0.3 --out hand\n"
                              "  underact design --objects circle:0.4,circle:0.6 --weights 1,3 "
                              "--torque-ratio 0.5:2 --rest-proximal 25 --rest-distal 45 --link-ratio 1\n"
                              "  underact design --radius 0.4:0.8:0.1 --sigma 0.3 "
                              "--link-length 0.05 --force-budget 20")
def design_command(
    objects: Annotated[str | None, typer.Option(
        "--objects", metavar="SHAPES",
        help="Objects: circle:R, ellipse:A,B[,ANGLE], polygon:SIDES,R[,ANGLE], square:HALF, a bare "
             "number a circle; separated by commas (or ; after an ellipse or polygon), lengths in l.")] = None,
    radius: Annotated[str | None, typer.Option(
        "--radius", "-r", metavar="GRID",
        help="Circles of these radii r/l [l]: a list 0.4,0.6 or a range 0.4:0.8:0.1.")] = None,
    weights: Annotated[str | None, typer.Option(
        "--weights", metavar="LIST", help="How often each object comes, one positive number per "
                                          "object (normalised) [default: equal].")] = None,
    sigma: Annotated[str, typer.Option(
        "--sigma", metavar="NUMBER", help=f"Standard deviation sigma/l of the object position [l], "
                                          f"in {LIMITS['sigma'].interval}.")] = "0.5",
    scenario: Scenario = "1",
    torque_ratio: Annotated[str, _bounds_option("torque_ratio")] = _default("torque_ratio"),
    rest_proximal: Annotated[str, _bounds_option("rest_proximal")] = _default("rest_proximal"),
    rest_distal: Annotated[str, _bounds_option("rest_distal")] = _default("rest_distal"),
    stiffness_ratio: Annotated[str, _bounds_option("stiffness_ratio")] = _default("stiffness_ratio"),
    link_ratio: Annotated[str, _bounds_option("link_ratio")] = _default("link_ratio"),
    palm_width: Annotated[str, _bounds_option("palm_width")] = _default("palm_width"),
    target: Annotated[str, _bounds_option("target")] = _default("target"),
    seed: Annotated[str, typer.Option("--seed", metavar="N", help="Seed of the coarse sample.")] = "0",
    coarse: Annotated[str, typer.Option("--coarse", metavar="N",
                                        help="Designs of the coarse (Sobol) sample.")] = "64",
    budget: Annotated[str, typer.Option("--budget", metavar="N",
                                        help="Designs evaluated in all: the coarse sample, then a "
                                             "local refinement until the budget is spent.")] = "128",
    method: Annotated[str, typer.Option("--method", metavar="NAME",
                                        help=f"Local refinement: {', '.join(METHODS)}.")] = METHODS[0],
    xc_step: Annotated[str, typer.Option("--xc-step", metavar="NUMBER",
                                         help=f"Offset grid of the grasp range [l], in "
                                              f"{LIMITS['x_c_step'].interval}.")] = "0.02",
    range_weight: Annotated[str | None, typer.Option(
        "--range-weight", metavar="W", help="Weight w in [0, 1] of range against force: "
                                            "Q_xcmax^(2w) / Q_FRu^(2(1-w)) [default: the paper's "
                                            "Q, w = 0.5]; higher for massive objects.")] = None,
    range_rule: Annotated[str, typer.Option(
        "--range-rule", metavar="RULE", help=f"Grasps inside the range: {' or '.join(RANGE_RULES)} "
                                             "(success or force limit, or success only).")] = "envelope",
    contact_law: Annotated[str, typer.Option(
        "--contact-law", metavar="NAME",
        help="Contact law of the grasps: skin (the paper's sticking skin), creep (no tangential "
             "force) or robust (a grasp counts only if it succeeds under both; the search is "
             "also run under skin to say what robustness costs).")] = "skin",
    jobs: Annotated[str, typer.Option("--jobs", "-j", metavar="N",
                                      help="Workers of the search's grasps (local processes, or "
                                           "the local Dask cluster of --backend dask).")] = "1",
    backend: Annotated[str, typer.Option(
        "--backend", metavar="NAME", help=f"Where the grasps run: {', '.join(BACKENDS)} "
                                          "[default: process with --jobs above 1, else serial].")] = "",
    dask_address: Annotated[str | None, typer.Option(
        "--dask-address", metavar="ADDRESS",
        help="Dask scheduler address, with --backend dask (its workers replace --jobs).")] = None,
    slices: Annotated[str, typer.Option("--slices", metavar="N",
                                        help="With --out: draw slices of N x N designs through the "
                                             "optimum under the points (0: none).")] = "0",
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", metavar="FOLDER", help="Write design.json and landscape.png into FOLDER.")] = None,
    link_length: Annotated[str | None, typer.Option(
        "--link-length", metavar="METRES", help="Proximal link length l [m]: with --force-budget, "
                                                "print (and with --out write) the hardware spec sheet.")] = None,
    force_budget: Annotated[str | None, typer.Option(
        "--force-budget", metavar="NEWTONS", help="Force budget [N] of the spec sheet (underact.hardware), "
                                                  "with --link-length.")] = None,
    quiet: Quiet = False,
) -> None:
    """Search the hand design with the best grasp quality on a set of objects (Section 3.1.1).

    The quality of a design is the paper's Q (range probability over
    Gaussian-weighted force) of each object, averaged with the objects'
    weights. A coarse Sobol sample of the free variables is refined by a
    local search within the bounds; the best design is printed next to the
    paper's (25/45 deg, tau_r/k_r = 1) on the same objects.
    """
    flags = dict(FLAGS)
    if radius is not None:
        flags["object_radius"] = "--radius"
    else:
        flags["object_radius"] = "--objects"
    with cli_errors(flags):
        objs = object_set(objects, radius, weights)
        space = DesignSpace(**{name: parse_bounds(text, name) for name, text in (  # type: ignore[arg-type]
            ("torque_ratio", torque_ratio), ("rest_proximal", rest_proximal),
            ("rest_distal", rest_distal), ("stiffness_ratio", stiffness_ratio),
            ("link_ratio", link_ratio), ("palm_width", palm_width), ("target", target))})
        n_coarse = _count(coarse, "coarse", 1)
        total = _count(budget, "budget", n_coarse)
        n_jobs = jobs_option(_count(jobs, "jobs", 1)) or 1
        engine = backend or ("process" if n_jobs > 1 else "serial")
        if engine not in BACKENDS:
            raise InvalidParameterError("--backend", backend, f"one of {', '.join(BACKENDS)}")
        if dask_address is not None and engine != "dask":
            raise InvalidParameterError("--dask-address", dask_address,
                                        "given only with --backend dask (the address of a Dask "
                                        "scheduler, whose workers run the search's grasps)")
        n_slices = _count(slices, "n", 0)
        if n_slices == 1:
            raise InvalidParameterError("--slices", slices, "0 (none) or an integer >= 2")
        weight = None if range_weight is None else check("range_weight", range_weight)
        sheet_args = None
        if (link_length is None) != (force_budget is None):
            missing = "--force-budget" if force_budget is None else "--link-length"
            raise InvalidParameterError(missing, "none", "given with "
                                        f"{'--link-length' if force_budget is None else '--force-budget'} "
                                        "(the spec sheet needs both)")
        if link_length is not None and force_budget is not None:
            sheet_args = {"link_length": check("link_length", link_length),
                          "force_budget": to_float(force_budget, "force_budget",
                                                   "a positive number of newtons")}
            spec_sheet = _spec_sheet()
        if out is not None:
            check_output_folder(out, "--out")
        with stoppable():
            result = optimise_command(space, objs, sigma, scenario, seed, n_coarse, total - n_coarse,
                                      method, xc_step, weight, range_rule, n_jobs, quiet,
                                      check_contact_law(contact_law, robust=True), engine,
                                      dask_address)
        sheet = None if sheet_args is None else spec_sheet(result.hand, list(objs.objects), **sheet_args)
        written = [] if out is None else write_outputs(result, out, n_slices, n_jobs)
        if sheet is not None and out is not None:
            sheet.write(out)
    typer.echo(result.summary(FLAGS))
    typer.echo("\nbest design, per object:\n" + result.quality.table())
    typer.echo("\npaper design (25/45 deg, tau_r/k_r = 1, x_t = 0), per object:\n" + result.paper.table())
    if sheet is not None:
        typer.echo("\n" + sheet.to_markdown())
    for path in written:
        typer.echo(f"wrote {path}")
    if sheet is not None and out is not None:
        typer.echo(f"wrote the spec sheet into {out}")


def optimise_command(space: DesignSpace, objs: ObjectSet, sigma: str, scenario: str, seed: str,
                     coarse: int, refine: int, method: str, xc_step: str, weight: float | None,
                     range_rule: str, jobs: int, quiet: bool,
                     contact_law: str = "skin", backend: str = "serial",
                     dask_address: str | None = None) -> DesignResult:
    """:func:`underact.optimize.optimise` with the command's texts checked."""
    from ..optimize import optimise

    return optimise(space, objs, check("sigma", sigma), scenario=scenario,
                    seed=_count(seed, "seed", 0), coarse=coarse, refine=refine, method=method,
                    x_c_step=check("x_c_step", xc_step), range_weight=weight,
                    range_rule=range_rule, jobs=jobs, backend=backend, dask_address=dask_address,
                    progress=False if quiet else None, contact_law=contact_law)
