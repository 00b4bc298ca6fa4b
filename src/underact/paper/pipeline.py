"""Reproduce the paper's Figures 9-14 and check its Section 3 claims.

:func:`reproduce` runs the sweeps the figures need (reusing NetCDF caches
made with the same parameters and underact version), computes the quality
measures under both range rules (docs/model.md, OQ 7), checks every claim of
:mod:`underact.paper.claims`, draws the figures and writes ``report.md`` and
``report.html``. Each step is a function returning objects or paths.
"""

from __future__ import annotations

import gc
import json
import os
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import Future, as_completed
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import xarray as xr

from .. import __version__
from ..backends import process_pool, terminate_pool
from ..core.options import check_option
from ..core.outcomes import Outcome
from ..design import GraspObject, HandDesign
from ..errors import UnderactError
from ..io import SWEEP_VARIABLES, read_dataset, write_dataset
from ..parameters import dollar_howe_2011 as dh
from ..parameters.dollar_howe_2011 import (
    FIG10_RADIUS,
    FIG10_SIGMA,
    FIG11_RADII,
    FIG12_RADII,
    FIG12_SIGMA,
)
from ..progress import LogLines, progress_bar
from ..quality import RANGE_RULES, RangeRule, quality, robust
from ..simulate import GraspResult, simulate
from ..store import model_fingerprint
from ..sweep import sweep
from . import DEFAULT_OUT
from .claims import ClaimResult, check_all
from .report import write_report
from .results import GALLERY_OUTCOMES, GalleryCase, Results, pick_cases

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from tqdm import tqdm

#: Quick mode: object-offset step [l] and every n-th paper torque ratio.
QUICK_XC_STEP = 0.01
QUICK_TORQUE_STRIDE = 2
#: Model options whose alternative readings move results (docs/model.md): every
#: claim is checked again under each, envelope rule, and the report compares them.
VARIANTS: dict[str, dict[str, str]] = {
    "wrap": {"side_contact": "wrap"},  # docs/model.md, OQ 4
    "paper-two-link": {"distal_force": "paper"},  # docs/model.md, OQ 9
    # the contact engine (docs/model.md) under each tangential contact law
    "contacts": {"mechanics": "contacts", "contact_law": "skin"},
    "contacts-creep": {"mechanics": "contacts", "contact_law": "creep"},
}
#: The paper's figures are drawn with the paper's mechanics; these figures are
#: drawn again from a variant's sweeps, beside them.
VARIANT_FIGURES: dict[str, tuple[str, ...]] = {"contacts": ("fig09", "fig14", "fig12", "fig13"),
                                               "contacts-creep": ("fig09", "fig14", "fig12", "fig13")}
#: A variant judged from two others' sweeps: friction-robust success, a grasp that
#: succeeds under both contact laws (:func:`underact.quality.robust`).
ROBUST_VARIANT = "contacts-robust"
ROBUST_OF = {"skin": "contacts", "creep": "contacts-creep"}
#: What the paper's figures and claims are computed with.
PAPER_OPTIONS: dict[str, str] = {"mechanics": "paper"}
#: Gallery animations (one GIF per gallery grasp): few frames at a low resolution,
#: so that they add little to the run time.
ANIMATION_FRAMES = 20
ANIMATION_DPI = 60
#: Figure file stems, in the order they are drawn.
FIGURES = ("fig09", "fig10", "fig11", "fig12", "fig13", "fig14", "gallery")
#: Figures drawn from the sweeps alone, started while the quality is computed, and
#: the others; each slowest first, so parallel workers finish together.
SWEEP_FIGURES = ("fig09", "fig14", "gallery")
QUALITY_FIGURES = ("fig11", "fig13", "fig10", "fig12")


