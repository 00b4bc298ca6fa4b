"""Sets of objects with their frequencies, and a hand's quality on a set (Section 3.1.1).

The paper weighs each grasp by a normal distribution of the object position
(mean the target ``x_t``, standard deviation ``sigma``) and judges a torque
ratio per object size; averaging over sizes "could be replaced by an average
weighted by the distribution of the expected object size, if known" (Section
3.1.1). :class:`ObjectSet` is that distribution: shapes with frequencies.
:func:`set_quality` is a hand's quality on it: per object, the successful
range, ``Q_xcmax``, ``Q_FRu`` and ``Q`` of :mod:`underact.core.quality`; for
the set, their mean weighted by the frequencies.

**Choices.**

* **The range of any hand.** For a mirror-symmetric hand (equal fingers) and
  an object symmetric about its vertical axis (a circle, an upright ellipse, a
  polygon that is its own mirror image: :func:`mirror_symmetric`) the
  range is the paper's: ``x_cmax`` is the end of the contiguous run of
  accepted grasps from the centre, the interval ``[-x_cmax, x_cmax]``, from
  the grasps at ``x_c >= 0`` (mirror symmetry holds exactly in the engine).
  For any other hand or object the range is the contiguous run of accepted grasps on
  both sides that contains the centre ``x_c = 0``, ``[x_lo, x_hi]``, each end
  found on its own; ``Q_xcmax`` is the probability of that interval and
  ``Q_FRu`` integrates the hand's own forces on both sides (no mirror fold).
  The run contains the centre, not the target: as a hand becomes symmetric
  the measure becomes the paper's for every target (the paper's targets
  reach 0.85 l, outside some ranges), and the target enters through the
  Gaussian only. A hand whose centre fails has no range (``Q = 0``), as in
  the paper.
* **Which grasps are in the range.** ``range_rule="envelope"`` (the default of
  :func:`underact.quality.quality`): successful or force-limited grasps;
  ``"strict"``: successful only (OPEN-QUESTIONS 7).
* **Only the grasps that matter.** The measures depend on the grasps inside
  the run and on where it ends, so offsets are simulated outward from the
  centre in blocks of :data:`BLOCK` until the first rejected grasp on each
  side; the values are those of a sweep over the whole grid (tested against
  :func:`underact.sweep.sweep` and :func:`underact.quality.quality`).
* **Range against force.** ``range_weight=None`` is the paper's
  ``Q = Q_xcmax / Q_FRu``; a number ``w`` in [0, 1] gives
  ``Q_w = Q_xcmax^(2w) / Q_FRu^(2(1-w))``
  (:func:`underact.core.quality.blended_quality`): ``w = 1/2`` is ``Q``,
  ``w -> 1`` favours range (massive objects, Section 4), ``w -> 0`` low force.
* **The set's value** is ``sum_i w_i Q_i`` with the normalised frequencies
  ``w_i``, as the paper suggests for a known size distribution (not its
  normalised average, which needs the best design of each size first).
"""

from __future__ import annotations

import math
from collections.abc import Callable, MutableMapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import __version__
from .backends import deferring_signals
from .core import quality as cq
from .core import shapes
from .core.options import CONTACT_LAWS, check_option
from .core.outcomes import Outcome, is_enveloped, robust_outcome
from .design import Hand
from .errors import InvalidParameterError
from .hands import grasps, hand_attrs
from .objects import Circle, Shape, as_shape, parse_shape
from .quality import RANGE_RULES
from .validation import LIMITS, check, check_targets

Array = NDArray[np.float64]

#: Offsets simulated per call while following a run outward from the centre.
BLOCK = 8


def _shape(value: Any) -> Shape:
    """A shape from a shape, a radius or a ``parse_shape`` text."""
    return parse_shape(value) if isinstance(value, str) else as_shape(value)


