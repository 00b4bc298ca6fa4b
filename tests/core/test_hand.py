"""Any hand under the engine (core.hand): the paper's hand as a special case, palm width,
asymmetry and mirror symmetry, three-link fingers, scale invariance."""

from __future__ import annotations

import numpy as np
import pytest

from underact.core import engine as en
from underact.core import hand as ch
from underact.core import shapes
from underact.core.analytic.chain import REST1, REST2
from underact.core.outcomes import Outcome
from underact.parameters import dollar_howe_2011 as dh

PHI1, PHI2 = REST1, REST2


def paper_arrays(rho: float, k_r: float = 1.0, palm: float = 0.0):
    lengths = np.ones((2, 2))
    rest = np.array([[PHI1, PHI2]] * 2)
    stiff = np.array([[1.0, k_r]] * 2)
    return ch.hand_arrays(lengths, rest, stiff, np.full((2, 1), rho), palm)


def circle_batch(scenario, hand, base, rho, r, xc, **kw):
    return ch.hand_batch(scenario, hand, base, rho, shapes.CIRCLE, [r], xc, **kw)


def test_paper_hand_arrays_are_the_engines():
    hand, base = paper_arrays(1.3, 0.7)
    h0, b0 = en.paper_hand(PHI1, PHI2, 0.7, 1.3)
    assert np.array_equal(hand, h0) and np.array_equal(base, b0)
    assert ch.end_torque(hand, 1.3) == float(en.actuation_end(PHI2, 1.3))


@pytest.mark.parametrize("scenario", ["1", "2"])
@pytest.mark.parametrize("rho", [0.4, 1.0, 2.5])
def test_general_path_is_the_paper_hand_on_a_grid(scenario, rho):
    """Zero palm width, equal links, symmetric fingers: the engine's paper hand exactly,
    including negative offsets (mirrored) and misses."""
    hand, base = paper_arrays(rho)
    xc = np.arange(-1.3, 1.3001, 0.05)
    for r in (0.2, 0.5, 0.8):
        g = circle_batch(scenario, hand, base, rho, r, xc)
        e = en.grasp_batch(scenario, r, xc, rho)
        assert np.array_equal(g.outcome, e.outcome)
        assert np.array_equal(g.max_force, e.max_force, equal_nan=True)
        assert np.array_equal(g.first_feature[g.first_finger >= 0], e.first_contact[g.first_finger >= 0])


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["1", "1a", "2", "2b"])
def test_general_path_is_the_paper_hand_on_the_default_grid(scenario):
    """The whole default grid (9 sizes x 59 torque ratios x 401 offsets) of every scenario."""
    xc = dh.offsets(dh.XC_STEP)
    travel = dh.TRAVEL_FIG13 if scenario == "1a" else 0.0
    for r in dh.RADII:
        for rho in dh.TORQUE_RATIOS:
            hand, base = paper_arrays(rho)
            g = circle_batch(scenario, hand, base, rho, r, xc, travel=travel)
            e = en.grasp_batch(scenario, r, xc, rho, travel=travel)
            assert np.array_equal(g.outcome, e.outcome)
            assert np.array_equal(g.max_force, e.max_force, equal_nan=True)


def test_palm_width_first_contact_by_hand():
    """Palm width w = 0.1, r = 0.5 at x_c: finger 1's proximal link is the line through
    (w/2, 0) at phi1 = 25 deg, with upward normal n = (-sin phi1, cos phi1). The object
    centre (x_c, y) touches it when (x_c - w/2, y).n = r:

        y = (r + (x_c - w/2) sin phi1) / cos phi1,

    at s = (x_c - w/2) cos phi1 + y sin phi1 along the link, inside (0, 1):
    x_c = 0: y = (0.5 - 0.05 * 0.422618) / 0.906308 = 0.528374, s = 0.17798, and by symmetry
    finger 2's proximal link (link 3) at the same instant; x_c = 0.1: y = 0.575004,
    s = 0.28832. The palm would be touched at y = r = 0.5, lower: the links come first
    whenever r > (w/2) cot(phi1/2) = 0.2255.
    """
    hand, base = paper_arrays(1.0, palm=0.1)
    joints = np.empty((3, 2))
    for xc, value in ((0.0, 0.528374), (0.1, 0.575004)):
        y, f, feature = ch.first_touch(shapes.CIRCLE, np.full((2, 1), 0.5), hand, base, xc, joints)
        expect = (0.5 + (xc - 0.05) * np.sin(PHI1)) / np.cos(PHI1)
        assert y == pytest.approx(expect, abs=1e-12)
        assert expect == pytest.approx(value, abs=1e-6)
        assert (f, feature) == (0, 0)
    t = ch.hand_trace("1", hand, base, 1.0, shapes.CIRCLE, [0.5], 0.0)
    starts = {(int(e[1]), int(e[2])) for e in t.events if e[0] == en.EV_MAKE and e[4] == 0.0}
    assert starts == {(0, 0), (1, 0)}  # links 1 and 3 at first contact


