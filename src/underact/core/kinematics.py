"""Forward kinematics and point Jacobians of planar serial fingers, written once.

A finger is a planar chain of ``n`` rigid links (lines, Section 2.1) whose
first joint sits at the finger's base. Joint angles ``q`` are relative: ``q[0]``
is the first link's angle from the palm line, ``q[j]`` the angle of link ``j``
relative to link ``j - 1``, so link ``j`` points along ``sum(q[:j + 1])``
(the paper's psi1 and psi1 + psi2, Section 2.1.2). Coordinates are in the
*finger frame*: the finger's base at the origin, extending towards ``+x``
(:mod:`underact.core.geometry` maps finger 2 into it by the mirror ``x -> -x``).

Lengths in [l], angles in [rad]. The ``*_scalar`` functions are compiled for
per-grasp kernels; :func:`forward` broadcasts over any batch shape for the
rest of the package (:class:`underact.design.Finger`, the figures, the paper
geometry, the explorer).

Two compiled kernels keep the same sum inline, because they fuse it with work
of their own in one pass over the links: the contact engine's geometry cache
(``underact.core.engine._fill_geometry`` also stores each link's direction and
the angles it is for) and the closed-form paper chain
(:mod:`underact.core.analytic`, whose two-link formulas reuse the joint's
``cos``/``sin`` in the contact conditions).
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def forward(angles: ArrayLike, lengths: ArrayLike = 1.0) -> Array:
    """Joint and tip positions of fingers, finger frame [l].

    Parameters
    ----------
    angles : array, shape ``(..., n)``
        Relative joint angles ``q`` [rad].
    lengths : array, broadcastable to ``(..., n)``
        Link lengths [l]; default 1 (the paper's ``l``).

    Returns
    -------
    ndarray, shape ``(..., n + 1, 2)``
        The base (origin), each following joint, and the fingertip.
    """
    q = np.asarray(angles, dtype=float)
    lengths = np.asarray(lengths, dtype=float)
    theta = np.cumsum(q, axis=-1)
    steps = np.empty(q.shape + (2,))
    np.multiply(lengths, np.cos(theta), out=steps[..., 0])
    np.multiply(lengths, np.sin(theta), out=steps[..., 1])
    out = np.zeros(q.shape[:-1] + (q.shape[-1] + 1, 2))
    np.cumsum(steps, axis=-2, out=out[..., 1:, :])
    return out


@numba.njit(cache=True, inline="always")
def joints_scalar(q: Array, lengths: Array, out: Array) -> None:
    """Fill ``out`` (``n + 1`` by 2) with the joint and tip positions of one finger [l]."""
    x = 0.0
    y = 0.0
    theta = 0.0
    out[0, 0] = 0.0
    out[0, 1] = 0.0
    for j in range(q.shape[0]):
        theta += q[j]
        x += lengths[j] * np.cos(theta)
        y += lengths[j] * np.sin(theta)
        out[j + 1, 0] = x
        out[j + 1, 1] = y


@numba.njit(cache=True)
def link_angle_scalar(q: Array, link: int) -> float:
    """Absolute angle of link ``link`` from the palm line [rad]."""
    theta = 0.0
    for j in range(link + 1):
        theta += q[j]
    return theta


@numba.njit(cache=True, inline="always")
def point_jacobian_scalar(joints: Array, px: float, py: float, link: int, jac: Array) -> None:
    """Jacobian ``dP/dq`` (2 by n) of a point ``P`` fixed on link ``link``.

    A point on link ``j`` moves with joints ``0..j``: ``dP/dq_i = z x (P - J_i)``
    with ``J_i`` the position of joint ``i`` (``joints`` from
    :func:`joints_scalar`); joints beyond ``j`` do not move it.
    """
    for i in range(jac.shape[1]):
        if i <= link:
            jac[0, i] = -(py - joints[i, 1])
            jac[1, i] = px - joints[i, 0]
        else:
            jac[0, i] = 0.0
            jac[1, i] = 0.0
