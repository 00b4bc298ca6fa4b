"""One validation: every parameter's allowed range and its check, for the API and the CLI.

Each numeric parameter has one :class:`Limit` in :data:`LIMITS` (its API
name, its CLI flag, its unit, its range and the reason for the range). The
design objects (:mod:`underact.design`, :mod:`underact.units`),
:func:`underact.simulate.simulate`, :func:`underact.sweep.sweep`,
:mod:`underact.quality` and every CLI command call these checks; errors name
the API argument (``object_radius``), and the CLI renames them to the flag the
user typed (``--radius``) with :func:`flag_for`.

Ranges (non-dimensional units of Dollar & Howe 2011; ``docs/model.md``
"Parameter ranges" gives the same table). Each admits every value of the paper
and of the reproduce grids; the bounds are where the model stops meaning
anything, not where results look odd:

* ``object_radius`` r in [0.001, 2) l, and below half the fingertip gap of the
  hand. Below 1e-3 l the object is smaller than the skin's deflection under
  the unit force (``1/k_s`` = 1e-3 l at the paper's ``k_s``), and at
  ``r = 1e-300`` the contact geometry underflows (a "success" without a
  force). No hand opens wider than 2 l (two straight links on the palm line).
* ``object_offset`` x_c: finite, ``|x_c| < 4`` l (reach 2 l plus the largest
  radius); a single grasp must also touch the hand (:meth:`GraspObject.check_fits`).
  A sweep's offsets may run past the hand: those grasps are the outcome
  ``miss``, which is how the successful range ends.
* ``torque_ratio`` tau_r/k_r and ``stiffness_ratio`` k_r in [0.001, 1000]: a
  pulley or spring ratio beyond 1000:1 is not a mechanism; the paper spans 0-3.
* ``travel`` y in [0, 2] l, scenario 1a only: after 2 l of travel any object
  has passed the base joint (the outcome ``base_contact``).
* ``rest_angles`` phi1 in (0, 90) deg (the proximal link leans inwards from
  the palm line but not past the centerline), phi2 in [0, 180) deg (straight
  to folded back), and the fingertips apart at rest:
  ``cos phi1 + cos(phi1 + phi2) > 0`` (otherwise the fingers cross each
  other). The paper uses 25/45.
* ``skin_stiffness`` k_s in [10, 1e9] k1/l^2: at 10 the skin deflects 0.1 l
  under the unit force, beyond which the rigid-link kinematics of Section 2.1
  do not hold; above 1e9 the skin is rigid to machine precision (results no
  longer change from 1e6 on). The paper uses 1000.
* ``friction`` mu in [0, 10]: rubber on glass reaches about 4; results do not
  change between 0.5 and 1e4 (the cone stops binding), and at 1e100 the
  tangential forces overflow (F = 1.2e85).
* ``force_limit`` in [1e-6, 1e6] k1/l: a threshold; outside it every grasp is
  ``force_limit`` or none is.
* ``sigma`` in [0.001, 1000] l: the paper uses 0.1-1.5; at 1e300 the
  Gaussian weights underflow to 0/0.
* ``x_t`` targets on the hand: ``|x_t|`` at most the hand's reach at rest
  (1.248 l for the paper's hand, never more than 2 l; the paper's targets
  reach 0.85).
* Design search (:mod:`underact.objectset`, :mod:`underact.optimize`):
  ``x_c_step`` in [0.001, 0.5] l (the grid of the successful range: below
  1e-3 l a design costs thousands of grasps per object, above 0.5 l the range
  is one or two points); ``range_weight`` w in [0, 1] (range against force;
  the paper's Q is w = 1/2); object ``weights`` positive and finite
  (frequencies, normalised to sum to 1).
* ``link_length`` l in [1e-4, 10] m, ``proximal_stiffness``/``distal_stiffness``
  in [1e-6, 1e4] N m/rad, SI ``skin_stiffness`` > 0 N/m: micro-grippers to
  industrial hands; zero is refused, never replaced by a default.
* Hardware sizing (:mod:`underact.hardware`): ``force_budget`` in [1e-6, 1e5] N,
  from a micro-gripper's micronewtons to a 10-tonne load; the stiffness it
  gives, ``k1 = F_budget l / (F_Ru l/k1)``, must also land in the
  ``proximal_stiffness`` range. ``proximal_pulley_radius`` and
  ``spool_radius`` in [1e-6, 10] m (a micrometre pulley to the longest link);
  the largest pulley of a finger, ``max(1, tau_r) r1``, is also at most one
  link length ``l``: a pulley wider than its link is no finger.
* Any hand (:class:`underact.design.Hand`): ``link_lengths`` in [0.05, 20] l
  (the unit is any length, conventionally finger 1's proximal link; a link
  below 1/20 of it is a knuckle, not a link); ``stiffnesses`` in [1e-3, 1e3]
  k1 and ``torque_ratios`` in [1e-3, 1e3] as the paper's ratios; rest angles
  as ``phi1`` for the proximal joint and ``phi2`` for every other
  (``rest_distal``); ``palm_width`` in [0, 4] l (two hands' reach); two or
  three links per finger; the fingertips apart at rest.
* Object shapes (:mod:`underact.objects`): semi-axes in [0.001, 2) l as
  radii; polygon vertices within 2 l of the reference point, convex, at
  least three; ``corner_radius`` in [1e-6, 2] l (every shape's corners are
  rounded: a skin contact needs a normal).
* Grids: at most :data:`MAX_GRASPS` grasps per sweep that keeps every grasp and
  :data:`MAX_STORE_GRASPS` per sweep reduced to quality measures, checked before any
  array is allocated, with the time and memory it would take.
* ``jobs``: an integer >= 1; more than the available cores is capped to them
  (with a note): extra processes only compete for the same cores.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .core import geometry
from .errors import InvalidParameterError
from .parameters import dollar_howe_2011 as dh

#: Largest grid of one sweep [grasps]: 1 GB of results, minutes on a laptop.
MAX_GRASPS = 100_000_000
#: Largest grid of one sweep reduced to quality measures chunk by chunk
#: (:func:`underact.sweep.sweep_to_file` with ``reduce="quality"``), whose memory
#: is bounded by a chunk and whose store by the designs: 10^10 grasps, hours on
#: a laptop. A sweep that keeps every grasp stays within :data:`MAX_GRASPS`.
MAX_STORE_GRASPS = 10_000_000_000
#: Serial cost of one grasp [s] by mechanics, rounded up from
#: benchmarks/bench_sweep.py (scenario 1 on the paper grid, one core: the chain
#: about 1 us, the contact engine about 40 us), and memory of its results
#: [bytes]: outcome (1), success (1) and max_force (8), plus the evaluation buffers (9).
SECONDS_PER_GRASP = {"paper": 2e-6, "contacts": 5e-5}
BYTES_PER_GRASP = 19


@dataclass(frozen=True)
class Limit:
    """Allowed range of one numeric parameter, with the reason for it."""

    name: str  #: API argument name
    flag: str  #: CLI flag
    units: str  #: unit, as written in messages ("" for dimensionless)
    low: float
    high: float
    low_open: bool = False
    high_open: bool = False

    @property
    def interval(self) -> str:
        """The range, e.g. ``[0.001, 2)``."""
        lo = "(" if self.low_open else "["
        hi = ")" if self.high_open else "]"
        return f"{lo}{self.low:g}, {self.high:g}{hi}"

    @property
    def allowed(self) -> str:
        """The range in words, e.g. ``a finite number in [0.001, 2) l``."""
        unit = f" {self.units}" if self.units else ""
        return f"a finite number in {self.interval}{unit}"

    def ok(self, v: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Element-wise: finite and inside the range."""
        with np.errstate(invalid="ignore"):
            above = v > self.low if self.low_open else v >= self.low
            below = v < self.high if self.high_open else v <= self.high
        return np.isfinite(v) & above & below

    def check(self, value: object, name: str | None = None) -> float:
        """``value`` as a float, or :class:`InvalidParameterError` naming ``name``."""
        v = to_float(value, name or self.name, self.allowed)
        if not self.ok(np.asarray(v)):
            raise InvalidParameterError(name or self.name, value, self.allowed)
        return v

    def check_values(self, values: ArrayLike, name: str | None = None) -> NDArray[np.float64]:
        """A scalar or 1-D array of values, each inside the range."""
        label = name or self.name
        try:
            v = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise InvalidParameterError(label, values, f"a number or 1-D sequence, {self.allowed}") from None
        if v.ndim > 1 or v.size == 0:
            raise InvalidParameterError(label, values, f"a number or a non-empty 1-D sequence, {self.allowed}")
        ok = self.ok(v)
        if not np.all(ok):
            raise InvalidParameterError(label, float(v[~ok].flat[0]), self.allowed)
        return v


