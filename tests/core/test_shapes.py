"""Object shapes (core.shapes): circle, ellipse and rounded convex polygon behind one interface."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

from underact.core import geometry as geo
from underact.core import shapes

C, E, P = shapes.CIRCLE, shapes.ELLIPSE, shapes.POLYGON
RNG_SEED = 20110601
GOLD = (math.sqrt(5.0) - 1.0) / 2.0


# --------------------------------------------------------------------------
# independent references
# --------------------------------------------------------------------------


@numba.njit
def old_segment_gap(params, cx, cy, p0x, p0y, p1x, p1y):
    """The circle's segment_gap before shapes had kinds (verbatim)."""
    dx, dy = p1x - p0x, p1y - p0y
    length2 = dx * dx + dy * dy
    u = ((cx - p0x) * dx + (cy - p0y) * dy) / length2
    u = min(max(u, 0.0), 1.0)
    qx, qy = p0x + u * dx - cx, p0y + u * dy - cy
    return np.hypot(qx, qy) - params[0], u


@numba.njit
def old_outward_normal(params, cx, cy, x, y):
    dx, dy = x - cx, y - cy
    d = np.hypot(dx, dy)
    return dx / d, dy / d


@numba.njit
def old_project(params, cx, cy, x, y):
    nx, ny = old_outward_normal(params, cx, cy, x, y)
    return cx + params[0] * nx, cy + params[0] * ny


def golden_min(f, lo, hi, iters=200):
    """Minimum of a unimodal function on [lo, hi] by golden-section search: (x, f(x))."""
    a, b = lo, hi
    x1, x2 = b - GOLD * (b - a), a + GOLD * (b - a)
    f1, f2 = f(x1), f(x2)
    for _ in range(iters):
        if b - a <= 1e-15 * max(1.0, abs(a), abs(b)):
            break
        if f1 <= f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - GOLD * (b - a)
            f1 = f(x1)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + GOLD * (b - a)
            f2 = f(x2)
    x = 0.5 * (a + b)
    return x, f(x)


def ellipse_brute_distance(params, x, y, n=4000):
    """Signed distance from an ellipse by dense sampling of its parametric boundary, refined."""
    a, b, ang = params
    c, s = math.cos(ang), math.sin(ang)
    X, Y = c * x + s * y, -s * x + c * y

    def d2(t):
        return (X - a * math.cos(t)) ** 2 + (Y - b * math.sin(t)) ** 2

    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    k = int(np.argmin((X - a * np.cos(t)) ** 2 + (Y - b * np.sin(t)) ** 2))
    h = 2.0 * np.pi / n
    _, best = golden_min(d2, t[k] - h, t[k] + h)
    d = math.sqrt(best)
    return -d if (X / a) ** 2 + (Y / b) ** 2 < 1.0 else d


def polygon_brute_distance(params, x, y):
    """Signed distance from a rounded polygon, from point-to-edge distances (NumPy)."""
    m = int(params[0])
    v = np.asarray(params[2:2 + 2 * m]).reshape(m, 2)
    w = np.roll(v, -1, axis=0)
    e = w - v
    t = np.clip(((x - v[:, 0]) * e[:, 0] + (y - v[:, 1]) * e[:, 1]) / np.sum(e * e, axis=1), 0, 1)
    d = np.min(np.hypot(x - v[:, 0] - t * e[:, 0], y - v[:, 1] - t * e[:, 1]))
    inside = np.all(e[:, 0] * (y - v[:, 1]) - e[:, 1] * (x - v[:, 0]) >= 0.0)
    return (-d if inside else d) - params[1]


def brute_segment_min(kind, params, p0, p1, n=2001):
    """Minimum of signed_distance along a segment: dense samples, then golden section (it is convex)."""
    u = np.linspace(0.0, 1.0, n)

    def f(s):
        return shapes.signed_distance(kind, params, 0.0, 0.0, p0[0] + s * (p1[0] - p0[0]),
                                      p0[1] + s * (p1[1] - p0[1]))

    vals = np.array([f(s) for s in u])
    k = int(np.argmin(vals))
    s, best = golden_min(f, u[max(k - 1, 0)], u[min(k + 1, n - 1)])
    if vals[k] < best:
        s, best = u[k], vals[k]
    return best, s, vals.min()


