"""Parametric sweeps of the grasp model (Section 2.3): in memory or chunk by chunk to a file.

Every parameter of :func:`sweep` is either a scalar (fixed, stored as a
Dataset attribute) or a 1-D sequence (swept, a dimension named after the
parameter). The grid is the outer product of the swept parameters; a
:class:`Plan` cuts it into rectangular chunks (blocks of the grid), each a
pure task (:class:`Chunk`: its own values of every swept axis in, arrays
out) run serially, in local processes or on Dask
(:func:`underact.backends.run_tasks`).

:func:`sweep` assembles the chunks into a Dataset in memory, for grids that
fit. :func:`sweep_to_file` has every task write its own region of a Zarr
store (:mod:`underact.store`), resumable after an interrupt, and optionally
keeps only the quality measures of each design (``reduce="quality"``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple, TypedDict, Unpack, cast

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from . import __version__, store
from .backends import (
    STOP,
    Backend,
    check_engine,
    check_reachable,
    deferring_signals,
    run_tasks,
)
from .core.batch import grasp_batch
from .core.options import (
    CONTACT_LAWS,
    DEFAULT_MECHANICS,
    DISTAL_FORCE_RULES,
    FRICTION_DEMAND_ATTRS,
    MECHANICS,
    SCENARIOS,
    SIDE_CONTACT_RULES,
)
from .core.outcomes import FORCE_DEFINED, Outcome, flag_attributes, is_enveloped
from .core.quality import largest_contiguous_range, run_length
from .errors import Interrupted, InvalidParameterError
from .io import check_output, unwritable
from .parameters import dollar_howe_2011 as dh
from .progress import LogLines, progress_bar
from .validation import BACKENDS, MAX_STORE_GRASPS, PARAMETERS, check_sweep, parse_grid
from .validation import sweep_values as _grid

if TYPE_CHECKING:  # zarr is imported where a store is read or written
    import zarr
    from tqdm import tqdm

__all__ = ["BACKENDS", "Backend", "Chunk", "Plan", "SweepSummary", "parse_grid", "plan", "sweep",
           "sweep_to_file"]

#: Grasps per kernel call inside a task: at ~3.5 kB of kernel temporaries per
#: grasp, ~60 MB, whatever the chunk or grid size.
KERNEL_BATCH = 16384
#: Bounds of the automatic chunk size [grasps]: about 64 chunks per grid, at
#: least 4096 grasps (so task overheads stay small) and at most 2^20 (10 MB of
#: results per task).
MIN_CHUNK, MAX_CHUNK, CHUNKS_PER_GRID = 4096, 2**20, 64
#: Reductions of :func:`sweep_to_file`.
REDUCTIONS = ("quality",)
#: Smallest paper-chain grid [grasps] that :func:`sweep` (automatic chunks) gives to local
#: worker processes; smaller ones run in the calling process. A forked worker costs ~30 ms
#: of start-up, the time the compiled chain takes for ~30,000 grasps, so below this size
#: the pool costs about as much as it saves even on idle cores. The contact engine, ~20
#: times slower a grasp, always pays.
PROCESS_MIN_PAPER_GRASPS = 2**17

UNITS_NOTE = (
    "Non-dimensional units of Dollar & Howe (2011): lengths in link lengths l, forces "
    "F_Ru l/k1 in k1/l, skin stiffness in k1/l^2, torque and stiffness ratios and friction "
    "dimensionless; rest angles in degrees."
)


#: String-valued parameters of :func:`sweep`: allowed values and long name.
#: Each task runs one combination; swept ones are the leading dimensions.
CHOICES: dict[str, tuple[tuple[str, ...], str]] = {
    "scenario": (SCENARIOS, "grasp scenario (Section 2.2)"),
    "mechanics": (MECHANICS, "mechanics: the paper's event chain or the contact engine"),
    "contact_law": (CONTACT_LAWS, "the contact engine's tangential contact law: elastic sticking "
                                  "skin or creep (no tangential force)"),
    "side_contact": (SIDE_CONTACT_RULES,
                     "rule for link 4 touching along its length before link 3 (docs/model.md, OQ 4)"),
    "distal_force": (DISTAL_FORCE_RULES,
                     "distal normal force with two links in contact (docs/model.md, OQ 9)"),
}


#: The numeric parameters every sweep is given (the grid's first three dimensions).
REQUIRED = ("r", "x_c", "torque_ratio")


class SweepParameters(TypedDict, total=False):
    """The model parameters of a sweep besides :data:`REQUIRED`, by the name of their dimension.

    Each is a value (fixed, a Dataset attribute) or a sequence (swept, a
    dimension of that name). The string ones are :data:`CHOICES`, the numeric
    ones :data:`underact.validation.PARAMETERS` (range, units, default); left
    out, each takes its value in :data:`DEFAULTS`. :func:`plan`, :func:`sweep`
    and :func:`sweep_to_file` take them as keywords.
    """

    scenario: str | Sequence[str]
    mechanics: str | Sequence[str]
    contact_law: str | Sequence[str]
    travel: ArrayLike
    rest_proximal: ArrayLike
    rest_distal: ArrayLike
    stiffness_ratio: ArrayLike
    skin_stiffness: ArrayLike
    friction: ArrayLike
    force_limit: ArrayLike
    side_contact: str | Sequence[str]
    distal_force: str | Sequence[str]


#: The value of each of :class:`SweepParameters` when it is not given: the first allowed
#: value of a string parameter (the scenario ``1``, the engine's default mechanics, the
#: elastic skin, the chain's default rules), the paper's hand for a numeric one.
DEFAULTS: dict[str, Any] = {
    **{name: DEFAULT_MECHANICS if name == "mechanics" else allowed[0]
       for name, (allowed, _) in CHOICES.items()},
    **{name: p.default for name, p in PARAMETERS.items() if name not in REQUIRED},
}


def sweep_parameters(given: Mapping[str, Any], where: str) -> dict[str, Any]:
    """:data:`DEFAULTS` updated with ``given``; a name that is not a sweep parameter is
    refused as Python refuses an unknown keyword of ``where``."""
    unknown = [name for name in given if name not in DEFAULTS]
    if unknown:
        raise TypeError(f"{where}() got an unexpected keyword argument {unknown[0]!r}")
    return {**DEFAULTS, **given}


def _choice(name: str, value: str | Sequence[str]) -> str | list[str]:
    """Validated fixed (str) or swept (list) value of a string parameter."""
    allowed = CHOICES[name][0]
    names = [value] if isinstance(value, str) else list(value)
    if not names or any(v not in allowed for v in names) or len(set(names)) != len(names):
        raise InvalidParameterError(name, value, f"one of {', '.join(allowed)} or a sequence of them")
    return value if isinstance(value, str) else names


def _kernel_parameters(values: Mapping[str, ArrayLike]) -> dict[str, ArrayLike]:
    """Map sweep parameters onto :func:`grasp_batch` keywords (rest angles to radians)."""
    kw = dict(values)
    kw["rest1"] = np.radians(kw.pop("rest_proximal"))
    kw["rest2"] = np.radians(kw.pop("rest_distal"))
    return kw


class Grasps(NamedTuple):
    """Per-grasp results of a sweep (arrays of one shape)."""

    outcome: NDArray[np.int8]  #: :class:`~underact.core.outcomes.Outcome` codes
    max_force: NDArray[np.float64]  #: ``F_Ru l/k1`` [k1/l], NaN where no force was simulated
    #: largest ``|F_T|/F_N`` up to the end [-], the engine's; NaN under the chain or without force
    friction_demand: NDArray[np.float32]

    @classmethod
    def empty(cls, shape: int | tuple[int, ...]) -> Grasps:
        """Uninitialised arrays of ``shape``, to be filled with :meth:`put`."""
        return cls(np.empty(shape, dtype=np.int8), np.empty(shape), np.empty(shape, dtype=np.float32))

    def put(self, where: Any, part: Grasps) -> None:
        """Write ``part`` into the region ``where`` of these arrays."""
        self.outcome[where] = part.outcome
        self.max_force[where] = part.max_force
        self.friction_demand[where] = part.friction_demand

    def reshape(self, shape: tuple[int, ...]) -> Grasps:
        return Grasps(self.outcome.reshape(shape), self.max_force.reshape(shape),
                      self.friction_demand.reshape(shape))


def grasps(choices: Mapping[str, str], values: Mapping[str, ArrayLike]) -> Grasps:
    """Outcome, force and friction demand of a batch of grasps: the one call of the model kernel.

    Parameters
    ----------
    choices : mapping of str to str
        One value of each string parameter of :data:`CHOICES` (``scenario``,
        ``mechanics`` and the model options).
    values : mapping of str to array_like
        Every numeric parameter of :data:`PARAMETERS` in :func:`sweep` units,
        broadcast together.
    """
    kw: dict[str, Any] = _kernel_parameters(values)
    options = {k: v for k, v in choices.items() if k != "scenario"}
    res = grasp_batch(choices["scenario"], kw.pop("r"), kw.pop("x_c"), kw.pop("torque_ratio"),
                      **options, **kw)
    outcome = res.outcome.astype(np.int8, copy=False)
    forced = _FORCE_DEFINED[outcome.view(np.uint8)]
    demand = getattr(res, "friction_demand", None)
    return Grasps(outcome, np.where(forced, res.max_force, np.nan),
                  np.full(outcome.shape, np.nan, dtype=np.float32) if demand is None
                  else np.where(forced, demand, np.nan).astype(np.float32))


#: Whether an outcome code (as an unsigned byte) has a force: a lookup table for :func:`grasps`.
_FORCE_DEFINED = np.zeros(256, dtype=bool)
_FORCE_DEFINED[np.array(FORCE_DEFINED, dtype=np.int8).view(np.uint8)] = True


@dataclass(frozen=True)
class Chunk:
    """One task: a rectangular block of the grid, carrying its own values of each axis.

    ``region`` indexes the full grid (dims of :attr:`Plan.dims`); string
    dimensions have one value per chunk.
    """

    index: int
    region: tuple[slice, ...]
    choices: dict[str, str]  #: every string parameter, one value each
    values: dict[str, NDArray[np.float64]]  #: this block's values of each swept axis
    fixed: dict[str, float]  #: the numeric parameters that are not swept

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(s.stop - s.start for s in self.region)


def compute_chunk(chunk: Chunk) -> Grasps:
    """:class:`Grasps` of every grasp of a chunk, arrays of :attr:`Chunk.shape`.

    The kernel is called on :data:`KERNEL_BATCH` grasps at a time, so memory
    does not depend on the chunk size beyond its 13 bytes of results a grasp.
    A chunk of at most that many grasps is one call on its axes broadcast
    together (the same grasps in the same order).
    """
    shape = chunk.shape
    axis_shape = shape[len(shape) - len(chunk.values):]
    n = math.prod(shape)
    if n <= KERNEL_BATCH:
        k = len(chunk.values)
        values = {name: v.reshape((1,) * i + (-1,) + (1,) * (k - 1 - i))
                  for i, (name, v) in enumerate(chunk.values.items())}
        with deferring_signals():
            res = grasps(chunk.choices, {**chunk.fixed, **values})
        return res.reshape(shape)
    out = Grasps.empty(n)
    for start in range(0, n, KERNEL_BATCH):
        stop = min(n, start + KERNEL_BATCH)
        index = np.unravel_index(np.arange(start, stop), axis_shape) if axis_shape else ()
        values = {name: v[i] for (name, v), i in zip(chunk.values.items(), index, strict=True)}
        with deferring_signals():
            res = grasps(chunk.choices, {**chunk.fixed, **values})
        out.put(slice(start, stop), res)
    return out.reshape(shape)


def _block(sizes: Mapping[str, int], n_labels: int, target: int,
           whole: tuple[str, ...] = ()) -> tuple[int, ...]:
    """Chunk shape: the axes ``whole`` whole, then the last axes whole while they fit.

    String dimensions get one value per chunk (a task runs one combination).
    """
    names = list(sizes)
    block = dict.fromkeys(names, 1)
    budget = target
    order = list(whole) + [d for d in reversed(names[n_labels:]) if d not in whole]
    for name in order:
        if name in whole or sizes[name] <= budget:
            block[name] = sizes[name]
            budget = max(1, budget // sizes[name])
        else:
            block[name] = max(1, budget)
            break
    return tuple(block[d] for d in names)


@dataclass(frozen=True)
class Plan:
    """A validated sweep request and its cut into chunks.

    Dimensions are the swept string parameters in :data:`CHOICES` order, then
    the swept numeric ones in :data:`underact.validation.PARAMETERS` order.
    """

    labels: dict[str, list[str]]  #: swept string parameters
    fixed_choices: dict[str, str]  #: fixed string parameters
    axes: dict[str, NDArray[np.float64]]  #: swept numeric parameters
    fixed: dict[str, float]  #: fixed numeric parameters
    block: tuple[int, ...]  #: chunk shape over :attr:`dims`

    @property
    def dims(self) -> list[str]:
        return [*self.labels, *self.axes]

    @property
    def sizes(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.labels.values()) + tuple(a.size for a in self.axes.values())

    @property
    def counts(self) -> tuple[int, ...]:
        """Chunks along each dimension."""
        return tuple(math.ceil(s / b) for s, b in zip(self.sizes, self.block, strict=True))

    @property
    def n_chunks(self) -> int:
        return math.prod(self.counts)

    @property
    def n_grasps(self) -> int:
        return math.prod(self.sizes)

    @property
    def x_c_whole(self) -> bool:
        """Whether every chunk holds the whole ``x_c`` axis (so it can derive ``x_cmax``)."""
        return "x_c" in self.axes and self.block[self.dims.index("x_c")] == self.axes["x_c"].size

    def region(self, index: int) -> tuple[slice, ...]:
        """Grid indices of chunk ``index`` (C order over :attr:`counts`)."""
        at = np.unravel_index(index, self.counts)
        return tuple(slice(int(k) * b, min((int(k) + 1) * b, s))
                     for k, b, s in zip(at, self.block, self.sizes, strict=True))

    def chunk(self, index: int) -> Chunk:
        region = self.region(index)
        n = len(self.labels)
        choices = {**self.fixed_choices,
                   **{k: v[region[i].start] for i, (k, v) in enumerate(self.labels.items())}}
        values = {k: a[region[n + i]] for i, (k, a) in enumerate(self.axes.items())}
        return Chunk(index, region, choices, values, self.fixed)

    def chunks(self, indices: Iterable[int] | None = None) -> Iterator[Chunk]:
        for i in range(self.n_chunks) if indices is None else indices:
            yield self.chunk(i)

    def attributes(self) -> dict[str, Any]:
        """Global attributes of the result: fixed parameters and provenance."""
        return {**self.fixed_choices, **self.fixed, "underact_version": __version__,
                "citation": dh.CITATION, "units_note": UNITS_NOTE, "range_rule": "envelope"}

    def coords(self) -> dict[str, tuple[str, NDArray[Any], dict[str, str]]]:
        coords = {k: (k, np.array(v), {"long_name": CHOICES[k][1]}) for k, v in self.labels.items()}
        coords.update({k: (k, v, {"long_name": PARAMETERS[k].long_name, "units": PARAMETERS[k].units})
                       for k, v in self.axes.items()})
        return coords

    def parameters(self) -> dict[str, Any]:
        """What identifies the request (axes by digest), for resuming a store."""
        return {"labels": self.labels, "fixed": {**self.fixed_choices, **self.fixed},
                "axes": {k: store.axis_digest(a) for k, a in self.axes.items()},
                "chunk": list(self.block)}


def _auto_chunk(n: int) -> int:
    return min(MAX_CHUNK, max(MIN_CHUNK, math.ceil(n / CHUNKS_PER_GRID)))


def plan(r: ArrayLike, x_c: ArrayLike, torque_ratio: ArrayLike, *,
         chunk_size: int | None = None,
         whole_x_c: bool = False,
         max_grasps: int | None = None,
         **parameters: Unpack[SweepParameters]) -> Plan:
    """Validate a sweep request and cut its grid into chunks (parameters of :func:`sweep`).

    ``whole_x_c`` keeps the whole ``x_c`` axis (and the whole torque-ratio
    axis) in every chunk even if longer than ``chunk_size``: a quality
    reduction needs each design and size whole. ``max_grasps``: the largest
    grid accepted (default :data:`underact.validation.MAX_GRASPS`).
    """
    given = sweep_parameters(parameters, "plan")
    choices = {name: _choice(name, given[name]) for name in CHOICES}
    values = {**dict(zip(REQUIRED, (r, x_c, torque_ratio), strict=True)),
              **{name: given[name] for name in PARAMETERS if name not in REQUIRED}}
    grids = {name: _grid(name, v) for name, v in values.items()}
    check_sweep(choices, grids, max_grasps=max_grasps)
    if chunk_size is not None and (isinstance(chunk_size, bool) or not isinstance(chunk_size, int)
                                   or chunk_size < 1):
        raise InvalidParameterError("chunk_size", chunk_size, "None (automatic) or an integer >= 1")
    axes = {k: v for k, v in grids.items() if isinstance(v, np.ndarray)}
    labels = {k: v for k, v in choices.items() if isinstance(v, list)}
    sizes = {**{k: len(v) for k, v in labels.items()}, **{k: a.size for k, a in axes.items()}}
    target = chunk_size or _auto_chunk(math.prod(sizes.values()))
    # A quality reduction needs each design and size whole: every offset (the
    # range) and every torque ratio (the per-size flags and optima).
    whole: tuple[str, ...] = ()
    if "x_c" in axes and (whole_x_c or axes["x_c"].size <= target):
        whole = ("x_c",) + (("torque_ratio",) if whole_x_c and "torque_ratio" in axes else ())
    return Plan(labels, {k: v for k, v in choices.items() if isinstance(v, str)}, axes,
                {k: v for k, v in grids.items() if not isinstance(v, np.ndarray)},
                _block(sizes, len(labels), target, whole))


def _engine(backend: str, jobs: int | None, address: str | None, todo: int) -> tuple[str, int]:
    """Backend and worker count for ``todo`` chunks: local processes only when they pay."""
    workers = check_engine(backend, jobs, address)
    if backend == "process":
        workers = min(workers, todo)
        if workers <= 1:
            return "serial", 1
    return backend, workers


def _small_paper_grid(p: Plan) -> bool:
    """Whether ``p`` is a paper-chain grid below :data:`PROCESS_MIN_PAPER_GRASPS` grasps."""
    mechanics = p.labels.get("mechanics", [p.fixed_choices.get("mechanics", "")])
    return all(m == "paper" for m in mechanics) and p.n_grasps < PROCESS_MIN_PAPER_GRASPS


def _load_kernel(p: Plan) -> None:
    """Compute the grid's first grasp here before workers are forked: they inherit the
    compiled kernel, loaded once from the JIT cache instead of once in every worker."""
    c = p.chunk(0)
    first = Chunk(0, tuple(slice(r.start, r.start + 1) for r in c.region), c.choices,
                  {k: v[:1] for k, v in c.values.items()}, c.fixed)
    compute_chunk(first)


def _memory_task(chunk: Chunk) -> tuple[int, Grasps]:
    return chunk.index, compute_chunk(chunk)


def sweep(
    r: ArrayLike,
    x_c: ArrayLike,
    torque_ratio: ArrayLike,
    *,
    jobs: int | None = None,
    chunk_size: int | None = None,
    progress: bool | None = None,
    backend: Backend = "process",
    dask_address: str | None = None,
    **parameters: Unpack[SweepParameters],
) -> xr.Dataset:
    """Simulate every grasp of an outer-product parameter grid, in memory (Section 2.3).

    For grids too large for memory, or to keep and resume partial work, use
    :func:`sweep_to_file`; both give identical values.

    Parameters
    ----------
    r : float or sequence
        Object radius ``r/l`` [l], > 0.
    x_c : float or sequence
        Object offset ``x_c/l`` from the centerline [l], >= 0 (results are
        mirror-symmetric); increasing when swept. ``x_cmax`` is derived only
        when ``x_c`` is swept.
    torque_ratio : float or sequence
        ``tau_r/k_r`` [-], > 0.
    **parameters
        The model parameters of :class:`SweepParameters`, each left out at its
        :data:`DEFAULTS` value:
    scenario : str or sequence of str
        Grasp scenario(s), ``"1"``, ``"1a"``, ``"2"``, ``"2b"`` (Section 2.2).
    mechanics : str or sequence of str
        ``"paper"`` (the closed-form chain of Section 2.2) or ``"contacts"``
        (the contact engine, :mod:`underact.core.engine`), which takes the
        default side-contact and distal-force options only.
    contact_law : str or sequence of str
        The engine's tangential contact law, ``"skin"`` (the paper's elastic
        skin: sticks inside its friction cone) or ``"creep"`` (no tangential
        force, the quasi-static limit of regularised friction); the paper's
        chain takes ``"skin"`` only. Sweep both for friction-robust success
        (:func:`underact.quality.robust_success`).
    travel : float or sequence
        Forward travel ``y/l`` after first contact [l], scenario 1a only
        (every scenario must be 1a when it is > 0).
    rest_proximal, rest_distal : float or sequence
        Rest angles ``phi1`` (from the palm line) and ``phi2`` (relative to
        link 1) [degree].
    stiffness_ratio : float or sequence
        ``k_r = k2/k1`` [-].
    skin_stiffness : float or sequence
        ``k_s`` [k1/l^2].
    friction : float or sequence
        ``mu`` [-], static = kinetic.
    force_limit : float or sequence
        Limit on ``F_Ru l/k1`` [k1/l].
    side_contact : str or sequence of str
        Model option (OPEN-QUESTIONS 4), ``"fail"`` or ``"wrap"``; see
        :func:`underact.core.analytic.chain.plan`.
    distal_force : str or sequence of str
        Model option (OPEN-QUESTIONS 9), ``"derived"`` or ``"paper"``.
    jobs : int, optional
        Worker processes; default all available cores. With automatic chunks
        a paper-chain grid of fewer than :data:`PROCESS_MIN_PAPER_GRASPS`
        grasps runs in the calling process (a worker's start-up would cost
        about what it saves).
    chunk_size : int, optional
        Most grasps per task; default about 1/64 of the grid, within
        [4096, 2^20]. Results do not depend on it.
    progress : bool, optional
        Show a progress bar on stderr (True), none (False); default (None) a bar on a
        terminal, elsewhere a plain line every few seconds once the sweep takes longer
        (:func:`underact.progress.progress_bar`).
    backend : {"process", "serial", "dask"}
        Local process pool (serial when one chunk or ``jobs == 1``), the
        calling process, or Dask (``pip install 'underact[dask]'``).
    dask_address : str, optional
        Scheduler address for ``backend="dask"``; default a temporary local
        cluster of ``jobs`` single-threaded workers.

    Returns
    -------
    xarray.Dataset
        ``success`` (bool), ``max_force`` [k1/l] (NaN where no force was
        simulated), ``outcome`` (int8 :class:`~underact.core.outcomes.Outcome`
        codes with CF flag attributes), and, when ``x_c`` is swept,
        ``x_cmax`` (envelope rule: run of successful or force-limited grasps
        from the centre) and ``x_cmax_strict`` (run of successful grasps)
        [l], NaN where the centre fails. Dimensions: the swept parameters, named
        as their keywords, the string ones first (:data:`CHOICES` order), then the
        numeric ones (:data:`underact.validation.PARAMETERS` order).

    Raises
    ------
    InvalidParameterError
        For a parameter outside its allowed range (:mod:`underact.validation`),
        an empty grid or one of more than
        :data:`underact.validation.MAX_GRASPS` grasps.
    """
    p = plan(r, x_c, torque_ratio, chunk_size=chunk_size, **sweep_parameters(parameters, "sweep"))
    engine, workers = _engine(backend, jobs, dask_address, p.n_chunks)
    if engine == "process" and chunk_size is None and _small_paper_grid(p):
        engine, workers = "serial", 1
    if engine == "process":
        _load_kernel(p)
    out = Grasps.empty(p.sizes)
    with _bar(p.n_grasps, progress) as bar, \
            closing(run_tasks(_memory_task, p.chunks(), backend=engine, jobs=workers,
                              address=dask_address)) as results:
        for index, res in results:
            out.put(p.region(index), res)
            bar.update(res.outcome.size)
    return _dataset(p.labels, p.axes, out, "x_c" in p.axes, p.attributes())


def _bar(total: int, progress: bool | None) -> tqdm | LogLines:
    return progress_bar(total, "sweep", "grasp", progress, unit_scale=True)


def _dataset(labels: Mapping[str, Sequence[str]], axes: Mapping[str, NDArray[np.float64]],
             res: Grasps, ranges: bool, attrs: Mapping[str, Any]) -> xr.Dataset:
    """Assemble a sweep Dataset (the whole grid or one chunk) with units and provenance.

    Built in one step from the arrays given (not copied); with ``ranges`` the
    ``x_cmax`` variables of :data:`RANGES` are derived along the ``x_c`` axis.
    """
    dims = [*labels, *axes]
    coords = {k: (k, np.array(v), {"long_name": CHOICES[k][1]}) for k, v in labels.items()}
    coords.update({k: (k, v, {"long_name": PARAMETERS[k].long_name, "units": PARAMETERS[k].units})
                   for k, v in axes.items()})
    variables: dict[str, Any] = {
        "success": (dims, res.outcome == Outcome.SUCCESS, {
            "long_name": "grasp succeeded: enveloped within the force limit",
            "units": "1"}),
        "max_force": (dims, res.max_force, {
            "long_name": "maximum unbalanced object force F_Ru l/k1", "units": "k1/l"}),
        "friction_demand": (dims, res.friction_demand, dict(FRICTION_DEMAND_ATTRS)),
        "outcome": (dims, res.outcome, {
            "long_name": "grasp outcome code", "units": "1", **flag_attributes()}),
    }
    if ranges:
        variables.update(_ranges(dims, np.asarray(axes["x_c"], dtype=float), res.outcome))
    return xr.Dataset(variables, coords=coords, attrs=dict(attrs))


def _range_attrs(rule: str, what: str) -> dict[str, str]:
    return {"long_name": f"successful grasp range x_cmax/l ({rule} rule)", "units": "l",
            "description": f"largest x_c of the contiguous run from the centre of {what}; "
                           "NaN where the centre fails"}


#: The two ranges of a sweep: variable name, rule, which grasps count, and their attributes.
RANGES = {
    "x_cmax": (is_enveloped, _range_attrs("envelope", "enveloped grasps (success or force_limit)")),
    "x_cmax_strict": (lambda code: code == Outcome.SUCCESS, _range_attrs("strict", "successful grasps")),
}


def _ranges(dims: Sequence[str], x_c: NDArray[np.float64],
            outcome: NDArray[np.int8]) -> dict[str, tuple[list[str], NDArray[Any], dict[str, Any]]]:
    """The variables of :data:`RANGES` from the outcome codes, ``x_c`` being dimension ``dims``'s.

    Each has its own attributes only (a range in ``l`` has no outcome flags).
    """
    a = list(dims).index("x_c")
    other = [d for d in dims if d != "x_c"]
    return {name: (other, largest_contiguous_range(accept(outcome), x_c=x_c, axis=a), dict(attrs))
            for name, (accept, attrs) in RANGES.items()}


@dataclass(frozen=True)
class Reduction:
    """The quality reduction of :func:`sweep_to_file` (``reduce="quality"``): its weights."""

    sigma: tuple[float, ...] = tuple(float(s) for s in dh.SIGMAS)  #: [l]
    x_t: tuple[float, ...] = tuple(float(x) for x in dh.TARGETS)  #: [l]
    range_rule: str = "envelope"

    def apply(self, ds: xr.Dataset) -> xr.Dataset:
        from .quality import quality

        return quality(ds, sigma=list(self.sigma), x_t=list(self.x_t),
                       range_rule=self.range_rule)  # type: ignore[arg-type]


@dataclass(frozen=True)
class StoreTask:
    """A chunk to compute and write into the store at ``path`` (a pure task).

    It carries its own block of the grid (:class:`Chunk`), never the full axes.
    """

    path: str
    chunk: Chunk
    labels: tuple[str, ...]  #: swept string parameters, the leading dimensions
    ranges: bool  #: whether the chunk holds the whole x_c axis, so derives x_cmax
    reduction: Reduction | None


def write_chunk(task: StoreTask) -> int:
    """Compute one chunk, write its region of the store and mark it done; its index."""
    chunk = task.chunk
    labels = {k: [chunk.choices[k]] for k in task.labels}
    res = compute_chunk(chunk)
    with deferring_signals():  # compiled range and quality kernels; a short, bounded step
        ds = _dataset(labels, chunk.values, res, task.ranges, {})
        if task.reduction is not None:
            ds = task.reduction.apply(ds)
        dims = [*task.labels, *chunk.values]
        store.write_region(task.path, dict(zip(dims, chunk.region, strict=True)), ds)
        store.mark_done(task.path, chunk.index)
    return chunk.index


def _schema(p: Plan, reduction: Reduction | None) -> xr.Dataset:
    """Variables and attributes of the result, from a two-point-per-axis stand-in chunk."""
    small = Plan({k: v[:1] for k, v in p.labels.items()}, p.fixed_choices,
                 {k: a[:2] for k, a in p.axes.items()}, p.fixed, (1,) * len(p.dims))
    shape = small.sizes
    ds = _dataset(small.labels, small.axes,
                  Grasps(np.full(shape, Outcome.SUCCESS, dtype=np.int8), np.zeros(shape),
                         np.zeros(shape, dtype=np.float32)), "x_c" in p.axes, p.attributes())
    return ds if reduction is None else reduction.apply(ds)


def _ranges_pass(path: Path, p: Plan) -> None:
    """``x_cmax`` when ``x_c`` spans several chunks: run lengths joined along ``x_c``, block by block.

    Holds one chunk and one chunk-column of run lengths (a chunk without ``x_c``).
    """
    import zarr

    with zarr.config.set({"array.write_empty_chunks": True}):
        _join_ranges(zarr.open_group(str(path), mode="r+", zarr_format=2), p)


def _join_ranges(group: zarr.Group, p: Plan) -> None:
    outcome = cast("zarr.Array", group["outcome"])
    a = p.dims.index("x_c")
    x_c = p.axes["x_c"]
    column = [c if d != a else 1 for d, c in enumerate(p.counts)]
    for start in np.ndindex(*column):
        runs: dict[str, Any] = {}
        for k in range(p.counts[a]):
            region = p.region(int(np.ravel_multi_index((*start[:a], k, *start[a + 1:]), p.counts)))
            code = np.asarray(outcome[region])
            for name, (accept, _) in RANGES.items():
                n = run_length(accept(code), axis=a)
                total, open_ = runs.get(name, (np.zeros_like(n), np.ones(n.shape, dtype=bool)))
                runs[name] = (total + np.where(open_, n, 0), open_ & (n == code.shape[a]))
        out = region[:a] + region[a + 1:]
        for name, (total, _) in runs.items():
            # largest_contiguous_range's rule: the last offset of the run, NaN if empty.
            cast("zarr.Array", group[name])[out] = np.where(total > 0, x_c[np.maximum(total - 1, 0)],
                                                            np.nan)


@dataclass(frozen=True)
class SweepSummary:
    """What :func:`sweep_to_file` wrote."""

    path: Path
    grasps: int  #: grasps of the whole grid
    chunks: int  #: chunks of the grid
    computed: int  #: chunks computed by this call (the others were resumed)
    seconds: float
    reduced: bool  #: whether only the quality measures were kept
    successes: int | None = None  #: successful grasps (None for a reduction)


def _sizes(p: Plan, schema: xr.Dataset) -> dict[str, int]:
    return {**dict(zip(p.dims, p.sizes, strict=True)),
            **{str(d): n for d, n in schema.sizes.items() if d not in p.dims}}


def _open_store(out: Path, p: Plan, reduction: Reduction | None, resume: bool
                ) -> tuple[Path, set[int], dict[str, Any]]:
    """The partial store to write (new, or the one to resume) and its chunks already done."""
    request = store.request_record({**p.parameters(), "reduce": reduction})
    partial = store.partial_path(out)
    if resume and store.resumable(partial, request):
        return partial, store.done(partial), request
    if resume and store.is_complete_for(out, request):
        store.discard(partial)  # a store interrupted before its metadata: nothing to keep
        return partial, set(range(p.n_chunks)), request
    schema = _schema(p, reduction)
    chunks = dict(zip(p.dims, p.block, strict=True))
    coords: dict[str, Any] = {**p.coords(), **{str(d): schema[d].variable for d in schema.dims
                                               if d not in p.dims}}
    store.create(partial, schema, _sizes(p, schema), coords, chunks, request, p.n_chunks)
    return partial, set(), request


def _run_chunks(path: Path, p: Plan, red: Reduction | None, todo: list[int], backend: str,
                jobs: int | None, address: str | None, progress: bool | None) -> None:
    """Compute and write the chunks ``todo`` of the store at ``path``."""
    engine, workers = _engine(backend, jobs, address, len(todo))
    if engine == "process":
        _load_kernel(p)
    location = str(path.resolve())
    tasks = (StoreTask(location, c, tuple(p.labels), p.x_c_whole, red) for c in p.chunks(todo))
    per_chunk = p.n_grasps / p.n_chunks
    with _bar(p.n_grasps, progress) as bar, \
            closing(run_tasks(write_chunk, tasks, backend=engine, jobs=workers,
                              address=address)) as results:
        bar.update(round((p.n_chunks - len(todo)) * per_chunk))
        for _ in results:
            bar.update(round(per_chunk))


def _interrupted(path: Path, p: Plan) -> Interrupted:
    return Interrupted(f"interrupted; {_count_done(path)} of {p.n_chunks} chunks done; "
                       "rerun with --resume")


def _count_done(path: Path) -> int:
    try:
        return len(store.done(path))
    except Exception:  # interrupted before the store had its attributes
        return 0


def sweep_to_file(out: str | Path, r: ArrayLike, x_c: ArrayLike, torque_ratio: ArrayLike, *,
                  resume: bool = False, reduce: str | None = None,
                  reduction: Reduction | None = None, jobs: int | None = None,
                  chunk_size: int | None = None, progress: bool | None = None,
                  backend: Backend = "process", dask_address: str | None = None,
                  **parameters: Unpack[SweepParameters]) -> SweepSummary:
    """Sweep a grid of any size into ``out``, chunk by chunk, resumably (Section 2.3).

    The store (``out`` + ``.partial``, Zarr) is created with its full
    coordinates and attributes first; every task computes one chunk and
    writes its own region, then records it done. When all are done the
    store is marked complete and moved to ``out`` (``.zarr``) or
    consolidated into NetCDF (``.nc``). An earlier file at ``out`` is
    replaced only then.

    Memory: each worker holds one chunk's results (9 bytes a grasp, at most
    2^20 grasps by default) and the kernel's temporaries of
    :data:`KERNEL_BATCH` grasps (~60 MB); the caller holds the axes and no
    grid array. ``x_cmax`` is derived in the tasks when a chunk holds the
    whole ``x_c`` axis, else afterwards one chunk at a time.

    Parameters
    ----------
    out : str or Path
        Destination, ``.zarr`` or ``.nc``; checked before any work.
    r, x_c, torque_ratio
        As :func:`sweep`.
    resume : bool
        Continue the partial store of an interrupted call with the same
        request, computing only its missing chunks; refused (naming what
        differs) if the request changed.
    reduce : {"quality"}, optional
        Keep only the quality measures of each design and size
        (:func:`underact.quality.quality`, weights of ``reduction``): every
        chunk holds the whole ``x_c`` axis of its designs.
    reduction : Reduction, optional
        The weights and range rule of ``reduce="quality"``; default the paper's.
    jobs, chunk_size, progress, backend, dask_address
        As :func:`sweep`. With ``backend="dask"`` the workers write into
        ``out``'s folder, which they must see at the same path.
    **parameters
        The model parameters of :class:`SweepParameters` (scenario, mechanics, the
        hand's parameters), as in :func:`sweep`.

    Returns
    -------
    SweepSummary

    Raises
    ------
    InvalidParameterError
        For a bad parameter or output path, before any work.
    ResultFileError
        When resuming a store made for another request, or at once while another process
        writes a sweep to ``out`` (:func:`underact.store.locked`).
    Interrupted
        On SIGINT (KeyboardInterrupt): the message says how many chunks are done.
    """
    start = time.perf_counter()
    out = check_output(out)
    if reduce is not None and reduce not in REDUCTIONS:
        raise InvalidParameterError("reduce", reduce, f"one of {', '.join(REDUCTIONS)} or None")
    red = (reduction or Reduction()) if reduce else None
    # a quality reduction stores kilobytes per design: its grid may exceed the raw limit
    p = plan(r, x_c, torque_ratio, chunk_size=chunk_size, whole_x_c=red is not None,
             max_grasps=MAX_STORE_GRASPS if red is not None else None,
             **sweep_parameters(parameters, "sweep_to_file"))
    if red is not None and "x_c" not in p.axes:
        raise InvalidParameterError("x_c", x_c, "swept (a sequence) to reduce over it")
    check_engine(backend, jobs, dask_address)
    check_reachable(backend, dask_address)
    path, todo = store.partial_path(out), list(range(p.n_chunks))
    try:
        with store.locked(out):
            path, finished, _ = _open_store(out, p, red, resume)
            todo = [i for i in range(p.n_chunks) if i not in finished]
            _run_chunks(path, p, red, todo, backend, jobs, dask_address, progress)
            if todo or path.exists():
                if red is None and "x_c" in p.axes and not p.x_c_whole:
                    _ranges_pass(path, p)
                store.finalize(path, out)
    except OSError as exc:  # a chunk that could not be written (no room, no permission)
        raise unwritable(out, exc, f"the chunks done are kept in {path.name}: rerun with "
                                   "--resume once it can be written") from None
    except Exception:
        if not STOP.is_set():
            raise
        # A stop was requested and its KeyboardInterrupt came out of library code
        # (zarr's event loop, a compiled callback) as another error.
        raise _interrupted(path, p) from None
    except KeyboardInterrupt:
        raise _interrupted(path, p) from None
    return SweepSummary(out, p.n_grasps, p.n_chunks, len(todo), time.perf_counter() - start,
                        red is not None, None if red is not None else _successes(out))


def _successes(path: Path) -> int:
    """Successful grasps of a finished sweep file, read variable by variable."""
    ds = xr.open_zarr(path) if path.suffix == ".zarr" else xr.open_dataset(path, engine="h5netcdf")
    with ds:
        return int(ds["success"].sum())