def to_float(value: object, name: str, allowed: str) -> float:
    """``float(value)`` (text too), or :class:`InvalidParameterError`."""
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidParameterError(name, value, allowed) from None


def _limit(name: str, flag: str, units: str, low: float, high: float, **kw: bool) -> Limit:
    return Limit(name, flag, units, low, high, **kw)


#: Every numeric parameter, by API name (reasons in the module docstring).
LIMITS: dict[str, Limit] = {lim.name: lim for lim in (
    _limit("object_radius", "--radius", "l", 1e-3, 2.0, high_open=True),
    _limit("object_offset", "--xc", "l", -4.0, 4.0, low_open=True, high_open=True),
    _limit("torque_ratio", "--torque-ratio", "", 1e-3, 1e3),
    _limit("travel", "--travel", "l", 0.0, 2.0),
    _limit("phi1", "--rest-angles", "deg", 0.0, 90.0, low_open=True, high_open=True),
    _limit("phi2", "--rest-angles", "deg", 0.0, 180.0, high_open=True),
    _limit("stiffness_ratio", "--stiffness-ratio", "", 1e-3, 1e3),
    _limit("skin_stiffness", "--skin-stiffness", "k1/l^2", 10.0, 1e9),
    _limit("friction", "--friction", "", 0.0, 10.0),
    _limit("force_limit", "--force-limit", "k1/l", 1e-6, 1e6),
    _limit("sigma", "--sigma", "l", 1e-3, 1e3),
    _limit("x_t", "--targets", "l", -2.0, 2.0),
    _limit("link_lengths", "--link-lengths", "l", 0.05, 20.0),
    _limit("stiffnesses", "--stiffnesses", "k1", 1e-3, 1e3),
    _limit("torque_ratios", "--torque-ratios", "", 1e-3, 1e3),
    _limit("rest_distal", "--rest-angles", "deg", 0.0, 180.0, high_open=True),
    _limit("palm_width", "--palm-width", "l", 0.0, 4.0),
    _limit("semi_axis", "--axes", "l", 1e-3, 2.0, high_open=True),
    _limit("corner_radius", "--corner-radius", "l", 1e-6, 2.0),
    _limit("vertex", "--vertices", "l", -2.0, 2.0),
    _limit("x_c_step", "--xc-step", "l", 1e-3, 0.5),
    _limit("range_weight", "--range-weight", "", 0.0, 1.0),
    _limit("object_weight", "--weights", "", 0.0, math.inf, low_open=True, high_open=True),
    _limit("link_length", "--link-length", "m", 1e-4, 10.0),
    _limit("proximal_stiffness", "--proximal-stiffness", "N m/rad", 1e-6, 1e4),
    _limit("distal_stiffness", "--distal-stiffness", "N m/rad", 1e-6, 1e4),
    _limit("force_budget", "--force-budget", "N", 1e-6, 1e5),
    _limit("proximal_pulley_radius", "--proximal-pulley-radius", "m", 1e-6, 10.0),
    _limit("spool_radius", "--spool-radius", "m", 1e-6, 10.0),
    _limit("skin_stiffness_si", "--skin-stiffness", "N/m", 0.0, math.inf, low_open=True,
           high_open=True),
)}


