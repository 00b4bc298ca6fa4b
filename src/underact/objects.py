"""Objects to grasp beyond the paper's circle: ellipses and convex polygons.

Each shape is a frozen dataclass validated on creation, in the paper's units
(lengths in ``l``, angles in degrees at this level) and hands the contact
engine a shape code and a parameter vector (:mod:`underact.core.shapes`). The
object's *reference point* (its centre; for a polygon the origin of its
vertices) is what a position ``x_c`` places and what the Gaussian of the
positioning error is about (Section 2.4). Every shape's corners are rounded
(``corner_radius``): a skin contact needs a surface normal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .core import shapes
from .errors import InvalidParameterError
from .validation import LIMITS, Limit, check_arg

Array = NDArray[np.float64]

#: What a polygon's corner count must be, with the reason for the limit.
CORNERS = (f"an integer in [3, {shapes.MAX_POLYGON_VERTICES}] (a regular polygon of more corners "
           "lies within 1e-5 l of its circle, below what the model resolves, and a grasp's cost "
           "grows with the square of the count)")


def _finite_angle(value: Any) -> float:
    """An orientation [deg] as a float: finite, a number (not a bool or text)."""
    try:
        angle = math.nan if isinstance(value, bool | str | bytes) else float(value)
    except (TypeError, ValueError):
        angle = math.nan
    if not math.isfinite(angle):
        raise InvalidParameterError("angle", value, "a finite angle in degrees")
    return angle


@dataclass(frozen=True)
class Circle:
    """A circle of ``radius`` [l] in [0.001, 2) (the paper's object, Section 2.1)."""

    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check_arg("object_radius", self.radius))

    kind = shapes.CIRCLE

    @property
    def params(self) -> Array:
        """Parameters of :mod:`underact.core.shapes`."""
        return np.array([self.radius])

    @property
    def label(self) -> str:
        """Short name, e.g. ``circle r=0.5``."""
        return f"circle r={self.radius:g}"


@dataclass(frozen=True)
class Ellipse:
    """An ellipse of semi-axes ``a`` (along its own x axis) and ``b`` [l], turned by ``angle`` [deg]."""

    a: float
    b: float
    angle: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", check_arg("semi_axis", self.a, as_name="a"))
        object.__setattr__(self, "b", check_arg("semi_axis", self.b, as_name="b"))
        object.__setattr__(self, "angle", _finite_angle(self.angle))

    kind = shapes.ELLIPSE

    @property
    def params(self) -> Array:
        return shapes.ellipse_params(self.a, self.b, math.radians(self.angle))

    @property
    def label(self) -> str:
        return f"ellipse {self.a:g}x{self.b:g} at {self.angle:g} deg"


@dataclass(frozen=True)
class Polygon:
    """A convex polygon with rounded corners.

    Parameters
    ----------
    vertices : (m, 2) corners [l] relative to the reference point, 3 <= m <= 1000
        (:data:`underact.core.shapes.MAX_POLYGON_VERTICES`: a polygon of more
        corners is a circle to 1e-5 l, and its grasps cost the square of the
        count), convex (either orientation), each within 2 l of the reference point.
    corner_radius : radius of the rounding [l], in [1e-6, 2]; the shape is
        every point within ``corner_radius`` of the polygon, so the object is
        that much larger than its vertices. Default: 2 % of the largest
        vertex distance.
    """

    vertices: tuple[tuple[float, float], ...]
    corner_radius: float | None = None
    _params: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.vertices, str | bytes):
            raise InvalidParameterError("vertices", self.vertices, "(m, 2) numbers")
        try:
            raw = np.asarray(self.vertices, dtype=object)
            if any(isinstance(x, bool | np.bool_ | str | bytes) for x in raw.ravel()):
                raise TypeError  # bools and text are not numbers
            v = np.asarray(self.vertices, dtype=float)
        except (TypeError, ValueError):
            raise InvalidParameterError("vertices", self.vertices, "(m, 2) numbers") from None
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
            raise InvalidParameterError("vertices", self.vertices, "at least three (x, y) corners")
        if v.shape[0] > shapes.MAX_POLYGON_VERTICES:
            raise InvalidParameterError("vertices", f"{v.shape[0]} corners", CORNERS)
        for value in v.ravel():
            check_arg("vertex", value, as_name="vertices")
        rc = 0.02 * float(np.hypot(v[:, 0], v[:, 1]).max()) if self.corner_radius is None \
            else self.corner_radius
        rc = check_arg("corner_radius", rc)
        try:
            params = shapes.polygon_params(v, rc)
        except ValueError as exc:
            raise InvalidParameterError("vertices", self.vertices, str(exc)) from None
        object.__setattr__(self, "vertices", tuple(tuple(map(float, p)) for p in v))
        object.__setattr__(self, "corner_radius", rc)
        object.__setattr__(self, "_params", params)

    kind = shapes.POLYGON

    @property
    def params(self) -> Array:
        return self._params.copy()

    @property
    def label(self) -> str:
        return f"{len(self.vertices)}-gon"


