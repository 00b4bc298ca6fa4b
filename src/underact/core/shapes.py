"""Object shapes behind one small interface, for the contact engine.

The object is fixed (Section 2.1). A shape is an integer kind code and a
float64 parameter vector, so compiled kernels can take any shape without
Python objects. Lengths are in link lengths [l], angles in [rad].

Kinds and parameter layouts
---------------------------
CIRCLE = 0
    ``params = (radius,)``: ``radius`` [l], centred on the reference point.
ELLIPSE = 1
    ``params = (a, b, angle)``: semi-axes ``a``, ``b`` [l] along the
    ellipse's own x and y axes; ``angle`` [rad] of its own x axis from the
    frame's x axis; centred on the reference point.
POLYGON = 2
    ``params = (m, corner_radius, x0, y0, x1, y1, ..., x_{m-1}, y_{m-1})``:
    a convex polygon of ``m >= 3`` vertices [l], counter-clockwise, relative
    to the reference point, made round by a Minkowski sum with a disc of
    ``corner_radius > 0`` [l]. The shape is the set of points within
    ``corner_radius`` of the polygon, so its outward normal is defined
    everywhere on its boundary (a corner pressing into a link's face has a
    normal). ``params`` may be padded with anything beyond its ``2 + 2 m``
    entries (batches keep shapes in one padded 2-D array); ``m`` is read from
    ``params[0]``.

Build parameters with :func:`ellipse_params` and :func:`polygon_params`,
which check them; the compiled functions do not.

Compiled interface
------------------
Every function below is compiled (``numba.njit``), dispatches on ``kind``,
takes float64 scalars and returns float64 scalars. Positions are in a frame
where the object's reference point is at ``(cx, cy)``.

* :func:`segment_gap` -- clearance of a segment (a link) from the object
  (negative: penetration depth of its deepest point) and that point's
  parameter along the segment;
* :func:`signed_distance` -- signed distance of a point (negative inside);
* :func:`outward_normal` -- outward unit normal at the boundary point nearest
  to a point (the gradient of :func:`signed_distance`);
* :func:`project` -- the boundary point nearest to a point;
* :func:`project_normal` -- both at once;
* :func:`support` -- the support function (the object reaching the palm line);
* :func:`inner_size` -- half the object's minimum width (the engine sizes its
  steps with it);
* :func:`first_touch_height` -- the height of the reference point at which
  the object, moving down a vertical line, first touches a segment.

Python helpers: :func:`ellipse_params`, :func:`polygon_params`,
:func:`mirrored`, :func:`outline`, :func:`circumradius`, :func:`area`.

Numerical methods
-----------------
All distances are exact closed forms except the point-to-ellipse distance,
found by a safeguarded Newton iteration on Eberly's secular equation [1]_
(accurate to a few ulp). The minimum of the signed distance along a segment
uses its convexity: the minimiser along the whole line is found in closed
form (for the polygon, a one-dimensional linear programme solved exactly;
for the ellipse, its tangent parallel to the line or, for a deep chord, the
crossing of the major axis, where the signed distance has its ridge), then
clipped to the segment. First-touch heights are the tops of the vertical
line ``x = xc`` in the Minkowski sum of the segment and the reflected shape.

References
----------
.. [1] D. Eberly, "Distance from a point to an ellipse, an ellipsoid, or a
   hyperellipsoid", Geometric Tools (2013).
"""

from __future__ import annotations

import math

import numba
import numpy as np

CIRCLE = 0
ELLIPSE = 1
POLYGON = 2
SHAPE_NAMES = ("circle", "ellipse", "polygon")

_EPS = np.finfo(np.float64).eps

#: Most vertices of a ``POLYGON``. A regular polygon of 1000 corners on a circle of 2 l
#: (the largest object) lies within ``2 (1 - cos(pi/1000))`` = 1e-5 l of that circle, 1 %
#: of the skin's deflection under the unit force (``1/k_s`` = 1e-3 l): more corners change
#: nothing the model resolves. The contact engine's cost grows with about the square of the
#: count (one grasp of the paper's hand on a regular polygon: 0.1 s at 300 corners, 1.1 s at
#: 1000, 14 s at 3000, minutes at 10,000).
MAX_POLYGON_VERTICES = 1000

#: How every function of this module is compiled: cached, and with NumPy's floating-point
#: semantics (a division by zero gives inf or NaN instead of raising).
_kernel = numba.njit(cache=True, error_model="numpy")


# ---------------------------------------------------------------------------
# ellipse helpers
# ---------------------------------------------------------------------------


