"""Design search: the hand that grasps an object set best under a position error.

The paper chooses one design variable, the torque ratio, by inspecting the
quality ``Q`` over a grid (Figs. 11, 12). :func:`optimise` searches several
at once for the best set quality (:func:`underact.objectset.set_quality`):
the torque ratio ``tau_r/k_r``, the rest angles, the stiffness ratio
``k_r``, the distal/proximal link-length ratio, the palm width and the
target ``x_t``. A :class:`DesignSpace` holds their bounds (a variable is
fixed where its bounds are equal) and builds the hand of a design: mirror
symmetric by default, or with finger 2's own torque ratio, rest angles,
stiffness and link ratios (:data:`FINGER2_VARIABLES`, each tied to finger
1's unless given bounds), the asymmetric hands the paper's Discussion asks
about.

**The search.**

0. **Initial** (optional): designs given by the caller, e.g. a previous
   optimum, evaluated first.
1. **Coarse**: ``coarse`` points of a scrambled Sobol sequence (seeded) over
   the free variables, scaled to the unit cube.
2. **Local**: Nelder-Mead (or Powell) within the bounds, from the best
   ``starts`` initial or coarse points, at most ``refine`` evaluations in all.
3. The result is the best design evaluated in any stage (ties: the
   first), so it is at least as good as every initial and coarse point, and
   as the paper's design when that lies in the space (it is evaluated first).

*The objective is piecewise constant in places.* The range ends lie on the
``x_c`` grid and outcomes switch at thresholds, so ``Q_xcmax`` moves in
steps and a design can sit on a plateau. The search copes by (a) never
using derivatives (Nelder-Mead and Powell only compare values), (b) starting
the local simplex at the size of the coarse sample spacing, not an
infinitesimal one, so its first steps cross plateaus, (c) starting from
several coarse points, and (d) keeping the best point seen rather than the
local method's last one. A local method that finds only equal values stops
there; a finer ``x_c_step`` makes the steps smaller at the cost of more
grasps. Evaluations are cached, so a repeated point costs nothing, and so are
the grasps of each hand and object (:class:`underact.objectset.ObjectRun`),
which do not depend on the target or ``sigma``: designs that differ only in
their target, and searches that pass the same ``runs``, simulate them once.

**Where the grasps run.** A batch of runs (the initial designs, the coarse
sample) is cut into a few tasks per worker of the sweep backends (this
process, local processes, Dask), started once per search; a refinement step,
one design's few runs, is simulated in this process (:data:`MIN_PARALLEL_RUNS`).
The values do not depend on where they ran.

Designs that are not hands (fingers that cross at rest) or whose target is
off the hand have quality 0 and are recorded as infeasible.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Iterator, Mapping, MutableMapping, Sequence
from concurrent.futures import wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import closing
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize
from scipy.stats import qmc

from . import __version__
from .backends import (
    JOIN_TIMEOUT,
    POLL,
    check_stop,
    process_pool,
    run_tasks,
    terminate_pool,
)
from .backends import _dask_client as dask_client
from .backends import _quiet_dask as quiet_dask
from .core.options import check_option
from .design import Finger, Hand
from .errors import InvalidParameterError, UnderactError
from .objectset import (
    SET_LAWS,
    ObjectRun,
    ObjectSet,
    RunKey,
    SetQuality,
    object_run,
    run_keys,
    set_quality,
)
from .parameters import dollar_howe_2011 as paper
from .progress import progress_bar
from .quality import RANGE_RULES
from .validation import LIMITS, check, check_engine, check_targets

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Variable:
    """One design variable: its limit (:data:`underact.validation.LIMITS`), unit and paper value."""

    name: str
    limit: str  #: key of LIMITS
    symbol: str  #: as printed
    units: str  #: "" for dimensionless
    paper: float  #: the paper's value (Section 2, Table 1)


#: The design variables, in the order of :class:`DesignSpace`.
VARIABLES: dict[str, Variable] = {v.name: v for v in (
    Variable("torque_ratio", "torque_ratio", "tau_r/k_r", "", 1.0),
    Variable("rest_proximal", "phi1", "phi1", "deg", paper.REST_ANGLES_DEG[0]),
    Variable("rest_distal", "phi2", "phi2", "deg", paper.REST_ANGLES_DEG[1]),
    Variable("stiffness_ratio", "stiffness_ratio", "k_r", "", paper.STIFFNESS_RATIO),
    Variable("link_ratio", "link_lengths", "l2/l1", "", 1.0),
    Variable("palm_width", "palm_width", "w/l", "l", 0.0),
    Variable("target", "x_t", "x_t/l", "l", 0.0),
)}

#: Finger 2's own variables of an asymmetric hand (finger 2 in its mirrored frame, as
#: :class:`underact.design.Hand`); each is tied to the finger-1 variable of :data:`TIED`
#: unless a :class:`DesignSpace` gives it bounds.
FINGER2_VARIABLES: dict[str, Variable] = {v.name: v for v in (
    Variable("torque_ratio2", "torque_ratio", "tau_r/k_r (finger 2)", "", 1.0),
    Variable("rest_proximal2", "phi1", "phi1 (finger 2)", "deg", paper.REST_ANGLES_DEG[0]),
    Variable("rest_distal2", "phi2", "phi2 (finger 2)", "deg", paper.REST_ANGLES_DEG[1]),
    Variable("stiffness_ratio2", "stiffness_ratio", "k_r (finger 2)", "", paper.STIFFNESS_RATIO),
    Variable("link_ratio2", "link_lengths", "l2/l1 (finger 2)", "", 1.0),
)}

#: The finger-1 variable that each finger-2 variable equals while tied.
TIED: dict[str, str] = {name: name[:-1] for name in FINGER2_VARIABLES}

_ALL: dict[str, Variable] = {**VARIABLES, **FINGER2_VARIABLES}

#: The paper's design (25/45 deg, tau_r/k_r = 1, k_r = 1, equal links, one base joint,
#: aimed at the centre); its finger 2 is finger 1's (:func:`paper_value`).
PAPER_DESIGN: dict[str, float] = {name: v.paper for name, v in VARIABLES.items()}


def paper_value(name: str) -> float:
    """The paper design's value of any design variable, finger 2's included."""
    return _ALL[name].paper if name in _ALL else PAPER_DESIGN[name]

Bounds = tuple[float, float]


def _bounds(name: str, value: Any) -> Bounds:
    """``(lower, upper)`` from a pair or one number (fixed), each inside the variable's limit."""
    limit = LIMITS[_ALL[name].limit]
    allowed = f"lower <= upper (or one value), each {limit.allowed}"
    if isinstance(value, str):
        raise InvalidParameterError(name, value, allowed)
    try:
        pair = (value, value) if np.ndim(value) == 0 else tuple(value)
    except TypeError:
        raise InvalidParameterError(name, value, allowed) from None
    if len(pair) != 2:
        raise InvalidParameterError(name, value, allowed)
    lo, hi = (limit.check(v, name) for v in pair)
    if lo > hi:
        raise InvalidParameterError(name, value, allowed)
    return lo, hi


