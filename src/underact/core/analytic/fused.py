"""The paper's event chain (Section 2.2) as one compiled loop over grasps.

:func:`grasp_batch` computes, grasp by grasp and without intermediate
arrays, what :func:`~underact.core.analytic.chain.evaluate` computes from
:func:`~underact.core.analytic.chain.plan`: first contact, forward travel
(scenario 1a), the event torques, the certified link-4 search, the outcome,
the forces at each contact event and the maximum unbalanced force. The
formulas are those of :mod:`underact.core.geometry`, :mod:`.chain` and
:mod:`.skin`, written per grasp in the same floating-point order; the
compiled pieces (the link-4 search, the two-link solve, the skin) are called,
not copied. The NumPy chain stays the reference (tests compare the two on
whole grids) and the source of traces (``simulate``).

Units as in :mod:`.chain`: lengths [l], angles [rad], torques [k1], forces [k1/l].
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import geometry as geo
from ..options import SCENARIOS, check_option
from ..outcomes import Outcome
from .chain import REST1, REST2, BatchResult, _link4_contact
from .skin import TWO_LINK_MAX_ITER, TWO_LINK_TOL, _solve_point, skin_tangential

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
_FIRST_NONE = np.int8(geo.FIRST_NONE)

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
def _first_contact(x_c: float, r: float, phi1: float, phi2: float) -> tuple[np.int8, float]:
    """``geometry.first_contact`` of one grasp: ``(feature, y_c)``."""
    jx, jy = np.cos(phi1), np.sin(phi1)
    tx, ty = jx + np.cos(phi1 + phi2), jy + np.sin(phi1 + phi2)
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
def _tangent_angle(x: float, y: float, r: float) -> tuple[float, float]:
    """``geometry.tangent_angle`` of one circle: ``(psi, a)``."""
    d = np.hypot(x, y)
    return np.arctan2(y, x) - np.arcsin(r / d), np.sqrt(d * d - r * r)


@_jit
def _direction_angle(theta: float, finger: int) -> float:
    """Polar angle of ``geometry.contact_direction(theta, finger)``."""
    dx = np.sin(theta)
    return np.arctan2(-np.cos(theta), -dx if finger == 2 else dx)


@_jit
def _max_angular_gap(psi_t1: float, psi_t3: float, psi_dc: float, links: int) -> float:
    """``geometry.max_angular_gap`` of the final contacts (``chain._contact_directions``)."""
    ang = np.empty(4)
    ang[0] = _direction_angle(psi_t1, 1)
    ang[1] = _direction_angle(psi_t3, 2)
    ang[2] = _direction_angle(psi_t3 + psi_dc, 2)
    if links == 4:
        ang[3] = _direction_angle(psi_t1 + psi_dc, 1)
    for k in range(1, links):  # insertion sort of at most 4 angles
        v = ang[k]
        j = k - 1
        while j >= 0 and ang[j] > v:
            ang[j + 1] = ang[j]
            j -= 1
        ang[j + 1] = v
    gap = ang[1] - ang[0]
    for k in range(2, links):
        gap = _nanmax(gap, ang[k] - ang[k - 1])
    return _nanmax(gap, 2.0 * np.pi - (ang[links - 1] - ang[0]))


@_jit
def _finger_force(tau: float, tc: float, psi_t: float, finger: int, phi1: float, phi2: float,
                  rho: float, td: float, psi_dc: float, a: float, k_r: float, k_s: float,
                  mu: float, paper: bool) -> tuple[float, float, bool, bool]:
    """Force vector of one finger on the object at proximal torque ``tau``.

    ``chain._finger_state`` of one simulated grasp: returns ``(F_x, F_y,
    converged, liftoff)`` with ``F`` in the hand frame's finger-1 orientation.
    """
    in_contact = tau >= tc
    psi_p = psi_t if in_contact else phi1 + tau
    two_link = in_contact and tau > td * (1 + 1e-9) + 1e-12
    psi_d = psi_dc if in_contact and tau >= td else phi2 + rho * tau
    fn_p = (tau - tc) / a if in_contact else 0.0
    fn_d = ft_d = 0.0
    converged = True
    if two_link and paper:
        fn_d = k_r * rho * tau / (1.0 - a)
        fn_p = (tau - tc - fn_d * np.cos(psi_dc)) / a
        ft_p = skin_tangential(max(fn_p, 0.0), a, k_s, mu)
    elif two_link:
        fn_p, ft_p, fn_d, ft_d, _, _, converged = _solve_point(
            psi_t, psi_dc, a, tau - tc, k_r * rho * (tau - td), k_r, k_s, mu, TWO_LINK_TOL,
            TWO_LINK_MAX_ITER)
    else:
        fn_0 = _nanmax(-tc, 0.0) / a  # preload left by forward travel (1a)
        ft_skin = skin_tangential(_nanmax(fn_p - fn_0, 0.0), a, k_s, mu)
        ft_p = min(_nanmax(ft_skin - mu * fn_0, -mu * fn_p), mu * fn_p)
    liftoff = two_link and fn_p < 0
    cp, sp = np.cos(psi_p), np.sin(psi_p)
    fx = fn_p * -sp - ft_p * cp
    fy = fn_p * cp - ft_p * sp
    if two_link:
        cd, sd = np.cos(psi_p + psi_d), np.sin(psi_p + psi_d)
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
def _grasp(i: int, scenario: int, wrap: bool, paper: bool, inputs: tuple[Array, ...],
           out: tuple[Any, ...]) -> None:
    """Plan and evaluate grasp ``i``; writes element ``i`` of each output array."""
    r, x_signed, rho = _pick(inputs[0], i), _pick(inputs[1], i), _pick(inputs[2], i)
    k_r, k_s, mu = _pick(inputs[3], i), _pick(inputs[4], i), _pick(inputs[5], i)
    phi1, phi2 = _pick(inputs[6], i), _pick(inputs[7], i)
    limit = _pick(inputs[8], i)
    travel = _pick(inputs[9], i) if scenario == 1 else 0.0
    side = -1.0 if x_signed < 0 else 1.0
    xc = abs(x_signed)

    # chain.plan: first contact, travel, tangent angles (Section 2.1.1)
    first, y0 = _first_contact(xc, r, phi1, phi2)
    outcome = _SUCCESS
    if first == _FIRST_NONE:
        outcome = _MISS
    elif first != _FIRST_PROXIMAL:
        outcome = _DISTAL_FIRST
    alive = outcome == _SUCCESS
    if alive:
        y_c = y0 - travel
    else:
        y_c = y0 if np.isfinite(y0) else 2.0 + r
    base = alive and np.hypot(xc, y_c) <= r * (1 + 1e-12)
    y_safe = y_c if alive and not base else 1.0 + r
    psi_t1, a = _tangent_angle(xc, y_safe, r)
    psi_t3, _ = _tangent_angle(-xc, y_safe, r)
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
        t_hit, at_tip = _link4_contact(-xc, y_c, r, phi1, phi2, rho, tc3)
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
    if scenario <= 1:
        s_end = t4
    else:
        s_end = t3 + td
        if scenario == 2:
            three = alive and _max_angular_gap(psi_t1, psi_t3, psi_dc, 3) < np.pi
            if three:
                s_end = t4
    if alive and not three and _max_angular_gap(psi_t1, psi_t3, psi_dc, 4) >= np.pi:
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
        for k in range(5):
            ev = _event(events[k], s_end)
            repeated = False  # an event repeated in a row is evaluated once
            for j in range(k):
                repeated |= _event(events[j], s_end) == ev
            if repeated:
                continue
            s = min(_nanmax(ev, 0.0), s_end)
            if scenario <= 1:
                tau1 = tau3 = s
            else:
                tau1 = _nanmax(s - t3, 0.0)
                tau3 = s if scenario == 2 else min(s, t4)
            f1 = _finger_force(tau1, tc1, psi_t1, 1, phi1, phi2, rho, td, psi_dc, a, k_r, k_s,
                               mu, paper)
            f3 = _finger_force(tau3, tc3, psi_t3, 2, phi1, phi2, rho, td, psi_dc, a, k_r, k_s,
                               mu, paper)
            fx, fy = (f1[0] + f3[0]) * side, f1[1] + f3[1]
            mag = np.sqrt(fx * fx + fy * fy)
            max_force = mag if k == 0 else _nanmax(max_force, mag)
            converged &= f1[2] and f3[2]
            liftoff |= f1[3] or f3[3]
        outcome = _classify(outcome, max_force, limit, liftoff, converged)

    out[0][i] = outcome
    out[1][i] = max_force
    out[2][i] = first
    out[3][i] = t3
    out[4][i] = td
    out[5][i] = s_end
    out[6][i] = a


@numba.njit(cache=True)
def _loop(scenario: int, wrap: bool, paper: bool, inputs: tuple[Array, ...],
          out: tuple[Any, ...]) -> None:
    for i in range(out[0].shape[0]):
        _grasp(i, scenario, wrap, paper, inputs, out)


@numba.njit(cache=True, parallel=True)
def _loop_parallel(scenario: int, wrap: bool, paper: bool, inputs: tuple[Array, ...],
                   out: tuple[Any, ...]) -> None:
    for i in numba.prange(out[0].shape[0]):
        _grasp(i, scenario, wrap, paper, inputs, out)


def grasp_batch(
    scenario: str,
    r: ArrayLike,
    x_c: ArrayLike,
    torque_ratio: ArrayLike,
    *,
    rest1: ArrayLike = REST1,
    rest2: ArrayLike = REST2,
    stiffness_ratio: ArrayLike = 1.0,
    skin_stiffness: ArrayLike = 1000.0,
    friction: ArrayLike = 2.0,
    force_limit: ArrayLike = 1.0,
    travel: ArrayLike = 0.0,
    side_contact: str = "fail",
    distal_force: str = "derived",
    parallel: bool = False,
) -> BatchResult:
    """Outcome and maximum unbalanced force of a batch of grasps, compiled.

    Same parameters and result as ``chain.evaluate(chain.plan(...))`` (see
    :func:`~underact.core.analytic.chain.plan`); inputs broadcast. With
    ``parallel=True`` the grasps are shared among Numba's threads
    (``numba.set_num_threads``); the default runs on the calling thread, as
    sweep workers that already run one per core need.
    """
    for name, value in (("scenario", scenario), ("side_contact", side_contact),
                        ("distal_force", distal_force)):
        check_option(name, value)
    values = dict(zip(PARAMETERS, (r, x_c, torque_ratio, stiffness_ratio, skin_stiffness,
                                   friction, rest1, rest2, force_limit, travel), strict=True))
    arrays = [np.asarray(v, dtype=float) for v in values.values()]
    shape = np.broadcast_shapes(*(v.shape for v in arrays))
    inputs = tuple(v.reshape(1) if v.size == 1 else
                   np.ascontiguousarray(np.broadcast_to(v, shape)).reshape(-1) for v in arrays)
    n = int(np.prod(shape))
    out = (np.empty(n, np.int8), np.empty(n), np.empty(n, np.int8), np.empty(n), np.empty(n),
           np.empty(n), np.empty(n))
    if n:
        loop = _loop_parallel if parallel else _loop
        loop(SCENARIOS.index(scenario), side_contact == "wrap", distal_force == "paper", inputs,
             out)
    outcome, max_force, first, t3, td, s_end, a = (v.reshape(shape) for v in out)
    return BatchResult(outcome=outcome, max_force=max_force, first_contact=first,
                       link3_torque=t3, distal_torque=td, end_progress=s_end, lever_arm=a)
