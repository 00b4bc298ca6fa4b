"""Validation of the design objects: bad input names the parameter and its range."""

from __future__ import annotations

import math

import pytest

from underact.design import Finger, GraspObject, Hand, HandDesign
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


@pytest.mark.parametrize(("make", "name"), [
    (lambda: HandDesign(torque_ratio=True), "torque_ratio"),
    (lambda: HandDesign(torque_ratio="1.0"), "torque_ratio"),
    (lambda: HandDesign(friction=b"1"), "friction"),
    (lambda: HandDesign(rest_angles=("25", 45)), "rest_angles"),
    (lambda: HandDesign(rest_angles=(25, False)), "rest_angles"),
    (lambda: GraspObject(0.5, "0.1"), "object_offset"),
    (lambda: GraspObject(True), "object_radius"),
    (lambda: Finger(torque_ratios=(True,)), "torque_ratios"),
    (lambda: Finger(rest_angles="25,45"), "rest_angles"),
    (lambda: Finger(link_lengths=("1", "1")), "link_lengths"),
    (lambda: Hand(palm_width=True), "palm_width"),
])
def test_bools_and_text_are_not_numbers(make, name):
    """The API refuses True and '1.0' (which float() reads as 1.0), naming the parameter."""
    with pytest.raises(InvalidParameterError) as info:
        make()
    assert info.value.name == name


def test_numbers_of_any_numeric_type_are_accepted():
    import numpy as np

    assert HandDesign(torque_ratio=np.float64(2), friction=1).torque_ratio == 2.0
    assert GraspObject(np.float32(0.5), 0).offset == 0.0
