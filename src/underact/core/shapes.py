"""Object shapes behind one small interface, for the contact engine.

The object is fixed (Section 2.1). A shape is a kind code and a parameter
vector, so compiled kernels can take any shape without Python objects:

* ``CIRCLE``: ``params = (radius,)``, centred on the object's position.

Each function works in a frame where the object's reference point is at
``(cx, cy)``. Lengths in [l], angles in [rad].

Interface (every new shape implements these three):

* :func:`segment_gap` — clearance between a link (segment) and the object
  (negative: penetration) and the closest point's parameter along the link;
* :func:`outward_normal` — the object's outward unit normal at the boundary
  point nearest to a given point;
* :func:`project` — the boundary point nearest to a given point.
"""

from __future__ import annotations

import numba
import numpy as np

CIRCLE = 0
ELLIPSE = 1
POLYGON = 2
SHAPE_NAMES = ("circle", "ellipse", "polygon")


@numba.njit(cache=True)
def segment_gap(kind: int, params: np.ndarray, cx: float, cy: float, p0x: float, p0y: float,
                p1x: float, p1y: float) -> tuple[float, float]:
    """Clearance [l] of the segment ``p0 -> p1`` from the object and the closest point's parameter.

    Returns ``(gap, u)`` with ``u`` in [0, 1] along the segment; ``gap < 0``
    where the segment enters the object (the depth of the deepest point).
    """
    dx, dy = p1x - p0x, p1y - p0y
    length2 = dx * dx + dy * dy
    u = ((cx - p0x) * dx + (cy - p0y) * dy) / length2
    u = min(max(u, 0.0), 1.0)
    qx, qy = p0x + u * dx - cx, p0y + u * dy - cy
    # CIRCLE (the only kind so far): distance from the centre less the radius.
    return np.hypot(qx, qy) - params[0], u


@numba.njit(cache=True)
def outward_normal(kind: int, params: np.ndarray, cx: float, cy: float, x: float,
                   y: float) -> tuple[float, float]:
    """Outward unit normal of the object at the boundary point nearest to ``(x, y)``."""
    dx, dy = x - cx, y - cy
    d = np.hypot(dx, dy)
    return dx / d, dy / d


@numba.njit(cache=True)
def project(kind: int, params: np.ndarray, cx: float, cy: float, x: float,
            y: float) -> tuple[float, float]:
    """Boundary point of the object nearest to ``(x, y)``."""
    nx, ny = outward_normal(kind, params, cx, cy, x, y)
    return cx + params[0] * nx, cy + params[0] * ny


@numba.njit(cache=True)
def signed_distance(kind: int, params: np.ndarray, cx: float, cy: float, x: float,
                    y: float) -> float:
    """Signed distance [l] of ``(x, y)`` from the object (negative inside)."""
    return np.hypot(x - cx, y - cy) - params[0]


@numba.njit(cache=True)
def support(kind: int, params: np.ndarray, dx: float, dy: float) -> float:
    """Largest ``(p - reference) . d`` over the object for a unit direction ``d`` [l]."""
    return params[0]


@numba.njit(cache=True)
def inner_size(kind: int, params: np.ndarray) -> float:
    """A length no larger than the object's smallest half-width [l]."""
    return params[0]


@numba.njit(cache=True)
def first_touch_height(kind: int, params: np.ndarray, xc: float, p0x: float, p0y: float,
                       p1x: float, p1y: float) -> float:
    """Highest height [l] of the reference point, moving down ``x = xc``, at which the object touches the segment."""
    best = -np.inf
    dx, dy = p1x - p0x, p1y - p0y
    length = np.hypot(dx, dy)
    ex, ey = dx / length, dy / length
    nx, ny = -ey, ex
    if ny < 0:
        nx, ny = -nx, -ny
    r = params[0]
    if ex != 0.0:
        s = (xc - p0x - r * nx) / ex
        if 0.0 < s < length:
            best = p0y + s * ey + r * ny
    for px, py in ((p0x, p0y), (p1x, p1y)):
        d = px - xc
        if abs(d) <= r:
            best = max(best, py + np.sqrt(r * r - d * d))
    return best


def mirrored(kind: int, params: np.ndarray) -> np.ndarray:
    """Parameters of the object mirrored in ``x``."""
    return np.array(params, dtype=float)
