"""Fingerpad skin contact forces, Sections 2.1.1 and 2.1.2.

Units: forces in [k1/l], lengths in [l], skin stiffness ``k_s`` in [k1/l**2],
torques in [k1], angles in [rad].

Sign conventions (OPEN-QUESTIONS 6): ``F_N`` is the force of the link on the
object along the link's inner normal (pushing the object away from the link);
``F_T`` is the tangential force of the link on the object along the link,
positive *towards the link's joint*. As a joint turns by ``dpsi`` into the
object, the skin's attachment on the link moves by ``a sin(dpsi)`` into the
object and ``a (1 - cos(dpsi))`` towards the joint, so the skin drags the
object towards the joint.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import geometry as geo

Array = NDArray[np.float64]

#: Convergence tolerance of the two-link solve, relative to the torque scale,
#: and its iteration limit.
TWO_LINK_TOL = 1e-10
TWO_LINK_MAX_ITER = 40


def skin_single(
    normal_force: ArrayLike, lever_arm: ArrayLike, skin_stiffness: ArrayLike, friction: ArrayLike
) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Tangential skin force at a single-link contact, Section 2.1.1.

    ``dpsi = asin(F_N / (a k_s))``, ``F_T = a k_s (1 - cos dpsi)`` while
    ``F_T <= mu F_N``, else ``F_T = mu F_N`` (the contact slips).

    Where ``F_N / (a k_s) > 1`` the arcsine is undefined: the skin would have
    to deflect further than the lever arm. The ratio is clipped to 1 (the
    joint deflection saturates at 90 deg) and the friction cap then applies;
    the third return value flags these points.

    Returns ``(F_T [k1/l], dpsi [rad], saturated)``.
    """
    fn = np.asarray(normal_force, dtype=float)
    a = np.asarray(lever_arm, dtype=float)
    ks = np.asarray(skin_stiffness, dtype=float)
    ratio = fn / (a * ks)
    saturated = ratio > 1.0
    dpsi = geo.arcsin(np.clip(ratio, 0.0, 1.0))
    ft = np.minimum(a * ks * (1.0 - np.cos(dpsi)), np.asarray(friction) * fn)
    return ft, dpsi, saturated


@numba.njit(cache=True)
def skin_tangential(fn: float, a: float, ks: float, mu: float) -> float:
    """Tangential skin force ``F_T`` [k1/l] of :func:`skin_single` at one contact (compiled).

    A zero ratio (no load) skips the arcsine and cosine: ``arcsin(0) = 0`` and
    ``cos(0) = 1`` exactly, so the result is the same.
    """
    ratio = min(max(fn / (a * ks), 0.0), 1.0)
    if ratio == 0.0:
        return min(a * ks * 0.0, mu * fn)
    return min(a * ks * (1.0 - np.cos(np.arcsin(ratio))), mu * fn)


@numba.njit(cache=True)
def _two_link_point(d1: float, d2: float, psi_p: float, psi_d: float, a: float, tp: float,
                    td: float, kr: float, ks: float, mu: float) -> tuple[float, ...]:
    """Torque residuals and forces of one finger at joint deflections ``(d1, d2)``.

    See :func:`two_link_residual`; returns ``(r1, r2, F_N1, F_T1, F_N2, F_T2)``.
    """
    links = _undeflected(psi_p, psi_d)
    return _two_link_at(d1, d2, links, psi_p, psi_d, a, tp, td, kr, ks, mu)


@numba.njit(cache=True)
def _undeflected(psi_p: float, psi_d: float) -> tuple[float, float, float, float]:
    """Cosines and sines of the undeflected links 1 and 2 at contact: ``(c1, s1, c2, s2)``."""
    return np.cos(psi_p), np.sin(psi_p), np.cos(psi_p + psi_d), np.sin(psi_p + psi_d)


