"""The paper's event chain (Section 2.2) as one compiled loop over grasps.

:func:`evaluate` computes, grasp by grasp and without intermediate
arrays, what :func:`~underact.core.analytic.chain.evaluate` computes from
:func:`~underact.core.analytic.chain.plan`: first contact, forward travel
(scenario 1a), the event torques, the certified link-4 search, the outcome,
the forces at each contact event and the maximum unbalanced force
(:func:`underact.core.analytic.chain.grasp_batch` wraps it). The
formulas are those of :mod:`underact.core.geometry`, :mod:`.chain` and
:mod:`.skin`, written per grasp in the same floating-point order; the
compiled pieces (the link-4 search, the two-link solve, the skin) are called,
not copied. The NumPy chain stays the reference (tests compare the two on
whole grids) and the source of traces (``simulate``).

Units as in :mod:`.chain`: lengths [l], angles [rad], torques [k1], forces [k1/l].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import geometry as geo
from ..options import SCENARIOS
from ..outcomes import Outcome
from .closing import link4_contact_from
from .skin import TWO_LINK_MAX_ITER, TWO_LINK_TOL, skin_tangential, solve_two_link

Array = NDArray[np.float64]

#: Numeric parameters of :func:`~underact.core.analytic.chain.plan`, in kernel order.
PARAMETERS = ("r", "x_c", "torque_ratio", "stiffness_ratio", "skin_stiffness", "friction",
              "rest1", "rest2", "force_limit", "travel")

_SUCCESS = np.int8(Outcome.SUCCESS)
_FORCE_LIMIT = np.int8(Outcome.FORCE_LIMIT)
_TIP = np.int8(Outcome.TIP_CONTACT)
_SIDE = np.int8(Outcome.SIDE_CONTACT)
_FOLD = np.int8(Outcome.FOLD)
_NO_ENVELOPE = np.int8(Outcome.NO_ENVELOPE)
_DISTAL_FIRST = np.int8(Outcome.DISTAL_FIRST_CONTACT)
_MISS = np.int8(Outcome.MISS)
_BASE = np.int8(Outcome.BASE_CONTACT)
_LIFTOFF = np.int8(Outcome.LIFTOFF)
_NOT_CONVERGED = np.int8(Outcome.NOT_CONVERGED)
_FIRST_PROXIMAL = np.int8(geo.FIRST_PROXIMAL)
#: Scenario codes of the kernel: positions in ``SCENARIOS``.
_S1, _S1A, _S2, _S2B = (SCENARIOS.index(name) for name in ("1", "1a", "2", "2b"))
_FIRST_NONE = np.int8(geo.FIRST_NONE)

#: Grasps per work item of the threaded loop: grasps cost from ~0.1 to ~10 us
#: and neighbours alike, so small chunks keep the threads balanced.
PARALLEL_CHUNK = 2048

_jit = numba.njit(cache=True, error_model="numpy")


@_jit
def _nanmax(a: float, b: float) -> float:
    """``np.maximum``: the larger value, NaN if either is NaN."""
    if a != a or b != b:
        return a + b
    return a if a >= b else b


@_jit
def _pick(v: Array, i: int) -> float:
    """Element ``i`` of a flattened parameter, or its only element."""
    return v[i] if v.shape[0] > 1 else v[0]


@_jit
def _segment_height(p0x: float, p0y: float, p1x: float, p1y: float, x_c: float,
                    r: float) -> float:
    """``geometry._first_contact_segment`` of one segment."""
    dx, dy = p1x - p0x, p1y - p0y
    length = np.sqrt(dx * dx + dy * dy)
    ex, ey = dx / length, dy / length
    nx, ny = -ey, ex
    if ny < 0:
        nx, ny = -nx, -ny
    s = (x_c - p0x - r * nx) / ex
    if s > 0 and s < length:
        return p0y + s * ey + r * ny
    return -np.inf


@_jit
def _point_height(px: float, py: float, x_c: float, r: float) -> float:
    """``geometry._first_contact_point`` of one point."""
    dx = px - x_c
    if abs(dx) <= r:
        return py + np.sqrt(r * r - dx * dx)
    return -np.inf


@_jit
def _rest_points(phi1: float, phi2: float) -> tuple[float, float, float, float, float, float]:
    """Rest shape (``geometry.finger_points``) [l]: joint 2, the fingertip, link 2's direction."""
    jx, jy = np.cos(phi1), np.sin(phi1)
    dx, dy = np.cos(phi1 + phi2), np.sin(phi1 + phi2)
    return jx, jy, jx + dx, jy + dy, dx, dy


