"""Quality measures of Section 3.1.1: kernels against hand values and quadrature, Dataset API."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import quad

from underact.core import quality as cq
from underact.core.outcomes import Outcome
from underact.errors import InvalidParameterError
from underact.quality import best, figure12_curves, normalised_average, quality
from underact.sweep import sweep

STEP = 0.0025
X_C = np.round(np.arange(0.0, 1.0 + 1e-9, STEP), 10)


def test_range_quality_hand_values():
    """Standard normal CDF from tables (7 digits, so atol 1e-7).

    x_cmax 0.5, x_t 0.2, sigma 0.5: Phi(0.6) - Phi(-1.4) = 0.7257469 - 0.0807567 = 0.6449902.
    x_cmax 0.3, x_t 0, sigma 1.5: Phi(0.2) - Phi(-0.2) = 2 (0.5792597) - 1 = 0.1585194.
    """
    np.testing.assert_allclose(cq.range_quality(0.5, 0.2, 0.5), 0.6449902, atol=1e-7)
    np.testing.assert_allclose(cq.range_quality(0.3, 0.0, 1.5), 0.1585194, atol=1e-7)
    assert cq.range_quality(np.nan, 0.2, 0.5) == 0.0
    assert cq.range_quality(0.0, 0.2, 0.5) == 0.0


def test_range_quality_is_outer_product():
    q = cq.range_quality(np.array([0.1, 0.5]), np.array([0.0, 0.2])[None, :], np.array([1.5, 0.5, 0.1])[:, None])
    assert q.shape == (2, 3, 2)
    np.testing.assert_allclose(q[1, 1, 1], 0.6449902, atol=1e-7)


def test_gaussian_weight_is_normal_density():
    np.testing.assert_allclose(cq.gaussian_weight(0.2, 0.2, 0.5), 1 / (0.5 * np.sqrt(2 * np.pi)))
    assert quad(lambda x: cq.gaussian_weight(x, 0.3, 0.1), -5, 5)[0] == pytest.approx(1.0)


@pytest.mark.parametrize(("x_t", "sigma"), [(0.0, 1.5), (0.2, 0.5), (0.4, 0.1), (0.85, 0.1)])
def test_force_quality_equals_quadrature(x_t, sigma):
    """Q_FRu against quad of the piecewise-linear force interpolant times the exact density.

    The rule is the trapezoid rule on the grid, whose relative error is about
    h**2 / (12 sigma**2) (the density's curvature scale is sigma); the tolerance is twice that.
    """
    force = 2.0 - X_C + 0.5 * np.sin(4 * X_C)
    accepted = X_C <= 0.6 + 1e-12
    n_run = cq.run_length(accepted)
    assert X_C[n_run - 1] == 0.6

    def weighted(u: float) -> float:
        return np.interp(abs(u), X_C, force) * cq.gaussian_weight(u, x_t, sigma)

    num = quad(weighted, -0.6, 0.6, points=[0.0], limit=200)[0]
    den = quad(lambda u: cq.gaussian_weight(u, x_t, sigma), -0.6, 0.6)[0]
    got = cq.force_quality(np.where(accepted, force, np.nan), n_run, X_C, x_t, sigma)
    np.testing.assert_allclose(got, num / den, rtol=2 * STEP**2 / (12 * sigma**2))


def test_force_quality_special_runs():
    x_c = np.array([0.0, 0.1, 0.2, 0.3])
    force = np.array([[3.0, 3.0, 3.0, np.nan], [5.0, 9.0, np.nan, 1.0], [np.nan] * 4])
    n_run = np.array([3, 1, 0])
    q = cq.force_quality(force, n_run, x_c, np.array([0.0, 0.25]), 0.5)
    np.testing.assert_allclose(q[0], 3.0, rtol=1e-15)  # constant force: exactly the constant
    np.testing.assert_array_equal(q[1], 5.0)  # centre only: F_Ru(0)
    assert np.isnan(q[2]).all()  # empty run
    with pytest.raises(InvalidParameterError, match="x_c"):
        cq.force_quality(force, n_run, x_c + 0.1, 0.0, 0.5)


def test_trapezoid_weights():
    w = cq.trapezoid_weights(np.array([0.0, 0.1, 0.3, 0.6]), np.array([0, 1, 2, 3, 4]))
    np.testing.assert_allclose(w, [[0, 0, 0, 0], [0, 0, 0, 0], [0.05, 0.05, 0, 0],
                                   [0.05, 0.15, 0.1, 0], [0.05, 0.15, 0.25, 0.15]])


def test_run_length_and_range():
    mask = np.array([[True, True, False, True], [False, True, True, True], [True] * 4])
    np.testing.assert_array_equal(cq.run_length(mask), [2, 0, 4])
    np.testing.assert_array_equal(cq.largest_contiguous_range(mask, [0, 0.1, 0.2, 0.3]), [0.1, np.nan, 0.3])
    np.testing.assert_array_equal(cq.run_length(mask.T, axis=0), [2, 0, 4])


def test_overall_quality_zero_without_range():
    q = cq.overall_quality(np.array([0.5, 0.0, 0.0, 0.2]), np.array([2.0, np.nan, 4.0, 0.0]))
    np.testing.assert_array_equal(q, [0.25, 0.0, 0.0, np.inf])


def _synthetic_sweep() -> xr.Dataset:
    """Two sizes, two torque ratios; outcomes chosen so both range rules differ."""
    x_c = np.array([0.0, 0.1, 0.2, 0.3])
    S, F, M = Outcome.SUCCESS, Outcome.FORCE_LIMIT, Outcome.MISS
    outcome = np.array([[[S, S], [F, S], [S, M], [M, M]],
                        [[F, M], [F, M], [M, M], [M, M]]], dtype=np.int8)  # (r, x_c, torque_ratio)
    force = np.where(outcome == M, np.nan, 1.0 + np.arange(outcome.size).reshape(outcome.shape))
    dims = ("r", "x_c", "torque_ratio")
    return xr.Dataset(
        {"outcome": (dims, outcome), "success": (dims, outcome == S), "max_force": (dims, force)},
        coords={"r": [0.2, 0.6], "x_c": x_c, "torque_ratio": [0.5, 2.0]},
        attrs={"scenario": "1"},
    )


@pytest.mark.parametrize(("rule", "x_cmax", "n_run"), [
    ("envelope", [[0.2, 0.1], [0.1, np.nan]], [[3, 2], [2, 0]]),
    ("strict", [[0.0, 0.1], [np.nan, np.nan]], [[1, 2], [0, 0]]),
])
def test_quality_dataset_matches_kernels(rule, x_cmax, n_run):
    ds = _synthetic_sweep()
    sigma, x_t = [1.5, 0.1], [0.0, 0.2, 0.4]
    qds = quality(ds, sigma=sigma, x_t=x_t, range_rule=rule)
    assert qds["Q"].dims == ("r", "torque_ratio", "sigma", "x_t")
    np.testing.assert_array_equal(qds["x_cmax"].values, x_cmax)
    assert qds.attrs["range_rule"] == rule and qds.attrs["scenario"] == "1"
    force = ds["max_force"].transpose("r", "torque_ratio", "x_c").values
    want_f = cq.force_quality(force, np.array(n_run), ds["x_c"].values, np.array(x_t)[None, :], np.array(sigma)[:, None])
    want_r = cq.range_quality(np.array(x_cmax), np.array(x_t)[None, :], np.array(sigma)[:, None])
    np.testing.assert_array_equal(qds["Q_FRu"].values, want_f)
    np.testing.assert_array_equal(qds["Q_xcmax"].values, want_r)
    np.testing.assert_array_equal(qds["Q"].values, cq.overall_quality(want_r, want_f))
    for name in ("Q_FRu", "Q_xcmax", "Q", "x_cmax"):
        assert "units" in qds[name].attrs


def test_quality_rejects_bad_input():
    ds = _synthetic_sweep()
    with pytest.raises(InvalidParameterError, match="^sigma"):
        quality(ds, sigma=[0.0])
    with pytest.raises(InvalidParameterError, match="^range_rule"):
        quality(ds, range_rule="loose")
    with pytest.raises(InvalidParameterError, match="^x_c"):
        quality(ds.isel(x_c=slice(1, None)))


def _synthetic_quality() -> xr.Dataset:
    """Q over (r, torque_ratio, sigma, x_t) with known maxima."""
    q = np.zeros((3, 4, 1, 2))
    q[0, :, 0, :] = [[1, 2], [4, 1], [2, 2], [1, 1]]  # best tau index 1, x_t 0
    q[1, :, 0, :] = [[0, 1], [1, 2], [2, 3], [3, 10]]  # best tau index 3, x_t 1
    q[2, :, 0, :] = 0.0  # nothing succeeds
    return xr.Dataset({"Q": (("r", "torque_ratio", "sigma", "x_t"), q)},
                      coords={"r": [0.1, 0.5, 0.9], "torque_ratio": [0.5, 1.0, 2.0, 3.0],
                              "sigma": [0.1], "x_t": [0.0, 0.4]})


def test_normalised_average():
    avg = normalised_average(_synthetic_quality())
    assert avg.dims == ("torque_ratio", "sigma", "x_t")
    want = (np.array([[1, 2], [4, 1], [2, 2], [1, 1]]) / 4 + np.array([[0, 1], [1, 2], [2, 3], [3, 10]]) / 10) / 3
    np.testing.assert_allclose(avg.isel(sigma=0).values, want)


def test_figure12_curves_and_best():
    qds = _synthetic_quality()
    curves = figure12_curves(qds, 0.1)
    np.testing.assert_allclose(curves["normalised"].values,
                               [[0.5, 1.0, 0.5, 0.25], [0.1, 0.2, 0.3, 1.0], [0, 0, 0, 0]])
    np.testing.assert_allclose(curves["mean"].values, [0.2, 0.4, 0.8 / 3, 1.25 / 3])
    np.testing.assert_allclose(curves["minimum"].values, 0.0)
    rec = best(qds, 0.1)
    assert [(c.r, c.torque_ratio, c.target, c.quality) for c in rec.per_size] == [
        (0.1, 1.0, 0.0, 4.0), (0.5, 3.0, 0.4, 10.0), (0.9, None, None, None)]
    assert "Q = 0" in rec.per_size[2].note
    # r/l = 0.9 (Q = 0 everywhere) is left out: the mean of the two other normalised
    # curves [0.5, 1, 0.5, 0.25] and [0.1, 0.2, 0.3, 1] is [0.3, 0.6, 0.4, 0.625], their
    # minimum [0.1, 0.2, 0.3, 0.25]; with 0.9 kept the minimum would be 0 everywhere.
    assert rec.average_torque_ratio == 3.0 and rec.average_quality == pytest.approx(0.625)
    assert rec.worst_case_torque_ratio == 2.0 and rec.worst_case_quality == pytest.approx(0.3)
    assert rec.fixed_target_torque_ratio == 3.0 and rec.fixed_target == 0.4
    assert rec.fixed_target_quality == pytest.approx((0.25 + 1.0) / 2)
    table = str(rec)
    assert "sigma/l = 0.1" in table and "best worst case" in table
    assert "leave out r/l = 0.9" in table and "nan" not in table
    with pytest.raises(InvalidParameterError, match="^sigma"):
        best(qds, 0.5)


def _first_argmax(q: xr.DataArray) -> tuple[dict[str, float], float] | None:
    """The first maximum of ``q`` in C order and its value, None unless it is > 0 (as best)."""
    values = q.values
    if not np.isfinite(values).any() or not np.nanmax(values) > 0:
        return None
    index = np.unravel_index(int(np.nanargmax(values)), values.shape)
    return {str(d): float(q[d][i]) for d, i in zip(q.dims, index, strict=True)}, float(values[index])


@settings(deadline=None)  # the profile's count: 100 by default, 1000 with the slow tests
@given(arrays(np.float64, st.tuples(st.integers(1, 4), st.integers(1, 4), st.just(1), st.integers(1, 3)),
              elements=st.sampled_from([0.0, 0.25, 0.5, 1.0, 3.0, np.nan])),
       st.lists(st.booleans(), min_size=4, max_size=4))
def test_best_agrees_with_the_public_reductions(q, no_success):
    """``best`` (on arrays) picks what the xarray reductions of Figs. 11 (d) and 12 give.

    Ties, NaN and zero sizes included: the per-size choice is the first maximum
    of that size's ``Q``; the average and worst case are the first maxima of
    :func:`figure12_curves`'s mean and minimum over the sizes with a choice;
    the fixed target that of :func:`normalised_average` over them.
    """
    nr, nt, _, nx = q.shape
    qds = xr.Dataset({"Q": (("r", "torque_ratio", "sigma", "x_t"), q),
                      "no_success": ("r", no_success[:nr])},
                     coords={"r": 0.1 + 0.2 * np.arange(nr), "torque_ratio": 0.5 + np.arange(nt),
                             "sigma": [0.1], "x_t": 0.1 * np.arange(nx)})
    rec = best(qds, 0.1)
    for k, c in enumerate(rec.per_size):
        want = _first_argmax(qds["Q"].isel(r=k, sigma=0))
        assert (c.torque_ratio, c.target, c.quality) == (
            (None, None, None) if want is None else (want[0]["torque_ratio"], want[0]["x_t"], want[1]))
        # a note says why there is no choice, or that a choice rests on force-limited grasps
        assert bool(c.note) == (want is None or no_success[k])
    kept = [c.r for c in rec.per_size if c.defined]
    if not kept:
        assert rec.average_torque_ratio is None and rec.fixed_target is None
        return
    curves = figure12_curves(qds.sel(r=kept), 0.1)
    for got, name in (((rec.average_torque_ratio, rec.average_quality), "mean"),
                      ((rec.worst_case_torque_ratio, rec.worst_case_quality), "minimum")):
        want = _first_argmax(curves[name])
        assert got == ((None, None) if want is None else (want[0]["torque_ratio"], want[1]))
    want = _first_argmax(normalised_average(qds.sel(r=kept)).isel(sigma=0))
    assert (rec.fixed_target_torque_ratio, rec.fixed_target, rec.fixed_target_quality) == (
        (None, None, None) if want is None else (want[0]["torque_ratio"], want[0]["x_t"], want[1]))


def test_best_needs_single_extra_values():
    qds = xr.concat([_synthetic_quality()] * 2, dim=xr.DataArray(["1", "2"], dims="scenario"))
    with pytest.raises(InvalidParameterError, match="scenario"):
        best(qds, 0.1)


def test_quality_on_model_sweep():
    """End to end on the model: every Q is finite and >= 0, zero where nothing is enveloped."""
    ds = sweep([0.3, 0.9], np.round(np.arange(0, 1.0001, 0.01), 10), [0.5, 1.0, 2.0], backend="serial")
    qds = quality(ds)
    assert np.isfinite(qds["Q"]).all() and (qds["Q"] >= 0).all()
    no_range = qds["x_cmax"].isnull() | (qds["x_cmax"] == 0)
    assert (qds["Q"].where(no_range, 0.0) == 0).all()
    assert (qds["Q_xcmax"] <= 1).all()


def test_robust_judges_a_sweep_over_both_contact_laws():
    """quality.robust: success under both laws, its range within both laws' ranges, the
    larger force; a sweep without both laws is refused by name."""
    from underact.quality import robust

    ds = sweep([0.5, 0.8], np.round(np.arange(0, 0.41, 0.05), 10), [1.3, 2.1], mechanics="contacts",
               contact_law=["skin", "creep"], progress=False, jobs=1)
    r = robust(ds)
    skin, creep = ds.sel(contact_law="skin"), ds.sel(contact_law="creep")
    np.testing.assert_array_equal(r["success"], skin["success"] & creep["success"])
    assert r.attrs["contact_law"] == "robust" and "contact_law" not in r.dims
    ranges = np.nan_to_num(r["x_cmax"].values, nan=-1)
    assert np.all(ranges <= np.nan_to_num(skin["x_cmax"].values, nan=-1))
    assert np.all(ranges <= np.nan_to_num(creep["x_cmax"].values, nan=-1))
    both = r["success"].values
    np.testing.assert_array_equal(r["max_force"].values[both],
                                  np.fmax(skin["max_force"], creep["max_force"]).values[both])
    assert (skin["success"] & ~creep["success"]).any(), "the grid has a grasp that rests on friction"
    with pytest.raises(InvalidParameterError, match="contact_law"):
        robust(skin)
