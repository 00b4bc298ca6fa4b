"""Skin contact forces and the two-link contact balance (Sections 2.1.1, 2.1.2)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from underact.core.analytic.skin import skin_single, two_link_contact, two_link_residual


def test_skin_single_reference():
    """F_N = 5, a = 0.5, k_s = 1000: dpsi = asin(0.01) = 0.0100002 rad,
    F_T = 500 (1 - cos dpsi) = 0.0250004 (below mu F_N for mu = 2)."""
    ft, dpsi, sat = skin_single(5.0, 0.5, 1000.0, 2.0)
    assert dpsi == pytest.approx(0.0100002, rel=1e-5)
    assert ft == pytest.approx(0.0250004, rel=1e-5)
    assert not sat


def test_skin_single_slip_and_saturation():
    """With mu = 0.001 the friction cap mu F_N binds; F_N > a k_s saturates."""
    ft, _, _ = skin_single(5.0, 0.5, 1000.0, 0.001)
    assert ft == pytest.approx(0.005)
    ft, dpsi, sat = skin_single(600.0, 0.5, 1000.0, 2.0)
    assert sat and dpsi == pytest.approx(np.pi / 2) and ft == pytest.approx(500.0)


CASES = st.tuples(
    st.floats(0.3, 0.7),  # a
    st.floats(0.05, 0.6),  # r
    st.floats(0.05, 2.0),  # proximal net torque
    st.floats(0.01, 0.5),  # distal net torque
    st.floats(0.3, 3.0),  # k_r
)


def _geometry(a, r):
    psi_p = np.radians(25.0)
    psi_d = np.pi - 2 * np.arctan(r / (1 - a))
    return psi_p, psi_d


@settings(max_examples=60, deadline=None)
@given(CASES)
def test_two_link_balances(case):
    """Both joint torque balances hold to 1e-9 of the torque scale after the solve."""
    a, r, tp, td, kr = case
    psi_p, psi_d = _geometry(a, r)
    forces, x, ok = two_link_contact(psi_p, psi_d, a, tp, td, kr, 1000.0, 2.0)
    res, _ = two_link_residual(np.asarray(x), psi_p, psi_d, np.asarray(a), tp, td, kr, 1000.0, 2.0)
    assert ok
    assert np.max(np.abs(res)) <= 1e-9 * (tp + td)
    # friction stays inside its cone (a negative F_N is a lift-off: the scenario
    # layer reports it for the proximal link as an outcome)
    assert abs(forces[1]) <= 2.0 * max(forces[0], 0.0) + 1e-12
    assert abs(forces[3]) <= 2.0 * max(forces[2], 0.0) + 1e-12


def test_work_balance_along_loading():
    """Without slip the cable work on the finger, int (tau1 dpsi1 + tau2 dpsi2)
    with the net torques rising in proportion from 0, equals the skin energy
    1/2 k_s sum(Delta_N^2 + Delta_T^2) plus the joint-spring energy of the
    deflections (Section 2.1.2's work balance). Pulley radii enter only as
    r2/r1 = tau_r: the tension T_c = tau2/r2 times s = r1 dpsi1 + r2 dpsi2 gives
    the same work for any common scale of (r1, r2)."""
    a, r, tp, td, kr, ks = 0.45, 0.4, 1.2, 0.3, 1.0, 1000.0
    psi_p, psi_d = _geometry(a, r)
    lam = np.linspace(0.0, 1.0, 2001)
    _, x, ok = two_link_contact(psi_p, psi_d, a, lam * tp, lam * td, kr, ks, 2.0)
    assert ok.all()
    works = []
    for scale in (0.5, 1.0, 3.0):
        r2 = scale * 0.01
        r1 = r2 * tp / td  # tau2/tau1 = r2/r1
        tension = lam * td / r2
        s = r1 * x[:, 0] + r2 * x[:, 1]
        works.append(np.trapezoid(tension, s))
    _, forces = two_link_residual(x[-1], psi_p, psi_d, np.asarray(a), tp, td, kr, ks, 2.0)
    skin = 0.5 * (forces[0] ** 2 + forces[1] ** 2 + forces[2] ** 2 + forces[3] ** 2) / ks
    joints = 0.5 * (x[-1, 0] ** 2 + kr * x[-1, 1] ** 2)
    np.testing.assert_allclose(works, works[0], rtol=1e-12)
    assert works[0] == pytest.approx(skin + joints, rel=1e-4)
