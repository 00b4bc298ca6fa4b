"""The quasi-static model against MuJoCo (an independent contact solver).

Tests marked ``needs_mujoco`` run MuJoCo; the statistics, the strata, the
tip rule, the disagreement classes and the CLI's checks do not.
"""

from __future__ import annotations

import importlib.util
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from underact.cli import app
from underact.core import engine
from underact.core.analytic import chain as sc
from underact.core.outcomes import Outcome
from underact.crosscheck import (
    FAMILIES,
    NOSLIP_ITERATIONS,
    Case,
    Confusion,
    EngineGrasp,
    RampSettings,
    _hand_model,
    bootstrap_iou,
    compare,
    crosscheck_sample,
    disagreement_class,
    draw_stratified,
    family_population,
    mujoco_regime,
    on_tip,
    run_engine,
    stratified_cells,
    stratum_keys,
    stratum_shares,
    weighted_iou,
)
from underact.design import GraspObject, HandDesign
from underact.mjcf import MujocoSettings, as_hand, hand_mjcf, object_centre

needs_mujoco = pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="MuJoCo not installed")


@needs_mujoco
@pytest.mark.parametrize(("r", "x_c", "ratio"), [(0.5, 0.1, 2.0), (0.9, 0.0, 2.0)])
def test_engine_agrees_with_model(r, x_c, ratio):
    """Event torques agree to 3% (the engine lags the ramp slightly through its
    joint damping); contact forces to 2% (the engine's contacts are soft)."""
    c = compare(HandDesign(torque_ratio=ratio), GraspObject(r, x_c))
    assert c.link3_torque[1] == pytest.approx(c.link3_torque[0], rel=0.03, abs=0.01)
    assert c.distal_torque[1] == pytest.approx(c.distal_torque[0], rel=0.03)
    assert c.link1_force_mid[1] == pytest.approx(c.link1_force_mid[0], rel=0.02)
    assert c.force_before_distal[1] == pytest.approx(c.force_before_distal[0], rel=0.02)


@needs_mujoco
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


@needs_mujoco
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


@needs_mujoco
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


def test_chain_strata_cover_every_outcome_deterministically():
    """Stratified by the paper chain's outcome (the side-contact survey's
    strata): deterministic for a seed, every actuated outcome of scenario 1
    represented, and each drawn cell's chain outcome is its stratum."""
    cells, strata_of, strata = stratified_cells(40, seed=3)
    again, _, _ = stratified_cells(40, seed=3)
    assert cells == again and len(cells) == 40
    drawn = {s.key: s.drawn for s in strata}
    # Scenario 1 reaches six outcomes on the paper's grid; each gets a share.
    assert set(drawn) == {"success", "force_limit", "tip_contact", "side_contact", "fold", "no_envelope"}
    assert min(drawn.values()) >= 40 // 6
    code = sc.grasp_batch("1", [c.radius for c in cells], [c.offset for c in cells],
                          [c.torque_ratio for c in cells], **HandDesign().core_parameters()).outcome
    assert [Outcome(int(c)).name.lower() for c in code] == strata_of


def test_engine_strata_are_a_third_successes_and_their_cells():
    """Stratified by the contact engine's outcome, friction demand and size:
    at least a third of the cells are engine successes, and each drawn cell's
    engine outcome (under the law) and demand bin are its stratum's."""
    for law in ("skin", "creep"):
        cells, strata_of, strata = stratified_cells(60, seed=1, contact_law=law)
        assert len(cells) == 60 and sum(s.drawn for s in strata) == 60
        assert sum(k.startswith("success,") for k in strata_of) >= 20
        res = engine.grasp_batch("1", [c.radius for c in cells], [c.offset for c in cells],
                                 [c.torque_ratio for c in cells], contact_law=law, **HandDesign().core_parameters())
        small = np.array([c.radius for c in cells]) < 0.5
        assert stratum_keys(res.outcome, res.friction_demand, 2.0, law, small).tolist() == strata_of


def test_confusion_counts_agreement_and_iou():
    """Two successes each, one shared: agreement 3/5, IoU 1/3."""
    c = Confusion.of([True, True, False, False, False], [True, False, True, False, False])
    assert (c.both, c.model_only, c.engine_only, c.neither) == (1, 1, 1, 2)
    assert c.agreement == pytest.approx(3 / 5)
    assert c.iou == pytest.approx(1 / 3)


