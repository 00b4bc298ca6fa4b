"""Two questions the paper leaves open, answered with the model (Section 4).

The paper's Discussion ends two lines of thought with a question and a
claim:

* "An interesting possible line of inquiry is whether an asymmetric hand
  design is advantageous in the scenarios in which an off-centered approach
  is appropriate." :func:`asymmetry_study` searches the best symmetric and
  the best asymmetric hand for an object set approached with a systematic
  offset ``x_t`` (the Gaussian of Section 3.1.1 centred there) and compares
  them.
* "Evaluating the gripper performance for only circular objects is also
  simplistic; however, preliminary evaluation of other object shapes
  suggests that the optimum configurations also apply to a range of convex
  objects." :func:`shape_study` draws the paper's normalised quality
  against the torque ratio (Fig. 11(d), at ``x_t = 0``) for ellipses and
  regular polygons of the circles' areas and measures what the circle's
  best torque ratio loses on each.

Both are pure functions of their arguments (the design search is seeded)
built on :func:`underact.objectset.set_quality` and
:func:`underact.optimize.optimise`;
``python -m underact.studies [asymmetry|shapes] [--quick]`` prints their
tables (docs/design.md, "Two questions the paper leaves open").

**What the model leaves out.** The object is fixed while the hand closes
(Section 2), so a hand that pushes an object towards the other finger is
judged by the force, not by where the object goes; envelopment is judged on
the contact normals (the largest angular gap between contacts below 180
deg), which at a polygon's corner is the normal of the rounded corner; the
fingers are lines, the problem planar, friction the paper's.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import __version__
from .design import Finger, Hand
from .errors import InvalidParameterError
from .objects import Circle, Ellipse, Polygon, Shape, regular_polygon
from .objectset import ObjectRun, ObjectSet, RunKey, set_quality
from .optimize import DesignResult, DesignSpace, optimise
from .validation import BACKENDS, check

Array = NDArray[np.float64]

#: The design page's example: objects of 20-40 mm on 50 mm links [l].
ASYMMETRY_RADII = (0.4, 0.5, 0.6, 0.7, 0.8)
#: Position errors of the asymmetry study [l]: good and moderate sensing.
ASYMMETRY_SIGMAS = (0.1, 0.3)
#: Systematic offsets of the approach [l] (the mean of the object position).
ASYMMETRY_TARGETS = (0.0, 0.2, 0.4)
#: Finger 2's variables freed in the asymmetric search.
FINGER2 = ("torque_ratio", "rest_proximal", "rest_distal")

#: Sizes of the shape study: radii of the circles of equal area [l] (the paper's
#: 0.1-0.9 less its ends: a 2:1 ellipse of r/l = 0.9 lying down does not pass
#: between the fingertips, and the r/l = 0.9 circle's range is narrower than
#: the 0.02 l grid above tau_r/k_r = 1.2).
SHAPE_RADII = (0.3, 0.4, 0.5, 0.6, 0.7)
#: The position errors of the paper's Fig. 11 [l].
SHAPE_SIGMAS = (0.1, 0.5, 1.5)
#: Torque ratios of the shape study: 0.1-3 in steps of 0.1 (the paper's Fig. 11 axis).
TORQUE_RATIOS = tuple(float(v) for v in np.round(np.arange(0.1, 3.0001, 0.1), 10))
#: The paper's optimum of the torque ratio (Section 3.1).
PAPER_RATIO = 1.0


def _floats(name: str, values: Any, limit: str, low: int = 1) -> tuple[float, ...]:
    """A non-empty tuple of distinct numbers, each inside ``LIMITS[limit]``."""
    try:
        out = tuple(check(limit, v, as_name=name) for v in values)
    except TypeError:
        raise InvalidParameterError(name, values, "a sequence of numbers") from None
    if len(out) < low or len(set(out)) != len(out):
        raise InvalidParameterError(name, values, f"at least {low} distinct numbers")
    return out


def _fmt(value: float, spec: str = ".4g") -> str:
    return "-" if not math.isfinite(value) else format(value, spec)


def _percent(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{100 * value:.0f} %"


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 else (math.nan if a == 0 else math.inf)


def _markdown(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


# --- Asymmetric hands for off-centre approaches ---------------------------------------------


@dataclass(frozen=True)
class Found:
    """The best design of one search."""

    design: dict[str, float]
    value: float  #: set quality Q [l/k1]
    q_range: float  #: P(in range): the weighted mean Q_xcmax [-]
    designs: int  #: designs evaluated (the paper's reference design included)
    grasps: int  #: grasps read (those of hands other searches simulated included)
    seconds: float
    #: the warning lines of the variables of the design on a search bound
    #: (:attr:`underact.optimize.DesignResult.on_bounds`)
    on_bounds: tuple[str, ...] = ()

    @classmethod
    def of(cls, result: DesignResult) -> Found:
        return cls(result.design, result.quality.value, result.quality.q_range,
                   len(result.evaluations), result.grasps, result.seconds,
                   tuple(b.line() for b in result.on_bounds))

    def finger(self, suffix: str = "") -> str:
        """``tau_r/k_r, phi1/phi2`` of finger 1 (``""``) or 2 (``"2"``, finger 1's where tied)."""
        d = self.design

        def v(name: str) -> float:
            return d.get(name + suffix, d[name])
        return f"{v('torque_ratio'):.2f}, {v('rest_proximal'):.1f}/{v('rest_distal'):.1f}"


@dataclass(frozen=True)
class AsymmetryRow:
    """One position error and target: the paper's hand, the best symmetric and asymmetric hands."""

    sigma: float  #: [l]
    x_t: float  #: target [l]
    paper: float  #: Q of the paper's hand (25/45 deg, tau_r/k_r = 1) aimed at x_t [l/k1]
    symmetric: Found  #: the symmetric search
    again: Found  #: the symmetric search again, from its optimum (the asymmetric search's budget)
    asymmetric: Found  #: the asymmetric search, from the symmetric optimum

    @property
    def gain(self) -> float:
        """Asymmetric over symmetric Q (>= 1: the symmetric optimum is in the space and a start)."""
        return _ratio(self.asymmetric.value, self.symmetric.value)

    @property
    def fair_gain(self) -> float:
        """Asymmetric over the symmetric search given the same start and budget."""
        return _ratio(self.asymmetric.value, self.again.value)


@dataclass(frozen=True)
class AsymmetryStudy:
    """Result of :func:`asymmetry_study`."""

    rows: tuple[AsymmetryRow, ...]
    parameters: dict[str, Any]
    threshold: float  #: relative gain counted as better
    seconds: float

    @property
    def better(self) -> int:
        """Cells where the asymmetric hand beats the best symmetric one by more than the threshold."""
        best_symmetric = [max(r.symmetric.value, r.again.value) for r in self.rows]
        return sum(r.asymmetric.value > (1 + self.threshold) * s
                   for r, s in zip(self.rows, best_symmetric, strict=True))

    def to_markdown(self) -> str:
        """The table: Q, P(in range) and the designs of each search, the gains."""
        header = ("σ/l", "x_t/l", "paper hand Q", "symmetric Q (P)", "τᵣ/kᵣ, φ₁/φ₂",
                  "symmetric again Q (P)", "asymmetric Q (P)", "finger 1: τᵣ/kᵣ, φ₁/φ₂",
                  "finger 2: τᵣ/kᵣ, φ₁/φ₂", "asym/sym", "asym/sym again")

        def qp(f: Found) -> str:
            return f"{_fmt(f.value, '.3f')} ({f.q_range:.3f})"
        rows = [(f"{r.sigma:g}", f"{r.x_t:g}", _fmt(r.paper, ".3f"), qp(r.symmetric),
                 r.symmetric.finger(), qp(r.again), qp(r.asymmetric), r.asymmetric.finger(),
                 r.asymmetric.finger("2"), _fmt(r.gain, ".3f"), _fmt(r.fair_gain, ".3f"))
                for r in self.rows]
        p = self.parameters
        foot = (f"\n\nObjects: circles r/l = {', '.join(f'{v:g}' for v in p['radii'])}, equally "
                f"frequent; scenario {p['scenario']}, x_c step {p['x_c_step']:g} l. Each search: "
                f"seed {p['seed']}, {p['coarse']} coarse + up to {p['refine']} refinement designs "
                f"(the two searches from the symmetric optimum: that design too). Q [l/k₁], P "
                f"the probability in range (mean Q_xcmax). Asymmetric "
                f"better than the best symmetric by more than {100 * self.threshold:g}%: "
                f"{self.better} of {len(self.rows)} cells. {self.seconds:.0f} s.")
        return _markdown(header, rows) + foot

    def to_dict(self) -> dict[str, Any]:
        """Parameters, rows and the version (JSON-ready)."""
        return {"underact_version": __version__, "study": "asymmetry",
                "parameters": dict(self.parameters), "threshold": self.threshold,
                "better": self.better, "seconds": self.seconds,
                "rows": [{"sigma": r.sigma, "x_t": r.x_t, "paper": r.paper,
                          "symmetric": r.symmetric.__dict__, "again": r.again.__dict__,
                          "asymmetric": r.asymmetric.__dict__, "gain": r.gain,
                          "fair_gain": r.fair_gain} for r in self.rows]}


def symmetric_space(x_t: float) -> DesignSpace:
    """The symmetric hands of the study: torque ratio 0.2-3, rest angles 10-60 and 10-90 deg free;
    equal links, ``k_r = 1``, no palm, aimed at ``x_t`` [l]."""
    return DesignSpace(torque_ratio=(0.2, 3.0), rest_proximal=(10.0, 60.0), rest_distal=(10.0, 90.0),
                       link_ratio=1.0, target=x_t)


def asymmetric_space(x_t: float, finger2: Sequence[str] = FINGER2) -> DesignSpace:
    """:func:`symmetric_space` with finger 2's ``finger2`` variables free in the same bounds."""
    space = symmetric_space(x_t)
    bounds = space.bounds
    for name in finger2:
        if name not in bounds or name + "2" not in DesignSpace.__dataclass_fields__:
            raise InvalidParameterError("finger2", tuple(finger2), "names of finger-1 variables "
                                        "with a finger-2 twin, e.g. torque_ratio, rest_proximal")
    twins: dict[str, Any] = {name + "2": bounds[name] for name in finger2}
    return replace(space, **twins)


def asymmetry_study(radii: Sequence[float] = ASYMMETRY_RADII,
                    sigmas: Sequence[float] = ASYMMETRY_SIGMAS,
                    targets: Sequence[float] = ASYMMETRY_TARGETS, *, seed: int = 0,
                    coarse: int = 128, refine: int = 128, x_c_step: float = 0.02,
                    scenario: str = "1", finger2: Sequence[str] = FINGER2,
                    threshold: float = 0.02, jobs: int = 1, backend: str = "serial",
                    progress: bool | None = False) -> AsymmetryStudy:
    """Is an asymmetric hand better for off-centre approaches? (Section 4)

    For each position error ``sigma`` and target ``x_t`` (the mean of the
    object position, the hand's systematic offset from the object), three
    searches of :func:`underact.optimize.optimise` on the same circles, all
    scored by :func:`underact.objectset.set_quality` at that target:

    1. **symmetric**: the torque ratio and the rest angles free
       (:func:`symmetric_space`);
    2. **symmetric again**: the same space, seed and budget, started from
       the first search's optimum;
    3. **asymmetric**: finger 2's ``finger2`` variables free too
       (:func:`asymmetric_space`), the same seed and budget, started from
       the symmetric optimum.

    The asymmetric space contains the symmetric one and starts from its
    optimum, so its result is never below the symmetric search's. The fair
    comparison is with the second symmetric search, which got the same start
    and budget: a gain over it is the asymmetry's, not the extra designs'.

    Parameters
    ----------
    radii : object radii r/l [l], equally frequent.
    sigmas : standard deviations of the object position sigma/l [l].
    targets : targets x_t/l [l].
    seed, coarse, refine : of each search (:func:`underact.optimize.optimise`).
    x_c_step : offset grid step of the range [l].
    scenario : grasp scenario (Section 2.2).
    finger2 : finger-1 variables given their own finger-2 twin in the
        asymmetric search; ``()`` makes it the symmetric search again.
    threshold : relative gain counted as better [-], >= 0.
    jobs, backend : where each search's grasps run (:func:`underact.optimize.optimise`).
    progress : a progress bar of each search (as :func:`underact.optimize.optimise`).

    Returns
    -------
    AsymmetryStudy
        One row per (sigma, x_t), in that order, ``.to_markdown()``,
        ``.to_dict()``, ``.better``.

    Notes
    -----
    The searches share their runs (:func:`underact.objectset.run_keys`): a run
    does not depend on ``sigma`` or the target, and the searches of every row
    start from the same coarse sample, so each hand's grasps are simulated once.
    """
    radii = _floats("radii", radii, "object_radius")
    sigmas = _floats("sigmas", sigmas, "sigma")
    targets = _floats("targets", targets, "x_t")
    if not (isinstance(threshold, int | float) and math.isfinite(threshold) and threshold >= 0):
        raise InvalidParameterError("threshold", threshold, "a number >= 0")
    finger2 = tuple(finger2)
    objects = ObjectSet.from_sizes(radii)
    runs: dict[RunKey, ObjectRun] = {}

    def search(space: DesignSpace, sigma: float,
               initial: Sequence[Mapping[str, float]] = ()) -> DesignResult:
        return optimise(space, objects, sigma, scenario=scenario, seed=seed, coarse=coarse,
                        refine=refine, x_c_step=x_c_step, initial=initial, jobs=jobs,
                        backend=backend, progress=progress, runs=runs)

    start = time.perf_counter()
    rows = []
    for sigma in sigmas:
        for x_t in targets:
            sym_space, asym_space = symmetric_space(x_t), asymmetric_space(x_t, finger2)
            sym = search(sym_space, sigma)
            again = search(sym_space, sigma, [sym.design])
            asym = search(asym_space, sigma, [sym.design])
            paper = set_quality(Hand(), objects, sigma, x_t=x_t, scenario=scenario,
                                x_c_step=x_c_step, runs=runs).value
            rows.append(AsymmetryRow(sigma, x_t, paper, Found.of(sym), Found.of(again),
                                     Found.of(asym)))
    parameters = {"radii": list(radii), "sigmas": list(sigmas), "targets": list(targets),
                  "finger2": list(finger2), "space": symmetric_space(0.0).to_dict(),
                  "seed": seed, "coarse": coarse, "refine": refine, "x_c_step": x_c_step,
                  "scenario": scenario}
    return AsymmetryStudy(tuple(rows), parameters, float(threshold), time.perf_counter() - start)


# --- Does the optimum carry over to other convex shapes? ------------------------------------


@dataclass(frozen=True)
class Family:
    """Objects of one shape, one per size ``r``, each of area ``pi r^2`` (the circle's).

    Parameters
    ----------
    kind : ``"circle"``, ``"ellipse"`` or ``"polygon"``.
    aspect : an ellipse's semi-axis ratio ``a/b`` [-], >= 1 (1: the circle).
    angle : [deg] an ellipse's major axis from the palm line (0: lying, 90:
        standing); a polygon's first corner from the +x axis.
    sides : a regular polygon's corners, >= 3.
    label : the name in the tables (default from the above).
    """

    kind: str
    aspect: float = 1.0
    angle: float = 0.0
    sides: int = 0
    label: str = ""

    def __post_init__(self) -> None:
        if self.kind not in ("circle", "ellipse", "polygon"):
            raise InvalidParameterError("kind", self.kind, "circle, ellipse or polygon")
        if not (math.isfinite(self.aspect) and self.aspect >= 1):
            raise InvalidParameterError("aspect", self.aspect, "a number >= 1 (a/b)")
        if self.kind == "polygon" and (int(self.sides) != self.sides or self.sides < 3):
            raise InvalidParameterError("sides", self.sides, "an integer >= 3")
        if not self.label:
            text = {"circle": "circle",
                    "ellipse": f"ellipse {self.aspect:g}:1 at {self.angle:g}°",
                    "polygon": f"{self.sides}-gon at {self.angle:g}°"}[self.kind]
            object.__setattr__(self, "label", text)

    def shape(self, r: float) -> Shape:
        """The family's object of the circle of radius ``r`` [l]'s area."""
        if self.kind == "circle":
            return Circle(r)
        if self.kind == "ellipse":
            k = math.sqrt(self.aspect)
            return Ellipse(r * k, r / k, self.angle)
        return equal_area_polygon(self.sides, r, self.angle)


def equal_area_polygon(sides: int, r: float, angle: float = 0.0,
                       corner_fraction: float = 0.02) -> Polygon:
    """The regular polygon of area ``pi r^2`` [l^2], corners rounded by ``corner_fraction`` of its radius.

    A polygon of circumradius ``R`` rounded by ``rho = c R`` has area
    ``R^2 (n/2 sin(2 pi/n) + c 2 n sin(pi/n) + pi c^2)`` (the polygon, a strip
    ``rho`` wide along its perimeter, and the corners' disc), solved for ``R``.

    >>> p = equal_area_polygon(4, 1.0)
    >>> round(p.corner_radius / math.hypot(*p.vertices[0]), 12)
    0.02
    """
    n, c = int(sides), float(corner_fraction)
    unit = 0.5 * n * math.sin(2 * math.pi / n) + c * 2 * n * math.sin(math.pi / n) + math.pi * c * c
    big = r * math.sqrt(math.pi / unit)
    return regular_polygon(n, big, angle, corner_radius=c * big)


#: The families of the shape study: circles; ellipses of aspect 1.5 and 2 lying (0 deg),
#: tilted (45 deg) and standing (90 deg); squares and hexagons with a side or a corner
#: towards the palm; all of the circles' areas.
FAMILIES = (
    Family("circle"),
    *(Family("ellipse", aspect, angle) for aspect in (1.5, 2.0) for angle in (0.0, 45.0, 90.0)),
    Family("polygon", sides=4, angle=45.0, label="square, side to the palm"),
    Family("polygon", sides=4, angle=0.0, label="square, corner to the palm"),
    Family("polygon", sides=6, angle=0.0, label="hexagon, side to the palm"),
    Family("polygon", sides=6, angle=30.0, label="hexagon, corner to the palm"),
)


@dataclass(frozen=True)
class FamilyRow:
    """One family at one position error: its best torque ratio and the circle's optimum's loss."""

    family: str
    sigma: float  #: [l]
    best_ratio: float  #: torque ratio of the largest normalised average
    near_best: tuple[float, float]  #: smallest and largest ratio within 95% of it
    at_circle: float  #: normalised average at the circle's best ratio / the family's best [-]
    at_paper: float  #: the same at the paper's tau_r/k_r = 1 [-]
    sizes: int  #: sizes with a range at some ratio (the others count 0 at every ratio)


@dataclass(frozen=True)
class ShapeStudy:
    """Result of :func:`shape_study`: Q per family, sigma, size and ratio, and the rows."""

    families: tuple[Family, ...]
    radii: tuple[float, ...]
    sigmas: tuple[float, ...]
    torque_ratios: tuple[float, ...]
    q: Array = field(repr=False)  #: Q [l/k1], shape (family, sigma, size, ratio)
    parameters: dict[str, Any] = field(default_factory=dict)
    seconds: float = 0.0
    grasps: int = 0

    @property
    def normalised(self) -> Array:
        """The paper's normalised average (Fig. 11(d)), shape (family, sigma, ratio).

        Each size's Q divided by its largest over the ratios, then averaged
        over the sizes; a size with no range at any ratio counts 0, as in
        :mod:`underact.quality` (docs/model.md, *Quality measures*), which
        scales a family's curve but moves neither its best ratio nor any
        value relative to its best.
        """
        top = self.q.max(axis=-1, keepdims=True)
        share = np.where(top > 0, self.q / np.where(top > 0, top, 1.0), 0.0)
        return share.mean(axis=-2)

    def best_ratio(self, family: int, sigma: int) -> float:
        """The torque ratio of the largest normalised average (ties: the smallest); NaN if all 0."""
        curve = self.normalised[family, sigma]
        if not curve.max() > 0:
            return math.nan
        return self.torque_ratios[int(np.argmax(curve))]

    def worst_case(self, sigma: int) -> tuple[float, float]:
        """The ratio of the best worst case over the families, and what it keeps [-].

        Each family's normalised average relative to its own best; the ratio
        whose smallest such value over the families is largest (the paper's
        "best worst case" across sizes, Section 3.1.1, here across shapes;
        ties: the smallest ratio). Families never grasped are left out.
        """
        norm = self.normalised[:, sigma]
        top = norm.max(axis=-1)
        rel = norm[top > 0] / top[top > 0, None]
        if rel.size == 0:
            return math.nan, math.nan
        worst = rel.min(axis=0)
        k = int(np.argmax(worst))
        return self.torque_ratios[k], float(worst[k])

    @property
    def rows(self) -> tuple[FamilyRow, ...]:
        """One row per sigma and family (sigma outer); the circle family is the reference."""
        circle = next(i for i, f in enumerate(self.families) if f.kind == "circle")
        ratios = np.array(self.torque_ratios)
        norm = self.normalised
        paper = int(np.argmin(np.abs(ratios - PAPER_RATIO)))
        out = []
        for s, sigma in enumerate(self.sigmas):
            ref = self.best_ratio(circle, s)
            k_ref = self.torque_ratios.index(ref) if math.isfinite(ref) else None
            for f, family in enumerate(self.families):
                curve = norm[f, s]
                sizes = int(np.sum(self.q[f, s].max(axis=-1) > 0))
                if not curve.max() > 0:
                    out.append(FamilyRow(family.label, sigma, math.nan, (math.nan, math.nan),
                                         math.nan, math.nan, sizes))
                    continue
                top = float(curve.max())
                near = ratios[curve >= 0.95 * top]
                out.append(FamilyRow(
                    family.label, sigma, self.best_ratio(f, s), (float(near.min()), float(near.max())),
                    float(curve[k_ref]) / top if k_ref is not None else math.nan,
                    float(curve[paper]) / top, sizes))
        return tuple(out)

    def to_markdown(self) -> str:
        """One table per position error: each family's best ratio and the circle optimum's loss."""
        circle = next(i for i, f in enumerate(self.families) if f.kind == "circle")
        parts = []
        header = ("family", "best τᵣ/kᵣ", "within 95%", "at the circle's best", "at τᵣ/kᵣ = 1",
                  "sizes grasped")
        rows = self.rows
        for s, sigma in enumerate(self.sigmas):
            ref = self.best_ratio(circle, s)
            robust, kept = self.worst_case(s)
            lowest = min((r.at_circle for r in rows if r.sigma == sigma
                          and math.isfinite(r.at_circle)), default=math.nan)
            body = [(r.family, _fmt(r.best_ratio, ".2g"),
                     f"{r.near_best[0]:.2g}–{r.near_best[1]:.2g}" if math.isfinite(r.near_best[0])
                     else "-", _percent(r.at_circle), _percent(r.at_paper), str(r.sizes))
                    for r in rows if r.sigma == sigma]
            parts.append(f"σ/l = {sigma:g}: the circle's best τᵣ/kᵣ = {_fmt(ref, '.2g')} keeps "
                         f"at least {_percent(lowest)} of every family's best; the best worst "
                         f"case over the families, τᵣ/kᵣ = {_fmt(robust, '.2g')}, keeps at least "
                         f"{_percent(kept)}.\n\n" + _markdown(header, body))
        p = self.parameters
        foot = (f"Paper's hand (25/45°, kᵣ = 1), scenario {p.get('scenario', '1')}, x_t = 0, "
                f"x_c step {p.get('x_c_step', 0.02):g} l; sizes r/l = "
                f"{', '.join(f'{v:g}' for v in self.radii)} (each object of area πr²); torque "
                f"ratios {self.torque_ratios[0]:g}–{self.torque_ratios[-1]:g} "
                f"({len(self.torque_ratios)} values). Quality: the paper's normalised average "
                f"(each size's Q over its best ratio, averaged over the sizes; a size grasped "
                f"from the centre at no ratio counts 0), relative to the family's best. "
                f"{self.grasps:,} grasps in {self.seconds:.0f} s.")
        return "\n\n".join([*parts, foot])

    def to_dict(self) -> dict[str, Any]:
        """Parameters, Q on the whole grid, the rows and the version (JSON-ready)."""
        return {"underact_version": __version__, "study": "shapes",
                "parameters": {**self.parameters, "radii": list(self.radii),
                               "sigmas": list(self.sigmas),
                               "torque_ratios": list(self.torque_ratios),
                               "families": [f.__dict__ for f in self.families]},
                "q": self.q.tolist(), "normalised": self.normalised.tolist(),
                "rows": [r.__dict__ for r in self.rows], "grasps": self.grasps,
                "seconds": self.seconds}


def shape_study(radii: Sequence[float] = SHAPE_RADII, sigmas: Sequence[float] = SHAPE_SIGMAS,
                torque_ratios: Sequence[float] = TORQUE_RATIOS,
                families: Sequence[Family] = FAMILIES, *, x_c_step: float = 0.02,
                scenario: str = "1") -> ShapeStudy:
    """Does the paper's optimum carry over to other convex objects? (Section 4)

    For the paper's hand (25/45 deg, ``k_r = 1``) at each torque ratio, the
    quality ``Q`` of :func:`underact.objectset.set_quality` of each object
    (one per family and size, aimed at the centre, ``x_t = 0``), then the
    paper's normalised average over the sizes (Fig. 11(d): each size's Q
    over its largest on the ratio grid). Per family and ``sigma``: the best
    ratio and what the circle's best ratio (and the paper's 1.0) keeps of
    the family's best normalised average.

    Parameters
    ----------
    radii : sizes: radii r/l of the circles of equal area [l].
    sigmas : standard deviations sigma/l of the object position [l].
    torque_ratios : the grid of tau_r/k_r [-], increasing.
    families : the object families; a circle family is added first if
        there is none (the reference).
    x_c_step : offset grid step of the range [l].
    scenario : grasp scenario (Section 2.2).

    Returns
    -------
    ShapeStudy
        ``.q``, ``.normalised``, ``.rows``, ``.to_markdown()``, ``.to_dict()``.
    """
    radii = _floats("radii", radii, "object_radius")
    sigmas = _floats("sigmas", sigmas, "sigma")
    ratios = _floats("torque_ratios", torque_ratios, "torque_ratio", low=2)
    if list(ratios) != sorted(ratios):
        raise InvalidParameterError("torque_ratios", torque_ratios, "increasing numbers")
    families = tuple(families)
    if not all(isinstance(f, Family) for f in families):
        raise InvalidParameterError("families", families, "Family objects")
    if not any(f.kind == "circle" for f in families):
        families = (Family("circle"), *families)
    start = time.perf_counter()
    q = np.zeros((len(families), len(sigmas), len(radii), len(ratios)))
    grasps = 0
    hands = [Hand.symmetric(Finger(torque_ratios=(t,))) for t in ratios]
    for f, family in enumerate(families):
        for k, r in enumerate(radii):
            shape = family.shape(r)
            for j, hand in enumerate(hands):
                runs: dict[RunKey, ObjectRun] = {}  # the grasps do not depend on sigma
                for s, sigma in enumerate(sigmas):
                    result = set_quality(hand, shape, sigma, scenario=scenario, x_c_step=x_c_step,
                                         runs=runs)
                    q[f, s, k, j] = result.value
                grasps += sum(run.x.size for run in runs.values())
    return ShapeStudy(families, radii, sigmas, ratios, q,
                      {"x_c_step": x_c_step, "scenario": scenario, "x_t": 0.0,
                       "hand": "paper (25/45 deg, k_r = 1)"}, time.perf_counter() - start, grasps)


# --- Command line ----------------------------------------------------------------------------

#: Arguments of ``--quick``: a run of seconds, for a smoke test.
QUICK: Mapping[str, Mapping[str, Any]] = {
    "asymmetry": {"radii": (0.4, 0.6, 0.8), "sigmas": (0.3,), "targets": (0.0, 0.4),
                  "coarse": 8, "refine": 8},
    "shapes": {"radii": (0.3, 0.5, 0.7), "sigmas": (0.5,), "torque_ratios": (0.5, 1.0, 2.0, 3.0),
               "families": (FAMILIES[0], FAMILIES[4], FAMILIES[7])},
}


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m underact.studies [asymmetry|shapes] [--quick] [--json FILE]``: print the tables."""
    parser = argparse.ArgumentParser(prog="python -m underact.studies",
                                     description="Two questions the paper leaves open (Section 4).")
    parser.add_argument("study", choices=("asymmetry", "shapes"))
    parser.add_argument("--quick", action="store_true", help="a small run of seconds")
    parser.add_argument("--json", metavar="FILE", help="also write the record (parameters, "
                                                       "results, version) as JSON")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="asymmetry: workers of each search's grasps (default 1)")
    parser.add_argument("--backend", choices=BACKENDS, default=None,
                        help="asymmetry: where the grasps run (default: process with --jobs "
                             "above 1, else serial)")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs = {args.jobs} is invalid: an integer >= 1")
    kwargs = dict(QUICK[args.study]) if args.quick else {}
    if args.study == "asymmetry":
        kwargs.update(jobs=args.jobs, progress=None,
                      backend=args.backend or ("process" if args.jobs > 1 else "serial"))
    result: AsymmetryStudy | ShapeStudy = (asymmetry_study(**kwargs) if args.study == "asymmetry"
                                           else shape_study(**kwargs))
    print(result.to_markdown())
    if args.json:
        from .io import write_json

        write_json(result.to_dict(), args.json)
    return 0


__all__ = ["ASYMMETRY_RADII", "ASYMMETRY_SIGMAS", "ASYMMETRY_TARGETS", "FAMILIES", "FINGER2",
           "SHAPE_RADII", "SHAPE_SIGMAS", "TORQUE_RATIOS", "AsymmetryRow", "AsymmetryStudy",
           "Family", "FamilyRow", "Found", "ShapeStudy", "asymmetric_space", "asymmetry_study",
           "equal_area_polygon", "main", "shape_study", "symmetric_space"]


if __name__ == "__main__":
    sys.exit(main())