def check(name: str, value: object, *, as_name: str | None = None) -> float:
    """Check one scalar against ``LIMITS[name]``; errors name ``as_name`` (default ``name``).

    Text is converted (the command line's values are text); the design
    objects check their arguments with :func:`check_arg`, which refuses it.
    """
    return LIMITS[name].check(value, as_name)


def refuse_non_number(name: str, value: object, allowed: str) -> None:
    """Refuse a bool or text as a numeric argument of the API: ``True`` and ``'1.0'`` are
    not numbers (``float()`` would silently read them as 1.0)."""
    if isinstance(value, bool | np.bool_ | str | bytes):
        raise InvalidParameterError(name, value, f"{allowed}, given as a number "
                                    f"(not a {type(value).__name__})")


def check_arg(name: str, value: object, *, as_name: str | None = None) -> float:
    """:func:`check` for an argument of the Python API: a bool or text is refused, not converted."""
    refuse_non_number(as_name or name, value, LIMITS[name].allowed)
    return check(name, value, as_name=as_name)


@dataclass(frozen=True)
class SweepParameter:
    """A numeric parameter of :func:`underact.sweep.sweep`: its limit and metadata."""

    limit: str  #: key of :data:`LIMITS`
    long_name: str
    units: str
    #: The value when the parameter is not given (the paper's hand); None: always given.
    default: float | None = None

    @property
    def allowed(self) -> str:
        return LIMITS[self.limit].allowed