@_kernel
def _ellipse_frame(params: np.ndarray) -> tuple[float, float, float, float]:
    """Major and minor semi-axes [l] and the cosine and sine of the major axis's angle."""
    a, b, ang = params[0], params[1], params[2]
    c, s = math.cos(ang), math.sin(ang)
    if a < b:  # the major axis is the ellipse's own y axis, at ang + pi/2
        return b, a, -s, c
    return a, b, c, s


@_kernel
def _ellipse_root(n0: float, z1: float, rho: float, g: float) -> float:
    """Root ``sigma > 0`` of ``F(sigma) = (n0 / (sigma + rho))**2 + (z1 / sigma)**2 - 1``.

    Eberly's secular equation in ``sigma = s + 1`` (``n0, z1 > 0``,
    ``rho >= 0``; ``g`` is the point's level-set value, negative inside).
    ``F`` is convex and decreasing, so a Newton step from the bracket's lower
    end lands between it and the root; Newton steps are kept inside the
    bracket, and the bracket is bisected (geometrically while it spans
    orders of magnitude) when two steps in a row fail to halve.
    """
    lo = z1
    hi = 1.0 if g < 0.0 else math.hypot(n0, z1)
    r0 = n0 / (lo + rho)
    f_lo = r0 * r0  # F(lo) >= 0: the second term is 1 there
    d_lo = 2.0 * (r0 * r0 / (lo + rho) + 1.0 / lo)
    sig = min(max(1.0, lo), hi)
    last = hi - lo
    slow = 0
    for _ in range(200):
        p = sig + rho
        r0 = n0 / p
        r1 = z1 / sig
        f = r0 * r0 + r1 * r1 - 1.0
        df = 2.0 * (r0 * r0 / p + r1 * r1 / sig)  # -dF/dsigma > 0
        if abs(f) <= 8.9e-16:  # F is only known to a few ulp of its terms (~1)
            return sig
        if f > 0.0:
            lo, f_lo, d_lo = sig, f, df
        else:
            hi = sig
        base = sig
        new = sig + f / df
        if not (lo < new < hi):
            step = f_lo / d_lo  # the root is within [lo + step, lo + 2 step] once step is tiny
            if step <= 4e-16 * lo:
                return lo + step
            base = lo
            new = lo + step
        slow = slow + 1 if abs(new - base) > 0.5 * last else 0
        if slow >= 2 or not (lo < new < hi):  # Newton is not converging fast: bisect
            base = sig
            new = math.sqrt(lo) * math.sqrt(hi) if hi > 4.0 * lo else 0.5 * (lo + hi)
            slow = 0
        last = abs(new - base)
        if last <= 4e-16 * new or hi - lo <= 4e-16 * hi:
            return new
        sig = new
    return sig


@_kernel
def _ellipse_nearest(a: float, b: float, x: float, y: float) -> tuple[float, float]:
    """Point of the ellipse ``(X/a)**2 + (Y/b)**2 = 1`` (``a >= b``) nearest to ``(x, y)``."""
    sx = 1.0 if x >= 0.0 else -1.0
    sy = 1.0 if y >= 0.0 else -1.0
    y0, y1 = abs(x), abs(y)
    if y1 > 1e-100 * b:  # nearer the major axis, its limit on the axis is exact to O(y1)
        if y0 > 0.0:
            z0, z1 = y0 / a, y1 / b
            g = z0 * z0 + z1 * z1 - 1.0
            if g == 0.0:
                return x, y
            rho = (a - b) * (a + b) / (b * b)
            sig = _ellipse_root(a * y0 / (b * b), z1, rho, g)
            x0 = (rho + 1.0) * y0 / (sig + rho)
            x1 = y1 / sig
        else:
            x0, x1 = 0.0, b
    else:
        numer = a * y0
        denom = (a - b) * (a + b)
        if numer < denom:  # on the ridge of the signed distance: the upper foot
            xde = numer / denom
            x0, x1 = a * xde, b * math.sqrt(1.0 - xde * xde)
        else:
            x0, x1 = a, 0.0
    return sx * x0, sy * x1


@_kernel
def _ellipse_closest(params: np.ndarray, vx: float, vy: float) -> tuple[float, float, float, float, float]:
    """Signed distance, nearest boundary point and outward normal for a point relative to the centre."""
    a, b, c, s = _ellipse_frame(params)
    X = c * vx + s * vy
    Y = -s * vx + c * vy
    qX, qY = _ellipse_nearest(a, b, X, Y)
    d = math.hypot(X - qX, Y - qY)
    zx, zy = X / a, Y / b
    if zx * zx + zy * zy < 1.0:
        d = -d
    mX, mY = qX / (a * a), qY / (b * b)
    mn = math.hypot(mX, mY)
    mX, mY = mX / mn, mY / mn
    return d, c * qX - s * qY, s * qX + c * qY, c * mX - s * mY, s * mX + c * mY


