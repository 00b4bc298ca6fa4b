"""The contact engine (core.engine): hand-derived events, invariances, the paper's chain as its special case."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from underact.core import engine as en
from underact.core import geometry as geo
from underact.core import shapes
from underact.core.analytic import chain
from underact.core.outcomes import Outcome

PHI1, PHI2 = np.radians(25.0), np.radians(45.0)
COL = {name: k for k, name in enumerate(en.TRACE_COLUMNS)}


def run_kernel(scenario: str, r: float, x_c: float, rho: float, *, mu: float = 2.0, k_s: float = 1000.0,
               scale_k: float = 1.0, scale_l: float = 1.0, travel: float = 0.0, mirror: bool = False):
    """Run :func:`en.grasp_kernel` with the trace on, optionally on a scaled or mirrored hand."""
    first, y0 = geo.first_contact(abs(x_c), r, PHI1, PHI2)
    hand, base = en.paper_hand(PHI1, PHI2, 1.0, rho)
    hand[:, :, 0] *= scale_l  # link lengths
    hand[:, :, 2] *= scale_k  # joint stiffnesses
    trace = np.empty((en.MAX_TRACE, len(en.TRACE_COLUMNS)))
    events = np.empty((en.MAX_EVENTS, 5))
    out = en.grasp_kernel(en.SCENARIO_CODES[scenario], shapes.CIRCLE, np.full((2, 1), r * scale_l),
                          (-x_c if mirror else x_c) * scale_l, float(y0) * scale_l, travel * scale_l,
                          hand, base, k_s * scale_k / scale_l**2, mu, scale_k / scale_l,
                          float(en.actuation_end(PHI2, rho)) * scale_k, True, trace, events)
    return out, trace[:out[3]], events[:out[4]]


def first_event(events, code, finger=None, link=None):
    for e in events:
        if int(e[0]) == code and (finger is None or int(e[1]) == finger) and (link is None or int(e[2]) == link):
            return e
    return None


def test_paper_example_envelops_with_links_1_2_4():
    """r/l 0.5, x_c/l 0.3, tau_r/k_r 1.6: link 4 touches the object along its side before link 3.

    The chain ends there (side_contact); MuJoCo envelops with links 1, 2, 4 at T = 0.587 k1 with
    a maximum force of 0.83 k1/l (issue evidence). The engine follows the same sequence:
    link 2 touches, then link 4, and the three contacts envelop.
    """
    out, _, events = run_kernel("1", 0.5, 0.3, 1.6)
    assert Outcome(out[0]) == Outcome.SUCCESS
    assert en.contact_links(out[5]) == (1, 2, 4)
    assert out[2] == pytest.approx(0.587, rel=0.05)
    assert out[1] == pytest.approx(0.83, rel=0.05)
    assert int(chain.grasp_batch("1", 0.5, 0.3, 1.6).outcome) == Outcome.SIDE_CONTACT


def test_single_contact_on_a_distal_link():
    """A finger touching the object only with its distal link, at a2 from joint 2.

    Statics of the finger (tau = J^T F, exact at the deflected angles; the
    point P = J1 + a2 e2), with the net joint torques ``T_i = tau_i - k_i
    (q_i - phi_i)``: joint 2: ``(z x (P - J1)) . F = a2 F_N = T2``, so
    ``F_N = T2 / a2``; joint 1: ``(n1 + a2 n2) . F = T1`` with ``n1 = cos(psi2)
    n2 + sin(psi2) e2``, so ``F_T = (T1 - T2 - cos(psi2) F_N) / sin(psi2)``
    along ``e2``, and ``|F| = hypot(F_N, F_T)``, which is also the unbalanced
    force (the only contact). Exact to the Newton tolerance.
    """
    r, x_c, rho = 0.2, 1.0, 1.0  # the object first touches link 2's inner face
    feature, _ = geo.first_contact(x_c, r, PHI1, PHI2)
    assert int(feature) == geo.FIRST_DISTAL
    out, trace, events = run_kernel("1", r, x_c, rho)
    a2 = out[8]
    rows = [row for row in trace if row[COL["phase"]] == 1 and 0.0 < row[COL["progress"]]
            and np.hypot(row[COL["f3x"]], row[COL["f3y"]]) == 0.0
            and np.hypot(row[COL["f4x"]], row[COL["f4y"]]) == 0.0
            and np.hypot(row[COL["f1x"]], row[COL["f1y"]]) == 0.0]
    slips = first_event(events, en.EV_SLIP, 0, 1)
    if slips is not None:
        rows = [row for row in rows if row[COL["progress"]] < slips[4]]
    assert len(rows) >= 2
    for row in rows:
        tau, q1, q2 = row[COL["tau1"]], row[COL["q1"]], row[COL["q2"]]
        t1, t2 = tau - (q1 - PHI1), rho * tau - (q2 - PHI2)
        fn = t2 / a2
        ft = (t1 - t2 - np.cos(q2) * fn) / np.sin(q2)
        assert np.hypot(row[COL["f2x"]], row[COL["f2y"]]) == pytest.approx(np.hypot(fn, ft), rel=1e-8)
        assert np.hypot(row[COL["fx"]], row[COL["fy"]]) == pytest.approx(np.hypot(fn, ft), rel=1e-8)


def test_slip_onset_of_a_proximal_contact():
    """Link 1 pinned at ``a`` from its joint, turning by ``D`` into the object.

    The skin spring from the anchor ``a e`` to the material point ``a e'``
    (Section 2.1.1) gives ``F_N = k_s a sin D`` and ``F_T = k_s a (1 - cos D)``,
    so the contact slides once ``1 - cos D = mu sin D``, i.e. ``D = 2 atan(mu)``.
    Joint 1 then balances ``tau = k1 D + (z x a e') . F = k1 D + k_s a^2 sin D``
    (exact, no small-angle step). With mu = 5e-4 that is below link 3's contact.
    """
    mu, r, x_c, rho = 5e-4, 0.5, 0.3, 1.6
    out, _, events = run_kernel("1", r, x_c, rho, mu=mu)
    slip = first_event(events, en.EV_SLIP, 0, 0)
    assert slip is not None
    a = out[8]
    d = 2.0 * np.arctan(mu)
    assert slip[4] == pytest.approx(d + 1000.0 * a**2 * np.sin(d), rel=1e-6)


def test_lift_off_torque_of_a_frictionless_two_link_finger():
    """Scenario 2, mu = 0: finger 2 held on the object by links 3 and 4 lifts link 3 off.

    Without friction each contact force is normal, so the locked finger is
    statically determinate: joint 4 ``a4 F_N4 = tau4 - k2 (psi4c - phi2) =
    rho (s - t_d)`` (k_r = 1) and joint 3 ``a3 F_N3 + F_N4 (a4 + cos psi4c) =
    s - t3``. Link 3 lifts off (``F_N3 = 0``) at
    ``s* = (t3 - rho t_d c) / (1 - rho c)``, ``c = (a4 + cos psi4c) / a4``.
    ``t3``, ``t_d``, ``a3 = a`` and ``a4 = l - a`` are the chain's closed forms
    (tested against hand calculations in tests/reference). Tolerance: the
    skin deflection, relative ``(1 + 1/rho) k1 / (a^2 k_s)``.
    """
    r, x_c, rho = 0.7, 0.1125, 2.0
    p = chain.plan("2", r, x_c, rho, friction=0.0)
    t3, td, a, psi = float(p.tc3), float(p.td), float(p.a), float(p.psi_dc)
    c = (1.0 - a + np.cos(psi)) / (1.0 - a)
    assert rho * c > 1.0
    s_star = (t3 - rho * td * c) / (1.0 - rho * c)
    _, _, events = run_kernel("2", r, x_c, rho, mu=0.0)
    release = first_event(events, en.EV_RELEASE, 1, 0)
    assert release is not None
    assert release[4] == pytest.approx(s_star, rel=3 * (1 + 1 / rho) / (a**2 * 1000.0))


@pytest.mark.parametrize("scenario", ["1", "2"])
@pytest.mark.parametrize("cell", [(0.5, 0.1, 1.0), (0.5, 0.3, 1.6), (0.3, 0.2, 0.5), (0.7, 0.12, 2.5)])
def test_invariant_to_the_magnitudes_of_k1_and_l(scenario, cell):
    """Scaling every stiffness and torque by c (k_s by c) and every length by L
    (k_s by 1/L^2, forces by c/L) leaves the outcome, the contacts and
    F_Ru l/k1 unchanged: the model is non-dimensional (Section 2.3)."""
    base, _, _ = run_kernel(scenario, *cell)
    for c, length in ((7.5, 1.0), (1.0, 0.075), (0.1, 0.075)):
        out, _, _ = run_kernel(scenario, *cell, scale_k=c, scale_l=length)
        assert out[0] == base[0] and out[5] == base[5]
        assert out[1] * length / c == pytest.approx(base[1], rel=1e-6)
        assert out[2] / c == pytest.approx(base[2], rel=1e-6)


@pytest.mark.parametrize("cell", [(0.5, 0.1, 1.0), (0.5, 0.3, 1.6), (0.3, 0.25, 0.5), (0.9, 0.05, 3.0)])
def test_mirror_symmetry(cell):
    """The object at -x_c in scenario 1 is the mirror image: same outcome, force and end,
    with the contacts of the two fingers swapped (finger 2 is now touched first)."""
    out, _, _ = run_kernel("1", *cell)
    mirrored, _, _ = run_kernel("1", *cell, mirror=True)
    swap = {1: 3, 2: 4, 3: 1, 4: 2}
    assert mirrored[0] == out[0]
    assert mirrored[1] == pytest.approx(out[1], rel=1e-6)
    assert mirrored[2] == pytest.approx(out[2], rel=1e-6)
    assert sorted(swap[k] for k in en.contact_links(mirrored[5])) == list(en.contact_links(out[5]))


def test_work_of_the_actuators_equals_the_stored_energy_without_slip():
    """Along a path without slip the skin forces are conservative:
    ``int sum_i tau_i dq_i = sum_i k_i (q_i - phi_i)^2 / 2 + sum_c |F_c|^2 / (2 k_s)``
    (the paper's work balance of Section 2.1.2 plus the joint springs). The
    work is integrated with the trapezoid rule on the engine's steps; between
    steps tau and q are nearly affine, so the rule is accurate to ~1e-3."""
    out, trace, events = run_kernel("1", 0.5, 0.1, 1.0)
    assert first_event(events, en.EV_SLIP) is None
    rows = trace[trace[:, COL["phase"]] == 1]
    tau = np.stack([rows[:, COL["tau1"]], rows[:, COL["tau1"]], rows[:, COL["tau3"]],
                    rows[:, COL["tau3"]]], axis=-1)  # tau_r = rho k_r = 1
    q = rows[:, COL["q1"]:COL["q4"] + 1]
    work = np.sum(0.5 * (tau[1:] + tau[:-1]) * np.diff(q, axis=0))
    rest = np.array([PHI1, PHI2, PHI1, PHI2])
    springs = 0.5 * np.sum((q[-1] - rest) ** 2)
    f = rows[-1, COL["f1x"]:COL["f4y"] + 1]
    skin = np.sum(f**2) / (2 * 1000.0)
    assert work == pytest.approx(springs + skin, rel=2e-3)


@settings(max_examples=40, deadline=None)
@given(r=st.sampled_from([0.1, 0.3, 0.5, 0.7, 0.9]), x_c=st.floats(0.0, 1.0),
       rho=st.floats(0.1, 3.0), scenario=st.sampled_from(["1", "1a", "2", "2b"]),
       mu=st.sampled_from([0.0, 0.35, 2.0]))
def test_every_grasp_gets_an_outcome_and_no_nan(r, x_c, rho, scenario, mu):
    b = en.grasp_batch(scenario, r, x_c, rho, friction=mu, travel=0.05)
    code = int(b.outcome)
    assert code in {o.value for o in Outcome}
    if code != Outcome.MISS:
        assert np.isfinite(float(b.max_force))


def _chain_engine_grid(scenario):
    r = np.arange(1, 10) / 10
    x_c = np.round(np.arange(0, 1.0001, 0.02), 10)
    rho = np.round(np.arange(0.1, 3.0001, 0.1), 10)
    R, X, T = np.meshgrid(r, x_c, rho, indexing="ij")
    return R, X, T, chain.grasp_batch(scenario, R, X, T), en.grasp_batch(scenario, R, X, T)


def test_chain_is_the_small_deflection_special_case():
    """Where the paper's chain ends enveloped, the engine gives the same outcome and force.

    The chain keeps a touching proximal joint at its contact angle; the
    engine solves the deflected equilibrium, the joint turning a further
    ``D = F_N / (a k_s)`` into the skin. That changes the normal force by
    ``k1 D / a`` (relative ``k1 / (a^2 k_s)``) and the distal contact torque
    by ``D / rho`` (relative ``k1 / (rho a^2 k_s)``): the bound is
    ``3 (1 + 1/rho) k1 / (a^2 k_s)`` (3 for the two fingers and the lever
    geometry). Excluded: cells where the chain's skin is not small
    (``D > 0.1`` rad, small objects at the centre at low ratios, tens of times
    over the force limit) and cells whose envelopment margin (180 deg less the
    largest gap between contacts) is below ``3 D`` (r/l = 0.9 at the centre):
    there the deflection decides envelopment. Outcomes may differ only within
    the bound of the force limit.
    """
    R, X, T, c, e = _chain_engine_grid("1")
    a = c.lever_arm
    dpsi = c.max_force / (a * 1000.0)
    p = chain.plan("1", R, X, T)
    gap = geo.max_angular_gap(chain._contact_directions(p.psi_t1, p.psi_t3, p.psi_dc, links=4))
    margin = np.pi - gap
    enveloped = np.isin(c.outcome, [Outcome.SUCCESS, Outcome.FORCE_LIMIT])
    cells = enveloped & (dpsi <= 0.1) & (margin > 3 * dpsi)
    assert cells.sum() > 2000
    bound = 3 * (1 + 1 / T) / (a**2 * 1000.0)
    assert np.all(np.isin(e.outcome[cells], [Outcome.SUCCESS, Outcome.FORCE_LIMIT]))
    rel = np.abs(e.max_force - c.max_force) / c.max_force
    assert np.all(rel[cells] <= bound[cells])
    differ = cells & (e.outcome != c.outcome)
    assert np.all(np.abs(c.max_force[differ] - 1.0) <= bound[differ] * c.max_force[differ])


def test_a_grasp_that_cycled_at_one_progress_now_slides_on():
    """Scenario 1, r = 0.5, x_c = 0.7, tau_r/k_r = 0.1 cycled through release, make, slip and
    roll at one progress (period 3 rows; the cycle detection ended it ``not_converged`` at
    once): finger 2's distal contact was released while it stuck. Slipping first, it slides on
    and the progress no longer stalls: no progress holds more than a few rows or events.
    (No cell of the paper's grids cycles since; the cycle detection stays as a safeguard.)"""
    tr = en.trace_grasp("1", 0.5, 0.7, 0.1)
    _, rows_at = np.unique(tr.rows[:, 1], return_counts=True)
    _, events_at = np.unique(tr.events[:, 4], return_counts=True)
    assert rows_at.max() <= 3
    assert events_at.max() <= 4
    assert not np.any(tr.events[:, 0] == en.EV_RELEASE)


def test_a_batch_does_not_depend_on_the_order_of_its_grasps():
    """One scratch serves every grasp of a batch: nothing of one grasp may leak into the
    next. Reversed and shuffled orders give the same results, element for element."""
    rng = np.random.default_rng(3)
    r = rng.choice([0.3, 0.5, 0.7, 0.9], 60)
    x_c = rng.uniform(0.0, 0.8, 60)
    rho = rng.choice([0.1, 0.5, 1.0, 2.0, 3.0], 60)
    order = rng.permutation(60)
    for scenario in ("1", "2", "1a"):
        travel = 0.09 if scenario == "1a" else 0.0
        a = en.grasp_batch(scenario, r, x_c, rho, travel=travel)
        b = en.grasp_batch(scenario, r[order], x_c[order], rho[order], travel=travel)
        c = en.grasp_batch(scenario, r[::-1], x_c[::-1], rho[::-1], travel=travel)
        for name in ("outcome", "max_force", "end_progress", "final_contacts"):
            np.testing.assert_array_equal(getattr(b, name), getattr(a, name)[order])
            np.testing.assert_array_equal(getattr(c, name), getattr(a, name)[::-1])


@pytest.mark.parametrize("n", [2, 3, 4])
def test_small_solve_agrees_with_lapack(n):
    """Cramer's rule (n = 2) and Gaussian elimination with partial pivoting (n > 2, no
    allocation) solve what numpy.linalg.solve solves, to round-off; a singular system is
    refused."""
    rng = np.random.default_rng(n)
    for _ in range(50):
        a = rng.normal(size=(n, n)) + n * np.eye(n) * rng.choice([-1, 1])
        b = rng.normal(size=n)
        x = np.empty(n)
        assert en._solve_small(a.copy(), b.copy(), x)
        np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-12, atol=1e-12)
    assert not en._solve_small(np.zeros((n, n)), np.ones(n), np.empty(n))


def test_forward_travel_does_not_chatter_make_and_release():
    """Scenario 1a, r 0.9, x_c 0.2575, tau_r/k_r 1.5, travel 0.09 (Fig. 13). Finger 1's distal
    contact unloads as the object travels with tangential load on it: it leaves its cone and
    slides. Releasing it instead (while it still sticks) made it again a hair further on,
    about 90 times over the travel; it must slide and make at most once."""
    tr = en.trace_grasp("1a", 0.9, 0.2575, 1.5, travel=0.09)
    travel = tr.events[tr.events[:, 3] == 0]
    link2 = (travel[:, 1] == 0) & (travel[:, 2] == 1)
    assert np.sum(link2 & (travel[:, 0] == en.EV_MAKE)) <= 2
    assert np.sum(link2 & (travel[:, 0] == en.EV_RELEASE)) <= 1
    assert np.any(link2 & (travel[:, 0] == en.EV_SLIP))


@pytest.mark.parametrize("scenario", ["1", "2", "1a"])
def test_a_contact_slips_before_it_releases(scenario):
    """A sticking contact that unloads leaves its friction cone ``|F_T| <= mu F_N`` before
    ``F_N`` reaches 0 whenever ``F_T != 0`` (at ``F_N = 0`` the cone is a point), so each
    release follows a slip of the same contact since it was made, at no later progress. Of
    the grid's 48 grasps 6 (1), 9 (2) and 8 (1a) release; releasing a sticking contact, the
    rule fails on most of them."""
    releases = 0
    for r in (0.3, 0.5, 0.9):
        for x_c in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8):
            for rho in (0.5, 1.5):
                tr = en.trace_grasp(scenario, r, x_c, rho, travel=0.09)
                for k, (code, f, j, phase, p) in enumerate(tr.events):
                    if code != en.EV_RELEASE:
                        continue
                    releases += 1
                    mine = (tr.events[:k, 1] == f) & (tr.events[:k, 2] == j)
                    made = np.flatnonzero(mine & (tr.events[:k, 0] == en.EV_MAKE))
                    since = tr.events[made[-1] + 1 if made.size else 0:k]
                    slips = since[(since[:, 0] == en.EV_SLIP) & (since[:, 1] == f) & (since[:, 2] == j)]
                    assert slips.size, (r, x_c, rho, p)
                    assert np.all((slips[:, 3] < phase) | (slips[:, 4] <= p))
    assert releases >= 5


# --------------------------------------------------------------------------- the contact law


@pytest.mark.parametrize("scenario", ["1", "2"])
def test_creep_is_the_skin_without_friction(scenario):
    """``contact_law="creep"`` is the skin with ``mu = 0``, whatever friction is given:
    the same outcomes and forces, and no grasp needs any friction (demand 0)."""
    r, x_c, rho = np.meshgrid([0.3, 0.5, 0.8], [0.0, 0.1, 0.1725, 0.3], [0.5, 1.3, 2.1], indexing="ij")
    creep = en.grasp_batch(scenario, r, x_c, rho, friction=2.0, contact_law="creep")
    bare = en.grasp_batch(scenario, r, x_c, rho, friction=0.0)
    np.testing.assert_array_equal(creep.outcome, bare.outcome)
    np.testing.assert_array_equal(creep.max_force, bare.max_force)
    simulated = np.isfinite(creep.friction_demand)
    assert simulated.sum() > 20
    assert np.all(creep.friction_demand[simulated] == 0.0)


def test_creep_contacts_never_stick():
    """Without friction a contact slides from the moment it is made and never sticks again:
    no slip or stick event is logged, only makes, releases and rolls."""
    _, _, events = run_kernel("1", 0.8, 0.1725, 1.3, mu=0.0)
    codes = {int(e[0]) for e in events}
    assert en.EV_SLIP not in codes and en.EV_STICK not in codes
    assert en.EV_RELEASE in codes


def test_the_issue_cell_rests_on_sticking_friction():
    """(r/l, x_c/l, tau_r/k_r) = (0.8, 0.1725, 1.3), scenario 1: with the sticking skin finger
    1 wraps (links 1 and 2) and links 1, 2, 4 envelop the object; about half the normal force
    of the link-2 contact acts tangentially (demand 0.178/0.340 = 0.52), which holds link 1
    on the object. Without tangential force the two-link finger ejects its proximal link
    (Birglen and Gosselin 2004): link 1 lifts off at tau1 = 0.251 k1 (MuJoCo without its
    no-slip pass: 0.251) and the grasp ends on links 2 and 4, not enveloped."""
    skin = en.trace_grasp("1", 0.8, 0.1725, 1.3)
    creep = en.trace_grasp("1", 0.8, 0.1725, 1.3, contact_law="creep")
    assert skin.outcome == Outcome.SUCCESS and skin.final_contacts == (1, 2, 4)
    assert skin.friction_demand == pytest.approx(0.52, abs=0.01)
    assert creep.outcome == Outcome.NO_ENVELOPE and creep.final_contacts == (2, 4)
    release = first_event(creep.events, en.EV_RELEASE, 0, 0)
    assert release is not None and release[4] == pytest.approx(0.251, abs=0.002)


@pytest.mark.parametrize("cell", [(0.8, 0.1725, 1.3), (0.5, 0.3, 1.6), (0.5, 0.1, 1.0)])
def test_the_path_is_the_same_for_any_friction_above_its_demand(cell):
    """A grasp whose contacts all stick (demand d below mu) takes the same path for every
    friction above d: at mu = 1.05 d the outcome, force and contacts are those at mu = 2.
    Below d a contact must slide, and then the demand is the friction itself."""
    out, _, events = run_kernel("1", *cell)
    d = out[9]
    assert 0.0 < d < 2.0 and first_event(events, en.EV_SLIP) is None
    above, _, _ = run_kernel("1", *cell, mu=1.05 * d)
    assert above[0] == out[0] and above[5] == out[5]
    assert above[1] == pytest.approx(out[1], rel=1e-9) and above[9] == pytest.approx(d, rel=1e-9)
    below, _, events_below = run_kernel("1", *cell, mu=0.9 * d)
    assert first_event(events_below, en.EV_SLIP) is not None
    assert below[9] == pytest.approx(0.9 * d, rel=1e-9)


def test_friction_demand_is_mirror_symmetric():
    """The object at -x_c is the mirror image: the same friction demand."""
    for cell in ((0.5, 0.1, 1.0), (0.8, 0.1725, 1.3)):
        out, _, _ = run_kernel("1", *cell)
        mirrored, _, _ = run_kernel("1", *cell, mirror=True)
        assert mirrored[9] == pytest.approx(out[9], rel=1e-6)


@pytest.mark.parametrize("law", ["skin", "creep"])
def test_trace_rows_carry_each_contacts_own_forces(law):
    """The ``fn*``/``ft*`` columns are F_N and F_T of the contact (:func:`en._skin_force`):
    the force vector ``f*x, f*y`` of a link is ``-F_N m + F_T t`` with ``(m, t)``
    orthonormal, so its length is ``hypot(F_N, F_T)``; F_N is zero off contact and
    positive while pressing, and ``|F_T| = mu F_N`` for a sliding (creep: zero) contact."""
    t = en.trace_grasp("1", 0.5, 0.3, 1.6, contact_law=law)
    assert t.outcome == Outcome.SUCCESS
    for k in range(1, 5):
        vec = np.hypot(t.rows[:, COL[f"f{k}x"]], t.rows[:, COL[f"f{k}y"]])
        fn, ft = t.rows[:, COL[f"fn{k}"]], t.rows[:, COL[f"ft{k}"]]
        np.testing.assert_allclose(vec, np.hypot(fn, ft), rtol=1e-12, atol=1e-15)
        if law == "creep":
            assert np.all(ft == 0.0)
    normal = t.rows[:, [COL[f"fn{k}"] for k in range(1, 5)]]
    # links 1 and 2 press at the end (link 4 is made there, at zero force); link 3 never touches
    assert np.all(normal[-1, :2] > 0) and np.all(normal[:, 2] == 0.0)
    assert normal.min() >= -1e-6  # nothing pulls on this path