@numba.njit(cache=True)
def _two_link_at(d1: float, d2: float, links: tuple[float, float, float, float], psi_p: float,
                 psi_d: float, a: float, tp: float, td: float, kr: float, ks: float,
                 mu: float) -> tuple[float, ...]:
    """:func:`_two_link_point` with the undeflected links' ``links`` of :func:`_undeflected`.

    The Newton solve evaluates many deflections at one contact: the four
    trigonometric values of the contact are computed once.
    """
    a_d = 1.0 - a
    c1, s1, c2, s2 = links
    t1 = psi_p + d1
    t2 = t1 + psi_d + d2
    dc1, ds1 = np.cos(t1), np.sin(t1)
    dc2, ds2 = np.cos(t2), np.sin(t2)
    # displacement of each skin attachment from its undeflected contact point
    u1x, u1y = a * (dc1 - c1), a * (ds1 - s1)
    u2x, u2y = dc1 - c1 + a_d * (dc2 - c2), ds1 - s1 + a_d * (ds2 - s2)
    fn1 = ks * (-u1x * s1 + u1y * c1)
    ft1 = -ks * (u1x * c1 + u1y * s1)
    fn2 = ks * (-u2x * s2 + u2y * c2)
    ft2 = -ks * (u2x * c2 + u2y * s2)
    cap1, cap2 = mu * max(fn1, 0.0), mu * max(fn2, 0.0)
    ft1 = min(max(ft1, -cap1), cap1)
    ft2 = min(max(ft2, -cap2), cap2)
    # force vectors of the links on the object
    f1x, f1y = -fn1 * s1 - ft1 * c1, fn1 * c1 - ft1 * s1
    f2x, f2y = -fn2 * s2 - ft2 * c2, fn2 * c2 - ft2 * s2
    # generalised forces: dP/dd1 = a n(t1) for P1, n(t1) + a_d n(t2) for P2; dP2/dd2 = a_d n(t2)
    q_prox = (a * (-ds1 * f1x + dc1 * f1y) + (-ds1 - a_d * ds2) * f2x
              + (dc1 + a_d * dc2) * f2y + d1)
    q_dist = a_d * (-ds2 * f2x + dc2 * f2y) + kr * d2
    return q_prox - tp, q_dist - td, fn1, ft1, fn2, ft2


@numba.njit(cache=True)
def _residuals(x: Array, psi_p: Array, psi_d: Array, a: Array, tp: Array, td: Array,
               kr: Array, ks: Array, mu: Array) -> tuple[Array, Array]:
    n = a.shape[0]
    res = np.empty((n, 2))
    forces = np.empty((n, 4))
    for i in range(n):
        out = _two_link_point(x[i, 0], x[i, 1], psi_p[i], psi_d[i], a[i], tp[i], td[i], kr[i],
                              ks[i], mu[i])
        res[i, 0], res[i, 1] = out[0], out[1]
        forces[i, 0], forces[i, 1], forces[i, 2], forces[i, 3] = out[2], out[3], out[4], out[5]
    return res, forces


def _flat(*values: ArrayLike) -> tuple[tuple[int, ...], list[Array]]:
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in values))
    return arrays[0].shape, [np.ascontiguousarray(v).ravel() for v in arrays]


def two_link_residual(
    deflection: ArrayLike,
    psi_p: ArrayLike,
    psi_d: ArrayLike,
    a: ArrayLike,
    proximal_torque: ArrayLike,
    distal_torque: ArrayLike,
    stiffness_ratio: ArrayLike,
    skin_stiffness: ArrayLike,
    friction: ArrayLike,
) -> tuple[Array, Array]:
    """Residual of the joint torque balances of a finger with both links in contact.

    Generalised forces (virtual work, ``tau = J^T F``; OPEN-QUESTIONS 9): with
    small joint deflections ``(d1, d2)`` [rad] into the object, the skin
    attachments move from their undeflected contact points ``P_j`` to
    ``P_j'``; the skin pushes back with ``F_j = k_s (P_j' - P_j)`` resolved
    into normal and tangential parts (with the friction cap), and

        proximal_torque = J_1^T (F_1 + F_2) + k1 d1
        distal_torque   = J_2^T F_2 + k2 d2

    where ``proximal_torque = tau1 - k1 (psi1 - phi1)`` and ``distal_torque =
    tau2 - k2 (psi2 - phi2)`` are the net joint torques [k1] at the contact
    configuration and ``J`` is evaluated at the deflected configuration.
    Without slip this is the gradient of the skin and joint spring energies,
    so the paper's work balance ``int T_c ds = E`` holds along the loading
    path. Returns ``(residual (..., 2), forces (..., 4))`` with forces
    ``(F_N1, F_T1, F_N2, F_T2)``.
    """
    x = np.asarray(deflection, dtype=float)
    shape, flat = _flat(x[..., 0], psi_p, psi_d, a, proximal_torque, distal_torque,
                        stiffness_ratio, skin_stiffness, friction)
    x = np.stack([np.broadcast_to(x[..., 0], shape).ravel(), np.broadcast_to(x[..., 1], shape).ravel()], axis=-1)
    res, forces = _residuals(x, *flat[1:])
    return res.reshape(shape + (2,)), forces.reshape(shape + (4,))