@_kernel
def _ellipse_segment(params: np.ndarray, X0: float, Y0: float, DX: float,
                     DY: float) -> tuple[float, float]:
    """Minimum of the ellipse's signed distance along ``p0 + u d`` (relative to the centre), and its ``u``."""
    L2 = DX * DX + DY * DY
    if L2 == 0.0:
        return _ellipse_closest(params, X0, Y0)[0], 0.0
    a, b, c, s = _ellipse_frame(params)
    x0 = c * X0 + s * Y0  # into the ellipse's frame, major axis along x
    y0 = -s * X0 + c * Y0
    dx = c * DX + s * DY
    dy = -s * DX + c * DY
    L = math.sqrt(L2)
    nx, ny = -dy / L, dx / L
    cc = nx * x0 + ny * y0
    if cc < 0.0:
        nx, ny, cc = -nx, -ny, -cc
    h = math.hypot(a * nx, b * ny)
    qx, qy = a * a * nx / h, b * b * ny / h  # the support point towards the line
    if cc >= h:  # the line misses the ellipse: nearest to its tangent point
        ustar = ((qx - x0) * dx + (qy - y0) * dy) / L2
        val = cc - h
    else:
        t = h - cc
        # The tangent point's inward normal reaches the line before the ridge; a line that
        # meets it within round-off of the ridge counts (a line along the major axis gives
        # t = b and b * b / h one ulp below b, and the ridge branch would divide by dy = 0).
        if t <= b * b / h * (1.0 + 4.0 * _EPS):
            ustar = ((qx - x0) * dx + (qy - y0) * dy) / L2
            val = -t
        else:  # the deepest point is where the line crosses the ridge (major axis)
            ustar = -y0 / dy
            xr = abs(x0 + ustar * dx)
            if xr >= (a - b) * (a + b) / a:
                val = xr - a
            else:
                val = -b * math.sqrt(1.0 - xr * xr / ((a - b) * (a + b)))
    if 0.0 <= ustar <= 1.0:
        return val, ustar
    u = min(max(ustar, 0.0), 1.0)
    return _ellipse_closest(params, X0 + u * DX, Y0 + u * DY)[0], u


# ---------------------------------------------------------------------------
# polygon helpers
# ---------------------------------------------------------------------------


@_kernel
def _edge(params: np.ndarray, m: int, i: int) -> tuple[float, float, float, float, float, float, float]:
    """Start vertex, edge vector, length and outward unit normal of edge ``i``."""
    j = i + 1 if i + 1 < m else 0
    vx, vy = params[2 + 2 * i], params[3 + 2 * i]
    tx, ty = params[2 + 2 * j] - vx, params[3 + 2 * j] - vy
    length = math.hypot(tx, ty)
    return vx, vy, tx, ty, length, ty / length, -tx / length


@_kernel
def _polygon_closest(params: np.ndarray, px: float, py: float) -> tuple[float, float, float]:
    """Signed distance from the (unrounded) polygon and its gradient, for a point relative to the reference."""
    m = int(params[0])
    best = -np.inf
    bnx, bny = 0.0, 1.0
    for i in range(m):
        vx, vy, _, _, _, nx, ny = _edge(params, m, i)
        f = nx * (px - vx) + ny * (py - vy)
        if f > best:
            best, bnx, bny = f, nx, ny
    if best <= 0.0:  # inside: the nearest edge line is the nearest edge
        return best, bnx, bny
    dmin = np.inf
    for i in range(m):
        vx, vy, tx, ty, length, nx, ny = _edge(params, m, i)
        wx, wy = px - vx, py - vy
        t = (wx * tx + wy * ty) / (length * length)
        if t <= 0.0 or t >= 1.0:
            if t >= 1.0:
                wx, wy = wx - tx, wy - ty
            d = math.hypot(wx, wy)
            if d == 0.0:  # on a vertex (outside only by rounding)
                return 0.0, bnx, bny
            gx, gy = wx / d, wy / d
        else:
            f = nx * wx + ny * wy
            d = abs(f)
            gx, gy = nx, ny
        if d < dmin:
            dmin, bnx, bny = d, gx, gy
    return dmin, bnx, bny


@_kernel
def _edge_line(params: np.ndarray, m: int, i: int, X0: float, Y0: float, DX: float,
               DY: float) -> tuple[float, float]:
    """Edge ``i``'s signed distance along ``p0 + u d`` as ``a + s u`` (unrounded polygon)."""
    vx, vy, _, _, _, nx, ny = _edge(params, m, i)
    return nx * (X0 - vx) + ny * (Y0 - vy), nx * DX + ny * DY


