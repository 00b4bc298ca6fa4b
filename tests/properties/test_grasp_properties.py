"""Property tests (hypothesis) over random valid grasps; the example counts are the hypothesis
profile's (100 in the default suite, 1000 with the slow tests)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from underact.core.analytic import chain as sc
from underact.core.options import SCENARIOS
from underact.core.outcomes import FORCE_DEFINED, Outcome

grasps = st.fixed_dictionaries({
    "r": st.floats(0.02, 1.2),
    "x_c": st.floats(-2.0, 2.0),
    "torque_ratio": st.floats(0.01, 10.0),
    "scenario": st.sampled_from(SCENARIOS),
    "travel": st.floats(0.0, 0.3),
    "rest1": st.floats(np.radians(5), np.radians(60)),
    "rest2": st.floats(np.radians(5), np.radians(80)),
    "stiffness_ratio": st.floats(0.1, 10.0),
    "friction": st.floats(0.0, 3.0),
})


@settings(deadline=None)
@given(grasps)
def test_every_grasp_is_classified_and_finite(g):
    """No valid input yields an unclassified outcome, or NaN where a force exists."""
    scenario = g.pop("scenario")
    b = sc.grasp_batch(scenario, **g)
    assert int(b.outcome) in {o.value for o in Outcome}
    assert np.isfinite(b.max_force) == (int(b.outcome) in FORCE_DEFINED)
    if np.isfinite(b.max_force):
        assert b.max_force >= 0


@settings(deadline=None)
@given(grasps)
def test_mirror_symmetry(g):
    """Mirroring the object's offset (x_c to -x_c) leaves the outcome and force unchanged."""
    scenario = g.pop("scenario")
    a = sc.grasp_batch(scenario, **g)
    g["x_c"] = -g["x_c"]
    b = sc.grasp_batch(scenario, **g)
    assert a.outcome == b.outcome
    np.testing.assert_array_equal(a.max_force, b.max_force)


@settings(deadline=None)
@given(grasps)
def test_zero_force_before_contact_finger_is_actuated(g):
    """Scenario 2: no force on the object until link 3 touches."""
    g.pop("scenario")
    g.pop("travel")
    p = sc.plan("2", **g)
    if p.outcome != Outcome.MISS and float(p.tc3) > 0:
        st_ = sc.state(p, np.linspace(0, min(float(p.tc3), float(p.s_end)), 5))
        assert np.all(st_.force == 0)
