"""The paper's claims of Section 3, each checked against model results.

Every check is a pure function: sweep Datasets (:func:`underact.sweep.sweep`,
one scenario each, dims ``r``, ``x_c``, ``torque_ratio``) or quality Datasets
(:func:`underact.quality.quality`, dims ``r``, ``torque_ratio``, ``sigma``,
``x_t``) in, a :class:`ClaimResult` out. Each function's docstring states the
tolerance that turns the paper's words ("near", "most", "identical") into a
test; the same text is stored in ``details["tolerance"]`` for the report.
Verdicts are never tuned: a claim that does not hold is reported with its
numbers. A claim whose numbers cannot be computed from the data (a ratio
0/0, no grasp to compare, no recommendation because nothing succeeds) is
"undefined": ``defined`` is False and ``holds`` is False.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
import xarray as xr

from ..core.outcomes import Outcome, is_enveloped
from ..parameters import dollar_howe_2011 as dh
from ..quality import Recommendation, SizeChoice, best, figure12_curves

RangeRule = Literal["envelope", "strict"]

#: "near v" means within a factor NEAR_FACTOR of v: [v / NEAR_FACTOR, v * NEAR_FACTOR].
NEAR_FACTOR = float(np.sqrt(2.0))
#: A trend "falls" when at least this share of neighbouring grid steps does not rise.
MONOTONE_SHARE = 0.9
#: Relative slack when comparing neighbouring forces (round-off of the solver).
FORCE_RTOL = 1e-9
#: "Centred targeting" allows the best target this far from x_t = 0 [l] (one step of
#: the paper's target grid, Section 3.1.1).
CENTRE_TOLERANCE = 0.05
#: Claim 6c: the average curve "performs well" where it reaches this share of its maximum.
PERFORMS_WELL = 0.8
#: Claim 6d: every size above this share of its own maximum (Section 3.1.1).
WORST_CASE_FLOOR = 0.5
#: Claim 9: "significantly larger" forces have a median ratio of at least this.
SIGNIFICANT_RATIO = 1.1
#: Claim 10: "does not perform any better" allows two actuators this relative gain.
NO_BETTER_SLACK = 1.05

#: Object sizes named in the claims: the smallest and largest of the figures
#: (Section 3.1.1, Fig. 12) and the small (0.1, 0.3) and medium-to-large
#: (0.5, 0.7, 0.9) sizes of Section 3.2 [l].
SMALL_OBJECT = float(dh.FIGURE_RADII[0])
LARGE_OBJECT = float(dh.FIGURE_RADII[-1])
SMALL_RADII = tuple(float(r) for r in dh.FIGURE_RADII[:2])
LARGE_RADII = tuple(float(r) for r in dh.FIGURE_RADII[2:])
#: Torque ratios and targets named in the claims (Section 3.1.1) [-], [l].
POOR_SENSING_OPTIMUM = 1.0
SMALL_OBJECT_TARGET = 0.4
SMALL_OBJECT_OPTIMUM = 0.4
LARGE_OBJECT_OPTIMUM_ABOVE = 2.0
AVERAGE_GOOD_ABOVE = 0.5
WORST_CASE_OPTIMUM = 1.0
#: Standard deviations of the poor- and good-sensing claims [l].
POOR_SENSING = max(dh.SIGMAS)
GOOD_SENSING = min(dh.SIGMAS)


@dataclass(frozen=True)
class ClaimResult:
    """Verdict on one claim of the paper."""

    id: str  #: claim identifier, e.g. ``"6a"``
    paper_wording: str  #: short quote of the paper
    measured: str  #: our numbers, in words
    holds: bool  #: whether the model's numbers satisfy the claim within its tolerance
    details: dict[str, object] = field(default_factory=dict)  #: numbers and the tolerance
    defined: bool = True  #: False when the data cannot test the claim (0/0, nothing to compare)

    @property
    def verdict(self) -> str:
        """One of :data:`VERDICTS`."""
        if not self.defined:
            return UNDEFINED
        return HOLDS if self.holds else FAILS


#: The verdict vocabulary of the report.
HOLDS, FAILS, UNDEFINED = "holds", "does not hold", "undefined"
VERDICTS = (HOLDS, FAILS, UNDEFINED)


def near(value: float, target: float) -> bool:
    """Whether ``value`` lies within a factor :data:`NEAR_FACTOR` of ``target`` (> 0)."""
    return bool(target / NEAR_FACTOR <= value <= target * NEAR_FACTOR)


def _near_text(target: float) -> str:
    return f"within [{target / NEAR_FACTOR:.2f}, {target * NEAR_FACTOR:.2f}]"


def _enveloped(outcome: xr.DataArray) -> xr.DataArray:
    """Named-dimension mask of the grasps that enveloped the object."""
    return xr.apply_ufunc(is_enveloped, outcome)


def _range_var(range_rule: RangeRule) -> str:
    return {"envelope": "x_cmax", "strict": "x_cmax_strict"}[range_rule]


def _choice(rec: Recommendation, r: float) -> SizeChoice:
    """The :class:`~underact.quality.SizeChoice` of radius ``r`` in a recommendation."""
    return next(c for c in rec.per_size if np.isclose(c.r, r))


def _num(value: float | None, spec: str = "g") -> str:
    """A number of a claim's text; "undefined" for None or NaN."""
    return "undefined" if value is None or not np.isfinite(value) else format(value, spec)