#: Numeric parameters of :func:`underact.sweep.sweep`, in the order of its dimensions.
PARAMETERS: dict[str, SweepParameter] = {
    "r": SweepParameter("object_radius", "object radius r/l", "l"),
    "x_c": SweepParameter("object_offset", "object offset from the centerline x_c/l", "l"),
    "torque_ratio": SweepParameter("torque_ratio", "torque ratio tau_r/k_r", "1"),
    "travel": SweepParameter("travel", "forward travel after first contact y/l", "l", 0.0),
    "rest_proximal": SweepParameter("phi1", "proximal rest angle phi1 (from the palm line)",
                                    "degree", dh.REST_ANGLES_DEG[0]),
    "rest_distal": SweepParameter("phi2", "distal rest angle phi2 (relative to link 1)", "degree",
                                  dh.REST_ANGLES_DEG[1]),
    "stiffness_ratio": SweepParameter("stiffness_ratio", "stiffness ratio k_r = k2/k1", "1",
                                      dh.STIFFNESS_RATIO),
    "skin_stiffness": SweepParameter("skin_stiffness", "fingerpad skin stiffness k_s", "k1/l^2",
                                     dh.SKIN_STIFFNESS),
    "friction": SweepParameter("friction", "coefficient of friction mu", "1", dh.FRICTION),
    "force_limit": SweepParameter("force_limit", "limit on the unbalanced force F_Ru l/k1", "k1/l",
                                  dh.FORCE_LIMIT),
}


def sweep_values(name: str, value: ArrayLike) -> NDArray[np.float64] | float:
    """Validated scalar (fixed) or 1-D array (swept) of one numeric sweep parameter."""
    v = LIMITS[PARAMETERS[name].limit].check_values(value, name)
    if name == "x_c" and np.any(v < 0):
        raise InvalidParameterError(name, float(v[v < 0].flat[0]),
                                    "offsets >= 0 [l] (results are mirror-symmetric)")
    if v.ndim == 0:
        return float(v)
    if np.unique(v).size != v.size:
        raise InvalidParameterError(name, value, "a sequence without repeated values")
    if name == "x_c" and np.any(np.diff(v) <= 0):
        raise InvalidParameterError(name, value, "increasing (the range is the run from the centre)")
    return v


def tip_x(phi1: float, phi2: float) -> float:
    """Signed distance of the fingertip from the centerline at rest [l] (angles in deg)."""
    _, tip = geometry.finger_points(math.radians(phi1), math.radians(phi2))
    return float(tip[0])