def test_weighted_iou_by_hand():
    """Stratum A (weight 10): (yes, yes) twice and (yes, no); stratum B
    (weight 1): (no, yes) twice and (no, no). Weighted: both = 10 * 2 = 20,
    either = 10 * 3 + 1 * 2 = 32, IoU = 0.625; on the sample 2/5 = 0.4."""
    model = [True, True, True, False, False, False]
    mujoco = [True, True, False, True, True, False]
    weight = [10, 10, 10, 1, 1, 1]
    assert weighted_iou(model, mujoco, weight) == pytest.approx(0.625)
    assert Confusion.of(model, mujoco).iou == pytest.approx(0.4)
    assert np.isnan(weighted_iou([False], [False], [1.0]))


def test_bootstrap_interval_by_hand():
    """One stratum of two cells, (yes, yes) and (yes, no): a resample of two
    cells has k ~ Binomial(2, 1/2) shared successes out of two, IoU k/2 in
    {0, 1/2, 1} with probabilities 1/4, 1/2, 1/4. The 95 % interval is then
    [0, 1]; the central 40 % (30th-70th percentiles) is the point 1/2. A
    stratum whose cells are all alike adds no spread: with it alone the
    interval is the estimate."""
    model, mujoco, strata, weight = [True, True], [True, False], ["a", "a"], [1.0, 1.0]
    assert bootstrap_iou(model, mujoco, strata, weight) == (0.0, 1.0)
    assert bootstrap_iou(model, mujoco, strata, weight, level=0.4) == (0.5, 0.5)
    lo, hi = bootstrap_iou([True, True, False], [True, True, True], ["a", "a", "b"], [10.0, 10.0, 1.0])
    assert lo == hi == pytest.approx(20 / 21)
    again = bootstrap_iou([True, False, True], [True, True, False], ["a", "a", "b"], [3.0, 3.0, 1.0], seed=4)
    assert again == bootstrap_iou([True, False, True], [True, True, False], ["a", "a", "b"], [3.0, 3.0, 1.0], seed=4)


def test_stratum_shares_give_successes_a_third():
    """Five strata, 30 draws: equal shares would give the two success strata
    7 + 2 = 9 (one has only 2 cells); they get ceil(30/3) = 10 (8 + 2), the
    other three the remaining 20 (7, 7, 6)."""
    pools = {"success, a": 100, "success, b": 2, "fold, a": 100, "tip_contact, a": 100, "no_envelope, a": 100}
    share = stratum_shares(pools, 30, ["success, a", "success, b"])
    assert share == {"success, a": 8, "success, b": 2, "fold, a": 7, "tip_contact, a": 7, "no_envelope, a": 6}
    # a success stratum larger than a third by equal shares keeps its equal share
    share = stratum_shares({"success, a": 100, "fold, a": 100}, 10, ["success, a"])
    assert share == {"success, a": 5, "fold, a": 5}
    # more draws than cells: everything
    assert stratum_shares({"success, a": 3, "fold, a": 4}, 50, ["success, a"]) == {"success, a": 3, "fold, a": 4}


def test_draw_stratified_is_deterministic_and_counts_the_strata():
    keys = np.array(["success, x"] * 5 + ["fold, x"] * 50 + ["tip_contact, x"] * 45)
    idx, strata = draw_stratified(keys, 12, seed=2)
    again, _ = draw_stratified(keys, 12, seed=2)
    assert idx.tolist() == again.tolist() and len(set(idx.tolist())) == 12
    counts = {s.key: (s.grid_cells, s.drawn) for s in strata}
    assert counts == {"fold, x": (50, 4), "success, x": (5, 4), "tip_contact, x": (45, 4)}
    assert all(keys[i] == "success, x" for i in idx if i < 5)
    assert {s.key: s.weight for s in strata}["fold, x"] == pytest.approx(12.5)