def brute_first_touch(kind, params, xc, p0, p1):
    """Top of {y : segment_gap(y) <= 0} by golden section (the gap is convex in y) and bisection.

    Returns ``(y, slope)`` with the gap's slope in y just above the top (``-inf`` if it never touches).
    """
    def g(y):
        return shapes.segment_gap(kind, params, xc, y, p0[0], p0[1], p1[0], p1[1])[0]

    reach = shapes.circumradius(kind, params) + 1.0
    hi = max(p0[1], p1[1]) + reach
    y_min, g_min = golden_min(g, min(p0[1], p1[1]) - reach, hi)
    if g_min > 0.0:
        return -np.inf, 0.0
    lo = y_min
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if g(mid) > 0.0:
            hi = mid
        else:
            lo = mid
    return lo, (g(lo + 1e-7) - g(lo)) / 1e-7


def unit_square(rc):
    return shapes.polygon_params([[0.5, -0.5], [0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5]], rc)


# --------------------------------------------------------------------------
# strategies
# --------------------------------------------------------------------------

coords = st.floats(-2.5, 2.5, allow_nan=False, allow_infinity=False)
points = st.tuples(coords, coords)
ellipses = st.builds(shapes.ellipse_params, st.floats(0.05, 2.0), st.floats(0.05, 2.0),
                     st.floats(-4.0, 4.0))


@st.composite
def polygons(draw):
    """Convex hulls of random grid points, rounded."""
    pts = draw(st.lists(st.tuples(st.integers(-15, 15), st.integers(-15, 15)), min_size=3,
                        max_size=12, unique=True))
    pts = np.array(pts, dtype=float) / 10.0
    try:
        hull = ConvexHull(pts)
    except QhullError:
        assume(False)
    assume(hull.volume > 0.02)
    rc = draw(st.floats(1e-3, 0.4))
    return shapes.polygon_params(pts[hull.vertices], rc)


shapes_any = st.one_of(
    st.tuples(st.just(C), st.builds(lambda r: np.array([r]), st.floats(0.05, 2.0))),
    st.tuples(st.just(E), ellipses),
    st.tuples(st.just(P), polygons()),
)
non_circles = st.one_of(st.tuples(st.just(E), ellipses), st.tuples(st.just(P), polygons()))
segments = st.tuples(points, points).filter(lambda s: math.dist(*s) > 0.05)
HSET = settings(max_examples=150, deadline=None)


# --------------------------------------------------------------------------
# the circle is unchanged
# --------------------------------------------------------------------------


def test_circle_unchanged_bit_for_bit():
    """segment_gap, outward_normal and project of the circle equal the formulas they had before."""
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(2000):
        r = np.array([rng.uniform(0.05, 1.5)])
        cx, cy, p0x, p0y, p1x, p1y, x, y = rng.uniform(-2.0, 2.0, 8)
        assert shapes.segment_gap(C, r, cx, cy, p0x, p0y, p1x, p1y) == old_segment_gap(
            r, cx, cy, p0x, p0y, p1x, p1y)
        assert shapes.outward_normal(C, r, cx, cy, x, y) == old_outward_normal(r, cx, cy, x, y)
        assert shapes.project(C, r, cx, cy, x, y) == old_project(r, cx, cy, x, y)


def test_circle_first_touch_equals_geometry_bit_for_bit():
    """first_touch_height of the circle is the NumPy first-contact code's value exactly:
    the max over the interior tangent point and both end points."""
    rng = np.random.default_rng(RNG_SEED + 1)
    n = 4000
    p0 = rng.uniform(-1.5, 1.5, (n, 2))
    p1 = rng.uniform(-1.5, 1.5, (n, 2))
    p1[:200, 0] = p0[:200, 0]  # vertical segments
    p1[200:400, 1] = p0[200:400, 1]  # horizontal segments
    xc = rng.uniform(-1.5, 1.5, n)
    r = rng.uniform(0.05, 1.0, n)
    ref = np.max(np.stack([geo._first_contact_segment(p0, p1, xc, r),
                           geo._first_contact_point(p0, xc, r),
                           geo._first_contact_point(p1, xc, r)]), axis=0)
    got = np.array([shapes.first_touch_height(C, np.array([r[i]]), xc[i], *p0[i], *p1[i])
                    for i in range(n)])
    assert np.isfinite(ref).sum() > n // 2
    assert np.array_equal(got, ref)


# --------------------------------------------------------------------------
# ellipse with a == b is the circle
# --------------------------------------------------------------------------


