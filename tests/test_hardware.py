"""Hardware sizing: the spec sheet's equations by hand, its invariances, its files and its refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from underact import __version__
from underact.core.outcomes import is_enveloped
from underact.design import Finger, Hand, HandDesign
from underact.errors import InvalidParameterError
from underact.hands import grasps
from underact.hardware import object_run, spec_sheet
from underact.units import GRAVITY, HandHardware, force_limit_for, sliding_force

PALM = Hand((Finger((25.0, 45.0)), Finger((35.0, 30.0), (1.0, 0.8), (1.0, 0.6), (1.5,))), palm_width=0.3)
THREE = Hand.symmetric(Finger((25.0, 30.0, 30.0), (1.0, 0.8, 0.6), (1.0, 0.7, 0.5), (1.2, 1.5)))


def test_paper_hand_by_hand():
    """The paper's hand (25/45 deg, k_r = 1, tau_r/k_r = 1) on r = 0.5 l, l = 0.05 m, 2 N.

    The model: the grasps envelop the object for x_c in [-0.26, 0.26] l (at
    +-0.27 l they end without envelopment); the largest F_Ru l/k1 over that run
    is 9.0417 at x_c = 0, where the grasp ends at tau_end = 1.1904 k1. By hand:

    * k1 = 2 N x 0.05 m / 9.0417 = 0.011060 N m/rad; k2 = k_r k1 = 0.011060;
    * k1/l = 0.22120 N, so F_Ru = 9.0417 x 0.22120 N = 2.000 N (the budget);
    * r1 = 0.15 l / max(1, tau_r = 1) = 7.5 mm; r2 = tau_r r1 = 7.5 mm;
    * T = tau_end k1 / r1 = 1.1904 x 0.011060 / 0.0075 = 1.7554 N;
      M = T r1 = 0.013165 N m (spool = r1: the proximal torque tau_end k1).
    """
    spec = spec_sheet(Hand(), [0.5], link_length=0.05, force_budget=2.0)
    # the run and its worst force, independently of spec_sheet
    x = np.round(np.arange(-30, 31) * 0.01, 10)
    b = grasps(Hand(), 0.5, x)
    inside = np.abs(x) <= 0.26 + 1e-12
    assert is_enveloped(b.outcome[inside]).all() and not is_enveloped(b.outcome[[0, -1]]).any()
    worst = float(b.max_force[inside].max())
    assert worst == pytest.approx(9.0417, rel=1e-4) and float(b.max_force[30]) == worst
    tau_end = float(b.end_progress[30])
    assert tau_end == pytest.approx(1.1904, rel=1e-4)
    run = spec.objects[0]
    assert run.run == (-0.26, 0.26) and run.max_force == worst and run.end_torque == tau_end

    k1 = 2.0 * 0.05 / worst
    assert spec.proximal_stiffness == pytest.approx(k1, rel=1e-12)
    assert spec.proximal_stiffness == pytest.approx(0.011060, rel=1e-4)
    np.testing.assert_allclose(spec.joint_stiffnesses, [[k1, k1], [k1, k1]], rtol=1e-12)
    assert spec.force_unit == pytest.approx(0.22120, rel=1e-4)
    assert spec.max_force_newtons() == pytest.approx(2.0, rel=1e-12)
    assert spec.proximal_pulley_radius == pytest.approx(0.0075, rel=1e-12)
    np.testing.assert_allclose(spec.pulley_radii, 0.0075, rtol=1e-12)
    assert spec.tendon_tension == pytest.approx(tau_end * k1 / 0.0075, rel=1e-12)
    assert spec.tendon_tension == pytest.approx(1.7554, rel=1e-4)
    assert spec.actuator_torque == pytest.approx(0.013165, rel=1e-4)
    assert spec.actuator_torque == pytest.approx(spec.proximal_torque, rel=1e-12)
    assert spec.hardware.skin_stiffness == pytest.approx(1000 * k1 / 0.05**2, rel=1e-12)


def test_springs_and_pulleys_follow_the_design_ratios():
    """tau_r/k_r = 2.5, k_r = 0.6 on r = 0.5 and 0.3 l, l = 0.05 m, 2 N.

    tau_r = 2.5 x 0.6 = 1.5 > 1, so the distal pulley is the largest:
    r1 = 0.15 x 50 mm / 1.5 = 5 mm and r2 = 1.5 x 5 mm = 7.5 mm; k2 = 0.6 k1.
    The model's worst forces are 3.6462 (r = 0.5) and 8.2316 k1/l (r = 0.3,
    which drives): k1 = 2 x 0.05 / 8.2316 = 0.012148 N m/rad, so the larger
    object sees at most 3.6462 x 0.012148 / 0.05 = 0.8859 N; the r = 0.3 grasps
    also end at the larger torque, 0.67289 k1: T = 0.67289 x 0.012148 / 0.005
    = 1.6349 N.
    """
    spec = spec_sheet(HandDesign(torque_ratio=2.5, stiffness_ratio=0.6), [0.5, 0.3],
                      link_length=0.05, force_budget=2.0)
    big, small = spec.objects
    assert (big.max_force, small.max_force) == pytest.approx((3.6462, 8.2316), rel=1e-4)
    assert spec.driving == 1 and spec.end_object == 1
    k1 = 2.0 * 0.05 / small.max_force
    assert spec.proximal_stiffness == pytest.approx(k1, rel=1e-12)
    np.testing.assert_allclose(spec.joint_stiffnesses, [[k1, 0.6 * k1]] * 2, rtol=1e-12)
    np.testing.assert_allclose(spec.tendon_ratios, [[1.0, 1.5]] * 2, rtol=1e-12)
    np.testing.assert_allclose(spec.pulley_radii, [[0.005, 0.0075]] * 2, rtol=1e-12)
    assert spec.max_force_newtons(0) == pytest.approx(big.max_force * k1 / 0.05, rel=1e-12)
    assert spec.max_force_newtons(0) == pytest.approx(0.8859, rel=1e-3)
    assert spec.max_force_newtons(1) == pytest.approx(2.0, rel=1e-12)
    assert spec.tendon_tension == pytest.approx(small.end_torque * k1 / 0.005, rel=1e-12)
    assert spec.tendon_tension == pytest.approx(1.6349, rel=1e-4)


def test_three_link_fingers_and_a_given_spool():
    """Stiffnesses (1, 0.7, 0.5) k1 and tau_r/k_r (1.2, 1.5): tau_r = (1, 0.84, 0.75);
    r1 = 0.15 l = 7.5 mm at l = 0.05 m, r2 = 6.3 mm, r3 = 5.625 mm; a 10 mm
    spool turns T into M = T x 0.01 m."""
    spec = spec_sheet(THREE, [0.5], link_length=0.05, force_budget=2.0, spool_radius=0.01)
    k1 = spec.proximal_stiffness
    np.testing.assert_allclose(spec.tendon_ratios, [[1.0, 0.84, 0.75]] * 2, rtol=1e-12)
    np.testing.assert_allclose(spec.pulley_radii, [[0.0075, 0.0063, 0.005625]] * 2, rtol=1e-12)
    np.testing.assert_allclose(spec.joint_stiffnesses, [[k1, 0.7 * k1, 0.5 * k1]] * 2, rtol=1e-12)
    np.testing.assert_allclose(spec.link_lengths, [[0.05, 0.04, 0.03]] * 2, rtol=1e-12)
    assert spec.actuator_torque == pytest.approx(spec.tendon_tension * 0.01, rel=1e-12)
    assert spec.max_force_newtons() == pytest.approx(2.0, rel=1e-12)


def test_scale_invariance():
    """k1 = F l / F_norm: twice the link length, twice k1 (and r1), the same
    tension and force in newtons; three times the budget, three times k1 and T."""
    base = spec_sheet(PALM, [0.7], link_length=0.05, force_budget=2.0)
    long = spec_sheet(PALM, [0.7], link_length=0.1, force_budget=2.0)
    strong = spec_sheet(PALM, [0.7], link_length=0.05, force_budget=6.0)
    assert long.proximal_stiffness == pytest.approx(2 * base.proximal_stiffness, rel=1e-12)
    assert long.proximal_pulley_radius == pytest.approx(2 * base.proximal_pulley_radius, rel=1e-12)
    assert long.tendon_tension == pytest.approx(base.tendon_tension, rel=1e-12)
    assert long.max_force_newtons() == pytest.approx(base.max_force_newtons(), rel=1e-12)
    assert strong.proximal_stiffness == pytest.approx(3 * base.proximal_stiffness, rel=1e-12)
    assert strong.tendon_tension == pytest.approx(3 * base.tendon_tension, rel=1e-12)


def test_mirror_image_hand_has_the_mirrored_run():
    """Swapping an asymmetric hand's fingers mirrors it: a circle's run is
    mirrored and every sized number is the same. The palm hand's worst force
    on r = 0.7 l is off the centre (at x_c = 0.04 l), so the whole run counts."""
    a = spec_sheet(PALM, [0.7], link_length=0.05, force_budget=2.0)
    b = spec_sheet(Hand(PALM.fingers[::-1], palm_width=0.3), [0.7], link_length=0.05, force_budget=2.0)
    ra, rb = a.objects[0], b.objects[0]
    assert ra.run == (-rb.run[1], -rb.run[0]) and ra.run[0] != -ra.run[1]
    assert ra.max_force_offset == -rb.max_force_offset == pytest.approx(0.04)
    assert ra.max_force > ra.centre_force
    assert b.proximal_stiffness == pytest.approx(a.proximal_stiffness, rel=1e-12)
    assert b.tendon_tension == pytest.approx(a.tendon_tension, rel=1e-12)


def test_hand_design_is_its_hand():
    a = spec_sheet(HandDesign(), [0.5], link_length=0.05, force_budget=2.0)
    b = spec_sheet(Hand(), [0.5], link_length=0.05, force_budget=2.0)
    assert a.to_dict() == b.to_dict()


def test_files_record_everything(tmp_path):
    spec = spec_sheet(THREE, [0.5, 0.3], link_length=0.05, force_budget=2.0)
    paths = spec.write(tmp_path / "spec")
    assert [p.name for p in paths] == ["spec.md", "spec.json"]
    data = json.loads(paths[1].read_text())
    assert data["underact_version"] == __version__
    assert data["parameters"]["force_budget_N"] == 2.0 and data["parameters"]["link_length_m"] == 0.05
    assert data["parameters"]["hand"]["fingers"][0]["stiffnesses"] == [1.0, 0.7, 0.5]
    assert data["quantities"]["proximal_stiffness"]["value"] == spec.proximal_stiffness
    assert data["quantities"]["tendon_tension"]["unit"] == "N"
    assert data["driving_object"] == spec.objects[spec.driving].label
    text = paths[0].read_text()
    assert "| proximal stiffness | k1 |" in text and "N m/rad" in text and "tau_end k1 / r1" in text
    assert all(o.label in text for o in spec.objects) and "(sizes k1)" in text
    assert text.count("\n| 1 | ") == 3 and text.count("\n| 2 | ") == 3  # one row per joint


def test_sliding_force_is_the_budget_of_the_paper_example():
    """Section 2.1: a 400 g can on wood (mu 0.35): 0.35 x 0.4 x 9.80665 = 1.3729 N."""
    assert sliding_force(0.4, 0.35) == pytest.approx(1.3729, rel=1e-4)
    assert force_limit_for(0.4, 0.35, HandHardware()) == pytest.approx(
        sliding_force(0.4, 0.35) / (0.1 / 0.075), rel=1e-12)
    assert sliding_force(1.0, 1.0) == GRAVITY


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"force_budget": 0.0}, "force_budget"),
    ({"force_budget": -1.0}, "force_budget"),
    ({"force_budget": float("nan")}, "force_budget"),
    ({"force_budget": 1e6}, "force_budget"),
    ({"force_budget": 1e-6, "link_length": 1e-4}, "force_budget"),  # k1 = 1.1e-11 N m/rad
    ({"link_length": 0.0}, "link_length"),
    ({"link_length": "abc"}, "link_length"),
    ({"proximal_pulley_radius": 0.0}, "proximal_pulley_radius"),
    ({"proximal_pulley_radius": 0.06}, "proximal_pulley_radius"),  # wider than the 50 mm link
    ({"spool_radius": -0.01}, "spool_radius"),
    ({"scenario": "3"}, "scenario"),
    ({"objects": []}, "objects"),
    ({"objects": [1.1]}, "objects"),  # no envelopment at the centre
    ({"objects": [3.0]}, "object_radius"),
    ({"hand": "paper"}, "hand"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"hand": Hand(), "objects": [0.5], "link_length": 0.05, "force_budget": 2.0} | kwargs
    hand, objects = args.pop("hand"), args.pop("objects")
    with pytest.raises(InvalidParameterError, match=f"^{name} = "):
        spec_sheet(hand, objects, **args)


def test_no_run_says_what_the_centre_does():
    with pytest.raises(InvalidParameterError, match="no_envelope"):
        object_run(Hand(), 1.1)