def test_stratum_keys_bin_demand_and_size():
    """Under skin: below 0.3, at or above, slid (the demand reached mu = 2);
    under creep one bin."""
    out = np.array([Outcome.SUCCESS, Outcome.SUCCESS, Outcome.NO_ENVELOPE, Outcome.FOLD], dtype=np.int8)
    demand = np.array([0.1, 0.3, 2.0, 0.0])
    small = np.array([True, False, True, False])
    assert stratum_keys(out, demand, 2.0, "skin", small).tolist() == [
        "success, demand<0.3, small", "success, demand>=0.3, large", "no_envelope, slid, small",
        "fold, demand<0.3, large"]
    assert stratum_keys(out, np.zeros(4), 0.0, "creep", small)[2] == "no_envelope, frictionless, small"


def test_tip_rule():
    """A contact on the capsule's end cap projects beyond the end (1e-4 to
    3e-3 l in MuJoCo): on the tip; a contact along the side, even 1e-3 l from
    the end, is not (the engine's tip is its line's end point)."""
    assert on_tip(1.0001, 1.0, 1e-6) and on_tip(0.6, 0.6, 1e-6)
    assert not on_tip(0.999, 1.0, 1e-6)


def _engine_row(outcome, force=0.5, links=(2, 4), events=(), end=1.0):
    return {"outcome": outcome, "max_force": force, "force_limit": 1.0, "links": list(links),
            "events": [list(e) for e in events], "end_factor": 3.0, "reference_progress": end / 3.0,
            "end_progress": end}


def _model_row(outcome, force=0.5, links=(1, 2, 4), end=0.3):
    return {"outcome": outcome, "max_force": force, "links": list(links), "end_progress": end}


def test_disagreement_classes_by_rule():
    """Each rule of :func:`disagreement_class` on a row made for it."""
    assert disagreement_class(_model_row("success", 0.99), _engine_row("force_limit", 1.01)) == \
        "at the force limit (within 2%)"
    assert disagreement_class(_model_row("success", 0.5), _engine_row("force_limit", 1.5)) == \
        "force: model success -> MuJoCo force_limit"
    assert disagreement_class(_model_row("success", end=1.2), _engine_row("no_envelope", end=1.0)) == \
        "model envelops after MuJoCo's end of actuation"
    assert disagreement_class(_model_row("no_envelope"), _engine_row("tip_contact")) == \
        "tip contact in MuJoCo: model no_envelope"
    assert disagreement_class(_model_row("tip_contact"), _engine_row("success")) == \
        "tip contact in the model: MuJoCo success"
    lifted = _engine_row("no_envelope", events=((0.0, "link 1 contact"), (0.17, "link 2 contact"),
                                                (0.25, "link 1 release"), (0.28, "link 4 contact")))
    assert disagreement_class(_model_row("success"), lifted) == \
        "model success, MuJoCo link-1 lift-off -> no_envelope"
    assert disagreement_class(_model_row("no_envelope"), _engine_row("success", links=(1, 2, 4))) == \
        "same contacts, enveloped in MuJoCo only (a gap at 180 deg)"
    assert disagreement_class(_model_row("fold"), _engine_row("success")) == "model fold -> MuJoCo success"


def test_mujoco_regime_pairs_each_law():
    """skin: the no-slip pass on (rigid stick); creep: off (creeping friction); nothing else changes."""
    base = MujocoSettings(timestep=0.0005)
    assert mujoco_regime("skin", base) == MujocoSettings(timestep=0.0005, noslip_iterations=NOSLIP_ITERATIONS)
    assert mujoco_regime("creep", base) == base
    with pytest.raises(ValueError, match="contact_law"):
        mujoco_regime("glue")
    # the creep's frictionless limit: creep only, written as condim 1
    assert mujoco_regime("creep", MujocoSettings(frictionless=True)).frictionless
    with pytest.raises(ValueError, match="frictionless"):
        mujoco_regime("skin", MujocoSettings(frictionless=True))
    text = hand_mjcf(HandDesign(), GraspObject(0.5, 0.1), settings=MujocoSettings(frictionless=True))
    assert 'condim="1"' in text and 'condim="3"' in hand_mjcf(HandDesign(), GraspObject(0.5, 0.1))


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_families_build_graspable_hands(name):
    """Every family's corners of its grid give a valid hand and object that
    the approaching hand touches at some offset of the grid."""
    fam = FAMILIES[name]
    for size in (fam.sizes[0], fam.sizes[-1]):
        for ratio in (fam.torque_ratios[0], fam.torque_ratios[-1]):
            hand, shape = fam.build(size, ratio)
            x, y = object_centre(as_hand(hand), shape, 0.3)
            assert x == 0.3 and np.isfinite(y)


