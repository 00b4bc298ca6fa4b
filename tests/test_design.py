"""Validation of the design objects: bad input names the parameter and its range."""

from __future__ import annotations

import math

import pytest

from underact.design import GraspObject, HandDesign
from underact.errors import InvalidParameterError


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"torque_ratio": 0.0}, "torque_ratio"),
        ({"torque_ratio": -1.0}, "torque_ratio"),
        ({"torque_ratio": math.nan}, "torque_ratio"),
        ({"friction": -0.1}, "friction"),
        ({"stiffness_ratio": 0.0}, "stiffness_ratio"),
        ({"skin_stiffness": math.inf}, "skin_stiffness"),
        ({"force_limit": 0.0}, "force_limit"),
        ({"rest_angles": (0.0, 45.0)}, "phi1"),
        ({"rest_angles": (25.0, 180.0)}, "phi2"),
        ({"rest_angles": (25.0,)}, "rest_angles"),
    ],
)
def test_hand_rejects(kwargs, name):
    with pytest.raises(InvalidParameterError, match=name) as info:
        HandDesign(**kwargs)
    assert "must be" in str(info.value)


@pytest.mark.parametrize("radius", [0.0, -0.5, math.nan, "big"])
def test_object_rejects_radius(radius):
    with pytest.raises(InvalidParameterError, match="object_radius"):
        GraspObject(radius)


def test_object_must_fit_the_hand():
    """Fingertips at x = +-1.2483 l: r >= 1.2483 cannot pass between them; an
    offset beyond reach + r = 1.2483 + 0.5 misses the hand."""
    hand = HandDesign()
    assert hand.fingertip_half_gap == pytest.approx(math.cos(math.radians(25)) + math.cos(math.radians(70)))
    with pytest.raises(InvalidParameterError, match="object_radius"):
        GraspObject(1.3).check_fits(hand)
    with pytest.raises(InvalidParameterError, match="object_offset"):
        GraspObject(0.5, -1.8).check_fits(hand)
    GraspObject(0.5, 1.7).check_fits(hand)
