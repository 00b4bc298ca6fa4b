"""Parametric sweeps of the grasp model onto an :class:`xarray.Dataset` (Section 2.3).

Every parameter of :func:`sweep` is either a scalar (fixed, stored as a
Dataset attribute) or a 1-D sequence (swept, a dimension named after the
parameter). The grid is the outer product of the swept parameters; it is cut
into strided chunks of flat indices, each evaluated by the pure task
:func:`run_chunk` serially, in local processes or on Dask.
"""

from __future__ import annotations

import itertools
import math
import sys
import warnings
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Literal

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray
from tqdm.auto import tqdm

from . import __version__
from .core.batch import grasp_batch
from .core.options import (
    DEFAULT_MECHANICS,
    DISTAL_FORCE_RULES,
    MECHANICS,
    SCENARIOS,
    SIDE_CONTACT_RULES,
)
from .core.outcomes import FORCE_DEFINED, Outcome, flag_attributes, is_enveloped
from .core.quality import largest_contiguous_range
from .errors import InvalidParameterError
from .parameters import dollar_howe_2011 as dh
from .validation import BACKENDS, PARAMETERS, check_engine, check_sweep, parse_grid
from .validation import sweep_values as _grid

__all__ = ["BACKENDS", "PARAMETERS", "parse_grid", "sweep"]

Backend = Literal["process", "serial", "dask"]

#: Grasps per task. At ~3.5 kB of kernel temporaries per grasp a chunk needs
#: ~60 MB, so memory stays bounded whatever the grid size.
CHUNK_SIZE = 16384

UNITS_NOTE = (
    "Non-dimensional units of Dollar & Howe (2011): lengths in link lengths l, forces "
    "F_Ru l/k1 in k1/l, skin stiffness in k1/l^2, torque and stiffness ratios and friction "
    "dimensionless; rest angles in degrees."
)


#: String-valued parameters of :func:`sweep`: allowed values and long name.
#: Each task runs one combination; swept ones are the leading dimensions.
CHOICES: dict[str, tuple[tuple[str, ...], str]] = {
    "scenario": (SCENARIOS, "grasp scenario (Section 2.2)"),
    "mechanics": (MECHANICS, "grasp mechanics: the paper's event chain or the contact engine"),
    "side_contact": (SIDE_CONTACT_RULES,
                     "rule for link 4 touching along its length before link 3 (OPEN-QUESTIONS 4)"),
    "distal_force": (DISTAL_FORCE_RULES,
                     "distal normal force with two links in contact (OPEN-QUESTIONS 9)"),
}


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


def run_chunk(choices: Mapping[str, str], axes: Mapping[str, NDArray[np.float64]],
              fixed: Mapping[str, float], part: slice
              ) -> tuple[NDArray[np.int8], NDArray[np.float64]]:
    """Evaluate the grasps ``part`` (a slice of flat C-order indices) of an outer-product grid.

    A pure task: plain arrays and scalars in, arrays out.

    Parameters
    ----------
    choices : mapping of str to str
        One value of each string parameter of :data:`CHOICES` (``scenario``
        and the model options).
    axes : mapping of str to ndarray
        Swept numeric parameters, in grid-axis order, in :func:`sweep` units.
    fixed : mapping of str to float
        The other numeric parameters of :func:`sweep`.
    part : slice
        Flat grid indices, e.g. ``slice(start, stop)`` or ``slice(j, None, m)``.

    Returns
    -------
    outcome : ndarray of int8
        :class:`~underact.core.outcomes.Outcome` codes, one per index of ``part``.
    max_force : ndarray of float
        ``F_Ru l/k1`` [k1/l], NaN where no force was simulated.
    """
    shape = tuple(a.size for a in axes.values())
    index = np.unravel_index(np.arange(*part.indices(math.prod(shape))), shape)
    values = {name: a[i] for (name, a), i in zip(axes.items(), index, strict=True)}
    kw: dict[str, Any] = dict(_kernel_parameters({**fixed, **values}))
    options = {k: v for k, v in choices.items() if k != "scenario"}
    res = grasp_batch(choices["scenario"], kw.pop("r"), kw.pop("x_c"), kw.pop("torque_ratio"),
                      **options, **kw)
    defined = np.isin(res.outcome, np.array(FORCE_DEFINED, dtype=np.int8))
    return res.outcome.astype(np.int8), np.where(defined, res.max_force, np.nan)


Task = tuple[int, dict[str, str], dict[str, NDArray[np.float64]], dict[str, float], slice]