@dataclass(frozen=True)
class DesignSpace:
    """Bounds of the design variables; a variable is fixed where its bounds are equal.

    Each field is ``(lower, upper)`` or one number (fixed). The hand of a
    design has two two-link fingers, mirror images of each other unless a
    finger-2 variable is given bounds.

    Parameters
    ----------
    torque_ratio : the paper's ``tau_r/k_r`` [-], in [0.001, 1000].
    rest_proximal : ``phi1`` [deg] from the palm line, in (0, 90).
    rest_distal : ``phi2`` [deg] relative to the proximal link, in [0, 180).
    stiffness_ratio : ``k_r = k2/k1`` [-], in [0.001, 1000].
    link_ratio : distal over proximal link length [-] (the proximal link is
        1 l), in [0.05, 20].
    palm_width : distance between the base joints [l], in [0, 4].
    target : target position ``x_t/l`` [l], in [-2, 2] and on the hand
        (designs whose reach is shorter are infeasible).
    skin_stiffness, friction, force_limit : fixed hand parameters, as
        :class:`underact.design.Hand` (the paper's by default).
    torque_ratio2, rest_proximal2, rest_distal2, stiffness_ratio2, link_ratio2 :
        finger 2's own values (an asymmetric hand), each in its finger-1
        variable's range; None (the default) ties it to finger 1's value, so
        a space without them is the symmetric hand's. A finger-2 variable
        given bounds is a variable of the space: it appears in its designs
        after :data:`VARIABLES`, fixed or free like any other.

    The default frees the torque ratio (0.2-3), the rest angles (10-60 and
    10-90 deg) and the link ratio (0.6-1.4); the paper's values fix the rest.

    Examples
    --------
    >>> DesignSpace(torque_ratio2=(0.2, 3.0)).free[-1]
    'torque_ratio2'
    >>> DesignSpace().symmetric, DesignSpace(rest_distal2=30.0).symmetric
    (True, False)
    """

    torque_ratio: Bounds | float = (0.2, 3.0)
    rest_proximal: Bounds | float = (10.0, 60.0)
    rest_distal: Bounds | float = (10.0, 90.0)
    stiffness_ratio: Bounds | float = paper.STIFFNESS_RATIO
    link_ratio: Bounds | float = (0.6, 1.4)
    palm_width: Bounds | float = 0.0
    target: Bounds | float = 0.0
    skin_stiffness: float = paper.SKIN_STIFFNESS
    friction: float = paper.FRICTION
    force_limit: float = paper.FORCE_LIMIT
    torque_ratio2: Bounds | float | None = None
    rest_proximal2: Bounds | float | None = None
    rest_distal2: Bounds | float | None = None
    stiffness_ratio2: Bounds | float | None = None
    link_ratio2: Bounds | float | None = None

    def __post_init__(self) -> None:
        for name in VARIABLES:
            object.__setattr__(self, name, _bounds(name, getattr(self, name)))
        for name in FINGER2_VARIABLES:
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _bounds(name, getattr(self, name)))
        for name in ("skin_stiffness", "friction", "force_limit"):
            object.__setattr__(self, name, check(name, getattr(self, name)))

    @property
    def variables(self) -> tuple[str, ...]:
        """The space's variables: :data:`VARIABLES`, then the finger-2 ones not tied."""
        return (*VARIABLES, *(n for n in FINGER2_VARIABLES if getattr(self, n) is not None))

    @property
    def symmetric(self) -> bool:
        """Every finger-2 variable tied: every hand of the space is mirror symmetric."""
        return all(getattr(self, n) is None for n in FINGER2_VARIABLES)

    @property
    def bounds(self) -> dict[str, Bounds]:
        """``(lower, upper)`` of every variable."""
        return {name: getattr(self, name) for name in self.variables}

    @property
    def free(self) -> tuple[str, ...]:
        """The variables searched (lower < upper), in :attr:`variables` order."""
        return tuple(n for n, (lo, hi) in self.bounds.items() if lo < hi)

    def complete(self, design: Mapping[str, float]) -> dict[str, float]:
        """``design`` with exactly the space's variables, in their order.

        A finger-2 variable the design lacks takes its finger-1 value (a
        symmetric design in an asymmetric space); any other missing variable,
        or a variable the space does not have, is an error.
        """
        names = self.variables
        extra = [n for n in design if n not in names]
        missing = [n for n in names if n not in design and TIED.get(n) not in design]
        if extra or missing:
            raise InvalidParameterError(
                "design", dict(design), f"a value of each of {', '.join(names)} (finger-2 ones "
                f"may be left out: tied to finger 1){'; not ' + ', '.join(extra) if extra else ''}")
        return {n: float(design[n]) if n in design else float(design[TIED[n]]) for n in names}

    def design(self, u: Sequence[float] | Array) -> dict[str, float]:
        """The design at a point ``u`` of the unit cube of the free variables."""
        u = np.asarray(u, dtype=float)
        out = {}
        free = self.free
        for name, (lo, hi) in self.bounds.items():
            if name in free:
                t = float(np.clip(u[free.index(name)], 0.0, 1.0))
                out[name] = lo + t * (hi - lo)
            else:
                out[name] = lo
        return out

    def unit(self, design: Mapping[str, float]) -> Array:
        """The point of the unit cube of a design (its free variables; finger 2 tied if absent)."""
        d = self._values(design)
        return np.array([(d[n] - self.bounds[n][0]) / (self.bounds[n][1] - self.bounds[n][0])
                         for n in self.free])

    def contains(self, design: Mapping[str, float]) -> bool:
        """Whether every variable of ``design`` is inside its bounds (finger 2 tied if absent)."""
        d = self._values(design)
        return all(lo <= d[n] <= hi for n, (lo, hi) in self.bounds.items())

    def _values(self, design: Mapping[str, float]) -> Mapping[str, float]:
        if self.symmetric:
            return design
        return {**design, **{n: design.get(n, design[TIED[n]]) for n in self.variables if n in TIED}}

    def hand(self, design: Mapping[str, float]) -> Hand:
        """The hand of a design; InvalidParameterError if it is not a hand.

        Two mirror-image fingers unless finger 2 has its own values; a
        finger-2 variable the design lacks, or the space ties, is finger 1's.
        """
        d = self._values(design)
        own = self.bounds

        def finger(suffix: str) -> Finger:
            def v(name: str) -> float:
                return d[name + suffix] if name + suffix in own else d[name]
            return Finger(rest_angles=(v("rest_proximal"), v("rest_distal")),
                          link_lengths=(1.0, v("link_ratio")),
                          stiffnesses=(1.0, v("stiffness_ratio")),
                          torque_ratios=(v("torque_ratio"),))

        return Hand((finger(""), finger("2")), d["palm_width"], skin_stiffness=self.skin_stiffness,
                    friction=self.friction, force_limit=self.force_limit)

    def to_dict(self) -> dict[str, Any]:
        """Every bound and fixed parameter (finger-2 variables only where not tied)."""
        names = [f.name for f in fields(self)
                 if not (f.name in FINGER2_VARIABLES and getattr(self, f.name) is None)]
        return {n: list(v) if isinstance(v := getattr(self, n), tuple) else v for n in names}