def check_rest_angles(phi1: object, phi2: object, name: str = "rest_angles",
                      shown: object = None) -> tuple[float, float]:
    """Rest angles (phi1, phi2) [deg]: each in its range, and the fingertips apart at rest.

    ``cos phi1 + cos(phi1 + phi2)`` is the fingertip's signed distance from
    the centerline [l] (:func:`tip_x`); at or below 0 the two fingers cross
    each other. Errors show ``shown`` (default the pair) as the value.
    """
    shown = (phi1, phi2) if shown is None else shown
    angles = []
    for key, label, value in (("phi1", "phi1 (proximal, first angle)", phi1),
                              ("phi2", "phi2 (distal, second angle)", phi2)):
        lim = LIMITS[key]
        try:
            v = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise InvalidParameterError(name, shown, f"{label} {lim.allowed}") from None
        if not lim.ok(np.asarray(v)):
            raise InvalidParameterError(name, shown, f"{label} {lim.allowed}")
        angles.append(v)
    gap = tip_x(angles[0], angles[1])
    if gap <= 0:
        raise InvalidParameterError(
            name, shown, "angles whose fingertips stay apart at rest, "
            f"cos(phi1) + cos(phi1 + phi2) > 0 (here {gap:.3g}: the fingers cross)")
    return angles[0], angles[1]


def check_fits(radius: float, half_gap: float, name: str = "object_radius",
               rest: str = "") -> None:
    """Refuse an object that cannot pass between the fingertips (``r >= half gap``)."""
    if radius >= half_gap:
        raise InvalidParameterError(
            name, radius, f"< {half_gap:.4g} l (half the fingertip gap of the hand{rest}: "
            "a larger object cannot reach the proximal links)")


def grid_points(start: float, stop: float, step: float) -> int:
    """Number of points of the range ``start:stop:step`` (stop included within 1e-9 of a step).

    A count too large for a float (``1:2:5e-324``) is returned as ``2**63``.
    """
    with np.errstate(over="ignore"):
        q = (stop - start) / step + 1e-9
    return math.floor(q) + 1 if math.isfinite(q) else 2**63


def parse_grid(text: str, name: str = "grid") -> NDArray[np.float64]:
    """Parse a grid specification: ``0.1,0.5,0.9`` or ``start:stop:step``.

    A range includes ``stop`` when it lies on the grid within rounding
    (1e-9 of a step); values are rounded to 10 decimals so ``0.1:0.9:0.1``
    gives exactly 0.1, 0.2, ... 0.9. A range of more than
    :data:`MAX_GRASPS` points is refused before it is allocated.

    Parameters
    ----------
    text : str
        The specification.
    name : str
        Name of the flag or parameter, used in error messages.

    Returns
    -------
    ndarray
        The grid values, 1-D and non-empty.

    Raises
    ------
    InvalidParameterError
        For non-numbers, a zero or negative step, an empty or too large range.
    """
    allowed = "a comma list like 0.1,0.5,0.9 or a range start:stop:step with step > 0"
    parts = str(text).split(":")
    try:
        numbers = [float(p) for p in (parts if len(parts) == 3 else str(text).split(","))]
    except ValueError:
        raise InvalidParameterError(name, text, allowed) from None
    if len(parts) not in (1, 3) or not np.all(np.isfinite(numbers)):
        raise InvalidParameterError(name, text, allowed)
    if len(parts) == 1:
        return np.array(numbers)
    start, stop, step = numbers
    if step <= 0 or stop < start:
        raise InvalidParameterError(name, text, "a non-empty range start:stop:step with step > 0 and stop >= start")
    n = check_points(grid_points(start, stop, step), name, text)
    return np.round(start + np.arange(n, dtype=np.float64) * step, 10)


def check_points(n: int, name: str, text: object) -> int:
    """Refuse a grid axis of more than :data:`MAX_GRASPS` points before it is allocated."""
    if n > MAX_GRASPS:
        raise InvalidParameterError(name, text, f"a grid of at most {MAX_GRASPS:,} points "
                                    f"(this one has {n:.3g}; {estimate(n)})")
    return n


def _duration(seconds: float) -> str:
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.2g} s"