def test_creep_law_lifts_link1_off_in_the_issue_cells():
    """Issue cells (0.8, 0.1725, 1.3) and (0.7, 0.2075, 2.1), scenario 1:
    under creep the engine releases link 1 at tau1 = 0.251 / 0.218 (MuJoCo
    without its no-slip pass: 0.251 / 0.221) and ends no_envelope on links 2
    and 4; under skin the same cells succeed on links 1, 2, 4."""
    for (r, x_c, ratio), release in (((0.8, 0.1725, 1.3), 0.251), ((0.7, 0.2075, 2.1), 0.218)):
        params = HandDesign().core_parameters()
        creep = engine.trace_grasp("1", r, x_c, ratio, contact_law="creep", **params)
        names = [engine.EVENT_NAMES[int(e[0])] for e in creep.events]
        first_release = creep.events[names.index("release")]
        assert (int(first_release[1]), int(first_release[2])) == (0, 0)  # finger 1, link 1
        assert float(first_release[4]) == pytest.approx(release, abs=1e-3)
        assert creep.outcome == Outcome.NO_ENVELOPE and creep.final_contacts == (2, 4)
        skin = engine.trace_grasp("1", r, x_c, ratio, **params)
        assert skin.outcome == Outcome.SUCCESS and skin.final_contacts == (1, 2, 4)


@needs_mujoco
def test_envelopment_uses_the_shapes_normals_not_the_meshs():
    """An ellipse turned 45 deg at (0.5, -0.26, 3), creep: the engine envelops
    with links 2, 3, 4 at F = 0.589, the largest gap between their normals
    177.8 deg. MuJoCo's mesh has quantised face normals, opposite faces
    exactly antiparallel, which made that gap 180 deg (no envelopment, F =
    4.5 at the end); judged on the ellipse's own normals at MuJoCo's contact
    points the grasp succeeds with the same links and force (2 %)."""
    hand, shape = FAMILIES["ellipse45"].build(0.5, 3.0)
    model = _hand_model(Case(hand, shape, -0.26), "creep")
    assert model["outcome"] == "success" and model["links"] == [2, 3, 4]
    run = run_engine(hand, shape, "1", offset=-0.26, settings=mujoco_regime("creep"),
                     ramp=RampSettings(end_factor=1.0))
    assert run.grasp.outcome == Outcome.SUCCESS and run.grasp.links == (2, 3, 4)
    assert run.grasp.max_force == pytest.approx(model["max_force"], rel=0.02)


@needs_mujoco
@pytest.mark.slow
def test_mujoco_without_noslip_lifts_link1_off_as_creep():
    """The same cells in MuJoCo without its no-slip pass: link 1 releases at
    tau1 = 0.251 / 0.221 (within 0.005 of the engine's creep 0.251 / 0.218)
    and the grasp ends not enveloped on links 2, 4."""
    for (r, x_c, ratio), release in (((0.8, 0.1725, 1.3), 0.251), ((0.7, 0.2075, 2.1), 0.218)):
        g = run_engine(HandDesign(torque_ratio=ratio), GraspObject(r, x_c), "1", settings=mujoco_regime("creep")).grasp
        last = max(s for s, name in g.events if name == "link 1 release")
        assert last == pytest.approx(release, abs=0.005)
        assert g.outcome == Outcome.NO_ENVELOPE and g.links == (2, 4)


@needs_mujoco
def test_shorter_actuation_turns_late_envelopment_into_no_envelope():
    g = EngineGrasp(Outcome.SUCCESS, end_progress=1.5, reference_progress=1.0, end_factor=3.0,
                    max_force=0.5, force_limit=1.0, links=(1, 2, 4), events=())
    assert g.outcome_at(3.0) == Outcome.SUCCESS
    assert g.outcome_at(1.2) == Outcome.NO_ENVELOPE


