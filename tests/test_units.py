"""Real units: scale invariance of F_Ru l/k1 and the paper's force-limit example."""

from __future__ import annotations

import pytest

from underact.simulate import simulate
from underact.units import HandHardware, force_limit_for


def test_paper_force_limit_example():
    """Section 2.1: a 400 g can on wood (mu 0.35) needs 0.35 * 0.4 * 9.80665 =
    1.3729 N; with l = 75 mm and k1 = 0.1 N m/rad, k1/l = 1.3333 N, so the
    non-dimensional limit is 1.0297, "approximately 1.0"."""
    assert force_limit_for(0.4, 0.35, HandHardware()) == pytest.approx(1.0297, rel=1e-4)


@pytest.mark.parametrize("scenario", ["1", "2"])
def test_force_in_newtons_scales_with_k1_over_l(scenario):
    """The same design built at two scales (l, k1) gives the same F_Ru l/k1,
    so the force in newtons scales exactly with k1/l."""
    small = HandHardware(link_length=0.05, proximal_stiffness=0.05, distal_stiffness=0.05,
                         skin_stiffness=1000 * 0.05 / 0.05**2)
    large = HandHardware(link_length=0.2, proximal_stiffness=0.8, distal_stiffness=0.8,
                         skin_stiffness=1000 * 0.8 / 0.2**2)
    results = []
    for hw in (small, large):
        res = simulate(hw.design(1.5), hw.object(0.5 * hw.link_length, 0.1 * hw.link_length), scenario)
        results.append((res.max_force, hw.to_newtons(res.max_force)))
    assert results[0][0] == pytest.approx(results[1][0], rel=1e-12)
    assert results[1][1] / results[0][1] == pytest.approx(large.force_unit / small.force_unit, rel=1e-12)


def test_pulley_radii_give_the_torque_ratio():
    hw = HandHardware(distal_stiffness=0.2)
    r1, r2 = hw.pulley_radii(1.5, 0.006)
    assert r2 / r1 == pytest.approx(1.5 * 2.0)
