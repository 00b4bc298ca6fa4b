"""One grasp of any hand (:func:`underact.hands.grasp`): what an object that misses the hand gives."""

from __future__ import annotations

import math

import numpy as np
import pytest

from underact import hands
from underact.core.outcomes import Outcome
from underact.design import Finger, GraspObject, Hand, HandDesign
from underact.errors import InvalidParameterError
from underact.objects import Circle, Ellipse, regular_polygon
from underact.simulate import simulate

UNEVEN = Hand((Finger((25.0, 45.0)), Finger((35.0, 40.0), (1.2, 0.9))), 0.3)


def test_paper_hand_range_is_the_design_check():
    """For the paper's hand and a circle the range is GraspObject.check_fits' |x_c| < reach + r."""
    lo, hi = hands.offset_range(Hand(), Circle(0.5))
    assert hi == pytest.approx(HandDesign().reach + 0.5) and lo == pytest.approx(-hi)


@pytest.mark.parametrize("offset", [1.9, -1.75, 3.0])
def test_grasp_and_simulate_both_refuse_a_miss(offset):
    """Neither single-grasp function returns a miss: both refuse the offset with the same range."""
    with pytest.raises(InvalidParameterError) as any_hand:
        hands.grasp(Hand(), Circle(0.5), offset)
    with pytest.raises(InvalidParameterError) as paper:
        simulate(HandDesign(), GraspObject(0.5, offset))
    assert any_hand.value.name == "offset" and paper.value.name == "object_offset"
    assert any_hand.value.allowed == paper.value.allowed
    assert "(-1.748, 1.748) l for the circle r=0.5" in paper.value.allowed


@pytest.mark.parametrize("hand", [Hand(), UNEVEN], ids=["paper", "uneven"])
@pytest.mark.parametrize("shape", [Circle(0.5), Ellipse(0.6, 0.35, 20.0), regular_polygon(6, 0.5)],
                         ids=["circle", "ellipse", "hexagon"])
def test_range_ends_where_the_engine_misses(hand, shape):
    """Just inside either end of offset_range the engine's batch touches the hand; just outside
    it returns the outcome miss with max_force NaN (how a sweep's range ends)."""
    lo, hi = hands.offset_range(hand, shape)
    inside = hands.grasps(hand, shape, [lo + 1e-6, hi - 1e-6])
    outside = hands.grasps(hand, shape, [lo - 1e-6, hi + 1e-6])
    assert np.all(inside.outcome != Outcome.MISS)
    assert np.all(outside.outcome == Outcome.MISS) and np.all(np.isnan(outside.max_force))
    with pytest.raises(InvalidParameterError, match="misses the hand"):
        hands.grasp(hand, shape, hi + 1e-6)
    assert hands.grasp(hand, shape, hi - 1e-6).outcome != Outcome.MISS
    assert not math.isnan(lo) and lo < 0 < hi
