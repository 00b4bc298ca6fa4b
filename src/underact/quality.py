"""Quality measures of a sweep Dataset: ``Q_FRu``, ``Q_xcmax`` and ``Q`` (Section 3.1.1).

:func:`quality` lifts the kernels of :mod:`underact.core.quality` onto the
named dimensions of a :func:`underact.sweep.sweep` Dataset;
:func:`normalised_average`, :func:`figure12_curves` and :func:`best` reduce
``Q`` the way Figures 11 (d) and 12 and the design recommendations do.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike

from .core import quality as cq
from .core.outcomes import FORCE_DEFINED, Outcome, is_enveloped, robust_outcome
from .errors import InvalidParameterError
from .parameters import dollar_howe_2011 as dh
from .validation import check_sigma, check_targets, hand_reach

RangeRule = Literal["envelope", "strict"]
RANGE_RULES = ("envelope", "strict")

INTEGRATION_RULE = (
    "trapezoid rule on the grid offsets of the run [-x_cmax, x_cmax], mirrored with "
    "F_Ru(-x) = F_Ru(x), same rule for numerator and denominator; one-point run: "
    "Q_FRu = F_Ru(0), Q_xcmax = 0; empty run: Q_FRu = NaN, Q_xcmax = 0; Q = 0 where Q_xcmax = 0"
)


def sweep_reach(ds: xr.Dataset) -> float:
    """The largest reach [l] of the hands of a sweep (its rest angles; the paper's if absent)."""
    angles = [np.atleast_1d(ds[k].values if k in ds.coords else ds.attrs.get(k, default))
              for k, default in (("rest_proximal", dh.REST_ANGLES_DEG[0]),
                                 ("rest_distal", dh.REST_ANGLES_DEG[1]))]
    return max(hand_reach(float(a), float(b)) for a in angles[0] for b in angles[1])


def no_success(ds: xr.Dataset) -> xr.DataArray:
    """Where no grasp succeeds at any offset and torque ratio: per object size (and other parameters).

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep with ``success``.

    Returns
    -------
    xarray.DataArray
        Boolean flag over the sweep's dimensions without ``x_c`` and ``torque_ratio``.
    """
    over = [d for d in ("x_c", "torque_ratio") if d in ds["success"].dims]
    flag = ~ds["success"].any(over)
    return flag.rename("no_success").assign_attrs(
        long_name="no grasp succeeds (within the force limit) at any offset x_c and torque ratio",
        units="1", description="under the envelope rule Q may still rest on force-limited grasps")


def no_range(x_cmax: xr.DataArray, rule: str) -> xr.DataArray:
    """Where no torque ratio gives a grasp range from the centre: ``Q = 0`` everywhere, nothing to recommend.

    Parameters
    ----------
    x_cmax : xarray.DataArray
        Successful grasp range [l] under ``rule`` (NaN where the centre fails).
    rule : str
        The range rule, recorded in the attributes.

    Returns
    -------
    xarray.DataArray
        Boolean flag over the dimensions of ``x_cmax`` without ``torque_ratio``.
    """
    flag = ~(x_cmax > 0)
    if "torque_ratio" in flag.dims:
        flag = flag.all("torque_ratio")
    return flag.rename("no_range").assign_attrs(
        long_name=f"no grasp range from the centre at any torque ratio ({rule} rule)", units="1",
        description="True where Q = 0 for every torque ratio and target: no recommendation")


def robust(ds: xr.Dataset) -> xr.Dataset:
    """The sweep ``ds`` judged for friction-robust success: under both contact laws at once.

    A grasp succeeds robustly when it succeeds under the elastic sticking
    skin and under ``creep`` (no tangential force), so that it does not rest
    on friction holding (:func:`underact.core.outcomes.robust_outcome`; docs/model.md,
    "Friction-robust success"). Its force is the larger of the two.

    Parameters
    ----------
    ds : xarray.Dataset
        A contact-engine sweep with a ``contact_law`` dimension holding
        ``skin`` and ``creep``.

    Returns
    -------
    xarray.Dataset
        ``ds`` without the ``contact_law`` dimension: ``outcome``, ``success``,
        ``max_force`` [k1/l] robust, ``friction_demand`` the skin's, the ranges
        ``x_cmax``/``x_cmax_strict`` [l] of the robust outcomes when ``x_c`` is
        a dimension; attribute ``contact_law = "robust"``.

    Raises
    ------
    InvalidParameterError
        Without a ``contact_law`` dimension holding both laws.
    """
    laws = [str(v) for v in ds["contact_law"].values] if "contact_law" in ds.dims else []
    if not {"skin", "creep"} <= set(laws):
        raise InvalidParameterError("contact_law", laws or "not swept",
                                    "a sweep over both laws, skin and creep (--contact-law skin,creep)")
    skin, creep = ds.sel(contact_law="skin", drop=True), ds.sel(contact_law="creep", drop=True)
    outcome = xr.apply_ufunc(robust_outcome, skin["outcome"], creep["outcome"]).assign_attrs(
        skin["outcome"].attrs)
    out = skin.assign(outcome=outcome, success=(outcome == Outcome.SUCCESS).assign_attrs(
        long_name="grasp succeeded under both contact laws (friction-robust)", units="1"),
        max_force=xr.apply_ufunc(np.fmax, skin["max_force"], creep["max_force"]).where(
            xr.apply_ufunc(lambda c: np.isin(c, FORCE_DEFINED), outcome)).assign_attrs(
            skin["max_force"].attrs))
    if "x_c" in out.dims:
        x_c = out["x_c"].values
        for name, accept in (("x_cmax", is_enveloped), ("x_cmax_strict", lambda c: c == Outcome.SUCCESS)):
            if name in out:
                out[name] = xr.apply_ufunc(cq.largest_contiguous_range, xr.apply_ufunc(accept, outcome),
                                           input_core_dims=[["x_c"]], kwargs={"x_c": x_c}
                                           ).assign_attrs(skin[name].attrs)
    out.attrs.update(contact_law="robust")
    return out


def _accepted(ds: xr.Dataset, range_rule: str) -> xr.DataArray:
    """Grasps inside the successful range under ``range_rule`` (OPEN-QUESTIONS 7)."""
    if range_rule not in RANGE_RULES:
        raise InvalidParameterError("range_rule", range_rule, f"one of {', '.join(RANGE_RULES)}")
    if range_rule == "strict":
        return ds["success"]
    return xr.apply_ufunc(is_enveloped, ds["outcome"])


def quality(
    ds: xr.Dataset,
    sigma: ArrayLike = dh.SIGMAS,
    x_t: ArrayLike = dh.TARGETS,
    range_rule: RangeRule = "envelope",
) -> xr.Dataset:
    """Quality measures ``Q_FRu``, ``Q_xcmax`` and ``Q`` of a sweep (Section 3.1.1).

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`underact.sweep.sweep` result with an ``x_c`` dimension that
        starts at the centre, 0.
    sigma : array_like
        Standard deviations ``sigma/l`` of the object position [l], in [0.001, 1000].
    x_t : array_like
        Target positions ``x_t/l`` [l], on the hand: ``|x_t|`` at most its reach
        at rest (:func:`underact.validation.hand_reach`).
    range_rule : {"envelope", "strict"}
        Grasps counted inside the range: enveloped (success or force limit,
        the default, as Fig. 9's black areas lie inside the range) or
        successful only.

    Returns
    -------
    xarray.Dataset
        ``Q_FRu`` [k1/l], ``Q_xcmax`` [-], ``Q`` [l/k1] over the sweep's
        dimensions without ``x_c``, then ``sigma`` and ``x_t``; ``x_cmax`` [l]
        of the rule used; flags (bool, per size and other swept parameter):
        ``no_success`` where no grasp succeeds at any ``x_c`` and torque
        ratio, ``no_range`` where no torque ratio has a range from the centre
        under ``range_rule`` (``Q`` = 0 everywhere: nothing to recommend).
        Attributes: those of ``ds``, ``range_rule``, ``integration_rule``,
        ``grasps``, ``successful_grasps`` and ``enveloped_grasps`` (counts over
        the whole sweep).

    Raises
    ------
    InvalidParameterError
        For ``sigma`` or ``x_t`` outside :mod:`underact.validation`'s ranges,
        targets outside the hand, or an unknown ``range_rule``.
    """
    if "x_c" not in ds.dims:
        raise InvalidParameterError("ds", "a Dataset without x_c", "a sweep over x_c")
    sigma = check_sigma(sigma)
    x_t = check_targets(x_t, sweep_reach(ds))
    accepted = _accepted(ds, range_rule)
    x_c = ds["x_c"].values
    n_run = xr.apply_ufunc(cq.run_length, accepted, input_core_dims=[["x_c"]])
    weights = {"x_t": x_t[None, :], "sigma": sigma[:, None]}
    q_force = xr.apply_ufunc(
        cq.force_quality, ds["max_force"], n_run, input_core_dims=[["x_c"], []],
        output_core_dims=[["sigma", "x_t"]], kwargs={"x_c": x_c, **weights})
    x_cmax = xr.apply_ufunc(cq.largest_contiguous_range, accepted, input_core_dims=[["x_c"]],
                            kwargs={"x_c": x_c})
    q_range = xr.apply_ufunc(cq.range_quality, x_cmax, output_core_dims=[["sigma", "x_t"]],
                             kwargs=weights)
    q = xr.apply_ufunc(cq.overall_quality, q_range, q_force)
    out = xr.Dataset(
        {
            "Q_FRu": q_force.assign_attrs(
                long_name="Gaussian-weighted maximum unbalanced force Q_FRu", units="k1/l"),
            "Q_xcmax": q_range.assign_attrs(
                long_name="probability of an object inside the range Q_xcmax", units="1"),
            "Q": q.assign_attrs(long_name="overall quality Q = Q_xcmax / Q_FRu", units="l/k1"),
            "x_cmax": x_cmax.assign_attrs(
                long_name=f"successful grasp range x_cmax/l ({range_rule} rule)", units="l"),
            "no_success": no_success(ds),
            "no_range": no_range(x_cmax, range_rule),
        },
        coords={
            "sigma": ("sigma", sigma, {"long_name": "standard deviation of x_c sigma/l", "units": "l"}),
            "x_t": ("x_t", x_t, {"long_name": "target position x_t/l", "units": "l"}),
        },
    )
    out.attrs.update(ds.attrs, range_rule=range_rule, integration_rule=INTEGRATION_RULE,
                     grasps=int(ds["success"].size), successful_grasps=int(ds["success"].sum()),
                     enveloped_grasps=int(xr.apply_ufunc(is_enveloped, ds["outcome"]).sum()))
    return out


def _fixed_as_dims(qds: xr.Dataset, names: Sequence[str]) -> xr.Dataset:
    """``qds`` with each fixed parameter of ``names`` (an attribute) as a dimension of length 1."""
    for name in names:
        if name not in qds.dims and isinstance(qds.attrs.get(name), int | float):
            qds = qds.expand_dims({name: [float(qds.attrs[name])]})
    return qds


def _require_dims(q: xr.DataArray, dims: Sequence[str]) -> None:
    missing = [d for d in dims if d not in q.dims]
    if missing:
        raise InvalidParameterError("qds", f"dimensions {q.dims}", f"a quality Dataset with {missing}")


def _normalised(q: xr.DataArray, over: Sequence[str]) -> xr.DataArray:
    """``q`` divided by its maximum over ``over``; 0 where that maximum is 0."""
    peak = q.max(over)
    return (q / peak.where(peak > 0)).fillna(0.0)


def normalised_average(qds: xr.Dataset) -> xr.DataArray:
    """Normalised average of ``Q`` over object sizes, Fig. 11 (d) (Section 3.1.1).

    Each size's ``Q`` is divided by its maximum over torque ratio and target
    (sizes where nothing succeeds count as 0), then averaged over ``r``.

    Parameters
    ----------
    qds : xarray.Dataset
        A :func:`quality` result with ``r``, ``torque_ratio`` and ``x_t``
        dimensions; select the sizes to average (Fig. 11 (d) uses
        ``r/l = 0.1, 0.3 ... 0.9``) with ``qds.sel(r=...)``.

    Returns
    -------
    xarray.DataArray
        Normalised average [-] in [0, 1], the dimensions of ``Q`` without ``r``.
    """
    _require_dims(qds["Q"], ("r", "torque_ratio", "x_t"))
    avg = _normalised(qds["Q"], ("torque_ratio", "x_t")).mean("r")
    return avg.rename("Q_normalised_average").assign_attrs(
        long_name="Q normalised per size by its maximum, averaged over r", units="1")


def _sigma_index(qds: xr.Dataset, sigma: float) -> int:
    values = qds["sigma"].values
    hit = np.flatnonzero(np.isclose(values, sigma, rtol=1e-9, atol=1e-12))
    if hit.size == 0:
        raise InvalidParameterError("sigma", sigma, f"one of the computed values {values.tolist()}")
    return int(hit[0])


def figure12_curves(qds: xr.Dataset, sigma: float) -> xr.Dataset:
    """Normalised best-target quality against torque ratio, Fig. 12 (Section 3.1.1).

    Parameters
    ----------
    qds : xarray.Dataset
        A :func:`quality` result with ``r``, ``torque_ratio`` and ``x_t``.
    sigma : float
        Standard deviation ``sigma/l`` [l], one of ``qds.sigma``.

    Returns
    -------
    xarray.Dataset
        ``normalised`` (per ``r``: max of ``Q`` over ``x_t``, divided by its
        max over torque ratio), ``mean`` and ``minimum`` of it across ``r`` [-].
    """
    q = qds["Q"].isel(sigma=_sigma_index(qds, sigma))
    _require_dims(q, ("r", "torque_ratio", "x_t"))
    curve = _normalised(q.max("x_t"), ("torque_ratio",))
    attrs = {"units": "1", "sigma": float(q["sigma"])}
    return xr.Dataset(
        {
            "normalised": curve.assign_attrs(long_name="max over x_t of Q, normalised per r", **attrs),
            "mean": curve.mean("r").assign_attrs(long_name="average across r", **attrs),
            "minimum": curve.min("r").assign_attrs(long_name="minimum across r", **attrs),
        },
        attrs={**qds.attrs, "sigma": float(q["sigma"])},
    )


@dataclass(frozen=True)
class SizeChoice:
    """Best torque ratio and target for one object size; None where none can be recommended.

    ``note`` says why there is no choice, or on what a choice rests when no
    grasp of the size is within the force limit.
    """

    r: float  #: object radius r/l [l]
    torque_ratio: float | None  #: tau_r/k_r [-]
    target: float | None  #: x_t/l [l]
    quality: float | None  #: Q [l/k1]
    note: str = ""  #: why there is no choice, or what it rests on

    @property
    def defined(self) -> bool:
        """Whether a torque ratio is recommended for this size."""
        return self.torque_ratio is not None


def _g(value: float | None, spec: str = "g") -> str:
    return "none" if value is None else format(value, spec)


@dataclass(frozen=True)
class Recommendation:
    """Design recommendation of :func:`best` (Section 3.1.1, Figs. 11 (d), 12).

    Ties go to the smallest torque ratio, then the smallest target. Sizes
    whose ``Q`` is 0 everywhere (no grasp range from the centre under the
    range rule) get no choice (``None`` and a ``note``) and are left out of
    the average and worst-case recommendations, which are ``None`` when no
    size is left. A size where every grasp exceeds the force limit keeps its
    choice under the envelope rule, with a ``note`` saying so.
    """

    sigma: float  #: [l]
    per_size: tuple[SizeChoice, ...]
    average_torque_ratio: float | None  #: argmax of Fig. 12's mean curve
    average_quality: float | None  #: its value [-]
    worst_case_torque_ratio: float | None  #: argmax of Fig. 12's minimum curve: the best worst case
    worst_case_quality: float | None  #: its value [-]
    fixed_target_torque_ratio: float | None  #: argmax of Fig. 11 (d), one target for all sizes
    fixed_target: float | None  #: [l]
    fixed_target_quality: float | None  #: [-]
    grasps: int | None = None  #: grasps of the sweep
    successful_grasps: int | None = None  #: successful grasps of the sweep

    @property
    def defined(self) -> bool:
        """Whether any size gets a recommendation."""
        return any(c.defined for c in self.per_size)

    def to_dict(self) -> dict[str, object]:
        """Plain dictionary, e.g. for :func:`underact.io.write_json` (None where undefined)."""
        return asdict(self)

    def __str__(self) -> str:
        lines = [f"sigma/l = {self.sigma:g}"]
        counts = ("" if self.grasps is None or self.successful_grasps is None else
                  f" ({self.successful_grasps:,} successful grasps of {self.grasps:,})")
        if not self.defined:
            return "\n".join(lines + [f"no recommendation: no size has a grasp range from the centre{counts}"]
                             + [f"  r/l = {c.r:g}: {c.note}" for c in self.per_size])
        rows = [("r/l", "tau_r/k_r", "x_t/l", "Q")]
        rows += [(f"{c.r:g}", f"{c.torque_ratio:g}", f"{c.target:g}", f"{c.quality:.4g}")
                 if c.defined else (f"{c.r:g}", "none", "none", "-") for c in self.per_size]
        rows += [
            ("average", _g(self.average_torque_ratio), "per size", _g(self.average_quality, ".3f")),
            ("best worst case", _g(self.worst_case_torque_ratio), "per size",
             _g(self.worst_case_quality, ".3f")),
            ("average, one target", _g(self.fixed_target_torque_ratio),
             _g(self.fixed_target), _g(self.fixed_target_quality, ".3f")),
        ]
        widths = [max(len(row[i]) for row in rows) for i in range(4)]
        lines += ["  ".join(cell.rjust(w) for cell, w in zip(row, widths, strict=True)) for row in rows]
        lines += [f"r/l = {c.r:g}: {c.note}" for c in self.per_size if c.note]
        left_out = [c for c in self.per_size if not c.defined]
        if left_out:
            lines.append("averages and worst case leave out r/l = "
                         + ", ".join(f"{c.r:g}" for c in left_out) + " (no recommendation)")
        return "\n".join(lines)


def _argmax(q: xr.DataArray) -> dict[str, float] | None:
    """Coordinates and value of the first maximum of ``q`` (C order); None if it is not > 0."""
    return _argmax_array(np.asarray(q.values, dtype=float), [q[d].values for d in q.dims],
                         [str(d) for d in q.dims])


def _argmax_array(values: np.ndarray, axes: Sequence[np.ndarray],
                  names: Sequence[str] = ("torque_ratio", "x_t")) -> dict[str, float] | None:
    """:func:`_argmax` of an array whose axes have the coordinates ``axes``, named ``names``
    (by default ``torque_ratio`` then ``x_t``)."""
    if not np.any(np.isfinite(values)) or not np.nanmax(values) > 0:
        return None
    index = np.unravel_index(int(np.nanargmax(values)), values.shape)
    coords = {name: float(axis[i]) for name, axis, i in zip(names[:len(axes)], axes, index, strict=True)}
    return {**coords, "value": float(values[index])}


def _fmax(values: np.ndarray, axis: int | tuple[int, ...]) -> np.ndarray:
    """``DataArray.max``: the largest value along ``axis`` ignoring NaN, NaN where all are."""
    axes = (axis,) if isinstance(axis, int) else axis
    for a in sorted(axes, reverse=True):
        values = np.fmax.reduce(values, axis=a)
    return values


def _normalised_array(values: np.ndarray, axis: tuple[int, ...]) -> np.ndarray:
    """:func:`_normalised` on an array: over ``axis``, 0 where the maximum is not > 0."""
    peak = np.expand_dims(_fmax(values, axis), axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = values / np.where(peak > 0, peak, np.nan)
    return np.where(np.isnan(out), 0.0, out)


def _no_success_per_size(qds: xr.Dataset, radii: np.ndarray) -> np.ndarray:
    """Per radius of ``radii``: whether no grasp of that size succeeds (all False without the flag)."""
    if "no_success" not in qds:
        return np.zeros(len(radii), dtype=bool)
    flag = qds["no_success"]
    if "r" in flag.dims:
        flag = flag.sel(r=radii).transpose("r", ...)
        values = np.asarray(flag.values, dtype=bool)
        return np.asarray(values.all(axis=tuple(range(1, values.ndim))))
    return np.array([bool(flag.sel(r=r).all()) for r in radii])


def _size_choice(r: float, m: dict[str, float] | None, failed: bool, rule: str) -> SizeChoice:
    """The choice for radius ``r`` from the argmax ``m`` of its ``Q``: none where nothing
    succeeds or ``Q`` is 0 everywhere."""
    if m is None:
        why = "no successful grasp" if failed else "no grasp range from the centre (Q = 0)"
        return SizeChoice(r, None, None, None, why)
    note = (f"every grasp exceeds the force limit: the choice rests on force-limited grasps "
            f"({rule} rule)") if failed else ""
    return SizeChoice(r, m["torque_ratio"], m["x_t"], m["value"], note)


def _value(m: dict[str, float] | None, key: str) -> float | None:
    return None if m is None else m[key]


def best(qds: xr.Dataset, sigma: float) -> Recommendation:
    """Recommended torque ratio and target per size, on average and for the worst case.

    Parameters
    ----------
    qds : xarray.Dataset
        A :func:`quality` result whose only dimensions are ``r``,
        ``torque_ratio``, ``sigma`` and ``x_t`` (select any others first).
    sigma : float
        Standard deviation ``sigma/l`` [l], one of ``qds.sigma``.

    Returns
    -------
    Recommendation
        Printable as a table; sizes without a grasp range get no choice, and
        the averages use the other sizes.
    """
    qds = _fixed_as_dims(qds, ("r", "torque_ratio"))
    i = _sigma_index(qds, sigma)
    q = qds["Q"].isel(sigma=i)
    _require_dims(q, ("r", "torque_ratio", "x_t"))
    extra = set(q.dims) - {"r", "torque_ratio", "x_t"}
    if extra:
        raise InvalidParameterError("qds", f"dimensions {q.dims}",
                                    f"only r, torque_ratio, sigma, x_t; select {sorted(map(str, extra))} first")
    q = q.transpose("r", "torque_ratio", "x_t")
    radii, ratios, targets = (q[d].values for d in ("r", "torque_ratio", "x_t"))
    values = np.asarray(q.values, dtype=float)
    failed = _no_success_per_size(qds, radii)
    per_size = tuple(_size_choice(float(r), _argmax_array(values[k], (ratios, targets)),
                                  failed[k], qds.attrs.get("range_rule", "envelope"))
                     for k, r in enumerate(radii))
    kept = values[[k for k, c in enumerate(per_size) if c.defined]]
    avg = worst = fixed = None
    if kept.size:
        # figure12_curves and normalised_average of the kept sizes, on arrays
        curve = _normalised_array(_fmax(kept, axis=2), axis=(1,))
        avg = _argmax_array(np.nanmean(curve, axis=0), (ratios,))
        worst = _argmax_array(np.fmin.reduce(curve, axis=0), (ratios,))
        fixed = _argmax_array(np.nanmean(_normalised_array(kept, axis=(1, 2)), axis=0),
                              (ratios, targets))
    counts = {k: int(qds.attrs[k]) for k in ("grasps", "successful_grasps") if k in qds.attrs}
    return Recommendation(
        sigma=float(q["sigma"]), per_size=per_size,
        average_torque_ratio=_value(avg, "torque_ratio"), average_quality=_value(avg, "value"),
        worst_case_torque_ratio=_value(worst, "torque_ratio"), worst_case_quality=_value(worst, "value"),
        fixed_target_torque_ratio=_value(fixed, "torque_ratio"), fixed_target=_value(fixed, "x_t"),
        fixed_target_quality=_value(fixed, "value"), **counts,
    )