@_kernel
def _polygon_segment(params: np.ndarray, X0: float, Y0: float, DX: float,
                     DY: float) -> tuple[float, float]:
    """Minimum of the rounded polygon's signed distance along ``p0 + u d`` (relative), and its ``u``.

    Minimises along the whole line first: where the line meets the polygon,
    the signed distance there is the maximum of the edges' affine functions
    ``a_i + s_i u``, whose minimum is the highest crossing of a falling and a
    rising one (or a flat one's level, then the middle of the flat stretch);
    where it misses, the nearest point is the projection of the support
    vertex (the middle of a tied edge). Then clips ``u`` to [0, 1].
    """
    m = int(params[0])
    rc = params[1]
    L2 = DX * DX + DY * DY
    if L2 == 0.0:
        return _polygon_closest(params, X0, Y0)[0] - rc, 0.0
    L = math.sqrt(L2)
    flat_tol = 1e-14 * L
    vstar = -np.inf
    ustar = 0.5
    flat = -np.inf
    for i in range(m):
        ai, si = _edge_line(params, m, i, X0, Y0, DX, DY)
        if abs(si) <= flat_tol:
            flat = max(flat, ai)
            continue
        if si > 0.0:
            continue
        for j in range(m):
            aj, sj = _edge_line(params, m, j, X0, Y0, DX, DY)
            if sj <= flat_tol:
                continue
            u = (aj - ai) / (si - sj)
            v = ai + si * u
            if v > vstar:
                vstar, ustar = v, u
    if flat > -np.inf and flat >= vstar:
        ulo, uhi = -np.inf, np.inf
        for i in range(m):
            ai, si = _edge_line(params, m, i, X0, Y0, DX, DY)
            if si < -flat_tol:
                ulo = max(ulo, (flat - ai) / si)
            elif si > flat_tol:
                uhi = min(uhi, (flat - ai) / si)
        lo, hi = max(ulo, 0.0), min(uhi, 1.0)
        if lo <= hi:
            ustar = 0.5 * (lo + hi)
        elif ulo > 1.0:
            ustar = ulo
        else:
            ustar = uhi
        vstar = flat
    if vstar > 0.0:  # the line misses the polygon
        nx, ny = -DY / L, DX / L
        cc = nx * X0 + ny * Y0
        wmax, wmin, scale = -np.inf, np.inf, abs(cc)
        for k in range(m):
            w = nx * params[2 + 2 * k] + ny * params[3 + 2 * k]
            wmax, wmin = max(wmax, w), min(wmin, w)
            scale = max(scale, abs(w))
        tol = 64.0 * _EPS * scale
        below = cc - wmax >= wmin - cc  # the polygon lies on the -n side of the line
        ulo, uhi = np.inf, -np.inf
        for k in range(m):
            vx, vy = params[2 + 2 * k], params[3 + 2 * k]
            w = nx * vx + ny * vy
            if (below and w >= wmax - tol) or (not below and w <= wmin + tol):
                u = ((vx - X0) * DX + (vy - Y0) * DY) / L2
                ulo, uhi = min(ulo, u), max(uhi, u)
        lo, hi = max(ulo, 0.0), min(uhi, 1.0)
        ustar = 0.5 * (lo + hi) if lo <= hi else ulo
    u = min(max(ustar, 0.0), 1.0)
    return _polygon_closest(params, X0 + u * DX, Y0 + u * DY)[0] - rc, u


@_kernel
def _stadium_top(p0x: float, p0y: float, p1x: float, p1y: float, r: float, xc: float) -> float:
    """Top of the line ``x = xc`` in the set within ``r`` of the segment ``p0 -> p1`` (``-inf`` if none).

    The arithmetic is that of ``geometry._first_contact_segment`` (the upper
    offset side) and ``geometry._first_contact_point`` (the end caps).
    """
    best = -np.inf
    dx, dy = p1x - p0x, p1y - p0y
    length = np.sqrt(dx * dx + dy * dy)
    if length > 0.0:
        ex, ey = dx / length, dy / length
        nx, ny = -ey, ex
        if ny < 0.0:  # the side facing the approaching object
            nx, ny = -nx, -ny
        if ex != 0.0:
            s = (xc - p0x - r * nx) / ex
            if s > 0.0 and s < length:
                best = p0y + s * ey + r * ny
    d0 = p0x - xc
    if abs(d0) <= r:
        best = max(best, p0y + np.sqrt(r * r - d0 * d0))
    d1 = p1x - xc
    if abs(d1) <= r:
        best = max(best, p1y + np.sqrt(r * r - d1 * d1))
    return best