@dataclass(frozen=True)
class SweepRequest:
    """The parameters of one sweep, and the cache file it is kept in.

    The hand parameters default to the paper's (Section 2.3). ``options``
    holds extra keyword arguments of :func:`underact.sweep.sweep` (model
    options such as a rule for side contact). Every field enters the cache key.
    """

    name: str
    scenario: tuple[str, ...]
    r: tuple[float, ...]
    x_c: tuple[float, ...]
    torque_ratio: tuple[float, ...]
    travel: float = 0.0
    rest_angles: tuple[float, float] = dh.REST_ANGLES_DEG
    stiffness_ratio: float = dh.STIFFNESS_RATIO
    skin_stiffness: float = dh.SKIN_STIFFNESS
    friction: float = dh.FRICTION
    force_limit: float = dh.FORCE_LIMIT
    options: Mapping[str, Any] = field(default_factory=dict)

    def key(self) -> str:
        """Canonical JSON of every parameter: the cache key stored in the Dataset attrs."""
        return json.dumps(asdict(self), sort_keys=True)


def grids(quick: bool = False, mechanics: str = "paper") -> dict[str, np.ndarray]:
    """The sweep grids: the paper's (Section 2.3) or coarse ones for ``quick``.

    Parameters
    ----------
    quick : every :data:`QUICK_TORQUE_STRIDE`-th torque ratio and an x_c step of
        :data:`QUICK_XC_STEP`.
    mechanics : ``"paper"`` keeps the paper's torque ratios (0.1..3); the contact
        engine's grid continues to 5 (:data:`~underact.parameters.dollar_howe_2011.ENGINE_TORQUE_RATIOS`),
        where its quality optima lie beyond the paper's 3.

    Returns
    -------
    dict
        ``r`` (the five figure radii) [l], ``x_c`` [l] and ``torque_ratio`` [-].
    """
    ratios = dh.TORQUE_RATIOS if mechanics == "paper" else dh.ENGINE_TORQUE_RATIOS
    if quick:
        return {"r": dh.FIGURE_RADII, "x_c": dh.offsets(QUICK_XC_STEP),
                "torque_ratio": ratios[::QUICK_TORQUE_STRIDE]}
    return {"r": dh.FIGURE_RADII, "x_c": dh.offsets(), "torque_ratio": ratios}


def requests(quick: bool = False, options: Mapping[str, Any] | None = None,
             suffix: str = "") -> list[SweepRequest]:
    """The sweeps behind the figures: scenarios 1 and 2 at every size, 1a for Fig. 13.

    ``suffix`` names the cache files of a model-option variant. The torque ratios
    follow the mechanics of ``options`` (:func:`grids`).
    """
    opts = dict(options or {})
    g = {k: tuple(float(v) for v in a)
         for k, a in grids(quick, str(opts.get("mechanics", "paper"))).items()}
    return [
        SweepRequest(f"sweep-1-2{suffix}", ("1", "2"), g["r"], g["x_c"], g["torque_ratio"],
                     options=opts),
        SweepRequest(f"sweep-1a{suffix}", ("1a",), (FIG10_RADIUS,), g["x_c"], g["torque_ratio"],
                     travel=dh.TRAVEL_FIG13, options=opts),
    ]


#: Variables every sweep cache must hold, beside :data:`underact.io.SWEEP_VARIABLES`.
CACHE_VARIABLES = (*SWEEP_VARIABLES, "x_cmax", "x_cmax_strict")


def _holds_request(ds: xr.Dataset, request: SweepRequest) -> bool:
    """Whether ``ds`` has the variables, dimensions and coordinates ``request`` asks for."""
    grid = {"scenario": request.scenario, "r": request.r, "x_c": request.x_c,
            "torque_ratio": request.torque_ratio}
    if any(v not in ds for v in CACHE_VARIABLES) or set(ds["outcome"].dims) != set(grid):
        return False
    if any(ds[v].dims != ds["outcome"].dims for v in SWEEP_VARIABLES):
        return False
    for name, values in grid.items():
        coord = ds[name].values
        if coord.shape != (len(values),) or list(coord.astype(type(values[0]))) != list(values):
            return False
    code = ds["outcome"].values
    return bool(np.isin(code, np.array([int(o) for o in Outcome], dtype=code.dtype)).all())