def regular_polygon(sides: float, radius: float, angle: float = 0.0,
                    corner_radius: float | None = None) -> Polygon:
    """A regular polygon of ``sides`` corners on a circle of ``radius`` [l], the first at ``angle`` [deg].

    ``sides`` is an integer in [3, :data:`underact.core.shapes.MAX_POLYGON_VERTICES`]
    (a float only when it is a whole number: ``3.99`` is refused, not truncated).
    """
    if (isinstance(sides, bool) or not isinstance(sides, int | np.integer | float | np.floating)
            or not math.isfinite(sides) or int(sides) != sides
            or not 3 <= sides <= shapes.MAX_POLYGON_VERTICES):
        raise InvalidParameterError("sides", sides, CORNERS)
    radius = check_arg("object_radius", radius, as_name="radius")
    angle = _finite_angle(angle)
    t = np.radians(angle) + 2 * np.pi * np.arange(int(sides)) / int(sides)
    return Polygon(tuple(zip(radius * np.cos(t), radius * np.sin(t), strict=True)), corner_radius)


Shape = Circle | Ellipse | Polygon


def as_shape(value: Any) -> Shape:
    """A shape from a shape or a radius (a circle)."""
    if isinstance(value, (Circle, Ellipse, Polygon)):
        return value
    return Circle(value)


#: The forms of a shape on the command line, by kind.
FORMS = {"circle": "circle:R", "ellipse": "ellipse:A,B[,ANGLE]", "polygon": "polygon:SIDES,R[,ANGLE]",
         "square": "square:HALF_WIDTH"}
#: The command line's names of the shapes' parameters.
_PART_NAMES = {"radius": "R", "object_radius": "R", "a": "A", "b": "B", "angle": "ANGLE",
               "sides": "SIDES", "half_width": "HALF_WIDTH", "corner_radius": "the corner radius",
               "vertices": "the corners"}
#: A square's half-width [l]: its corners, at ``sqrt(2)`` times it, are a radius's.
HALF_WIDTH = Limit("half_width", "--object", "l", LIMITS["object_radius"].low / math.sqrt(2),
                   LIMITS["object_radius"].high / math.sqrt(2), high_open=True)


def parse_shape(text: str) -> Shape:
    """A shape from the command line: ``0.5`` or ``circle:0.5``, ``ellipse:A,B[,ANGLE]``,
    ``polygon:SIDES,RADIUS[,ANGLE]`` (regular), ``square:HALF_WIDTH``.

    Errors name ``object`` with the whole text as the value and say which part
    is wrong (``polygon:SIDES,R[,ANGLE] with SIDES an integer in [3, 1000]...``).
    """
    forms = ", ".join(FORMS.values())
    kind, _, rest = str(text).partition(":")
    if not rest:
        kind, rest = "circle", kind
    try:
        values = [float(v) for v in rest.split(",")]
    except ValueError:
        raise InvalidParameterError("object", text, forms) from None
    kind = kind.strip().lower()
    counts = {"circle": (1,), "ellipse": (2, 3), "polygon": (2, 3), "square": (1,)}
    if kind not in counts or len(values) not in counts[kind]:
        raise InvalidParameterError("object", text, forms)
    try:
        if kind == "circle":
            return Circle(values[0])
        if kind == "ellipse":
            return Ellipse(*values)
        if kind == "polygon":
            return regular_polygon(values[0], *values[1:])
        half = HALF_WIDTH.check(values[0])
        return regular_polygon(4, half * math.sqrt(2), 45.0)
    except InvalidParameterError as exc:
        part = _PART_NAMES.get(exc.name, exc.name)
        raise InvalidParameterError("object", text, f"{FORMS[kind]} with {part} {exc.allowed}") from None
