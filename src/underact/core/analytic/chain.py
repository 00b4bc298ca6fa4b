"""Quasi-static event chains of the grasp scenarios, Section 2.2, on arrays.

A grasp is described by a *progress* variable ``s`` [k1]: the torque of the
actuator that drives the finger touched second (finger 2's proximal torque
``tau3/k1``). Each scenario is a schedule mapping ``s`` to both proximal
torques; the distal torques follow from the torque ratio,
``tau2 = tau_r tau1`` with ``tau_r = (tau_r/k_r) k_r``. With ``k1 = 1`` a torque
in [k1] equals the free spring deflection it produces in [rad].

* ``"1"``  one actuator: ``tau1 = tau3 = s`` (Section 2.2.1).
* ``"1a"`` as 1 after a forward travel ``y`` [l] past first contact (Section 2.2.2).
* ``"2"``  one actuator per finger: finger 2 alone until link 3 touches
  (``s = t3``), then both proximal torques rise at an equal rate,
  ``tau1 = s - t3`` (Section 2.2.3). Ends at link 4 contact if links 1, 3, 4
  envelop the object, otherwise at link 2 contact with finger 2 in two-link
  contact (Section 2.1.2).
* ``"2b"`` the alternative two-actuator sequence of Section 2.2.3: as 2 until
  link 4 touches, then finger 2's torque is held and finger 1 alone is
  actuated until link 2 touches.

Every function broadcasts over any batch shape. Outcome codes are
:class:`~underact.core.outcomes.Outcome` values.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...parameters import dollar_howe_2011 as dh
from .. import geometry as geo
from ..options import check_option
from ..outcomes import NOT_SIMULATED, Outcome, is_enveloped
from . import fused
from .closing import closing_contact
from .skin import skin_single, two_link_contact

Array = NDArray[np.float64]


#: Default rest angles phi1, phi2 [rad]: the paper's (Section 2.3).
REST1, REST2 = (float(a) for a in np.radians(dh.REST_ANGLES_DEG))


@dataclass(frozen=True)
class GraspPlan:
    """Geometry and event torques of a batch of grasps, before forces.

    All fields are arrays of the batch shape. Lengths in [l], angles in
    [rad], torques/progress in [k1].
    """

    scenario: str
    side_contact: str
    distal_force: str
    r: Array
    x_c: Array  #: |x_c|; the mirror side is kept in ``side``
    side: Array  #: +1 for x_c >= 0, -1 for x_c < 0
    rho: Array  #: tau_r / k_r
    k_r: Array
    k_s: Array
    mu: Array
    phi1: Array
    phi2: Array
    force_limit: Array
    travel: Array
    first: NDArray[np.int8]  #: first-contact feature, ``geometry.FIRST_*``
    y_c: Array  #: object-centre height at the start of actuation
    psi_t1: Array  #: link 1 angle while touching (after travel)
    psi_t3: Array  #: link 3 angle when touching
    a: Array  #: proximal contact distance a1 = a3
    psi_dc: Array  #: relative distal angle at distal contact (psi2cont = psi4cont)
    tc1: Array  #: finger-1 torque at which link 1 presses (<= 0: preloaded by travel)
    tc3: Array  #: finger-2 torque at which link 3 touches (t3)
    td: Array  #: proximal torque at which a distal link touches
    t4: Array  #: finger-2 torque from which link 4 bears load (td; later if wrapped)
    s_end: Array  #: progress at which the grasp sequence ends
    outcome: NDArray[np.int8]  #: outcome from geometry alone (forces may change it)
    three_contact: NDArray[np.bool_]  #: scenario 2 ended enveloped by links 1, 3, 4

    def take(self, index: NDArray[np.bool_]) -> GraspPlan:
        """The sub-plan of the points selected by a boolean mask."""
        values: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            values[f.name] = v if isinstance(v, str) else v[index]
        return GraspPlan(**values)

    def broadcast_to(self, shape: tuple[int, ...], trailing: int = 0) -> GraspPlan:
        """The plan with each field given ``trailing`` new last axes, broadcast to ``shape``."""
        values: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, str):
                v = np.broadcast_to(v[(...,) + (None,) * trailing], shape)
            values[f.name] = v
        return GraspPlan(**values)


def _broadcast(*values: ArrayLike) -> list[Array]:
    return [np.array(v, dtype=float) for v in np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in values))]


def _check_options(scenario: str, side_contact: str, distal_force: str) -> None:
    for name, value in (("scenario", scenario), ("side_contact", side_contact),
                        ("distal_force", distal_force)):
        check_option(name, value)


def plan(
    scenario: str,
    r: ArrayLike,
    x_c: ArrayLike,
    torque_ratio: ArrayLike,
    *,
    rest1: ArrayLike = REST1,
    rest2: ArrayLike = REST2,
    stiffness_ratio: ArrayLike = dh.STIFFNESS_RATIO,
    skin_stiffness: ArrayLike = dh.SKIN_STIFFNESS,
    friction: ArrayLike = dh.FRICTION,
    force_limit: ArrayLike = dh.FORCE_LIMIT,
    travel: ArrayLike = 0.0,
    side_contact: str = "fail",
    distal_force: str = "derived",
) -> GraspPlan:
    """Contact geometry and event torques of a batch of grasps.

    Parameters
    ----------
    scenario : {"1", "1a", "2", "2b"}
    r : object radius [l]
    x_c : object offset from the centerline [l]; the sign picks the finger
        touched first, results are mirror-symmetric.
    torque_ratio : ``tau_r/k_r`` [-], the paper's "torque ratio".
    rest1, rest2 : rest angles phi1 (proximal, from the palm line) and phi2
        (distal, relative to link 1) [rad].
    stiffness_ratio : ``k_r = k2/k1`` [-]; matters only with two links in contact.
    skin_stiffness : ``k_s`` [k1/l**2].
    friction : ``mu`` [-], static = kinetic.
    force_limit : limit on ``F_Ru l/k1`` [-].
    travel : forward travel ``y`` after first contact [l], scenario 1a only.
    side_contact : "fail" (default): link 4 touching the object along its
        length before link 3 touches ends the grasp (``side_contact``).
        "wrap": the finger is assumed to roll into its two-contact shape
        without loading the object, and the sequence goes on from link-3
        contact (an optimistic bound; tip contact and folding still fail).
    distal_force : "derived" (default): the distal normal force follows the
        net joint torque, ``a2 F_N2 = tau2 - k2 (psi2 - phi2)``, from
        ``tau = J^T F``. "paper": the printed ``F_N2 = tau2/a2`` and joint-1
        balance without the ``a2 F_N2`` moment (Section 2.1.2).
    """
    _check_options(scenario, side_contact, distal_force)
    r, x_c, rho, k_r, k_s, mu, phi1, phi2, limit, travel = _broadcast(
        r, x_c, torque_ratio, stiffness_ratio, skin_stiffness, friction, rest1, rest2,
        force_limit, travel,
    )
    side = np.where(x_c < 0, -1.0, 1.0)
    xc = np.abs(x_c)
    if scenario != "1a":
        travel = np.zeros_like(travel)
    outcome = np.full(r.shape, Outcome.SUCCESS, dtype=np.int8)

    first, y0 = geo.first_contact(xc, r, phi1, phi2)
    outcome[first == geo.FIRST_NONE] = Outcome.MISS
    outcome[(first != geo.FIRST_NONE) & (first != geo.FIRST_PROXIMAL)] = Outcome.DISTAL_FIRST_CONTACT
    alive = outcome == Outcome.SUCCESS

    # Forward travel (scenario 1a): the object centre moves down by y relative
    # to the hand; each proximal link it touches is pushed open, staying tangent.
    y_c = np.where(alive, y0 - travel, np.where(np.isfinite(y0), y0, 2.0 + r))
    base = alive & (np.hypot(xc, y_c) <= r * (1 + 1e-12))
    y_safe = np.where(alive & ~base, y_c, 1.0 + r)
    psi_t1, a = geo.tangent_angle(xc, y_safe, r)
    psi_t3, _ = geo.tangent_angle(-xc, y_safe, r)
    base |= alive & ((psi_t1 <= 0) | (np.minimum(psi_t3, phi1) <= 0))
    outcome[base] = Outcome.BASE_CONTACT
    alive &= ~base
    # Without travel link 1 rests exactly at phi1 (avoid round-off in tc1).
    psi_t1 = np.where(travel > 0, psi_t1, phi1)
    a = np.where(alive, a, 0.5)

    psi_dc = geo.distal_contact_angle(a, r)
    tc1 = psi_t1 - phi1
    tc3 = psi_t3 - phi1
    td = (psi_dc - phi2) / rho

    # Finger 2 closes freely until link 3 touches; link 4 may reach first.
    t_hit = np.full(r.shape, np.inf)
    at_tip = np.zeros(r.shape, dtype=bool)
    closing = alive & (tc3 > 0)
    if np.any(closing):
        t_hit[closing], at_tip[closing] = closing_contact(
            xc[closing], y_c[closing], r[closing], phi1[closing], phi2[closing],
            rho[closing], tc3[closing])
    t_fold = (np.pi - phi2) / rho
    folded = alive & (t_fold < np.minimum(t_hit, tc3))
    # If link 4 is past its contact angle when link 3 touches (td < t3) and has
    # not folded, it lies inside the object then, so it met it earlier: this
    # backs up the search at its resolution limit (contact time taken as td).
    early = alive & ~folded & (np.isfinite(t_hit) | (td < tc3))
    t_contact = np.where(np.isfinite(t_hit), t_hit, np.maximum(td, 0.0))
    if side_contact == "wrap":
        early &= at_tip
    outcome[early & at_tip] = Outcome.TIP_CONTACT
    outcome[early & ~at_tip] = Outcome.SIDE_CONTACT
    outcome[folded] = Outcome.FOLD
    # A failed grasp is followed to its failing event (finger 1 may meanwhile
    # have both links on the object, if link 2 touched first).
    t_fail = np.where(early, t_contact, np.where(folded, t_fold, np.inf))
    alive &= ~(early | folded)

    t3 = np.maximum(tc3, 0.0)  # finger 2's torque at link 3 contact
    t4 = np.maximum(td, t3)  # link 4 bears load once link 3 has touched
    three = np.zeros(r.shape, dtype=bool)
    if scenario in ("1", "1a"):
        s_end = t4
    else:
        # Scenario 2 and 2b: link 4 touches at s = t4, link 2 at s = t3 + td.
        s_end = t3 + td
        if scenario == "2":
            gap3 = geo.max_angular_gap(_contact_directions(psi_t1, psi_t3, psi_dc, links=3))
            three = alive & (gap3 < np.pi)
            s_end = np.where(three, t4, s_end)
    gap = geo.max_angular_gap(_contact_directions(psi_t1, psi_t3, psi_dc, links=4))
    outcome[alive & ~three & (gap >= np.pi)] = Outcome.NO_ENVELOPE
    s_end = np.where(np.isfinite(t_fail), t_fail, s_end)
    s_end = np.where(np.isin(outcome, NOT_SIMULATED), 0.0, s_end)

    return GraspPlan(
        scenario=scenario, side_contact=side_contact, distal_force=distal_force,
        r=r, x_c=xc, side=side, rho=rho, k_r=k_r, k_s=k_s, mu=mu, phi1=phi1, phi2=phi2,
        force_limit=limit, travel=travel, first=first, y_c=y_c,
        psi_t1=psi_t1, psi_t3=psi_t3, a=a, psi_dc=psi_dc, tc1=tc1, tc3=tc3, td=td, t4=t4,
        s_end=s_end, outcome=outcome, three_contact=three,
    )


def _contact_directions(psi_t1: Array, psi_t3: Array, psi_dc: Array, links: int) -> Array:
    """Directions from the object centre to the contacts of the final state."""
    dirs = [geo.contact_direction(psi_t1, 1), geo.contact_direction(psi_t3, 2),
            geo.contact_direction(psi_t3 + psi_dc, 2)]
    if links == 4:
        dirs.append(geo.contact_direction(psi_t1 + psi_dc, 1))
    return np.stack(dirs, axis=-2)


def proximal_torques(p: GraspPlan, s: Array) -> tuple[Array, Array]:
    """Proximal torques ``(tau1, tau3)`` [k1] at progress ``s`` of each scenario."""
    if p.scenario in ("1", "1a"):
        return s, s
    t3 = np.maximum(p.tc3, 0.0)
    tau1 = np.maximum(s - t3, 0.0)
    if p.scenario == "2":
        return tau1, s
    return tau1, np.minimum(s, p.t4)  # 2b: finger 2 held once link 4 touches


@dataclass(frozen=True)
class GraspState:
    """Quasi-static state of a batch of grasps at one progress value.

    ``angles``: (psi1, psi2, psi3, psi4) [rad], proximal absolute from the palm
    line, distal relative. ``normal``/``tangential``: forces of links 1-4 on the
    object [k1/l] (tangential positive towards the link's joint).
    ``force``: unbalanced object force vector in the hand frame [k1/l].
    """

    torques: Array  #: (..., 2) proximal torques (tau1, tau3) [k1]
    angles: Array  #: (..., 4)
    normal: Array  #: (..., 4)
    tangential: Array  #: (..., 4)
    force: Array  #: (..., 2)
    converged: NDArray[np.bool_]
    liftoff: NDArray[np.bool_]


def _finger_state(p: GraspPlan, tau: Array, tc: Array, psi_t: Array, finger: int) -> tuple[Any, ...]:
    """Angles, contact forces and force vector of one finger at proximal torque ``tau``."""
    # Grasps that never reach actuation (miss, distal first contact, base
    # contact) exert no force.
    in_contact = (tau >= tc) & ~np.isin(p.outcome, NOT_SIMULATED)
    psi_p = np.where(in_contact, psi_t, p.phi1 + tau)
    # Distal contact once the distal torque exceeds its contact value; the
    # tolerance keeps round-off at the contact event out of the two-link solve.
    touching = in_contact & (tau >= p.td)
    two_link = in_contact & (tau > p.td * (1 + 1e-9) + 1e-12)
    psi_d = np.where(touching, p.psi_dc, p.phi2 + p.rho * tau)

    # Single contact on the proximal link, Section 2.1.1.
    fn_p = np.where(in_contact, (tau - tc) / p.a, 0.0)
    liftoff = np.zeros(fn_p.shape, dtype=bool)
    fn_0 = np.maximum(-tc, 0.0) / p.a  # preload left by forward travel (1a)
    ft_skin, _, _ = skin_single(np.maximum(fn_p - fn_0, 0.0), p.a, p.k_s, p.mu)
    # Sliding during travel leaves the tangential force on the friction cone,
    # opposing the object's slide towards the joint (OPEN-QUESTIONS 10).
    ft_p = np.array(np.clip(ft_skin - p.mu * fn_0, -p.mu * fn_p, p.mu * fn_p))
    fn_d = np.zeros_like(fn_p)
    ft_d = np.zeros_like(fn_p)
    converged = np.ones(fn_p.shape, dtype=bool)
    if np.any(two_link) and p.distal_force == "paper":
        # Section 2.1.2 as printed: F_N2 = tau2/a2 and
        # tau1 = a1 F_N1 + F_N2 l cos(psi2) (+ F_T2 l sin(psi2), F_T2 neglected).
        fn_d = np.where(two_link, p.k_r * p.rho * tau / (1.0 - p.a), 0.0)
        fn_p = np.where(two_link, (tau - tc - fn_d * np.cos(p.psi_dc)) / p.a, fn_p)
        ft_p = np.where(two_link, skin_single(np.maximum(fn_p, 0.0), p.a, p.k_s, p.mu)[0], ft_p)
    elif np.any(two_link):
        forces, _, conv = two_link_contact(
            psi_t[two_link], p.psi_dc[two_link], p.a[two_link], (tau - tc)[two_link],
            (p.k_r * p.rho * (tau - p.td))[two_link], p.k_r[two_link], p.k_s[two_link],
            p.mu[two_link],
        )
        fn_p[two_link], ft_p[two_link] = forces[:, 0], forces[:, 1]
        fn_d[two_link], ft_d[two_link] = forces[:, 2], forces[:, 3]
        converged[two_link] = conv
    liftoff |= two_link & (fn_p < 0)
    th_p, th_d = psi_p, psi_p + psi_d
    vec = (fn_p[..., None] * geo.inner_normal(th_p) - ft_p[..., None] * geo.unit(th_p)
           + fn_d[..., None] * geo.inner_normal(th_d) - ft_d[..., None] * geo.unit(th_d))
    if finger == 2:
        vec = vec * np.array([-1.0, 1.0])
    return psi_p, psi_d, fn_p, ft_p, fn_d, ft_d, vec, converged, liftoff


def state(p: GraspPlan, progress: ArrayLike) -> GraspState:
    """State of every grasp of the plan at progress ``s`` [k1] (clipped to ``[0, s_end]``).

    ``progress`` broadcasts against the batch shape. After a grasp envelops the
    object (``s >= s_end`` of an enveloping grasp) the object is held and the
    unbalanced force is zero; that final state is reported *before* closure.
    """
    s0 = np.asarray(progress, dtype=float)
    trailing = max(s0.ndim - p.s_end.ndim, 0)
    shape = np.broadcast_shapes(s0.shape, p.s_end.shape + (1,) * trailing)
    p = p.broadcast_to(shape, trailing)
    s = np.clip(np.broadcast_to(s0, shape), 0.0, p.s_end)
    tau1, tau3 = proximal_torques(p, s)
    tau1, tau3 = np.broadcast_arrays(tau1, tau3)
    f1 = _finger_state(p, tau1, p.tc1, p.psi_t1, 1)
    f3 = _finger_state(p, tau3, p.tc3, p.psi_t3, 2)
    angles = np.stack([f1[0], f1[1], f3[0], f3[1]], axis=-1)
    normal = np.stack([f1[2], f1[4], f3[2], f3[4]], axis=-1)
    tangential = np.stack([f1[3], f1[5], f3[3], f3[5]], axis=-1)
    side = np.stack([p.side, np.ones_like(p.side)], axis=-1)
    force = (f1[6] + f3[6]) * side
    return GraspState(
        torques=np.stack([tau1, tau3], axis=-1), angles=angles, normal=normal,
        tangential=tangential, force=force, converged=f1[7] & f3[7], liftoff=f1[8] | f3[8],
    )


def event_progress(p: GraspPlan) -> Array:
    """Progress values (..., k) of the contact events, where the force can peak.

    Between events every contact force is affine in ``s`` up to the skin's
    tiny tangential term, so the magnitude of their sum is convex and its
    maximum lies at an event (OPEN-QUESTIONS 15).
    """
    t3 = np.maximum(p.tc3, 0.0)
    cand = np.stack([np.zeros_like(p.s_end), t3, p.td, p.t4, p.s_end], axis=-1)
    cand = np.minimum(np.where(np.isfinite(cand), cand, 0.0), p.s_end[..., None])
    # An event repeated in a row (e.g. clipped to s_end) is evaluated once: its
    # copies are moved to s = 0, which is an event of every grasp anyway.
    earlier = np.tri(cand.shape[-1], k=-1, dtype=bool)
    repeated = np.any((cand[..., :, None] == cand[..., None, :]) & earlier, axis=-1)
    return np.where(repeated, 0.0, cand)


@dataclass(frozen=True)
class BatchResult:
    """Per-grasp results of :func:`evaluate` (arrays of the batch shape)."""

    outcome: NDArray[np.int8]
    max_force: Array  #: max |F_Ru| l/k1 over the grasp; NaN where not simulated
    first_contact: NDArray[np.int8]
    link3_torque: Array  #: t3 [k1]: finger-2 torque at link 3 contact
    distal_torque: Array  #: td [k1]: proximal torque at distal contact
    end_progress: Array  #: s at which the sequence ended [k1]
    lever_arm: Array  #: a1 = a3 [l]


def evaluate(p: GraspPlan) -> BatchResult:
    """Outcome and maximum unbalanced force of every grasp of a plan."""
    outcome = p.outcome.copy()
    simulated = ~np.isin(outcome, NOT_SIMULATED)
    max_force = np.full(p.r.shape, np.nan)
    if np.any(simulated):
        sub = p.take(simulated)
        ev = event_progress(sub)
        st = state(sub, ev)
        mag = np.linalg.norm(st.force, axis=-1)
        mf = np.max(mag, axis=-1)
        sub_out = outcome[simulated]
        sub_out[(sub_out == Outcome.SUCCESS) & (mf > sub.force_limit)] = Outcome.FORCE_LIMIT
        # A lifted-off or unconverged contact makes the force unreliable: it
        # overrides both enveloping outcomes.
        enveloped = is_enveloped(sub_out)
        sub_out[enveloped & st.liftoff.any(axis=-1)] = Outcome.LIFTOFF
        sub_out[enveloped & ~st.converged.all(axis=-1)] = Outcome.NOT_CONVERGED
        outcome[simulated] = sub_out
        max_force[simulated] = mf
    return BatchResult(outcome=outcome, max_force=max_force, first_contact=p.first,
                       link3_torque=np.maximum(p.tc3, 0.0), distal_torque=p.td,
                       end_progress=p.s_end, lever_arm=p.a)


def grasp_batch(
    scenario: str,
    r: ArrayLike,
    x_c: ArrayLike,
    torque_ratio: ArrayLike,
    *,
    rest1: ArrayLike = REST1,
    rest2: ArrayLike = REST2,
    stiffness_ratio: ArrayLike = dh.STIFFNESS_RATIO,
    skin_stiffness: ArrayLike = dh.SKIN_STIFFNESS,
    friction: ArrayLike = dh.FRICTION,
    force_limit: ArrayLike = dh.FORCE_LIMIT,
    travel: ArrayLike = 0.0,
    side_contact: str = "fail",
    distal_force: str = "derived",
    parallel: bool = False,
) -> BatchResult:
    """Outcome and maximum unbalanced force of a batch of grasps, compiled.

    The result of ``evaluate(plan(...))`` (parameters and units in
    :func:`plan`) computed grasp by grasp by :func:`.fused.evaluate`, without
    intermediate arrays. ``parallel=True`` shares the grasps among Numba's
    threads; the default uses the calling thread only (sweep workers already
    run one per core).
    """
    _check_options(scenario, side_contact, distal_force)
    values = (r, x_c, torque_ratio, stiffness_ratio, skin_stiffness, friction, rest1, rest2,
              force_limit, travel)
    return BatchResult(*fused.evaluate(scenario, side_contact, distal_force, values, parallel))