@numba.njit(cache=True)
def solve_two_link(psi_p: float, psi_d: float, a: float, tp: float, td: float, kr: float,
                 ks: float, mu: float, tol: float,
                 max_iter: int) -> tuple[float, float, float, float, float, float, bool]:
    """Two-link contact of one finger: ``(F_N1, F_T1, F_N2, F_T2, d1, d2, converged)``.

    See :func:`two_link_contact`.
    """
    args = (_undeflected(psi_p, psi_d), psi_p, psi_d, a, tp, td, kr, ks, mu)
    a_d = 1.0 - a
    # rigid statics start: a2 F_N2 = distal torque, then joint 1
    fn2 = td / a_d
    fn1 = (tp - fn2 * (a_d + np.cos(psi_d))) / a
    d1 = fn1 / (a * ks)
    d2 = (fn2 / ks - d1 * (a_d + np.cos(psi_d))) / a_d
    scale = max(abs(tp) + abs(td), 1e-12)
    converged = False
    out = _two_link_at(d1, d2, *args)
    for _ in range(max_iter):
        norm = max(abs(out[0]), abs(out[1]))
        if norm <= tol * scale:
            converged = True
            break
        h1, h2 = max(abs(d1), 1e-6) * 1e-7, max(abs(d2), 1e-6) * 1e-7
        o1 = _two_link_at(d1 + h1, d2, *args)
        o2 = _two_link_at(d1, d2 + h2, *args)
        j11, j21 = (o1[0] - out[0]) / h1, (o1[1] - out[1]) / h1
        j12, j22 = (o2[0] - out[0]) / h2, (o2[1] - out[1]) / h2
        det = j11 * j22 - j12 * j21
        if abs(det) < 1e-300:
            break
        s1 = (j22 * out[0] - j12 * out[1]) / det
        s2 = (-j21 * out[0] + j11 * out[1]) / det
        lam = 1.0
        trial, accepted = out, False
        for _ in range(8):  # backtracking while the residual does not drop
            trial = _two_link_at(d1 - lam * s1, d2 - lam * s2, *args)
            if max(abs(trial[0]), abs(trial[1])) < norm:
                accepted = True
                break
            lam /= 2.0
        d1, d2 = d1 - lam * s1, d2 - lam * s2
        # an accepted trial was evaluated at this very point: reuse it
        out = trial if accepted else _two_link_at(d1, d2, *args)
    if not converged:
        converged = max(abs(out[0]), abs(out[1])) <= tol * scale
    return out[2], out[3], out[4], out[5], d1, d2, converged


@numba.njit(cache=True)
def _solve(psi_p: Array, psi_d: Array, a: Array, tp: Array, td: Array, kr: Array, ks: Array,
           mu: Array, tol: float, max_iter: int) -> tuple[Array, Array, NDArray[np.bool_]]:
    n = a.shape[0]
    x = np.empty((n, 2))
    forces = np.empty((n, 4))
    converged = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        out = solve_two_link(psi_p[i], psi_d[i], a[i], tp[i], td[i], kr[i], ks[i], mu[i], tol,
                           max_iter)
        forces[i, 0], forces[i, 1], forces[i, 2], forces[i, 3] = out[0], out[1], out[2], out[3]
        x[i, 0], x[i, 1], converged[i] = out[4], out[5], out[6]
    return forces, x, converged


def two_link_contact(
    psi_p: ArrayLike,
    psi_d: ArrayLike,
    a: ArrayLike,
    proximal_torque: ArrayLike,
    distal_torque: ArrayLike,
    stiffness_ratio: ArrayLike,
    skin_stiffness: ArrayLike,
    friction: ArrayLike,
    *,
    tol: float = TWO_LINK_TOL,
    max_iter: int = TWO_LINK_MAX_ITER,
) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Contact forces of a finger with both links on the object, Section 2.1.2.

    Solves :func:`two_link_residual` for the joint deflections, point by point
    (compiled), by a damped Newton method with a finite-difference Jacobian,
    started from the rigid statics solution (``a2 F_N2 = distal_torque``,
    then joint 1). The distal contact is at ``a2 = l - a``. ``psi_p`` is the
    proximal link's absolute angle and ``psi_d`` the relative distal angle at
    contact [rad]; torques in [k1].

    Returns ``(forces, deflection, converged)``: forces ``(F_N1, F_T1, F_N2,
    F_T2)`` [k1/l] of the links on the object (tangential positive towards
    each link's joint), deflections [rad], and a convergence flag; a point is
    converged when both torque residuals are below ``tol`` times the torque
    scale. Non-converged points keep their last iterate and are flagged,
    never dropped.
    """
    shape, flat = _flat(psi_p, psi_d, a, proximal_torque, distal_torque, stiffness_ratio,
                        skin_stiffness, friction)
    forces, x, converged = _solve(*flat, tol, max_iter)  # type: ignore[call-arg, arg-type]
    return forces.reshape(shape + (4,)), x.reshape(shape + (2,)), converged.reshape(shape)