def cached(path: Path, request: SweepRequest) -> xr.Dataset | None:
    """The Dataset at ``path`` if it was made for ``request`` by this underact version.

    Compares the ``reproduce_request``, ``underact_version`` and
    ``model_fingerprint`` attributes and the content: every sweep variable
    present over the requested dimensions and coordinates, every outcome a
    valid code. A missing, damaged, partial or mismatched file gives None
    (and is recomputed).
    """
    try:
        ds = read_dataset(path)
    except (UnderactError, OSError, ValueError):
        return None
    same = (ds.attrs.get("reproduce_request") == request.key()
            and ds.attrs.get("model_fingerprint") == model_fingerprint()
            and ds.attrs.get("underact_version") == __version__)
    return ds if same and _holds_request(ds, request) else None


def run_sweep(request: SweepRequest, out: Path, *, jobs: int | None = None,
              progress: bool = False) -> tuple[xr.Dataset, bool]:
    """Load the sweep from its cache in ``out`` or run and cache it.

    Returns
    -------
    (Dataset, bool)
        The sweep (with a ``scenario`` dimension) and whether the cache was reused.
    """
    path = out / f"{request.name}.nc"
    ds = cached(path, request)
    if ds is not None:
        return ds, True
    ds = sweep(request.r, request.x_c, request.torque_ratio, scenario=list(request.scenario),
               travel=request.travel, rest_proximal=request.rest_angles[0],
               rest_distal=request.rest_angles[1], stiffness_ratio=request.stiffness_ratio,
               skin_stiffness=request.skin_stiffness, friction=request.friction,
               force_limit=request.force_limit, jobs=jobs, progress=progress, **request.options)
    write_dataset(stamp(ds, request), path)
    return ds, False


def stamp(ds: xr.Dataset, request: SweepRequest) -> xr.Dataset:
    """Record the cache key of ``request`` and the model fingerprint in ``ds``'s attributes."""
    ds.attrs["reproduce_request"] = request.key()
    ds.attrs["model_fingerprint"] = model_fingerprint()
    return ds


def split_scenarios(ds: xr.Dataset) -> dict[str, xr.Dataset]:
    """One Dataset per scenario, the scenario name moved into the attributes."""
    return {str(s): ds.sel(scenario=s).drop_vars("scenario").assign_attrs(scenario=str(s))
            for s in ds["scenario"].values}


def simulate_case(case: GalleryCase, ds: xr.Dataset,
                  options: Mapping[str, Any] | None = None) -> GraspResult:
    """Re-simulate a gallery case with the fixed parameters of the sweep it came from.

    ``options`` are the model options the sweep was run with, passed on to
    :func:`underact.simulate.simulate`.
    """
    a = ds.attrs
    hand = HandDesign(rest_angles=(a["rest_proximal"], a["rest_distal"]),
                      torque_ratio=case.torque_ratio, stiffness_ratio=a["stiffness_ratio"],
                      skin_stiffness=a["skin_stiffness"], friction=a["friction"],
                      force_limit=a["force_limit"])
    return simulate(hand, GraspObject(case.r, case.x_c), scenario=str(a["scenario"]),
                    travel=float(a["travel"]), **dict(options or {}))


def analyse(sweeps: Mapping[str, xr.Dataset], rules: Sequence[str] = RANGE_RULES,
            ) -> tuple[dict[str, dict[str, xr.Dataset]], dict[str, list[ClaimResult]]]:
    """Quality measures and claim verdicts of scenarios 1, 2 and 1a under each range rule."""
    qualities: dict[str, dict[str, xr.Dataset]] = {}
    verdicts: dict[str, list[ClaimResult]] = {}
    for name in rules:
        rule = cast(RangeRule, name)
        q = {s: quality(ds, range_rule=rule) for s, ds in sweeps.items()}
        data = {"sweep_1": sweeps["1"], "sweep_2": sweeps["2"], "quality_1": q["1"],
                "quality_2": q["2"], "quality_1a": q["1a"]}
        qualities[rule], verdicts[rule] = q, check_all(data, rule)
    return qualities, verdicts