def _range(value: float) -> str:
    """A range x_cmax [l] of a claim's text; "none" where the centre fails (NaN)."""
    return format(value, ".3f") if np.isfinite(value) else "none"


def _edge(value: float | None, q: xr.Dataset) -> str:
    """", on the grid's bound" when an optimum torque ratio is the largest (or smallest) of
    the grid: the true optimum may lie beyond it, so the number is a bound, not a value."""
    ratios = q["torque_ratio"].values
    if value is None or not np.isfinite(value) or ratios.size < 2:
        return ""
    return ", on the grid's bound" if np.isclose(value, ratios.max()) or np.isclose(value, ratios.min()) else ""


def _all_defined(*values: float | None) -> bool:
    return all(v is not None and bool(np.isfinite(v)) for v in values)


def force_falls_with_torque_ratio(ds: xr.Dataset) -> ClaimResult:
    """Claim 1: at fixed ``x_c``, the unbalanced force falls as torque ratio rises.

    Over every pair of neighbouring torque ratios at the same ``(r, x_c)``
    where both grasps envelop the object, counts the pairs whose force does not
    rise (``F[i+1] <= F[i] (1 + FORCE_RTOL)``).

    Tolerance: holds when at least ``MONOTONE_SHARE`` (90 %) of the pairs do
    not rise.

    Parameters
    ----------
    ds : xarray.Dataset
        Sweep of scenario 1 with ``outcome`` and ``max_force`` [k1/l].

    Returns
    -------
    ClaimResult
    """
    f = ds["max_force"].transpose(..., "torque_ratio").values
    ok = is_enveloped(ds["outcome"].transpose(..., "torque_ratio").values) & np.isfinite(f)
    both = ok[..., 1:] & ok[..., :-1]
    falls = f[..., 1:] <= f[..., :-1] * (1 + FORCE_RTOL)
    pairs = int(both.sum())
    share = float((falls & both).sum() / pairs) if pairs else float("nan")
    return ClaimResult(
        id="1",
        paper_wording="as torque ratio is increased (for a given object position x_c/l) "
                      "net contact force decreases",
        measured=f"force does not rise in {_num(share, '.1%')} of {pairs} neighbouring torque-ratio steps",
        holds=bool(pairs and share >= MONOTONE_SHARE), defined=pairs > 0,
        details={"share_not_rising": share, "pairs": pairs,
                 "tolerance": f"at least {MONOTONE_SHARE:.0%} of steps do not rise"},
    )


