"""The quasi-static model against MuJoCo (an independent contact solver)."""

from __future__ import annotations

import pytest

from underact.design import GraspObject, HandDesign

pytest.importorskip("mujoco")

from underact.crosscheck import compare  # noqa: E402


@pytest.mark.parametrize(("r", "x_c", "ratio"), [(0.5, 0.1, 2.0), (0.9, 0.0, 2.0)])
def test_engine_agrees_with_model(r, x_c, ratio):
    """Event torques agree to 3% (the engine lags the ramp slightly through its
    joint damping); contact forces to 2% (the engine's contacts are soft)."""
    c = compare(HandDesign(torque_ratio=ratio), GraspObject(r, x_c))
    assert c.link3_torque[1] == pytest.approx(c.link3_torque[0], rel=0.03, abs=0.01)
    assert c.distal_torque[1] == pytest.approx(c.distal_torque[0], rel=0.03)
    assert c.link1_force_mid[1] == pytest.approx(c.link1_force_mid[0], rel=0.02)
    assert c.force_before_distal[1] == pytest.approx(c.force_before_distal[0], rel=0.02)


@pytest.mark.slow
def test_side_contacts_rarely_envelop_in_the_engine():
    """OPEN-QUESTIONS 4 evidence: with the object fixed and the torque ramped to
    three times the distal-contact torque, most grasps that the model ends in
    side contact end in MuJoCo with links (1, 2, 4) or (2, 4) loaded and link 3
    never touching; few envelop the object (1 of 24 with seed 0)."""
    from underact.crosscheck import side_contact_survey

    rows = side_contact_survey(12, seed=0)
    assert sum(bool(r["enveloped"]) for r in rows) <= 3
    assert all(3 not in r["final_links"] or r["enveloped"] for r in rows)
