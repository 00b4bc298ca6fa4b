"""What a reproduce run found: the record the figures and the report are drawn from.

:class:`Results` holds the sweeps, their quality measures and the claim verdicts
of one run of :func:`underact.paper.pipeline.reproduce`; :func:`pick_cases` chooses
the gallery's grasps from a sweep. The pipeline fills the record and the report
reads it, so both import this module and neither imports the other's internals.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from ..core.outcomes import Outcome
from .claims import ClaimResult

#: Gallery outcomes, in order: a success, early contacts of finger 2, a force-limit case.
GALLERY_OUTCOMES = (Outcome.SUCCESS, Outcome.TIP_CONTACT, Outcome.SIDE_CONTACT, Outcome.FORCE_LIMIT)


@dataclass(frozen=True)
class GalleryCase:
    """One grasp of a sweep: its grid point and its outcome there."""

    outcome: Outcome
    r: float  #: object radius [l]
    x_c: float  #: object offset [l]
    torque_ratio: float  #: tau_r/k_r [-]


def pick_cases(ds: xr.Dataset, outcomes: Sequence[Outcome] = GALLERY_OUTCOMES) -> list[GalleryCase]:
    """One representative grid point per outcome present in a sweep.

    The representative is the median point (in C order over ``r``, ``x_c``,
    ``torque_ratio``) among those with that outcome, so the pick is
    deterministic and away from the edges of the region.

    Parameters
    ----------
    ds : sweep Dataset of one scenario, dims ``r``, ``x_c``, ``torque_ratio``.
    outcomes : outcomes wanted; those absent from ``ds`` are skipped.

    Returns
    -------
    list of GalleryCase
    """
    code = ds["outcome"].transpose("r", "x_c", "torque_ratio")
    cases = []
    for outcome in outcomes:
        hits = np.argwhere(code.values == outcome)
        if hits.size:
            i, j, k = hits[len(hits) // 2]
            cases.append(GalleryCase(Outcome(outcome), float(code["r"][i]), float(code["x_c"][j]),
                                     float(code["torque_ratio"][k])))
    return cases


@dataclass
class Results:
    """Everything the figures and the report are drawn from."""

    sweeps: dict[str, xr.Dataset]  #: scenario name -> sweep
    quality: dict[str, dict[str, xr.Dataset]]  #: range rule -> scenario -> quality
    claims: dict[str, list[ClaimResult]]  #: range rule -> claim verdicts
    reused: dict[str, bool]  #: cache name -> reused
    quick: bool
    options: dict[str, Any]
    #: variant name -> claim verdicts (envelope rule) with that model option
    variants: dict[str, list[ClaimResult]] = field(default_factory=dict)
    #: variant name -> its sweeps, for the variants with figures or a friction-robust judgement
    variant_sweeps: dict[str, dict[str, xr.Dataset]] = field(default_factory=dict)
    #: variant name -> scenario -> quality (envelope rule), for the same variants
    variant_quality: dict[str, dict[str, xr.Dataset]] = field(default_factory=dict)