def _size(n_bytes: float) -> str:
    for unit, size in (("TiB", 2.0**40), ("GiB", 2.0**30), ("MiB", 2.0**20)):
        if n_bytes >= size:
            return f"{n_bytes / size:.3g} {unit}"
    return f"{n_bytes:.3g} bytes"


def estimate(grasps: float, jobs: int = 1, mechanics: str = "paper") -> str:
    """Time and memory a sweep of ``grasps`` would take under ``mechanics``, in words."""
    seconds = grasps * SECONDS_PER_GRASP[mechanics] / max(jobs, 1)
    return (f"about {_duration(seconds)} on {jobs} core{'s' if jobs > 1 else ''} "
            f"and {_size(grasps * BYTES_PER_GRASP)} of memory")


def check_grid_size(grasps: int, jobs: int = 1, name: str = "grid", *,
                    limit: int | None = None, mechanics: str = "paper") -> None:
    """Refuse a sweep of more than ``limit`` (default :data:`MAX_GRASPS`) grasps, with its cost."""
    limit = MAX_GRASPS if limit is None else limit
    if grasps > limit:
        cost = estimate(grasps, jobs, mechanics)
        raise InvalidParameterError(name, f"{grasps:,} grasps",
                                    f"at most {limit:,} grasps per sweep ({cost}); "
                                    "split it or use coarser steps")


