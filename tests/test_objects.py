"""The shapes of :mod:`underact.objects`: corner counts, the command-line text and API types."""

from __future__ import annotations

import numpy as np
import pytest

from underact.core import shapes
from underact.errors import InvalidParameterError
from underact.objects import Circle, Ellipse, Polygon, parse_shape, regular_polygon


@pytest.mark.parametrize("text", ["polygon:3.99,0.5", "polygon:2,0.5", "polygon:-3,0.5",
                                  "polygon:nan,0.5", "polygon:inf,0.5", "polygon:1e400,0.5",
                                  "polygon:1001,0.5", "polygon:100000,0.5"])
def test_polygon_side_count_is_an_integer_in_range(text):
    """A side count that is not a whole number in [3, 1000] is refused, naming the text and
    the range, instead of being truncated (3.99 was a triangle) or built (100,000 hung)."""
    with pytest.raises(InvalidParameterError) as info:
        parse_shape(text)
    assert info.value.name == "object" and info.value.value == text
    assert f"SIDES an integer in [3, {shapes.MAX_POLYGON_VERTICES}]" in str(info.value)


@pytest.mark.parametrize("sides", [3, 3.0, np.int64(7), shapes.MAX_POLYGON_VERTICES])
def test_whole_side_counts_are_accepted(sides):
    """Whole numbers up to the limit give that many corners."""
    assert len(regular_polygon(sides, 0.5).vertices) == int(sides)
    assert parse_shape(f"polygon:{sides},0.5").label == f"{int(sides)}-gon"


@pytest.mark.parametrize("sides", [3.5, True, "6", shapes.MAX_POLYGON_VERTICES + 1])
def test_regular_polygon_refuses_bad_counts(sides):
    with pytest.raises(InvalidParameterError, match="sides"):
        regular_polygon(sides, 0.5)


def test_polygon_of_too_many_vertices_is_refused_by_count():
    """An explicit vertex list beyond the limit is refused with its count, not a dump of it."""
    t = np.linspace(0, 2 * np.pi, shapes.MAX_POLYGON_VERTICES + 1, endpoint=False)
    with pytest.raises(InvalidParameterError) as info:
        Polygon(tuple(zip(np.cos(t), np.sin(t), strict=True)))
    assert info.value.value == f"{shapes.MAX_POLYGON_VERTICES + 1} corners"
    with pytest.raises(ValueError, match="at most"):
        shapes.polygon_params(np.c_[np.cos(t), np.sin(t)], 0.01)


def test_square_names_its_half_width():
    """``square:-1`` is refused as a half-width of -1, not as a radius of -1.414."""
    with pytest.raises(InvalidParameterError) as info:
        parse_shape("square:-1")
    message = str(info.value)
    assert info.value.value == "square:-1" and "HALF_WIDTH" in message and "1.414" not in message.split("must")[0]
    assert parse_shape("square:0.4").vertices == regular_polygon(4, 0.4 * np.sqrt(2), 45.0).vertices


@pytest.mark.parametrize(("text", "part"), [("circle:-1", "with R "), ("ellipse:0.5,-1", "with B "),
                                            ("ellipse:0.5,0.3,nan", "with ANGLE "),
                                            ("polygon:6,0.5,inf", "with ANGLE ")])
def test_parse_shape_names_the_part(text, part):
    with pytest.raises(InvalidParameterError, match=part) as info:
        parse_shape(text)
    assert info.value.name == "object"


@pytest.mark.parametrize("make", [lambda: Circle(True), lambda: Circle("0.5"),
                                  lambda: Ellipse(0.5, "0.3"), lambda: Ellipse(0.5, 0.3, True),
                                  lambda: Polygon(((0, 0), (1, 0), (True, 1))),
                                  lambda: Polygon(((0, 0), (1, 0), ("0", 1))),
                                  lambda: regular_polygon(6, 0.5, corner_radius=True)])
def test_bools_and_text_are_not_numbers(make):
    """The API does not read True or '0.5' as numbers (float() would)."""
    with pytest.raises(InvalidParameterError):
        make()
