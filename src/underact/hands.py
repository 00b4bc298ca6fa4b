"""Grasps of any hand and any object: one grasp, a range of offsets, a set of objects.

The orchestration layer over :mod:`underact.core.hand` for the design objects
:class:`~underact.design.Hand` and the shapes of :mod:`underact.objects`.
Results are :class:`~underact.core.hand.HandBatch` arrays, an
``xarray.Dataset`` over (object, x_c) with its parameters and version in the
attributes, or a :class:`HandGrasp` with its path.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from . import __version__
from .core import hand as core_hand
from .core import shapes
from .core.engine import EVENT_NAMES, trace_columns
from .core.options import CONTACT_LAWS, FRICTION_DEMAND_ATTRS, check_option
from .core.outcomes import Outcome
from .design import Hand
from .errors import InvalidParameterError
from .objects import Shape, as_shape
from .parameters import dollar_howe_2011 as paper
from .validation import LIMITS, check

Array = NDArray[np.float64]


def _scenario(scenario: str, travel: float) -> float:
    check_option("scenario", scenario)
    travel = check("travel", travel)
    if travel and scenario != "1a":
        raise InvalidParameterError("travel", travel, "0 unless scenario is 1a")
    return travel


def _offsets(x_c: ArrayLike) -> Array:
    return LIMITS["object_offset"].check_values(np.atleast_1d(np.asarray(x_c, dtype=float)), "x_c")


def grasps(hand: Hand, shape: Shape | float, x_c: ArrayLike, scenario: str = "1", *,
           travel: float = 0.0, contact_law: str = CONTACT_LAWS[0]) -> core_hand.HandBatch:
    """Grasps of ``hand`` closing on ``shape`` placed at each offset ``x_c`` [l] (1-D),
    under the engine's tangential ``contact_law`` ("skin" or "creep")."""
    travel = _scenario(scenario, travel)
    shape = as_shape(shape)
    h, base, rho = hand.core_arrays()
    return core_hand.hand_batch(scenario, h, base, rho, shape.kind, shape.params, _offsets(x_c),
                                travel=travel, contact_law=contact_law, **hand.engine_options())


def hand_attrs(hand: Hand) -> dict[str, Any]:
    """The hand's parameters as result-file attributes (JSON for the fingers)."""
    fingers = [{"rest_angles_deg": list(f.rest_angles), "link_lengths": list(f.link_lengths),
                "stiffnesses": list(f.stiffnesses), "torque_ratios": list(f.torque_ratios)}
               for f in hand.fingers]
    return {"fingers": json.dumps(fingers), "palm_width": hand.palm_width,
            "skin_stiffness": hand.skin_stiffness, "friction": hand.friction,
            "force_limit": hand.force_limit}


def object_sweep(hand: Hand, objects: Sequence[Shape | float], x_c: ArrayLike,
                 scenario: str = "1", *, travel: float = 0.0,
                 contact_law: str = CONTACT_LAWS[0]) -> xr.Dataset:
    """Every grasp of ``hand`` on each object at each offset.

    Returns a Dataset over ``(object, x_c)`` with ``outcome`` (codes of
    :class:`~underact.core.outcomes.Outcome`), ``success``, ``max_force``
    [k1/l] and ``friction_demand`` [-]; the objects' labels, kinds and
    parameters as coordinates, and the hand, scenario, mechanics, contact law
    and package version in the attributes.
    """
    shapes = [as_shape(o) for o in objects]
    if not shapes:
        raise InvalidParameterError("objects", objects, "at least one object")
    x = _offsets(x_c)
    runs = [grasps(hand, s, x, scenario, travel=travel, contact_law=contact_law) for s in shapes]
    outcome = np.stack([r.outcome for r in runs])
    ds = xr.Dataset(
        {"outcome": (("object", "x_c"), outcome),
         "success": (("object", "x_c"), outcome == Outcome.SUCCESS),
         "max_force": (("object", "x_c"), np.stack([r.max_force for r in runs]),
                       {"units": "k1/l", "long_name": "maximum unbalanced force"}),
         "friction_demand": (("object", "x_c"), np.stack([r.friction_demand for r in runs]),
                             dict(FRICTION_DEMAND_ATTRS))},
        coords={"object": [s.label for s in shapes], "x_c": ("x_c", x, {"units": "l"}),
                "shape_kind": ("object", [int(s.kind) for s in shapes]),
                "shape_params": ("object", [json.dumps(s.params.tolist()) for s in shapes])},
        attrs={"scenario": scenario, "travel": travel, "mechanics": "contacts",
               "contact_law": contact_law,
               "underact_version": __version__, "citation": paper.CITATION,
               "outcome_codes": json.dumps({o.name.lower(): int(o) for o in Outcome}),
               **hand_attrs(hand)})
    return ds