# ---------------------------------------------------------------------------
# the interface
# ---------------------------------------------------------------------------


@_kernel
def segment_gap(kind: int, params: np.ndarray, cx: float, cy: float, p0x: float, p0y: float,
                p1x: float, p1y: float) -> tuple[float, float]:
    """Clearance [l] of the segment ``p0 -> p1`` from the object and the closest point's parameter.

    Parameters
    ----------
    kind : int
        Shape kind (``CIRCLE``, ``ELLIPSE``, ``POLYGON``).
    params : ndarray of float64
        Shape parameters (see the module docstring).
    cx, cy : float
        Reference point of the object [l].
    p0x, p0y, p1x, p1y : float
        End points of the segment [l].

    Returns
    -------
    gap : float
        Minimum over the segment of the signed distance from the object [l];
        negative where the segment enters it (the depth of its deepest point).
    u : float
        Parameter in [0, 1] along the segment of the point attaining ``gap``
        (the middle of the stretch where the minimum is flat).
    """
    dx, dy = p1x - p0x, p1y - p0y
    if kind == CIRCLE:
        length2 = dx * dx + dy * dy
        u = ((cx - p0x) * dx + (cy - p0y) * dy) / length2
        u = min(max(u, 0.0), 1.0)
        qx, qy = p0x + u * dx - cx, p0y + u * dy - cy
        # distance from the centre less the radius
        return np.hypot(qx, qy) - params[0], u
    if kind == ELLIPSE:
        return _ellipse_segment(params, p0x - cx, p0y - cy, dx, dy)
    if kind == POLYGON:
        return _polygon_segment(params, p0x - cx, p0y - cy, dx, dy)
    raise ValueError("unknown shape kind")


@_kernel
def signed_distance(kind: int, params: np.ndarray, cx: float, cy: float, x: float,
                    y: float) -> float:
    """Signed Euclidean distance [l] of the point ``(x, y)`` from the object's boundary.

    Parameters
    ----------
    kind, params, cx, cy
        The shape and its reference point [l], as in :func:`segment_gap`.
    x, y : float
        The point [l].

    Returns
    -------
    float
        Distance from the boundary [l], negative inside the object.
    """
    if kind == CIRCLE:
        return np.hypot(x - cx, y - cy) - params[0]
    if kind == ELLIPSE:
        return _ellipse_closest(params, x - cx, y - cy)[0]
    if kind == POLYGON:
        return _polygon_closest(params, x - cx, y - cy)[0] - params[1]
    raise ValueError("unknown shape kind")


@_kernel
def outward_normal(kind: int, params: np.ndarray, cx: float, cy: float, x: float,
                   y: float) -> tuple[float, float]:
    """Outward unit normal of the object at the boundary point nearest to ``(x, y)``.

    Valid for points inside and outside; it is the gradient of
    :func:`signed_distance` wherever that is differentiable (off the ridge
    of points inside with two nearest boundary points, where one of them is
    chosen). Arguments as in :func:`signed_distance`; returns ``(nx, ny)``.
    """
    if kind == CIRCLE:
        dx, dy = x - cx, y - cy
        d = np.hypot(dx, dy)
        return dx / d, dy / d
    if kind == ELLIPSE:
        _, _, _, nx, ny = _ellipse_closest(params, x - cx, y - cy)
        return nx, ny
    if kind == POLYGON:
        _, nx, ny = _polygon_closest(params, x - cx, y - cy)
        return nx, ny
    raise ValueError("unknown shape kind")


@_kernel
def project(kind: int, params: np.ndarray, cx: float, cy: float, x: float,
            y: float) -> tuple[float, float]:
    """Boundary point [l] of the object nearest to ``(x, y)``.

    Arguments as in :func:`signed_distance`; returns ``(bx, by)``.
    """
    if kind == CIRCLE:
        nx, ny = outward_normal(kind, params, cx, cy, x, y)
        return cx + params[0] * nx, cy + params[0] * ny
    if kind == ELLIPSE:
        _, bx, by, _, _ = _ellipse_closest(params, x - cx, y - cy)
        return cx + bx, cy + by
    if kind == POLYGON:
        d, nx, ny = _polygon_closest(params, x - cx, y - cy)
        d -= params[1]
        return x - d * nx, y - d * ny
    raise ValueError("unknown shape kind")