@pytest.mark.parametrize("angle", [0.0, 0.3, -1.2, np.pi / 2, 2.9])
def test_round_ellipse_is_the_circle(angle):
    """Every function of an ellipse with a == b equals the circle's to 1e-12, at any angle."""
    rng = np.random.default_rng(RNG_SEED + 2)
    for _ in range(300):
        r = rng.uniform(0.1, 1.5)
        circ, ell = np.array([r]), shapes.ellipse_params(r, r, angle)
        cx, cy, x, y, p0x, p0y, p1x, p1y, xc = rng.uniform(-2.0, 2.0, 9)
        assume_far = math.hypot(x - cx, y - cy) > 1e-3
        if assume_far:
            assert shapes.signed_distance(E, ell, cx, cy, x, y) == pytest.approx(
                shapes.signed_distance(C, circ, cx, cy, x, y), abs=1e-12)
            assert shapes.outward_normal(E, ell, cx, cy, x, y) == pytest.approx(
                shapes.outward_normal(C, circ, cx, cy, x, y), abs=1e-12)
            assert shapes.project(E, ell, cx, cy, x, y) == pytest.approx(
                shapes.project(C, circ, cx, cy, x, y), abs=1e-12)
        assert shapes.segment_gap(E, ell, cx, cy, p0x, p0y, p1x, p1y) == pytest.approx(
            shapes.segment_gap(C, circ, cx, cy, p0x, p0y, p1x, p1y), abs=1e-12)
        d = rng.normal(size=2)
        d /= np.hypot(*d)
        assert shapes.support(E, ell, *d) == pytest.approx(shapes.support(C, circ, *d), abs=1e-12)
        assert shapes.inner_size(E, ell) == shapes.inner_size(C, circ)
        ye = shapes.first_touch_height(E, ell, xc, p0x, p0y, p1x, p1y)
        yc = shapes.first_touch_height(C, circ, xc, p0x, p0y, p1x, p1y)
        if np.isinf(yc):
            assert ye == yc
        elif abs(abs(xc - p0x) - r) > 1e-3 and abs(abs(xc - p1x) - r) > 1e-3:
            # away from the vertical tangents, where the height is ill-conditioned
            assert ye == pytest.approx(yc, abs=1e-12)


# --------------------------------------------------------------------------
# a unit square, by hand
# --------------------------------------------------------------------------


@pytest.mark.parametrize("rc", [1e-6, 0.25])
def test_unit_square_point_queries(rc):
    """Square of side 1 centred on the reference point, rounded by rc.

    * (2, 0.3): beyond the right side (x = 0.5) -> sd = 1.5 - rc, normal (1, 0),
      projection (0.5 + rc, 0.3).
    * (2, 2): nearest the corner (0.5, 0.5) at 1.5 sqrt 2 -> sd = 1.5 sqrt 2 - rc,
      normal (1, 1)/sqrt 2, projection (0.5, 0.5) + rc (1, 1)/sqrt 2.
    * (0.1, 0.3) inside: the top side is 0.2 away -> sd = -(0.2 + rc), normal (0, 1),
      projection (0.1, 0.5 + rc).
    * Support: (1, 0) -> 0.5 + rc; (1, 1)/sqrt 2 -> 1/sqrt 2 + rc. Inner size (half the
      width) 0.5 + rc; circumradius sqrt(1/2) + rc; area 1 + 4 rc + pi rc^2.
    The reference point is moved to (cx, cy) = (0.3, -0.7) and the queries with it.
    """
    sq = unit_square(rc)
    cx, cy = 0.3, -0.7
    s2 = math.sqrt(2.0)
    cases = [((2.0, 0.3), 1.5 - rc, (1.0, 0.0), (0.5 + rc, 0.3)),
             ((2.0, 2.0), 1.5 * s2 - rc, (1 / s2, 1 / s2), (0.5 + rc / s2, 0.5 + rc / s2)),
             ((0.1, 0.3), -(0.2 + rc), (0.0, 1.0), (0.1, 0.5 + rc)),
             ((-0.45, -0.1), -(0.05 + rc), (-1.0, 0.0), (-0.5 - rc, -0.1))]
    for (x, y), sd, n, b in cases:
        assert shapes.signed_distance(P, sq, cx, cy, x + cx, y + cy) == pytest.approx(sd, abs=1e-14)
        assert shapes.outward_normal(P, sq, cx, cy, x + cx, y + cy) == pytest.approx(n, abs=1e-14)
        bx, by = shapes.project(P, sq, cx, cy, x + cx, y + cy)
        assert (bx - cx, by - cy) == pytest.approx(b, abs=1e-14)
    assert shapes.support(P, sq, 1.0, 0.0) == pytest.approx(0.5 + rc, abs=1e-15)
    assert shapes.support(P, sq, 0.0, -1.0) == pytest.approx(0.5 + rc, abs=1e-15)
    assert shapes.support(P, sq, 1 / s2, 1 / s2) == pytest.approx(1 / s2 + rc, abs=1e-15)
    assert shapes.inner_size(P, sq) == pytest.approx(0.5 + rc, abs=1e-15)
    assert shapes.circumradius(P, sq) == pytest.approx(math.sqrt(0.5) + rc, abs=1e-15)
    assert shapes.area(P, sq) == pytest.approx(1.0 + 4.0 * rc + np.pi * rc**2, abs=1e-14)