def range_falls_with_torque_ratio(ds: xr.Dataset, range_rule: RangeRule = "envelope") -> ClaimResult:
    """Claim 2: the successful range ``x_cmax`` falls as torque ratio rises.

    Tolerance: holds when at least ``MONOTONE_SHARE`` (90 %) of neighbouring
    torque-ratio steps (with a range at both ends) do not raise ``x_cmax``,
    and for every radius the range at the largest torque ratio is smaller than
    at the smallest. A radius with no range at either end fails.

    Parameters
    ----------
    ds : xarray.Dataset
        Sweep of scenario 1 with ``x_cmax`` and ``x_cmax_strict`` [l].
    range_rule : {"envelope", "strict"}
        Which range variable to use.

    Returns
    -------
    ClaimResult
    """
    xm = ds[_range_var(range_rule)].transpose("r", "torque_ratio").values
    both = np.isfinite(xm[:, 1:]) & np.isfinite(xm[:, :-1])
    pairs = int(both.sum())
    share = float(((xm[:, 1:] <= xm[:, :-1]) & both).sum() / pairs) if pairs else float("nan")
    ends = {float(r): (float(lo), float(hi)) for r, lo, hi in zip(ds["r"].values, xm[:, 0], xm[:, -1],
                                                                  strict=True)}
    shrinks = {r: bool(hi < lo) for r, (lo, hi) in ends.items()}
    lo_tr, hi_tr = (float(ds["torque_ratio"].values[i]) for i in (0, -1))
    ends_text = ", ".join(f"r/l={r:g}: {_range(lo)}->{_range(hi)}" for r, (lo, hi) in ends.items())
    return ClaimResult(
        id="2",
        paper_wording="as torque ratios increase, the position range in which an object can be "
                      "successfully grasped is decreased",
        measured=f"x_cmax does not rise in {_num(share, '.1%')} of {pairs} steps; x_cmax at "
                 f"tau_r/k_r={lo_tr:g}->{hi_tr:g}: {ends_text}",
        holds=bool(pairs and share >= MONOTONE_SHARE and all(shrinks.values())), defined=pairs > 0,
        details={"share_not_rising": share, "pairs": pairs, "range_at_ends": ends,
                 "shrinks": shrinks, "range_rule": range_rule,
                 "tolerance": f"at least {MONOTONE_SHARE:.0%} of steps do not rise and every "
                              "size's range is smaller at the largest torque ratio"},
    )


def proximal_reach(ds: xr.Dataset) -> xr.DataArray:
    """Largest ``x_c`` [l] at which the approaching object first touches a proximal link.

    A grasp whose first contact is not proximal has outcome
    ``DISTAL_FIRST_CONTACT`` or ``MISS``; first contact does not depend on
    the torque ratio, so any torque ratio serves. NaN where no offset gives
    proximal first contact.
    """
    code = ds["outcome"]
    proximal = (code != Outcome.DISTAL_FIRST_CONTACT) & (code != Outcome.MISS)
    return ds["x_c"].where(proximal.any("torque_ratio")).max("x_c")


def range_within_proximal_reach(ds: xr.Dataset, range_rule: RangeRule = "envelope") -> ClaimResult:
    """Claim 3: successful grasps start on the proximal link, within less than its reach.

    Checks (a) that no enveloped grasp lies beyond the proximal reach
    :func:`proximal_reach` of its radius and (b) that every successful range
    ``x_cmax`` is strictly smaller than that reach.

    Tolerance: none beyond the grid: (a) zero grasps, (b) ``x_cmax < reach``
    for every radius and torque ratio with a range.

    Parameters
    ----------
    ds : xarray.Dataset
        Sweep of scenario 1.
    range_rule : {"envelope", "strict"}
        Which range variable to use.

    Returns
    -------
    ClaimResult
    """
    reach = proximal_reach(ds)
    beyond = _enveloped(ds["outcome"]) & (ds["x_c"] > reach)
    n_beyond = int(beyond.sum())
    xm = ds[_range_var(range_rule)]
    ratio = (xm / reach).max("torque_ratio")
    worst = float(ratio.max()) if np.isfinite(ratio).any() else float("nan")
    within = bool(((xm < reach) | xm.isnull()).all()) and np.isfinite(worst)
    reach_text = ", ".join(f"r/l={float(r):g}: {float(v):.3f}" for r, v in zip(reach["r"].values,
                                                                               reach.values, strict=True))
    return ClaimResult(
        id="3",
        paper_wording="a successful grasp can only be achieved for object positions in which "
                      "initial contact is made with the inner (proximal) link ... always less "
                      "than the maximum object position resulting in proximal link contact",
        measured=f"{n_beyond} enveloped grasps beyond the proximal reach ({reach_text}); "
                 f"largest x_cmax / reach = {_num(worst, '.2f')}",
        holds=bool(n_beyond == 0 and within), defined=bool(np.isfinite(worst)),
        details={"enveloped_beyond_reach": n_beyond, "max_range_over_reach": worst,
                 "proximal_reach": {float(r): float(v) for r, v in zip(reach["r"].values,
                                                                       reach.values, strict=True)},
                 "range_rule": range_rule,
                 "tolerance": "no enveloped grasp beyond the reach; x_cmax < reach everywhere"},
    )