#: Cells per law of the paper-grid samples of docs/crosscheck.md, by scenario.
PAPER_SAMPLE = {"1": 150, "2": 100}
#: Cells per law of each family's sample (seed 0), and of its half-step check (seed 1).
FAMILY_SAMPLE, STEP_SAMPLE = 30, 20
#: Targets of issue 20 not met, as measured (docs/crosscheck.md, "Results per law"): strict, so a
#: change of the model or of MuJoCo that meets them shows here and in the docs' tables.
MISSED = {
    ("paper", "1", "skin"): "IoU 0.894 [0.777, 0.988]: 3 at the force limit, 2 gaps at 180 deg, 1 link-1 lift-off",
    ("paper", "2", "skin"): "IoU 0.675: MuJoCo's rigid stick lifts link 1 or 3 off (7 of 11)",
    ("paper", "2", "creep"): "IoU 0.866: MuJoCo's creep unfinished at the ramp rate (7 force disagreements)",
    ("ellipse0", "1", "skin"): "76.7 %: 5 force disagreements (MuJoCo's rigid-stick split of the load)",
    ("three_link", "1", "skin"): "83 %: 5 force disagreements",
    ("three_link", "1", "creep"): "83 %: MuJoCo's creep unfinished at the ramp rate (4 force disagreements)",
}


def _target(family, scenario, law):
    reason = MISSED.get((family, scenario, law))
    marks = [pytest.mark.xfail(strict=True, reason=f"measured {reason}")] if reason else []
    return pytest.param(family, scenario, law, marks=marks, id=f"{family}-{scenario}-{law}")


@needs_mujoco
@pytest.mark.slow
@pytest.mark.parametrize(("family", "scenario", "law"),
                         [_target("paper", sc_, law) for sc_ in ("1", "2") for law in ("skin", "creep")])
def test_contact_engine_overlaps_mujoco_on_the_paper_grid(family, scenario, law):
    """Issue 20 target: on 150 (scenario 1) or 100 (scenario 2) stratified
    cells of the paper's grid the estimated IoU of the engine's and MuJoCo's
    success sets (MuJoCo in the law's regime) is at least 0.9."""
    result = crosscheck_sample(PAPER_SAMPLE[scenario], 0, scenario, ("contacts",), contact_law=law, progress=False)
    o = result.overlap("contacts")
    print(f"scenario {scenario}, {law}: IoU {o.estimate:.3f} [{o.low:.3f}, {o.high:.3f}], "
          f"agreement {result.confusion('contacts').agreement:.1%}, classes {result.disagreement_classes('contacts')}")
    assert o.estimate >= 0.9


@needs_mujoco
@pytest.mark.slow
@pytest.mark.parametrize(("family", "scenario", "law"),
                         [_target(f, "1", law) for f in sorted(FAMILIES) for law in ("skin", "creep")])
def test_contact_engine_agrees_with_mujoco_on_each_family(family, scenario, law):
    """Issue 20 target: on 30 stratified cells of each general family the
    success agreement is at least 90 %."""
    result = crosscheck_sample(FAMILY_SAMPLE, 0, scenario, ("contacts",), contact_law=law, family=family,
                               progress=False)
    print(f"{family}, {law}: agreement {result.confusion('contacts').agreement:.1%}, "
          f"classes {result.disagreement_classes('contacts')}")
    assert result.confusion("contacts").agreement >= 0.90


#: The half-step check's sample per family (cells, seed): docs/crosscheck.md's runs.
STEP_RUNS = dict.fromkeys(FAMILIES, (STEP_SAMPLE, 1)) | {"three_link": (FAMILY_SAMPLE, 0)}
#: Families whose half-step check flips cells at 1 ms under skin, as measured.
STEP_FLIPS = {
    "ellipse0": "2 of 20 flip (force_limit -> success)",
    "ellipse90": "1 of 20 flips (success -> tip_contact)",
    "square": "3 of 20 flip (force_limit -> success twice, success -> no_envelope)",
    "three_link": "2 of 30 flip",
}


@needs_mujoco
@pytest.mark.slow
@pytest.mark.parametrize("family", [pytest.param(f, marks=[pytest.mark.xfail(strict=True, reason=STEP_FLIPS[f])]
                                                 if f in STEP_FLIPS else []) for f in sorted(FAMILIES)])
def test_half_the_step_flips_nothing(family):
    """Issue 20: MuJoCo's settings are converged in the step for every family:
    at half the step (0.5 ms, the same sampling) no cell of the sample changes
    its success (skin: the no-slip pass, the regime that flips)."""
    count, seed = STEP_RUNS[family]
    result = crosscheck_sample(count, seed, "1", ("contacts",), contact_law="skin", family=family,
                               progress=False, step_check=True)
    assert not result.step_flips()


