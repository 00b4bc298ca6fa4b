"""The compiled chain (core.analytic.fused) against the array chain, evaluate(plan(...)).

Both compute the same formulas in the same floating-point order with the same
C-library functions, so they agree bit for bit; the tests allow 1e-12
relative on the forces (the contract of the kernel), and demand identical
outcomes and contact features.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from underact.core.analytic import chain, closing
from underact.core.options import SCENARIOS
from underact.core.outcomes import Outcome
from underact.errors import InvalidParameterError
from underact.parameters import dollar_howe_2011 as dh

EXACT = ("outcome", "first_contact")


def assert_same(fast: chain.BatchResult, ref: chain.BatchResult) -> None:
    """Identical codes; every float field within 1e-12 relative, NaN exactly where NaN."""
    for f in dataclasses.fields(chain.BatchResult):
        a, b = getattr(fast, f.name), getattr(ref, f.name)
        assert a.shape == b.shape and a.dtype == b.dtype, f.name
        if f.name in EXACT:
            np.testing.assert_array_equal(a, b, err_msg=f.name)
        else:
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=0, equal_nan=True, err_msg=f.name)


@pytest.fixture(scope="module")
def default_grid() -> tuple[np.ndarray, ...]:
    """The paper's default grid (212,931 grasps: 9 radii x 401 offsets x 59 torque ratios)."""
    return tuple(np.meshgrid(dh.RADII, dh.offsets(), dh.TORQUE_RATIOS, indexing="ij"))


@pytest.mark.parametrize(("scenario", "options"), [
    ("1", {}),
    ("1a", {"travel": dh.TRAVEL_FIG13}),
    ("2", {}),
    ("2b", {}),
    ("1", {"side_contact": "wrap"}),
    ("2", {"distal_force": "paper"}),
])
def test_whole_default_grid(default_grid, scenario, options):
    """Every grasp of the default grid, each scenario and each alternative option."""
    r, x_c, rho = default_grid
    fast = chain.grasp_batch(scenario, r, x_c, rho, **options)
    ref = chain.evaluate(chain.plan(scenario, r, x_c, rho, **options))
    assert_same(fast, ref)
    # the grid exercises the outcomes the comparison is about
    assert len(np.unique(ref.outcome)) >= 5


DESIGNS = st.fixed_dictionaries({
    "rest1": st.floats(0.05, 1.2),
    "rest2": st.floats(0.05, 1.5),
    "stiffness_ratio": st.floats(0.2, 5.0),
    "skin_stiffness": st.floats(50.0, 5000.0),
    "friction": st.floats(0.05, 3.0),
    "force_limit": st.floats(0.1, 10.0),
    "travel": st.floats(0.0, 0.15),
    "side_contact": st.sampled_from(["fail", "wrap"]),
    "distal_force": st.sampled_from(["derived", "paper"]),
})


@settings(max_examples=30, deadline=None)
@given(scenario=st.sampled_from(SCENARIOS), design=DESIGNS, seed=st.integers(0, 2**32 - 1))
def test_random_designs(scenario, design, seed):
    """Random hands (rest angles, stiffnesses, friction, limit, travel, options), each
    on random objects on both sides of the centerline."""
    rng = np.random.default_rng(seed)
    n = 400
    r, x_c, rho = rng.uniform(0.02, 1.0, n), rng.uniform(-1.2, 1.2, n), rng.uniform(0.05, 4.0, n)
    assert_same(chain.grasp_batch(scenario, r, x_c, rho, **design),
                chain.evaluate(chain.plan(scenario, r, x_c, rho, **design)))


def test_parameters_broadcast_and_vary_per_grasp():
    """Every numeric parameter may be an array of its own shape; 0-d in, 0-d out."""
    rng = np.random.default_rng(5)
    r = rng.uniform(0.1, 0.9, (3, 1, 1))
    x_c = rng.uniform(-0.6, 0.6, (1, 20, 1))
    kw = {"rest1": rng.uniform(0.2, 0.6, (1, 1, 4)), "friction": rng.uniform(0.5, 2.0, (3, 20, 4)),
          "travel": 0.05}
    for scenario in SCENARIOS:
        fast = chain.grasp_batch(scenario, r, x_c, 1.5, **kw)
        assert fast.outcome.shape == (3, 20, 4)
        assert_same(fast, chain.evaluate(chain.plan(scenario, r, x_c, 1.5, **kw)))
    one = chain.grasp_batch("2", 0.5, 0.1, 1.0)
    assert one.outcome.shape == () and one.max_force.shape == ()
    assert_same(one, chain.evaluate(chain.plan("2", 0.5, 0.1, 1.0)))
    assert chain.grasp_batch("1", np.array([]), 0.1, 1.0).outcome.shape == (0,)


def test_parallel_equals_serial(default_grid):
    r, x_c, rho = (v[::3] for v in default_grid)
    assert_same(chain.grasp_batch("2", r, x_c, rho, parallel=True), chain.grasp_batch("2", r, x_c, rho))


@pytest.mark.parametrize(("name", "value"), [("scenario", "3"), ("side_contact", "roll"),
                                             ("distal_force", "printed")])
def test_bad_option_names_the_parameter(name, value):
    kw = {"scenario": "1", name: value}
    with pytest.raises(InvalidParameterError, match=name):
        chain.grasp_batch(kw.pop("scenario"), 0.5, 0.1, 1.0, **kw)