@_jit
def _first_contact(x_c: float, r: float, rest: tuple[float, float, float, float, float, float]
                   ) -> tuple[np.int8, float]:
    """``geometry.first_contact`` of one grasp: ``(feature, y_c)``; ``rest`` from :func:`_rest_points`."""
    jx, jy, tx, ty = rest[0], rest[1], rest[2], rest[3]
    best = _segment_height(0.0, 0.0, jx, jy, x_c, r)
    feature = 0
    for k in range(1, 4):
        if k == 1:
            h = _point_height(jx, jy, x_c, r)
        elif k == 2:
            h = _segment_height(jx, jy, tx, ty, x_c, r)
        else:
            h = _point_height(tx, ty, x_c, r)
        if h > best:
            best, feature = h, k
    if not np.isfinite(best):
        return _FIRST_NONE, best
    return np.int8(feature), best


@_jit
def _direction_angle(theta: float, finger: int) -> float:
    """Polar angle of ``geometry.contact_direction(theta, finger)``."""
    dx = np.sin(theta)
    return np.arctan2(-np.cos(theta), -dx if finger == 2 else dx)


@_jit
def _sorted_gap(a0: float, a1: float, a2: float, a3: float, links: int) -> float:
    """Largest gap between angularly consecutive angles ``a0..a{links-1}`` (``max_angular_gap``)."""
    lo, hi = min(a0, a1), max(a0, a1)  # sort the first three ...
    lo, mid, hi = (a2, lo, hi) if a2 < lo else ((lo, a2, hi) if a2 < hi else (lo, hi, a2))
    if links == 3:
        return _nanmax(_nanmax(mid - lo, hi - mid), 2.0 * np.pi - (hi - lo))
    if a3 < lo:  # ... then insert the fourth
        b0, b1, b2, b3 = a3, lo, mid, hi
    elif a3 < mid:
        b0, b1, b2, b3 = lo, a3, mid, hi
    elif a3 < hi:
        b0, b1, b2, b3 = lo, mid, a3, hi
    else:
        b0, b1, b2, b3 = lo, mid, hi, a3
    gap = _nanmax(_nanmax(b1 - b0, b2 - b1), b3 - b2)
    return _nanmax(gap, 2.0 * np.pi - (b3 - b0))


@_jit
def _max_angular_gap(psi_t1: float, psi_t3: float, psi_dc: float, links: int) -> float:
    """``geometry.max_angular_gap`` of the final contacts (``chain._contact_directions``)."""
    a3 = _direction_angle(psi_t1 + psi_dc, 1) if links == 4 else 0.0
    return _sorted_gap(_direction_angle(psi_t1, 1), _direction_angle(psi_t3, 2),
                       _direction_angle(psi_t3 + psi_dc, 2), a3, links)


@_jit
def _wrapped(angle: float) -> float:
    """``angle`` [rad] reduced to ``[-pi, pi)``."""
    return angle - 2.0 * np.pi * np.floor((angle + np.pi) / (2.0 * np.pi))


@_jit
def _enveloped(psi_t1: float, psi_t3: float, psi_dc: float, links: int) -> bool:
    """``_max_angular_gap(...) < pi``, decided without arctangents where it is clear.

    The contact directions of a finger-1 link at ``theta`` and a finger-2
    link at ``theta`` lie at the polar angles ``theta - pi/2`` and ``-theta -
    pi/2``; the largest gap does not change when all turn by ``pi/2``. These
    closed-form angles are within ``1e-13`` of those of the arctangents, so a
    gap further than ``1e-10`` from ``pi`` decides as ``_max_angular_gap``
    does; closer gaps are computed as it does.
    """
    b3 = _wrapped(psi_t1 + psi_dc) if links == 4 else 0.0
    gap = _sorted_gap(_wrapped(psi_t1), _wrapped(-psi_t3), _wrapped(-psi_t3 - psi_dc), b3, links)
    if abs(gap - np.pi) > 1e-10:
        return gap < np.pi
    return _max_angular_gap(psi_t1, psi_t3, psi_dc, links) < np.pi