def poor_sensing_optimum(q: xr.Dataset) -> ClaimResult:
    """Claim 4a: for poor sensing the best torque ratio of Fig. 11 (d) is near 1.0.

    Uses the maximum of the normalised average over sizes at
    ``sigma/l = POOR_SENSING`` (1.5), over torque ratio and one target for all
    sizes (:func:`underact.quality.best`, ``fixed_target_torque_ratio``).

    Tolerance: "near 1.0" is within a factor sqrt(2): [0.71, 1.41].

    Parameters
    ----------
    q : xarray.Dataset
        Quality of scenario 1 over the sizes to average.

    Returns
    -------
    ClaimResult
    """
    rec = best(q, POOR_SENSING)
    tr = rec.fixed_target_torque_ratio
    return ClaimResult(
        id="4a",
        paper_wording="for poor sensing (sigma/l = 1.5) a hand should be designed with a "
                      "torque ratio of approximately tau_r/k_r = 1",
        measured=f"normalised-average optimum at tau_r/k_r = {_num(tr)}{_edge(tr, q)} "
                 f"(x_t/l = {_num(rec.fixed_target)}, value {_num(rec.fixed_target_quality, '.3f')})",
        holds=tr is not None and near(tr, POOR_SENSING_OPTIMUM), defined=_all_defined(tr),
        details={"torque_ratio": tr, "target": rec.fixed_target,
                 "tolerance": f"torque ratio {_near_text(POOR_SENSING_OPTIMUM)}"},
    )


def poor_sensing_targeting(q: xr.Dataset) -> ClaimResult:
    """Claim 4b: for poor sensing target the centre, except small objects (x_t/l ~ 0.4).

    Tolerance: the normalised-average optimum target is within
    ``CENTRE_TOLERANCE`` (0.05 l) of 0, and the best target of the small object
    (``r/l = 0.1``) is near 0.4, within a factor sqrt(2): [0.28, 0.57].

    Parameters
    ----------
    q : xarray.Dataset
        Quality of scenario 1 including ``r/l = 0.1``.

    Returns
    -------
    ClaimResult
    """
    rec = best(q, POOR_SENSING)
    small = _choice(rec, SMALL_OBJECT)
    defined = _all_defined(rec.fixed_target, small.target)
    centred = defined and rec.fixed_target <= CENTRE_TOLERANCE  # type: ignore[operator]
    small_ok = defined and near(small.target, SMALL_OBJECT_TARGET)  # type: ignore[arg-type]
    return ClaimResult(
        id="4b",
        paper_wording="targeting the object in the center (x_t/l = 0) gives the best performance "
                      "for poor sensing, except for the smaller objects (x_t/l ~ 0.4 for r/l = 0.1)",
        measured=f"normalised-average best x_t/l = {_num(rec.fixed_target)}; "
                 f"r/l = {SMALL_OBJECT:g} best x_t/l = {_num(small.target)}",
        holds=bool(centred and small_ok), defined=defined,
        details={"average_target": rec.fixed_target, "small_object_target": small.target,
                 "tolerance": f"average target <= {CENTRE_TOLERANCE:g}; small-object target "
                              f"{_near_text(SMALL_OBJECT_TARGET)}"},
    )


def good_sensing_shift(q: xr.Dataset) -> ClaimResult:
    """Claim 5: with better sensing the optimum torque ratio shifts higher.

    Takes the normalised-average optimum torque ratio (Fig. 11 (d)) of every
    ``sigma`` in ``q``, ordered from the largest to the smallest ``sigma``.

    Tolerance: the optimum never falls as ``sigma`` decreases and is strictly
    higher at the smallest ``sigma`` than at the largest.

    Parameters
    ----------
    q : xarray.Dataset
        Quality of scenario 1 with at least two ``sigma`` values.

    Returns
    -------
    ClaimResult
    """
    sigmas = sorted((float(s) for s in q["sigma"].values), reverse=True)
    optimum = {s: best(q, s).fixed_target_torque_ratio for s in sigmas}
    values = [v for v in optimum.values() if v is not None]
    defined = len(values) == len(optimum)
    rising = defined and all(b >= a for a, b in zip(values, values[1:], strict=False)) and values[-1] > values[0]
    text = ", ".join(f"sigma/l={s:g}: {_num(v)}{_edge(v, q)}" for s, v in optimum.items())
    return ClaimResult(
        id="5",
        paper_wording="as the standard deviation decreases (better sensing), the optimum torque "
                      "ratio generally shifts towards higher tau_r/k_r",
        measured=f"normalised-average optimum tau_r/k_r: {text}",
        holds=bool(rising), defined=defined,
        details={"optimum": optimum,
                 "tolerance": "optimum non-decreasing as sigma falls, and higher at the "
                              "smallest sigma than at the largest"},
    )


