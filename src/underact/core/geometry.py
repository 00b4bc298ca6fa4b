"""Planar geometry of the two-finger hand and the circular object.

Frame (OPEN-QUESTIONS 2): both proximal joints sit at the origin, on the
centerline, on the palm line ``y = 0``; the hand approaches along ``+y``.
Finger 1, the finger first touched, extends towards ``+x`` and the object
offset ``x_c >= 0`` is measured towards it (the paper draws finger 1 on the
left; this is its mirror image). Link angles are measured from the palm
line: link 1 lies at ``psi1``, link 2 at ``psi1 + psi2`` (relative distal
angle, as in the forward kinematics of Section 2.1.2). Finger 2 is the mirror
image ``x -> -x``, so every finger-level function here works in a *finger
frame* that extends towards ``+x``; finger 2 sees the object at ``-x_c``.

All lengths are in link lengths ``l`` (both links have length 1) and angles in
radians. Functions broadcast over any batch shape.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .kinematics import forward

Array = NDArray[np.float64]

#: First-contact features while the hand approaches in its rest shape.
FIRST_PROXIMAL = 0  # interior of link 1
FIRST_KNUCKLE = 1  # joint 2
FIRST_DISTAL = 2  # interior of link 2
FIRST_TIP = 3  # fingertip of link 2
FIRST_NONE = 4  # no contact: the object passes beside the hand
FIRST_CONTACT_NAMES = ("proximal", "knuckle", "distal", "tip", "none")


# NumPy's SIMD arcsin and arctan2 differ from the C library's by an ulp on
# some CPUs; the compiled kernels call the C library, so the array code does
# too: results do not depend on the CPU, and the compiled event chain
# (core.analytic.fused) agrees with the array one bit for bit.
@numba.vectorize(cache=True)
def arcsin(x: float) -> float:  # pragma: no cover - compiled
    """``np.arcsin`` computed by the C library [rad]."""
    return math.asin(x)


@numba.vectorize(cache=True)
def arctan2(y: float, x: float) -> float:  # pragma: no cover - compiled
    """``np.arctan2`` computed by the C library [rad]."""
    return math.atan2(y, x)


def unit(theta: ArrayLike) -> Array:
    """Unit vector at angle ``theta`` [rad]; shape ``theta.shape + (2,)``."""
    theta = np.asarray(theta, dtype=float)
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def inner_normal(theta: ArrayLike) -> Array:
    """Normal of a finger-frame link at angle ``theta`` pointing to the hand's inside."""
    theta = np.asarray(theta, dtype=float)
    return np.stack([-np.sin(theta), np.cos(theta)], axis=-1)


def proximal_lever_arm(x_c: ArrayLike, r: ArrayLike, psi1: ArrayLike) -> Array:
    """Distance from joint 1 to the contact on link 1, Section 2.1.1.

    ``a1 = (x_c + r sin psi1) / cos psi1`` for the object resting on link 1
    at angle ``psi1`` [rad]; ``x_c`` and ``r`` in [l]. Returns [l].
    """
    psi1 = np.asarray(psi1, dtype=float)
    return (np.asarray(x_c) + np.asarray(r) * np.sin(psi1)) / np.cos(psi1)


def center_on_link1(x_c: ArrayLike, r: ArrayLike, psi1: ArrayLike) -> Array:
    """Height ``y_c`` [l] of the object centre when it rests on link 1 at ``psi1``.

    From ``C = a1 e(psi1) + r n(psi1)``: ``y_c = a1 sin psi1 + r cos psi1``.
    """
    a1 = proximal_lever_arm(x_c, r, psi1)
    psi1 = np.asarray(psi1, dtype=float)
    return a1 * np.sin(psi1) + np.asarray(r) * np.cos(psi1)