@_kernel
def project_normal(kind: int, params: np.ndarray, cx: float, cy: float, x: float,
                   y: float) -> tuple[float, float, float, float]:
    """:func:`project` and :func:`outward_normal` of one point from one nearest-point search.

    Arguments as in :func:`signed_distance`; returns ``(bx, by, nx, ny)``, the
    values those two functions return.
    """
    if kind == CIRCLE:
        nx, ny = outward_normal(kind, params, cx, cy, x, y)
        return cx + params[0] * nx, cy + params[0] * ny, nx, ny
    if kind == ELLIPSE:
        _, bx, by, nx, ny = _ellipse_closest(params, x - cx, y - cy)
        return cx + bx, cy + by, nx, ny
    if kind == POLYGON:
        d, nx, ny = _polygon_closest(params, x - cx, y - cy)
        d -= params[1]
        return x - d * nx, y - d * ny, nx, ny
    raise ValueError("unknown shape kind")


@_kernel
def support(kind: int, params: np.ndarray, dx: float, dy: float) -> float:
    """Support function [l]: the maximum over the object of ``(p - ref) . (dx, dy)``.

    Parameters
    ----------
    kind, params
        The shape, as in :func:`segment_gap`.
    dx, dy : float
        A unit direction.
    """
    if kind == CIRCLE:
        return params[0]
    if kind == ELLIPSE:
        a, b, c, s = params[0], params[1], math.cos(params[2]), math.sin(params[2])
        return math.hypot(a * (c * dx + s * dy), b * (-s * dx + c * dy))
    if kind == POLYGON:
        m = int(params[0])
        h = -np.inf
        for k in range(m):
            h = max(h, params[2 + 2 * k] * dx + params[3 + 2 * k] * dy)
        return h + params[1]
    raise ValueError("unknown shape kind")


@_kernel
def inner_size(kind: int, params: np.ndarray) -> float:
    """Half the object's minimum width [l]: ``min over d of (support(d) + support(-d)) / 2``.

    Circle: the radius; ellipse: ``min(a, b)``; rounded polygon: the corner
    radius plus half the polygon's minimum width (attained across one of its
    edges). No larger than any half-width of the shape.
    """
    if kind == CIRCLE:
        return params[0]
    if kind == ELLIPSE:
        return min(params[0], params[1])
    if kind == POLYGON:
        m = int(params[0])
        width = np.inf
        for i in range(m):
            vx, vy, _, _, _, nx, ny = _edge(params, m, i)
            hi, lo = -np.inf, np.inf
            for k in range(m):
                w = nx * params[2 + 2 * k] + ny * params[3 + 2 * k]
                hi, lo = max(hi, w), min(lo, w)
            width = min(width, hi - lo)
        return 0.5 * width + params[1]
    raise ValueError("unknown shape kind")


@_kernel
def first_touch_height(kind: int, params: np.ndarray, xc: float, p0x: float, p0y: float,
                       p1x: float, p1y: float) -> float:
    """Height [l] of the reference point when the object, coming down ``x = xc``, first touches a segment.

    The object's reference point moves from ``y = +inf`` down the line
    ``x = xc``; the heights at which the object meets the closed segment
    ``p0 -> p1`` form an interval and this is its top (``-inf`` if the
    object never meets the segment). It is the top of the line ``x = xc`` in
    the Minkowski sum of the segment and the reflected shape.

    Circle: the arithmetic of ``geometry._first_contact_segment`` and
    ``geometry._first_contact_point`` (interior tangent point and both end
    points), so the results equal the NumPy code's. Ellipse: the upper
    tangent side of the swept ellipse and the two ellipses at the end points,
    in closed form. Rounded polygon: the segment swept by each reflected
    vertex and each reflected edge placed at both end points, all rounded by
    the corner radius, in closed form.

    Parameters
    ----------
    kind, params
        The shape, as in :func:`segment_gap`.
    xc : float
        Abscissa of the reference point's path [l].
    p0x, p0y, p1x, p1y : float
        End points of the segment [l].
    """
    if kind == CIRCLE:
        return _stadium_top(p0x, p0y, p1x, p1y, params[0], xc)
    if kind == ELLIPSE:
        a, b, ang = params[0], params[1], params[2]
        c, s = math.cos(ang), math.sin(ang)
        xm = math.hypot(c * a, s * b)  # half the ellipse's x extent
        m12 = c * s * (b * b - a * a)
        best = -np.inf
        for k in range(2):
            px, py = (p0x, p0y) if k == 0 else (p1x, p1y)
            x = xc - px
            ax = abs(x)
            if ax <= xm:
                best = max(best, py + (-m12 * x + a * b * math.sqrt((xm - ax) * (xm + ax))) / (xm * xm))
        dx, dy = p1x - p0x, p1y - p0y
        length = math.hypot(dx, dy)
        if length > 0.0:
            ex, ey = dx / length, dy / length
            nx, ny = -ey, ex
            if ny < 0.0:
                nx, ny = -nx, -ny
            if ex != 0.0:
                nX, nY = c * nx + s * ny, -s * nx + c * ny
                h = math.hypot(a * nX, b * nY)
                qX, qY = a * a * nX / h, b * b * nY / h
                qx, qy = c * qX - s * qY, s * qX + c * qY
                t = (xc - p0x - qx) / ex
                if 0.0 < t < length:
                    best = max(best, p0y + qy + t * ey)
        return best
    if kind == POLYGON:
        m = int(params[0])
        rc = params[1]
        best = -np.inf
        for k in range(m):
            j = k + 1 if k + 1 < m else 0
            vx, vy = params[2 + 2 * k], params[3 + 2 * k]
            wx, wy = params[2 + 2 * j], params[3 + 2 * j]
            best = max(best, _stadium_top(p0x - vx, p0y - vy, p1x - vx, p1y - vy, rc, xc))
            best = max(best, _stadium_top(p0x - vx, p0y - vy, p0x - wx, p0y - wy, rc, xc))
            best = max(best, _stadium_top(p1x - vx, p1y - vy, p1x - wx, p1y - wy, rc, xc))
        return best
    raise ValueError("unknown shape kind")


