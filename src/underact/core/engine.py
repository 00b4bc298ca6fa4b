"""The quasi-static contact engine: ``mechanics="contacts"``.

Where the paper's chain (:mod:`underact.core.analytic.chain`) assumes one
sequence of contacts, the engine follows a grasp through whatever contacts
happen, as the paper's Matlab code "found the joint angles and object contact
forces as joint torques were increased" (Section 2.3), without fixing the
order in advance.

Model (docs/model.md, "The contact engine"):

* **Fingers** are planar serial chains (:mod:`underact.core.kinematics`) with
  spring joints: generalised force balance ``tau - K (q - phi) = sum_c J_c^T F_c``
  (``F_c`` the force of a link on the object at contact ``c``).
* **Contacts are data**: an active set, at most one per link (a line link
  touches a convex object in one place), each holding the link, the material
  point ``u`` on the link, the anchor point on the object with the object's
  outward normal ``m`` there, and its stick/slip state. Each is the paper's
  fingerpad skin, a spring ``k_s`` between the material point ``P`` and the
  anchor ``A`` (Section 2.1.1): ``F = k_s (P - A)`` resolved along ``m``
  (normal, ``F_N = -k_s (P - A).m``) and the tangent ``t`` (``F_T``), with the
  friction cone ``|F_T| <= mu F_N`` (static = kinetic). A sliding contact
  keeps ``F_T = +-mu F_N`` and its anchor follows (return mapping); it sticks
  again when the slide would reverse. A contact that rolls along its link by
  more than :data:`ROLL_TOLERANCE` moves its material point to the new
  closest point, keeping its force.
* **Events** are located by root finding on the progress variable: a link
  reaching the object (make), a normal force falling to zero (release: lift-off
  is an event, not a failure), a tangential force reaching the cone (slip; a
  sticking contact slips before it can release), a joint reaching its limit
  (fold), the object reaching the palm or base joint.
* **Ends**: the first moment the active contacts envelop the object (largest
  angular gap between contact normals below 180 deg, Section 2.2.1); the
  maximum unbalanced force is taken over every step before it. Failures: a
  fingertip in contact before envelopment (Fig. 5), a joint at its limit,
  the base or palm reached (scenario 1a), no envelopment by the end of
  actuation (:func:`actuation_end`), or no convergence.

Scenario schedules (the same as the chain's): ``1`` one actuator, ``1a``
the same after a forward travel with the hand unactuated, ``2`` finger 1
(touched first) unactuated until finger 2 makes its first contact, then both
proximal torques at an equal rate, ``2b`` as 2 with finger 2 held once both its
links touch. Units: lengths [l], torques [k1], forces [k1/l].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import geometry as geo
from . import shapes
from .analytic.chain import REST1, REST2, BatchResult
from .kinematics import point_jacobian_scalar
from .options import check_option, law_friction
from .outcomes import Outcome

#: Compile a per-grasp function without Numba's reference counting: these
#: functions allocate nothing (every array comes from :class:`Scratch`, made once
#: per batch) and keep no array beyond the call, so counting the references of
#: every array view they make and pass would only cost time (about half of it).
kernel = numba.njit(cache=True, _nrt=False, error_model="numpy")  # type: ignore[call-overload]  # a private option
#: The same, inlined into its callers (small functions called in the step loop).
inline_kernel = numba.njit(cache=True, _nrt=False, error_model="numpy",  # type: ignore[call-overload]
                           inline="always")

Array = NDArray[np.float64]

#: Links per finger of the paper's hand.
LINKS = 2
#: Actuation ends when every actuated proximal torque reaches this multiple
#: of the torque that folds a free distal joint completely, ``(pi - phi2)/rho``.
END_FACTOR = 1.25
#: A contact whose closest point moved this far along its link [l] rolls:
#: its material point moves there (keeping its force).
ROLL_TOLERANCE = 0.02
#: Largest step, and the finest certified step, as fractions of a phase.
MAX_STEP_FRACTION = 1.0 / 16.0
MIN_STEP_FRACTION = 1.0 / 4096.0
MAX_STEPS = 20000
NEWTON_TOL = 1e-11
#: A Newton iteration that no longer reduces the residual is accepted below this.
NEWTON_FLOOR = 1e-9
NEWTON_ITER = 30
#: Distance along the link [l] within which a contact counts as at the fingertip.
TIP_TOLERANCE = 1e-9
#: Penetration [l] that makes a contact and pulling force [k1/l] that releases
#: one: a hair beyond zero, so that a contact just made or released is not
#: undone by round-off at the same instant.
GAP_EPS = 1e-12
FORCE_EPS = 1e-10
#: Phase 0 (travel): bound on how fast a point of a finger pushed by the object
#: moves, per unit travel and unit reach [1/l] (lever arms above 0.05 l).
TRAVEL_SPEED = 20.0

SCENARIO_CODES = {"1": 0, "1a": 1, "2": 2, "2b": 3}

# Contact-state columns (per finger and link).
_ACT, _U, _AX, _AY, _MX, _MY, _SLIP = range(7)
# Hand columns (per finger and link).
_LEN, _REST, _STIFF, _RATIO = range(4)
# Geometry-cache columns (per finger; row i: joint i, and link i for i < n): joint
# position; the joint angle the row was computed at (the key); link direction (cos,
# sin of its absolute angle); the link's clearance from the object, its closest
# point's distance from the joint, and the object position they are for.
_JX, _JY, _KEY, _COS, _SIN, _GAP, _GU, _GCX, _GCY = range(9)

#: Event codes of a recorded trace.
EV_START, EV_MAKE, EV_RELEASE, EV_SLIP, EV_STICK, EV_ROLL, EV_ENVELOPED, EV_TIP, EV_FOLD, \
    EV_BASE, EV_END, EV_ACTUATE, EV_HOLD, EV_NOT_CONVERGED = range(14)
EVENT_NAMES = ("start", "make", "release", "slip", "stick", "roll", "enveloped", "tip contact",
               "joint limit", "base contact", "end of actuation", "finger 1 actuated",
               "finger 2 held", "not converged")
#: Columns of a trace row.
#: ``q*`` joint angles [rad] (finger frames), ``f*x, f*y`` the force of each link on
#: the object and ``fx, fy`` their sum [k1/l], ``yc`` the object height [l], hand frame;
#: ``fn*, ft*`` each contact's own normal and tangential force ``F_N, F_T`` [k1/l]
#: (:func:`_skin_force`: ``F_N`` along the object's inward normal at the anchor,
#: ``F_T`` along the tangent turned counter-clockwise from its outward normal in the
#: finger's frame; zeros without contact), the forces the release and slip events watch.
def trace_columns(n: int) -> tuple[str, ...]:
    """Columns of a trace row of a hand of ``n`` links per finger (joints and links
    numbered along finger 1, then finger 2)."""
    links = range(1, 2 * n + 1)
    return (("phase", "progress", "tau1", f"tau{n + 1}") + tuple(f"q{i}" for i in links)
            + tuple(f"f{i}{c}" for i in links for c in "xy") + ("fx", "fy", "yc")
            + tuple(f"f{c}{i}" for i in links for c in "nt"))


TRACE_COLUMNS = trace_columns(LINKS)
MAX_TRACE = 8192
MAX_EVENTS = 512


@dataclass(frozen=True)
class EngineBatch(BatchResult):
    """:class:`~underact.core.analytic.chain.BatchResult` of the engine, plus its final contacts.

    ``link3_torque`` and ``distal_torque`` are the progress [k1] at which link 3
    and a distal link first touched (NaN if never); ``lever_arm`` the first
    contact's distance from its joint [l].
    """

    final_contacts: NDArray[np.int8]  #: bit ``2 f + j`` set when link ``j`` of finger ``f`` touches at the end
    #: largest ``|F_T|/F_N`` of any contact up to the end [-] (``mu`` once one slid; NaN for a miss)
    friction_demand: NDArray[np.float64]


def contact_links(mask: int) -> tuple[int, ...]:
    """Link numbers 1-4 (finger 1: 1, 2; finger 2: 3, 4) of a final-contact mask."""
    return tuple(k + 1 for k in range(2 * LINKS) if int(mask) >> k & 1)


class Work(NamedTuple):
    """Scratch arrays of one grasp, allocated once (``n`` links per finger)."""

    res: Array  #: (n,) torque residual
    jm: Array  #: (n, n) its Jacobian
    step: Array  #: (n,) Newton step
    r0: Array  #: (n,)
    qs: Array  #: (n,) Newton start
    jac: Array  #: (2, n) point Jacobian
    geom: Array  #: (2, n + 1, 9) each finger's geometry cache (:func:`_finger_joints`)


@numba.njit(cache=True)
def _work(n: int) -> Work:
    return Work(np.empty(n), np.empty((n, n)), np.empty(n), np.empty(n), np.empty(n),
                np.empty((2, n)), np.full((2, n + 1, 9), np.nan))


def actuation_end(rest_distal: ArrayLike, torque_ratio: ArrayLike) -> Array:
    """Proximal torque [k1] at which actuation ends without envelopment.

    :data:`END_FACTOR` times ``(pi - phi2)/rho``, the torque at which a
    distal joint free of contact would fold onto its proximal link: by then a
    finger that has not wrapped the object has no free motion left to do so.
    """
    return END_FACTOR * (np.pi - np.asarray(rest_distal, dtype=float)) / np.asarray(torque_ratio, dtype=float)


# --------------------------------------------------------------------------- finger statics


@inline_kernel
def _skin_force(c: Array, px: float, py: float, cfx: float, cfy: float, k_s: float,
                mu: float) -> tuple[float, float, float, float, float, float, float, float]:
    """Skin force of the active contact ``c`` (a row of contact states) whose material point is at ``(px, py)``.

    Returns ``(F_N, F_T, F_x, F_y)`` [k1/l] (the link's force on the object,
    finger frame) and ``D`` (row by row) of ``dF/dP = k_s D`` (see
    :func:`_finger_residual`).
    """
    mx, my = c[_MX], c[_MY]
    dx, dy = px - (cfx + c[_AX]), py - (cfy + c[_AY])
    fn = -k_s * (dx * mx + dy * my)
    slip = c[_SLIP]
    if slip == 0.0:
        ft = k_s * (-dx * my + dy * mx)
        d00, d01, d10, d11 = 1.0, 0.0, 0.0, 1.0
    else:
        ft = slip * mu * fn
        # F = k_s (m m^T - s mu t m^T) (P - A), t = (-my, mx)
        d00 = mx * mx + slip * mu * my * mx
        d01 = mx * my + slip * mu * my * my
        d10 = my * mx - slip * mu * mx * mx
        d11 = my * my - slip * mu * mx * my
    fx = -fn * mx - ft * my
    fy = -fn * my + ft * mx
    return fn, ft, fx, fy, d00, d01, d10, d11


@kernel
def _finger_residual(q: Array, tau: float, hand: Array, cs: Array, cfx: float, cfy: float,
                     k_s: float, mu: float, geom: Array, jac: Array, res: Array,
                     forces: Array, jm: Array) -> None:
    """Joint torque residual ``tau - K (q - phi) - sum J^T F`` of one finger [k1].

    ``forces[j]`` gets ``(F_N, F_T, F_x, F_y)`` of link ``j`` on the object
    (finger frame) for each active contact, zeros otherwise. ``jm`` gets the
    residual's Jacobian ``-K - sum (J^T dF/dq + (dJ^T/dq) F)`` with
    ``dF/dq = k_s D J``, ``D`` the identity for a sticking contact and
    ``(m - s mu t) m^T`` for one sliding in direction ``s``. ``geom`` is the
    finger's geometry cache (:func:`_finger_joints`), filled at ``q`` on the way.
    """
    n = q.shape[0]
    for i in range(n):
        res[i] = tau * hand[i, _RATIO] - hand[i, _STIFF] * (q[i] - hand[i, _REST])
        for k in range(n):
            jm[i, k] = 0.0
        jm[i, i] = -hand[i, _STIFF]
    _fill_geometry(q, hand, geom)  # each link's direction used again for its contact
    for j in range(n):
        if cs[j, _ACT] == 0.0:
            forces[j, 0] = forces[j, 1] = forces[j, 2] = forces[j, 3] = 0.0
            continue
        u = cs[j, _U]
        px = geom[j, _JX] + u * geom[j, _COS]
        py = geom[j, _JY] + u * geom[j, _SIN]
        fn, ft, fx, fy, d00, d01, d10, d11 = _skin_force(cs[j], px, py, cfx, cfy, k_s, mu)
        forces[j, 0], forces[j, 1], forces[j, 2], forces[j, 3] = fn, ft, fx, fy
        point_jacobian_scalar(geom, px, py, j, jac)  # its columns 0, 1 (_JX, _JY): the joints
        for i in range(j + 1):
            res[i] -= jac[0, i] * fx + jac[1, i] * fy
            for k in range(j + 1):
                dfx = d00 * jac[0, k] + d01 * jac[1, k]
                dfy = d10 * jac[0, k] + d11 * jac[1, k]
                jm[i, k] -= k_s * (jac[0, i] * dfx + jac[1, i] * dfy)
                # the Jacobian's own change: d(z x (P - J_i))/dq_k . F = -(P - J_max(i,k)) . F
                m = max(i, k)
                jm[i, k] += (px - geom[m, _JX]) * fx + (py - geom[m, _JY]) * fy


@inline_kernel
def _residual2(q0: float, q1: float, tau: float, hand: Array, cs: Array, cfx: float, cfy: float,
               k_s: float, mu: float) -> tuple[float, ...]:
    """:func:`_finger_residual` of a two-link finger in scalars, operation for operation.

    Returns the residual ``(r0, r1)``, its Jacobian ``(j00, j01, j10, j11)``,
    the links' directions ``(c0, s0, c1, s1)``, the joints ``(x1, y1, x2, y2)``
    and each link's force ``(F_N, F_T, F_x, F_y)`` (zeros without contact),
    writing nothing: inlined into :func:`_newton2`, whose loop then reads its
    inputs once.
    """
    r0 = tau * hand[0, _RATIO] - hand[0, _STIFF] * (q0 - hand[0, _REST])
    r1 = tau * hand[1, _RATIO] - hand[1, _STIFF] * (q1 - hand[1, _REST])
    j00, j01, j10, j11 = -hand[0, _STIFF], 0.0, 0.0, -hand[1, _STIFF]
    theta = 0.0
    theta += q0
    c0, s0 = np.cos(theta), np.sin(theta)
    x1 = 0.0 + hand[0, _LEN] * c0
    y1 = 0.0 + hand[0, _LEN] * s0
    theta += q1
    c1, s1 = np.cos(theta), np.sin(theta)
    x2 = x1 + hand[1, _LEN] * c1
    y2 = y1 + hand[1, _LEN] * s1
    fn0 = ft0 = fx0 = fy0 = 0.0
    fn1 = ft1 = fx1 = fy1 = 0.0
    if cs[0, _ACT] != 0.0:
        u = cs[0, _U]
        px = 0.0 + u * c0
        py = 0.0 + u * s0
        fn0, ft0, fx0, fy0, d00, d01, d10, d11 = _skin_force(cs[0], px, py, cfx, cfy, k_s, mu)
        a0, b0 = -(py - 0.0), px - 0.0  # the point Jacobian's column 0
        r0 -= a0 * fx0 + b0 * fy0
        dfx = d00 * a0 + d01 * b0
        dfy = d10 * a0 + d11 * b0
        j00 -= k_s * (a0 * dfx + b0 * dfy)
        j00 += (px - 0.0) * fx0 + (py - 0.0) * fy0
    if cs[1, _ACT] != 0.0:
        u = cs[1, _U]
        px = x1 + u * c1
        py = y1 + u * s1
        fn1, ft1, fx1, fy1, d00, d01, d10, d11 = _skin_force(cs[1], px, py, cfx, cfy, k_s, mu)
        a0, b0 = -(py - 0.0), px - 0.0
        a1, b1 = -(py - y1), px - x1
        r0 -= a0 * fx1 + b0 * fy1
        r1 -= a1 * fx1 + b1 * fy1
        dfx0 = d00 * a0 + d01 * b0
        dfy0 = d10 * a0 + d11 * b0
        dfx1 = d00 * a1 + d01 * b1
        dfy1 = d10 * a1 + d11 * b1
        j00 -= k_s * (a0 * dfx0 + b0 * dfy0)
        j00 += (px - 0.0) * fx1 + (py - 0.0) * fy1
        j01 -= k_s * (a0 * dfx1 + b0 * dfy1)
        j01 += (px - x1) * fx1 + (py - y1) * fy1
        j10 -= k_s * (a1 * dfx0 + b1 * dfy0)
        j10 += (px - x1) * fx1 + (py - y1) * fy1
        j11 -= k_s * (a1 * dfx1 + b1 * dfy1)
        j11 += (px - x1) * fx1 + (py - y1) * fy1
    return (r0, r1, j00, j01, j10, j11, c0, s0, c1, s1, x1, y1, x2, y2,
            fn0, ft0, fx0, fy0, fn1, ft1, fx1, fy1)


@kernel
def _newton2(q: Array, tau: float, hand: Array, cs: Array, cfx: float, cfy: float, k_s: float,
             mu: float, forces: Array, geom: Array) -> bool:
    """:func:`_solve_finger`'s Newton iteration for a two-link finger, in scalars.

    The iterates, their order and every operation are the generic loop's (with
    :func:`_residual2` and Cramer's rule of :func:`_solve_small`); the arrays
    are written once, at the last residual evaluated: ``q``, ``forces`` and the
    geometry cache ``geom`` there, as the generic loop leaves them.
    """
    scale = 1.0 + abs(tau) * max(1.0, abs(hand[1, _RATIO]))
    q0, q1 = q[0], q[1]
    e = _residual2(q0, q1, tau, hand, cs, cfx, cfy, k_s, mu)
    norm = 0.0
    norm = max(norm, abs(e[0]))
    norm = max(norm, abs(e[1]))
    ok = False
    done = False
    for _ in range(NEWTON_ITER):
        if norm <= NEWTON_TOL * scale:
            ok = done = True
            break
        b0, b1 = -e[0], -e[1]
        det = e[2] * e[5] - e[3] * e[4]
        if abs(det) < 1e-300:
            done = True
            break
        st0 = (b0 * e[5] - e[3] * b1) / det
        st1 = (e[2] * b1 - e[4] * b0) / det
        qs0, qs1 = q0, q1
        lam = 1.0
        new = 0.0
        for _ in range(12):
            q0 = qs0 + lam * st0
            q1 = qs1 + lam * st1
            e = _residual2(q0, q1, tau, hand, cs, cfx, cfy, k_s, mu)
            new = 0.0
            new = max(new, abs(e[0]))
            new = max(new, abs(e[1]))
            if new < norm:
                break
            lam *= 0.5
        if new >= norm:  # no descent left: at the round-off floor or stuck
            ok = new <= NEWTON_FLOOR * scale
            done = True
            break
        norm = new
    if not done:
        ok = norm <= NEWTON_TOL * scale
    q[0], q[1] = q0, q1
    forces[0, 0], forces[0, 1], forces[0, 2], forces[0, 3] = e[14], e[15], e[16], e[17]
    forces[1, 0], forces[1, 1], forces[1, 2], forces[1, 3] = e[18], e[19], e[20], e[21]
    geom[0, _JX] = geom[0, _JY] = 0.0
    geom[1, _JX], geom[1, _JY], geom[2, _JX], geom[2, _JY] = e[10], e[11], e[12], e[13]
    geom[0, _COS], geom[0, _SIN], geom[1, _COS], geom[1, _SIN] = e[6], e[7], e[8], e[9]
    geom[0, _KEY], geom[1, _KEY] = q0, q1
    geom[0, _GCY] = geom[1, _GCY] = np.nan
    return ok


@kernel
def _solve_small(a: Array, b: Array, x: Array) -> bool:
    """Solve ``a x = b`` for a small dense system, overwriting ``a`` and ``b``.

    Cramer's rule for 2 by 2 (the paper's fingers); Gaussian elimination with
    partial pivoting otherwise (no allocation, so no LAPACK).
    """
    n = b.shape[0]
    if n == 2:
        det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
        if abs(det) < 1e-300:
            return False
        x[0] = (b[0] * a[1, 1] - a[0, 1] * b[1]) / det
        x[1] = (a[0, 0] * b[1] - a[1, 0] * b[0]) / det
        return True
    for k in range(n):
        pivot = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[pivot, k]):
                pivot = i
        if abs(a[pivot, k]) < 1e-300:
            return False
        if pivot != k:
            for c in range(k, n):
                a[k, c], a[pivot, c] = a[pivot, c], a[k, c]
            b[k], b[pivot] = b[pivot], b[k]
        for i in range(k + 1, n):
            factor = a[i, k] / a[k, k]
            for c in range(k + 1, n):
                a[i, c] -= factor * a[k, c]
            b[i] -= factor * b[k]
    for i in range(n - 1, -1, -1):
        total = b[i]
        for c in range(i + 1, n):
            total -= a[i, c] * x[c]
        x[i] = total / a[i, i]
    return True


@inline_kernel
def _solve_finger(q: Array, tau: float, hand: Array, cs: Array, cfx: float, cfy: float,
                  k_s: float, mu: float, forces: Array, work: Work, geom: Array) -> bool:
    """Equilibrium joint angles of one finger, in place from the guess ``q``.

    Without contacts the joints move freely, ``q = phi + tau ratio / k``
    (Section 2.1.1, with the sign of OPEN-QUESTIONS 1). Otherwise Newton with
    the Jacobian of :func:`_finger_residual` and backtracking; converged when
    every torque residual is below ``NEWTON_TOL`` times the torque scale.
    Fills ``forces`` (see :func:`_finger_residual`) and, unless the finger is
    free, its geometry cache ``geom`` at the solution.
    """
    n = q.shape[0]
    free = True
    for j in range(n):
        if cs[j, _ACT] != 0.0:
            free = False
    if free:
        for i in range(n):
            q[i] = hand[i, _REST] + tau * hand[i, _RATIO] / hand[i, _STIFF]
            forces[i, 0] = forces[i, 1] = forces[i, 2] = forces[i, 3] = 0.0
        return True
    if n == 2:
        return _newton2(q, tau, hand, cs, cfx, cfy, k_s, mu, forces, geom)
    return _newton(q, tau, hand, cs, cfx, cfy, k_s, mu, forces, work, geom)


@kernel
def _newton(q: Array, tau: float, hand: Array, cs: Array, cfx: float, cfy: float, k_s: float,
            mu: float, forces: Array, work: Work, geom: Array) -> bool:
    """:func:`_solve_finger` for a finger of any number of links that touches the object:
    Newton with backtracking (compiled once rather than inlined with every solve)."""
    n = q.shape[0]
    res, jm, step = work.res, work.jm, work.step
    scale = 1.0 + abs(tau) * max(1.0, abs(hand[n - 1, _RATIO]))
    _finger_residual(q, tau, hand, cs, cfx, cfy, k_s, mu, geom, work.jac, res, forces, jm)
    norm = 0.0
    for i in range(n):
        norm = max(norm, abs(res[i]))
    for _ in range(NEWTON_ITER):
        if norm <= NEWTON_TOL * scale:
            return True
        for i in range(n):
            work.r0[i] = -res[i]
        if not _solve_small(jm, work.r0, step):
            return False
        for i in range(n):
            work.qs[i] = q[i]
        lam = 1.0
        for _ in range(12):
            for i in range(n):
                q[i] = work.qs[i] + lam * step[i]
            _finger_residual(q, tau, hand, cs, cfx, cfy, k_s, mu, geom, work.jac, res, forces,
                             jm)
            new = 0.0
            for i in range(n):
                new = max(new, abs(res[i]))
            if new < norm:
                break
            lam *= 0.5
        if new >= norm:  # no descent left: at the round-off floor or stuck
            return new <= NEWTON_FLOOR * scale
        norm = new
    return norm <= NEWTON_TOL * scale


# --------------------------------------------------------------------------- the grasp path


@inline_kernel
def _schedule(scenario: int, phase: int, p: float, travel: float, yc0: float, s_start1: float,
              s_hold: float, tau: Array) -> float:
    """Proximal actuator torques ``tau`` (fingers 1, 2) [k1] at progress ``p``; returns the object height.

    Phase 0 is scenario 1a's forward travel (``p`` the travel [l], no torque);
    phase 1 is actuation (``p`` the progress ``s`` [k1], finger 2's torque).
    """
    if phase == 0:
        tau[0] = 0.0
        tau[1] = 0.0
        return yc0 - p
    if scenario <= 1:
        tau[0] = p
        tau[1] = p
    else:
        tau[0] = max(p - s_start1, 0.0)
        tau[1] = min(p, s_hold) if scenario == 3 else p
    return yc0 - travel


@inline_kernel
def _solve_state(scenario: int, phase: int, p: float, travel: float, yc0: float,
                 s_start1: float, s_hold: float, xc: float, hand: Array, base: Array, cs: Array,
                 q: Array, k_s: float, mu: float, tau: Array, forces: Array,
                 w: Work, only: int = -1) -> tuple[bool, float]:
    """Solve the fingers at progress ``p`` in place from the guess ``q``; returns (converged, y_c).

    The fingers touch only the fixed object, so each is solved on its own;
    ``only`` (0 or 1) solves just that finger.
    """
    yc = _schedule(scenario, phase, p, travel, yc0, s_start1, s_hold, tau)
    ok = True
    for f in range(2):
        if only >= 0 and f != only:
            continue
        cfx = base[f, 1] * (xc - base[f, 0])
        if not _solve_finger(q[f], tau[f], hand[f], cs[f], cfx, yc, k_s, mu, forces[f], w,
                             w.geom[f]):
            ok = False
    return ok, yc


@inline_kernel
def _fill_geometry(q: Array, hand: Array, geom: Array) -> None:
    """A finger's geometry cache ``geom`` (columns ``_JX`` ...) at ``q``: joint positions as
    :func:`~underact.core.kinematics.joints_scalar` (the same arithmetic), link
    directions, the key ``q``; no link gap yet."""
    theta = 0.0
    geom[0, _JX] = geom[0, _JY] = 0.0
    for j in range(q.shape[0]):
        theta += q[j]
        c, s = np.cos(theta), np.sin(theta)
        geom[j + 1, _JX] = geom[j, _JX] + hand[j, _LEN] * c
        geom[j + 1, _JY] = geom[j, _JY] + hand[j, _LEN] * s
        geom[j, _COS], geom[j, _SIN] = c, s
        geom[j, _KEY] = q[j]
        geom[j, _GCY] = np.nan


@inline_kernel
def _finger_joints(q: Array, hand: Array, geom: Array) -> None:
    """A finger's geometry at ``q`` into its cache ``geom`` (``(n + 1, 9)``), unless it is there already.

    Columns ``_JX, _JY``: joint positions [l]; ``_KEY``: the joint angles they
    are for [rad]; ``_COS, _SIN``: each link's direction; ``_GAP, _GU``: a link's
    clearance and closest point (:func:`_link_gap`) for the object at ``_GCX,
    _GCY``. The gap, event and contact functions ask for the same state's
    geometry many times, and the residual (:func:`_finger_residual`) leaves its
    solution's there.
    """
    for i in range(q.shape[0]):
        if geom[i, _KEY] != q[i]:
            _fill_geometry(q, hand, geom)
            return


@inline_kernel
def _link_gap(kind: int, sp: Array, q: Array, hand: Array, j: int, cfx: float, cfy: float,
              geom: Array) -> tuple[float, float]:
    """Clearance [l] of link ``j`` of a finger from the object and the closest point's distance from its joint [l].

    ``geom``: the finger's geometry cache (:func:`_finger_joints`), which keeps
    the answer for the object at ``(cfx, cfy)`` (the shape is the grasp's).
    """
    _finger_joints(q, hand, geom)
    if geom[j, _GCY] == cfy and geom[j, _GCX] == cfx:
        return geom[j, _GAP], geom[j, _GU]
    g, u = shapes.segment_gap(kind, sp, cfx, cfy, geom[j, _JX], geom[j, _JY], geom[j + 1, _JX],
                              geom[j + 1, _JY])
    u *= hand[j, _LEN]
    geom[j, _GAP], geom[j, _GU], geom[j, _GCX], geom[j, _GCY] = g, u, cfx, cfy
    return g, u


@inline_kernel
def _event_value(ev: int, f: int, j: int, kind: int, sp: Array, q: Array, hand: Array, cs: Array,
                 forces: Array, base: Array, xc: float, yc: float, mu: float,
                 geom: Array) -> float:
    """Value of an event function: positive before the event, <= 0 once it happened."""
    cfx = base[f, 1] * (xc - base[f, 0])
    if ev == EV_MAKE:
        return _link_gap(kind, sp[f], q[f], hand[f], j, cfx, yc, geom[f])[0] + GAP_EPS
    if ev == EV_RELEASE:
        return forces[f, j, 0] + FORCE_EPS
    if ev == EV_SLIP:
        return mu * forces[f, j, 0] - abs(forces[f, j, 1])
    if ev == EV_FOLD:
        if j == 0:  # the proximal link folds past the palm on the far side
            return np.pi - q[f, 0]
        return np.pi - q[f, j]
    if ev == EV_BASE:
        if j == 0:  # a proximal link pushed back to the palm line
            return q[f, 0]
        return min(shapes.signed_distance(kind, sp[f], cfx, yc, 0.0, 0.0),
                   yc - shapes.support(kind, sp[f], 0.0, -1.0))  # on the base joint or palm
    return 1.0


@kernel
def _detect(phase: int, kind: int, sp: Array, q: Array, hand: Array, cs: Array, forces: Array,
            base: Array, xc: float, yc: float, mu: float, geom: Array,
            found: Array) -> int:
    """List the events that have happened in the state ``q``; returns their count.

    ``found`` rows: (event code, finger, link). A link not in contact can make
    one; a sticking contact can slip; a sliding one can release. A sticking
    contact does not release: it leaves its friction cone ``|F_T| <= mu F_N``
    before its normal force reaches zero (where the cone is a point), so every
    state past its release (``F_N < 0``) is past its slip too, and the slip,
    located first, is the event; it releases later as a sliding contact.
    """
    n = q.shape[1]
    k = 0
    for f in range(2):
        for j in range(n):
            if cs[f, j, _ACT] == 0.0:
                ev = EV_MAKE
            elif cs[f, j, _SLIP] == 0.0:
                ev = EV_SLIP
            else:
                ev = EV_RELEASE
            if _event_value(ev, f, j, kind, sp, q, hand, cs, forces, base, xc, yc, mu,
                            geom) <= 0.0:
                found[k, 0], found[k, 1], found[k, 2] = ev, f, j
                k += 1
            if _event_value(EV_FOLD, f, j, kind, sp, q, hand, cs, forces, base, xc, yc, mu,
                            geom) <= 0.0:
                found[k, 0], found[k, 1], found[k, 2] = EV_FOLD, f, j
                k += 1
        for j in range(2 if phase == 0 else 1):
            if _event_value(EV_BASE, f, j, kind, sp, q, hand, cs, forces, base, xc, yc, mu,
                            geom) <= 0.0:
                found[k, 0], found[k, 1], found[k, 2] = EV_BASE, f, j
                k += 1
    return k


@inline_kernel
def _closest_point(kind: int, sp: Array, q: Array, hand: Array, f: int, j: int, cfx: float,
                   cfy: float, geom: Array) -> tuple[float, float, float]:
    """The point of link ``j`` of finger ``f`` closest to the object (finger frame) and its distance from the joint [l]."""
    g = geom[f]
    _, u = _link_gap(kind, sp[f], q[f], hand[f], j, cfx, cfy, g)
    return g[j, _JX] + u * g[j, _COS], g[j, _JY] + u * g[j, _SIN], u


@kernel
def _make_contact(f: int, j: int, kind: int, sp: Array, q: Array, hand: Array, cs: Array,
                  base: Array, xc: float, yc: float, mu: float, geom: Array) -> None:
    """Activate a contact on link ``j`` of finger ``f`` at its closest point.

    It sticks, except without friction (``mu = 0``, the ``creep`` law): then
    nothing holds it tangentially, and it slides from the start (its anchor
    follows the material point, :func:`_relax_contacts`).
    """
    cfx = base[f, 1] * (xc - base[f, 0])
    px, py, u = _closest_point(kind, sp, q, hand, f, j, cfx, yc, geom)
    ax, ay, mx, my = shapes.project_normal(kind, sp[f], cfx, yc, px, py)
    cs[f, j, _ACT] = 1.0
    cs[f, j, _U] = u
    cs[f, j, _AX], cs[f, j, _AY] = ax - cfx, ay - yc
    cs[f, j, _MX], cs[f, j, _MY] = mx, my
    cs[f, j, _SLIP] = 1.0 if mu == 0.0 else 0.0


@kernel
def _relax_contacts(kind: int, sp: Array, q: Array, hand: Array, cs: Array, forces: Array,
                    base: Array, xc: float, yc: float, k_s: float, mu: float,
                    geom: Array) -> int:
    """After an accepted step: slide sliding anchors onto the cone, re-stick, roll.

    Returns a code of what changed (0 nothing, else the last EV_* applied).
    """
    changed = 0
    n = q.shape[1]
    for f in range(2):
        cfx = base[f, 1] * (xc - base[f, 0])
        g = geom[f]
        _finger_joints(q[f], hand[f], g)
        for j in range(n):
            if cs[f, j, _ACT] == 0.0:
                continue
            mx, my = cs[f, j, _MX], cs[f, j, _MY]
            u = cs[f, j, _U]
            px = g[j, _JX] + u * g[j, _COS]
            py = g[j, _JY] + u * g[j, _SIN]
            slip = cs[f, j, _SLIP]
            if slip != 0.0:
                dx, dy = px - (cfx + cs[f, j, _AX]), py - (yc + cs[f, j, _AY])
                dt = -dx * my + dy * mx
                target = slip * mu * forces[f, j, 0] / k_s
                shift = dt - target
                if shift * slip < -1e-12 and mu > 0.0:  # the slide would reverse: stick again
                    cs[f, j, _SLIP] = 0.0
                    changed = EV_STICK
                else:  # the anchor follows along the surface (return mapping)
                    ax = cs[f, j, _AX] + shift * (-my)
                    ay = cs[f, j, _AY] + shift * mx
                    bx, by, nx, ny = shapes.project_normal(kind, sp[f], 0.0, 0.0, ax, ay)
                    # keep the normal spring length: move along the new normal
                    dn = (ax - bx) * nx + (ay - by) * ny
                    cs[f, j, _AX], cs[f, j, _AY] = bx + dn * nx, by + dn * ny
                    cs[f, j, _MX], cs[f, j, _MY] = nx, ny
            _, uc = _link_gap(kind, sp[f], q[f], hand[f], j, cfx, yc, g)
            if abs(uc - u) > ROLL_TOLERANCE:
                # the contact rolled along the link: new material point, same force
                fx, fy = forces[f, j, 2], forces[f, j, 3]
                cx_ = g[j, _JX] + uc * g[j, _COS]
                cy_ = g[j, _JY] + uc * g[j, _SIN]
                nx, ny = shapes.outward_normal(kind, sp[f], cfx, yc, cx_, cy_)
                cs[f, j, _U] = uc
                cs[f, j, _AX] = cx_ - fx / k_s - cfx
                cs[f, j, _AY] = cy_ - fy / k_s - yc
                cs[f, j, _MX], cs[f, j, _MY] = nx, ny
                changed = EV_ROLL
    return changed


@kernel
def _envelops(kind: int, sp: Array, q: Array, hand: Array, cs: Array, base: Array, xc: float,
              yc: float, geom: Array, ang: Array) -> bool:
    """Whether the active contacts envelop the object (Section 2.2.1; OPEN-QUESTIONS 5).

    Each contact's direction is from the object centre to the closest point of
    its link now; the object is enveloped when no angular gap between
    consecutive directions reaches 180 deg (then the contact normals
    positively span the plane and the object cannot translate).
    """
    active = 0
    for f in range(cs.shape[0]):
        for j in range(cs.shape[1]):
            if cs[f, j, _ACT] != 0.0:
                active += 1
    if active < 3:
        return False
    k = 0
    for f in range(cs.shape[0]):
        cfx = base[f, 1] * (xc - base[f, 0])
        for j in range(cs.shape[1]):
            if cs[f, j, _ACT] == 0.0:
                continue
            px, py, _ = _closest_point(kind, sp, q, hand, f, j, cfx, yc, geom)
            nx, ny = shapes.outward_normal(kind, sp[f], cfx, yc, px, py)
            # insertion into the sorted ang[:k] (``ang`` is a scratch row of 2 n)
            a = np.arctan2(ny, base[f, 1] * nx)
            i = k
            while i > 0 and ang[i - 1] > a:
                ang[i] = ang[i - 1]
                i -= 1
            ang[i] = a
            k += 1
    if k < 3:
        return False
    gap = 2.0 * np.pi - (ang[k - 1] - ang[0])
    for i in range(k - 1):
        gap = max(gap, ang[i + 1] - ang[i])
    return gap < np.pi - 1e-12


@inline_kernel
def _tip_loaded(cs: Array, hand: Array) -> bool:
    """Whether a fingertip (the end of a finger's last link) is in contact."""
    n = cs.shape[1]
    for f in range(cs.shape[0]):
        if cs[f, n - 1, _ACT] != 0.0 and cs[f, n - 1, _U] >= hand[f, n - 1, _LEN] - TIP_TOLERANCE:
            return True
    return False


@inline_kernel
def _friction_demand(cs: Array, forces: Array, mu: float) -> float:
    """Largest ``|F_T| / F_N`` of the active contacts pressing on the object, at most ``mu`` [-].

    A sliding contact has ``|F_T| = mu F_N``, so it counts ``mu``; so does a
    sticking one found outside its cone (a contact just made can push another
    past it; it slips at the next step, at the same progress). The grasp's
    path is the same for every friction above the largest value of this along
    it, and depends on the friction once it reaches ``mu`` (docs/model.md,
    "Friction demand").
    """
    d = 0.0
    for f in range(cs.shape[0]):
        for j in range(cs.shape[1]):
            fn = forces[f, j, 0]
            if cs[f, j, _ACT] != 0.0 and fn > FORCE_EPS:
                d = max(d, min(abs(forces[f, j, 1]) / fn, mu))
    return d


@inline_kernel
def _net_force(forces: Array, base: Array) -> tuple[float, float]:
    """Unbalanced force on the object, hand frame [k1/l]."""
    fx = 0.0
    fy = 0.0
    for f in range(forces.shape[0]):
        for j in range(forces.shape[1]):
            fx += base[f, 1] * forces[f, j, 2]
            fy += forces[f, j, 3]
    return fx, fy


@kernel
def _record(trace: Array, nt: int, phase: int, p: float, tau: Array, q: Array, forces: Array,
            base: Array, fx: float, fy: float, yc: float) -> int:
    """Append a row of :data:`TRACE_COLUMNS` (two fingers of ``n`` links)."""
    if nt >= trace.shape[0]:
        return nt
    row = trace[nt]
    row[0], row[1], row[2], row[3] = phase, p, tau[0], tau[1]
    n = q.shape[1]
    for f in range(2):
        for j in range(n):
            row[4 + f * n + j] = q[f, j]
            row[4 + 2 * n + 2 * (f * n + j)] = base[f, 1] * forces[f, j, 2]
            row[5 + 2 * n + 2 * (f * n + j)] = forces[f, j, 3]
    row[4 + 6 * n], row[5 + 6 * n], row[6 + 6 * n] = fx, fy, yc
    for f in range(2):
        for j in range(n):
            row[7 + 6 * n + 2 * (f * n + j)] = forces[f, j, 0]
            row[8 + 6 * n + 2 * (f * n + j)] = forces[f, j, 1]
    return nt + 1


@inline_kernel
def _copy(dst: Array, src: Array) -> None:
    """``dst[...] = src`` for arrays of the same shape (1 to 3 dimensions), without a temporary."""
    for i in np.ndindex(dst.shape):
        dst[i] = src[i]


@kernel
def _pack_state(buf: Array, p: float, p_prev: float, ds: float, s_start1: float, s_hold: float,
                q: Array, q_prev: Array, cs: Array, forces: Array) -> None:
    """Copy everything the next step of a phase depends on into ``buf`` (see :func:`_repeats`)."""
    buf[0], buf[1], buf[2], buf[3], buf[4] = p, p_prev, ds, s_start1, s_hold
    k = 5
    for f in range(q.shape[0]):
        for j in range(q.shape[1]):
            buf[k], buf[k + 1] = q[f, j], q_prev[f, j]
            k += 2
            for c in range(cs.shape[2]):
                buf[k] = cs[f, j, c]
                k += 1
            for c in range(forces.shape[2]):
                buf[k] = forces[f, j, c]
                k += 1


@kernel
def _repeats(now: Array, seen: Array) -> bool:
    """Whether the loop state ``now`` equals ``seen`` exactly (progress first, the cheap test)."""
    for i in range(now.shape[0]):
        if now[i] != seen[i]:
            return False
    return True


@inline_kernel
def _log(events: Array, ne: int, code: int, f: int, j: int, phase: int, p: float) -> int:
    if ne >= events.shape[0]:
        return ne
    events[ne, 0], events[ne, 1], events[ne, 2], events[ne, 3], events[ne, 4] = code, f, j, phase, p
    return ne + 1


@kernel
def _locate(ev: int, f: int, j: int, scenario: int, phase: int, lo: float, hi: float,
            va: float, vb: float, travel: float, yc0: float, s_start1: float, s_hold: float,
            xc: float, kind: int, sp: Array, hand: Array, base: Array, cs: Array, q_lo: Array,
            q_hi: Array, q_mid: Array, k_s: float, mu: float, tau: Array, forces: Array,
            w: Work) -> float:
    """Progress of an event between an accepted state (``lo``, value ``va > 0``) and a
    trial (``hi``, ``vb <= 0``), by the Illinois method; ``q_hi`` ends as the state there."""
    side = 0
    for _ in range(60):
        if hi - lo <= 1e-12 * (1.0 + abs(hi)):
            break
        mid = hi - vb * (hi - lo) / (vb - va) if vb != va else 0.5 * (lo + hi)
        if not lo < mid < hi:
            mid = 0.5 * (lo + hi)
        t = (mid - lo) / (hi - lo)
        for i in range(q_mid.shape[1]):
            q_mid[f, i] = q_lo[f, i] + t * (q_hi[f, i] - q_lo[f, i])
        _, ycm = _solve_state(scenario, phase, mid, travel, yc0, s_start1, s_hold, xc, hand, base,
                              cs, q_mid, k_s, mu, tau, forces, w, f)
        vm = _event_value(ev, f, j, kind, sp, q_mid, hand, cs, forces, base, xc, ycm, mu, w.geom)
        if vm <= 0.0:
            hi, vb = mid, vm
            for i in range(q_mid.shape[1]):
                q_hi[f, i] = q_mid[f, i]
            if side == -1:
                va *= 0.5
            side = -1
        else:
            lo, va = mid, vm
            if side == 1:
                vb *= 0.5
            side = 1
    return hi


@inline_kernel
def _link_speed(phase: int, f: int, j: int, q: Array, q_prev: Array, dp: float, hand: Array,
                touching: bool) -> float:
    """Bound on how fast [l per unit progress] a point of link ``j`` of finger ``f`` moves.

    No point of link ``j`` moves faster than the sum over its joints of the
    joint rate times the reach from that joint. A finger without contacts
    moves at its free rates (``ratio / k``, exact); a finger held by a contact
    at twice the rates of its last step (``dp`` long) plus a margin, which is
    exact for its free joints. In phase 0 the object moves at unit speed.
    """
    speed = 1.0 if phase == 0 else 0.0
    for i in range(j + 1):
        reach = 0.0
        for m in range(i, j + 1):
            reach += hand[f, m, _LEN]
        free = abs(hand[f, i, _RATIO] / hand[f, i, _STIFF]) if phase == 1 else TRAVEL_SPEED
        rate = free
        if touching and dp > 0.0:
            rate = min(free, 2.0 * abs(q[f, i] - q_prev[f, i]) / dp + 0.02 * free)
        speed += rate * reach
    return speed


@kernel
def _certified_step(scenario: int, phase: int, p: float, limit: float, travel: float,
                    yc0: float, s_start1: float, s_hold: float, kind: int, sp: Array, q: Array,
                    q_prev: Array, dp: float, hand: Array, cs: Array, base: Array, xc: float,
                    yc: float, reach_step: float, tau: Array, q_free: Array,
                    geom: Array) -> float:
    """Progress step (at most ``limit``) over which no link that is not touching crosses the object unseen.

    A clearance ``g`` cannot close in a step ``g / speed`` (:func:`_link_speed`).
    A finger without contacts moves in closed form, so its certified steps
    are marched ahead here without solving the other finger, up to where it
    comes within ``reach_step`` [l] of the object. Near the object a step
    still lets a link move ``reach_step``: a penetration that deep is seen at
    the step's end and located by root finding (only a graze shallower than
    that can be missed).
    """
    n = q.shape[1]
    step = limit
    for f in range(2):
        touching = False
        for j in range(n):
            if cs[f, j, _ACT] != 0.0:
                touching = True
        cfx = base[f, 1] * (xc - base[f, 0])
        if touching or phase == 0:
            for j in range(n):
                if cs[f, j, _ACT] != 0.0:
                    continue
                speed = _link_speed(phase, f, j, q, q_prev, dp, hand, touching)
                g, _ = _link_gap(kind, sp[f], q[f], hand[f], j, cfx, yc, geom[f])
                step = min(step, max(g, reach_step) / speed)
            continue
        # a free finger: march its certified steps ahead in closed form
        ahead = 0.0
        for i in range(n):
            q_free[i] = q[f, i]
        while ahead < step:
            least = np.inf
            for j in range(n):
                speed = _link_speed(phase, f, j, q, q_prev, dp, hand, False)
                if speed <= 0.0:
                    continue
                g, _ = _link_gap(kind, sp[f], q_free, hand[f], j, cfx, yc, geom[f])
                least = min(least, max(g, 0.0) / speed)
            if least * 4.0 * n <= reach_step or not np.isfinite(least):
                ahead = max(ahead, reach_step / max(_link_speed(phase, f, n - 1, q, q_prev, dp,
                                                                hand, False), 1e-300))
                break
            ahead += least
            _schedule(scenario, phase, p + ahead, travel, yc0, s_start1, s_hold, tau)
            for i in range(n):
                q_free[i] = hand[f, i, _REST] + tau[f] * hand[f, i, _RATIO] / hand[f, i, _STIFF]
        step = min(step, ahead)
    return step


class Scratch(NamedTuple):
    """Every array :func:`follow_grasp` works in (``n`` links per finger); made once per batch."""

    work: Work
    q: Array  #: (2, n) joint angles of the accepted state [rad]
    q_prev: Array  #: (2, n) of the state before it
    q_try: Array  #: (2, n) of the trial step
    q_hi: Array  #: (2, n) event location: the state past the event
    q_mid: Array  #: (2, n) event location: the trial
    q_best: Array  #: (2, n) the earliest event's state
    q_free: Array  #: (n,) a free finger marched ahead in closed form
    cs: Array  #: (2, n, 7) contact states
    forces: Array  #: (2, n, 4) contact forces of the last solve
    forces_acc: Array  #: (2, n, 4) of the accepted state
    tau: Array  #: (2,) proximal torques
    found: NDArray[np.int64]  #: (4 n + 8, 3) events found in a step
    now: Array  #: (5 + 26 n,) the loop state (:func:`_pack_state`)
    seen: Array  #: (5 + 26 n,) the reference state of the cycle detection
    ang: Array  #: (2 n,) contact directions (:func:`_envelops`)


@numba.njit(cache=True)
def scratch(n: int) -> Scratch:
    """The arrays of :class:`Scratch` for a hand of ``n`` links per finger."""
    return Scratch(_work(n), np.empty((2, n)), np.empty((2, n)), np.empty((2, n)),
                   np.empty((2, n)), np.empty((2, n)), np.empty((2, n)), np.empty(n),
                   np.zeros((2, n, 7)), np.zeros((2, n, 4)), np.zeros((2, n, 4)), np.zeros(2),
                   np.empty((4 * n + 8, 3), dtype=np.int64), np.empty(5 + 26 * n),
                   np.empty(5 + 26 * n), np.empty(2 * n))


@numba.njit(cache=True)
def grasp_kernel(scenario: int, kind: int, sp: Array, xc: float, yc0: float, travel: float,
                 hand: Array, base: Array, k_s: float, mu: float, force_limit: float,
                 t_end: float, record: bool, trace: Array, events: Array,
                 max_step: float = MAX_STEP_FRACTION,
                 ) -> tuple[int, float, float, int, int, int, float, float, float, float]:
    """:func:`follow_grasp` in arrays of its own (a batch makes one :func:`scratch` for all)."""
    return follow_grasp(scratch(hand.shape[1]), scenario, kind, sp, xc, yc0, travel, hand, base,
                        k_s, mu, force_limit, t_end, record, trace, events, max_step)


@kernel
def follow_grasp(sc: Scratch, scenario: int, kind: int, sp: Array, xc: float, yc0: float,
                 travel: float, hand: Array, base: Array, k_s: float, mu: float,
                 force_limit: float, t_end: float, record: bool, trace: Array, events: Array,
                 max_step: float = MAX_STEP_FRACTION,
                 ) -> tuple[int, float, float, int, int, int, float, float, float, float]:
    """Follow one grasp from first contact to envelopment or failure, in ``sc``.

    Parameters
    ----------
    sc : the scratch arrays (:func:`scratch`), reused from grasp to grasp.
    scenario : code of :data:`SCENARIO_CODES`.
    kind, sp : object shape (:mod:`underact.core.shapes`) and its parameters [l],
        one row per finger frame (row 1 mirrored in x, :func:`shapes.mirrored`).
    xc, yc0 : object position [l], hand frame, where the approaching hand
        first touched it.
    travel : forward travel after first contact (scenario 1a) [l].
    hand : (2, n, 4) per finger and link: length [l], rest angle [rad]
        (relative), joint stiffness [k1], torque per unit actuator torque [-].
    base : (2, 2) per finger: base x [l] and the finger-frame mirror sign.
    k_s, mu, force_limit : skin stiffness [k1/l^2], friction [-], limit [k1/l].
    t_end : proximal torque at which actuation ends [k1] (:func:`actuation_end`).
    record, trace, events : when ``record``, fill ``trace`` (rows of
        :data:`TRACE_COLUMNS`) and ``events`` (code, finger, link, phase, progress).
    max_step : largest step as a fraction of a phase (:data:`MAX_STEP_FRACTION`;
        smaller for a finer trace).

    Returns
    -------
    (outcome, max_force, end_progress, trace rows, event rows, final contact
    mask (bit ``n f + j``), progress of link 3's first contact, of the first
    distal contact, the first contact's distance from its joint, and the
    friction demand: the largest :func:`_friction_demand` of the accepted
    states up to the end).
    """
    n = hand.shape[1]
    w, q, q_prev, q_try, q_hi = sc.work, sc.q, sc.q_prev, sc.q_try, sc.q_hi
    q_mid, q_best, q_free, cs, forces = sc.q_mid, sc.q_best, sc.q_free, sc.cs, sc.forces
    forces_acc, tau, found, now, seen, ang = sc.forces_acc, sc.tau, sc.found, sc.now, sc.seen, sc.ang
    cs[:] = 0.0
    forces[:] = 0.0
    forces_acc[:] = 0.0
    tau[:] = 0.0
    w.geom[:] = np.nan  # the geometry cache is of the last grasp's hand and object
    reach_step = 0.25 * min(shapes.inner_size(kind, sp[0]), 0.2)
    for f in range(2):
        for i in range(n):
            q[f, i] = hand[f, i, _REST]
    nt = 0
    ne = 0
    s_start1 = np.inf if scenario >= 2 else 0.0
    s_hold = np.inf
    s_link3 = np.nan
    s_distal = np.nan
    lever = np.nan
    max_force = 0.0
    demand = 0.0
    outcome = -1
    p_end = 0.0
    # First contact: every link the object touches where the approach stopped
    # (a knuckle contact counts once, on the proximal link).
    for f in range(2):
        cfx = base[f, 1] * (xc - base[f, 0])
        for j in range(n):
            g, u = _link_gap(kind, sp[f], q[f], hand[f], j, cfx, yc0, w.geom[f])
            if g <= 1e-9 and not (j > 0 and u <= TIP_TOLERANCE and cs[f, j - 1, _ACT] != 0.0):
                _make_contact(f, j, kind, sp, q, hand, cs, base, xc, yc0, mu, w.geom)
                if record:
                    ne = _log(events, ne, EV_MAKE, f, j, 0, 0.0)
                if np.isnan(lever):
                    lever = cs[f, j, _U]
                if f == 1 and j == 0:
                    s_link3 = 0.0
                if j > 0 and np.isnan(s_distal):
                    s_distal = 0.0
                if f == 1 and scenario >= 2:
                    s_start1 = 0.0
    if record:
        ne = _log(events, ne, EV_START, -1, -1, 0, 0.0)
    if _tip_loaded(cs, hand) and not _envelops(kind, sp, q, hand, cs, base, xc, yc0, w.geom,
                                               ang):
        outcome = Outcome.TIP_CONTACT
        if record:  # the path is the rest shape where the approach stopped
            # int64s, not literals (here 0 and 1), as in the other calls: Numba would
            # compile another version of a kernel called with literal integers
            nt = _record(trace, np.int64(nt), np.int64(1), 0.0, tau, q, forces, base, 0.0, 0.0, yc0)
            ne = _log(events, ne, EV_TIP, -1, -1, 1, 0.0)
    for phase in range(0 if travel > 0.0 else 1, 2):
        if outcome >= 0:
            break
        span = travel if phase == 0 else t_end
        ds_max = span * max_step
        ds_min = span * MIN_STEP_FRACTION
        ds = ds_max
        p = 0.0
        ok, yc = _solve_state(scenario, phase, p, travel, yc0, s_start1, s_hold, xc, hand, base,
                              cs, q, k_s, mu, tau, forces, w)
        _copy(forces_acc, forces)
        demand = max(demand, _friction_demand(cs, forces, mu))
        fx, fy = _net_force(forces, base)
        max_force = max(max_force, np.hypot(fx, fy))
        if record:
            nt = _record(trace, nt, phase, p, tau, q, forces, base, fx, fy, yc)
        _copy(q_prev, q)
        p_prev = p
        steps = 0
        lap = power = 0  # steps since the reference state of the cycle detection; 0: none
        while True:
            p_stop = span
            if phase == 1 and scenario >= 2 and np.isfinite(s_start1):
                p_stop += s_start1
            if p >= p_stop * (1.0 - 1e-14):
                break
            steps += 1
            if steps > MAX_STEPS:
                outcome = Outcome.NOT_CONVERGED
                break
            step = max(_certified_step(scenario, phase, p, ds, travel, yc0, s_start1, s_hold,
                                       kind, sp, q, q_prev, p - p_prev, hand, cs, base, xc, yc,
                                       reach_step, tau, q_free, w.geom), min(ds, ds_min))
            p_try = min(p + step, p_stop)
            # predictor: extrapolate the joint angles linearly in p
            slope = (p_try - p) / (p - p_prev) if p > p_prev else 0.0
            for f in range(2):
                for i in range(n):
                    q_try[f, i] = q[f, i] + slope * (q[f, i] - q_prev[f, i])
            ok, yc_try = _solve_state(scenario, phase, p_try, travel, yc0, s_start1, s_hold, xc,
                                      hand, base, cs, q_try, k_s, mu, tau, forces, w)
            if not ok:
                _copy(q_try, q)
                ok, yc_try = _solve_state(scenario, phase, p_try, travel, yc0, s_start1, s_hold,
                                          xc, hand, base, cs, q_try, k_s, mu, tau, forces, w)
            if not ok:
                if p_try - p <= ds_min * 1e-3:
                    outcome = Outcome.NOT_CONVERGED
                    if record:
                        ne = _log(events, ne, EV_NOT_CONVERGED, -1, -1, phase, p_try)
                    break
                ds = 0.25 * (p_try - p)
                continue
            nfound = _detect(phase, kind, sp, q_try, hand, cs, forces, base, xc, yc_try, mu,
                             w.geom, found)
            event = -1
            ev_f = np.int64(-1)  # an int64 as the finger it becomes (see _record above)
            ev_j = np.int64(-1)
            if nfound > 0:
                # the earliest of the events found, each located by root finding
                best = p_try
                _copy(q_best, q_try)
                for e in range(nfound):
                    ev, f, j = found[e, 0], found[e, 1], found[e, 2]
                    va = _event_value(ev, f, j, kind, sp, q, hand, cs, forces_acc, base, xc, yc,
                                      mu, w.geom)
                    if va <= 0.0:
                        hi = p
                        _copy(q_hi, q)
                    else:
                        _copy(q_hi, q_try)
                        _, yc_hi = _solve_state(scenario, phase, p_try, travel, yc0, s_start1,
                                                s_hold, xc, hand, base, cs, q_hi, k_s, mu, tau,
                                                forces, w, f)
                        vb = _event_value(ev, f, j, kind, sp, q_hi, hand, cs, forces, base, xc,
                                          yc_hi, mu, w.geom)
                        hi = _locate(ev, f, j, scenario, phase, p, p_try, va, vb, travel, yc0,
                                     s_start1, s_hold, xc, kind, sp, hand, base, cs, q, q_hi,
                                     q_mid, k_s, mu, tau, forces, w)
                    if event < 0 or hi < best:
                        best = hi
                        _copy(q_best, q_hi)
                        event, ev_f, ev_j = ev, f, j
                p_try = best
                _copy(q_try, q_best)
                ok, yc_try = _solve_state(scenario, phase, p_try, travel, yc0, s_start1, s_hold,
                                          xc, hand, base, cs, q_try, k_s, mu, tau, forces, w)
            # accept the state at p_try
            _copy(q_prev, q)
            p_prev = p
            _copy(q, q_try)
            p = p_try
            yc = yc_try
            fx, fy = _net_force(forces, base)
            max_force = max(max_force, np.hypot(fx, fy))
            if record:
                nt = _record(trace, nt, phase, p, tau, q, forces, base, fx, fy, yc)
            if event == EV_MAKE:
                _make_contact(ev_f, ev_j, kind, sp, q, hand, cs, base, xc, yc, mu, w.geom)
                if ev_f == 1 and ev_j == 0 and np.isnan(s_link3):
                    s_link3 = p
                if ev_j > 0 and np.isnan(s_distal):
                    s_distal = p
                if scenario >= 2 and ev_f == 1 and not np.isfinite(s_start1):
                    s_start1 = p if phase == 1 else 0.0
                    if record:
                        ne = _log(events, ne, EV_ACTUATE, 0, -1, phase, p)
                if scenario == 3 and ev_f == 1 and not np.isfinite(s_hold):
                    both = True
                    for i in range(n):
                        if cs[1, i, _ACT] == 0.0:
                            both = False
                    if both:
                        s_hold = p
                        if record:
                            ne = _log(events, ne, EV_HOLD, 1, -1, phase, p)
            elif event == EV_RELEASE:
                cs[ev_f, ev_j, _ACT] = 0.0
            elif event == EV_SLIP:
                cs[ev_f, ev_j, _SLIP] = 1.0 if forces[ev_f, ev_j, 1] > 0.0 else -1.0
            elif event == EV_FOLD:
                outcome = Outcome.FOLD
            elif event == EV_BASE:
                outcome = Outcome.BASE_CONTACT
            if record and event >= 0:
                ne = _log(events, ne, event, ev_f, ev_j, phase, p)
            if outcome >= 0:
                break
            relaxed = _relax_contacts(kind, sp, q, hand, cs, forces, base, xc, yc, k_s, mu,
                                      w.geom)
            if record and relaxed > 0:
                ne = _log(events, ne, relaxed, -1, -1, phase, p)
            if relaxed > 0 or event >= 0:
                ok, yc = _solve_state(scenario, phase, p, travel, yc0, s_start1, s_hold, xc, hand,
                                      base, cs, q, k_s, mu, tau, forces, w)
            _copy(forces_acc, forces)
            demand = max(demand, _friction_demand(cs, forces, mu))
            if _envelops(kind, sp, q, hand, cs, base, xc, yc, w.geom, ang):
                outcome = Outcome.SUCCESS
                if record:
                    ne = _log(events, ne, EV_ENVELOPED, -1, -1, phase, p)
                break
            if _tip_loaded(cs, hand):
                outcome = Outcome.TIP_CONTACT
                if record:
                    ne = _log(events, ne, EV_TIP, -1, -1, phase, p)
                break
            ds = min(ds * 2.0, ds_max) if event < 0 else ds_max * 0.5
            # A loop state that recurs exactly repeats its steps for ever (a cycle of
            # make, slip, roll and release at one progress): not converged, said at
            # once rather than after MAX_STEPS (Brent's cycle detection; the force
            # maximum over the cycle is already taken). The progress never falls, so
            # a cycle is a run of steps that do not advance: only those are compared.
            if p != p_prev:
                lap = power = 0
                continue
            _pack_state(now, p, p_prev, ds, s_start1, s_hold, q, q_prev, cs, forces_acc)
            if power > 0 and _repeats(now, seen):
                outcome = Outcome.NOT_CONVERGED
                if record:
                    ne = _log(events, ne, EV_NOT_CONVERGED, -1, -1, phase, p)
                break
            if lap == power:
                _copy(seen, now)
                power = max(2 * power, 1)
                lap = 0
            lap += 1
        p_end = p
    if outcome < 0:
        outcome = Outcome.NO_ENVELOPE
        if record:
            ne = _log(events, ne, EV_END, -1, -1, 1, p_end)
    if outcome == Outcome.SUCCESS and max_force > force_limit:
        outcome = Outcome.FORCE_LIMIT
    mask = 0
    for f in range(2):
        for j in range(n):
            if cs[f, j, _ACT] != 0.0:
                mask |= 1 << (f * n + j)
    return outcome, max_force, p_end, nt, ne, mask, s_link3, s_distal, lever, demand


# --------------------------------------------------------------------------- batches


def paper_hand(rest1: float, rest2: float, stiffness_ratio: float, torque_ratio: float) -> tuple[Array, Array]:
    """Hand arrays of :func:`grasp_kernel` for the paper's symmetric two-link hand.

    Both fingers on one base joint at the origin (OPEN-QUESTIONS 2), unit
    links, ``k1 = 1``, ``k2 = k_r``; the actuator torque ``tau`` drives the
    proximal joint with ``tau`` and the distal with ``tau_r tau = rho k_r tau``.
    """
    hand = np.empty((2, LINKS, 4))
    _paper_hand_into(hand, float(rest1), float(rest2), float(stiffness_ratio), float(torque_ratio))
    return hand, PAPER_BASE.copy()


#: Both fingers' base joint at the origin; finger 2 mirrored into its frame.
PAPER_BASE = np.array([[0.0, 1.0], [0.0, -1.0]])


@numba.njit(cache=True)
def _paper_hand_into(hand: Array, rest1: float, rest2: float, k_r: float, rho: float) -> None:
    for f in range(2):
        hand[f, 0, _LEN] = 1.0
        hand[f, 1, _LEN] = 1.0
        hand[f, 0, _REST] = rest1
        hand[f, 1, _REST] = rest2
        hand[f, 0, _STIFF] = 1.0
        hand[f, 1, _STIFF] = k_r
        hand[f, 0, _RATIO] = 1.0
        hand[f, 1, _RATIO] = rho * k_r


@numba.njit(cache=True)
def _batch(scenario: int, r: Array, xc: Array, yc: Array, travel: Array, rho: Array, k_r: Array,
           k_s: Array, mu: Array, phi1: Array, phi2: Array, limit: Array, t_end: Array,
           live: NDArray[np.bool_], out: Array, mask: NDArray[np.int64]) -> None:
    """Run :func:`grasp_kernel` over flat arrays; ``out`` columns: outcome, force, end, t3,
    td, a, friction demand."""
    hand = np.empty((2, LINKS, 4))
    base = PAPER_BASE
    sp = np.empty((2, 1))
    trace = np.empty((1, len(TRACE_COLUMNS)))
    events = np.empty((1, 5))
    sc = scratch(LINKS)
    for i in range(r.shape[0]):
        if not live[i]:
            continue
        _paper_hand_into(hand, phi1[i], phi2[i], k_r[i], rho[i])
        sp[0, 0] = sp[1, 0] = r[i]
        res = follow_grasp(sc, scenario, shapes.CIRCLE, sp, xc[i], yc[i], travel[i], hand, base,
                           k_s[i], mu[i], limit[i], t_end[i], False, trace, events,
                           MAX_STEP_FRACTION)
        out[i, 0], out[i, 1], out[i, 2] = res[0], res[1], res[2]
        out[i, 3], out[i, 4], out[i, 5], out[i, 6] = res[6], res[7], res[8], res[9]
        mask[i] = res[5]


@dataclass(frozen=True)
class EngineTrace:
    """One grasp followed by the engine, with its full path.

    ``rows``: the accepted states, columns :data:`TRACE_COLUMNS`, hand frame
    with the object at ``x_c >= 0`` (mirror ``x`` for a negative offset);
    ``events``: rows (code of :data:`EVENT_NAMES`, finger 0/1, link 0/1,
    phase, progress). Phase 0 is scenario 1a's travel, phase 1 actuation.
    """

    outcome: int
    max_force: float
    first_contact: int
    x_c: float  #: |x_c| [l]
    y_c: float  #: object height where the approach stopped [l]
    rows: Array
    events: Array
    final_contacts: tuple[int, ...]
    friction_demand: float = float("nan")  #: as :attr:`EngineBatch.friction_demand`


def trace_grasp(scenario: str, r: float, x_c: float, torque_ratio: float, *,
                rest1: float = REST1, rest2: float = REST2, stiffness_ratio: float = 1.0,
                skin_stiffness: float = 1000.0, friction: float = 2.0, force_limit: float = 1.0,
                travel: float = 0.0, contact_law: str = "skin") -> EngineTrace:
    """Follow one grasp and keep its path (parameters as :func:`grasp_batch`).

    The steps are those of a batch, so the result is the batch's exactly:
    the path of a grasp with friction depends on its steps (slip and rolling
    are applied at accepted states), and a finer trace would be another
    answer, not a finer picture of the same one.
    """
    check_option("scenario", scenario)
    xc = abs(float(x_c))
    travel = float(travel) if scenario == "1a" else 0.0
    first, y0 = geo.first_contact(xc, r, rest1, rest2)
    if int(first) == geo.FIRST_NONE:
        return EngineTrace(int(Outcome.MISS), float("nan"), int(first), xc, float("nan"),
                           np.empty((0, len(TRACE_COLUMNS))), np.empty((0, 5)), ())
    hand, base = paper_hand(rest1, rest2, stiffness_ratio, torque_ratio)
    trace = np.empty((MAX_TRACE, len(TRACE_COLUMNS)))
    events = np.empty((MAX_EVENTS, 5))
    t_end = float(actuation_end(rest2, torque_ratio))
    mu = law_friction(contact_law, float(friction))
    args = (SCENARIO_CODES[scenario], shapes.CIRCLE, np.full((2, 1), float(r)), xc, float(y0), travel,
            hand, base, float(skin_stiffness), mu, float(force_limit), t_end)
    out = grasp_kernel(*args, True, trace, events)
    return EngineTrace(int(out[0]), float(out[1]), int(first), xc, float(y0),
                       trace[:out[3]].copy(), events[:out[4]].copy(), contact_links(out[5]),
                       float(out[9]))


def grasp_batch(scenario: str, r: ArrayLike, x_c: ArrayLike, torque_ratio: ArrayLike, *,
                rest1: ArrayLike = REST1, rest2: ArrayLike = REST2, stiffness_ratio: ArrayLike = 1.0,
                skin_stiffness: ArrayLike = 1000.0, friction: ArrayLike = 2.0,
                force_limit: ArrayLike = 1.0, travel: ArrayLike = 0.0,
                contact_law: str = "skin") -> EngineBatch:
    """Outcome and maximum unbalanced force of a batch of grasps under the contact engine.

    Parameters as :func:`underact.core.analytic.chain.plan` (lengths [l],
    angles [rad]), plus ``contact_law`` (:data:`~underact.core.options.CONTACT_LAWS`;
    ``creep`` ignores ``friction``). The object first touches the hand where the
    chain's approach puts it (:func:`underact.core.geometry.first_contact`); unlike
    the chain, every first contact is followed, not only a proximal one.
    """
    check_option("scenario", scenario)
    friction = law_friction(contact_law, friction)
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (
        r, x_c, torque_ratio, stiffness_ratio, skin_stiffness, friction, rest1, rest2,
        force_limit, travel)))
    shape = arrays[0].shape
    # copies: a broadcast view is read-only (and NumPy warns when Numba asks)
    r_, x_, rho, k_r, k_s, mu, phi1, phi2, limit, trav = (np.array(a).ravel() for a in arrays)
    xc = np.abs(x_)
    if scenario != "1a":
        trav = np.zeros_like(trav)
    first, y0 = geo.first_contact(xc, r_, phi1, phi2)
    live = first != geo.FIRST_NONE
    out = np.full((r_.size, 7), np.nan)
    out[:, 0] = Outcome.MISS
    mask = np.zeros(r_.size, dtype=np.int64)
    t_end = actuation_end(phi2, rho)
    _batch(SCENARIO_CODES[scenario], r_, xc, np.where(live, y0, 0.0), trav, rho, k_r, k_s, mu,
           phi1, phi2, limit, t_end, live, out, mask)
    not_simulated = ~live
    out[not_simulated, 1] = np.nan
    return EngineBatch(
        outcome=out[:, 0].astype(np.int8).reshape(shape), max_force=out[:, 1].reshape(shape),
        first_contact=first.reshape(shape), link3_torque=out[:, 3].reshape(shape),
        distal_torque=out[:, 4].reshape(shape), end_progress=out[:, 2].reshape(shape),
        lever_arm=out[:, 5].reshape(shape), final_contacts=mask.astype(np.int8).reshape(shape),
        friction_demand=out[:, 6].reshape(shape))