@pytest.mark.parametrize("rc", [1e-6, 0.25])
def test_unit_square_segment_gaps(rc):
    """Segments against the unit square rounded by rc (reference point at the origin).

    * (-2, 1) -> (2, 1): parallel to the top side, 0.5 above it: gap 0.5 - rc; the
      minimum is flat over x in [-0.5, 0.5], whose middle x = 0 is u = 0.5.
    * (-2, 1) -> (2, 1.4): the line n.x = c with n = (-0.1, 1)/sqrt 1.01, c = 1.2/sqrt 1.01;
      the support vertex towards it is (-0.5, 0.5) at n.v = 0.55/sqrt 1.01, so the gap is
      0.65/sqrt 1.01 - rc at that vertex's projection u = (1.5*4 - 0.5*0.4)/16.16 = 5.8/16.16.
    * (1.5, 0) -> (0, 1.5): the line x + y = 1.5 is 0.5/sqrt 2 from the corner (0.5, 0.5),
      gap 0.5/sqrt 2 - rc at the middle, u = 0.5.
    * (1, 0) -> (0, 1): through the corner: gap -rc at u = 0.5.
    * (-1, -1) -> (1, 1): through the centre, the deepest point: gap -(0.5 + rc), u = 0.5.
    * (-2, 0.3) -> (0, 0.3): inside, the top side is the nearest (0.2) for x in [-0.3, 0.3];
      the flat minimum over x in [-0.3, 0] has its middle at x = -0.15, u = 0.925;
      gap -(0.2 + rc).
    * (0.7, 2) -> (0.7, 3): above the right side's line, nearest the corner (0.5, 0.5):
      distance hypot(0.2, 1.5), at u = 0.
    """
    sq = unit_square(rc)
    s2 = math.sqrt(2.0)
    cases = [((-2.0, 1.0), (2.0, 1.0), 0.5 - rc, 0.5),
             ((-2.0, 1.0), (2.0, 1.4), 0.65 / math.sqrt(1.01) - rc, 5.8 / 16.16),
             ((1.5, 0.0), (0.0, 1.5), 0.5 / s2 - rc, 0.5),
             ((1.0, 0.0), (0.0, 1.0), -rc, 0.5),
             ((-1.0, -1.0), (1.0, 1.0), -(0.5 + rc), 0.5),
             ((-2.0, 0.3), (0.0, 0.3), -(0.2 + rc), 0.925),
             ((0.7, 2.0), (0.7, 3.0), math.hypot(0.2, 1.5) - rc, 0.0)]
    for p0, p1, gap, u in cases:
        g, v = shapes.segment_gap(P, sq, 0.0, 0.0, *p0, *p1)
        assert g == pytest.approx(gap, abs=1e-14), (p0, p1)
        assert v == pytest.approx(u, abs=1e-14), (p0, p1)
        # the same from the reversed segment
        g, v = shapes.segment_gap(P, sq, 0.0, 0.0, *p1, *p0)
        assert g == pytest.approx(gap, abs=1e-14)
        assert v == pytest.approx(1.0 - u, abs=1e-14)


@pytest.mark.parametrize("rc", [1e-6, 0.25])
def test_unit_square_first_touch(rc):
    """The unit square rounded by rc coming down x = xc.

    * onto the floor (-1, 0) -> (1, 0) at xc = 0 or 1.2: its bottom (y = -0.5 - rc
      below the reference point) lands flat: height 0.5 + rc (at xc = 1.2 the bottom
      spans x in [0.7, 1.7], which holds the end point (1, 0)).
    * at xc = 1.6 with rc = 0.25: the floor's end (1, 0) meets the lower-left corner arc
      (centre (-0.5, -0.5), local abscissa x = -0.6): height 0.5 + sqrt(rc^2 - 0.1^2).
    * at xc = 1.5 + rc + 0.01: it passes the floor: -inf.
    * onto the 45 deg segment (0, 0) -> (1, 1) at xc = 0: the lower-right corner arc is
      tangent to y = x when its centre (0.5, y - 0.5) is rc above the line: y = 1 + sqrt 2 rc.
    """
    sq = unit_square(rc)
    assert shapes.first_touch_height(P, sq, 0.0, -1.0, 0.0, 1.0, 0.0) == pytest.approx(0.5 + rc, abs=1e-14)
    assert shapes.first_touch_height(P, sq, 1.2, -1.0, 0.0, 1.0, 0.0) == pytest.approx(0.5 + rc, abs=1e-14)
    if rc > 0.1:
        assert shapes.first_touch_height(P, sq, 1.6, -1.0, 0.0, 1.0, 0.0) == pytest.approx(
            0.5 + math.sqrt(rc**2 - 0.01), abs=1e-14)
    assert shapes.first_touch_height(P, sq, 1.51 + rc, -1.0, 0.0, 1.0, 0.0) == -np.inf
    assert shapes.first_touch_height(P, sq, 0.0, 0.0, 0.0, 1.0, 1.0) == pytest.approx(
        1.0 + math.sqrt(2.0) * rc, abs=1e-14)