def robust_sweeps(by_law: Mapping[str, Mapping[str, xr.Dataset]]) -> dict[str, xr.Dataset]:
    """Per scenario, the friction-robust judgement (:func:`underact.quality.robust`) of the
    contact engine's sweeps under each law (``by_law``: law -> scenario -> sweep)."""
    laws = list(by_law)
    return {s: robust(xr.concat([by_law[law][s] for law in laws], dim="contact_law",
                                combine_attrs="drop_conflicts").assign_coords(contact_law=laws))
            for s in by_law[laws[0]]}


def show_progress(quiet: bool) -> bool | None:
    """No progress if ``quiet``, else the default: bars on a terminal, plain lines elsewhere
    (:func:`underact.progress.progress_bar`)."""
    return False if quiet else None


@contextmanager
def _step(bar: tqdm | LogLines, name: str) -> Iterator[None]:
    bar.set_postfix_str(name)
    yield
    bar.update()


@dataclass(frozen=True)
class FigureInputs:
    """What a figure is drawn from: the sweeps and, once computed, their quality."""

    sweeps: Mapping[str, xr.Dataset]  #: scenario name -> sweep
    quality: Mapping[str, xr.Dataset] | None  #: scenario name -> quality (envelope rule)
    options: Mapping[str, Any]  #: model options of the sweeps
    #: the gallery's grasps (:func:`simulate_case` of :func:`pick_cases` of scenario 1), if
    #: simulated already
    grasps: Sequence[GraspResult] | None = None


def figure(stem: str, inputs: FigureInputs) -> Figure:
    """Draw one figure of :data:`FIGURES`; those of :data:`SWEEP_FIGURES` need no quality."""
    from ..figures import quality as qfig
    from ..figures.gallery import gallery
    from ..figures.maps import force_map
    from ..quality import figure12_curves

    s1, s2 = inputs.sweeps["1"], inputs.sweeps["2"]
    stem, _, variant = stem.partition("-")
    # the engine's maps carry a row of outcomes: its pockets, islands and stripes are
    # not the paper's, and each is read off the outcome of its grasps
    outcomes = inputs.options.get("mechanics", "paper") != "paper"
    if stem == "fig09":
        return force_map(s1, title="Fig. 9 - max unbalanced force, one actuator (scenario 1)",
                         outcomes=outcomes)
    if stem == "fig14":
        return force_map(s2, title="Fig. 14 - max unbalanced force, two actuators (scenario 2)",
                         outcomes=outcomes)
    if stem == "gallery":
        grasps = inputs.grasps
        if grasps is None:
            grasps = [simulate_case(c, s1, inputs.options) for c in pick_cases(s1)]
        return gallery(grasps, title="Grasps at their final state (scenario 1)")
    if inputs.quality is None:
        raise ValueError(f"figure {stem!r} needs the quality measures")
    q1 = inputs.quality["1"]
    makers = {
        "fig10": lambda: qfig.figure10(q1, r=FIG10_RADIUS, sigma=FIG10_SIGMA),
        "fig11": lambda: qfig.figure11(q1, radii=FIG11_RADII, sigmas=dh.SIGMAS),
        "fig12": lambda: cast("Figure", qfig.figure12(figure12_curves(q1, FIG12_SIGMA),
                                                radii=FIG12_RADII).figure),
        "fig13": lambda: qfig.figure13(
            {f"scenario 1a, travel $y/l = {dh.TRAVEL_FIG13:g}$": inputs.quality["1a"],
             "scenario 1, no travel": q1}, r=FIG10_RADIUS, sigma=FIG10_SIGMA),
    }
    return makers[stem]()


