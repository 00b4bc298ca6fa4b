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
from .validation import check

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Circle:
    """A circle of ``radius`` [l] in [0.001, 2) (the paper's object, Section 2.1)."""

    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", check("object_radius", self.radius))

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
        object.__setattr__(self, "a", check("semi_axis", self.a, as_name="a"))
        object.__setattr__(self, "b", check("semi_axis", self.b, as_name="b"))
        try:
            angle = float(self.angle)
        except (TypeError, ValueError):
            angle = math.nan
        if not math.isfinite(angle):
            raise InvalidParameterError("angle", self.angle, "a finite angle in degrees")
        object.__setattr__(self, "angle", angle)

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
    vertices : (m, 2) corners [l] relative to the reference point, m >= 3,
        convex (either orientation), each within 2 l of the reference point.
    corner_radius : radius of the rounding [l], in [1e-6, 2]; the shape is
        every point within ``corner_radius`` of the polygon, so the object is
        that much larger than its vertices. Default: 2 % of the largest
        vertex distance.
    """

    vertices: tuple[tuple[float, float], ...]
    corner_radius: float | None = None
    _params: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        try:
            v = np.asarray(self.vertices, dtype=float)
        except (TypeError, ValueError):
            raise InvalidParameterError("vertices", self.vertices, "(m, 2) numbers") from None
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
            raise InvalidParameterError("vertices", self.vertices, "at least three (x, y) corners")
        for value in v.ravel():
            check("vertex", value, as_name="vertices")
        rc = 0.02 * float(np.hypot(v[:, 0], v[:, 1]).max()) if self.corner_radius is None \
            else self.corner_radius
        rc = check("corner_radius", rc)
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


def regular_polygon(sides: int, radius: float, angle: float = 0.0,
                    corner_radius: float | None = None) -> Polygon:
    """A regular polygon of ``sides`` corners on a circle of ``radius`` [l], the first at ``angle`` [deg]."""
    if int(sides) != sides or sides < 3:
        raise InvalidParameterError("sides", sides, "an integer >= 3")
    radius = check("object_radius", radius, as_name="radius")
    t = np.radians(angle) + 2 * np.pi * np.arange(int(sides)) / int(sides)
    return Polygon(tuple(zip(radius * np.cos(t), radius * np.sin(t), strict=True)), corner_radius)


Shape = Circle | Ellipse | Polygon


def as_shape(value: Any) -> Shape:
    """A shape from a shape or a radius (a circle)."""
    if isinstance(value, (Circle, Ellipse, Polygon)):
        return value
    return Circle(value)


def parse_shape(text: str) -> Shape:
    """A shape from the command line: ``0.5`` or ``circle:0.5``, ``ellipse:A,B[,ANGLE]``,
    ``polygon:SIDES,RADIUS[,ANGLE]`` (regular), ``square:HALF_WIDTH``."""
    kind, _, rest = text.partition(":")
    if not rest:
        kind, rest = "circle", kind
    try:
        values = [float(v) for v in rest.split(",")]
    except ValueError:
        raise InvalidParameterError("object", text, "circle:R, ellipse:A,B[,ANGLE], "
                                    "polygon:SIDES,R[,ANGLE] or square:HALF_WIDTH") from None
    kind = kind.strip().lower()
    if kind == "circle" and len(values) == 1:
        return Circle(values[0])
    if kind == "ellipse" and len(values) in (2, 3):
        return Ellipse(*values)
    if kind == "polygon" and len(values) in (2, 3):
        return regular_polygon(int(values[0]), *values[1:])
    if kind == "square" and len(values) == 1:
        return regular_polygon(4, values[0] * math.sqrt(2), 45.0)
    raise InvalidParameterError("object", text, "circle:R, ellipse:A,B[,ANGLE], "
                                "polygon:SIDES,R[,ANGLE] or square:HALF_WIDTH")