@_jit
def _finger_force(tau: float, tc: float, psi_t: float, cos_t: float, sin_t: float, finger: int,
                  phi1: float, phi2: float, rho: float, td: float, psi_dc: float, a: float,
                  k_r: float, k_s: float, mu: float, paper: bool) -> tuple[float, float, bool, bool]:
    """Force vector of one finger on the object at proximal torque ``tau``.

    ``chain._finger_state`` of one simulated grasp: returns ``(F_x, F_y,
    converged, liftoff)`` with ``F`` in the hand frame's finger-1 orientation.
    ``cos_t, sin_t`` are those of the proximal link's contact angle ``psi_t``.
    """
    in_contact = tau >= tc
    two_link = in_contact and tau > td * (1 + 1e-9) + 1e-12
    fn_p = (tau - tc) / a if in_contact else 0.0
    fn_d = ft_d = 0.0
    converged = True
    if two_link and paper:
        fn_d = k_r * rho * tau / (1.0 - a)
        fn_p = (tau - tc - fn_d * np.cos(psi_dc)) / a
        ft_p = skin_tangential(max(fn_p, 0.0), a, k_s, mu)
    elif two_link:
        fn_p, ft_p, fn_d, ft_d, _, _, converged = solve_two_link(
            psi_t, psi_dc, a, tau - tc, k_r * rho * (tau - td), k_r, k_s, mu, TWO_LINK_TOL,
            TWO_LINK_MAX_ITER)
    else:
        fn_0 = _nanmax(-tc, 0.0) / a  # preload left by forward travel (1a)
        ft_skin = skin_tangential(_nanmax(fn_p - fn_0, 0.0), a, k_s, mu)
        ft_p = min(_nanmax(ft_skin - mu * fn_0, -mu * fn_p), mu * fn_p)
        if fn_p == 0.0 and ft_p == 0.0:
            return 0.0, 0.0, True, False  # no force on the object (before contact)
    liftoff = two_link and fn_p < 0
    if in_contact:
        cp, sp = cos_t, sin_t
    else:
        cp, sp = np.cos(phi1 + tau), np.sin(phi1 + tau)
    fx = fn_p * -sp - ft_p * cp
    fy = fn_p * cp - ft_p * sp
    if two_link:
        psi_d = psi_dc if tau >= td else phi2 + rho * tau
        cd, sd = np.cos(psi_t + psi_d), np.sin(psi_t + psi_d)
        fx = fx + fn_d * -sd - ft_d * cd
        fy = fy + fn_d * cd - ft_d * sd
    return (-fx if finger == 2 else fx), fy, converged, liftoff


@_jit
def _event(progress: float, s_end: float) -> float:
    """An event's progress as ``chain.event_progress`` takes it: finite, at most ``s_end``."""
    return min(progress if np.isfinite(progress) else 0.0, s_end)


@_jit
def _classify(outcome: np.int8, max_force: float, force_limit: float, liftoff: bool,
              converged: bool) -> np.int8:
    """Final outcome of a simulated grasp from its geometric outcome, as ``chain.evaluate``.

    Precedence, highest first: an enveloping grasp whose two-link solve did
    not converge is ``NOT_CONVERGED``; else one with a lifted-off contact is
    ``LIFTOFF`` (both make its force unreliable); else a successful grasp
    whose force exceeded the limit is ``FORCE_LIMIT``. Failures decided by
    geometry (tip, side, fold, no envelope) stay.
    """
    if outcome != _SUCCESS and outcome != _FORCE_LIMIT:
        return outcome
    if not converged:
        return _NOT_CONVERGED
    if liftoff:
        return _LIFTOFF
    if max_force > force_limit:
        return _FORCE_LIMIT
    return outcome


