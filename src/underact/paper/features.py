"""The features of a force map (Figs. 9 and 14) traced to the outcomes of their grasps.

A force map shows, per object radius, the enveloping grasps over object position
``x_c`` and torque ratio, and the successful range ``x_cmax`` (the contiguous run of
enveloping grasps from the centre). Three features of such a map need the outcome
of their grasps to be read, and each is defined here on the grid alone:

* a **pocket**: grasps that fail to envelop although they lie inside the range that
  a larger torque ratio still reaches (``x_cmax(tau) < x_c <= max over tau' >= tau of
  x_cmax(tau')``); the range line dives into it;
* an **island**: enveloping grasps above that boundary (beyond the range of their own
  and of every larger torque ratio), cut off from the range by failures between
  (black where their force exceeds the limit);
* **stripes**: islands one or two ``x_c`` steps thick, alternating with failures
  along ``x_c``.

:func:`map_features` measures them; the report phrases the numbers.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from scipy import ndimage

from ..core.outcomes import Outcome, is_enveloped

#: Largest thickness along x_c of an island counted as a stripe [grid steps].
STRIPE_CELLS = 2
#: Connectivity of a run along x_c (the first axis) only.
_ALONG_XC = np.array([[0, 1, 0], [0, 1, 0], [0, 1, 0]], dtype=bool)


@dataclass(frozen=True)
class Region:
    """The largest connected region of one feature: where it lies and how its grasps end."""

    r: float  #: object radius [l]
    cells: int  #: grid points in the region
    torque_ratio: tuple[float, float]  #: its span of tau_r/k_r [-]
    x_c: tuple[float, float]  #: its span of x_c [l]
    outcomes: dict[str, int]  #: outcome name -> grid points, most frequent first
    median_force: float  #: median of the grasps' maximum unbalanced force [k1/l]; NaN if none
    #: for a pocket: the smallest x_cmax over its torque ratios, and the range just past them [l]
    range_low: float = float("nan")
    range_after: float = float("nan")
    #: for an island: the outcomes of the failures between it and the range, most frequent first
    gap_outcomes: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class Feature:
    """One kind of feature over every radius of a map."""

    kind: str  #: "pocket", "island" or "stripe"
    cells: int  #: grid points of this kind, all radii
    outcomes: dict[str, int]  #: outcome name -> grid points, most frequent first
    radii: tuple[float, ...]  #: radii where it occurs [l]
    largest: Region | None  #: its largest connected region (None if there is none)
    runs: int = 0  #: for stripes: the number of thin runs along x_c
    #: for stripes: the outcomes of the failures just above and below them along x_c
    neighbours: dict[str, int] = field(default_factory=dict)


def _names(codes: np.ndarray) -> dict[str, int]:
    counts = Counter(int(c) for c in codes.ravel())
    return {Outcome(c).name.lower().replace("_", " "): n for c, n in counts.most_common()}


def _masks(ds_r: xr.Dataset, range_var: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pocket, island and stripe masks of one radius over (x_c, torque_ratio), and the ceiling."""
    code = ds_r["outcome"].transpose("x_c", "torque_ratio").values
    xc = ds_r["x_c"].values
    reach = ds_r[range_var].transpose("torque_ratio").values
    env = is_enveloped(code)
    below = np.where(np.isfinite(reach), reach, -np.inf)
    # the range a larger torque ratio still reaches: the running maximum from the right
    ceiling = np.maximum.accumulate(below[::-1])[::-1]
    beyond = xc[:, None] > below[None, :]
    inside = xc[:, None] <= ceiling[None, :]
    pocket = ~env & beyond & inside
    island = env & ~inside
    # runs of island cells along x_c, each column apart
    runs, _ = ndimage.label(island, structure=_ALONG_XC)
    thin = np.bincount(runs.ravel()) <= STRIPE_CELLS
    thin[0] = False
    return pocket, island, thin[runs], ceiling


