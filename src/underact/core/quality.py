"""Quality measures of Section 3.1.1: Gaussian weighting of grasp range and force.

Pure NumPy/SciPy kernels in the paper's units: offsets, ranges and standard
deviations in link lengths [l], forces ``F_Ru l/k1`` in [k1/l].

Choices the paper leaves open (OPEN-QUESTIONS 7 and 12):

* **Range.** ``x_cmax`` is the largest offset of the contiguous run of
  accepted grasps that starts at the first grid offset (the centre,
  ``x_c = 0``). Accepted points beyond the first rejected one do not count:
  the range must be an interval ``[-x_cmax, x_cmax]``. Which grasps are
  accepted (enveloped, or strictly successful) is the caller's mask.
* **No range.** When the centre itself fails the run is empty:
  ``x_cmax = NaN``, ``Q_xcmax = 0``, ``Q_FRu = NaN`` and ``Q = 0``.
* **Centre only.** A one-point run has ``x_cmax = 0``: ``Q_xcmax = 0`` and so
  ``Q = 0``; ``Q_FRu`` is its limit for a vanishing range, ``F_Ru(0)``.
* **Integration rule.** Both integrals of ``Q_FRu`` use the trapezoid rule on
  the grid offsets of the run, mirrored to negative offsets with
  ``F_Ru(-x) = F_Ru(x)``. Numerator and denominator use the same rule, so a
  constant force gives exactly that constant.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtr

from ..errors import InvalidParameterError

Array = NDArray[np.float64]


def gaussian_weight(x_c: ArrayLike, x_t: ArrayLike, sigma: ArrayLike) -> Array:
    """Normal density ``z`` of the object offset, Section 3.1.1.

    ``z = exp(-(x_c - x_t)**2 / (2 sigma**2)) / (sigma sqrt(2 pi))``.

    Parameters
    ----------
    x_c : array_like
        Object offset ``x_c/l`` [l].
    x_t : array_like
        Target position ``x_t/l``, the mean of the distribution [l].
    sigma : array_like
        Standard deviation ``sigma/l`` [l], > 0.

    Returns
    -------
    ndarray
        Density [1/l], broadcast over the inputs.
    """
    u = (np.asarray(x_c, dtype=float) - np.asarray(x_t, dtype=float)) / np.asarray(sigma, dtype=float)
    return np.exp(-0.5 * u**2) / (np.asarray(sigma, dtype=float) * np.sqrt(2.0 * np.pi))


def _outer(batch: Array, x_t: ArrayLike, sigma: ArrayLike) -> tuple[Array, Array, tuple[int, ...]]:
    """Flattened ``x_t``, ``sigma`` (broadcast together) and the result shape."""
    x_t, sigma = np.broadcast_arrays(np.asarray(x_t, dtype=float), np.asarray(sigma, dtype=float))
    return x_t.ravel(), sigma.ravel(), batch.shape + x_t.shape


def range_quality(x_cmax: ArrayLike, x_t: ArrayLike, sigma: ArrayLike) -> Array:
    """Probability of an object inside the successful range, ``Q_xcmax`` (Section 3.1.1).

    ``Q_xcmax = Phi((x_cmax - x_t)/sigma) - Phi((-x_cmax - x_t)/sigma)``, with
    ``Phi`` the standard normal CDF. Example: ``x_cmax = 0.5``, ``x_t = 0.2``,
    ``sigma = 0.5`` gives ``Phi(0.6) - Phi(-1.4) = 0.7257469 - 0.0807567 = 0.6449902``.

    Parameters
    ----------
    x_cmax : array_like
        Successful grasp range ``x_cmax/l`` [l]; NaN (no range) gives 0.
    x_t : array_like
        Target position ``x_t/l`` [l].
    sigma : array_like
        Standard deviation ``sigma/l`` [l], > 0.

    Returns
    -------
    ndarray
        ``Q_xcmax`` [-] of shape ``x_cmax.shape + broadcast(x_t, sigma).shape``
        (an outer product of the batch and the weightings).
    """
    x_cmax = np.asarray(x_cmax, dtype=float)
    x_t, sigma, shape = _outer(x_cmax, x_t, sigma)
    half = x_cmax[..., None]
    q = ndtr((half - x_t) / sigma) - ndtr((-half - x_t) / sigma)
    return np.where(np.isnan(half), 0.0, q).reshape(shape)


def run_length(mask: ArrayLike, axis: int = -1) -> NDArray[np.intp]:
    """Number of leading ``True`` values along ``axis``: the run from the centre.

    The grid points of the successful range ``[0, x_cmax]`` (Section 2.3).

    Parameters
    ----------
    mask : array_like of bool
        Accepted grasps, ordered by increasing offset ``x_c`` along ``axis``.
    axis : int
        The ``x_c`` axis.

    Returns
    -------
    ndarray of int
        Run length (0 when the first point is rejected), ``mask`` without ``axis``.
    """
    mask = np.moveaxis(np.asarray(mask, dtype=bool), axis, -1)
    n = mask.shape[-1]
    return np.where(mask.all(axis=-1), n, np.argmin(mask, axis=-1))


def largest_contiguous_range(mask: ArrayLike, x_c: ArrayLike, axis: int = -1) -> Array:
    """Successful grasp range ``x_cmax`` from a mask along the ``x_c`` axis (Section 2.3).

    The largest accepted ``x_c`` over the contiguous run from the centre (the
    first grid offset). If every offset of the grid is accepted the range is
    the last offset: the grid truncates it.

    Parameters
    ----------
    mask : array_like of bool
        Accepted grasps along ``axis``.
    x_c : array_like
        Offsets ``x_c/l`` of that axis, increasing, first one the centre [l].
    axis : int
        The ``x_c`` axis.

    Returns
    -------
    ndarray
        ``x_cmax/l`` [l]; NaN where the run is empty (the centre fails).
    """
    x_c = np.asarray(x_c, dtype=float)
    n = run_length(mask, axis)
    return np.where(n > 0, x_c[np.maximum(n - 1, 0)], np.nan)


def _check_offsets(x_c: Array) -> None:
    if x_c.ndim != 1 or x_c.size == 0 or x_c[0] != 0.0 or np.any(np.diff(x_c) <= 0):
        raise InvalidParameterError("x_c", x_c, "a non-empty increasing grid starting at 0 [l]")


def trapezoid_weights(x_c: ArrayLike, n_run: ArrayLike) -> Array:
    """Trapezoid-rule weights of each grid offset for integrals over ``[0, x_c[n_run-1]]``.

    The integration rule of the Section 3.1.1 integrals (OPEN-QUESTIONS 12).

    Parameters
    ----------
    x_c : array_like
        Increasing offsets ``x_c/l`` [l], 1-D of length ``n``.
    n_run : array_like of int
        Number of leading grid points in the integration range.

    Returns
    -------
    ndarray
        Weights [l] of shape ``n_run.shape + (n,)``; zero outside the run, all
        zero for runs of 0 or 1 point.
    """
    x_c = np.asarray(x_c, dtype=float)
    last = np.asarray(n_run)[..., None] - 1
    j = np.arange(x_c.size)
    left = np.where((j > 0) & (j <= last), np.diff(x_c, prepend=x_c[0]), 0.0)
    right = np.where(j < last, np.diff(x_c, append=x_c[-1]), 0.0)
    return 0.5 * (left + right)


def force_quality(max_force: ArrayLike, n_run: ArrayLike, x_c: ArrayLike,
                  x_t: ArrayLike, sigma: ArrayLike) -> Array:
    """Gaussian-weighted mean of the maximum unbalanced force, ``Q_FRu`` (Section 3.1.1).

    ``Q_FRu = int F_Ru z dx / int z dx`` over ``[-x_cmax, x_cmax]``. With
    ``F_Ru(-x) = F_Ru(x)`` both integrals fold onto ``[0, x_cmax]`` with the
    weight ``z(x) + z(-x)``, evaluated by :func:`trapezoid_weights` on the
    grid points of the run. A one-point run gives ``F_Ru(0)``; an empty run NaN.

    Parameters
    ----------
    max_force : array_like
        Maximum unbalanced force ``F_Ru l/k1`` [k1/l], ``x_c`` on the last
        axis; values outside the run are ignored (may be NaN).
    n_run : array_like of int
        Run length from :func:`run_length`, shape ``max_force.shape[:-1]``.
    x_c : array_like
        Offsets ``x_c/l`` [l], 1-D, increasing, starting at 0.
    x_t : array_like
        Target positions ``x_t/l`` [l].
    sigma : array_like
        Standard deviations ``sigma/l`` [l], > 0.

    Returns
    -------
    ndarray
        ``Q_FRu`` [k1/l] of shape ``n_run.shape + broadcast(x_t, sigma).shape``.
    """
    x_c = np.asarray(x_c, dtype=float)
    _check_offsets(x_c)
    force = np.asarray(max_force, dtype=float)
    n_run = np.asarray(n_run)
    x_t, sigma, shape = _outer(n_run, x_t, sigma)
    weight = gaussian_weight(x_c[:, None], x_t, sigma) + gaussian_weight(-x_c[:, None], x_t, sigma)
    trap = trapezoid_weights(x_c, n_run)
    num = np.where(trap > 0, force * trap, 0.0) @ weight
    den = trap @ weight
    with np.errstate(invalid="ignore", divide="ignore"):
        q = num / den
    q = np.where((n_run == 1)[..., None], force[..., :1], q)
    q = np.where((n_run == 0)[..., None], np.nan, q)
    return q.reshape(shape)


def overall_quality(q_range: ArrayLike, q_force: ArrayLike) -> Array:
    """Overall quality ``Q = Q_xcmax / Q_FRu`` (Section 3.1.1).

    Parameters
    ----------
    q_range : array_like
        ``Q_xcmax`` [-] from :func:`range_quality`.
    q_force : array_like
        ``Q_FRu`` [k1/l] from :func:`force_quality`.

    Returns
    -------
    ndarray
        ``Q`` [l/k1]; 0 where ``Q_xcmax == 0`` (no range, or the centre
        only), ``inf`` where a non-empty range has zero weighted force.
    """
    q_range = np.asarray(q_range, dtype=float)
    q_force = np.asarray(q_force, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = q_range / q_force
    return np.where(q_range == 0, 0.0, q)


# --- Two-sided ranges: hands that are not mirror symmetric -------------------------------


def contiguous_run(mask: ArrayLike, anchor: int) -> tuple[int, int]:
    """Start and stop (exclusive) of the run of accepted grasps that contains ``anchor``.

    The generalisation of :func:`run_length` to a grid on both sides of the
    centre: for a hand that is not mirror symmetric the successful range is an
    interval ``[x_lo, x_hi]`` whose ends are found separately. Example:
    ``mask = [F, T, T, T, F, T]`` with ``anchor = 2`` gives ``(1, 4)``.

    Parameters
    ----------
    mask : array_like of bool
        Accepted grasps along an increasing 1-D grid of offsets.
    anchor : int
        Index of the grid point the run must contain (the centre, ``x_c = 0``).

    Returns
    -------
    (int, int)
        ``start, stop`` with ``mask[start:stop]`` all True; ``(anchor, anchor)``
        (empty) when ``mask[anchor]`` is False.
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 1 or not 0 <= anchor < mask.size:
        raise InvalidParameterError("anchor", anchor, f"an index of the 1-D grid [0, {mask.size})")
    if not mask[anchor]:
        return anchor, anchor
    rejected = np.flatnonzero(~mask)
    below, above = rejected[rejected < anchor], rejected[rejected > anchor]
    start = int(below[-1]) + 1 if below.size else 0
    stop = int(above[0]) if above.size else mask.size
    return start, stop


