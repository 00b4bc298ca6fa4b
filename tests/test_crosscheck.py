"""The quasi-static model against MuJoCo (an independent contact solver)."""

from __future__ import annotations

import numpy as np
import pytest

from underact.core.analytic import chain as sc
from underact.core.outcomes import Outcome
from underact.design import GraspObject, HandDesign

pytest.importorskip("mujoco")

from underact.crosscheck import (  # noqa: E402
    Confusion,
    EngineGrasp,
    compare,
    crosscheck_sample,
    run_engine,
    stratified_cells,
)


@pytest.mark.parametrize(("r", "x_c", "ratio"), [(0.5, 0.1, 2.0), (0.9, 0.0, 2.0)])
def test_engine_agrees_with_model(r, x_c, ratio):
    """Event torques agree to 3% (the engine lags the ramp slightly through its
    joint damping); contact forces to 2% (the engine's contacts are soft)."""
    c = compare(HandDesign(torque_ratio=ratio), GraspObject(r, x_c))
    assert c.link3_torque[1] == pytest.approx(c.link3_torque[0], rel=0.03, abs=0.01)
    assert c.distal_torque[1] == pytest.approx(c.distal_torque[0], rel=0.03)
    assert c.link1_force_mid[1] == pytest.approx(c.link1_force_mid[0], rel=0.02)
    assert c.force_before_distal[1] == pytest.approx(c.force_before_distal[0], rel=0.02)


def test_side_contact_cell_envelops_at_first_envelopment():
    """Issue table, first row: the chain ends (0.5, 0.3, 1.6) in side_contact;
    MuJoCo first envelops it with links 1, 2, 4 at T = 0.587 k1 (a faster
    ramp: its free joints lagged by about damping time x rate = 0.2 s x
    0.06 k1/s = 0.012 k1). The quasi-static ramp envelops a little earlier,
    by at most that lag plus the old ramp's sampling: within 0.02 k1 below."""
    hand = HandDesign(torque_ratio=1.6)
    assert int(sc.plan("1", 0.5, 0.3, 1.6, **hand.core_parameters()).outcome) == Outcome.SIDE_CONTACT
    g = run_engine(hand, GraspObject(0.5, 0.3), "1").grasp
    assert g.outcome == Outcome.SUCCESS
    assert g.links == (1, 2, 4)
    assert 0.587 - 0.02 <= g.end_progress <= 0.587
    assert g.max_force < hand.force_limit


@pytest.mark.parametrize(("r", "x_c", "ratio"), [(0.7, 0.1125, 2.0), (0.5, 0.1925, 1.5), (0.7, 0.08, 2.0)])
def test_scenario2_liftoff_cells_envelop_after_link3_lifts(r, x_c, ratio):
    """Issue: cells the chain ends in ``liftoff``: in MuJoCo link 3 lifts off
    (as the model predicts) and the grasp then envelops with links 1, 2, 4
    below the force limit."""
    hand = HandDesign(torque_ratio=ratio)
    assert int(sc.grasp_batch("2", r, x_c, ratio, **hand.core_parameters()).outcome) == Outcome.LIFTOFF
    g = run_engine(hand, GraspObject(r, x_c), "2").grasp
    names = [name for _, name in g.events]
    assert "link 3 release" in names
    assert names.index("link 3 contact") < names.index("link 3 release") < names.index("link 2 contact")
    assert g.outcome == Outcome.SUCCESS and g.links == (1, 2, 4)


#: Scenario-1 cells the chain envelops, one contact per finger until the end
#: (statically determinate: the chain's forces are exact up to the skin).
RAMP_CELLS = [(0.3, 0.5825, 0.1), (0.5, 0.0975, 2.7), (0.7, 0.06, 2.35), (0.9, 0.0125, 2.5)]


@pytest.mark.parametrize(("r", "x_c", "ratio"), RAMP_CELLS)
def test_ramp_is_slow_enough(r, x_c, ratio):
    """Ramp-speed check: the engine's maximum unbalanced force before
    envelopment is within 2 % of the closed-form chain's at the same torques.
    The engine's contacts are rigid, so the reference is the chain with a
    rigid skin (k_s = 1e7): with the paper's k_s = 1000 the chain's force
    differs by about k1/(a^2 k_s), a model difference, not a ramp error.
    The check can fail: with the ramp at 0.5 k1/s throughout the same cells
    give +3.0 % (lag) and +225 % (an impact spike at link-3 contact that
    outlasts the hold window); the default (0.15 k1/s near contact, 0.6 k1/s
    elsewhere) gives at most +1.5 %, and 0.05 k1/s at most +0.5 %."""
    hand = HandDesign(torque_ratio=ratio)
    params = hand.core_parameters() | {"skin_stiffness": 1e7}
    chain = sc.grasp_batch("1", r, x_c, ratio, **params)
    assert int(chain.outcome) in (Outcome.SUCCESS, Outcome.FORCE_LIMIT)
    g = run_engine(hand, GraspObject(r, x_c), "1").grasp
    assert g.enveloped
    assert g.max_force == pytest.approx(float(chain.max_force), rel=0.02)


