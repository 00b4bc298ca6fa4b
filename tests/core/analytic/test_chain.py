"""Scenario event chains: symmetries, invariances, trends and the paper's statements."""

from __future__ import annotations

import numpy as np
import pytest

from underact.core.analytic import chain as sc
from underact.core.options import SCENARIOS
from underact.core.outcomes import FORCE_DEFINED, Outcome, is_enveloped

XC = np.round(np.arange(0.0, 1.0001, 0.005), 10)
RHO = np.round(np.arange(0.1, 3.0001, 0.1), 10)


def x_cmax(batch: sc.BatchResult, x_c: np.ndarray) -> np.ndarray:
    """Contiguous enveloped range from the centre along axis 0 (NaN if none)."""
    run = np.cumprod(is_enveloped(batch.outcome), axis=0).astype(bool)
    return np.where(run.any(axis=0), np.max(np.where(run, x_c[:, None], -1.0), axis=0), np.nan)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_mirror_symmetry(scenario, paper_grid):
    """x_c -> -x_c swaps the fingers: same outcome and force, mirrored force vector."""
    kw = {"travel": 0.05} if scenario == "1a" else {}
    g = paper_grid
    a = sc.grasp_batch(scenario, g["r"], g["x_c"], g["torque_ratio"], **kw)
    b = sc.grasp_batch(scenario, g["r"], -g["x_c"], g["torque_ratio"], **kw)
    np.testing.assert_array_equal(a.outcome, b.outcome)
    np.testing.assert_array_equal(a.max_force, b.max_force)
    p = sc.plan(scenario, 0.5, 0.2, 1.0, **kw)
    q = sc.plan(scenario, 0.5, -0.2, 1.0, **kw)
    s = np.linspace(0, float(p.s_end), 7)
    fp, fq = sc.state(p, s).force, sc.state(q, s).force
    np.testing.assert_allclose(fp[:, 0], -fq[:, 0])
    np.testing.assert_allclose(fp[:, 1], fq[:, 1])


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_forces_defined_exactly_where_simulated(scenario, paper_grid):
    """No NaN force for a simulated grasp, and every outcome is a known code."""
    g = paper_grid
    b = sc.grasp_batch(scenario, g["r"], g["x_c"], g["torque_ratio"],
                       **({"travel": 0.09} if scenario == "1a" else {}))
    assert set(np.unique(b.outcome)) <= {o.value for o in Outcome}
    defined = np.isin(b.outcome, FORCE_DEFINED)
    assert np.all(np.isfinite(b.max_force[defined]))
    assert np.all(np.isnan(b.max_force[~defined]))


def test_force_falls_with_torque_ratio():
    """Figure 9 trend: at fixed x_c the max force of enveloping grasps falls as
    tau_r/k_r rises (it is (psi2cont - phi2)/(tau_r/k_r) over the lever arm)."""
    for r, x in ((0.3, 0.0), (0.3, 0.1), (0.5, 0.0), (0.5, 0.1), (0.9, 0.0)):
        b = sc.grasp_batch("1", r, x, RHO)
        env = is_enveloped(b.outcome)
        assert env.sum() >= 3
        assert np.all(np.diff(b.max_force[env]) < 0)


def test_range_falls_with_torque_ratio():
    """Section 3.1: x_cmax does not grow with tau_r/k_r (r/l = 0.1 ... 0.7)."""
    X, P = np.meshgrid(XC, RHO, indexing="ij")
    for r in (0.1, 0.3, 0.5, 0.7):
        m = x_cmax(sc.grasp_batch("1", r, X, P), XC)
        assert np.all(np.diff(m) <= 1e-12)
        assert m[0] > m[-1]


