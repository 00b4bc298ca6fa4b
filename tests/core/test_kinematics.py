"""Forward kinematics of planar fingers (:mod:`underact.core.kinematics`).

Pins the positions against values derived by hand, the invariances every chain
of rigid links has (link lengths kept, a rotation of the first joint rotates the
whole finger, lengths scale positions), the batch broadcasting, and that the
compiled per-grasp functions and the callers in the package (:class:`Finger`,
the hand figures) agree with :func:`forward`.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from underact.core.kinematics import (
    forward,
    joints_scalar,
    link_angle_scalar,
    point_jacobian_scalar,
)
from underact.design import Finger, Hand
from underact.figures.hand import finger_joints

RNG = np.random.default_rng(2011)
#: Random fingers: (angles [rad], lengths [l]) of two and three links.
FINGERS = [(RNG.uniform(-1.0, 2.0, n), RNG.uniform(0.3, 1.7, n)) for n in (2, 3) for _ in range(10)]


def test_straight_finger_lies_on_the_palm_line():
    """All angles zero: the joints are at the cumulative lengths along +x."""
    np.testing.assert_array_equal(forward([0.0, 0.0, 0.0], [1.0, 2.0, 0.5]),
                                  [[0, 0], [1, 0], [3, 0], [3.5, 0]])


def test_right_angles_by_hand():
    """Up then turned back by -90 deg: (0, 0) -> (0, 1) -> (2, 1)."""
    np.testing.assert_allclose(forward([math.pi / 2, -math.pi / 2], [1.0, 2.0]),
                               [[0, 0], [0, 1], [2, 1]], atol=1e-15)


def test_paper_hand_at_rest():
    """The paper's rest angles 25 and 45 deg with unit links: the distal joint at
    (cos 25, sin 25), the tip a further (cos 70, sin 70) (relative angles add)."""
    c25, s25 = math.cos(math.radians(25)), math.sin(math.radians(25))
    c70, s70 = math.cos(math.radians(70)), math.sin(math.radians(70))
    np.testing.assert_allclose(forward(np.radians([25.0, 45.0])),
                               [[0, 0], [c25, s25], [c25 + c70, s25 + s70]], rtol=0, atol=1e-15)


@pytest.mark.parametrize(("q", "lengths"), FINGERS)
def test_links_keep_their_lengths(q, lengths):
    """Successive points are one link length apart, whatever the angles."""
    pts = forward(q, lengths)
    np.testing.assert_allclose(np.linalg.norm(np.diff(pts, axis=0), axis=1), lengths, rtol=1e-14)


@pytest.mark.parametrize(("q", "lengths"), FINGERS)
def test_first_joint_rotates_the_whole_finger(q, lengths):
    """Adding ``a`` to the first (relative) angle rotates every point by ``a`` about the base;
    the other angles are relative, so the finger's shape is unchanged."""
    a = 0.7
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    turned = q.copy()
    turned[0] += a
    np.testing.assert_allclose(forward(turned, lengths), forward(q, lengths) @ rot.T, atol=1e-14)


@pytest.mark.parametrize(("q", "lengths"), FINGERS)
def test_positions_scale_with_the_lengths(q, lengths):
    """Lengths times ``s`` give positions times ``s`` (angles alone set the shape)."""
    np.testing.assert_allclose(forward(q, 2.5 * lengths), 2.5 * forward(q, lengths), rtol=1e-14,
                               atol=1e-15)


def test_batches_broadcast_as_one_finger_each():
    """A (4, 3, n) batch of angles with per-finger lengths gives the finger-by-finger answer."""
    q = RNG.uniform(-1.0, 2.0, (4, 3, 2))
    lengths = RNG.uniform(0.3, 1.7, (3, 2))
    out = forward(q, lengths)
    assert out.shape == (4, 3, 3, 2)
    for i in range(4):
        for j in range(3):
            np.testing.assert_array_equal(out[i, j], forward(q[i, j], lengths[j]))


@pytest.mark.parametrize(("q", "lengths"), FINGERS)
def test_compiled_joints_match_forward(q, lengths):
    """:func:`joints_scalar` (the kernels' form) is the same chain as :func:`forward`."""
    out = np.empty((q.size + 1, 2))
    joints_scalar(q, lengths, out)
    np.testing.assert_allclose(out, forward(q, lengths), rtol=1e-14, atol=1e-15)
    for link in range(q.size):
        assert link_angle_scalar(q, link) == pytest.approx(np.sum(q[:link + 1]), abs=1e-15)


@pytest.mark.parametrize(("q", "lengths"), FINGERS)
def test_point_jacobian_is_the_derivative_of_forward(q, lengths):
    """The Jacobian of a point fixed on link ``j`` matches central differences of its
    position moved with the joints, and is zero for the joints after ``j``."""
    n, h = q.size, 1e-6
    for link in range(n):
        u = 0.4  # the point, a fraction along the link
        def point(qq, link=link, u=u):
            pts = forward(qq, lengths)
            return pts[link] + u * (pts[link + 1] - pts[link])
        px, py = point(q)
        jac = np.empty((2, n))
        point_jacobian_scalar(forward(q, lengths), px, py, link, jac)
        for i in range(n):
            dq = np.zeros(n)
            dq[i] = h
            np.testing.assert_allclose(jac[:, i], (point(q + dq) - point(q - dq)) / (2 * h),
                                       atol=1e-8)
        assert not jac[:, link + 1:].any()


def test_finger_and_figures_use_forward():
    """:meth:`Finger.joints_at_rest` is :func:`forward` at the rest angles, and the figures'
    :func:`finger_joints` is it in the hand frame: finger 2 mirrored, both half a palm out."""
    f1 = Finger((20.0, 40.0, 30.0), (1.0, 0.8, 0.6), (1.0, 1.0, 1.0), (1.0, 1.0))
    f2 = Finger((30.0, 35.0, 20.0), (0.9, 0.8, 0.5), (1.0, 1.0, 1.0), (1.0, 1.0))
    hand = Hand((f1, f2), palm_width=0.6)
    np.testing.assert_array_equal(f1.joints_at_rest(), forward(np.radians(f1.rest_angles),
                                                                f1.link_lengths))
    pts = finger_joints(hand)
    for f, (finger, sign) in enumerate(((f1, 1.0), (f2, -1.0))):
        own = finger.joints_at_rest()
        np.testing.assert_allclose(pts[f, :, 0], sign * (0.3 + own[:, 0]), rtol=1e-15)
        np.testing.assert_array_equal(pts[f, :, 1], own[:, 1])
    np.testing.assert_allclose(pts[:, -1], hand.tips(), rtol=1e-15)