@needs_mujoco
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


@needs_mujoco
def test_cli_sample_prints_the_statistics_and_saves_rows(tmp_path):
    """One cell under one law: the matrix, the accuracy, the IoU with its
    interval, and the JSON with the rows and statistics per law."""
    import json

    from underact import __version__

    out = tmp_path / "cc.json"
    result = CliRunner().invoke(app, ["crosscheck", "--sample", "1", "--seed", "1", "--jobs", "1", "-q",
                                      "--contact-law", "creep", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "mechanics contacts, success" in result.output and "success IoU" in result.output
    saved = json.loads(out.read_text())
    assert saved["contact_laws"] == ["creep"]
    law = saved["results"]["creep"]
    assert law["underact_version"] == __version__ and len(law["rows"]) == 1
    assert law["mujoco"]["noslip_iterations"] == 0
    assert {"estimate", "low", "high", "raw"} <= set(law["statistics"]["contacts"]["success_iou"])
    assert {"radius", "offset", "torque_ratio", "model", "engine"} <= set(law["rows"][0])


@pytest.mark.parametrize(("args", "flag"), [
    (["--sample", "2", "--mechanics", "foo"], "--mechanics"),
    (["--sample", "2", "--scenario", "1a"], "--scenario"),
    (["--sample", "2", "--jobs", "0"], "--jobs"),
    (["--sample", "-1"], "--sample"),
    (["--side-contact-survey", "-1"], "--side-contact-survey"),
    (["--out", "x.json"], "--out"),
    (["--side-contact-survey", "2", "--sample", "3"], "--side-contact-survey"),
    (["--sample", "2", "--out", "/nonexist/x.json"], "--out"),
    (["-r", "0"], "--radius"),
    (["--sample", "2", "--contact-law", "glue"], "--contact-law"),
    (["--sample", "2", "--family", "torus"], "--family"),
    (["--sample", "2", "--family", "square", "--scenario", "2"], "--scenario"),
    (["--sample", "2", "--family", "square", "--mechanics", "paper"], "--mechanics"),
    (["--sample", "2", "--mechanics", "paper"], "--mechanics"),
    (["--sample", "2", "--end-factor", "0"], "--end-factor"),
    (["--sample", "2", "--mujoco-frictionless"], "--mujoco-frictionless"),
    (["--mujoco-frictionless", "--contact-law", "creep"], "--mujoco-frictionless"),
    (["--sample", "2", "--timestep", "0.01"], "--timestep"),
])
def test_cli_bad_option_is_one_line_before_any_work(args, flag):
    """Refused with exit 2 and one line naming the flag the user typed, before
    any grid or MuJoCo run (``--out`` into a missing directory included)."""
    result = CliRunner().invoke(app, ["crosscheck", *args])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and flag in lines[0] and "Traceback" not in result.output
    assert "object_radius" not in lines[0] and "end_factor" not in lines[0]


def test_cli_help_metavars():
    """Numbers are NUMBER, counts N, names NAME, as in the other commands."""
    text = re.sub(r"\s+", " ", CliRunner().invoke(app, ["crosscheck", "--help"], terminal_width=200).output)
    for option, metavar in (("--radius", "NUMBER"), ("--xc", "NUMBER"), ("--torque-ratio", "NUMBER"),
                            ("--end-factor", "NUMBER"), ("--sample", "N"), ("--seed", "N"), ("--jobs", "N"),
                            ("--side-contact-survey", "N"), ("--mechanics", "NAME"), ("--contact-law", "NAME"),
                            ("--family", "NAME"), ("--scenario", "NAME"), ("--out", "FILE"),
                            ("--timestep", "NUMBER")):
        assert re.search(re.escape(option) + r"(?: -\w)? " + metavar + r"\b", text), option


def test_family_population_universe_is_the_law_independent_first_touch():
    """A family's cells are those the hand touches (not a miss, not the palm
    first), the same under both laws."""
    skin, creep = family_population("palm", "skin"), family_population("palm", "creep")
    assert skin.size.size == creep.size.size > 0
    assert np.array_equal(skin.offset, creep.offset)
    assert not np.isin(skin.outcome, (Outcome.MISS, Outcome.BASE_CONTACT)).any()