#: Garbage collection of the objects a run or a drawing makes: a collection of the
#: youngest generation after this many allocations (Python's default is 700).
BULK_GC_THRESHOLD = 10_000


#: :func:`bulk_gc` contexts open in this process; a forked worker inherits its parent's.
_bulk_depth = 0


@contextmanager
def bulk_gc() -> Iterator[None]:
    """Garbage collection while :func:`reproduce` runs, and while a figure or an animation
    is drawn: the objects alive before it (the imported libraries; in a figure worker,
    those inherited from the main process: sweeps, quality, compiled kernels) are left out
    (:func:`gc.freeze`), and the young generation is collected after
    :data:`BULK_GC_THRESHOLD` allocations.

    Datasets and drawings make many short-lived objects; each full collection they
    trigger would otherwise walk every older object again (in the main process of a
    reproduce run that was 0.25 s of CPU in three collections). No result depends on it.

    The outermost context unfreezes what it froze when it ends; a context inside another
    (a figure drawn in the run's process, or in a worker forked inside the run) freezes
    the objects made since and leaves them to it. Objects the caller froze before the
    outermost context stay frozen. Only the outermost context asks
    :func:`gc.get_freeze_count`, which walks every frozen object.
    """
    global _bulk_depth
    threshold = gc.get_threshold()
    owner = _bulk_depth == 0 and gc.get_freeze_count() == 0
    if owner or _bulk_depth > 0:
        gc.freeze()
    gc.set_threshold(max(BULK_GC_THRESHOLD, threshold[0]), *threshold[1:])
    _bulk_depth += 1
    try:
        yield
    finally:
        _bulk_depth -= 1
        gc.set_threshold(*threshold)
        if owner:
            gc.unfreeze()


def render_figure(stem: str, inputs: FigureInputs, out: Path) -> list[Path]:
    """Draw one figure and write it as PNG and SVG into ``out``: a pure task."""
    from ..figures import save_figure

    with bulk_gc():
        return save_figure(figure(stem, inputs), out, stem)


def animation_file(out: Path, outcome: Outcome) -> Path:
    """The gallery animation of the grasp with ``outcome``: ``grasp-<outcome>.gif`` in ``out``."""
    return out / f"grasp-{outcome.name.lower().replace('_', '-')}.gif"


def render_animation(case: GalleryCase, grasp: GraspResult, out: Path) -> list[Path]:
    """Animate one gallery grasp (``case``, simulated: :func:`simulate_case`) closing into
    ``out``: a pure task."""
    from ..figures.animation import animate_grasp

    with bulk_gc():
        return [animate_grasp(grasp, animation_file(out, case.outcome), frames=ANIMATION_FRAMES,
                              dpi=ANIMATION_DPI)]