def test_small_object_lands_on_the_palm():
    """w = 0.4, r = 0.15 at the centre: below (w/2) cot(phi1/2) = 0.902 the links from
    (+-0.2, 0) leaning out at 25 deg leave the palm free, so the object lands on it at
    y = r: base contact."""
    hand, base = paper_arrays(1.0, palm=0.4)
    g = circle_batch("1", hand, base, 1.0, 0.15, [0.0])
    assert g.first_feature[0] == ch.PALM and g.contact_height[0] == pytest.approx(0.15)
    assert g.outcome[0] == Outcome.BASE_CONTACT


def asymmetric_arrays():
    lengths = np.array([[1.0, 0.8], [1.1, 1.0]])
    rest = np.radians([[25.0, 45.0], [35.0, 30.0]])
    stiff = np.array([[1.0, 0.8], [1.2, 1.0]])
    rho = np.array([[1.4], [0.7]])
    hand, base = ch.hand_arrays(lengths, rest, stiff, rho, 0.25)
    return hand, base, rho


def test_mirror_symmetry_of_an_asymmetric_hand():
    """Swapping the fingers mirrors the hand: the grasp at x_c of the mirrored hand is the grasp
    at -x_c of the original, outcome and force."""
    hand, base, rho = asymmetric_arrays()
    mh, mb = ch.mirrored(hand, base)
    xc = np.arange(-1.0, 1.0001, 0.05)
    a = circle_batch("1", hand, base, rho, 0.4, xc)
    b = circle_batch("1", mh, mb, rho[::-1], 0.4, -xc)
    assert np.array_equal(a.outcome, b.outcome)
    assert np.allclose(a.max_force, b.max_force, rtol=1e-12, atol=1e-12, equal_nan=True)
    assert np.array_equal(a.first_finger[a.first_finger >= 0], 1 - b.first_finger[b.first_finger >= 0])
    # and the hand is not symmetric: some offsets end differently from their mirror
    c = circle_batch("1", hand, base, rho, 0.4, -xc)
    assert not np.array_equal(a.outcome, c.outcome)


def test_results_do_not_depend_on_the_stiffness_scale():
    """All stiffnesses, the skin and the force limit times c: outcomes equal, forces times c
    (to 1e-5: the steps are the same fractions of the same phases, but round-off moves an
    event by ulps and friction makes the path depend on where steps fall)."""
    hand, base, rho = asymmetric_arrays()
    scaled = hand.copy()
    scaled[:, :, 2] *= 3.0
    scaled[:, :, 3] *= 1.0
    xc = np.arange(-0.8, 0.8001, 0.1)
    a = circle_batch("1", hand, base, rho, 0.5, xc)
    b = circle_batch("1", scaled, base, rho, 0.5, xc, skin_stiffness=3000.0, force_limit=3.0)
    assert np.array_equal(a.outcome, b.outcome)
    assert np.allclose(b.max_force, 3.0 * a.max_force, rtol=1e-5, equal_nan=True)
    assert np.allclose(b.end_progress, 3.0 * a.end_progress, rtol=1e-5, equal_nan=True)


def test_three_link_free_finger_follows_its_torque_ratios():
    """A free finger's joints: q_j = phi_j + tau tau_r,j / k_j with tau_r,j = rho_j k_j / k_0
    (Section 2.1.1 for each joint). The object touches finger 1 only at first; finger 2's
    angles before its first contact are checked row by row."""
    lengths = np.array([[1.0, 0.7, 0.5]] * 2)
    rest = np.radians([[25.0, 30.0, 20.0]] * 2)
    stiff = np.array([[1.0, 0.8, 0.5]] * 2)
    rho = np.array([[1.5, 0.6]] * 2)
    hand, base = ch.hand_arrays(lengths, rest, stiff, rho, 0.0)
    t = ch.hand_trace("1", hand, base, rho, shapes.CIRCLE, [0.35], 0.6)
    assert not t.mirrored
    cols = {c: k for k, c in enumerate(en.trace_columns(3))}
    touch = [e[4] for e in t.events if e[0] == en.EV_MAKE and e[1] == 1]
    until = touch[0] if touch else np.inf
    rows = t.rows[t.rows[:, cols["progress"]] < until]
    assert len(rows) > 3
    tau = rows[:, cols["tau4"]]
    for j in range(3):
        ratio = 1.0 if j == 0 else rho[1, j - 1] * stiff[1, j] / stiff[1, 0]
        expect = rest[1, j] + tau * ratio / stiff[1, j]
        assert np.allclose(rows[:, cols[f"q{4 + j}"]], expect, atol=1e-12)