def test_stratified_cells_cover_every_outcome_deterministically():
    cells, strata_of, strata = stratified_cells(40, seed=3)
    again, _, _ = stratified_cells(40, seed=3)
    assert cells == again and len(cells) == 40
    drawn = {s.outcome: s.drawn for s in strata}
    # Scenario 1 reaches six outcomes on the paper's grid; each gets a share.
    assert set(drawn) == {Outcome.SUCCESS, Outcome.FORCE_LIMIT, Outcome.TIP_CONTACT, Outcome.SIDE_CONTACT,
                          Outcome.FOLD, Outcome.NO_ENVELOPE}
    assert min(drawn.values()) >= 40 // 6
    code = sc.grasp_batch("1", [c.radius for c in cells], [c.offset for c in cells],
                          [c.torque_ratio for c in cells], **HandDesign().core_parameters()).outcome
    assert code.tolist() == [int(s) for s in strata_of]


def test_confusion_counts_and_agreement():
    c = Confusion.of([True, True, False, False, False], [True, False, True, False, False])
    assert (c.both, c.model_only, c.engine_only, c.neither) == (1, 1, 1, 2)
    assert c.agreement == pytest.approx(3 / 5)


def test_shorter_actuation_turns_late_envelopment_into_no_envelope():
    g = EngineGrasp(Outcome.SUCCESS, end_progress=1.5, reference_progress=1.0, end_factor=3.0,
                    max_force=0.5, force_limit=1.0, links=(1, 2, 4), events=())
    assert g.outcome_at(3.0) == Outcome.SUCCESS
    assert g.outcome_at(1.2) == Outcome.NO_ENVELOPE


def test_unavailable_mechanics_fails_before_any_engine_run():
    try:
        crosscheck_sample(2, 0, mechanics=("contacts",), jobs=1, progress=False)
    except NotImplementedError:
        return
    pytest.skip("the contact engine is available: covered by the slow agreement test")


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["1"])
def test_contact_engine_agrees_with_mujoco(scenario):
    """Issue: on >= 300 stratified cells the contact engine agrees with MuJoCo
    on success in at least 90 %; the paper chain's agreement on the same
    sample is reported beside it (printed, not asserted)."""
    try:
        result = crosscheck_sample(300, 0, scenario, ("contacts", "paper"), progress=False)
    except NotImplementedError as exc:
        pytest.skip(f"mechanics='contacts' is not available yet: {exc}")
    paper = result.confusion("paper")
    contacts = result.confusion("contacts")
    print(f"success agreement, scenario {scenario}: contacts {contacts.agreement:.1%}, "
          f"paper {paper.agreement:.1%} on {contacts.total} cells")
    assert contacts.total >= 300
    assert contacts.agreement >= 0.90


@pytest.mark.slow
def test_side_contacts_envelop_in_the_engine_at_first_envelopment():
    """Issue evidence: judged at every sample, a good part of the cells the
    chain ends in side_contact envelop in MuJoCo (14 of 50 in the issue's
    draw), almost all with links 1, 2, 4."""
    from underact.crosscheck import side_contact_survey

    result = side_contact_survey(24, seed=0, progress=False)
    enveloped = [row for row in result.rows if row["engine"]["enveloped"]]
    assert 3 <= len(enveloped) <= 21
    assert all(row["engine"]["links"] in ([1, 2, 4], [1, 2, 3, 4], [1, 3, 4]) for row in enveloped)
    assert np.all([row["model"]["paper"]["outcome"] == "side_contact" for row in result.rows])


def test_cli_sample_prints_the_matrix_and_saves_rows(tmp_path):
    import json

    from typer.testing import CliRunner

    from underact import __version__
    from underact.cli import app

    out = tmp_path / "cc.json"
    result = CliRunner().invoke(app, ["crosscheck", "--sample", "1", "--seed", "1", "--jobs", "1", "-q",
                                      "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "mechanics paper, success" in result.output and "agreement" in result.output
    saved = json.loads(out.read_text())
    assert saved["underact_version"] == __version__ and len(saved["rows"]) == 1
    assert {"radius", "offset", "torque_ratio", "model", "engine"} <= set(saved["rows"][0])


@pytest.mark.parametrize(("flag", "value"), [("--mechanics", "foo"), ("--scenario", "1a"), ("--jobs", "0")])
def test_cli_bad_flag_is_one_line(flag, value):
    from typer.testing import CliRunner

    from underact.cli import app

    result = CliRunner().invoke(app, ["crosscheck", "--sample", "2", flag, value])
    assert result.exit_code == 2
    assert flag in result.output and "Traceback" not in result.output
