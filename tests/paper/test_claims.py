"""Each claim check on a small synthetic Dataset where it holds and one where it does not."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from underact.core.outcomes import Outcome
from underact.core.quality import largest_contiguous_range
from underact.paper import claims

RADII = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
X_C = np.round(np.arange(0, 21) * 0.05, 10)  # 0 .. 1
TORQUE = np.round(np.arange(1, 31) * 0.1, 10)  # 0.1 .. 3
SIGMAS = np.array([1.5, 0.5, 0.1])
TARGETS = np.round(np.arange(0, 18) * 0.05, 10)


def sweep_ds(reach: np.ndarray, force: np.ndarray, *, proximal: float = 0.6,
             limit: float = 1.0) -> xr.Dataset:
    """Synthetic sweep: enveloped below ``reach[r, tr]``, distal first contact beyond ``proximal``.

    ``force`` has shape (r, x_c, torque_ratio); enveloped grasps above ``limit``
    are force-limited, the rest succeed. Between the range and ``proximal``
    finger 2 touches with its tip.
    """
    xc = X_C[None, :, None]
    inside = xc <= reach[:, None, :]
    code = np.where(inside, np.where(force > limit, Outcome.FORCE_LIMIT, Outcome.SUCCESS),
                    Outcome.TIP_CONTACT)
    code = np.where(xc > proximal, Outcome.DISTAL_FIRST_CONTACT, code).astype(np.int8)
    dims = ("r", "x_c", "torque_ratio")
    ds = xr.Dataset(
        {"outcome": (dims, code), "max_force": (dims, np.where(xc > proximal, np.nan, force)),
         "success": (dims, code == Outcome.SUCCESS)},
        coords={"r": RADII, "x_c": X_C, "torque_ratio": TORQUE},
        attrs={"force_limit": limit, "scenario": "1"},
    )
    env = (code == Outcome.SUCCESS) | (code == Outcome.FORCE_LIMIT)
    return ds.assign(
        x_cmax=(("r", "torque_ratio"), largest_contiguous_range(env, X_C, axis=1)),
        x_cmax_strict=(("r", "torque_ratio"), largest_contiguous_range(code == Outcome.SUCCESS, X_C, axis=1)),
    )


def falling_reach() -> np.ndarray:
    return np.broadcast_to(0.5 / (1 + TORQUE), (RADII.size, TORQUE.size)).copy()


def force_field(slope: float) -> np.ndarray:
    """Force falling (slope < 0) or rising (> 0) with torque ratio, all within the limit."""
    f = 0.5 + slope * (TORQUE - 1.5) / 3
    return np.broadcast_to(f[None, None, :], (RADII.size, X_C.size, TORQUE.size)).copy()


def quality_ds(optimum, target=None, width: float = 0.5) -> xr.Dataset:
    """Synthetic quality: Q peaks at torque ratio ``optimum(r, sigma)`` and target ``target(r)``."""
    target = target or (lambda r: 0.0)
    q = np.empty((RADII.size, TORQUE.size, SIGMAS.size, TARGETS.size))
    for i, r in enumerate(RADII):
        for k, s in enumerate(SIGMAS):
            along_tr = np.exp(-np.log(TORQUE / optimum(r, s)) ** 2 / (2 * width**2))
            along_xt = np.exp(-((TARGETS - target(r)) ** 2) / 0.05)
            q[i, :, k, :] = (1 + r) * along_tr[:, None] * along_xt[None, :]
    return xr.Dataset({"Q": (("r", "torque_ratio", "sigma", "x_t"), q)},
                      coords={"r": RADII, "torque_ratio": TORQUE, "sigma": SIGMAS, "x_t": TARGETS})


def test_near_is_a_factor_sqrt2_band():
    assert claims.near(0.71, 1.0) and claims.near(1.41, 1.0)
    assert not claims.near(0.70, 1.0) and not claims.near(1.42, 1.0)


@pytest.mark.parametrize(("slope", "holds"), [(-0.3, True), (0.3, False)])
def test_claim1_force_falls(slope, holds):
    res = claims.force_falls_with_torque_ratio(sweep_ds(falling_reach(), force_field(slope)))
    assert res.id == "1" and res.holds is holds
    assert res.details["share_not_rising"] == pytest.approx(1.0 if holds else 0.0)


def test_claim2_range_falls():
    ds = sweep_ds(falling_reach(), force_field(-0.3))
    assert claims.range_falls_with_torque_ratio(ds).holds


def test_claim2_fails_for_a_constant_range():
    flat = np.full((RADII.size, TORQUE.size), 0.3)
    res = claims.range_falls_with_torque_ratio(sweep_ds(flat, force_field(-0.3)))
    assert not res.holds
    assert res.details["share_not_rising"] == 1.0  # never rises, but never shrinks either


def test_claim2_strict_rule_uses_the_strict_range():
    # Every grasp beyond the centre is force-limited: no strict range at all.
    force = force_field(-0.3)
    force[:, 1:, :] = 2.0
    ds = sweep_ds(falling_reach(), force)
    assert claims.range_falls_with_torque_ratio(ds, "envelope").holds
    assert not claims.range_falls_with_torque_ratio(ds, "strict").holds


def test_claim3_range_within_reach():
    res = claims.range_within_proximal_reach(sweep_ds(falling_reach(), force_field(-0.3)))
    assert res.holds and res.details["enveloped_beyond_reach"] == 0
    assert res.details["proximal_reach"][0.1] == pytest.approx(0.6)


def test_claim3_fails_when_the_range_reaches_the_reach():
    full = np.full((RADII.size, TORQUE.size), 0.6)
    res = claims.range_within_proximal_reach(sweep_ds(full, force_field(-0.3)))
    assert not res.holds and res.details["max_range_over_reach"] == pytest.approx(1.0)


@pytest.mark.parametrize(("optimum", "holds"), [(1.0, True), (2.5, False)])
def test_claim4a_poor_sensing_optimum(optimum, holds):
    res = claims.poor_sensing_optimum(quality_ds(lambda r, s: optimum))
    assert res.holds is holds and res.details["torque_ratio"] == pytest.approx(optimum)


def test_claim4b_targeting():
    small_off_centre = quality_ds(lambda r, s: 1.0, target=lambda r: 0.4 if r == 0.1 else 0.0)
    assert claims.poor_sensing_targeting(small_off_centre).holds
    all_centred = quality_ds(lambda r, s: 1.0)
    res = claims.poor_sensing_targeting(all_centred)
    assert not res.holds and res.details["small_object_target"] == 0.0


def test_claim5_shift_with_sensing():
    rising = quality_ds(lambda r, s: {1.5: 1.0, 0.5: 1.5, 0.1: 2.0}[s])
    assert claims.good_sensing_shift(rising).holds
    falling = quality_ds(lambda r, s: {1.5: 2.0, 0.5: 1.5, 0.1: 1.0}[s])
    res = claims.good_sensing_shift(falling)
    assert not res.holds and res.details["optimum"] == {1.5: 2.0, 0.5: 1.5, 0.1: 1.0}


@pytest.mark.parametrize(("optimum", "holds"), [(0.4, True), (1.5, False)])
def test_claim6a_small_object_optimum(optimum, holds):
    res = claims.small_object_optimum(quality_ds(lambda r, s: optimum if r == 0.1 else 1.0))
    assert res.holds is holds


@pytest.mark.parametrize(("optimum", "holds"), [(2.5, True), (1.5, False)])
def test_claim6b_large_object_optimum(optimum, holds):
    res = claims.large_object_optimum(quality_ds(lambda r, s: optimum if r == 0.9 else 1.0))
    assert res.holds is holds


@pytest.mark.parametrize(("width", "holds"), [(2.0, True), (0.2, False)])
def test_claim6c_average_good_above(width, holds):
    res = claims.average_good_above(quality_ds(lambda r, s: 1.0, width=width))
    assert res.holds is holds


def test_claim6d_best_worst_case():
    shared = quality_ds(lambda r, s: 1.0)
    res = claims.best_worst_case(shared)
    assert res.holds and res.details["torque_ratio"] == pytest.approx(1.0)
    apart = quality_ds(lambda r, s: 0.2 if r < 0.5 else 3.0, width=0.3)
    res = claims.best_worst_case(apart)
    assert not res.holds and res.details["minimum_share"] < claims.WORST_CASE_FLOOR


def test_claim7_travel():
    none = quality_ds(lambda r, s: 1.5)
    lower = none.copy(data={"Q": none["Q"].values * 0.5})
    assert claims.travel_lowers_quality(lower, none).holds
    res = claims.travel_lowers_quality(none.copy(data={"Q": none["Q"].values * 2}), none)
    assert not res.holds
    moved = quality_ds(lambda r, s: 0.5)
    moved = moved.copy(data={"Q": moved["Q"].values * 0.5})
    assert not claims.travel_lowers_quality(moved, none).holds


def test_claim8_same_range():
    one = sweep_ds(falling_reach(), force_field(-0.3))
    assert claims.two_actuator_range(one, one.copy()).holds
    two = sweep_ds(falling_reach() + 0.1, force_field(-0.3))
    res = claims.two_actuator_range(one, two)
    assert not res.holds and res.details["max_difference"] == pytest.approx(0.1)


def test_claim9_forces():
    f1 = force_field(-0.3)
    scale = np.where(RADII < 0.4, 0.5, 1.5)[:, None, None]
    one = sweep_ds(falling_reach(), f1)
    assert claims.two_actuator_forces(one, sweep_ds(falling_reach(), f1 * scale)).holds
    res = claims.two_actuator_forces(one, sweep_ds(falling_reach(), f1 * 0.5))
    assert not res.holds
    assert res.details["per_size"][0.9]["median_ratio"] == pytest.approx(0.5)


def test_claim10_one_actuator_enough():
    one = quality_ds(lambda r, s: 1.0)
    assert claims.one_actuator_enough(one, one.copy()).holds
    better = one.copy(data={"Q": one["Q"].values * 1.5})
    res = claims.one_actuator_enough(one, better)
    assert not res.holds and res.details["largest_ratio"] == pytest.approx(1.5)


def test_check_all_runs_every_check_in_order():
    ds = sweep_ds(falling_reach(), force_field(-0.3))
    q = quality_ds(lambda r, s: 1.0)
    data = {"sweep_1": ds, "sweep_2": ds, "quality_1": q, "quality_2": q, "quality_1a": q}
    results = claims.check_all(data)
    assert [r.id for r in results] == ["1", "2", "3", "4a", "4b", "5", "6a", "6b", "6c", "6d",
                                       "7", "8", "9", "10"]
    assert all(isinstance(r.details["tolerance"], str) for r in results)


def zero_quality() -> xr.Dataset:
    """Q = 0 everywhere: no size has a grasp range, nothing to recommend from."""
    q = quality_ds(lambda r, s: 1.0)
    return q.copy(data={"Q": np.zeros_like(q["Q"].values)})


def test_claim10_from_zero_over_zero_is_undefined():
    """Both scenarios with Q = 0 everywhere: the ratios are 0/0, not 1 ("holds" on 0.1.0)."""
    res = claims.one_actuator_enough(zero_quality(), zero_quality())
    assert not res.defined and not res.holds and res.verdict == claims.UNDEFINED
    assert "undefined" in res.measured and "1.00" not in res.measured


def test_claims_without_data_are_undefined():
    """No enveloped grasp at all: claim 1 has no pair of steps to compare, claim 9 no force."""
    nothing = sweep_ds(np.full((RADII.size, TORQUE.size), -1.0), force_field(-0.3))
    for check in (claims.force_falls_with_torque_ratio, claims.range_falls_with_torque_ratio,
                  claims.range_within_proximal_reach):
        res = check(nothing)
        assert res.verdict == "undefined", (res.id, res.measured)
    assert claims.two_actuator_forces(nothing, nothing).verdict == "undefined"
    for check in (claims.poor_sensing_optimum, claims.small_object_optimum, claims.large_object_optimum,
                  claims.best_worst_case, claims.average_good_above, claims.good_sensing_shift):
        res = check(zero_quality())
        assert res.verdict == "undefined" and "undefined" in res.measured, res.id


def test_report_says_undefined():
    from underact.paper.report import claims_table, tally

    res = [claims.one_actuator_enough(zero_quality(), zero_quality()),
           claims.one_actuator_enough(quality_ds(lambda r, s: 1.0), quality_ds(lambda r, s: 1.0))]
    assert [row[-1] for row in claims_table(res).rows] == ["undefined", "holds"]
    assert tally(res).startswith("1 of 2 claims hold, 1 undefined")


def test_an_optimum_on_the_grid_bound_says_so():
    """An optimum torque ratio at the grid's largest or smallest value is a bound, not a
    value: the claim's text says so; one inside the grid does not."""
    import xarray as xr

    from underact.paper.claims import _edge

    q = xr.Dataset(coords={"torque_ratio": [0.1, 0.5, 1.0, 3.0]})
    assert _edge(3.0, q) == ", on the grid's bound" and _edge(0.1, q) == ", on the grid's bound"
    assert _edge(1.0, q) == "" and _edge(None, q) == ""