@dataclass(frozen=True)
class ObjectSet:
    """Objects to grasp and how often each comes: shapes with normalised weights.

    Parameters
    ----------
    objects : sequence of shapes (:mod:`underact.objects`), radii (circles)
        or shape texts (``"ellipse:0.5,0.3"``), at least one.
    weights : their frequencies [-], positive and finite, one per object;
        normalised to sum to 1. Default: equal.

    Examples
    --------
    >>> s = ObjectSet([0.4, 0.6], [1, 3])
    >>> s.weights
    (0.25, 0.75)
    """

    objects: tuple[Shape, ...]
    weights: tuple[float, ...] = field(default=())

    def __post_init__(self) -> None:
        try:
            objects = tuple(_shape(o) for o in self.objects)
        except TypeError:
            raise InvalidParameterError("objects", self.objects, "a sequence of shapes or radii") from None
        if not objects:
            raise InvalidParameterError("objects", self.objects, "at least one object")
        raw = (1.0,) * len(objects) if len(self.weights) == 0 else self.weights
        try:
            weights = [check("object_weight", w, as_name="weights") for w in raw]
        except TypeError:
            raise InvalidParameterError("weights", self.weights, "a sequence of positive numbers") from None
        if len(weights) != len(objects):
            raise InvalidParameterError("weights", self.weights,
                                        f"{len(objects)} numbers, one per object")
        try:
            total = math.fsum(weights)
        except OverflowError:  # finite weights whose sum exceeds the largest float: scale them first
            top = max(weights)
            weights = [w / top for w in weights]
            total = math.fsum(weights)
        object.__setattr__(self, "objects", objects)
        object.__setattr__(self, "weights", tuple(w / total for w in weights))

    @classmethod
    def from_sizes(cls, radii: ArrayLike, weights: ArrayLike | None = None) -> ObjectSet:
        """Circles of ``radii`` [l] with ``weights`` (default equal)."""
        r = np.atleast_1d(np.asarray(radii, dtype=float))
        w = () if weights is None else tuple(np.atleast_1d(np.asarray(weights, dtype=float)))
        return cls(tuple(Circle(float(v)) for v in r), w)

    @classmethod
    def single(cls, shape: Shape | float | str) -> ObjectSet:
        """One object, weight 1."""
        return cls((_shape(shape),))

    @classmethod
    def from_distribution(cls, low: float, high: float, n: int = 5, *,
                          distribution: str | Callable[[Array], ArrayLike] = "uniform",
                          mean: float | None = None, std: float | None = None) -> ObjectSet:
        """Circles whose radius follows a distribution, discretised into ``n`` sizes.

        The sizes are ``n`` equally spaced radii on ``[low, high]`` [l]; each
        weight is the density at its radius (the midpoint rule on that grid).

        Parameters
        ----------
        low, high : float
            Smallest and largest radius [l], ``low <= high`` (equal with ``n = 1``).
        n : int
            Number of sizes, >= 1.
        distribution : {"uniform", "normal"} or callable
            ``"uniform"``: equal weights. ``"normal"``: the normal density of
            ``mean`` (default the middle of the interval) and ``std`` (default a
            quarter of its width), truncated to ``[low, high]``. A callable:
            the density at an array of radii (e.g. ``scipy.stats.lognorm(0.3).pdf``).
        mean, std : float, optional
            Of ``"normal"`` [l]; ``std > 0``.
        """
        low = check("object_radius", low, as_name="low")
        high = check("object_radius", high, as_name="high")
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise InvalidParameterError("n", n, "an integer >= 1")
        if high < low or (high == low and n > 1):
            raise InvalidParameterError("high", high, f"> low = {low:g} [l] (or equal with n = 1)")
        r = np.linspace(low, high, int(n))
        if distribution == "uniform":
            density: ArrayLike = np.ones_like(r)
        elif distribution == "normal":
            mu = 0.5 * (low + high) if mean is None else check("object_radius", mean, as_name="mean")
            sd = 0.25 * (high - low) if std is None else float(std)
            if not (math.isfinite(sd) and sd > 0):
                raise InvalidParameterError("std", std, "a finite number > 0 [l] "
                                            "(give std when low == high)")
            density = np.exp(-0.5 * ((r - mu) / sd) ** 2)
        elif callable(distribution):
            density = distribution(r)
        else:
            raise InvalidParameterError("distribution", distribution,
                                        "uniform, normal or a density function of the radius")
        d = np.asarray(density, dtype=float)
        if d.shape != r.shape or not np.all(np.isfinite(d) & (d > 0)):
            raise InvalidParameterError("distribution", distribution,
                                        "a density positive and finite at every radius of [low, high]")
        return cls.from_sizes(r, d)

    def __len__(self) -> int:
        return len(self.objects)

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(o.label for o in self.objects)

    def to_dict(self) -> dict[str, Any]:
        """The objects (label, kind, parameters) and their weights."""
        return {"objects": [{"label": o.label, "kind": int(o.kind), "params": o.params.tolist()}
                            for o in self.objects],
                "weights": list(self.weights)}