# --------------------------------------------------------------------------
# properties on random shapes
# --------------------------------------------------------------------------


@HSET
@given(ellipses, points)
def test_ellipse_distance_against_brute_force(ell, p):
    """Eberly's distance equals a dense-sampled, refined distance to 1e-12, inside and outside."""
    assert shapes.signed_distance(E, ell, 0.0, 0.0, *p) == pytest.approx(
        ellipse_brute_distance(ell, *p), abs=1e-12)


def test_ellipse_distance_hard_points():
    """Points on the axes, on the ridge, on and next to the boundary of eccentric ellipses."""
    for a, b in ((1.0, 0.4), (0.4, 1.0), (2.0, 0.05), (1.0, 1.0 - 1e-9)):
        ell = shapes.ellipse_params(a, b, 0.7)
        c, s = math.cos(0.7), math.sin(0.7)
        A, B = max(a, b), min(a, b)
        local = [(0.0, 0.0), (0.3 * A, 0.0), (0.3 * A, 1e-12), (A, 0.0), (A + 1e-13, 1e-300),
                 (0.0, 0.5 * B), (1e-14, B), (2.0 * A, 3.0 * B), (0.99 * A, 1e-9),
                 (A * math.cos(1.0), B * math.sin(1.0) * (1 + 1e-15))]
        for X, Y in local:
            if a < b:
                X, Y = -Y, X  # the major axis is the ellipse's own y axis
            x, y = c * X - s * Y, s * X + c * Y
            assert shapes.signed_distance(E, ell, 0.0, 0.0, x, y) == pytest.approx(
                ellipse_brute_distance(ell, x, y, n=20000), abs=1e-12), (a, b, X, Y)


@HSET
@given(polygons(), points)
def test_polygon_distance_against_brute_force(poly, p):
    assert shapes.signed_distance(P, poly, 0.0, 0.0, *p) == pytest.approx(
        polygon_brute_distance(poly, *p), abs=1e-13)


@HSET
@given(shapes_any, points, points)
@example((P, np.array([3.0, 0.25, 0.0, 0.3, 0.3, 0.3, 0.0, 0.5])), (0.0, 0.0), (0.0, 0.25))  # below a corner
def test_normal_is_the_gradient_and_projection_is_nearest(shape, ref, p):
    """outward_normal is the finite-difference gradient of signed_distance (off the inner ridge);
    project(p) is on the boundary and p - project(p) is sd(p) times the normal."""
    kind, params = shape
    x, y = p
    assume(math.hypot(x - ref[0], y - ref[1]) > 1e-3)  # the circle's normal is undefined at its centre
    sd = shapes.signed_distance(kind, params, *ref, x, y)
    nx, ny = shapes.outward_normal(kind, params, *ref, x, y)
    assert math.hypot(nx, ny) == pytest.approx(1.0, abs=1e-14)
    bx, by = shapes.project(kind, params, *ref, x, y)
    assert shapes.signed_distance(kind, params, *ref, bx, by) == pytest.approx(0.0, abs=1e-12)
    assert x - bx == pytest.approx(sd * nx, abs=1e-12)
    assert y - by == pytest.approx(sd * ny, abs=1e-12)
    h = 1e-6
    near = [shapes.outward_normal(kind, params, *ref, x + ex, y + ey)
            for ex, ey in ((h, 0), (-h, 0), (0, h), (0, -h))]
    spread = max(abs(qx - nx) + abs(qy - ny) for qx, qy in near)
    assume(spread < 1e-4)  # off the inner ridge, where the gradient jumps
    gx = (shapes.signed_distance(kind, params, *ref, x + h, y)
          - shapes.signed_distance(kind, params, *ref, x - h, y)) / (2 * h)
    gy = (shapes.signed_distance(kind, params, *ref, x, y + h)
          - shapes.signed_distance(kind, params, *ref, x, y - h)) / (2 * h)
    # a central difference is the gradient's mean over [p - h, p + h]: within its spread there
    # (the gradient is only Lipschitz where a side meets a rounded corner)
    assert (gx, gy) == pytest.approx((nx, ny), abs=1e-7 + spread)


