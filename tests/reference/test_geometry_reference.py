"""Hand-derived reference values of the contact geometry (Section 2.1.1).

Tolerances: the derivations below are carried to 6 significant digits, so
values are compared with ``rel=1e-5``.
"""

from __future__ import annotations

import numpy as np
import pytest

from underact.core import geometry as geo

PHI1 = np.radians(25.0)


def psi3_from_paper_equation(x_c: float, r: float, a3: float) -> float:
    """Solve the paper's ``r sin psi3 - a3 cos psi3 - x_c = 0`` by writing it as
    ``R sin(psi3 - alpha) = x_c`` with ``R = sqrt(r^2 + a3^2)``,
    ``alpha = atan2(a3, r)``; the root near psi1 is ``alpha + asin(x_c/R)``."""
    return float(np.arctan2(a3, r) + np.arcsin(x_c / np.hypot(r, a3)))


def test_geometry_r05_xc02():
    """r/l = 0.5, x_c/l = 0.2, phi1 = 25 deg.

    a1 = (0.2 + 0.5 sin 25)/cos 25 = (0.2 + 0.2113091)/0.9063078 = 0.4538294.
    psi3cont from r sin psi3 - a3 cos psi3 = x_c with a3 = a1:
    R = sqrt(0.25 + 0.2059612) = 0.6752486, alpha = atan2(a3, r) = 42.2270 deg,
    asin(0.2/R) = 17.2305 deg, so psi3 = 59.4575 deg.
    psi2cont = 180 - 2 atan(0.5/0.5461706) = 180 - 2 (42.4730) = 95.0540 deg.
    """
    a1 = geo.proximal_lever_arm(0.2, 0.5, PHI1)
    assert a1 == pytest.approx(0.4538294, rel=1e-6)
    y_c = geo.center_on_link1(0.2, 0.5, PHI1)
    psi3, a3 = geo.tangent_angle(-0.2, y_c, 0.5)
    assert a3 == pytest.approx(a1, rel=1e-9)  # a3 = a1 (both tangents from the base)
    assert np.degrees(psi3) == pytest.approx(59.4575, rel=1e-5)
    assert psi3 == pytest.approx(psi3_from_paper_equation(0.2, 0.5, float(a1)), rel=1e-9)
    assert np.degrees(geo.distal_contact_angle(a1, 0.5)) == pytest.approx(95.0540, rel=1e-5)


def test_geometry_r03_centred():
    """r/l = 0.3, x_c/l = 0: a1 = 0.3 tan 25 = 0.139892; psi3cont = psi1 =
    25 deg by symmetry; psi2cont = 180 - 2 atan(0.3/0.860108) = 180 - 2 (19.2284)
    = 141.5431 deg."""
    a1 = geo.proximal_lever_arm(0.0, 0.3, PHI1)
    assert a1 == pytest.approx(0.139892, rel=1e-5)
    psi3, _ = geo.tangent_angle(0.0, geo.center_on_link1(0.0, 0.3, PHI1), 0.3)
    assert np.degrees(psi3) == pytest.approx(25.0, rel=1e-9)
    assert np.degrees(geo.distal_contact_angle(a1, 0.3)) == pytest.approx(141.5431, rel=1e-6)


def test_tangent_angle_is_tangent():
    """The link at the tangent angle is at distance r from the centre, and the
    contact lies at the tangent length along it."""
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-1, 1, 200), rng.uniform(1.0, 2.0, 200)
    r = rng.uniform(0.05, 0.9, 200)
    psi, a = geo.tangent_angle(x, y, r)
    c = np.stack([x, y], axis=-1)
    e = geo.unit(psi)
    dist = np.abs(e[:, 0] * c[:, 1] - e[:, 1] * c[:, 0])
    np.testing.assert_allclose(dist, r, rtol=1e-12)
    np.testing.assert_allclose(np.sum(geo.unit(psi) * c, axis=-1), a, rtol=1e-12)