def parse_objects(text: str) -> list[Shape]:
    """Shapes of a command-line list: ``circle:0.4,circle:0.6``, ``0.4,0.6``, ``ellipse:0.5,0.3;0.4``.

    ``;`` always separates objects. Within a part, ``,`` separates objects
    too, except that the numbers after an ellipse or polygon (up to three)
    are its parameters: ``ellipse:0.5,0.3,0.4`` is one ellipse turned by
    0.4 deg; write ``ellipse:0.5,0.3;0.4`` for an ellipse and a circle.
    """
    items: list[str] = []
    for part in str(text).split(";"):
        current: list[str] = []
        for token in part.split(","):
            token = token.strip()
            if not token:
                raise InvalidParameterError("objects", text, "a list of shapes like circle:0.4,circle:0.6")
            kind = token.partition(":")[0].strip().lower() if ":" in token else ""
            takes_more = bool(current) and current[0].partition(":")[0].strip().lower() in \
                ("ellipse", "polygon") and len(current) < 3
            if kind or not takes_more:
                if current:
                    items.append(",".join(current))
                current = [token]
            else:
                current.append(token)
        if current:
            items.append(",".join(current))
    return [parse_shape(item) for item in items]


# --- Quality of a hand on a set --------------------------------------------------------------


@dataclass(frozen=True)
class ObjectQuality:
    """Quality measures of one object of the set (Section 3.1.1)."""

    label: str
    weight: float  #: normalised frequency [-]
    x_lo: float  #: lower end of the successful range [l]; NaN when there is none
    x_hi: float  #: upper end [l] (the paper's x_cmax when one-sided); NaN when none
    q_range: float  #: Q_xcmax [-]
    q_force: float  #: Q_FRu [k1/l]; NaN when there is no range
    q: float  #: Q [l/k1], or the blend of ``range_weight``
    grasps: int  #: grasps simulated for it
    truncated: bool = False  #: the run reached the end of the offset grid (|x_c| < 4 l)
    one_sided: bool = True  #: the paper's range from x_c >= 0 (hand and object mirror symmetric)

    @property
    def width(self) -> float:
        """Width of the successful range ``x_hi - x_lo`` [l]; 0 when there is none."""
        return 0.0 if math.isnan(self.x_lo) else self.x_hi - self.x_lo

    def to_dict(self) -> dict[str, Any]:
        return {k: _json(v) for k, v in self.__dict__.items()}


