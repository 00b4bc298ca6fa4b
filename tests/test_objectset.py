"""Object sets and a hand's quality on them: the paper's measures for any hand and any set."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ndtr

from underact import hands
from underact.core import quality as cq
from underact.design import Finger, Hand
from underact.errors import InvalidParameterError
from underact.objects import Circle, Ellipse, regular_polygon
from underact.objectset import ObjectSet, mirror_symmetric, parse_objects, set_quality
from underact.parameters import dollar_howe_2011 as dh
from underact.quality import quality
from underact.sweep import sweep

STEP = 0.02
#: A hand that is not mirror symmetric: finger 1's proximal rest angle 35 deg, finger 2's 25.
LOPSIDED = Hand((Finger(rest_angles=(35.0, 45.0)), Finger()))


# --- ObjectSet -------------------------------------------------------------------------------


def test_weights_are_normalised_and_checked():
    s = ObjectSet([0.4, Circle(0.6), "ellipse:0.5,0.3"], [1, 2, 1])
    assert s.weights == (0.25, 0.5, 0.25)
    assert [o.label for o in s.objects] == ["circle r=0.4", "circle r=0.6", "ellipse 0.5x0.3 at 0 deg"]
    assert ObjectSet([0.4, 0.6]).weights == (0.5, 0.5)
    for bad, name in ((([0.4, 0.6], [1]), "weights"), (([0.4], [0]), "weights"),
                      (([0.4], [-1]), "weights"), (([0.4], [math.nan]), "weights"),
                      (([0.4], [math.inf]), "weights"), (([], ()), "objects"),
                      (([5.0], ()), "object_radius")):
        with pytest.raises(InvalidParameterError, match=f"^{name} "):
            ObjectSet(*bad)


def test_constructors():
    s = ObjectSet.from_sizes([0.4, 0.5, 0.6], [1, 1, 2])
    assert [o.radius for o in s.objects] == [0.4, 0.5, 0.6] and s.weights[2] == 0.5
    assert ObjectSet.single(0.5).weights == (1.0,)
    u = ObjectSet.from_distribution(0.4, 0.8, 5)
    np.testing.assert_allclose([o.radius for o in u.objects], [0.4, 0.5, 0.6, 0.7, 0.8])
    assert u.weights == pytest.approx((0.2,) * 5)
    # normal density at -2, -1, 0, 1, 2 std: weights exp(-2), exp(-1/2), 1, ... normalised
    n = ObjectSet.from_distribution(0.4, 0.8, 5, distribution="normal")
    raw = np.exp(-0.5 * np.array([-2, -1, 0, 1, 2.0]) ** 2)
    np.testing.assert_allclose(n.weights, raw / raw.sum(), rtol=1e-12)
    c = ObjectSet.from_distribution(0.4, 0.8, 3, distribution=lambda r: r**2)
    np.testing.assert_allclose(c.weights, np.array([0.16, 0.36, 0.64]) / 1.16, rtol=1e-12)
    assert len(ObjectSet.from_distribution(0.5, 0.5, 1)) == 1
    with pytest.raises(InvalidParameterError, match="^high "):
        ObjectSet.from_distribution(0.8, 0.4)
    with pytest.raises(InvalidParameterError, match="^n "):
        ObjectSet.from_distribution(0.4, 0.8, 0)
    with pytest.raises(InvalidParameterError, match="^distribution "):
        ObjectSet.from_distribution(0.4, 0.8, distribution="cauchy")


def test_parse_objects():
    assert [o.label for o in parse_objects("circle:0.4,circle:0.6")] == ["circle r=0.4", "circle r=0.6"]
    assert [o.radius for o in parse_objects("0.4,0.6")] == [0.4, 0.6]
    shapes = parse_objects("ellipse:0.5,0.3,circle:0.4")
    assert isinstance(shapes[0], Ellipse) and shapes[1] == Circle(0.4)
    assert parse_objects("ellipse:0.5,0.3;0.4")[1] == Circle(0.4)
    assert parse_objects("ellipse:0.5,0.3,20")[0].angle == 20
    assert parse_objects("polygon:6,0.4,10,0.3")[1] == Circle(0.3)
    for bad in ("", "circle:0.4,,0.5", "blob:1"):
        with pytest.raises(InvalidParameterError, match="^object"):
            parse_objects(bad)


# --- Core: two-sided ranges ----------------------------------------------------------------


def test_contiguous_run():
    mask = [False, True, True, True, False, True]
    assert cq.contiguous_run(mask, 2) == (1, 4)
    assert cq.contiguous_run(mask, 0) == (0, 0)
    assert cq.contiguous_run(mask, 5) == (5, 6)
    assert cq.contiguous_run([True] * 4, 1) == (0, 4)


def test_interval_measures_reduce_to_the_paper_for_a_mirrored_range():
    """[-0.2, 0.5], x_t = 0.1, sigma = 0.5: Phi(0.8) - Phi(-0.6) = 0.5138915 (hand-derived)."""
    assert cq.interval_range_quality(-0.2, 0.5, 0.1, 0.5) == pytest.approx(0.7881446 - 0.2742531, abs=1e-7)
    assert cq.interval_range_quality(-0.3, 0.3, 0.2, 0.4) == cq.range_quality(0.3, 0.2, 0.4).item()
    assert cq.interval_range_quality(np.nan, np.nan, 0.0, 1.0) == 0.0
    x = np.round(np.arange(-10, 11) * 0.05, 10)
    force = 1.0 + x**2  # even in x: the paper's fold applies
    half = x[10:]
    paper = cq.force_quality(force[10:], 8, half, 0.15, 0.3)
    both = cq.interval_force_quality(force, x, 3, 18, 0.15, 0.3)
    assert both == pytest.approx(paper.item(), rel=1e-13)
    assert cq.interval_force_quality(force, x, 4, 5, 0.0, 1.0) == force[4]
    assert np.isnan(cq.interval_force_quality(force, x, 4, 4, 0.0, 1.0))
    assert cq.interval_force_quality(np.full(21, 2.5), x, 2, 19, 0.3, 0.2) == pytest.approx(2.5, rel=1e-14)


def test_blended_quality():
    qr, qf = np.array([0.5, 0.0, 0.8]), np.array([2.0, np.nan, 4.0])
    np.testing.assert_array_equal(cq.blended_quality(qr, qf, 0.5), cq.overall_quality(qr, qf))
    np.testing.assert_allclose(cq.blended_quality(qr, qf, 1.0), [0.25, 0.0, 0.64])
    np.testing.assert_allclose(cq.blended_quality(qr, qf, 0.0), [0.25, 0.0, 1 / 16])


# --- set_quality -----------------------------------------------------------------------------


@pytest.mark.parametrize("r", [0.3, 0.5, 0.8])
def test_paper_hand_equals_the_engine_sweep_and_its_quality(r):
    """Hand() on one circle: the numbers of quality(sweep(mechanics='contacts')) on the same grid."""
    ds = sweep(r, dh.offsets(STEP, 1.6), 1.0, mechanics="contacts", backend="serial", progress=False)
    for sigma, x_t in ((0.3, 0.0), (0.1, 0.25), (1.5, 0.6)):
        q = quality(ds, sigma=[sigma], x_t=[x_t])
        o = set_quality(Hand(), r, sigma, x_t=x_t, x_c_step=STEP).per_object[0]
        assert o.x_hi == q["x_cmax"].item() and o.x_lo == -o.x_hi
        assert o.q_range == pytest.approx(q["Q_xcmax"].item(), abs=1e-12)
        assert o.q_force == pytest.approx(q["Q_FRu"].item(), abs=1e-12)
        assert o.q == pytest.approx(q["Q"].item(), abs=1e-12)


def test_the_strict_rule_is_the_sweeps_too():
    ds = sweep(0.5, dh.offsets(STEP, 1.6), 0.6, mechanics="contacts", backend="serial", progress=False)
    hand = Hand.symmetric(Finger(torque_ratios=(0.6,)))
    q = quality(ds, sigma=[0.3], x_t=[0.0], range_rule="strict")
    o = set_quality(hand, 0.5, 0.3, range_rule="strict").per_object[0]
    assert (o.x_hi == q["x_cmax"].item()) or (math.isnan(o.x_hi) and np.isnan(q["x_cmax"].item()))
    assert o.q == pytest.approx(q["Q"].item(), abs=1e-12)


def test_one_object_set_and_weights():
    one = set_quality(Hand(), 0.5, 0.3)
    assert one.value == one.per_object[0].q and one.q_range == one.per_object[0].q_range
    a = set_quality(Hand(), ObjectSet([0.4, 0.7], [1, 3]), 0.3)
    b = set_quality(Hand(), ObjectSet([0.4, 0.7], [10, 30]), 0.3)
    assert a.value == b.value
    q4, q7 = (set_quality(Hand(), r, 0.3).value for r in (0.4, 0.7))
    assert a.value == pytest.approx(0.25 * q4 + 0.75 * q7, rel=1e-14)
    d = a.to_dict()
    assert d["underact_version"] and d["object_set"]["weights"] == [0.25, 0.75]
    assert len(d["per_object"]) == 2 and "circle r=0.7" in a.table()


def test_symmetric_hand_both_sides_equal_the_paper_range():
    """The general two-sided path on a mirror-symmetric hand: x_lo = -x_hi, the same Q."""
    finger = Finger(rest_angles=(30, 40), torque_ratios=(1.4,))
    for hand, r in ((Hand.symmetric(finger), 0.3), (Hand.symmetric(finger), 0.6),
                    (Hand.symmetric(finger, palm_width=0.3), 0.7)):
        paper = set_quality(hand, r, 0.4, x_t=0.1).per_object[0]
        both = set_quality(hand, r, 0.4, x_t=0.1, symmetric=False).per_object[0]
        assert both.x_lo == -both.x_hi == paper.x_lo < 0
        assert both.q == pytest.approx(paper.q, rel=1e-12)
        assert both.grasps > paper.grasps
    # and x_t -> -x_t changes nothing
    hand = Hand.symmetric(finger)
    assert set_quality(hand, 0.4, 0.4, x_t=0.2).value == pytest.approx(
        set_quality(hand, 0.4, 0.4, x_t=-0.2).value, rel=1e-14)


def test_asymmetric_hand_range_is_its_own_and_mirrors():
    """Finger 1 at 35 deg, finger 2 at 25: the range is not symmetric about the centre; the
    mirrored hand (fingers swapped) has the mirrored range and, with x_t -> -x_t, the same Q."""
    mirrored = Hand((LOPSIDED.fingers[1], LOPSIDED.fingers[0]))
    o = set_quality(LOPSIDED, 0.5, 0.3, x_t=0.1).per_object[0]
    m = set_quality(mirrored, 0.5, 0.3, x_t=-0.1).per_object[0]
    assert o.x_lo == -0.42 and o.x_hi == 0.28  # lopsided: further on finger 2's side (x < 0)
    assert (m.x_lo, m.x_hi) == (-o.x_hi, -o.x_lo)
    assert m.q == pytest.approx(o.q, rel=1e-12)
    # the ends are those of the full grid, simulated independently
    x = np.round(np.arange(-60, 61) * STEP, 10)
    full = hands.grasps(LOPSIDED, 0.5, x)
    start, stop = cq.contiguous_run(np.isin(full.outcome, (0, 1)), 60)
    assert (o.x_lo, o.x_hi) == (x[start], x[stop - 1])
    assert o.q_force == pytest.approx(
        cq.interval_force_quality(full.max_force, x, start, stop, 0.1, 0.3), rel=1e-14)
    q_range = ndtr((o.x_hi - 0.1) / 0.3) - ndtr((o.x_lo - 0.1) / 0.3)
    assert o.q_range == pytest.approx(q_range, rel=1e-14)
    with pytest.raises(InvalidParameterError, match="^symmetric "):
        set_quality(LOPSIDED, 0.5, 0.3, symmetric=True)


def test_an_object_without_range_counts_zero():
    s = set_quality(Hand(), [0.5, 1.2], 0.3)
    big = s.per_object[1]
    assert big.q == 0 and math.isnan(big.x_hi) and math.isnan(big.q_force)
    assert s.value == pytest.approx(0.5 * s.per_object[0].q, rel=1e-14)


def test_range_weight():
    base = set_quality(Hand(), 0.5, 0.3)
    half = set_quality(Hand(), 0.5, 0.3, range_weight=0.5)
    assert half.value == base.value
    o = base.per_object[0]
    assert set_quality(Hand(), 0.5, 0.3, range_weight=1.0).value == pytest.approx(o.q_range**2)
    assert set_quality(Hand(), 0.5, 0.3, range_weight=0.0).value == pytest.approx(o.q_force**-2)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"sigma": 0.0}, "sigma"), ({"x_t": 3.0}, "x_t"), ({"x_c_step": 0.0}, "x_c_step"),
    ({"range_weight": 1.5}, "range_weight"), ({"scenario": "3"}, "scenario"),
    ({"range_rule": "loose"}, "range_rule")])
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"sigma": 0.3, **kwargs}
    with pytest.raises(InvalidParameterError, match=f"^{name} "):
        set_quality(Hand(), 0.5, args.pop("sigma"), **args)


def test_mirror_symmetric_objects():
    for shape in (Circle(0.4), Ellipse(0.5, 0.3), Ellipse(0.5, 0.3, 90), regular_polygon(4, 0.5, 45),
                  regular_polygon(3, 0.5, 90), regular_polygon(6, 0.4)):
        assert mirror_symmetric(shape), shape.label
    for shape in (Ellipse(0.5, 0.3, 30), regular_polygon(4, 0.5, 10), regular_polygon(5, 0.5)):
        assert not mirror_symmetric(shape), shape.label


def test_tilted_object_on_a_symmetric_hand_has_its_own_range():
    """An ellipse turned by 30 deg is not its own mirror image: even the paper's hand grasps it
    over a lopsided range; the ellipse turned by -30 deg has the mirrored range."""
    tilted = Ellipse(0.5, 0.3, 30.0)
    o = set_quality(Hand(), tilted, 0.3, x_t=0.1).per_object[0]
    m = set_quality(Hand(), Ellipse(0.5, 0.3, -30.0), 0.3, x_t=-0.1).per_object[0]
    assert not o.one_sided and o.x_lo != -o.x_hi
    assert (m.x_lo, m.x_hi) == (-o.x_hi, -o.x_lo)
    assert m.q == pytest.approx(o.q, rel=1e-9)
    x = np.round(np.arange(-60, 61) * STEP, 10)
    full = hands.grasps(Hand(), tilted, x)
    start, stop = cq.contiguous_run(np.isin(full.outcome, (0, 1)), 60)
    assert (o.x_lo, o.x_hi) == (x[start], x[stop - 1])
    with pytest.raises(InvalidParameterError, match="^symmetric "):
        set_quality(Hand(), tilted, 0.3, symmetric=True)


def test_upright_ellipse_one_side_is_both_sides():
    one = set_quality(Hand(), Ellipse(0.5, 0.3), 0.3, x_t=0.2).per_object[0]
    both = set_quality(Hand(), Ellipse(0.5, 0.3), 0.3, x_t=0.2, symmetric=False).per_object[0]
    assert one.one_sided and not both.one_sided
    assert (both.x_lo, both.x_hi) == (one.x_lo, one.x_hi) and one.x_hi > 0
    assert both.q == pytest.approx(one.q, rel=1e-12)


def test_weights_whose_sum_overflows_are_normalised():
    """Positive finite weights are frequencies however large: 1e308 twice is 1/2 each (fsum
    raised OverflowError)."""
    assert ObjectSet([0.4, 0.6], [1e308, 1e308]).weights == (0.5, 0.5)
    assert ObjectSet([0.4, 0.6], [1e308, 3e307]).weights == pytest.approx((1 / 1.3, 0.3 / 1.3))
