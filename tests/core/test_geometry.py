"""Contact geometry: first contact, envelopment."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from underact.core import geometry as geo

PHI1, PHI2 = np.radians(25.0), np.radians(45.0)


def test_first_contact_features():
    """Small offsets land on link 1; a large object off-centre hits the tip
    of finger 1 (tip at (1.248, 1.363) l); an object beyond reach + r misses."""
    feature, y = geo.first_contact(np.array([0.0, 0.2, 0.5, 3.0]), np.array([0.3, 0.3, 0.9, 0.3]), PHI1, PHI2)
    assert list(feature) == [geo.FIRST_PROXIMAL, geo.FIRST_PROXIMAL, geo.FIRST_TIP, geo.FIRST_NONE]
    # centred object resting in the V: y_c = r / cos(phi1)
    assert abs(y[0] - 0.3 / np.cos(PHI1)) < 1e-12
    _, tip = geo.finger_points(PHI1, PHI2)
    assert abs(y[2] - (tip[1] + np.sqrt(0.81 - (tip[0] - 0.5) ** 2))) < 1e-12


def test_proximal_first_contact_is_a_range_from_the_centre():
    """First contact is on link 1 for x_c below a threshold, never beyond it,
    and the threshold is below the reach a1 = l (x_c = cos phi1 - r sin phi1):
    near joint 2 the object meets the inner face of link 2 first."""
    for r in (0.1, 0.3, 0.5, 0.7):
        x = np.linspace(0.0, 1.5, 1501)
        feature, _ = geo.first_contact(x, r, PHI1, PHI2)
        proximal = feature == geo.FIRST_PROXIMAL
        k = np.argmin(proximal)
        assert proximal[:k].all() and not proximal[k:].any()
        assert x[k] <= np.cos(PHI1) - r * np.sin(PHI1)


def _gaps(a, r):
    """Four- and three-contact max gaps from the contact geometry (finger frame angles)."""
    psi1 = PHI1
    x_c = a * np.cos(psi1) - r * np.sin(psi1)
    y_c = a * np.sin(psi1) + r * np.cos(psi1)
    psi3, _ = geo.tangent_angle(-x_c, y_c, r)
    psid = geo.distal_contact_angle(a, r)
    d = [geo.contact_direction(psi1, 1), geo.contact_direction(psi3, 2),
         geo.contact_direction(psi3 + psid, 2), geo.contact_direction(psi1 + psid, 1)]
    return geo.max_angular_gap(np.stack(d, axis=-2)), geo.max_angular_gap(np.stack(d[:3], axis=-2))


@settings(max_examples=200, deadline=None)
@given(a=st.floats(0.05, 0.95), r=st.floats(0.05, 0.95))
def test_envelope_closed_forms(a, r):
    """With alpha = atan(a/r) (half the arc between the proximal contacts) and
    gamma = atan((l-a)/r) (half the arc between the proximal and distal
    contacts of a finger), four contacts leave a top gap 2 pi - 2 alpha - 4 gamma
    and three contacts (links 1, 3, 4) a gap 2 pi - 2 alpha - 2 gamma. So four
    contacts envelop iff alpha + 2 gamma > pi/2, and three iff alpha + gamma >
    pi/2, i.e. iff a (l - a) > r^2 (tan addition), which needs r < l/2 since
    a (l - a) <= l^2/4."""
    gap4, gap3 = _gaps(a, r)
    alpha, gamma = np.arctan(a / r), np.arctan((1 - a) / r)
    if abs(alpha + 2 * gamma - np.pi / 2) > 1e-9:
        assert (gap4 < np.pi) == (alpha + 2 * gamma > np.pi / 2)
    if abs(a * (1 - a) - r**2) > 1e-9:
        assert (gap3 < np.pi) == (a * (1 - a) > r**2)
    if r >= 0.5:
        assert gap3 >= np.pi - 1e-12


def test_max_angular_gap_simple():
    d = geo.unit(np.radians([[0.0, 90.0, 180.0], [0.0, 120.0, 240.0]]))
    np.testing.assert_allclose(geo.max_angular_gap(d), np.radians([180.0, 120.0]))