def tangent_angle(x: ArrayLike, y: ArrayLike, r: ArrayLike) -> tuple[Array, Array]:
    """Angle and length of the tangent from the origin to a circle, finger frame.

    The link from the origin at angle ``psi`` touches the circle centred at
    ``(x, y)`` with the circle on its inner side when
    ``psi = atan2(y, x) - asin(r / D)``, ``D = |(x, y)|``; the contact is at the
    tangent length ``a = sqrt(D**2 - r**2)`` from the joint. For link 3 this is
    the paper's ``r sin psi3 - a3 cos psi3 - x_c = 0`` with ``a3 = a1``
    (Section 2.1.1), evaluated with ``x = -x_c``.

    Returns ``(psi [rad], a [l])``; NaN where the origin is inside the circle.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    r = np.asarray(r, dtype=float)
    d = np.hypot(x, y)
    with np.errstate(invalid="ignore"):
        psi = arctan2(y, x) - arcsin(r / d)
        a = np.sqrt(d**2 - r**2)
    return psi, a


def distal_contact_angle(a: ArrayLike, r: ArrayLike) -> Array:
    """Relative distal joint angle at distal contact, Section 2.1.1 [rad].

    With the proximal link touching at ``a`` [l] from its joint, the two
    tangents from joint 2 have equal length ``l - a``, so the distal link
    touches at ``a2 = l - a`` when ``psi2cont = pi - 2 atan(r / (l - a))``.
    """
    return np.pi - 2.0 * arctan2(np.asarray(r, dtype=float), 1.0 - np.asarray(a, dtype=float))


def finger_points(psi_p: ArrayLike, psi_d: ArrayLike) -> tuple[Array, Array]:
    """Joint-2 and fingertip positions in the finger frame [l].

    ``psi_p`` is the absolute proximal angle, ``psi_d`` the relative distal
    angle [rad]. Returns arrays of shape ``batch + (2,)``.
    """
    psi_p, psi_d = np.broadcast_arrays(np.asarray(psi_p, dtype=float), np.asarray(psi_d, dtype=float))
    points = forward(np.stack([psi_p, psi_d], axis=-1))
    return points[..., 1, :], points[..., 2, :]


def segment_distance(p0: Array, p1: Array, c: Array) -> tuple[Array, Array]:
    """Distance from points ``c`` to segments ``p0 -> p1`` and the clamped parameter.

    Returns ``(distance, s)`` with ``s`` in [0, 1] the position of the closest
    point along the segment (0 at ``p0``).
    """
    d = p1 - p0
    length2 = np.sum(d * d, axis=-1)
    s = np.clip(np.sum((c - p0) * d, axis=-1) / length2, 0.0, 1.0)
    closest = p0 + s[..., None] * d
    return np.linalg.norm(c - closest, axis=-1), s


def _first_contact_segment(p0: Array, p1: Array, x_c: Array, r: Array) -> Array:
    """Height of the object centre at first touch of a segment, approaching from +y.

    The object centre moves down the line ``x = x_c``. The segment is first
    touched either at an interior tangent point (centre at ``foot + r n_up``)
    or at an endpoint. Returns ``-inf`` where the segment is never touched.
    """
    d = p1 - p0
    length = np.linalg.norm(d, axis=-1)
    e = d / length[..., None]
    n = np.stack([-e[..., 1], e[..., 0]], axis=-1)
    n = np.where(n[..., 1:2] < 0, -n, n)  # the side facing the approaching object
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (x_c - p0[..., 0] - r * n[..., 0]) / e[..., 0]
    inside = (s > 0) & (s < length)
    y_int = np.where(inside, p0[..., 1] + s * e[..., 1] + r * n[..., 1], -np.inf)
    return y_int


def _first_contact_point(p: Array, x_c: Array, r: Array) -> Array:
    dx = p[..., 0] - x_c
    with np.errstate(invalid="ignore"):
        y = p[..., 1] + np.sqrt(r**2 - dx**2)
    return np.where(np.abs(dx) <= r, y, -np.inf)


def first_contact(
    x_c: ArrayLike, r: ArrayLike, phi1: ArrayLike, phi2: ArrayLike
) -> tuple[NDArray[np.int8], Array]:
    """Where the approaching object first touches the hand in its rest shape.

    The object (radius ``r``, offset ``x_c >= 0`` [l]) moves towards the palm
    along ``x = x_c`` (Section 2.1, Fig. 3(a)); the hand is in its rest shape
    ``(phi1, phi2)`` [rad]. Only finger 1 needs checking: for ``x_c >= 0`` each
    feature of finger 2 is reached no earlier than its mirror on finger 1.

    Returns ``(feature, y_c)``: a ``FIRST_*`` code and the height of the object
    centre at first touch [l] (``-inf`` for ``FIRST_NONE``).
    """
    x_c, r, phi1, phi2 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x_c, r, phi1, phi2)))
    origin = np.zeros(x_c.shape + (2,))
    joint, tip = finger_points(phi1, phi2)
    heights = np.stack(
        [
            _first_contact_segment(origin, joint, x_c, r),
            _first_contact_point(joint, x_c, r),
            _first_contact_segment(joint, tip, x_c, r),
            _first_contact_point(tip, x_c, r),
        ],
        axis=-1,
    )
    y_c = np.max(heights, axis=-1)
    feature = np.argmax(heights, axis=-1).astype(np.int8)
    feature = np.where(np.isfinite(y_c), feature, FIRST_NONE).astype(np.int8)
    return feature, y_c


def contact_direction(theta: ArrayLike, finger: int) -> Array:
    """Direction from the object centre to a contact on a link at absolute finger-frame angle ``theta``.

    ``finger`` is 1 or 2; finger 2 is mirrored into the hand frame.
    """
    d = -inner_normal(theta)
    if finger == 2:
        d = d * np.array([-1.0, 1.0])
    return d


def max_angular_gap(directions: Array) -> Array:
    """Largest angle [rad] between angularly consecutive contact directions.

    ``directions`` has shape ``batch + (k, 2)``. The object is enveloped
    (contacts "enclose more than 180 deg of the object surface", Section
    2.2.1; OPEN-QUESTIONS 5) when this gap is below pi: then no open half-plane
    holds all contacts, so the frictionless contact normals positively span the
    plane and the object cannot translate.
    """
    ang = np.sort(arctan2(directions[..., 1], directions[..., 0]), axis=-1)
    gaps = np.diff(ang, axis=-1)
    wrap = 2.0 * np.pi - (ang[..., -1] - ang[..., 0])
    return np.maximum(np.max(gaps, axis=-1), wrap)


def tip_half_gap(phi1: ArrayLike, phi2: ArrayLike) -> Array:
    """Half the distance between the fingertips in the rest shape [l].

    An object of radius at least this cannot pass between the fingertips, so
    it can never first touch a proximal link.
    """
    _, tip = finger_points(phi1, phi2)
    return np.abs(tip[..., 0])