@_jit
def _grasp(scenario: int, wrap: bool, paper: bool, r: float, x_signed: float, rho: float,
           k_r: float, k_s: float, mu: float, phi1: float, phi2: float, limit: float,
           travel: float, rest: tuple[float, float, float, float, float, float]
           ) -> tuple[np.int8, float, np.int8, float, float, float, float]:
    """Plan and evaluate one grasp: the fields of ``chain.BatchResult``, in order.

    Returns ``(outcome, max_force, first_contact, link3_torque, distal_torque,
    end_progress, lever_arm)``. Parameters are those of :data:`PARAMETERS`
    (``x_signed`` is ``x_c``, ``rho`` the torque ratio, ``k_r``, ``k_s`` and
    ``mu`` the stiffness ratio, skin stiffness and friction, ``phi1, phi2``
    the rest angles, ``limit`` the force limit; units in :mod:`.chain`).
    ``rest`` holds the rest-shape points shared by all grasps, NaN where the
    rest angles vary by grasp. Scalars in and out: a call that passed the
    arrays would update their reference counts (atomic operations) grasp by
    grasp.
    """
    one_actuator = scenario == _S1 or scenario == _S1A
    side = -1.0 if x_signed < 0 else 1.0
    xc = abs(x_signed)

    # chain.plan: first contact, travel, tangent angles (Section 2.1.1)
    if rest[0] != rest[0]:  # rest angles of this grasp's own
        rest = _rest_points(phi1, phi2)
    first, y0 = _first_contact(xc, r, rest)
    outcome = _SUCCESS
    if first == _FIRST_NONE:
        outcome = _MISS
    elif first != _FIRST_PROXIMAL:
        outcome = _DISTAL_FIRST
    alive = outcome == _SUCCESS
    if alive:
        y_c = y0 - travel
    else:  # chain.plan's placeholders for grasps that never reach actuation
        y_c = y0 if np.isfinite(y0) else 2.0 + r
    d_c = np.hypot(xc, y_c) if alive else 0.0
    base = alive and d_c <= r * (1 + 1e-12)
    y_safe = y_c if alive and not base else 1.0 + r
    # geometry.tangent_angle of (xc, y_safe) and (-xc, y_safe): hypot ignores signs, so both
    # share the distance (that of the base check when y_safe = y_c) and its arcsine
    d = d_c if alive and not base else np.hypot(xc, y_safe)
    half = np.arcsin(r / d)
    psi_t1, a = np.arctan2(y_safe, xc) - half, np.sqrt(d * d - r * r)
    psi_t3 = np.arctan2(y_safe, -xc) - half
    if alive and (base or psi_t1 <= 0 or min(psi_t3, phi1) <= 0):
        outcome = _BASE
        alive = False
    if not travel > 0:
        psi_t1 = phi1
    if not alive:
        a = 0.5
    psi_dc = np.pi - 2.0 * np.arctan2(r, 1.0 - a)
    tc1 = psi_t1 - phi1
    tc3 = psi_t3 - phi1
    td = (psi_dc - phi2) / rho

    # finger 2 closes freely until link 3 touches; link 4 may reach first
    t_hit, at_tip = np.inf, False
    if alive and tc3 > 0:
        t_hit, at_tip = link4_contact_from(-xc, y_c, r, phi1, phi2, rho, tc3, rest[0], rest[1],
                                           rest[4], rest[5])
    t_fold = (np.pi - phi2) / rho
    t_fail = np.inf
    if alive:
        if t_fold < min(t_hit, tc3):
            outcome, t_fail = _FOLD, t_fold
        elif (np.isfinite(t_hit) or td < tc3) and (at_tip or not wrap):
            outcome = _TIP if at_tip else _SIDE
            t_fail = t_hit if np.isfinite(t_hit) else _nanmax(td, 0.0)
        alive = outcome == _SUCCESS

    t3 = _nanmax(tc3, 0.0)
    t4 = _nanmax(td, t3)
    three = False
    if one_actuator:
        s_end = t4
    else:
        s_end = t3 + td
        if scenario == _S2:
            three = alive and _enveloped(psi_t1, psi_t3, psi_dc, 3)
            if three:
                s_end = t4
    if alive and not three and not _enveloped(psi_t1, psi_t3, psi_dc, 4):
        outcome = _NO_ENVELOPE
    if np.isfinite(t_fail):
        s_end = t_fail
    simulated = outcome != _DISTAL_FIRST and outcome != _MISS and outcome != _BASE
    if not simulated:
        s_end = 0.0

    # chain.evaluate: the force at each distinct event (chain.event_progress)
    max_force = np.nan
    if simulated:
        events = (0.0, t3, td, t4, s_end)
        liftoff, converged = False, True
        c1, s1, c3, s3 = np.cos(psi_t1), np.sin(psi_t1), np.cos(psi_t3), np.sin(psi_t3)
        for k in range(5):
            ev = _event(events[k], s_end)
            repeated = False  # an event repeated in a row is evaluated once
            for j in range(k):
                repeated |= _event(events[j], s_end) == ev
            if repeated:
                continue
            s = min(_nanmax(ev, 0.0), s_end)
            if one_actuator:
                tau1 = tau3 = s
            else:
                tau1 = _nanmax(s - t3, 0.0)
                tau3 = s if scenario == _S2 else min(s, t4)  # 2b: finger 2 held from t4
            f1 = _finger_force(tau1, tc1, psi_t1, c1, s1, 1, phi1, phi2, rho, td, psi_dc, a,
                               k_r, k_s, mu, paper)
            f3 = _finger_force(tau3, tc3, psi_t3, c3, s3, 2, phi1, phi2, rho, td, psi_dc, a,
                               k_r, k_s, mu, paper)
            fx, fy = (f1[0] + f3[0]) * side, f1[1] + f3[1]
            mag = np.sqrt(fx * fx + fy * fy)
            max_force = mag if k == 0 else _nanmax(max_force, mag)
            converged &= f1[2] and f3[2]
            liftoff |= f1[3] or f3[3]
        outcome = _classify(outcome, max_force, limit, liftoff, converged)

    return outcome, max_force, first, t3, td, s_end, a


