"""Finger 2's free closing and the certified search for an early link-4 contact.

Before link 3 touches, finger 2 closes freely, ``psi3 = phi1 + T``, ``psi4 =
phi2 + rho T`` (Section 2.2); its distal link may meet the object first, at
its tip or along its length (Section 2.1.2, OPEN-QUESTIONS 4). Compiled per
grasp, for :mod:`.chain` and :mod:`.fused`. Lengths [l], angles [rad],
torques [k1].
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: Finest torque step of the search for an early link-4 contact, as a
#: fraction of finger 2's free closing (OPEN-QUESTIONS 4); steps are larger
#: wherever the clearance certifies it.
CLOSING_SAMPLES = 512
BISECTION_STEPS = 40
#: Bound on the round-off of a computed link-4 clearance, relative to the
#: size of the coordinates (a few ulp: at most 4e-16 measured against
#: 120-bit arithmetic, so a 50-fold margin). The rounding of the angle
#: ``psi3 + psi4`` adds about ``|psi3 + psi4| * 1.1e-16`` and is covered while
#: link 4 has not folded (``psi4 <= pi``): a search result matters only there,
#: since a fold before the contact decides the outcome (``fused._grasp``). At
#: the largest torque ratios ``psi4`` passes thousands of radians after the
#: fold, where the bound no longer holds and nothing depends on it.
GAP_ROUNDOFF = 2e-14
#: Clearance that :func:`_stays_clear` must prove for the rest of the closing,
#: in units of the round-off bound ``eps`` of one computed clearance
#: (``GAP_ROUNDOFF``): the bound, computed from the same link position with a
#: few more operations of the same size, is within ``eps`` of the exact one, so
#: the exact clearance stays above ``2 eps`` and every clearance the full
#: search would compute later is positive: it would end clear too.
CLEAR_MARGIN = 3.0
#: Secant steps that locate the clearance's root for the certified bisection.
SECANT_STEPS = 8
#: Relative margin of :func:`_link4_inside`: a squared distance further than
#: this from ``r**2`` decides the sign of the clearance without its square
#: root. The roundings of the squares, their sum, ``r**2``, the margin's own
#: product and ``hypot`` (at most 1 ulp) move the comparison by less than
#: ``12 * 2**-53 = 1.4e-15``.
SIGN_MARGIN = 1e-14


@numba.njit(cache=True)
def _link4_gap(x: float, y: float, r: float, psi3: float, psi4: float) -> tuple[float, float]:
    """Clearance of finger 2's link 4 from the object and the closest-point parameter."""
    return _gap_at(x, y, r, np.cos(psi3), np.sin(psi3), np.cos(psi3 + psi4), np.sin(psi3 + psi4))


@numba.njit(cache=True)
def _gap_at(x: float, y: float, r: float, jx: float, jy: float, dx: float,
            dy: float) -> tuple[float, float]:
    """:func:`_link4_gap` from joint 3 ``(jx, jy)`` and link 4's direction ``(dx, dy)``."""
    ex, ey, s = _offset(x, y, jx, jy, dx, dy)
    return np.hypot(ex, ey) - r, s


@numba.njit(cache=True)
def _offset(x: float, y: float, jx: float, jy: float, dx: float,
            dy: float) -> tuple[float, float, float]:
    """The object centre's offset [l] from link 4's closest point and that point's parameter."""
    s = min(max((x - jx) * dx + (y - jy) * dy, 0.0), 1.0)
    return x - jx - s * dx, y - jy - s * dy, s


@numba.njit(cache=True)
def _link4_inside(x: float, y: float, r: float, psi3: float,
                  psi4: float) -> tuple[bool, float]:
    """Whether :func:`_link4_gap` is negative, and its closest-point parameter.

    The same sign as ``_link4_gap(...)[0] < 0.0``, from the squared distance
    where it is clear (:data:`SIGN_MARGIN`), else from the clearance itself.
    """
    ex, ey, s = _offset(x, y, np.cos(psi3), np.sin(psi3), np.cos(psi3 + psi4),
                        np.sin(psi3 + psi4))
    q, rr = ex * ex + ey * ey, r * r
    if q < rr * (1.0 - SIGN_MARGIN):
        return True, s
    if q > rr * (1.0 + SIGN_MARGIN):
        return False, s
    return np.hypot(ex, ey) - r < 0.0, s


@numba.njit(cache=True)
def link4_contact(x: float, y: float, r: float, phi1: float, phi2: float, rho: float,
                   t_max: float) -> tuple[float, bool]:
    """First torque in ``(0, t_max]`` at which finger 2's link 4 meets the object.

    Finger 2 closes freely, ``psi3 = phi1 + T``, ``psi4 = phi2 + rho T``; in
    its finger frame the object is at ``(x, y) = (-x_c, y_c)``. No point of
    link 4 moves faster than ``2 + rho`` [l per unit torque], so a clearance
    ``g`` cannot close within a torque step ``g / (2 + rho)``: the search
    advances by that certified step (never less than ``t_max /
    CLOSING_SAMPLES``) and bisects the first step that ends inside the
    object (:func:`_bisect`). It stops early where :func:`_stays_clear`
    proves that link 4 stays clear for the rest of the closing. Returns
    ``(T_hit, at_tip)``, ``T_hit = inf`` where link 4 stays clear.
    """
    return link4_contact_from(x, y, r, phi1, phi2, rho, t_max, np.cos(phi1), np.sin(phi1),
                              np.cos(phi1 + phi2), np.sin(phi1 + phi2))