@HSET
@given(shapes_any, points, points)
def test_project_normal_is_project_and_outward_normal(shape, ref, p):
    """project_normal returns exactly what project and outward_normal return (one search for both)."""
    kind, params = shape
    both = np.array(shapes.project_normal(kind, params, *ref, *p))
    each = np.array(shapes.project(kind, params, *ref, *p) + shapes.outward_normal(kind, params, *ref, *p))
    assert np.array_equal(both, each, equal_nan=True)  # NaN at a circle's centre
    assert np.array_equal(np.signbit(both), np.signbit(each))


@HSET
@given(shapes_any, segments)
def test_segment_gap_is_the_minimum_along_the_segment(shape, seg):
    """segment_gap equals a dense brute-force minimum of signed_distance along the segment,
    and signed_distance at its u is its gap."""
    kind, params = shape
    p0, p1 = seg
    gap, u = shapes.segment_gap(kind, params, 0.0, 0.0, *p0, *p1)
    assert 0.0 <= u <= 1.0
    best, _, sampled = brute_segment_min(kind, params, p0, p1)
    assert gap <= sampled + 1e-13
    assert gap == pytest.approx(best, abs=1e-12)
    at_u = shapes.signed_distance(kind, params, 0.0, 0.0, p0[0] + u * (p1[0] - p0[0]),
                                  p0[1] + u * (p1[1] - p0[1]))
    assert at_u == pytest.approx(gap, abs=1e-12)


@HSET
@given(shapes_any, segments, coords)
def test_first_touch_height_by_bisection(shape, seg, xc):
    """first_touch_height is where the gap, as the object comes down, first reaches 0:
    a bisection in y on segment_gap finds the same height; the gap there is 0 and
    positive just above."""
    kind, params = shape
    p0, p1 = seg
    y = shapes.first_touch_height(kind, params, xc, *p0, *p1)
    y_ref, slope = brute_first_touch(kind, params, xc, p0, p1)
    if np.isinf(y_ref) or np.isinf(y):
        # never touches (allow a graze within 1e-12 to count either way)
        other = y_ref if np.isinf(y) else y
        if np.isfinite(other):
            assert shapes.segment_gap(kind, params, xc, other, *p0, *p1)[0] > -1e-12
        return
    assert shapes.segment_gap(kind, params, xc, y, *p0, *p1)[0] == pytest.approx(0.0, abs=1e-12)
    assert shapes.segment_gap(kind, params, xc, y + 1e-6, *p0, *p1)[0] > 0.0
    if slope > 1e-3:
        assert y == pytest.approx(y_ref, abs=1e-11 / min(1.0, slope))
    elif abs(y - y_ref) > 1e-6:
        # a graze along a side (a circle tangent to a whole segment): the gap is zero to
        # round-off between the two heights, so the reference's bisection stops anywhere
        # in it; both are heights of contact, and y is the top one (asserted above)
        between = np.linspace(min(y, y_ref), max(y, y_ref), 7)
        assert max(abs(shapes.segment_gap(kind, params, xc, t, *p0, *p1)[0]) for t in between) <= 1e-12


@HSET
@given(shapes_any, points, segments, coords)
def test_mirrored_shape(shape, p, seg, xc):
    """The mirrored shape seen at (-x, y) is the shape seen at (x, y)."""
    kind, params = shape
    mir = shapes.mirrored(kind, params)
    x, y = p
    assert shapes.signed_distance(kind, mir, 0.0, 0.0, -x, y) == pytest.approx(
        shapes.signed_distance(kind, params, 0.0, 0.0, x, y), abs=1e-13)
    if shapes.signed_distance(kind, params, 0.0, 0.0, x, y) > 1e-6:  # a unique nearest point
        nx, ny = shapes.outward_normal(kind, params, 0.0, 0.0, x, y)
        mx, my = shapes.outward_normal(kind, mir, 0.0, 0.0, -x, y)
        assert (mx, my) == pytest.approx((-nx, ny), abs=1e-9)
    (a0, a1), (b0, b1) = seg
    assert shapes.segment_gap(kind, mir, 0.0, 0.0, -a0, a1, -b0, b1)[0] == pytest.approx(
        shapes.segment_gap(kind, params, 0.0, 0.0, a0, a1, b0, b1)[0], abs=1e-13)
    assert shapes.support(kind, mir, -0.6, 0.8) == pytest.approx(
        shapes.support(kind, params, 0.6, 0.8), abs=1e-14)
    assert shapes.inner_size(kind, mir) == pytest.approx(shapes.inner_size(kind, params), abs=1e-14)
    assert shapes.mirrored(kind, mir) == pytest.approx(params, abs=0.0)
    ym = shapes.first_touch_height(kind, mir, -xc, -a0, a1, -b0, b1)
    yo = shapes.first_touch_height(kind, params, xc, a0, a1, b0, b1)
    if np.isfinite(yo) and np.isfinite(ym):
        assert shapes.segment_gap(kind, params, xc, ym, a0, a1, b0, b1)[0] == pytest.approx(0.0, abs=1e-12)


