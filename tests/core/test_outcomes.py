"""Outcome codes (core.outcomes): the friction-robust judgement of two contact laws."""

from __future__ import annotations

import numpy as np

from underact.core.outcomes import Outcome, is_enveloped, robust_outcome

S, F, T, N = Outcome.SUCCESS, Outcome.FORCE_LIMIT, Outcome.TIP_CONTACT, Outcome.NO_ENVELOPE


def test_robust_outcome_by_hand():
    """Robust success needs success under both laws; the code says why not otherwise:
    the skin's failure first, then the creep law's, then force limit if either exceeded it."""
    skin = np.array([S, S, S, F, F, T, T, N])
    creep = np.array([S, F, N, S, F, S, N, T])
    want = np.array([S, F, N, F, F, T, T, N])
    np.testing.assert_array_equal(robust_outcome(skin, creep), want)


def test_robust_success_is_the_intersection_and_envelopment_too():
    rng = np.random.default_rng(0)
    codes = np.array([o.value for o in Outcome], dtype=np.int8)
    skin, creep = rng.choice(codes, 500), rng.choice(codes, 500)
    both = robust_outcome(skin, creep)
    np.testing.assert_array_equal(both == S, (skin == S) & (creep == S))
    np.testing.assert_array_equal(is_enveloped(both), is_enveloped(skin) & is_enveloped(creep))
    assert both.dtype == np.int8