class FigureQueue:
    """Renders figures in worker processes as their inputs become ready.

    With one worker each figure is drawn when it is submitted. Use as a
    context manager; :meth:`collect` waits for every submitted figure.
    """

    def __init__(self, out: Path, bar: tqdm | LogLines, jobs: int | None = None) -> None:
        # Import matplotlib once here: forked workers inherit it.
        from .. import figures  # noqa: F401

        self.out, self.bar = out, bar
        workers = min(jobs or default_jobs(), len(FIGURES))
        self.pool = process_pool(workers) if workers > 1 else None
        self.pending: dict[Future[list[Path]], str] = {}
        self.animations: set[str] = set()  #: names of the animation tasks

    def __enter__(self) -> FigureQueue:
        return self

    def __exit__(self, kind: type[BaseException] | None, *exc: object) -> None:
        if self.pool is None:
            return
        if kind is None:
            self.pool.shutdown(cancel_futures=True)
            return
        # An error or an interrupt: stop the workers now, and remove the temporary files
        # of the figures they were writing (io.replacing names them after the worker's pid).
        pids = list(getattr(self.pool, "_processes", None) or {})
        terminate_pool(self.pool)
        for pid in pids:
            for tmp in self.out.glob(f".*.{pid}.tmp.*"):
                tmp.unlink(missing_ok=True)

    def submit(self, stems: Sequence[str], inputs: FigureInputs) -> None:
        """Start drawing ``stems`` (give the slowest first)."""
        for stem in stems:
            self._submit(stem, render_figure, stem, inputs, self.out)

    def submit_animations(self, cases: Sequence[GalleryCase], grasps: Sequence[GraspResult]) -> None:
        """Start animating the gallery's grasps: ``cases`` and their simulations."""
        for case, grasp in zip(cases, grasps, strict=True):
            name = animation_file(self.out, case.outcome).stem
            self.animations.add(name)
            self._submit(name, render_animation, case, grasp, self.out)

    def _submit(self, name: str, task: Any, *args: Any) -> None:
        if self.pool is None:
            done: Future[list[Path]] = Future()
            with _step(self.bar, name):
                done.set_result(task(*args))
            self.pending[done] = name
        else:
            self.pending[self.pool.submit(task, *args)] = name

    def collect(self) -> dict[str, list[Path]]:
        """Files of every task: figures (those of :data:`FIGURES` in its order, then the
        others in the order submitted), then animations."""
        paths = {}
        for done in as_completed(self.pending):
            stem = self.pending[done]
            if self.pool is None:
                paths[stem] = done.result()
                continue
            with _step(self.bar, stem):
                paths[stem] = done.result()
        submitted = list(self.pending.values())
        names = ([s for s in FIGURES if s in paths]
                 + [s for s in submitted if s not in FIGURES and s not in self.animations]
                 + [s for s in submitted if s in self.animations])
        return {name: paths[name] for name in names}