#: Shapes of the outline test: a fifth of the hypothesis profile's count (20 in the default
#: suite, 200 with the slow tests); each traces a 4096-point outline point by point.
OUTLINE_EXAMPLES = settings.default.max_examples // 5


@settings(max_examples=OUTLINE_EXAMPLES, deadline=None)
@given(shapes_any)
def test_outline_support_size_area(shape):
    """The outline is on the boundary and counter-clockwise; support, inner_size, circumradius
    and area agree with it (an inscribed polygon: within its sampling error, never beyond)."""
    kind, params = shape
    ring = shapes.outline(kind, params, n=4096)
    assert ring.shape == (4096, 2)
    sd = [shapes.signed_distance(kind, params, 0.0, 0.0, x, y) for x, y in ring]
    assert np.max(np.abs(sd)) < 1e-12
    x, y = ring[:, 0], ring[:, 1]
    signed_area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert 0.0 < signed_area <= shapes.area(kind, params) + 1e-12
    assert signed_area == pytest.approx(shapes.area(kind, params), rel=1e-3)
    radius = shapes.circumradius(kind, params)
    assert radius - 1e-3 <= np.max(np.hypot(x, y)) <= radius + 1e-12
    ang = np.linspace(0.0, 2.0 * np.pi, 4000, endpoint=False)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    h = np.array([shapes.support(kind, params, *di) for di in d])
    reach = np.max(d @ ring.T, axis=1)
    assert np.all(reach <= h + 1e-12)
    assert np.all(h - reach <= 1e-3)
    half_widths = 0.5 * (h[:2000] + h[2000:])  # the minimum has a kink: sampled to ~ diameter * 1.6e-3
    inner = shapes.inner_size(kind, params)
    assert np.min(half_widths) - 1e-2 <= inner <= np.min(half_widths) + 1e-12


@HSET
@given(polygons(), points, segments)
def test_polygon_padding_is_ignored(poly, p, seg):
    """Trailing padding (NaN) beyond 2 + 2 m entries changes nothing."""
    padded = np.concatenate([poly, np.full(7, np.nan)])
    for f, args in ((shapes.signed_distance, p), (shapes.outward_normal, p), (shapes.project, p),
                    (shapes.segment_gap, (*seg[0], *seg[1]))):
        assert f(P, padded, 0.1, -0.2, *args) == f(P, poly, 0.1, -0.2, *args)
    assert shapes.first_touch_height(P, padded, 0.3, *seg[0], *seg[1]) == shapes.first_touch_height(
        P, poly, 0.3, *seg[0], *seg[1])
    assert shapes.support(P, padded, 0.6, -0.8) == shapes.support(P, poly, 0.6, -0.8)
    assert shapes.inner_size(P, padded) == shapes.inner_size(P, poly)
    mir = shapes.mirrored(P, padded)
    assert mir.shape == padded.shape and np.all(np.isnan(mir[len(poly):]))


# --------------------------------------------------------------------------
# flat sides: a stable minimiser
# --------------------------------------------------------------------------