def small_object_optimum(q: xr.Dataset) -> ClaimResult:
    """Claim 6a: in Fig. 12 (good sensing) the small object's optimum is near 0.4.

    The optimum is the torque ratio of the maximum over ``x_t`` of ``Q`` for
    ``r/l = 0.1`` at ``sigma/l = GOOD_SENSING`` (0.1).

    Tolerance: within a factor sqrt(2) of 0.4: [0.28, 0.57].

    Parameters
    ----------
    q : xarray.Dataset
        Quality of scenario 1 including ``r/l = 0.1`` and ``sigma/l = 0.1``.

    Returns
    -------
    ClaimResult
    """
    tr = _choice(best(q, GOOD_SENSING), SMALL_OBJECT).torque_ratio
    return ClaimResult(
        id="6a",
        paper_wording="a lower torque ratio should be used with small objects (tau_r/k_r ~ 0.4)",
        measured=f"r/l = {SMALL_OBJECT:g} optimum at tau_r/k_r = {_num(tr)}{_edge(tr, q)}",
        holds=tr is not None and near(tr, SMALL_OBJECT_OPTIMUM), defined=_all_defined(tr),
        details={"torque_ratio": tr, "tolerance": _near_text(SMALL_OBJECT_OPTIMUM)},
    )


def large_object_optimum(q: xr.Dataset) -> ClaimResult:
    """Claim 6b: in Fig. 12 the large object's optimum is above 2.0.

    Tolerance: strictly above 2.0 for ``r/l = 0.9`` at ``sigma/l = 0.1``.

    Parameters
    ----------
    q : xarray.Dataset
        Quality of scenario 1 including ``r/l = 0.9`` and ``sigma/l = 0.1``.

    Returns
    -------
    ClaimResult
    """
    tr = _choice(best(q, GOOD_SENSING), LARGE_OBJECT).torque_ratio
    return ClaimResult(
        id="6b",
        paper_wording="a large torque ratio for large objects (tau_r/k_r > 2.0)",
        measured=f"r/l = {LARGE_OBJECT:g} optimum at tau_r/k_r = {_num(tr)}{_edge(tr, q)}",
        holds=tr is not None and bool(tr > LARGE_OBJECT_OPTIMUM_ABOVE), defined=_all_defined(tr),
        details={"torque_ratio": tr, "tolerance": f"> {LARGE_OBJECT_OPTIMUM_ABOVE:g}"},
    )


def average_good_above(q: xr.Dataset) -> ClaimResult:
    """Claim 6c: Fig. 12's average curve is good for any torque ratio above 0.5.

    Tolerance: "performs well" is at least ``PERFORMS_WELL`` (80 %) of the
    average curve's own maximum, at every torque ratio above 0.5.

    Parameters
    ----------
    q : xarray.Dataset
        Quality of scenario 1 over the sizes to average, with ``sigma/l = 0.1``.

    Returns
    -------
    ClaimResult
    """
    mean = figure12_curves(q, GOOD_SENSING)["mean"]
    above = mean.where(mean["torque_ratio"] > AVERAGE_GOOD_ABOVE, drop=True)
    peak = float(mean.max())
    low = float(above.min()) / peak if above.size and peak > 0 else float("nan")
    at = float(above["torque_ratio"].values[int(np.argmin(above.values))]) if above.size else float("nan")
    return ClaimResult(
        id="6c",
        paper_wording="the average across object size shows that any value of "
                      "tau_r/k_r > 0.5 performs well",
        measured=f"average curve above tau_r/k_r = {AVERAGE_GOOD_ABOVE:g} falls to {_num(low, '.0%')} "
                 f"of its maximum (at {_num(at)})",
        holds=bool(low >= PERFORMS_WELL), defined=_all_defined(low),
        details={"lowest_share": low, "at_torque_ratio": at,
                 "tolerance": f"average >= {PERFORMS_WELL:.0%} of its maximum for "
                              f"tau_r/k_r > {AVERAGE_GOOD_ABOVE:g}"},
    )