@dataclass(frozen=True)
class HandGrasp:
    """One grasp of any hand: its outcome, force and path.

    ``rows`` are the engine's accepted states in the hand frame (columns
    :func:`~underact.core.engine.trace_columns`; finger 1 is the hand's finger
    1, whatever frame the engine followed the grasp in); ``events`` are
    ``(progress [k1], name)``.
    """

    hand: Hand
    shape: Shape
    offset: float
    scenario: str
    outcome: Outcome
    max_force: float
    contact_height: float
    first_finger: int
    final_contacts: tuple[tuple[int, int], ...]  #: (finger, link), 1-based
    columns: tuple[str, ...]
    rows: Array
    events: tuple[tuple[float, str], ...]
    contact_law: str = CONTACT_LAWS[0]
    friction_demand: float = float("nan")  #: largest ``|F_T|/F_N`` up to the end [-]

    @property
    def success(self) -> bool:
        return self.outcome == Outcome.SUCCESS

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready record of the grasp, with its parameters and the package version."""
        return {"underact_version": __version__, "scenario": self.scenario,
                "object": self.shape.label, "shape_kind": int(self.shape.kind),
                "shape_params": self.shape.params.tolist(), "offset": self.offset,
                "hand": hand_attrs(self.hand), "outcome": self.outcome.name.lower(),
                "max_unbalanced_force": None if np.isnan(self.max_force) else self.max_force,
                "contact_law": self.contact_law,
                "friction_demand": None if np.isnan(self.friction_demand) else self.friction_demand,
                "contact_height": None if not np.isfinite(self.contact_height) else self.contact_height,
                "first_finger": self.first_finger + 1,
                "final_contacts": [list(c) for c in self.final_contacts],
                "events": [[p, name] for p, name in self.events],
                "trace": {"columns": list(self.columns), "rows": self.rows.tolist()}}

    def plot(self, **kwargs: Any) -> Any:
        """Draw the grasp and its force history (see :func:`underact.figures.hand.plot_hand_grasp`)."""
        from .figures.hand import plot_hand_grasp

        return plot_hand_grasp(self, **kwargs)


def _mask_links(mask: int, n: int) -> tuple[tuple[int, int], ...]:
    return tuple((b // n + 1, b % n + 1) for b in range(2 * n) if mask >> b & 1)


def _unmirror(rows: Array, n: int) -> Array:
    """Rows of a grasp followed in the mirror frame, back in the hand's own numbering."""
    cols = trace_columns(n)
    idx = {c: k for k, c in enumerate(cols)}
    out = rows.copy()
    for i in range(1, n + 1):
        a, b = i, n + i
        out[:, idx[f"q{a}"]], out[:, idx[f"q{b}"]] = rows[:, idx[f"q{b}"]], rows[:, idx[f"q{a}"]]
        out[:, idx[f"f{a}x"]], out[:, idx[f"f{b}x"]] = -rows[:, idx[f"f{b}x"]], -rows[:, idx[f"f{a}x"]]
        out[:, idx[f"f{a}y"]], out[:, idx[f"f{b}y"]] = rows[:, idx[f"f{b}y"]], rows[:, idx[f"f{a}y"]]
        for c in ("fn", "ft"):  # each finger's own frame: swapped, not negated
            out[:, idx[f"{c}{a}"]], out[:, idx[f"{c}{b}"]] = rows[:, idx[f"{c}{b}"]], rows[:, idx[f"{c}{a}"]]
    out[:, idx["tau1"]], out[:, idx[f"tau{n + 1}"]] = rows[:, idx[f"tau{n + 1}"]], rows[:, idx["tau1"]]
    out[:, idx["fx"]] = -rows[:, idx["fx"]]
    return out


