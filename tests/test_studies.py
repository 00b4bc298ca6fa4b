"""The two studies of the paper's open questions: fair comparisons, brute force, equal shapes."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from underact.core import shapes
from underact.design import Finger, Hand
from underact.errors import InvalidParameterError
from underact.objects import Circle
from underact.objectset import ObjectSet, set_quality
from underact.optimize import optimise
from underact.studies import (
    Family,
    asymmetric_space,
    asymmetry_study,
    equal_area_polygon,
    main,
    shape_study,
    symmetric_space,
)

#: A quick asymmetry study: two circles, one error, a centred and an off-centre target.
QUICK = {"radii": (0.4, 0.7), "sigmas": (0.3,), "targets": (0.0, 0.3), "coarse": 8, "refine": 8}


@pytest.fixture(scope="module")
def asymmetry():
    return asymmetry_study(**QUICK)


def test_tied_finger2_reproduces_the_symmetric_search():
    """With no finger-2 variable freed the asymmetric search is the symmetric one from its
    optimum: the same designs and values, exactly."""
    tied = asymmetry_study(**QUICK, finger2=())
    for row in tied.rows:
        assert row.asymmetric.design == row.again.design
        assert row.asymmetric.value == row.again.value
        assert row.asymmetric.grasps == row.again.grasps
    assert asymmetric_space(0.3, ()) == symmetric_space(0.3)


def test_tied_designs_of_the_asymmetric_space_score_as_the_symmetric_ones():
    """Every design of a symmetric search, put in the asymmetric space with finger 2 tied,
    builds the same hand and the same set quality, bit for bit."""
    objects = ObjectSet.from_sizes(QUICK["radii"])
    sym_space, asym_space = symmetric_space(0.3), asymmetric_space(0.3)
    res = optimise(sym_space, objects, 0.3, coarse=8, refine=0)
    for e in res.evaluations[1:]:
        hand = asym_space.hand(e.design)
        assert hand.symmetric_hand and hand == sym_space.hand(e.design)
        assert set_quality(hand, objects, 0.3, x_t=0.3).value == e.value


def test_asymmetric_is_at_least_the_symmetric(asymmetry):
    """The symmetric optimum is in the asymmetric space and evaluated first, so the asymmetric
    search never ends below it; the same holds for the symmetric search run again."""
    assert [(r.sigma, r.x_t) for r in asymmetry.rows] == [(0.3, 0.0), (0.3, 0.3)]
    for row in asymmetry.rows:
        assert row.asymmetric.value >= row.symmetric.value > 0
        assert row.again.value >= row.symmetric.value
        assert row.gain >= 1.0
        budget = 1 + QUICK["coarse"] + QUICK["refine"]  # the paper's design, coarse, refinement
        assert row.symmetric.designs <= budget
        assert row.again.designs <= budget + 1 and row.asymmetric.designs <= budget + 1
        for name in ("torque_ratio", "rest_proximal", "rest_distal"):
            assert name + "2" in row.asymmetric.design and name + "2" not in row.symmetric.design
        assert row.paper == set_quality(Hand(), ObjectSet.from_sizes(QUICK["radii"]), 0.3,
                                        x_t=row.x_t).value
    best_sym = [max(r.symmetric.value, r.again.value) for r in asymmetry.rows]
    assert asymmetry.better == sum(r.asymmetric.value > 1.02 * s
                                   for r, s in zip(asymmetry.rows, best_sym, strict=True))


def test_asymmetry_study_is_deterministic(asymmetry):
    again = asymmetry_study(**QUICK)
    assert [(r.asymmetric.design, r.asymmetric.value) for r in again.rows] == \
        [(r.asymmetric.design, r.asymmetric.value) for r in asymmetry.rows]


def test_asymmetry_tables_and_record(asymmetry):
    text = asymmetry.to_markdown()
    assert text.startswith("| σ/l | x_t/l |") and text.count("\n| 0.3 |") == 2
    assert f"{asymmetry.better} of 2 cells" in text
    d = json.loads(json.dumps(asymmetry.to_dict()))
    assert d["underact_version"] and d["parameters"]["seed"] == 0
    assert d["parameters"]["finger2"] == ["torque_ratio", "rest_proximal", "rest_distal"]
    assert d["rows"][1]["asymmetric"]["value"] == asymmetry.rows[1].asymmetric.value
    for row, found in zip(d["rows"], asymmetry.rows, strict=True):  # bound warnings recorded
        assert row["symmetric"]["on_bounds"] == list(found.symmetric.on_bounds)
        assert all("search bound" in line for line in found.symmetric.on_bounds)


def _brute_normalised(family, radii, sigma, ratios):
    """The paper's normalised average straight from set_quality (Fig. 11(d))."""
    q = np.array([[set_quality(Hand.symmetric(Finger(torque_ratios=(t,))), family.shape(r),
                               sigma).value for t in ratios] for r in radii])
    top = q.max(axis=1, keepdims=True)
    assert np.all(top > 0)
    return (q / top).mean(axis=0)


def test_circle_best_ratio_is_the_brute_force_one():
    """r/l = 0.3 and 0.4 at sigma/l = 0.5 peak near tau_r/k_r = 1: the best of the grid is
    interior, and the study's curve and choice are set_quality's by brute force."""
    radii, ratios = (0.3, 0.4), (0.5, 0.9, 1.5, 2.5)
    study = shape_study(radii, (0.5,), ratios, (Family("circle"),))
    brute = _brute_normalised(Family("circle"), radii, 0.5, ratios)
    np.testing.assert_allclose(study.normalised[0, 0], brute, rtol=1e-12)
    best = ratios[int(np.argmax(brute))]
    assert study.best_ratio(0, 0) == best == 0.9
    row = study.rows[0]
    assert row.best_ratio == best and row.at_circle == 1.0 and row.sizes == 2