# ---------------------------------------------------------------------------
# Python helpers
# ---------------------------------------------------------------------------


def ellipse_params(a: float, b: float, angle: float = 0.0) -> np.ndarray:
    """Parameters of an ``ELLIPSE``, checked.

    Parameters
    ----------
    a, b : float
        Semi-axes [l] along the ellipse's own x and y axes, positive.
    angle : float
        Angle [rad] of the ellipse's own x axis from the frame's x axis.

    Returns
    -------
    ndarray
        ``(a, b, angle)``.

    Raises
    ------
    ValueError
        If a semi-axis is not positive or a value is not finite.
    """
    for name, value in (("a", a), ("b", b), ("angle", angle)):
        if not np.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")
    for name, value in (("a", a), ("b", b)):
        if value <= 0.0:
            raise ValueError(f"{name} must be positive, got {value!r}")
    return np.array([a, b, angle], dtype=float)


def polygon_params(vertices, corner_radius: float) -> np.ndarray:
    """Parameters of a rounded convex ``POLYGON``, checked.

    Parameters
    ----------
    vertices : array_like, shape (m, 2)
        Vertices [l] relative to the reference point, in order around the
        polygon (clockwise ones are reversed to counter-clockwise).
        Collinear vertices are allowed; repeated ones are not.
    corner_radius : float
        Radius [l] of the disc the polygon is rounded with, positive.

    Returns
    -------
    ndarray
        ``(m, corner_radius, x0, y0, ..., x_{m-1}, y_{m-1})``.

    Raises
    ------
    ValueError
        If there are fewer than 3 or more than :data:`MAX_POLYGON_VERTICES`
        vertices, a value is not finite, two
        consecutive vertices coincide, the polygon is not convex (or has no
        area), or ``corner_radius`` is not positive.
    """
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2:
        raise ValueError(f"vertices must have shape (m, 2), got {v.shape}")
    m = v.shape[0]
    if m < 3:
        raise ValueError(f"vertices: a polygon needs at least 3 vertices, got {m}")
    if m > MAX_POLYGON_VERTICES:
        raise ValueError(f"vertices: a polygon has at most {MAX_POLYGON_VERTICES} vertices, got {m}")
    if not np.all(np.isfinite(v)):
        raise ValueError("vertices must be finite")
    if not np.isfinite(corner_radius) or corner_radius <= 0.0:
        raise ValueError(f"corner_radius must be positive and finite, got {corner_radius!r}")
    x, y = v[:, 0], v[:, 1]
    twice_area = np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    if twice_area < 0.0:
        v = v[::-1].copy()
    edges = np.roll(v, -1, axis=0) - v
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    scale = float(np.max(np.abs(v))) or 1.0
    if np.any(lengths <= 1e-12 * scale):
        raise ValueError("vertices: consecutive vertices coincide")
    if abs(twice_area) <= 1e-12 * scale * scale:
        raise ValueError("vertices: the polygon has no area")
    e_next = np.roll(edges, -1, axis=0)
    cross = edges[:, 0] * e_next[:, 1] - edges[:, 1] * e_next[:, 0]
    dot = np.sum(edges * e_next, axis=1)
    if np.any(cross < -1e-12 * lengths * np.roll(lengths, -1)):
        raise ValueError("vertices: the polygon is not convex")
    turning = np.sum(np.arctan2(cross, dot))
    if abs(turning - 2.0 * np.pi) > 1e-6:
        raise ValueError("vertices: the polygon is not convex (it winds more than once)")
    return np.concatenate([[float(m), float(corner_radius)], v.ravel()])