@dataclass(frozen=True)
class Problem:
    """What a design is judged on: the arguments of :func:`underact.objectset.set_quality`."""

    object_set: ObjectSet
    sigma: float
    scenario: str = "1"
    x_c_step: float = 0.02
    range_weight: float | None = None
    range_rule: str = "envelope"
    contact_law: str = "skin"  #: the engine's contact law, or "robust" (success under both)

    def quality(self, hand: Hand, x_t: float,
                runs: MutableMapping[RunKey, ObjectRun] | None = None) -> SetQuality:
        return set_quality(hand, self.object_set, self.sigma, x_t=x_t, scenario=self.scenario,
                           x_c_step=self.x_c_step, range_weight=self.range_weight,
                           range_rule=self.range_rule, contact_law=self.contact_law, runs=runs)

    def keys(self, hand: Hand, x_t: float) -> list[RunKey]:
        """The runs of :meth:`quality`; InvalidParameterError for a target off the hand."""
        check_targets(x_t, hand.reach, "x_t")
        return run_keys(hand, self.object_set, scenario=self.scenario, x_c_step=self.x_c_step,
                        range_rule=self.range_rule, contact_law=self.contact_law)


@dataclass(frozen=True)
class Evaluation:
    """One evaluated design."""

    index: int  #: order of evaluation
    stage: str  #: "paper", "initial", "coarse" or "refine"
    design: dict[str, float]
    value: float  #: set quality (0 when infeasible)
    q_range: float  #: weighted Q_xcmax [-]
    feasible: bool
    grasps: int = 0  #: grasps simulated
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"index": self.index, "stage": self.stage, "design": dict(self.design),
                "value": self.value if math.isfinite(self.value) else None,
                "q_range": self.q_range, "feasible": self.feasible, "grasps": self.grasps,
                "note": self.note}


@dataclass(frozen=True)
class _Task:
    index: int
    stage: str
    space: DesignSpace
    problem: Problem
    design: dict[str, float]
    hand: Hand | None = None  #: evaluate this hand instead of the space's (the paper's)


#: Tasks per worker a batch of runs is cut into: enough to balance the load, few enough
#: that each task's start-up is small beside its grasps.
CHUNKS_PER_WORKER = 4

#: Fewest runs a batch sends to the workers; a smaller one (a refinement step: one design,
#: a run per object, some 20 ms of grasps) is simulated here, as its round trips cost more
#: than they save (measured: 124 refinement steps of five runs 2.7 s serial, 4.3 s on two
#: local processes, on the loaded two-core machine of benchmarks/bench_design.py).
MIN_PARALLEL_RUNS = 16

#: Names of the errors that make a design infeasible rather than the search wrong.
INFEASIBLE = ("fingers", "rest_angles", "x_t")