def offset_range(hand: Hand, shape: Shape) -> tuple[float, float]:
    """Offsets ``x_c`` [l] (open interval) at which ``shape`` touches ``hand`` on its approach.

    The object comes down onto the hand at rest, so it touches the hand when
    their extents in ``x`` overlap: the hand spans from finger 2's outermost
    point to finger 1's (the palm between), the object its support in ``-x``
    and ``+x`` about its reference point. For the paper's hand and a circle
    this is :meth:`underact.design.GraspObject.check_fits`' ``|x_c| < reach + r``.
    """
    half = 0.5 * hand.palm_width
    right = half + float(hand.fingers[0].joints_at_rest()[:, 0].max())
    left = -(half + float(hand.fingers[1].joints_at_rest()[:, 0].max()))
    params = shape.params
    return (left - float(shapes.support(shape.kind, params, 1.0, 0.0)),
            right + float(shapes.support(shape.kind, params, -1.0, 0.0)))


def check_touches(hand: Hand, shape: Shape, offset: float, name: str = "offset") -> None:
    """Refuse an offset at which ``shape`` misses ``hand`` (:func:`offset_range`), as
    :func:`underact.simulate.simulate` refuses it for the paper's hand."""
    lo, hi = offset_range(hand, shape)
    if not lo < offset < hi:
        raise InvalidParameterError(
            name, offset, f"within ({lo:.4g}, {hi:.4g}) l for the {shape.label} "
            "(otherwise the object misses the hand)")


def grasp(hand: Hand | None = None, shape: Shape | float = 0.5, offset: float = 0.0,
          scenario: str = "1", *, travel: float = 0.0,
          contact_law: str = CONTACT_LAWS[0]) -> HandGrasp:
    """Follow one grasp of any hand on any object and keep its path.

    ``offset`` is the reference point's ``x_c`` [l]; the result records where
    the object first touched (``contact_height``), which finger, every event
    and the contacts at the end.

    A single grasp must touch the hand: an offset at which the object misses
    it (:func:`offset_range`) raises :class:`InvalidParameterError`, as in
    :func:`underact.simulate.simulate`; neither returns a ``miss``. The
    batches (:func:`grasps`, :func:`object_sweep`) take any offset and give
    such grasps the outcome ``miss`` (with ``max_force`` NaN), which is how a
    range of offsets ends.
    """
    hand = Hand() if hand is None else hand
    travel = _scenario(scenario, travel)
    shape = as_shape(shape)
    x = float(_offsets(offset)[0])
    check_touches(hand, shape, x)
    h, base, rho = hand.core_arrays()
    t = core_hand.hand_trace(scenario, h, base, rho, shape.kind, shape.params, x,
                             travel=travel, contact_law=contact_law, **hand.engine_options())
    n = hand.links
    rows = _unmirror(t.rows, n) if t.mirrored else t.rows
    events = []
    for code, f, j, _phase, p in t.events:
        name = EVENT_NAMES[int(code)]
        if f >= 0:
            finger = int(f) if not t.mirrored else 1 - int(f)
            name += f" (finger {finger + 1}" + (f", link {int(j) + 1})" if j >= 0 else ")")
        events.append((float(p), name))
    return HandGrasp(hand, shape, x, scenario, Outcome(t.outcome), t.max_force, t.y_c,
                     t.first_finger, _mask_links(t.final_contacts, n), trace_columns(n), rows,
                     tuple(events), contact_law, t.friction_demand)


__all__ = ["HandGrasp", "check_touches", "grasp", "grasps", "hand_attrs", "object_sweep",
           "offset_range"]