def available_cores() -> int:
    """Cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def check_jobs(jobs: object, name: str = "jobs") -> tuple[int, str | None]:
    """Worker count: ``None`` is every core; above the core count it is capped.

    Returns
    -------
    (int, str or None)
        The count to use and, when capped, a note saying so.
    """
    cores = available_cores()
    if jobs is None:
        return cores, None
    if isinstance(jobs, bool) or not isinstance(jobs, int | np.integer) or jobs < 1:
        raise InvalidParameterError(name, jobs, "None (all cores) or an integer >= 1")
    if jobs > cores:
        return cores, f"{name} = {jobs} capped to the {cores} available core{'s' if cores > 1 else ''}"
    return int(jobs), None


#: Where the tasks of a sweep run (:mod:`underact.backends`).
BACKENDS = ("process", "serial", "dask")


def check_engine(jobs: object, backend: object, dask_address: object = None) -> tuple[int, str | None]:
    """Backend and worker count of a sweep; the jobs to use and a note if capped.

    ``backend`` is one of :data:`BACKENDS`;
    ``dask_address`` needs ``backend="dask"``, and with an address the
    scheduler's workers run the tasks, so ``jobs`` must stay None.
    """
    if backend not in BACKENDS:
        raise InvalidParameterError("backend", backend, f"one of {', '.join(BACKENDS)}")
    if dask_address is not None and backend != "dask":
        raise InvalidParameterError("dask_address", dask_address,
                                    "left out (None) unless backend='dask' (the address of a Dask "
                                    "scheduler, whose workers run the sweep)")
    if dask_address is not None and jobs is not None:
        raise InvalidParameterError("jobs", jobs, "None with a dask_address "
                                    "(the scheduler's workers run the tasks)")
    return check_jobs(jobs)


def check_sweep(choices: Mapping[str, str | Sequence[str]],
                grids: Mapping[str, NDArray[np.float64] | float], *,
                max_grasps: int | None = None) -> None:
    """Checks across the parameters of one sweep, before any work.

    * travel > 0 only when every scenario is 1a (the others ignore it);
    * every rest-angle pair keeps the fingertips apart, and every radius
      passes between the fingertips of every swept hand (as for one grasp);
    * the grid has at most ``max_grasps`` (default :data:`MAX_GRASPS`) grasps.
    """
    scenarios = [choices["scenario"]] if isinstance(choices["scenario"], str) else list(choices["scenario"])
    travel = np.atleast_1d(grids["travel"])
    if np.any(travel > 0) and any(s != "1a" for s in scenarios):
        raise InvalidParameterError("travel", float(travel.max()),
                                    "0 unless every scenario is 1a (the others ignore travel)")
    gaps = []
    for phi1 in np.atleast_1d(grids["rest_proximal"]):
        for phi2 in np.atleast_1d(grids["rest_distal"]):
            check_rest_angles(float(phi1), float(phi2), "rest_proximal/rest_distal")
            gaps.append((tip_x(float(phi1), float(phi2)), float(phi1), float(phi2)))
    gap, phi1, phi2 = min(gaps)
    check_fits(float(np.max(grids["r"])), gap, "r", f" with rest angles {phi1:g}/{phi2:g} deg")
    n = math.prod(np.size(v) for v in grids.values())
    n *= math.prod(1 if isinstance(v, str) else len(v) for v in choices.values())
    mechanics = choices.get("mechanics", "paper")
    laws = choices.get("contact_law", "skin")
    if "paper" in ([mechanics] if isinstance(mechanics, str) else mechanics) and \
            any(law != "skin" for law in ([laws] if isinstance(laws, str) else laws)):
        raise InvalidParameterError("contact_law", laws, "skin when mechanics includes paper "
                                    "(the paper's chain is built on the elastic skin)")
    slowest = "contacts" if "contacts" in ([mechanics] if isinstance(mechanics, str) else mechanics) \
        else "paper"
    check_grid_size(n, limit=max_grasps, mechanics=slowest)


def hand_reach(phi1: float, phi2: float) -> float:
    """Largest ``x`` of any point of the hand at rest [l] (angles in deg)."""
    joint, tip = geometry.finger_points(math.radians(phi1), math.radians(phi2))
    return float(max(joint[0], tip[0], 0.0))


def check_targets(x_t: ArrayLike, reach: float, name: str = "x_t") -> NDArray[np.float64]:
    """Targets on the hand: ``|x_t| <= reach`` (:func:`hand_reach`), distinct, finite."""
    on_hand = Limit(name, LIMITS["x_t"].flag, "l", -reach, reach)
    try:
        v = np.atleast_1d(on_hand.check_values(x_t, name))
    except InvalidParameterError as exc:
        raise InvalidParameterError(name, exc.value, f"{exc.allowed}, the reach of the hand at rest "
                                    "(a target outside the hand)") from None
    if np.unique(v).size != v.size:
        raise InvalidParameterError(name, x_t, "distinct values")
    return v


def check_sigma(sigma: ArrayLike, name: str = "sigma") -> NDArray[np.float64]:
    """Distinct standard deviations, each in ``LIMITS['sigma']``."""
    v = np.atleast_1d(LIMITS["sigma"].check_values(sigma, name))
    if np.unique(v).size != v.size:
        raise InvalidParameterError(name, sigma, "distinct values")
    return v


#: CLI flag of API names that are not keys of :data:`LIMITS`.
FLAGS: dict[str, str] = {
    "r": "--radius", "x_c": "--xc-step/--xc-stop", "rest_angles": "--rest-angles",
    "rest_proximal": "--rest-angles", "rest_distal": "--rest-angles",
    "rest_proximal/rest_distal": "--rest-angles", "path": "file", "ds": "file",
    "qds": "file", "grid": "grid options (--radius, --xc-step, --torque-ratio, ...)",
}


def flag_for(name: str, overrides: Mapping[str, str] | None = None) -> str:
    """The CLI flag of an API parameter name (``object_radius`` -> ``--radius``)."""
    if overrides and name in overrides:
        return overrides[name]
    if name.startswith("-"):
        return name
    if name in FLAGS:
        return FLAGS[name]
    if name in LIMITS:
        return LIMITS[name].flag
    return "--" + name.replace("_", "-")


def parse_rest_angles(text: str, name: str = "rest_angles") -> tuple[float, float]:
    """Parse ``"25,45"`` into checked rest angles (phi1, phi2) [deg]."""
    parts = str(text).split(",")
    if len(parts) != 2:
        raise InvalidParameterError(name, text, "two comma-separated angles phi1,phi2 in degrees, e.g. 25,45")
    return check_rest_angles(parts[0].strip(), parts[1].strip(), name, shown=text)