def test_trend_claims_are_judged_over_the_papers_torque_ratios():
    """On a grid past the paper's 3 (the contact engine's), claims 1, 2, 6c, 8 and 9 see only
    tau_r/k_r <= 3: a force and a range that rise beyond 3 do not change their verdicts, and
    their tolerance says so; the optimum claims see the whole grid."""
    ratios = np.round(np.arange(1, 51) * 0.1, 10)  # 0.1 .. 5
    reach = np.broadcast_to(np.where(ratios <= 3, 0.5 / (1 + ratios), 0.5), (RADII.size, ratios.size))
    force = np.broadcast_to(np.where(ratios <= 3, 0.5 - 0.1 * ratios, 0.2 + ratios)[None, None, :],
                            (RADII.size, X_C.size, ratios.size))
    xc = X_C[None, :, None]
    code = np.where(xc <= reach[:, None, :], Outcome.SUCCESS, Outcome.TIP_CONTACT).astype(np.int8)
    dims = ("r", "x_c", "torque_ratio")
    env = code == Outcome.SUCCESS
    ds = xr.Dataset({"outcome": (dims, code), "max_force": (dims, force), "success": (dims, env)},
                    coords={"r": RADII, "x_c": X_C, "torque_ratio": ratios},
                    attrs={"force_limit": 10.0, "scenario": "1"})
    ds = ds.assign(x_cmax=(("r", "torque_ratio"), largest_contiguous_range(env, X_C, axis=1)))
    ds["x_cmax_strict"] = ds["x_cmax"]
    # rising beyond 3: over the whole grid claims 1 and 2 would fail
    assert not claims.force_falls_with_torque_ratio(ds).holds
    assert not claims.range_falls_with_torque_ratio(ds).holds
    q = quality_ds(lambda r, s: 1.0)
    data = {"sweep_1": ds, "sweep_2": ds, "quality_1": q, "quality_2": q, "quality_1a": q}
    by_id = {c.id: c for c in claims.check_all(data)}
    assert by_id["1"].holds and by_id["2"].holds
    assert "tau_r/k_r=0.1->3" in by_id["2"].measured
    for cid in ("1", "2", "6c", "8", "9"):
        assert "judged over tau_r/k_r <= 3" in by_id[cid].details["tolerance"], cid
    assert "judged over" not in by_id["4a"].details["tolerance"]
    assert claims.paper_span(q) is q  # the paper's grid is left whole