def interval_range_quality(x_lo: ArrayLike, x_hi: ArrayLike, x_t: ArrayLike,
                           sigma: ArrayLike) -> Array:
    """Probability of an object inside the range ``[x_lo, x_hi]``: ``Q_xcmax`` of Section 3.1.1.

    ``Phi((x_hi - x_t)/sigma) - Phi((x_lo - x_t)/sigma)``; with ``x_lo = -x_cmax``
    and ``x_hi = x_cmax`` it is :func:`range_quality`, with the same arithmetic
    (equal to the last bit). Example: ``[-0.2, 0.5]``, ``x_t = 0.1``,
    ``sigma = 0.5`` gives ``Phi(0.8) - Phi(-0.6) = 0.7881446 - 0.2742531 = 0.5138915``.

    Parameters
    ----------
    x_lo, x_hi : array_like
        Ends of the successful range [l], ``x_lo <= x_hi``; NaN (no range) gives 0.
    x_t : array_like
        Target position ``x_t/l`` [l].
    sigma : array_like
        Standard deviation ``sigma/l`` [l], > 0.

    Returns
    -------
    ndarray
        ``Q_xcmax`` [-], the inputs broadcast together.
    """
    x_lo, x_hi = np.asarray(x_lo, dtype=float), np.asarray(x_hi, dtype=float)
    x_t, sigma = np.asarray(x_t, dtype=float), np.asarray(sigma, dtype=float)
    q = ndtr((x_hi - x_t) / sigma) - ndtr((x_lo - x_t) / sigma)
    return np.where(np.isnan(x_lo) | np.isnan(x_hi), 0.0, q)