def _json(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@dataclass(frozen=True)
class SetQuality:
    """A hand's quality on an object set: per-object measures and the set's value.

    ``value`` is the weighted mean of the objects' ``q``; ``q_range`` the
    weighted mean of ``Q_xcmax``, the probability that an object drawn from
    the set, placed with the Gaussian error, lies in its range.
    """

    hand: Hand
    object_set: ObjectSet
    sigma: float  #: [l]
    x_t: float  #: target [l]
    scenario: str
    x_c_step: float  #: [l]
    range_weight: float | None
    range_rule: str
    symmetric: bool  #: every object had the paper's one-sided range
    per_object: tuple[ObjectQuality, ...]
    value: float  #: weighted mean of Q (or of the blend) over the objects
    q_range: float  #: weighted mean of Q_xcmax [-]
    contact_law: str = "skin"  #: the engine's contact law, or "robust" (success under both)

    @property
    def grasps(self) -> int:
        """Grasps simulated."""
        return sum(o.grasps for o in self.per_object)

    def table(self) -> str:
        """The per-object measures as a text table."""
        q = "Q" if self.range_weight is None else f"Q_w (w = {self.range_weight:g})"
        rows = [("object", "weight", "x_lo/l", "x_hi/l", "Q_xcmax", "Q_FRu", q)]
        for o in self.per_object:
            rows.append((o.label, f"{o.weight:.3g}", _f(o.x_lo), _f(o.x_hi), f"{o.q_range:.4f}",
                         _f(o.q_force, ".4g"), f"{o.q:.4g}"))
        rows.append(("set (weighted mean)", "1", "", "", f"{self.q_range:.4f}", "", f"{self.value:.4g}"))
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        return "\n".join("  ".join(c.rjust(w) if i else c.ljust(w)
                                   for i, (c, w) in enumerate(zip(r, widths, strict=True)))
                         for r in rows)

    def to_dict(self) -> dict[str, Any]:
        """Parameters, per-object table and set value, with the package version (JSON-ready)."""
        return {"underact_version": __version__, "hand": hand_attrs(self.hand),
                "object_set": self.object_set.to_dict(), "sigma": self.sigma, "x_t": self.x_t,
                "scenario": self.scenario, "x_c_step": self.x_c_step,
                "range_weight": self.range_weight, "range_rule": self.range_rule,
                "contact_law": self.contact_law,
                "symmetric": self.symmetric, "value": _json(self.value),
                "q_range": _json(self.q_range), "grasps": self.grasps,
                "per_object": [o.to_dict() for o in self.per_object]}


def _f(value: float, spec: str = ".3f") -> str:
    return "none" if not math.isfinite(value) else format(value, spec)


def offsets(step: float, count: int) -> Array:
    """The first ``count`` grid offsets ``0, step, 2 step ...`` [l], as :func:`underact.parameters.dollar_howe_2011.offsets`."""
    return np.round(np.arange(count) * step, 10)


def _last_index(step: float) -> int:
    """Largest ``k`` with ``k step`` inside the offset limit ``|x_c| < 4`` l."""
    k = math.floor(4.0 / step)
    while k > 0 and not LIMITS["object_offset"].ok(np.asarray(offsets(step, k + 1)[-1])):
        k -= 1
    return k


def mirror_symmetric(shape: Shape, directions: int = 90) -> bool:
    """Whether ``shape`` is its own mirror image in ``x -> -x`` about its reference point.

    A convex shape is fixed by its support function ``h(d)``; it is mirror
    symmetric when ``h(dx, dy) = h(-dx, dy)`` in every direction, checked on
    ``directions`` directions to 1e-12 of its size. A circle always is; an
    ellipse when its axes are horizontal and vertical; a square at 0 or 45 deg.
    """
    if isinstance(shape, Circle):
        return True
    p = shape.params
    t = np.linspace(0.0, 2.0 * np.pi, directions, endpoint=False)
    h = np.array([shapes.support(shape.kind, p, math.cos(a), math.sin(a)) for a in t])
    g = np.array([shapes.support(shape.kind, p, -math.cos(a), math.sin(a)) for a in t])
    return bool(np.all(np.abs(h - g) <= 1e-12 * max(1.0, float(np.abs(h).max()))))


def _accept(outcome: NDArray[np.int8], rule: str) -> NDArray[np.bool_]:
    return outcome == Outcome.SUCCESS if rule == "strict" else is_enveloped(outcome)


#: Contact laws of :func:`set_quality`: each of the engine's, or ``robust`` (both at once).
SET_LAWS = (*CONTACT_LAWS, "robust")


def _law_grasps(hand: Hand, shape: Shape, x: Array, scenario: str,
                law: str) -> tuple[NDArray[np.int8], Array]:
    """Outcomes and forces of grasps at ``x`` under one contact law, or judged under both
    (``robust``: :func:`underact.core.outcomes.robust_outcome`, the larger force)."""
    if law != "robust":
        batch = grasps(hand, shape, x, scenario, contact_law=law)
        return batch.outcome, batch.max_force
    skin, creep = (grasps(hand, shape, x, scenario, contact_law=k) for k in CONTACT_LAWS)
    return robust_outcome(skin.outcome, creep.outcome), np.fmax(skin.max_force, creep.max_force)


def _side(hand: Hand, shape: Shape, scenario: str, step: float, sign: float, first: int,
          rule: str, law: str) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Grasps at ``sign * k step`` for ``k = first, first + 1, ...`` up to the first rejected one.

    Returns the offsets, forces and acceptance of every grasp simulated (the
    last one rejected unless the grid ended).
    """
    last = _last_index(step)
    xs: list[Array] = []
    fs: list[Array] = []
    ok: list[NDArray[np.bool_]] = []
    k = first
    while k <= last:
        stop = min(k + BLOCK, last + 1)
        x = sign * offsets(step, stop)[k:]
        with deferring_signals():  # a signal stops the search after this kernel call
            outcome, force = _law_grasps(hand, shape, x, scenario, law)
        accepted = _accept(outcome, rule)
        xs.append(x)
        fs.append(force)
        ok.append(accepted)
        if not accepted.all():
            break
        k = stop
    if not xs:
        return np.empty(0), np.empty(0), np.empty(0, dtype=bool)
    return np.concatenate(xs), np.concatenate(fs), np.concatenate(ok)


def _blend(q_range: Array, q_force: Array, range_weight: float | None) -> float:
    q = cq.overall_quality(q_range, q_force) if range_weight is None else \
        cq.blended_quality(q_range, q_force, range_weight)
    return float(np.asarray(q).reshape(-1)[0])


@dataclass(frozen=True)
class ObjectRun:
    """The grasps of one object on one hand that its range measures read (:func:`object_run`).

    The offsets in increasing order, with each grasp's largest force and
    acceptance; the first ``negative`` grasps are those of the side
    ``x_c < 0`` (none for a one-sided run).
    """

    x: Array  #: offsets x_c/l [l]
    force: Array  #: largest unbalanced force of each grasp [k1/l]
    ok: NDArray[np.bool_]  #: accepted by the range rule
    negative: int  #: grasps at x_c < 0, the first ones
    one_sided: bool  #: the paper's run from the centre, x_c >= 0 only


#: What a run depends on: (hand, shape, scenario, x_c_step [l], range rule, contact law,
#: one-sided); not the position error or the target, so designs that differ only there,
#: and searches of other errors, share it.
RunKey = tuple[Hand, Shape, str, float, str, str, bool]


def object_run(key: RunKey) -> ObjectRun:
    """Simulate the run of one object on one hand (a pure, picklable task).

    One-sided: the grasps at ``x_c = 0, step, ...`` up to the first rejected
    one. Both sides: that, and when the centre is accepted the same towards
    ``-x_c`` from ``-step``.
    """
    hand, shape, scenario, step, rule, law, one_sided = key
    xp, fp, okp = _side(hand, shape, scenario, step, 1.0, 0, rule, law)
    if one_sided or not (okp.size and okp[0]):
        return ObjectRun(xp, fp, okp, 0, one_sided)
    xn, fn, okn = _side(hand, shape, scenario, step, -1.0, 1, rule, law)
    return ObjectRun(np.concatenate([xn[::-1], xp]), np.concatenate([fn[::-1], fp]),
                     np.concatenate([okn[::-1], okp]), int(xn.size), False)


def _object_quality(run: ObjectRun, label: str, weight: float, sigma: float, x_t: float,
                    range_weight: float | None) -> ObjectQuality:
    """The measures of one object from its run: the paper's from the centre (one-sided),
    else those of the run of accepted grasps that contains the centre."""
    x, force, ok = run.x, run.force, run.ok
    if run.one_sided:
        n_run = cq.run_length(ok)
        x_cmax = float(cq.largest_contiguous_range(ok, x))
        q_force = cq.force_quality(force, n_run, x, x_t, sigma)
        q_range = cq.range_quality(x_cmax, x_t, sigma)
        return ObjectQuality(label, weight, -x_cmax, x_cmax, float(q_range.reshape(-1)[0]),
                             float(q_force.reshape(-1)[0]), _blend(q_range, q_force, range_weight),
                             int(x.size), bool(ok.all()), True)
    start, stop = cq.contiguous_run(ok, run.negative)
    x_lo, x_hi = (float(x[start]), float(x[stop - 1])) if stop > start else (math.nan, math.nan)
    q_range = cq.interval_range_quality(x_lo, x_hi, x_t, sigma)
    q_force = cq.interval_force_quality(force, x, start, stop, x_t, sigma)
    okn, okp = ok[:run.negative], ok[run.negative:]
    truncated = bool(stop > start and ((okp.size and okp.all()) or (okn.size and okn.all())))
    return ObjectQuality(label, weight, x_lo, x_hi, float(q_range), float(q_force),
                         _blend(q_range, q_force, range_weight), int(x.size), truncated, False)


def _as_set(object_set: ObjectSet | Sequence[Shape | float] | Shape | float) -> ObjectSet:
    if isinstance(object_set, ObjectSet):
        return object_set
    if isinstance(object_set, Sequence) and not isinstance(object_set, str):
        return ObjectSet(tuple(_shape(o) for o in object_set))
    return ObjectSet.single(object_set)


def run_keys(hand: Hand, object_set: ObjectSet | Sequence[Shape | float] | Shape | float, *,
             scenario: str = "1", x_c_step: float = 0.02, range_rule: str = "envelope",
             symmetric: bool | None = None, contact_law: str = "skin") -> list[RunKey]:
    """The runs :func:`set_quality` reads, one per object (arguments as there, checked).

    Raises
    ------
    InvalidParameterError
        For a parameter outside its range (naming it).
    """
    object_set = _as_set(object_set)
    check_option("scenario", scenario)
    step = check("x_c_step", x_c_step)
    if range_rule not in RANGE_RULES:
        raise InvalidParameterError("range_rule", range_rule, f"one of {', '.join(RANGE_RULES)}")
    if contact_law not in SET_LAWS:
        raise InvalidParameterError("contact_law", contact_law, f"one of {', '.join(SET_LAWS)}")
    sides = [hand.symmetric_hand and mirror_symmetric(o) for o in object_set.objects]
    if symmetric is not None:
        if symmetric and not all(sides):
            raise InvalidParameterError("symmetric", symmetric, "False or None for a hand whose "
                                        "fingers differ or an object that is not its mirror image")
        sides = [bool(symmetric)] * len(sides)
    return [(hand, shape, scenario, step, range_rule, contact_law, one)
            for shape, one in zip(object_set.objects, sides, strict=True)]


def cached_run(key: RunKey, runs: MutableMapping[RunKey, ObjectRun] | None) -> ObjectRun:
    """The run of ``key`` from ``runs``, simulated and stored there when missing."""
    if runs is None:
        return object_run(key)
    run = runs.get(key)
    if run is None:
        run = runs[key] = object_run(key)
    return run


def set_quality(hand: Hand, object_set: ObjectSet | Sequence[Shape | float] | Shape | float,
                sigma: float, *, x_t: float = 0.0, scenario: str = "1", x_c_step: float = 0.02,
                range_weight: float | None = None, range_rule: str = "envelope",
                symmetric: bool | None = None, contact_law: str = "skin",
                runs: MutableMapping[RunKey, ObjectRun] | None = None) -> SetQuality:
    """Quality of ``hand`` on a set of objects under a Gaussian position error (Section 3.1.1).

    Parameters
    ----------
    hand : Hand
        Any two-finger hand (:class:`underact.design.Hand`).
    object_set : ObjectSet, or objects (shapes or radii), or one object
        The objects and their frequencies (equal for a plain sequence).
    sigma : float
        Standard deviation ``sigma/l`` of the object position [l], in [0.001, 1000].
    x_t : float
        Target position ``x_t/l`` [l], the mean of the position; on the hand
        (``|x_t|`` at most its reach at rest).
    scenario : str
        Grasp scenario (Section 2.2): ``"1"``, ``"1a"`` (no travel), ``"2"``, ``"2b"``.
    x_c_step : float
        Step of the offset grid [l], in [0.001, 0.5]; the grid is ``k x_c_step``
        on both sides of the centre. The range ends are on this grid.
    range_weight : float, optional
        None: the paper's ``Q``. ``w`` in [0, 1]: ``Q_xcmax^(2w) / Q_FRu^(2(1-w))``
        (``w = 1/2`` is ``Q``; larger ``w`` favours range, as for massive objects).
    range_rule : {"envelope", "strict"}
        Grasps inside the range: enveloped (success or force limit) or successful only.
    symmetric : bool, optional
        Use the paper's one-sided range; default for each object whether
        the hand (``hand.symmetric_hand``) and the object
        (:func:`mirror_symmetric`) are mirror symmetric. ``False`` evaluates
        both sides for every object (for symmetric ones the same values to
        rounding, twice the grasps); ``True`` requires both symmetric.
    contact_law : {"skin", "creep", "robust"}
        The engine's tangential contact law, or ``robust``: a grasp counts only
        if it succeeds under both (friction-robust success, twice the grasps).
    runs : mutable mapping, optional
        Runs already simulated (:func:`run_keys` to :class:`ObjectRun`), e.g. a
        dict shared by the designs of a search: a run found there is not
        simulated again, a new one is stored. The values are those without it.

    Returns
    -------
    SetQuality
        Per-object ``x_lo``, ``x_hi``, ``Q_xcmax``, ``Q_FRu``, ``Q`` and the
        set's weighted means.

    Raises
    ------
    InvalidParameterError
        For a parameter outside its range (naming it).
    """
    object_set = _as_set(object_set)
    sigma = check("sigma", sigma)
    x_t = float(check_targets(x_t, hand.reach, "x_t")[0])
    weight = None if range_weight is None else check("range_weight", range_weight)
    keys = run_keys(hand, object_set, scenario=scenario, x_c_step=x_c_step, range_rule=range_rule,
                    symmetric=symmetric, contact_law=contact_law)
    per_object = tuple(_object_quality(cached_run(key, runs), shape.label, w, sigma, x_t, weight)
                       for key, shape, w in zip(keys, object_set.objects, object_set.weights,
                                                strict=True))
    w = np.array(object_set.weights)
    value = float(w @ np.array([o.q for o in per_object]))
    q_range = float(w @ np.array([o.q_range for o in per_object]))
    return SetQuality(hand, object_set, sigma, x_t, scenario, check("x_c_step", x_c_step), weight,
                      range_rule, all(key[6] for key in keys), per_object, value, q_range, contact_law)


__all__ = ["BLOCK", "ObjectQuality", "ObjectRun", "ObjectSet", "RunKey", "SetQuality", "cached_run",
           "mirror_symmetric", "object_run", "parse_objects", "run_keys", "set_quality"]
