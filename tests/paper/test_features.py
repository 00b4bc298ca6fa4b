"""The features of a force map (pockets, islands, stripes) on a grid where each is placed
by hand, and the report's sentences about them."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from underact.core.outcomes import Outcome
from underact.paper.features import map_features
from underact.paper.report import describe_features

X_C = np.round(np.arange(10) * 0.1, 10)  # 0 .. 0.9
TORQUE = np.array([1.0, 2.0, 3.0, 4.0])
S, L, T, F, N = Outcome.SUCCESS, Outcome.FORCE_LIMIT, Outcome.TIP_CONTACT, Outcome.FOLD, Outcome.NO_ENVELOPE


def hand_made() -> xr.Dataset:
    """One radius. Ranges 0.5, 0.2, 0.5, 0.4 over the torque ratios; at tau 2 the range
    stops at 0.2 below a pocket of no-envelope grasps (0.3-0.5) that tau 3 reaches; at tau 4
    a three-cell force-limited island (0.7-0.9) above a tip-contact gap; at tau 1 a one-cell
    force-limited stripe at 0.8 between folds."""
    cols = [
        [S, S, S, S, S, S, T, F, L, F],
        [S, S, S, N, N, N, T, T, T, T],
        [S, S, S, S, S, S, T, T, T, T],
        [S, S, S, S, S, T, T, L, L, L],
    ]
    code = np.array(cols, dtype=np.int8).T[None]  # (r, x_c, torque_ratio)
    force = np.where(code == N, 6.0, np.where(code == L, 3.0, 0.5))
    dims = ("r", "x_c", "torque_ratio")
    return xr.Dataset(
        {"outcome": (dims, code), "max_force": (dims, force),
         "x_cmax": (("r", "torque_ratio"), np.array([[0.5, 0.2, 0.5, 0.4]]))},
        coords={"r": [0.5], "x_c": X_C, "torque_ratio": TORQUE},
        attrs={"force_limit": 1.0, "scenario": "1"},
    )


def test_each_feature_is_found_with_its_outcomes():
    """The pocket, the island and the stripe placed in :func:`hand_made` are found where they
    are, with their outcomes, forces and the range dip."""
    pocket, island, stripe = map_features(hand_made())
    assert pocket.cells == 3 and pocket.outcomes == {"no envelope": 3}
    g = pocket.largest
    assert g is not None and g.torque_ratio == (2.0, 2.0) and g.x_c == (0.3, 0.5)
    assert g.median_force == pytest.approx(6.0)
    assert g.range_low == pytest.approx(0.2) and g.range_after == pytest.approx(0.5)
    assert island.cells == 4 and island.outcomes == {"force limit": 4}
    g = island.largest
    assert g is not None and g.cells == 3 and g.torque_ratio == (4.0, 4.0) and g.x_c == (0.7, 0.9)
    assert g.gap_outcomes == {"tip contact": 2}
    assert stripe.cells == 1 and stripe.runs == 1 and stripe.neighbours == {"fold": 2}


def test_a_map_without_features_has_none():
    """A map whose range falls with torque ratio and has nothing above it: no feature."""
    ds = hand_made()
    code = np.where(X_C[None, :, None] <= np.array([0.5, 0.4, 0.3, 0.2])[None, None, :], S, T)
    ds = ds.assign(outcome=(ds["outcome"].dims, code.astype(np.int8)),
                   x_cmax=(("r", "torque_ratio"), np.array([[0.5, 0.4, 0.3, 0.2]])))
    for feature in map_features(ds):
        assert feature.cells == 0 and feature.largest is None
    text = describe_features(ds, "Fig. 9")
    assert "No pocket" in text and "No island" in text and "No stripes" in text


def test_the_report_names_each_feature_with_its_outcome_and_numbers():
    """One sentence per feature: its outcome names and counts, where it lies, its force."""
    text = describe_features(hand_made(), "Fig. 9")
    assert "Pockets" in text and "no envelope (3)" in text and "x_c/l = 0.3 to 0.5" in text
    assert "median maximum force 6 is over the limit 1" in text
    assert "x_cmax falls there to 0.2, from 0.5" in text
    assert "Islands" in text and "force limit (4)" in text and "tip contact (2)" in text
    assert "Stripes" in text and "1 runs" in text and "fold (2)" in text