def test_force_independent_of_stiffness_ratio_in_scenario_1(paper_grid):
    """A scenario-1 grasp that envelops never has two links of a finger loaded, so
    only tau_r/k_r matters (OPEN-QUESTIONS 8); scenario 2 does depend on k_r."""
    g = paper_grid
    a = sc.grasp_batch("1", g["r"], g["x_c"], g["torque_ratio"], stiffness_ratio=1.0)
    b = sc.grasp_batch("1", g["r"], g["x_c"], g["torque_ratio"], stiffness_ratio=3.0)
    np.testing.assert_array_equal(a.outcome, b.outcome)
    env = is_enveloped(a.outcome)
    np.testing.assert_array_equal(a.max_force[env], b.max_force[env])
    c = sc.grasp_batch("2", g["r"], g["x_c"], g["torque_ratio"], stiffness_ratio=1.0)
    d = sc.grasp_batch("2", g["r"], g["x_c"], g["torque_ratio"], stiffness_ratio=3.0)
    assert np.nanmax(np.abs(c.max_force - d.max_force)) > 0.1


def test_scenario_1a_without_travel_is_scenario_1(paper_grid):
    g = paper_grid
    a = sc.grasp_batch("1", g["r"], g["x_c"], g["torque_ratio"])
    b = sc.grasp_batch("1a", g["r"], g["x_c"], g["torque_ratio"], travel=0.0)
    np.testing.assert_array_equal(a.outcome, b.outcome)
    np.testing.assert_array_equal(a.max_force, b.max_force)


def test_force_grows_with_travel():
    """Scenario 1a: more forward travel, more force (passive deflection of link 1)."""
    y = np.array([0.0, 0.02, 0.05, 0.09])
    for r, x in ((0.9, 0.0), (0.7, 0.05), (0.5, 0.2)):
        b = sc.grasp_batch("1a", r, x, 2.0, travel=y)
        assert np.all(np.isfinite(b.max_force))
        assert np.all(np.diff(b.max_force) > 0)


def test_travel_to_the_base():
    """A small centred object reaches the base joint: it first touches at
    y_c = r / cos(phi1) and hits the base after r (1/cos(phi1) - 1) = 0.0103 l of travel."""
    b = sc.grasp_batch("1a", 0.1, 0.0, 1.0, travel=np.array([0.010, 0.011]))
    assert b.outcome[0] != Outcome.BASE_CONTACT
    assert b.outcome[1] == Outcome.BASE_CONTACT


def test_scenario_2_range_equals_scenario_1_for_small_objects():
    """Section 3.2: same successful range as scenario 1. Holds exactly for
    r/l <= 0.3; for larger objects link 3 lifts off in part of the range (see
    docs/model.md), which the reproduce report quantifies."""
    X, P = np.meshgrid(XC, RHO, indexing="ij")
    for r in (0.1, 0.2, 0.3):
        np.testing.assert_array_equal(
            x_cmax(sc.grasp_batch("1", r, X, P), XC), x_cmax(sc.grasp_batch("2", r, X, P), XC))


def test_three_contact_envelopment_only_below_half():
    X, P = np.meshgrid(XC, RHO, indexing="ij")
    for r in (0.1, 0.3, 0.45, 0.5, 0.7, 0.9):
        p = sc.plan("2", r, X, P)
        assert p.three_contact.any() == (r < 0.5)


