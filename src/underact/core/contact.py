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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .geometry import inner_normal, unit

Array = NDArray[np.float64]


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
    dpsi = np.arcsin(np.clip(ratio, 0.0, 1.0))
    ft = np.minimum(a * ks * (1.0 - np.cos(dpsi)), np.asarray(friction) * fn)
    return ft, dpsi, saturated


def _deflected_contacts(
    psi_p: Array, psi_d: Array, a: Array, a_d: Array, d1: Array, d2: Array
) -> tuple[Array, Array, Array, Array]:
    """Contact-point positions on the deflected links and their Jacobian columns."""
    th1 = psi_p + d1
    th2 = th1 + psi_d + d2
    e1, e2 = unit(th1), unit(th2)
    n1, n2 = inner_normal(th1), inner_normal(th2)
    p1 = a[..., None] * e1
    p2 = e1 + a_d[..., None] * e2
    # dP1/dd1, dP2/dd1, dP2/dd2 (dP1/dd2 = 0)
    j11 = a[..., None] * n1
    j21 = n1 + a_d[..., None] * n2
    j22 = a_d[..., None] * n2
    return p1, p2, np.stack([j11, j21], axis=-2), j22


def _skin_force(disp: Array, normal: Array, toward_joint: Array, ks: Array, mu: Array) -> tuple[Array, Array]:
    """Skin force from the displacement of the link's skin attachment.

    The normal and tangential springs have equal stiffness ``k_s`` (Section
    2.1.1). ``F_N`` is clipped at zero (skin cannot pull); ``F_T`` at the
    friction cone ``|F_T| <= mu F_N`` (local slip, Section 2.1.2).
    """
    fn = ks * np.sum(disp * normal, axis=-1)
    ft = ks * np.sum(disp * toward_joint, axis=-1)
    fn_pos = np.maximum(fn, 0.0)
    ft = np.clip(ft, -mu * fn_pos, mu * fn_pos)
    return fn, ft


def two_link_residual(
    deflection: Array,
    psi_p: Array,
    psi_d: Array,
    a: Array,
    proximal_torque: Array,
    distal_torque: Array,
    stiffness_ratio: Array,
    skin_stiffness: Array,
    friction: Array,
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
    configuration. Without slip this is the gradient of the skin and joint
    spring energies, so the paper's work balance ``int T_c ds = E`` holds
    along the loading path. Returns ``(residual (..., 2), forces (..., 4))``
    with forces ``(F_N1, F_T1, F_N2, F_T2)``.
    """
    d1, d2 = deflection[..., 0], deflection[..., 1]
    zero = np.zeros_like(d1)
    a_d = 1.0 - a
    p1, p2, j1, j22 = _deflected_contacts(psi_p, psi_d, a, a_d, d1, d2)
    q1, q2, _, _ = _deflected_contacts(psi_p, psi_d, a, a_d, zero, zero)
    th1, th2 = psi_p, psi_p + psi_d
    fn1, ft1 = _skin_force(p1 - q1, inner_normal(th1), -unit(th1), skin_stiffness, friction)
    fn2, ft2 = _skin_force(p2 - q2, inner_normal(th2), -unit(th2), skin_stiffness, friction)
    f1 = fn1[..., None] * inner_normal(th1) - ft1[..., None] * unit(th1)
    f2 = fn2[..., None] * inner_normal(th2) - ft2[..., None] * unit(th2)
    q_prox = np.sum(j1[..., 0, :] * f1, axis=-1) + np.sum(j1[..., 1, :] * f2, axis=-1) + d1
    q_dist = np.sum(j22 * f2, axis=-1) + stiffness_ratio * d2
    res = np.stack([q_prox - proximal_torque, q_dist - distal_torque], axis=-1)
    return res, np.stack([fn1, ft1, fn2, ft2], axis=-1)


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
    tol: float = 1e-10,
    max_iter: int = 40,
) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Contact forces of a finger with both links on the object, Section 2.1.2.

    Solves :func:`two_link_residual` for the joint deflections by a vectorised
    damped Newton method with a finite-difference Jacobian, started from the
    rigid statics solution (``a2 F_N2 = distal_torque``, then joint 1). The
    distal contact is at ``a2 = l - a``. ``psi_p`` is the proximal link's
    absolute angle and ``psi_d`` the relative distal angle at contact [rad];
    torques in [k1].

    Returns ``(forces, deflection, converged)``: forces ``(F_N1, F_T1, F_N2,
    F_T2)`` [k1/l] of the links on the object (tangential positive towards
    each link's joint), deflections [rad], and a convergence flag; a point is
    converged when both torque residuals are below ``tol`` times the torque
    scale. Non-converged points keep their last iterate and are flagged,
    never dropped.
    """
    psi_p, psi_d, a, tp, td, kr, ks, mu = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (psi_p, psi_d, a, proximal_torque, distal_torque,
                                               stiffness_ratio, skin_stiffness, friction))
    )
    shape = a.shape
    flat = [v.ravel() for v in (psi_p, psi_d, a, tp, td, kr, ks, mu)]
    psi_p, psi_d, a, tp, td, kr, ks, mu = flat
    a_d = 1.0 - a
    fn2 = td / a_d
    fn1 = (tp - fn2 * (a_d + np.cos(psi_d))) / a
    d1 = fn1 / (a * ks)
    d2 = (fn2 / ks - d1 * (a_d + np.cos(psi_d))) / a_d
    x = np.stack([d1, d2], axis=-1)
    scale = np.maximum(np.abs(tp) + np.abs(td), 1e-12)
    active = np.arange(a.size)
    for _ in range(max_iter):
        # Iterate only on the points that have not converged yet.
        args = tuple(v[active] for v in flat)
        xa = x[active]
        res, _ = two_link_residual(xa, *args)
        norm = np.max(np.abs(res), axis=-1)
        done = norm <= tol * scale[active]
        active, xa, res, norm = active[~done], xa[~done], res[~done], norm[~done]
        if active.size == 0:
            break
        args = tuple(v[~done] for v in args)
        step = np.maximum(np.abs(xa), 1e-6) * 1e-7
        jac = np.empty(active.shape + (2, 2))
        for k in range(2):
            xp = xa.copy()
            xp[:, k] += step[:, k]
            jac[:, :, k] = (two_link_residual(xp, *args)[0] - res) / step[:, k : k + 1]
        det = jac[:, 0, 0] * jac[:, 1, 1] - jac[:, 0, 1] * jac[:, 1, 0]
        det = np.where(np.abs(det) < 1e-300, 1e-300, det)
        dx = np.stack([(jac[:, 1, 1] * res[:, 0] - jac[:, 0, 1] * res[:, 1]) / det,
                       (-jac[:, 1, 0] * res[:, 0] + jac[:, 0, 0] * res[:, 1]) / det], axis=-1)
        # Backtracking: halve the step of the points whose residual did not drop.
        lam = np.ones(active.shape)
        pending = np.arange(active.size)
        for _ in range(8):
            trial = xa[pending] - lam[pending, None] * dx[pending]
            sub = tuple(v[pending] for v in args)
            worse = np.max(np.abs(two_link_residual(trial, *sub)[0]), axis=-1) >= norm[pending]
            pending = pending[worse]
            if pending.size == 0:
                break
            lam[pending] /= 2
        x[active] = xa - lam[:, None] * dx
    res, forces = two_link_residual(x, *flat)
    converged = np.max(np.abs(res), axis=-1) <= tol * scale
    x = x.reshape(shape + (2,))
    forces = forces.reshape(shape + (4,))
    converged = converged.reshape(shape)
    return forces, x, converged