def _tasks(combos: list[dict[str, str]], axes: dict[str, NDArray[np.float64]],
           fixed: dict[str, float], chunk_size: int) -> Iterator[Task]:
    """Chunks of at most ``chunk_size`` grasps, strided through the grid.

    Chunk ``j`` of ``m`` takes every ``m``-th grasp from ``j``, so every chunk
    mixes cheap and costly regions of the grid (costs differ by 30x between
    contiguous blocks) and workers finish together.
    """
    n = math.prod(a.size for a in axes.values())
    m = math.ceil(n / chunk_size)
    for k, choices in enumerate(combos):
        for j in range(m):
            yield k, choices, axes, fixed, slice(j, None, m)


def _run_serial(tasks: list[Task], jobs: int, address: str | None) -> Iterator[tuple[Task, tuple]]:
    for t in tasks:
        yield t, run_chunk(*t[1:])


def _run_process(tasks: list[Task], jobs: int, address: str | None) -> Iterator[tuple[Task, tuple]]:
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run_chunk, *t[1:]): t for t in tasks}
        for f in as_completed(futures):
            yield futures[f], f.result()


def _run_dask(tasks: list[Task], jobs: int, address: str | None) -> Iterator[tuple[Task, tuple]]:
    try:
        from dask.distributed import Client, LocalCluster
        from dask.distributed import as_completed as dask_completed
    except ImportError:
        raise ImportError(
            "backend='dask' needs dask.distributed: pip install 'underact[dask]'"
        ) from None
    cluster = None if address else LocalCluster(
        n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        with Client(address or cluster) as client:
            futures = {client.submit(run_chunk, *t[1:], pure=True): t for t in tasks}
            for f in dask_completed(futures):
                yield futures[f], f.result()
    finally:
        if cluster is not None:
            cluster.close()


_RUNNERS = {"serial": _run_serial, "process": _run_process, "dask": _run_dask}


def _show_progress(progress: bool | None) -> bool:
    return sys.stderr.isatty() if progress is None else bool(progress)


def _check_engine(jobs: int | None, chunk_size: int, backend: str, dask_address: str | None) -> int:
    jobs, note = check_engine(jobs, chunk_size, backend, dask_address)
    if note:
        warnings.warn(note, stacklevel=3)
    return jobs


def sweep(
    r: ArrayLike,
    x_c: ArrayLike,
    torque_ratio: ArrayLike,
    *,
    scenario: str | Sequence[str] = "1",
    mechanics: str | Sequence[str] = DEFAULT_MECHANICS,
    travel: ArrayLike = 0.0,
    rest_proximal: ArrayLike = dh.REST_ANGLES_DEG[0],
    rest_distal: ArrayLike = dh.REST_ANGLES_DEG[1],
    stiffness_ratio: ArrayLike = dh.STIFFNESS_RATIO,
    skin_stiffness: ArrayLike = dh.SKIN_STIFFNESS,
    friction: ArrayLike = dh.FRICTION,
    force_limit: ArrayLike = dh.FORCE_LIMIT,
    side_contact: str | Sequence[str] = "fail",
    distal_force: str | Sequence[str] = "derived",
    jobs: int | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: bool | None = None,
    backend: Backend = "process",
    dask_address: str | None = None,
) -> xr.Dataset:
    """Simulate every grasp of an outer-product parameter grid (Section 2.3).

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
    scenario : str or sequence of str
        Grasp scenario(s), ``"1"``, ``"1a"``, ``"2"``, ``"2b"`` (Section 2.2).
    mechanics : str or sequence of str
        ``"paper"`` (the closed-form chain of Section 2.2) or ``"contacts"``
        (the contact engine, :mod:`underact.core.engine`), which takes the
        default side-contact and distal-force options only.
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
        Worker processes; default all available cores.
    chunk_size : int
        Grasps per task; bounds memory (~3.5 kB per grasp in the kernel).
    progress : bool, optional
        Show a progress bar on stderr; default only when stderr is a terminal.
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
        [l], NaN where the centre fails. Dimensions: the swept parameters,
        the string ones first, each group in signature order.

    Raises
    ------
    InvalidParameterError
        For a parameter outside its allowed range (:mod:`underact.validation`),
        an empty grid or one of more than
        :data:`underact.validation.MAX_GRASPS` grasps.
    """
    choices = {name: _choice(name, v) for name, v in
               dict(scenario=scenario, mechanics=mechanics, side_contact=side_contact,
                    distal_force=distal_force).items()}
    values = dict(r=r, x_c=x_c, torque_ratio=torque_ratio, travel=travel,
                  rest_proximal=rest_proximal, rest_distal=rest_distal,
                  stiffness_ratio=stiffness_ratio, skin_stiffness=skin_stiffness,
                  friction=friction, force_limit=force_limit)
    grids = {name: _grid(name, v) for name, v in values.items()}
    check_sweep(choices, grids)
    jobs = _check_engine(jobs, chunk_size, backend, dask_address)
    axes = {k: v for k, v in grids.items() if isinstance(v, np.ndarray)}
    fixed = {k: v for k, v in grids.items() if not isinstance(v, np.ndarray)}
    labels = {k: v for k, v in choices.items() if isinstance(v, list)}
    fixed_choices = {k: v for k, v in choices.items() if isinstance(v, str)}
    combos = [{**fixed_choices, **dict(zip(labels, c, strict=True))}
              for c in itertools.product(*labels.values())]
    outcome, max_force = _evaluate(combos, axes, fixed, jobs, chunk_size, progress,
                                   backend, dask_address)
    shape = tuple(len(v) for v in labels.values()) + outcome.shape[1:]
    return _dataset(labels, {**fixed_choices, **fixed}, axes, outcome.reshape(shape),
                    max_force.reshape(shape))


def _evaluate(combos: list[dict[str, str]], axes: dict[str, NDArray[np.float64]],
              fixed: dict[str, float], jobs: int, chunk_size: int, progress: bool | None,
              backend: str, address: str | None
              ) -> tuple[NDArray[np.int8], NDArray[np.float64]]:
    """Run all chunks; arrays of shape ``(len(combos), *grid shape)``."""
    shape = (len(combos),) + tuple(a.size for a in axes.values())
    tasks = list(_tasks(combos, axes, fixed, chunk_size))
    if backend == "process" and (len(tasks) == 1 or jobs == 1):
        backend = "serial"
    outcome = np.empty((shape[0], math.prod(shape[1:])), dtype=np.int8)
    max_force = np.empty(outcome.shape)
    with tqdm(total=outcome.size, unit="grasp", unit_scale=True, file=sys.stderr,
              disable=not _show_progress(progress), desc="sweep") as bar:
        for (k, _, _, _, part), (code, force) in _RUNNERS[backend](tasks, jobs, address):
            outcome[k, part], max_force[k, part] = code, force
            bar.update(code.size)
    return outcome.reshape(shape), max_force.reshape(shape)


def _dataset(labels: dict[str, list[str]], fixed: dict[str, str | float],
             axes: dict[str, NDArray[np.float64]], outcome: NDArray[np.int8],
             max_force: NDArray[np.float64]) -> xr.Dataset:
    """Assemble the sweep Dataset with coordinates, units and provenance."""
    dims = [*labels, *axes]
    coords = {k: (k, np.array(v), {"long_name": CHOICES[k][1]}) for k, v in labels.items()}
    coords.update({k: (k, v, {"long_name": PARAMETERS[k].long_name, "units": PARAMETERS[k].units})
                   for k, v in axes.items()})
    ds = xr.Dataset(
        {
            "success": (dims, outcome == Outcome.SUCCESS, {
                "long_name": "grasp succeeded: enveloped within the force limit",
                "units": "1"}),
            "max_force": (dims, max_force, {
                "long_name": "maximum unbalanced object force F_Ru l/k1", "units": "k1/l"}),
            "outcome": (dims, outcome, {
                "long_name": "grasp outcome code", "units": "1", **flag_attributes()}),
        },
        coords=coords,
    )
    if "x_c" in axes:
        ds = _with_ranges(ds)
    ds.attrs.update(
        fixed,
        underact_version=__version__,
        citation=dh.CITATION,
        units_note=UNITS_NOTE,
        range_rule="envelope",
    )
    return ds


def _range(ds: xr.Dataset, mask: xr.DataArray, rule: str, what: str) -> xr.DataArray:
    x_cmax = xr.apply_ufunc(largest_contiguous_range, mask, input_core_dims=[["x_c"]],
                            kwargs={"x_c": ds["x_c"].values, "axis": -1})
    return x_cmax.assign_attrs(
        long_name=f"successful grasp range x_cmax/l ({rule} rule)", units="l",
        description=f"largest x_c of the contiguous run from the centre of {what}; "
                    "NaN where the centre fails")


def _with_ranges(ds: xr.Dataset) -> xr.Dataset:
    enveloped = xr.apply_ufunc(is_enveloped, ds["outcome"])
    return ds.assign(
        x_cmax=_range(ds, enveloped, "envelope", "enveloped grasps (success or force_limit)"),
        x_cmax_strict=_range(ds, ds["success"], "strict", "successful grasps"),
    )