def test_scenario_2b_forces_equal_scenario_1(paper_grid):
    """Section 2.2.3: the alternative two-actuator sequence applies the same
    forces in another order; its maximum equals scenario 1's wherever the grasp
    completes and the skin is not saturated (F_N < a k_s)."""
    g = paper_grid
    a = sc.grasp_batch("1", g["r"], g["x_c"], g["torque_ratio"])
    b = sc.grasp_batch("2b", g["r"], g["x_c"], g["torque_ratio"])
    np.testing.assert_array_equal(is_enveloped(a.outcome), is_enveloped(b.outcome))
    ok = is_enveloped(a.outcome) & (a.max_force < 20.0)
    assert ok.sum() > 100
    np.testing.assert_allclose(a.max_force[ok], b.max_force[ok], rtol=1e-12)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_event_maximum_bounds_the_trace(scenario):
    """OPEN-QUESTIONS 15: the max taken at the contact events equals the max of
    a densely sampled torque ramp."""
    rng = np.random.default_rng(3)
    for _ in range(40):
        r, x, rho = rng.uniform(0.1, 0.9), rng.uniform(0, 0.5), rng.uniform(0.2, 3)
        p = sc.plan(scenario, r, x, rho, **({"travel": 0.03} if scenario == "1a" else {}))
        b = sc.evaluate(p)
        if not np.isfinite(b.max_force) or b.max_force > 20:
            continue
        grid = np.concatenate([np.linspace(0, float(p.s_end), 2001), sc.event_progress(p)])
        dense = np.linalg.norm(sc.state(p, grid).force, axis=-1)
        assert dense.max() == pytest.approx(float(b.max_force), rel=1e-12)


def test_tip_contact_at_high_torque_ratio():
    """Section 2.1.2: tip contact happens at high torque ratios."""
    b = sc.grasp_batch("1", 0.1, 0.35, np.array([0.5, 3.0]))
    assert b.outcome[0] != Outcome.TIP_CONTACT
    assert b.outcome[1] == Outcome.TIP_CONTACT


def test_beyond_proximal_reach_named_outcomes():
    b = sc.grasp_batch("1", 0.3, np.array([0.9, 1.2, 2.0]), 1.0)
    assert list(b.outcome) == [Outcome.DISTAL_FIRST_CONTACT, Outcome.DISTAL_FIRST_CONTACT, Outcome.MISS]


def test_wrap_option_only_removes_side_contact_failures(paper_grid):
    """side_contact="wrap" turns side contacts into continued grasps; every other
    grasp is unchanged, and the enveloped range can only grow."""
    g = paper_grid
    a = sc.grasp_batch("1", g["r"], g["x_c"], g["torque_ratio"])
    b = sc.grasp_batch("1", g["r"], g["x_c"], g["torque_ratio"], side_contact="wrap")
    side = a.outcome == Outcome.SIDE_CONTACT
    assert side.any() and not (b.outcome == Outcome.SIDE_CONTACT).any()
    np.testing.assert_array_equal(a.outcome[~side], b.outcome[~side])
    np.testing.assert_array_equal(a.max_force[~side], b.max_force[~side])
    X, P = np.meshgrid(XC, RHO, indexing="ij")
    fail = x_cmax(sc.grasp_batch("1", 0.1, X, P), XC)
    wrap = x_cmax(sc.grasp_batch("1", 0.1, X, P, side_contact="wrap"), XC)
    assert np.all(wrap >= fail) and np.any(wrap > fail)


def test_paper_distal_force_jumps_at_contact():
    """distal_force="paper" (F_N2 = tau2/a2): link 4's force jumps from 0 to
    k_r (tau_r/k_r) t_d / a2 when it touches; the derived balance starts near 0
    (only the joint-2 spring's share of the skin's small deflections, k2 Delta2/a2)."""
    for rule, jump in (("derived", False), ("paper", True)):
        p = sc.plan("2", 0.7, 0.05, 1.0, distal_force=rule)
        s = float(p.t4)
        after = sc.state(p, np.array([s * (1 + 1e-6)])).normal[0, 3]
        expected = float(p.k_r * p.rho * p.t4 / (1 - p.a))
        assert (after == pytest.approx(expected, rel=1e-4)) == jump
        assert (after < 0.01 * expected) == (not jump)


def test_state_of_a_single_grasp_at_a_scalar_progress():
    """A 0-d plan evaluated at a 0-d progress, including a two-link state."""
    p = sc.plan("1", 0.7, 0.2, 2.0)  # side contact after link 2 touched: finger 1 two-link
    st = sc.state(p, p.s_end)
    assert st.angles.shape == (4,) and st.force.shape == (2,)
    assert st.normal[1] > 0