def interval_force_quality(max_force: ArrayLike, x_c: ArrayLike, start: int, stop: int,
                           x_t: ArrayLike, sigma: ArrayLike) -> Array:
    """``Q_FRu`` over the range ``[x_c[start], x_c[stop - 1]]`` of any hand (Section 3.1.1).

    ``int F_Ru z dx / int z dx`` by the trapezoid rule on the grid points of
    the run, without the mirror fold of :func:`force_quality` (the forces on
    both sides are the hand's own). For a symmetric hand on a grid mirrored
    about 0 it equals :func:`force_quality` to rounding. A one-point run gives
    its force; an empty run NaN.

    Parameters
    ----------
    max_force : array_like
        ``F_Ru l/k1`` [k1/l] at each grid point, 1-D; values outside the run are ignored.
    x_c : array_like
        Increasing offsets [l], 1-D, the same length.
    start, stop : int
        The run, from :func:`contiguous_run`.
    x_t : array_like
        Target positions ``x_t/l`` [l].
    sigma : array_like
        Standard deviations ``sigma/l`` [l], > 0.

    Returns
    -------
    ndarray
        ``Q_FRu`` [k1/l] of shape ``broadcast(x_t, sigma).shape``.
    """
    x_c = np.asarray(x_c, dtype=float)
    force = np.asarray(max_force, dtype=float)
    x_t, sigma = np.broadcast_arrays(np.asarray(x_t, dtype=float), np.asarray(sigma, dtype=float))
    n = stop - start
    if n <= 0:
        return np.full(x_t.shape, np.nan)
    if n == 1:
        return np.full(x_t.shape, force[start])
    x = x_c[start:stop]
    trap = trapezoid_weights(x, n)
    weight = gaussian_weight(x[:, None], x_t.ravel(), sigma.ravel())
    return ((force[start:stop] * trap) @ weight / (trap @ weight)).reshape(x_t.shape)