def best_worst_case(q: xr.Dataset) -> ClaimResult:
    """Claim 6d: the best worst case is near 1.0 and keeps every size above 50 %.

    The best worst case is the argmax of Fig. 12's minimum curve.

    Tolerance: its torque ratio within a factor sqrt(2) of 1.0 ([0.71, 1.41])
    and the minimum curve there at least ``WORST_CASE_FLOOR`` (0.5).

    Parameters
    ----------
    q : xarray.Dataset
        Quality of scenario 1 over the sizes to compare, with ``sigma/l = 0.1``.

    Returns
    -------
    ClaimResult
    """
    rec = best(q, GOOD_SENSING)
    tr, value = rec.worst_case_torque_ratio, rec.worst_case_quality
    return ClaimResult(
        id="6d",
        paper_wording="a torque ratio of around tau_r/k_r = 1.0 ensures that overall quality for "
                      "all object sizes is above 50% of the maximum for that object",
        measured=f"best worst case at tau_r/k_r = {_num(tr)}{_edge(tr, q)}, every size at "
                 f">= {_num(value, '.0%')} of its maximum",
        holds=bool(_all_defined(tr, value) and near(tr, WORST_CASE_OPTIMUM)  # type: ignore[arg-type]
                   and value >= WORST_CASE_FLOOR),  # type: ignore[operator]
        defined=_all_defined(tr, value),
        details={"torque_ratio": tr, "minimum_share": value,
                 "tolerance": f"torque ratio {_near_text(WORST_CASE_OPTIMUM)} and minimum "
                              f">= {WORST_CASE_FLOOR:.0%}"},
    )


def travel_lowers_quality(q_travel: xr.Dataset, q_none: xr.Dataset) -> ClaimResult:
    """Claim 7: forward travel lowers ``Q`` without moving the optimum much (Fig. 13).

    Compares the large object (``r/l = 0.9``) under poor sensing
    (``sigma/l = 1.5``): the maximum ``Q`` over torque ratio and target, and
    the torque ratio where it lies.

    Tolerance: the maximum with travel is lower, and its torque ratio lies
    within a factor sqrt(2) of the optimum without travel.

    Parameters
    ----------
    q_travel : xarray.Dataset
        Quality of scenario 1a.
    q_none : xarray.Dataset
        Quality of scenario 1.

    Returns
    -------
    ClaimResult
    """
    with_travel, without = (_choice(best(qd.sel(r=[LARGE_OBJECT]), POOR_SENSING), LARGE_OBJECT)
                            for qd in (q_travel, q_none))
    defined = _all_defined(with_travel.quality, without.quality)
    lower = defined and with_travel.quality < without.quality  # type: ignore[operator]
    close = defined and near(with_travel.torque_ratio, without.torque_ratio)  # type: ignore[arg-type]
    return ClaimResult(
        id="7",
        paper_wording="Q decreases with forward travel. However, the optimum torque ratio does "
                      "not vary much with forward travel after contact",
        measured=f"max Q {_num(with_travel.quality, '.3g')} with travel vs "
                 f"{_num(without.quality, '.3g')} without; optimum tau_r/k_r "
                 f"{_num(with_travel.torque_ratio)}{_edge(with_travel.torque_ratio, q_travel)} vs "
                 f"{_num(without.torque_ratio)}{_edge(without.torque_ratio, q_none)}",
        holds=bool(lower and close), defined=defined,
        details={"max_q_travel": with_travel.quality, "max_q_none": without.quality,
                 "optimum_travel": with_travel.torque_ratio, "optimum_none": without.torque_ratio,
                 "tolerance": "lower maximum; optimum within a factor sqrt(2)"},
    )


def two_actuator_range(ds_one: xr.Dataset, ds_two: xr.Dataset,
                       range_rule: RangeRule = "envelope") -> ClaimResult:
    """Claim 8: scenario 2's successful range is identical to scenario 1's.

    Tolerance: ``|x_cmax(2) - x_cmax(1)|`` at most one ``x_c`` grid step at
    every radius and torque ratio (no range in both counts as equal).

    Parameters
    ----------
    ds_one, ds_two : xarray.Dataset
        Sweeps of scenarios 1 and 2 on the same grid.
    range_rule : {"envelope", "strict"}
        Which range variable to use.

    Returns
    -------
    ClaimResult
    """
    var = _range_var(range_rule)
    a, b = ds_one[var].values, ds_two[var].transpose(*ds_one[var].dims).values
    step = float(np.min(np.diff(ds_one["x_c"].values)))
    both_none = np.isnan(a) & np.isnan(b)
    diff = np.where(both_none, 0.0, np.abs(a - b))
    diff = np.where(np.isnan(diff), np.inf, diff)
    worst = float(diff.max())
    equal = float(np.mean(diff == 0.0))
    return ClaimResult(
        id="8",
        paper_wording="the successful grasp ranges for this scenario are identical to scenario 1",
        measured=f"x_cmax equal at {equal:.1%} of (r, tau_r/k_r); largest difference {worst:.4g}",
        holds=bool(worst <= step * (1 + 1e-9)),
        details={"max_difference": worst, "share_equal": equal, "x_c_step": step,
                 "range_rule": range_rule,
                 "tolerance": f"difference <= one x_c step ({step:g}) everywhere"},
    )


