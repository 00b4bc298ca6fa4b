"""Property tests (hypothesis) over the contact engine's traces.

The engine's contacts push and never pull: a contact whose normal force falls
to zero releases (an event located by root finding), so no accepted state of
a trace should hold a normal force below ``-NORMAL_BOUND``. The bound is the
release threshold (:data:`underact.core.engine.FORCE_EPS`) plus the change of
the force over the root finder's last bracket (1e-12 of the progress, which
reaches thousands of k1 at the smallest torque ratios), a round-off scale.

The engine does not meet it yet, so these tests are strict expected failures,
each with the issue's grasp as an explicit example: a skin's normal force can
fall below zero inside a long step and recover by its end, a contact can be
left pulling by a change of the contacts at one progress, and a normal force
can jump through zero where a finger snaps, and the engine takes such states
as states of the path (pulls of 1e-3 to 1e3 k1/l). A fix moves default-grid
outcomes; when it lands, these tests pass and must lose their marks.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from underact.core.options import CONTACT_LAWS, SCENARIOS
from underact.design import Finger, GraspObject, Hand, HandDesign
from underact.errors import InvalidParameterError
from underact.hands import grasp, offset_range
from underact.objects import Circle, Ellipse, regular_polygon
from underact.simulate import simulate

#: Largest pull [k1/l] an accepted state may show at a contact (see the module docstring).
NORMAL_BOUND = 1e-8


def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats spread evenly in ``log10`` between ``lo`` and ``hi``, ends included."""
    return st.one_of(st.sampled_from([lo, hi]),
                     st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e))


paper_grasps = st.fixed_dictionaries({
    # tiny torque ratios (a very long actuation), soft skins, large objects
    "torque_ratio": log_uniform(1e-3, 10.0),
    "skin_stiffness": log_uniform(10.0, 1e5),
    "friction": st.one_of(st.just(0.0), st.floats(0.0, 10.0)),
    "stiffness_ratio": log_uniform(0.1, 10.0),
    "rest": st.tuples(st.floats(5.0, 60.0), st.floats(5.0, 80.0)),
    "radius": st.one_of(st.floats(0.02, 1.3), st.floats(0.9, 1.3)),
    "place": st.floats(-0.999, 0.999),
    "scenario": st.sampled_from(SCENARIOS),
    "travel": st.floats(0.0, 0.5),
    "law": st.sampled_from(CONTACT_LAWS),
})


ISSUE = {"torque_ratio": 0.0011, "skin_stiffness": 10.0, "friction": 2.0, "stiffness_ratio": 1.0,
         "rest": (25.0, 45.0), "radius": 1.2, "place": 0.0, "scenario": "1", "travel": 0.0,
         "law": "skin"}
PULLS = pytest.mark.xfail(strict=True, reason="states with pulling contacts (module docstring)")


@PULLS
@settings(max_examples=200, deadline=None)
@given(paper_grasps)
@example(ISSUE)
def test_simulate_traces_push(g):
    """No trace sample of :func:`simulate` under the engine has F_N below -NORMAL_BOUND."""
    hand = HandDesign(torque_ratio=g["torque_ratio"], skin_stiffness=g["skin_stiffness"],
                      friction=g["friction"], stiffness_ratio=g["stiffness_ratio"],
                      rest_angles=g["rest"])
    try:
        obj = GraspObject(g["radius"], 0.0)
        obj.check_fits(hand)
    except InvalidParameterError:
        assume(False)
    obj = GraspObject(g["radius"], g["place"] * (hand.reach + g["radius"]))
    travel = g["travel"] if g["scenario"] == "1a" else 0.0
    res = simulate(hand, obj, g["scenario"], travel, contact_law=g["law"])
    normal = res.trace.normal
    assert np.all(np.isfinite(normal)) and np.all(np.isfinite(res.trace.tangential))
    assert normal.min(initial=0.0) >= -NORMAL_BOUND, (normal.min(), res.outcome)


shapes_ = st.one_of(
    st.floats(0.05, 1.3).map(Circle),
    st.tuples(st.floats(0.05, 1.0), st.floats(0.05, 1.0), st.floats(-90.0, 90.0)).map(
        lambda t: Ellipse(*t)),
    st.tuples(st.integers(3, 8), st.floats(0.1, 1.0), st.floats(0.0, 60.0)).map(
        lambda t: regular_polygon(*t)),
)

fingers = st.builds(
    lambda rest, lengths, stiff, rho: Finger(rest_angles=rest, link_lengths=lengths,
                                             stiffnesses=stiff, torque_ratios=(rho,)),
    st.tuples(st.floats(5.0, 60.0), st.floats(5.0, 80.0)),
    st.tuples(st.floats(0.5, 1.5), st.floats(0.5, 1.5)),
    st.tuples(st.just(1.0), log_uniform(0.1, 10.0)),
    log_uniform(1e-3, 10.0),
)

hand_grasps = st.fixed_dictionaries({
    "fingers": st.tuples(fingers, fingers),
    "palm_width": st.one_of(st.just(0.0), st.floats(0.0, 1.0)),
    "skin_stiffness": log_uniform(10.0, 1e5),
    "friction": st.floats(0.0, 10.0),
    "shape": shapes_,
    "place": st.floats(0.001, 0.999),
    "scenario": st.sampled_from(SCENARIOS),
    "travel": st.floats(0.0, 0.5),
    "law": st.sampled_from(CONTACT_LAWS),
})


@PULLS
@settings(max_examples=150, deadline=None)
@given(hand_grasps)
@example({"fingers": (Finger(torque_ratios=(0.0011,)), Finger(torque_ratios=(0.0011,))),
          "palm_width": 0.0, "skin_stiffness": 10.0, "friction": 2.0, "shape": Circle(1.2),
          "place": 0.5, "scenario": "1", "travel": 0.0, "law": "skin"})
def test_hand_grasp_traces_push(g):
    """No row of a :func:`underact.hands.grasp` trace (any hand, any shape) has a
    contact normal force ``fn*`` below -NORMAL_BOUND, in the hand's own numbering too."""
    hand = Hand(fingers=g["fingers"], palm_width=g["palm_width"],
                skin_stiffness=g["skin_stiffness"], friction=g["friction"])
    lo, hi = offset_range(hand, g["shape"])
    x = lo + g["place"] * (hi - lo)
    travel = g["travel"] if g["scenario"] == "1a" else 0.0
    try:
        res = grasp(hand, g["shape"], x, g["scenario"], travel=travel, contact_law=g["law"])
    except InvalidParameterError:  # an object that cannot pass between the fingertips
        assume(False)
    cols = [res.columns.index(f"fn{k}") for k in range(1, 2 * hand.links + 1)]
    normal = res.rows[:, cols]
    assert np.all(np.isfinite(normal))
    assert normal.min(initial=0.0) >= -NORMAL_BOUND, (normal.min(), res.outcome)