def test_round_ellipse_family_is_the_circle_family():
    """An ellipse of aspect 1 is the circle at any angle (its engine functions equal the
    circle's): the same Q at every size and ratio, the same best ratio."""
    fams = (Family("circle"), Family("ellipse", 1.0, 0.0), Family("ellipse", 1.0, 30.0))
    study = shape_study((0.3, 0.6), (0.5,), (0.5, 1.0, 2.0), fams)
    assert np.all(study.q[0] > 0)
    np.testing.assert_allclose(study.q[1], study.q[0], rtol=1e-9)
    np.testing.assert_allclose(study.q[2], study.q[0], rtol=1e-9)
    assert {r.best_ratio for r in study.rows} == {study.best_ratio(0, 0)}
    assert [r.at_circle for r in study.rows] == [1.0, 1.0, 1.0]


def test_families_have_the_circles_area():
    """Ellipse: pi a b = pi r^2 by construction. Polygon: the cells of a 0.004 l grid inside
    its signed distance, against pi r^2 (the grid's error, about perimeter x step / 2, is
    below 1%)."""
    e = Family("ellipse", 2.0, 45.0).shape(0.5)
    assert math.pi * e.a * e.b == pytest.approx(math.pi * 0.25, rel=1e-12) and e.a == pytest.approx(2 * e.b, rel=1e-15)
    h = 0.004
    g = np.arange(-0.8, 0.8, h) + h / 2
    for sides, angle in ((4, 45.0), (6, 30.0)):
        p = equal_area_polygon(sides, 0.5, angle)
        params = p.params
        inside = sum(shapes.signed_distance(p.kind, params, 0.0, 0.0, x, y) <= 0
                     for x in g for y in g)
        assert inside * h * h == pytest.approx(math.pi * 0.25, rel=1e-2)
    assert Family("polygon", sides=4, angle=45.0).shape(0.5) == equal_area_polygon(4, 0.5, 45.0)
    assert Family("circle").shape(0.4) == Circle(0.4)


def test_a_circle_family_is_added_as_the_reference():
    study = shape_study((0.3,), (0.5,), (0.5, 1.0), (Family("ellipse", 1.5, 90.0),))
    assert [f.kind for f in study.families] == ["circle", "ellipse"]
    assert "the circle's best" in study.to_markdown()
    d = json.loads(json.dumps(study.to_dict(), allow_nan=True))
    assert d["underact_version"] and len(d["q"]) == 2 and d["parameters"]["x_t"] == 0.0


def test_best_worst_case_over_the_families():
    """The ratio whose worst family (relative to its own best) is best, by brute force."""
    fams = (Family("circle"), Family("ellipse", 2.0, 90.0))
    ratios = (0.3, 0.7, 1.5, 3.0)
    study = shape_study((0.3, 0.5), (0.5,), ratios, fams)
    rel = np.array([_brute_normalised(f, (0.3, 0.5), 0.5, ratios) for f in fams])
    rel /= rel.max(axis=1, keepdims=True)
    k = int(np.argmax(rel.min(axis=0)))
    assert study.worst_case(0) == (ratios[k], pytest.approx(rel[:, k].min(), rel=1e-12))
    assert study.worst_case(0)[1] >= min(r.at_circle for r in study.rows)
    assert f"τᵣ/kᵣ = {ratios[k]:.2g}, keeps at least" in study.to_markdown()


def test_a_family_never_grasped_has_no_best_ratio():
    """A 2:1 ellipse of the area of r/l = 0.9 lying down is 2.55 l wide: it does not pass
    between the paper's fingertips (2.50 l apart), so it has no range at any ratio."""
    study = shape_study((0.9,), (0.5,), (0.5, 1.0), (Family("circle"), Family("ellipse", 2.0, 0.0)))
    circle, lying = study.rows
    assert circle.sizes == 1 and circle.at_circle == 1.0
    assert lying.sizes == 0 and math.isnan(lying.best_ratio) and math.isnan(lying.at_circle)
    assert "| ellipse 2:1 at 0° | - | - | - | - | 0 |" in study.to_markdown()


@pytest.mark.parametrize(("call", "name"), [
    (lambda: shape_study(torque_ratios=(1.0,)), "torque_ratios"),
    (lambda: shape_study(torque_ratios=(2.0, 1.0)), "torque_ratios"),
    (lambda: shape_study(radii=(5.0,)), "radii"),
    (lambda: shape_study(families=("circle",)), "families"),
    (lambda: asymmetry_study(sigmas=(0.0,)), "sigmas"),
    (lambda: asymmetry_study(targets=(3.0,)), "targets"),
    (lambda: asymmetry_study(threshold=-1), "threshold"),
    (lambda: asymmetric_space(0.0, ("palm_width",)), "finger2"),
    (lambda: Family("cone"), "kind"),
    (lambda: Family("ellipse", 0.5), "aspect"),
    (lambda: Family("polygon", sides=2), "sides")])
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(InvalidParameterError, match=f"^{name} "):
        call()


def test_main_prints_the_quick_tables(capsys, tmp_path):
    assert main(["shapes", "--quick", "--json", str(tmp_path / "shapes.json")]) == 0
    out = capsys.readouterr().out
    assert "σ/l = 0.5: the circle's best" in out and "| circle |" in out
    assert json.loads((tmp_path / "shapes.json").read_text())["study"] == "shapes"