@numba.njit(cache=True)
def link4_contact_from(x: float, y: float, r: float, phi1: float, phi2: float, rho: float,
                       t_max: float, jx: float, jy: float, dx: float,
                       dy: float) -> tuple[float, bool]:
    """:func:`link4_contact` given the rest shape's joint 3 ``(jx, jy)`` and link 4's direction.

    Grasps that share the rest angles share this trigonometry (``(cos phi1,
    sin phi1)`` and ``(cos(phi1 + phi2), sin(phi1 + phi2))``).
    """
    speed = 2.0 + rho
    min_step = t_max / CLOSING_SAMPLES
    margin = CLEAR_MARGIN * GAP_ROUNDOFF * (2.0 + abs(x) + abs(y) + r)
    lo = 0.0
    gap, _ = _gap_at(x, y, r, jx, jy, dx, dy)
    g_lo = gap
    while lo < t_max:
        if gap > t_max - lo + margin and _stays_clear(x, y, r, jx, jy, dx, dy, 1.0 + rho,
                                                      t_max - lo, margin):
            return np.inf, False
        hi = min(lo + max(gap / speed, min_step), t_max)
        psi3 = phi1 + hi
        psi34 = psi3 + (phi2 + rho * hi)
        jx, jy, dx, dy = np.cos(psi3), np.sin(psi3), np.cos(psi34), np.sin(psi34)
        gap, s = _gap_at(x, y, r, jx, jy, dx, dy)
        if gap < 0.0:
            hi, s = _bisect(x, y, r, phi1, phi2, rho, lo, hi, g_lo, gap, s)
            if s != s:  # the last bisection step was decided without evaluating there
                _, s = _link4_gap(x, y, r, phi1 + hi, phi2 + rho * hi)
            return hi, s > 1.0 - 1e-6
        lo, g_lo = hi, gap
    return np.inf, False


@numba.njit(cache=True)
def _stays_clear(x: float, y: float, r: float, jx: float, jy: float, dx: float, dy: float,
                 omega: float, span: float, margin: float) -> bool:
    """Whether link 4 stays further than ``margin`` [l] from the object for a further torque ``span``.

    Link 4 runs from joint 3 ``J = (jx, jy)`` along ``D = (dx, dy)`` [l];
    over a torque ``span`` its point ``P(s) = J + s D`` moves at most ``(1 +
    s omega) span`` (``J`` turns at rate 1, ``D`` at ``omega = 1 + rho``), so
    the clearance stays above ``min_s phi(s) - span - r`` with ``phi(s) =
    |C - P(s)| - k s``, ``k = omega span``. With ``u = C - J``, ``p = u . D``
    and ``d = |u x D|``, ``|C - P(s)| = sqrt(d**2 + (s - p)**2)``, so ``phi``
    is convex and its minimum on ``[0, 1]`` is at least each of: the
    unconstrained minimum ``d sqrt(1 - k**2) - k p`` (where ``k < 1``), and
    the tangents at either end, ``phi(0) + min(phi'(0), 0)`` and ``phi(1) -
    max(phi'(1), 0)``. The largest of these is the minimum itself (exact
    arithmetic); ``margin`` covers its round-off and that of later
    clearances.
    """
    ux, uy = x - jx, y - jy
    p = ux * dx + uy * dy
    d = abs(ux * dy - uy * dx)
    k = omega * span
    f0, f1 = np.sqrt(d * d + p * p), np.sqrt(d * d + (1.0 - p) * (1.0 - p))
    low = max(f0 + min(-p / f0 - k, 0.0) if f0 > 0.0 else -k,
              f1 - k - max((1.0 - p) / f1 - k, 0.0) if f1 > 0.0 else -k)
    if k < 1.0:
        low = max(low, d * np.sqrt(1.0 - k * k) - k * p)
    return low - span - r > margin


@numba.njit(cache=True)
def _closing_gap(x: float, y: float, r: float, phi1: float, phi2: float, rho: float,
                 t: float) -> float:
    """Clearance of link 4 at torque ``t`` of finger 2's free closing (:func:`link4_contact`)."""
    return _link4_gap(x, y, r, phi1 + t, phi2 + rho * t)[0]