def two_actuator_forces(ds_one: xr.Dataset, ds_two: xr.Dataset) -> ClaimResult:
    """Claim 9: scenario 2 has lower forces for small, higher for medium and large objects.

    Compares ``max_force`` at every ``(x_c, torque_ratio)`` where both
    scenarios envelop the object.

    Tolerance: for ``r/l = 0.1, 0.3`` more than half of the compared points
    have a lower force with two actuators; for ``r/l = 0.5, 0.7, 0.9`` more
    than half have a higher force and the median ratio (two / one) is at least
    ``SIGNIFICANT_RATIO`` (1.1). A size with no compared point makes the claim
    undefined.

    Parameters
    ----------
    ds_one, ds_two : xarray.Dataset
        Sweeps of scenarios 1 and 2 on the same grid.

    Returns
    -------
    ClaimResult
    """
    f1, f2 = ds_one["max_force"], ds_two["max_force"]
    both = _enveloped(ds_one["outcome"]) & _enveloped(ds_two["outcome"]) & (f1 > 0)
    per_size: dict[float, dict[str, float]] = {}
    for r in SMALL_RADII + LARGE_RADII:
        m = both.sel(r=r).values
        a, b = f1.sel(r=r).values[m], f2.sel(r=r).values[m]
        per_size[r] = {
            "points": int(m.sum()),
            "share_lower": float(np.mean(b < a)) if m.any() else float("nan"),
            "share_higher": float(np.mean(b > a)) if m.any() else float("nan"),
            "median_ratio": float(np.median(b / a)) if m.any() else float("nan"),
        }
    small_ok = all(per_size[r]["share_lower"] > 0.5 for r in SMALL_RADII)
    large_ok = all(per_size[r]["share_higher"] > 0.5 and per_size[r]["median_ratio"] >= SIGNIFICANT_RATIO
                   for r in LARGE_RADII)
    text = "; ".join(
        f"r/l={r:g}: lower at {_num(v['share_lower'], '.0%')}, median ratio {_num(v['median_ratio'], '.2f')}"
        for r, v in per_size.items())
    return ClaimResult(
        id="9",
        paper_wording="for the smaller objects (r/l = 0.1, 0.3) most of the forces are smaller ... "
                      "for medium and large objects (r/l = 0.5, 0.7, 0.9) the forces are "
                      "significantly larger",
        measured=f"two vs one actuator: {text}",
        holds=bool(small_ok and large_ok),
        defined=all(v["points"] > 0 for v in per_size.values()),
        details={"per_size": per_size,
                 "tolerance": f"small sizes: > 50% lower; larger sizes: > 50% higher and median "
                              f"ratio >= {SIGNIFICANT_RATIO:g}"},
    )


def _quality_ratio(two: float | None, one: float | None) -> float:
    """``two / one``; NaN (undefined) when both are 0 or missing, inf when only ``one`` is."""
    one, two = one or 0.0, two or 0.0
    if one > 0:
        return two / one
    return float("inf") if two > 0 else float("nan")


def _size_label(key: float | str) -> str:
    return key if isinstance(key, str) else f"r/l={key:g}"