def test_nearly_parallel_segment_minimiser():
    """A link nearly parallel to a flat side: the minimiser is the side's end nearer the link,
    exactly (no search noise), and switches only when the tilt changes sign; for a thin
    ellipse the minimiser is the projection of its tangent point, smooth in the tilt."""
    sq = unit_square(0.05)
    for tilt in (1e-9, 1e-6, 1e-3):
        # over the top side (y = 0.5), from x = -2 to 2, sloping up to the right:
        # the nearest vertex is (-0.5, 0.5), projected at u = 1.5/4 (to O(tilt))
        g, u = shapes.segment_gap(P, sq, 0.0, 0.0, -2.0, 0.9, 2.0, 0.9 + 4.0 * tilt)
        assert u == pytest.approx(((1.5 * 4.0) + (-0.4 * 4.0 * tilt)) / (16.0 + 16.0 * tilt**2), abs=1e-15)
        g, u = shapes.segment_gap(P, sq, 0.0, 0.0, -2.0, 0.9 + 4.0 * tilt, 2.0, 0.9)
        # ... sloping down: the nearest vertex is (0.5, 0.5)
        assert u == pytest.approx((2.5 * 4.0 + (0.4 + 4.0 * tilt) * 4.0 * tilt) / (16.0 + 16.0 * tilt**2),
                                  abs=1e-15)
    ell = shapes.ellipse_params(2.0, 0.05, 0.0)
    us = [shapes.segment_gap(E, ell, 0.0, 0.0, -3.0, 0.1 - t, 3.0, 0.1 + t)[1]
          for t in np.linspace(-1e-3, 1e-3, 41)]
    assert np.all(np.diff(us) < 0.0)  # the tangent point moves smoothly along the long side
    assert np.max(np.abs(np.diff(us, 2))) < 1e-6


# --------------------------------------------------------------------------
# constructors
# --------------------------------------------------------------------------


def test_polygon_params_checks_and_orders():
    sq = [[0.5, -0.5], [0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5]]
    ccw = shapes.polygon_params(sq, 0.1)
    cw = shapes.polygon_params(sq[::-1], 0.1)
    assert ccw[0] == 4 and ccw[1] == 0.1
    for kind_params in (ccw, cw):
        v = kind_params[2:].reshape(4, 2)
        x, y = v[:, 0], v[:, 1]
        assert np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0.0
    assert shapes.signed_distance(P, cw, 0, 0, 0.7, 0.2) == pytest.approx(0.1, abs=1e-15)
    with pytest.raises(ValueError, match="vertices"):
        shapes.polygon_params([[0, 0], [1, 0]], 0.1)
    with pytest.raises(ValueError, match="vertices"):
        shapes.polygon_params([[0, 0], [2, 0], [1, 0.2], [2, 2], [0, 2]], 0.1)  # a dent
    with pytest.raises(ValueError, match="vertices"):  # a pentagram turns left at every vertex
        star = [[math.cos(4 * np.pi * k / 5), math.sin(4 * np.pi * k / 5)] for k in range(5)]
        shapes.polygon_params(star, 0.1)
    with pytest.raises(ValueError, match="vertices"):
        shapes.polygon_params([[0, 0], [1, 0], [1, 0], [0, 1]], 0.1)
    with pytest.raises(ValueError, match="vertices"):
        shapes.polygon_params([[0, 0], [1, np.nan], [0, 1]], 0.1)
    for bad in (0.0, -0.1, np.inf):
        with pytest.raises(ValueError, match="corner_radius"):
            shapes.polygon_params(sq, bad)


def test_ellipse_params_checks():
    assert list(shapes.ellipse_params(1.0, 0.5, 0.2)) == [1.0, 0.5, 0.2]
    for name, args in (("a", (0.0, 1.0, 0.0)), ("b", (1.0, -1.0, 0.0)), ("angle", (1.0, 1.0, np.nan))):
        with pytest.raises(ValueError, match=name):
            shapes.ellipse_params(*args)


def test_mirrored_parameters():
    assert list(shapes.mirrored(C, np.array([0.4]))) == [0.4]
    assert list(shapes.mirrored(E, shapes.ellipse_params(1.0, 0.5, 0.3))) == [1.0, 0.5, -0.3]
    tri = shapes.polygon_params([[0.0, 0.0], [1.0, 0.1], [0.2, 0.8]], 0.05)
    assert list(shapes.mirrored(P, tri)) == [3.0, 0.05, -0.2, 0.8, -1.0, 0.1, -0.0, 0.0]


@pytest.mark.parametrize("y0", [0.0, 5.466142292182342e-156])
def test_a_segment_along_an_ellipse_axis_from_its_centre_is_deepest_there(y0):
    """A segment from the centre of the ellipse (1, b) along its major axis (or within
    round-off of it) is deepest at the centre, signed distance -b: by hand, the nearest
    boundary points of the centre are the ends of the minor axis. The line meets the tangent
    point's normal within round-off of the ridge; it used to divide by zero there."""
    for b in (0.74108036, 0.7860590804842602, 0.5):
        gap, u = shapes.segment_gap(shapes.ELLIPSE, np.array([1.0, b, 0.0]), 0.0, 0.0,
                                    0.0, y0, 1.0, 0.0)
        assert u == pytest.approx(0.0, abs=1e-12) and gap == pytest.approx(-b, abs=1e-12)