def _region(ds_r: xr.Dataset, mask: np.ndarray, kind: str, range_var: str,
            ceiling: np.ndarray) -> Region | None:
    """The largest 8-connected region of ``mask`` in one radius."""
    labels, n = ndimage.label(mask, structure=np.ones((3, 3), dtype=bool))
    if not n:
        return None
    sizes = np.bincount(labels.ravel())[1:]
    part = labels == int(np.argmax(sizes)) + 1
    code = ds_r["outcome"].transpose("x_c", "torque_ratio").values
    force = ds_r["max_force"].transpose("x_c", "torque_ratio").values[part]
    xc, tr = ds_r["x_c"].values, ds_r["torque_ratio"].values
    rows, cols = np.nonzero(part)
    lo, hi = int(cols.min()), int(cols.max())
    reach = ds_r[range_var].transpose("torque_ratio").values
    extra: dict[str, object] = {}
    if kind == "pocket":
        span = reach[lo:hi + 1]
        extra = {"range_low": float(np.nanmin(span)) if np.isfinite(span).any() else float("nan"),
                 "range_after": float(ceiling[hi + 1]) if hi + 1 < tr.size else float("nan")}
    if kind == "island":
        below = np.where(np.isfinite(reach), reach, -np.inf)
        gap = np.zeros_like(part)
        for k in range(lo, hi + 1):
            bottom = xc[rows[cols == k]].min()
            gap[:, k] = (xc > below[k]) & (xc < bottom)
        gap &= ~is_enveloped(code)
        extra = {"gap_outcomes": _names(code[gap])}
    return Region(r=float(ds_r["r"]), cells=int(part.sum()),
                  torque_ratio=(float(tr[lo]), float(tr[hi])),
                  x_c=(float(xc[rows.min()]), float(xc[rows.max()])),
                  outcomes=_names(code[part]),
                  median_force=float(np.nanmedian(force)) if np.isfinite(force).any() else float("nan"),
                  **extra)  # type: ignore[arg-type]


def map_features(ds: xr.Dataset, range_var: str = "x_cmax") -> list[Feature]:
    """The pockets, islands and stripes of a force map, with the outcomes of their grasps.

    Parameters
    ----------
    ds : sweep Dataset of one scenario, dims ``r``, ``x_c``, ``torque_ratio``, with
        ``outcome``, ``max_force`` [k1/l] and ``range_var`` [l].
    range_var : the successful range the features are measured against.

    Returns
    -------
    list of Feature
        Pocket, island and stripe, in that order; a kind absent from the map has
        0 cells and no region.
    """
    found: dict[str, list[tuple[float, np.ndarray, np.ndarray, np.ndarray]]] = {
        "pocket": [], "island": [], "stripe": []}
    regions: dict[str, list[Region]] = {k: [] for k in found}
    runs = 0
    beside: list[np.ndarray] = []
    for r in ds["r"].values:
        ds_r = ds.sel(r=r)
        code = ds_r["outcome"].transpose("x_c", "torque_ratio").values
        pocket, island, stripe, ceiling = _masks(ds_r, range_var)
        for kind, mask in (("pocket", pocket), ("island", island), ("stripe", stripe)):
            found[kind].append((float(r), mask, code, ceiling))
            region = _region(ds_r, mask, kind, range_var, ceiling)
            if region is not None:
                regions[kind].append(region)
        runs += ndimage.label(stripe, structure=_ALONG_XC)[1]
        next_to = np.zeros_like(stripe)
        next_to[1:] |= stripe[:-1]
        next_to[:-1] |= stripe[1:]
        beside.append(code[next_to & ~is_enveloped(code)])
    out = []
    for kind, per_r in found.items():
        codes = np.concatenate([code[mask] for _, mask, code, _ in per_r])
        largest = max(regions[kind], key=lambda g: g.cells, default=None)
        out.append(Feature(kind=kind, cells=int(codes.size), outcomes=_names(codes),
                           radii=tuple(r for r, mask, _, _ in per_r if mask.any()), largest=largest,
                           runs=runs if kind == "stripe" else 0,
                           neighbours=_names(np.concatenate(beside)) if kind == "stripe" else {}))
    return out