@_jit
def _shared_rest_points(inputs: tuple[Array, ...]
                        ) -> tuple[float, float, float, float, float, float]:
    """:func:`_rest_points` if all grasps share the rest angles, else NaN."""
    if inputs[6].shape[0] == 1 and inputs[7].shape[0] == 1:
        return _rest_points(inputs[6][0], inputs[7][0])
    return np.nan, np.nan, np.nan, np.nan, np.nan, np.nan


#: Inlined into the loops (Numba IR), so the input and output arrays cross no
#: call and their reference counts are not touched grasp by grasp.
_inline = numba.njit(cache=True, error_model="numpy", inline="always")


@_inline
def _grasp_at(i: int, scenario: int, wrap: bool, paper: bool, inputs: tuple[Array, ...],
              rest: tuple[float, float, float, float, float, float]
              ) -> tuple[np.int8, float, np.int8, float, float, float, float]:
    """:func:`_grasp` of grasp ``i`` of the flattened ``inputs``."""
    return _grasp(scenario, wrap, paper, _pick(inputs[0], i), _pick(inputs[1], i),
                  _pick(inputs[2], i), _pick(inputs[3], i), _pick(inputs[4], i),
                  _pick(inputs[5], i), _pick(inputs[6], i), _pick(inputs[7], i),
                  _pick(inputs[8], i), _pick(inputs[9], i) if scenario == _S1A else 0.0, rest)


@_inline
def _store(out: tuple[Any, ...], i: int,
           res: tuple[np.int8, float, np.int8, float, float, float, float]) -> None:
    """Write the results ``res`` of grasp ``i`` (:func:`_grasp`) to the output arrays."""
    out[0][i], out[1][i], out[2][i], out[3][i] = res[0], res[1], res[2], res[3]
    out[4][i], out[5][i], out[6][i] = res[4], res[5], res[6]


@numba.njit(cache=True)
def _loop(scenario: int, wrap: bool, paper: bool, inputs: tuple[Array, ...],
          out: tuple[Any, ...]) -> None:
    rest = _shared_rest_points(inputs)
    for i in range(out[0].shape[0]):
        _store(out, i, _grasp_at(i, scenario, wrap, paper, inputs, rest))


@numba.njit(cache=True, parallel=True)
def _loop_parallel(scenario: int, wrap: bool, paper: bool, inputs: tuple[Array, ...],
                   out: tuple[Any, ...]) -> None:
    rest = _shared_rest_points(inputs)
    for i in numba.prange(out[0].shape[0]):
        _store(out, i, _grasp_at(i, scenario, wrap, paper, inputs, rest))


def _read_only(v: Array) -> Array:
    """A read-only view of ``v``: every call passes the loops one type of input.

    Inputs arrive writable or not (broadcast views, unpickled arrays in
    worker processes); each mix of flags would be a specialisation of its
    own, compiled or loaded from the cache on first use in every process.
    """
    view = v.view()
    view.flags.writeable = False
    return view


def evaluate(scenario: str, side_contact: str, distal_force: str, values: Sequence[ArrayLike],
             parallel: bool = False) -> tuple[NDArray[Any], ...]:
    """Per-grasp results of a batch: the arrays of ``chain.BatchResult``, in its field order.

    ``values`` are the numeric parameters of
    :func:`~underact.core.analytic.chain.plan` in the order of
    :data:`PARAMETERS` (units there); they broadcast. With ``parallel=True``
    the grasps are shared among Numba's threads (``numba.set_num_threads``);
    by default they run on the calling thread, as sweep workers that already
    run one per core need. Options are taken as valid (``chain.grasp_batch``
    checks them).
    """
    arrays = [np.asarray(v, dtype=float) for v in values]
    shape = np.broadcast_shapes(*(v.shape for v in arrays))
    inputs = tuple(_read_only(v.reshape(1) if v.size == 1 else
                              np.ascontiguousarray(np.broadcast_to(v, shape)).reshape(-1))
                   for v in arrays)
    n = math.prod(shape)
    out = (np.empty(n, np.int8), np.empty(n), np.empty(n, np.int8), np.empty(n), np.empty(n),
           np.empty(n), np.empty(n))
    options = (SCENARIOS.index(scenario), side_contact == "wrap", distal_force == "paper")
    if n and parallel:
        chunk = numba.get_parallel_chunksize()
        numba.set_parallel_chunksize(PARALLEL_CHUNK)
        try:
            _loop_parallel(*options, inputs, out)
        finally:
            numba.set_parallel_chunksize(chunk)
    elif n:
        _loop(*options, inputs, out)
    return tuple(v.reshape(shape) for v in out)