def default_jobs() -> int:
    """Cores available to this process."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


@dataclass(frozen=True)
class ReproduceOutput:
    """What :func:`reproduce` wrote and found."""

    out: Path
    figures: dict[str, list[Path]]
    report_md: Path
    report_html: Path
    claims: list[ClaimResult]  #: verdicts under the default (envelope) range rule
    reused: dict[str, bool]  #: sweep cache name -> whether the cache was reused
    seconds: float
    animations: list[Path] = field(default_factory=list)  #: GIFs of the gallery's grasps


def reproduce(out: Path = DEFAULT_OUT, *, quick: bool = False, jobs: int | None = None,
              progress: bool | None = False, options: Mapping[str, Any] | None = None,
              mechanics: str = PAPER_OPTIONS["mechanics"]) -> ReproduceOutput:
    """Run the sweeps, draw Figures 9-14 and the gallery, write the report.

    Parameters
    ----------
    out : output folder; created if missing. Sweep caches (``*.nc``) are kept here.
    quick : coarse grids (x_c step 0.01 l, every second torque ratio).
    jobs : worker processes of the sweeps; default all cores.
    progress : progress on stderr: True bars, False none, None bars on a terminal and
        plain lines elsewhere (:func:`underact.progress.progress_bar`).
    options : extra model options passed to every :func:`underact.sweep.sweep`.
    mechanics : the mechanics of the paper's figures and claims (default the
        paper's chain), passed to every sweep and gallery grasp (it enters the
        cache keys); the other readings of :data:`VARIANTS` are added beside.

    Returns
    -------
    ReproduceOutput
    """
    with bulk_gc():
        return _reproduce(out, quick, jobs, progress,
                          {"mechanics": check_option("mechanics", mechanics), **dict(options or {})})


def _reproduce(out: Path, quick: bool, jobs: int | None, progress: bool | None,
               options: Mapping[str, Any]) -> ReproduceOutput:
    """:func:`reproduce`'s run."""
    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    options = {**PAPER_OPTIONS, **dict(options or {})}
    reqs = requests(quick, options)
    # Quick grids take less time than starting sweep worker processes.
    sweep_jobs = 1 if quick and jobs is None else jobs
    total = (len(reqs) * (1 + len(VARIANTS)) + 2 + len(VARIANTS) + len(FIGURES)
             + len(GALLERY_OUTCOMES) + 1 + sum(len(v) for v in VARIANT_FIGURES.values()))
    # Off a terminal the steps' lines say enough: the sweeps' own bars only on one.
    sweep_progress = sys.stderr.isatty() if progress is None else progress
    with progress_bar(total, "reproduce", "step", progress) as bar:
        reused: dict[str, bool] = {}

        def load(batch: Sequence[SweepRequest]) -> dict[str, xr.Dataset]:
            found: dict[str, xr.Dataset] = {}
            for req in batch:
                with _step(bar, req.name):
                    ds, reused[req.name] = run_sweep(req, out, jobs=sweep_jobs, progress=sweep_progress)
                    found.update(split_scenarios(ds))
            return found

        sweeps = load(reqs)
        opts = dict(options or {})
        variants = {}
        variant_sweeps = {}
        variant_quality = {}
        # The figures and animations are drawn in worker processes while the main process
        # computes the quality, then runs the variants' sweeps (each in its own workers).
        with FigureQueue(out, bar, jobs) as queue:
            # The force maps first; the gallery's grasps are simulated once, here, while the
            # workers draw them, for the gallery and the animations.
            queue.submit([s for s in SWEEP_FIGURES if s != "gallery"], FigureInputs(sweeps, None, opts))
            cases = pick_cases(sweeps["1"])
            grasps = [simulate_case(c, sweeps["1"], opts) for c in cases]
            queue.submit(("gallery",), FigureInputs(sweeps, None, opts, grasps))
            queue.submit_animations(cases, grasps)
            with _step(bar, "quality and claims"):
                qualities, verdicts = analyse(sweeps)
            queue.submit(QUALITY_FIGURES, FigureInputs(sweeps, qualities["envelope"], opts))
            for name, variant in VARIANTS.items():
                if all(opts.get(k) == v for k, v in variant.items()):
                    continue  # the main run is this reading already
                varied_options = {**opts, **variant}
                varied = load(requests(quick, varied_options, suffix=f"-{name}"))
                with _step(bar, f"claims, {name}"):
                    varied_quality, varied_claims = analyse(varied, rules=("envelope",))
                    variants[name] = varied_claims["envelope"]
                if name in VARIANT_FIGURES or name in ROBUST_OF.values():
                    variant_sweeps[name] = varied
                    variant_quality[name] = varied_quality["envelope"]
                queue.submit([f"{stem}-{name}" for stem in VARIANT_FIGURES.get(name, ())],
                             FigureInputs(varied, varied_quality["envelope"], varied_options))
            if all(name in variant_sweeps for name in ROBUST_OF.values()):
                with _step(bar, f"claims, {ROBUST_VARIANT}"):
                    both = robust_sweeps({law: variant_sweeps[name] for law, name in ROBUST_OF.items()})
                    robust_quality, robust_claims = analyse(both, rules=("envelope",))
                    variants[ROBUST_VARIANT] = robust_claims["envelope"]
                    variant_sweeps[ROBUST_VARIANT] = both
                    variant_quality[ROBUST_VARIANT] = robust_quality["envelope"]
            drawn = queue.collect()
        figures = {name: files for name, files in drawn.items() if name not in queue.animations}
        animations = [f for name, files in drawn.items() if name in queue.animations for f in files]
        results = Results(sweeps, qualities, verdicts, reused, quick, opts, variants,
                          variant_sweeps, variant_quality)
        with _step(bar, "report"):
            md, html = write_report(results, figures, out, animations)
    return ReproduceOutput(out, figures, md, html, verdicts["envelope"], reused,
                           time.perf_counter() - start, animations)