def _polygon_vertices(params) -> np.ndarray:
    m = int(params[0])
    return np.asarray(params[2:2 + 2 * m], dtype=float).reshape(m, 2)


def mirrored(kind: int, params) -> np.ndarray:
    """Parameters of the shape mirrored in x (``x -> -x``).

    Circle: unchanged. Ellipse: the angle negated. Polygon: the vertices'
    x negated and their order reversed, so they stay counter-clockwise;
    padding beyond ``2 + 2 m`` entries is kept. Returns a new array.
    """
    p = np.array(params, dtype=float)
    if kind == CIRCLE:
        return p
    if kind == ELLIPSE:
        p[2] = -p[2]
        return p
    if kind == POLYGON:
        v = _polygon_vertices(p)[::-1] * np.array([-1.0, 1.0])
        p[2:2 + 2 * v.shape[0]] = v.ravel()
        return p
    raise ValueError(f"unknown shape kind {kind!r}")


def outline(kind: int, params, n: int = 256) -> np.ndarray:
    """``n`` points [l] of the boundary, counter-clockwise, relative to the reference point.

    Circle and ellipse: equally spaced in the angle parameter. Rounded
    polygon: equally spaced in arc length along the straight sides and the
    corner arcs. For figures and meshes.

    Returns
    -------
    ndarray, shape (n, 2)
    """
    p = np.asarray(params, dtype=float)
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    if kind == CIRCLE:
        return p[0] * np.stack([np.cos(t), np.sin(t)], axis=-1)
    if kind == ELLIPSE:
        a, b, ang = p[0], p[1], p[2]
        c, s = np.cos(ang), np.sin(ang)
        X, Y = a * np.cos(t), b * np.sin(t)
        return np.stack([c * X - s * Y, s * X + c * Y], axis=-1)
    if kind == POLYGON:
        v = _polygon_vertices(p)
        rc = p[1]
        m = v.shape[0]
        e = np.roll(v, -1, axis=0) - v
        lengths = np.hypot(e[:, 0], e[:, 1])
        normal_angle = np.arctan2(-e[:, 0], e[:, 1])  # outward normal (ey, -ex)
        # piece 2k: the arc at vertex k from the normal of edge k-1 to that of edge k;
        # piece 2k+1: the straight side along edge k
        start = np.roll(normal_angle, 1)
        sweep = np.mod(normal_angle - start, 2.0 * np.pi)
        piece = np.empty(2 * m)
        piece[0::2] = rc * sweep
        piece[1::2] = lengths
        ends = np.cumsum(piece)
        sample = np.arange(n) * (ends[-1] / n)
        idx = np.minimum(np.searchsorted(ends, sample, side="right"), 2 * m - 1)
        local = sample - (ends[idx] - piece[idx])
        out = np.empty((n, 2))
        for q in range(n):
            k, i = divmod(int(idx[q]), 2)
            if i == 0:
                phi = start[k] + (local[q] / rc if rc > 0 else 0.0)
                out[q] = v[k] + rc * np.array([np.cos(phi), np.sin(phi)])
            else:
                nrm = np.array([np.cos(normal_angle[k]), np.sin(normal_angle[k])])
                out[q] = v[k] + rc * nrm + (local[q] / lengths[k]) * e[k]
        return out
    raise ValueError(f"unknown shape kind {kind!r}")


def circumradius(kind: int, params) -> float:
    """Largest distance [l] of a point of the shape from the reference point."""
    p = np.asarray(params, dtype=float)
    if kind == CIRCLE:
        return float(p[0])
    if kind == ELLIPSE:
        return float(max(p[0], p[1]))
    if kind == POLYGON:
        v = _polygon_vertices(p)
        return float(np.max(np.hypot(v[:, 0], v[:, 1])) + p[1])
    raise ValueError(f"unknown shape kind {kind!r}")


def area(kind: int, params) -> float:
    """Area [l^2] of the shape; a rounded polygon's is its polygon's + perimeter * rc + pi rc^2."""
    p = np.asarray(params, dtype=float)
    if kind == CIRCLE:
        return float(np.pi * p[0] ** 2)
    if kind == ELLIPSE:
        return float(np.pi * p[0] * p[1])
    if kind == POLYGON:
        v = _polygon_vertices(p)
        rc = p[1]
        x, y = v[:, 0], v[:, 1]
        poly = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        e = np.roll(v, -1, axis=0) - v
        perimeter = np.sum(np.hypot(e[:, 0], e[:, 1]))
        return float(poly + perimeter * rc + np.pi * rc**2)
    raise ValueError(f"unknown shape kind {kind!r}")