def _prepare(task: _Task) -> tuple[Hand, list[RunKey]] | Evaluation:
    """The hand of a design and the runs it needs, or its infeasible evaluation."""
    try:
        hand = task.space.hand(task.design) if task.hand is None else task.hand
        return hand, task.problem.keys(hand, task.design["target"])
    except InvalidParameterError as exc:
        if exc.name not in INFEASIBLE:
            raise
        return Evaluation(task.index, task.stage, task.design, 0.0, 0.0, False, 0, str(exc))


def _judge(task: _Task, hand: Hand,
           runs: MutableMapping[RunKey, ObjectRun] | None) -> tuple[Evaluation, SetQuality]:
    q = task.problem.quality(hand, task.design["target"], runs)
    value = q.value if not math.isnan(q.value) else 0.0
    return Evaluation(task.index, task.stage, task.design, value, q.q_range, True, q.grasps), q


def evaluate(task: _Task) -> tuple[Evaluation, SetQuality | None]:
    """The set quality of one design (a pure, picklable task of :func:`underact.backends.run_tasks`)."""
    prepared = _prepare(task)
    if isinstance(prepared, Evaluation):
        return prepared, None
    return _judge(task, prepared[0], None)


def _runs(keys: Sequence[RunKey]) -> list[ObjectRun]:
    """The runs of ``keys`` (one task of :class:`_Workers`)."""
    return [object_run(key) for key in keys]


class _Workers:
    """Where a search simulates its runs: this process, local processes or Dask, started at
    the first batch that needs them and kept for the whole search (one start-up).

    :meth:`map` returns the results in the order of the tasks. A stop request
    (:func:`underact.backends.check_stop`) or any exception ends the workers at once.
    """

    def __init__(self, backend: str, jobs: int, address: str | None = None) -> None:
        self.backend, self.jobs, self.address = backend, jobs, address
        self.pool: Any = None
        self.client: Any = None
        self.cluster: Any = None

    @property
    def parallel(self) -> bool:
        return self.backend == "dask" or (self.backend == "process" and self.jobs > 1)

    def _submit(self, keys: Sequence[RunKey]) -> Any:
        if self.backend == "process":
            if self.pool is None:
                self.pool = process_pool(self.jobs)
            return self.pool.submit(_runs, keys)
        if self.client is None:
            self.client, self.cluster = dask_client(self.address, self.jobs)
        return self.client.submit(_runs, keys, pure=False)

    def _result(self, future: Any) -> list[ObjectRun]:
        if self.backend == "process":
            while not wait([future], timeout=POLL).done:
                check_stop()
            try:
                return list(future.result())
            except BrokenProcessPool:
                raise UnderactError("a worker process died (killed or out of memory)") from None
        from dask.distributed import wait as dask_wait

        while True:
            try:
                dask_wait([future], timeout=POLL)
                break
            except TimeoutError:
                check_stop()
        return list(future.result())

    def map(self, keys: Sequence[RunKey]) -> Iterator[tuple[RunKey, ObjectRun]]:
        """Simulate the runs of ``keys``; each key with its run, in order."""
        if not self.parallel or len(keys) < MIN_PARALLEL_RUNS:
            for key in keys:
                check_stop()
                yield key, object_run(key)
            return
        workers = self.jobs if self.backend == "process" else max(1, self._dask_workers())
        size = max(1, math.ceil(len(keys) / (CHUNKS_PER_WORKER * workers)))
        chunks = [keys[i:i + size] for i in range(0, len(keys), size)]
        futures = [self._submit(chunk) for chunk in chunks]
        for chunk, future in zip(chunks, futures, strict=True):
            yield from zip(chunk, self._result(future), strict=True)

    def _dask_workers(self) -> int:
        if self.client is None:
            self.client, self.cluster = dask_client(self.address, self.jobs)
        return len(self.client.scheduler_info(n_workers=-1).get("workers", {})) or self.jobs

    def close(self, finished: bool = True) -> None:
        """End the workers: wait for a pool that finished, terminate one that did not."""
        if self.pool is not None:
            if finished:
                self.pool.shutdown(wait=True)
            else:
                terminate_pool(self.pool)
            self.pool = None
        if self.client is not None:
            if not finished:
                quiet_dask()
            try:
                self.client.close(timeout=JOIN_TIMEOUT)
            except Exception:  # a client that does not close in time goes with its cluster
                pass
            self.client = None
        if self.cluster is not None:
            self.cluster.close()
            self.cluster = None

    def __enter__(self) -> _Workers:
        return self

    def __exit__(self, kind: type[BaseException] | None, *exc: object) -> None:
        self.close(finished=kind is None)


#: How close to a bound [share of the bounds' span] a variable of the best design counts as on
#: it: the local search's resolution in the unit cube (its ``xatol``/``xtol``).
ON_BOUND = 1e-3


@dataclass(frozen=True)
class OnBound:
    """A variable of a search's best design on a bound of its search box."""

    name: str  #: the variable (:data:`VARIABLES`, :data:`FINGER2_VARIABLES`)
    value: float  #: its value in the best design
    side: str  #: "lower" or "upper"
    bounds: Bounds  #: the search box's bounds of it

    @property
    def bound(self) -> float:
        """The bound it is on."""
        return self.bounds[0] if self.side == "lower" else self.bounds[1]

    def line(self, names: Mapping[str, str] | None = None) -> str:
        """One line naming the variable (its ``names`` entry, e.g. a flag, else its API name)
        and the bound."""
        v = _ALL[self.name]
        name = (names or {}).get(self.name, self.name)
        lo, hi = self.bounds
        beyond = "below" if self.side == "lower" else "above"
        return (f"warning: the best design's {v.symbol} = {self.value:.4g} is on its {self.side} "
                f"search bound {self.bound:g} ({name} {lo:g}:{hi:g}); the optimum may lie "
                f"{beyond} it: widen the bound to search there")

    def to_dict(self) -> dict[str, Any]:
        return {"variable": self.name, "symbol": _ALL[self.name].symbol, "value": self.value,
                "side": self.side, "bound": self.bound, "bounds": list(self.bounds)}