def blended_quality(q_range: ArrayLike, q_force: ArrayLike, range_weight: float) -> Array:
    """Overall quality with range and force weighted by ``w``: ``Q_xcmax^(2w) / Q_FRu^(2(1-w))``.

    The paper's remark that the relative weighting of ``Q_FRu`` and
    ``Q_xcmax`` "might be varied based on the specific scenario" (Section
    3.1.1) and that massive objects favour range over low force (Section 4).
    ``w = 1/2`` is :func:`overall_quality` exactly; ``w = 1`` ranks by range
    alone (``Q_xcmax^2``), ``w = 0`` by force alone (``1/Q_FRu^2``). As for
    ``Q``, the value is 0 where ``Q_xcmax == 0``.

    Parameters
    ----------
    q_range : array_like
        ``Q_xcmax`` [-].
    q_force : array_like
        ``Q_FRu`` [k1/l].
    range_weight : float
        ``w`` in [0, 1].

    Returns
    -------
    ndarray
        The blended quality [l^(2(1-w))/k1^(2(1-w))].
    """
    q_range = np.asarray(q_range, dtype=float)
    q_force = np.asarray(q_force, dtype=float)
    w = float(range_weight)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = q_range ** (2.0 * w) / q_force ** (2.0 * (1.0 - w))
    return np.where(q_range == 0, 0.0, q)