def one_actuator_enough(q_one: xr.Dataset, q_two: xr.Dataset) -> ClaimResult:
    """Claim 10: one actuator performs as well as one per finger.

    Compares, for every ``sigma``, the best ``Q`` (over torque ratio and
    target) of scenario 2 with that of scenario 1: for each medium and large
    size (``r/l = 0.5, 0.7, 0.9``) and on average over all sizes in the data
    (mean of the per-size ratios, the multi-purpose gripper).

    Tolerance: two actuators "do not perform any better" when every such
    ratio is at most ``NO_BETTER_SLACK`` (1.05). A size where neither
    scenario has a recommendation (``Q`` = 0 for both: 0/0) makes the claim
    undefined, and so does an average over such sizes.

    Parameters
    ----------
    q_one, q_two : xarray.Dataset
        Quality of scenarios 1 and 2 on the same grid.

    Returns
    -------
    ClaimResult
    """
    ratios: dict[float, dict[float | str, float]] = {}
    for s in (float(v) for v in q_one["sigma"].values):
        one, two = best(q_one, s), best(q_two, s)
        per = {c.r: _quality_ratio(_choice(two, c.r).quality, c.quality) for c in one.per_size}
        ratios[s] = {**{r: per[r] for r in LARGE_RADII if r in per},
                     "average": float(np.mean(list(per.values())))}
    every = [v for d in ratios.values() for v in d.values()]
    defined = not any(np.isnan(v) for v in every)
    worst = max(every) if defined else float("nan")
    text = "; ".join(f"sigma/l={s:g}: " + ", ".join(f"{_size_label(k)} {_num(v, '.2f')}"
                                                    for k, v in d.items())
                     for s, d in ratios.items())
    return ClaimResult(
        id="10",
        paper_wording="a design consisting of one actuator per finger does not perform any "
                      "better than a single actuator for the two fingers",
        measured=f"best Q two / one actuator: {text}",
        holds=bool(defined and worst <= NO_BETTER_SLACK), defined=defined,
        details={"ratios": ratios, "largest_ratio": worst,
                 "tolerance": f"every ratio <= {NO_BETTER_SLACK:g}"},
    )


#: The checks in report order, with the inputs each takes (keys of :func:`check_all`).
CHECKS: tuple[tuple[Callable[..., ClaimResult], tuple[str, ...], bool], ...] = (
    (force_falls_with_torque_ratio, ("sweep_1",), False),
    (range_falls_with_torque_ratio, ("sweep_1",), True),
    (range_within_proximal_reach, ("sweep_1",), True),
    (poor_sensing_optimum, ("quality_1",), False),
    (poor_sensing_targeting, ("quality_1",), False),
    (good_sensing_shift, ("quality_1",), False),
    (small_object_optimum, ("quality_1",), False),
    (large_object_optimum, ("quality_1",), False),
    (average_good_above, ("quality_1",), False),
    (best_worst_case, ("quality_1",), False),
    (travel_lowers_quality, ("quality_1a", "quality_1"), False),
    (two_actuator_range, ("sweep_1", "sweep_2"), True),
    (two_actuator_forces, ("sweep_1", "sweep_2"), False),
    (one_actuator_enough, ("quality_1", "quality_2"), False),
)
#: Claims about trends over the paper's figures (Figs. 9, 12, 14), judged over their
#: torque ratios (up to :data:`~underact.parameters.dollar_howe_2011.PAPER_TORQUE_RATIO_MAX`)
#: on any grid; the claims about optima are judged over the whole grid, whose bound the
#: text then names where an optimum lies on it.
OVER_PAPER_SPAN = frozenset({force_falls_with_torque_ratio, range_falls_with_torque_ratio,
                             average_good_above, two_actuator_range, two_actuator_forces})


def paper_span(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` at the torque ratios of the paper's figures (all of them on the paper's grid)."""
    ratios = ds["torque_ratio"].values
    keep = ratios <= dh.PAPER_TORQUE_RATIO_MAX * (1 + 1e-9)
    return ds if keep.all() else ds.isel(torque_ratio=np.flatnonzero(keep))


def check_all(data: Mapping[str, xr.Dataset], range_rule: RangeRule = "envelope") -> list[ClaimResult]:
    """Run every check of :data:`CHECKS`.

    The checks of :data:`OVER_PAPER_SPAN` see the data over the paper's torque ratios
    only (:func:`paper_span`), and their tolerance says so.

    Parameters
    ----------
    data : mapping
        ``sweep_1``, ``sweep_2`` (sweeps of scenarios 1 and 2) and
        ``quality_1``, ``quality_2``, ``quality_1a`` (their quality, and that of
        scenario 1a, computed with ``range_rule``).
    range_rule : {"envelope", "strict"}
        Range variable used by the sweep-based checks.

    Returns
    -------
    list of ClaimResult
        In the order of :data:`CHECKS`.
    """
    results = []
    for check, keys, takes_rule in CHECKS:
        kwargs = {"range_rule": range_rule} if takes_rule else {}
        if check in OVER_PAPER_SPAN:
            claim = check(*(paper_span(data[k]) for k in keys), **kwargs)
            span = (f"; judged over tau_r/k_r <= {dh.PAPER_TORQUE_RATIO_MAX:g}, the span of the "
                    "paper's figures")
            claim = replace(claim, details={**claim.details,
                                            "tolerance": f"{claim.details['tolerance']}{span}"})
        else:
            claim = check(*(data[k] for k in keys), **kwargs)
        results.append(claim)
    return results