def test_round_ellipse_is_the_circle():
    """An ellipse of equal semi-axes, at any angle, grasps as the circle of that radius."""
    hand, base = paper_arrays(1.2, palm=0.1)
    xc = np.arange(-1.0, 1.0001, 0.1)
    c = circle_batch("1", hand, base, 1.2, 0.5, xc)
    for angle in (0.0, 0.7):
        e = ch.hand_batch("1", hand, base, 1.2, shapes.ELLIPSE,
                          shapes.ellipse_params(0.5, 0.5, angle), xc)
        assert np.array_equal(e.outcome, c.outcome)
        assert np.allclose(e.max_force, c.max_force, rtol=1e-9, atol=1e-12, equal_nan=True)


def square(half: float, rc: float):
    v = np.array([[half, half], [-half, half], [-half, -half], [half, -half]])
    return shapes.polygon_params(v, rc)


def test_square_first_contact_and_envelopment_by_hand():
    """A square of half-width h = 0.4 (corners rounded by rc = 0.01) at the centre of the
    paper's hand (tau_r/k_r = 1, k_r = 1, k_s = 1000).

    First contact: its bottom corners meet the proximal links (lines y = +-x tan phi1 through
    the base joint) when the rounded corner at (h, y_c - h) is rc from the line:
    y_c = h (1 + tan phi1) + rc / cos phi1 = 0.4 * 1.466308 + 0.011034 = 0.597557, on both
    fingers at once (links 1 and 3), at a = h cos phi1 + (y_c - h) sin phi1 = 0.44601 from
    the base joint.

    Closing: the proximal links press on the corners (turning Delta psi = F_N / (a k_s) into
    the skin), so F_N = (tau - Delta psi) / a; the distal links swing freely,
    q2 = phi2 + tau, until each touches a top corner, whose centre C = (h, y_c + h)
    = (0.4, 0.997557) is at d = |C - J| = 0.76608 from the knuckle J in direction
    alpha = 131.36 deg: the link's absolute angle is then alpha - asin(rc / d) = 130.61 deg
    = phi1 + Delta psi + q2, so tau = 130.61 - 25 - 45 deg - Delta psi = 1.0527 rad
    (Delta psi = 0.0053). Four contacts, normals down-right, down-left and up: enveloped by
    links 1, 2, 3, 4. The unbalanced force is the proximal links' wedge push,
    2 F_N cos phi1 = 2 (1.0527 - 0.0053) / 0.44601 * 0.90631 = 4.257 up and 0 sideways: over
    the force limit 1 (force_limit).
    """
    hand, base = paper_arrays(1.0)
    sp, _ = ch.shape_rows(shapes.POLYGON, square(0.4, 0.01))
    y, f, feature = ch.first_touch(shapes.POLYGON, sp, hand, base, 0.0, np.empty((3, 2)))
    assert y == pytest.approx(0.4 * (1 + np.tan(PHI1)) + 0.01 / np.cos(PHI1), abs=1e-12)
    assert y == pytest.approx(0.597557, abs=1e-6)
    a = 0.4 * np.cos(PHI1) + (y - 0.4) * np.sin(PHI1)
    jx, jy = np.cos(PHI1), np.sin(PHI1)
    d = np.hypot(0.4 - jx, y + 0.4 - jy)
    theta = np.arctan2(y + 0.4 - jy, 0.4 - jx) - np.arcsin(0.01 / d)
    dpsi = 0.0053
    tau = theta - PHI1 - PHI2 - dpsi
    force = 2 * (tau - dpsi) / a * np.cos(PHI1)
    assert (tau, force) == pytest.approx((1.0527, 4.257), abs=2e-3)
    g = ch.hand_batch("1", hand, base, 1.0, shapes.POLYGON, square(0.4, 0.01), [0.0])
    assert g.outcome[0] == Outcome.FORCE_LIMIT
    assert g.final_contacts[0] == 0b1111
    assert g.end_progress[0] == pytest.approx(tau, rel=3e-3)
    assert g.max_force[0] == pytest.approx(force, rel=3e-3)
    t = ch.hand_trace("1", hand, base, 1.0, shapes.POLYGON, square(0.4, 0.01), 0.0)
    cols = {c: k for k, c in enumerate(en.trace_columns(2))}
    assert abs(t.rows[-1, cols["fx"]]) < 1e-9