def plain_search(x, y, r, phi1, phi2, rho, t_max):
    """The link-4 search with plain bisection: the reference for the certified one."""
    def gap(t):
        return closing._link4_gap(x, y, r, phi1 + t, phi2 + rho * t)

    speed, min_step, lo = 2.0 + rho, t_max / closing.CLOSING_SAMPLES, 0.0
    g = gap(0.0)[0]
    while lo < t_max:
        hi = min(lo + max(g / speed, min_step), t_max)
        g = gap(hi)[0]
        if g < 0.0:
            for _ in range(closing.BISECTION_STEPS):
                mid = 0.5 * (lo + hi)
                if gap(mid)[0] < 0.0:
                    hi = mid
                else:
                    lo = mid
            return hi, gap(hi)[1] > 1.0 - 1e-6
        lo = hi
    return np.inf, False


def test_certified_bisection_is_plain_bisection():
    """The bisection that skips the evaluations whose sign is certified ends on
    the same float as plain bisection, over random closings that hit link 4
    along its length and at its tip."""
    rng = np.random.default_rng(11)
    hits = tips = 0
    for _ in range(1500):
        r, x_c, rho = rng.uniform(0.05, 0.9), rng.uniform(0.0, 0.6), rng.uniform(0.1, 4.0)
        phi1, phi2 = rng.uniform(0.1, 0.8), rng.uniform(0.2, 1.2)
        p = chain.plan("1", r, x_c, rho, rest1=phi1, rest2=phi2)
        if not float(p.tc3) > 0:
            continue
        args = (-float(p.x_c), float(p.y_c), r, phi1, phi2, rho, float(p.tc3))
        t_hit, at_tip = closing.link4_contact(*args)
        assert (t_hit, at_tip) == plain_search(*args)
        hits += np.isfinite(t_hit)
        tips += at_tip
    assert hits > 200 and tips > 20


def test_link4_inside_is_the_sign_of_the_clearance():
    """The sign of link 4's clearance from the squared distance agrees with that of
    the clearance itself, for radii within a few ulp of the distance (where the
    clearance decides) and further off (where the squared distance does)."""
    rng = np.random.default_rng(5)
    decided = undecided = 0
    for _ in range(300):
        x, y = rng.uniform(-0.8, 0.2), rng.uniform(0.3, 1.8)
        psi3, psi4 = rng.uniform(0.3, 2.0), rng.uniform(0.5, 2.5)
        dist = closing._link4_gap(x, y, 0.0, psi3, psi4)[0]
        for k in range(-60, 61):
            r = dist * (1.0 + k * 2.0**-52 * (1.0 if abs(k) < 30 else 1e3))
            g, s = closing._link4_gap(x, y, r, psi3, psi4)
            assert closing._link4_inside(x, y, r, psi3, psi4) == (g < 0.0, s)
            ratio = (g + r) ** 2 / r**2
            if abs(ratio - 1.0) > 2 * closing.SIGN_MARGIN:
                decided += 1
            elif abs(ratio - 1.0) < 0.5 * closing.SIGN_MARGIN:
                undecided += 1
    assert decided > 1000 and undecided > 1000


def test_search_stopped_by_the_clearance_bound_is_the_full_search(default_grid):
    """On closings of the default grid, the search that stops where the bound proves
    link 4 clear for the rest of the closing ends as the full search does."""
    r, x_c, rho = (v.ravel()[::41] for v in default_grid)
    p = chain.plan("1", r, x_c, rho)
    closing_ = np.flatnonzero((p.outcome != Outcome.DISTAL_FIRST_CONTACT)
                              & (p.outcome != Outcome.MISS) & (p.outcome != Outcome.BASE_CONTACT)
                              & (p.tc3 > 0))
    clear = 0
    for i in closing_:
        args = (-float(p.x_c[i]), float(p.y_c[i]), float(r[i]), chain.REST1, chain.REST2,
                float(rho[i]), float(p.tc3[i]))
        t_hit, at_tip = closing.link4_contact(*args)
        assert (t_hit, at_tip) == plain_search(*args)
        clear += not np.isfinite(t_hit)
    assert clear > 300


def test_stays_clear_is_a_proof():
    """Where the bound says link 4 stays clear for a further torque span, the clearance
    sampled over that span stays above the margin; and it says so often."""
    rng = np.random.default_rng(9)
    proved = 0
    for _ in range(3000):
        x, y, r = rng.uniform(-0.9, 0.3), rng.uniform(0.2, 1.8), rng.uniform(0.05, 0.9)
        phi1, phi2, rho = rng.uniform(0.1, 1.5), rng.uniform(0.1, 2.0), rng.uniform(0.1, 4.0)
        t0, span = rng.uniform(0.0, 1.0), rng.uniform(0.0, 0.8) ** 2
        psi3, psi34 = phi1 + t0, phi1 + t0 + phi2 + rho * t0
        margin = closing.CLEAR_MARGIN * closing.GAP_ROUNDOFF * (2.0 + abs(x) + abs(y) + r)
        if not closing._stays_clear(x, y, r, np.cos(psi3), np.sin(psi3), np.cos(psi34),
                                    np.sin(psi34), 1.0 + rho, span, margin):
            continue
        proved += 1
        g = [closing._link4_gap(x, y, r, phi1 + t, phi2 + rho * t)[0]
             for t in t0 + span * np.linspace(0.0, 1.0, 201)]
        assert min(g) > margin
    assert proved > 500