@numba.njit(cache=True)
def _bisect(x: float, y: float, r: float, phi1: float, phi2: float, rho: float, lo: float,
            hi: float, g_lo: float, g_hi: float, s_hi: float) -> tuple[float, float]:
    """``BISECTION_STEPS`` bisections of a torque step with ``g(lo) >= 0 > g(hi)``.

    Returns the last ``hi`` and link 4's closest-point parameter there
    (``s_hi`` is that of the first ``hi``), NaN if it was not evaluated.

    Each step needs only the sign of the computed clearance ``g`` at the
    midpoint. It is evaluated until ``g`` is certified strictly decreasing
    on the bracket; from then on the sign is known from the midpoint's
    position relative to the root (found by secant steps), and the sign of
    ``g`` is computed only within round-off of the root (mostly without its
    square root, :func:`_link4_inside`). The result is that of plain
    bisection, at about a third of the evaluations.

    Certificate: in link 4's frame the object centre is ``q = R(-theta)(C -
    J)`` with ``J`` joint 3 (``|J| = 1``, rate 1) and ``theta`` turning at
    ``w = 1 + rho``, so ``|q'| <= V = 1 + w (|C| + 1)`` and ``|q''| <= A = 1 +
    2 w + w**2 (|C| + 1)``. ``g + r`` is the distance of ``q`` from a fixed
    segment, whose gradient is ``2/f``-Lipschitz at distances ``>= f``, so
    ``g'`` is ``M = 2 V**2 / f + A``-Lipschitz on the bracket and, by the mean
    value theorem, ``-g' >= (g(lo) - g(hi)) / dT - M dT``. A computed ``g``
    is within ``eps`` of the exact one (``GAP_ROUNDOFF``).
    """
    eps = GAP_ROUNDOFF * (2.0 + abs(x) + abs(y) + r)
    omega = 1.0 + rho
    reach = np.hypot(x, y) + 1.0
    v = 1.0 + omega * reach
    acc = 1.0 + 2.0 * omega + omega * omega * reach
    root, delta = _certified_root(x, y, r, phi1, phi2, rho, lo, hi, g_lo, g_hi, eps, v, acc)
    for _ in range(BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        if root == root:  # certified: only the sign at mid is needed
            if abs(mid - root) > delta:
                inside, s = mid > root, np.nan
            else:
                inside, s = _link4_inside(x, y, r, phi1 + mid, phi2 + rho * mid)
            if inside:
                hi, s_hi = mid, s
            else:
                lo = mid
            continue
        g, s = _link4_gap(x, y, r, phi1 + mid, phi2 + rho * mid)
        if g < 0.0:
            hi, g_hi, s_hi = mid, g, s
        else:
            lo, g_lo = mid, g
        root, delta = _certified_root(x, y, r, phi1, phi2, rho, lo, hi, g_lo, g_hi, eps, v, acc)
    return hi, s_hi


@numba.njit(cache=True)
def _certified_root(x: float, y: float, r: float, phi1: float, phi2: float, rho: float,
                    lo: float, hi: float, g_lo: float, g_hi: float, eps: float, v: float,
                    acc: float) -> tuple[float, float]:
    """Root of the clearance in ``[lo, hi]`` and its zone of doubt; NaN if not certified.

    See :func:`_bisect` for the certificate (``v`` and ``acc`` are its ``V`` and ``A``).
    """
    width = (hi - lo) * (1.0 + 1e-12)
    f_min = r + g_lo - (2.0 + rho) * width - eps
    if not f_min > 0.0:
        return np.nan, 0.0
    slope = (g_lo - g_hi - 2.0 * eps) / width - (2.0 * v * v / f_min + acc) * width
    if not slope > 0.0:
        return np.nan, 0.0
    t, g_t = _secant_root(x, y, r, phi1, phi2, rho, lo, hi, g_lo, g_hi, eps)
    return t, (abs(g_t) + 2.0 * eps) / slope * (1.0 + 1e-9)


@numba.njit(cache=True)
def _secant_root(x: float, y: float, r: float, phi1: float, phi2: float, rho: float,
                 lo: float, hi: float, g_lo: float, g_hi: float,
                 eps: float) -> tuple[float, float]:
    """A point near the clearance's root in ``[lo, hi]`` and its computed clearance."""
    a, b, g_a, g_b = lo, hi, g_lo, g_hi
    t, g_t = b, g_b
    for _ in range(SECANT_STEPS):
        t_new = b - g_b * (b - a) / (g_b - g_a) if g_b != g_a else np.nan
        if not lo < t_new < hi:  # keep inside the bracket
            t_new = 0.5 * (lo + hi)
        g_new = _closing_gap(x, y, r, phi1, phi2, rho, t_new)
        if abs(g_new) < abs(g_t):
            t, g_t = t_new, g_new
        if abs(g_new) <= eps or g_new == g_b:
            break
        if g_new < 0.0:
            hi = t_new
        else:
            lo = t_new
        a, b, g_a, g_b = b, t_new, g_b, g_new
    return t, g_t


@numba.njit(cache=True)
def closing_contact(x_c: Array, y_c: Array, r: Array, phi1: Array, phi2: Array,
                     rho: Array, t_max: Array) -> tuple[Array, NDArray[np.bool_]]:
    """:func:`link4_contact` of each grasp of 1-D inputs: ``(T_hit, at_tip)``."""
    n = x_c.shape[0]
    t_hit = np.empty(n)
    at_tip = np.empty(n, dtype=np.bool_)
    for i in range(n):
        t_hit[i], at_tip[i] = link4_contact(-x_c[i], y_c[i], r[i], phi1[i], phi2[i], rho[i],
                                             t_max[i])
    return t_hit, at_tip