def on_bounds(space: DesignSpace, design: Mapping[str, float]) -> tuple[OnBound, ...]:
    """The free variables of ``design`` within :data:`ON_BOUND` of a bound of ``space``."""
    found = []
    for name in space.free:
        lo, hi = space.bounds[name]
        tol = ON_BOUND * (hi - lo)
        value = float(design[name])
        if value <= lo + tol or value >= hi - tol:
            found.append(OnBound(name, value, "lower" if value <= lo + tol else "upper", (lo, hi)))
    return tuple(found)


@dataclass(frozen=True)
class DesignResult:
    """Result of :func:`optimise`: the best design, the paper's, and every point evaluated."""

    space: DesignSpace
    problem: Problem
    seed: int
    method: str
    best: Evaluation
    quality: SetQuality  #: of the best design
    paper: SetQuality  #: of the paper's design (25/45 deg, tau_r/k_r = 1, x_t = 0) on the same set
    evaluations: tuple[Evaluation, ...]
    seconds: float
    notes: tuple[str, ...] = field(default=())
    #: with ``contact_law="robust"``: the same search under the skin law alone, to say
    #: what robustness costs
    skin_search: DesignResult | None = None
    #: grasps simulated by this search; the rest of :attr:`grasps` were runs of the same
    #: hands already simulated (by earlier designs or searches sharing ``runs``)
    simulated: int | None = None

    @property
    def robustness_cost(self) -> float | None:
        """Share of set quality given up for friction-robust success [-]: ``1 - Q_robust / Q_skin``
        of the two searches' optima (None without :attr:`skin_search`)."""
        if self.skin_search is None or not self.skin_search.quality.value > 0:
            return None
        return 1.0 - self.quality.value / self.skin_search.quality.value

    @property
    def design(self) -> dict[str, float]:
        """The best design's variables."""
        return dict(self.best.design)

    @property
    def hand(self) -> Hand:
        """The best design's hand."""
        return self.quality.hand

    @property
    def on_bounds(self) -> tuple[OnBound, ...]:
        """The best design's free variables that lie on a bound of the search box: there
        the best design evaluated need not be the best design (:func:`on_bounds`)."""
        return on_bounds(self.space, self.best.design)

    @property
    def improvement(self) -> float:
        """Best set quality over the paper design's; inf when the paper's is 0."""
        return self.quality.value / self.paper.value if self.paper.value > 0 else math.inf

    @property
    def grasps(self) -> int:
        """Grasps simulated in the whole search."""
        return sum(e.grasps for e in self.evaluations)

    def summary(self, names: Mapping[str, str] | None = None) -> str:
        """The design and its quality next to the paper design's, as text, with a warning
        line for each variable on a search bound (named by ``names``, e.g. the flags, else
        by its API name)."""
        free = self.space.free
        rows = [("variable", "best", "paper", "bounds")]
        for name, (lo, hi) in self.space.bounds.items():
            v = _ALL[name]
            bounds = f"{lo:g}-{hi:g}" if name in free else "fixed"
            rows.append((f"{v.symbol}" + (f" [{v.units}]" if v.units else ""),
                         f"{self.best.design[name]:.4g}", f"{v.paper:g}", bounds))
        rows += [("set quality", f"{self.quality.value:.4g}", f"{self.paper.value:.4g}", ""),
                 ("P(in range)", f"{self.quality.q_range:.3f}", f"{self.paper.q_range:.3f}", "")]
        widths = [max(len(r[i]) for r in rows) for i in range(4)]
        lines = ["  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                           for i, (c, w) in enumerate(zip(r, widths, strict=True))) for r in rows]
        p = self.problem
        weight = "Q (the paper's)" if p.range_weight is None else f"range weight {p.range_weight:g}"
        if p.range_rule != "envelope":
            weight += f", {p.range_rule} range rule"
        weight += f", contact law {p.contact_law}"
        shared = "" if self.simulated is None or self.simulated == self.grasps else \
            f" ({self.simulated:,} simulated, the others shared)"
        head = (f"design search: {len(p.object_set)} objects, sigma/l = {p.sigma:g}, scenario "
                f"{p.scenario}, {weight}; {len(self.evaluations)} designs, "
                f"{self.grasps:,} grasps{shared} in {self.seconds:.1f} s (seed {self.seed})")
        bound_lines = [b.line(names) for b in self.on_bounds]
        return "\n".join([head, *lines, *self.notes, *bound_lines, *self._robustness_lines(names)])

    def _robustness_lines(self, names: Mapping[str, str] | None = None) -> list[str]:
        """What friction-robust success costs, against the same search under the skin law."""
        skin = self.skin_search
        if skin is None:
            return []
        bounds = [b.line(names).replace("the best design's", "the skin law's optimum's")
                  for b in skin.on_bounds]
        cost = self.robustness_cost
        design = ", ".join(f"{_ALL[k].symbol} {v:.4g}" for k, v in skin.design.items() if k in skin.space.free)
        return ["friction-robust success costs "
                + ("nothing measurable" if cost is None else f"{cost:.1%} of the set quality")
                + f": the skin law's optimum has Q = {skin.quality.value:.4g} ({design or 'fixed design'}), "
                  f"which rests on friction holding; this design's robust Q = {self.quality.value:.4g}",
                *bounds]

    def to_dict(self) -> dict[str, Any]:
        """Parameters, best and paper designs, every evaluation, the version (JSON-ready)."""
        p = self.problem
        return {"underact_version": __version__,
                "parameters": {"space": self.space.to_dict(), "object_set": p.object_set.to_dict(),
                               "sigma": p.sigma, "scenario": p.scenario, "x_c_step": p.x_c_step,
                               "range_weight": p.range_weight, "range_rule": p.range_rule,
                               "contact_law": p.contact_law,
                               "seed": self.seed, "method": self.method},
                "best": {"design": self.design, "quality": self.quality.to_dict(),
                         "on_bounds": [b.to_dict() for b in self.on_bounds]},
                "paper": {"design": dict(PAPER_DESIGN), "quality": self.paper.to_dict()},
                "improvement": self.improvement if math.isfinite(self.improvement) else None,
                "evaluations": [e.to_dict() for e in self.evaluations],
                "grasps": self.grasps, "simulated": self.simulated, "seconds": self.seconds,
                "notes": list(self.notes),
                "warnings": [b.line() for b in self.on_bounds],
                **({} if self.skin_search is None else {
                    "skin_search": {"design": self.skin_search.design,
                                    "quality": self.skin_search.quality.to_dict(),
                                    "on_bounds": [b.to_dict() for b in self.skin_search.on_bounds]},
                    "robustness_cost": self.robustness_cost})}


def _count(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise InvalidParameterError(name, value, f"an integer >= {low}")
    return int(value)


METHODS = ("Nelder-Mead", "Powell")


def _sobol(d: int, n: int, seed: int) -> Array:
    """``n`` points of a scrambled Sobol sequence in ``[0, 1]^d`` (any ``n``; balanced for powers of 2)."""
    sampler = qmc.Sobol(d, scramble=True, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # balance properties need n = 2^m
        return sampler.random(n)


class _Search:
    """Evaluations in order, cached by point, their runs shared by hand, with a progress bar."""

    def __init__(self, space: DesignSpace, problem: Problem, bar: Any, workers: _Workers,
                 runs: MutableMapping[RunKey, ObjectRun]) -> None:
        self.space, self.problem, self.bar = space, problem, bar
        self.workers, self.runs = workers, runs
        self.evaluations: list[Evaluation] = []
        self.qualities: dict[int, SetQuality] = {}
        self.cache: dict[tuple[float, ...], float] = {}
        self.simulated = 0  #: grasps simulated (the others read from runs already there)

    def record(self, e: Evaluation, q: SetQuality | None) -> None:
        self.evaluations.append(e)
        if q is not None:
            self.qualities[e.index] = q
        if e.stage != "paper":
            self.cache[tuple(np.round(self.space.unit(e.design), 12))] = e.value
        self.bar.update(1)

    def task(self, stage: str, design: dict[str, float], hand: Hand | None = None) -> _Task:
        return _Task(len(self.evaluations), stage, self.space, self.problem, design, hand)

    def run(self, tasks: Sequence[_Task]) -> None:
        """Evaluate ``tasks`` in order: the runs no earlier design simulated on the workers
        (each once), every design recorded as soon as its runs are in."""
        base = len(self.evaluations)
        tasks = [_Task(base + i, t.stage, t.space, t.problem, t.design, t.hand)
                 for i, t in enumerate(tasks)]
        prepared = [_prepare(t) for t in tasks]
        needed = [keys for p in prepared if not isinstance(p, Evaluation) for keys in p[1]]
        missing = [k for k in dict.fromkeys(needed) if k not in self.runs]
        pending = list(zip(tasks, prepared, strict=True))

        def ready() -> None:
            while pending:
                task, p = pending[0]
                if isinstance(p, Evaluation):
                    self.record(p, None)
                elif all(k in self.runs for k in p[1]):
                    self.record(*_judge(task, p[0], self.runs))
                else:
                    return
                pending.pop(0)

        ready()
        for key, run in self.workers.map(missing):
            self.runs[key] = run
            self.simulated += run.x.size
            ready()
        ready()

    def objective(self, budget: list[int]) -> Callable[[Array], float]:
        def f(u: Array) -> float:
            check_stop()
            key = tuple(np.round(np.clip(u, 0.0, 1.0), 12))
            if key in self.cache:
                return -self.cache[key]
            if budget[0] <= 0:
                return math.inf  # the budget is spent: no new point can win
            budget[0] -= 1
            self.run([self.task("refine", self.space.design(np.clip(u, 0.0, 1.0)))])
            return -self.evaluations[-1].value
        return f


def _starts(pool: Sequence[Evaluation], space: DesignSpace, starts: int) -> list[Array]:
    """The best initial or coarse points with a positive quality (ties: the first), distinct."""
    ranked = sorted((e for e in pool if e.value > 0), key=lambda e: (-e.value, e.index))
    points: list[Array] = []
    for e in ranked:
        u = space.unit(e.design)
        if not any(np.allclose(u, p, atol=1e-9) for p in points):
            points.append(u)
        if len(points) == starts:
            break
    return points


def _simplex(u0: Array, delta: float) -> Array:
    """An initial simplex at ``u0``: one step ``delta`` along each axis, inwards at a bound."""
    d = u0.size
    pts = [u0.copy()]
    for i in range(d):
        p = u0.copy()
        p[i] = u0[i] + delta if u0[i] + delta <= 1.0 else u0[i] - delta
        pts.append(p)
    return np.array(pts)


def _refine(search: _Search, u0: Array, budget: int, delta: float, method: str) -> None:
    left = [budget]
    f = search.objective(left)
    bounds = [(0.0, 1.0)] * u0.size
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        if method == "Nelder-Mead":
            minimize(f, u0, method="Nelder-Mead", bounds=bounds,
                     options={"initial_simplex": _simplex(u0, delta), "maxfev": budget,
                              "xatol": 1e-3, "fatol": 1e-9})
        else:
            minimize(f, u0, method="Powell", bounds=bounds,
                     options={"direc": np.eye(u0.size) * delta, "maxfev": budget,
                              "xtol": 1e-3, "ftol": 1e-9})


def _best(evaluations: Sequence[Evaluation]) -> Evaluation:
    """The highest value; ties go to a feasible design, then to the earliest."""
    return max(evaluations, key=lambda e: (e.value, e.feasible, -e.index))


def optimise(space: DesignSpace, object_set: ObjectSet | Sequence[Any], sigma: float, *,
             scenario: str = "1", seed: int = 0, coarse: int = 64, refine: int = 64,
             starts: int = 2, x_c_step: float = 0.02, range_weight: float | None = None,
             range_rule: str = "envelope", method: str = "Nelder-Mead", jobs: int = 1,
             backend: str = "serial", progress: bool | None = None,
             initial: Sequence[Mapping[str, float]] = (), contact_law: str = "skin",
             dask_address: str | None = None,
             runs: MutableMapping[RunKey, ObjectRun] | None = None) -> DesignResult:
    """The design of ``space`` with the best set quality on ``object_set`` (Section 3.1.1).

    Parameters
    ----------
    space : DesignSpace
        Bounds of the design variables.
    object_set : ObjectSet or sequence of shapes/radii
        The objects and their frequencies.
    sigma : float
        Standard deviation of the object position ``sigma/l`` [l].
    scenario : str
        Grasp scenario (Section 2.2).
    seed : int
        Seed of the Sobol scrambling; the result is a function of it.
    coarse : int
        Coarse sample points, >= 1 (a power of 2 keeps the Sobol balance).
    refine : int
        Most evaluations of the local refinement, >= 0, shared by the starts.
    starts : int
        Coarse points the refinement starts from, >= 1.
    x_c_step : float
        Offset grid step of the range [l] (:func:`underact.objectset.set_quality`).
    range_weight : float, optional
        None: the paper's ``Q``; ``w`` in [0, 1]: range against force.
    range_rule : {"envelope", "strict"}
        Grasps inside the range.
    method : {"Nelder-Mead", "Powell"}
        Local method (derivative-free, within the bounds).
    jobs : int
        Workers of ``backend="process"`` (or of a local Dask cluster).
    backend : {"serial", "process", "dask"}
        Where the grasps run: this process, ``jobs`` local processes, or Dask
        (the scheduler at ``dask_address``, or a local cluster of ``jobs``
        workers), started once for the search. The coarse sample's runs are
        spread over the workers; each refinement step is one design, its
        objects' runs spread over them (the local method is sequential). The
        result does not depend on the backend.
    progress : bool, optional
        True a progress bar on stderr, False none; None (the default) a bar on
        a terminal and a plain line every few seconds elsewhere
        (:func:`underact.progress.progress_bar`).
    initial : sequence of designs, optional
        Designs evaluated before the coarse sample (stage ``"initial"``), in
        addition to the ``coarse`` and ``refine`` budgets, e.g. the optimum of
        a smaller space: each inside the bounds, with a value of every
        variable (a finger-2 variable left out is tied to finger 1's). They
        compete with the coarse points for the refinement's starts (ties:
        the initial design first), so the result is at least as good as
        each of them.
    contact_law : {"skin", "creep", "robust"}
        The engine's contact law of every grasp, or ``robust``: a grasp counts
        only if it succeeds under both laws (friction-robust success). A
        robust search also runs the same search under ``skin`` alone
        (:attr:`DesignResult.skin_search`) to say what robustness costs: about
        three times the grasps of one search.
    dask_address : str, optional
        Address of a Dask scheduler, with ``backend="dask"``.
    runs : mutable mapping, optional
        Runs already simulated, shared with other searches (e.g. a dict
        passed to each search of a study): a run depends on the hand, the
        object, the scenario, the offset step, the range rule and the contact
        law (:func:`underact.objectset.run_keys`), not on ``sigma`` or the
        target, so searches of other errors or targets reuse it. By default
        the search's own: designs that share a hand (e.g. the paper's,
        or designs that differ only in their target) simulate its grasps once.

    Returns
    -------
    DesignResult
        Best design (variables and hand), its set quality, the paper
        design's on the same set, every evaluation, the seed.

    Raises
    ------
    InvalidParameterError
        For a bad argument, naming it; named ``space`` when no design of the
        space evaluated is feasible (every hand's fingers cross, or no target
        lies on the hand): there is no best design to report, and the
        paper's is not one of the space's.
    """
    if not isinstance(space, DesignSpace):
        raise InvalidParameterError("space", space, "a DesignSpace")
    if not isinstance(object_set, ObjectSet):
        object_set = ObjectSet(tuple(object_set))
    if contact_law not in SET_LAWS:
        raise InvalidParameterError("contact_law", contact_law, f"one of {', '.join(SET_LAWS)}")
    problem = Problem(object_set, check("sigma", sigma), scenario, check("x_c_step", x_c_step),
                      None if range_weight is None else check("range_weight", range_weight),
                      range_rule, contact_law)
    check_option("scenario", scenario)
    if range_rule not in RANGE_RULES:
        raise InvalidParameterError("range_rule", range_rule, f"one of {', '.join(RANGE_RULES)}")
    seed = _count("seed", seed, 0)
    coarse, refine, starts = _count("coarse", coarse, 1), _count("refine", refine, 0), _count("starts", starts, 1)
    if method not in METHODS:
        raise InvalidParameterError("method", method, f"one of {', '.join(METHODS)}")
    n_workers, _ = check_engine(None if dask_address is not None else _count("jobs", jobs, 1),
                                backend, dask_address)
    if isinstance(initial, Mapping) or not isinstance(initial, Sequence):
        raise InvalidParameterError("initial", initial, "a sequence of designs (mappings)")
    try:
        first = [space.complete(d) for d in initial]
    except (InvalidParameterError, TypeError, AttributeError) as exc:
        raise InvalidParameterError("initial", initial,
                                    f"designs of the space's variables ({exc})") from None
    if not all(space.contains(d) for d in first):
        raise InvalidParameterError("initial", initial, "designs inside the space's bounds")
    if runs is None:
        runs = {}
    start = time.perf_counter()
    free = space.free
    notes: list[str] = []
    total = 1 + len(first) + (coarse if free else 1) + (refine if free else 0)
    with progress_bar(total, "design", "design", progress) as bar, \
            _Workers(backend, n_workers, dask_address) as workers:
        search = _Search(space, problem, bar, workers, runs)
        paper_in_space = space.contains(PAPER_DESIGN)
        paper_hand = Hand(skin_stiffness=space.skin_stiffness, friction=space.friction,
                          force_limit=space.force_limit)
        search.run([search.task("paper", dict(PAPER_DESIGN), paper_hand),
                    *(search.task("initial", design) for design in first)])
        points = _sobol(len(free), coarse, seed) if free else np.zeros((1, 0))
        search.run([search.task("coarse", space.design(u)) for u in points])
        pool = [e for e in search.evaluations if e.stage in ("initial", "coarse")]
        if free and refine:
            begin = _starts(pool, space, starts)
            if not begin:
                notes.append("no coarse design has a positive quality: no refinement "
                             "(widen the bounds or raise coarse)")
            delta = 0.5 * coarse ** (-1.0 / len(free))
            spent = 0
            for i, u0 in enumerate(begin):
                share = (refine - spent) // (len(begin) - i)
                before = len(search.evaluations)
                _refine(search, u0, share, delta, method)
                spent += len(search.evaluations) - before
        bar.total = len(search.evaluations)
        bar.refresh()
    evaluations = tuple(search.evaluations)
    candidates = [e for e in evaluations if e.stage != "paper" or paper_in_space]
    best = _best(candidates)
    paper_quality = search.qualities[0]
    quality = search.qualities.get(best.index)
    if quality is None:
        raise InvalidParameterError("space", _bounds_text(space), _infeasible(candidates))
    if best.stage == "paper":
        notes.append("the paper's design is the best evaluated")
    skin = None
    if contact_law == "robust":
        skin = optimise(space, object_set, sigma, scenario=scenario, seed=seed, coarse=coarse,
                        refine=refine, starts=starts, x_c_step=x_c_step, range_weight=range_weight,
                        range_rule=range_rule, method=method, jobs=jobs, backend=backend,
                        progress=progress, initial=initial, contact_law="skin",
                        dask_address=dask_address, runs=runs)
    return DesignResult(space, problem, seed, method, best, quality, paper_quality, evaluations,
                        time.perf_counter() - start, tuple(notes), skin, search.simulated)


def _bounds_text(space: DesignSpace) -> str:
    """The space's bounds in a few words, e.g. ``phi1 80, phi2 100, tau_r/k_r 0.2:3``."""
    return ", ".join(f"{_ALL[n].symbol} {lo:g}" if lo == hi else f"{_ALL[n].symbol} {lo:g}:{hi:g}"
                     for n, (lo, hi) in space.bounds.items())


def _infeasible(evaluations: Sequence[Evaluation]) -> str:
    """Why a space without a feasible design is refused, with the first design's reason."""
    why = next((e.note.partition("must be ")[2] or e.note for e in evaluations if e.note), "")
    return (f"bounds that hold a feasible design: all {len(evaluations)} designs evaluated "
            "are infeasible" + (f" (the first must be {why})" if why else ""))


def landscape_slice(result: DesignResult, x: str, y: str, n: int = 9, *,
                    jobs: int = 1, backend: str = "serial") -> tuple[Array, Array, Array]:
    """Set quality on an ``n`` x ``n`` grid of two free variables, the others at the optimum.

    Returns
    -------
    (xs, ys, values)
        The grid values of ``x`` and ``y`` (each of its bounds, ``n`` points)
        and the set quality, shape ``(n, n)`` (rows ``y``, columns ``x``; 0
        where infeasible).
    """
    space, best = result.space, result.design
    for name in (x, y):
        if name not in space.free:
            raise InvalidParameterError("pair", name, f"a free variable: {', '.join(space.free)}")
    if x == y:
        raise InvalidParameterError("pair", (x, y), "two different variables")
    n = _count("n", n, 2)
    xs = np.linspace(*space.bounds[x], n)
    ys = np.linspace(*space.bounds[y], n)
    tasks = [_Task(i * n + j, "slice", space, result.problem, {**best, x: float(xv), y: float(yv)})
             for i, yv in enumerate(ys) for j, xv in enumerate(xs)]
    values = np.zeros(n * n)
    with closing(run_tasks(evaluate, tasks, backend=backend, jobs=jobs)) as results:
        for e, _q in results:
            values[e.index] = e.value
    return xs, ys, values.reshape(n, n)


def _iter_pairs(free: Sequence[str]) -> Iterator[tuple[str, str]]:
    for i, a in enumerate(free):
        for b in free[i + 1:]:
            yield a, b


def pairs(space: DesignSpace, most: int = 6) -> list[tuple[str, str]]:
    """Pairs of free variables for the landscape (the first ``most``)."""
    return list(_iter_pairs(space.free))[:most]


__all__ = ["FINGER2_VARIABLES", "METHODS", "PAPER_DESIGN", "TIED", "VARIABLES", "DesignResult",
           "DesignSpace", "Evaluation", "OnBound", "Problem", "Variable", "evaluate", "landscape_slice",
           "on_bounds", "optimise", "pairs", "paper_value"]
