"""What the explorer computes, without any web framework: one grasp, its story, the force map.

Controls are validated exactly as the command line does
(:class:`~underact.design.HandDesign`, :class:`~underact.design.GraspObject`,
:func:`underact.core.options.check_option`), so a bad value raises
:class:`~underact.errors.InvalidParameterError` naming the parameter and its
allowed range.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..core import batch
from ..core.options import DEFAULT_MECHANICS, SCENARIOS, check_option
from ..core.outcomes import Outcome
from ..design import GraspObject, HandDesign
from ..parameters import dollar_howe_2011 as paper
from ..simulate import GraspResult, simulate

#: Grid of the force map: every second paper torque ratio, and x_c/l in steps of 0.02.
MAP_TORQUE_RATIOS = paper.TORQUE_RATIOS[::2]
MAP_OFFSETS = paper.offsets(0.02)
#: Samples of a grasp's trace drawn by the progress slider.
TRACE_SAMPLES = 120


@dataclass(frozen=True)
class Controls:
    """The explorer's inputs, in the paper's units (as the ``underact grasp`` flags).

    ``radius``, ``offset``, ``travel`` [l]; ``rest_angles`` [deg];
    ``torque_ratio``, ``stiffness_ratio``, ``friction`` [-]; ``scenario`` one of
    :data:`~underact.core.options.SCENARIOS`; ``mechanics`` one of
    :data:`~underact.core.options.MECHANICS`. Values are not checked here but
    by :meth:`design`.
    """

    radius: Any = 0.5
    offset: Any = 0.2
    torque_ratio: Any = 1.0
    rest_angles: tuple[Any, Any] = paper.REST_ANGLES_DEG
    stiffness_ratio: Any = paper.STIFFNESS_RATIO
    friction: Any = paper.FRICTION
    scenario: str = SCENARIOS[0]
    travel: Any = 0.0
    mechanics: str = DEFAULT_MECHANICS

    def design(self) -> tuple[HandDesign, GraspObject]:
        """The validated hand and object (raises InvalidParameterError)."""
        check_option("scenario", self.scenario)
        check_option("mechanics", self.mechanics)
        hand = HandDesign(rest_angles=tuple(self.rest_angles), torque_ratio=self.torque_ratio,
                          stiffness_ratio=self.stiffness_ratio, friction=self.friction)
        obj = GraspObject(self.radius, self.offset)
        obj.check_fits(hand)
        return hand, obj

    def with_values(self, **changes: Any) -> Controls:
        """A copy with some controls changed."""
        return replace(self, **changes)


def run_grasp(controls: Controls) -> GraspResult:
    """Simulate the grasp of ``controls`` (raises InvalidParameterError)."""
    hand, obj = controls.design()
    travel = controls.travel if controls.scenario == "1a" else 0.0
    return simulate(hand, obj, scenario=controls.scenario, travel=travel, samples=TRACE_SAMPLES,
                    mechanics=controls.mechanics)


@dataclass(frozen=True)
class ForceMap:
    """Outcome and maximum unbalanced force over (x_c, torque ratio) for one object size.

    ``outcome`` and ``max_force`` [k1/l] have shape ``(x_c, torque_ratio)``;
    ``max_force`` is NaN where the grasp never reaches its final state.
    """

    torque_ratio: np.ndarray
    offset: np.ndarray
    outcome: np.ndarray
    max_force: np.ndarray
    force_limit: float

    def nearest(self, torque_ratio: float, offset: float) -> tuple[float, float]:
        """The grid point (torque ratio, x_c/l) nearest to a point of the map."""
        i = int(np.argmin(np.abs(self.torque_ratio - torque_ratio)))
        j = int(np.argmin(np.abs(self.offset - offset)))
        return float(self.torque_ratio[i]), float(self.offset[j])


@functools.lru_cache(maxsize=64)
def _force_map(scenario: str, radius: float, rest_angles: tuple[float, float], stiffness_ratio: float,
               friction: float, travel: float, mechanics: str) -> ForceMap:
    hand = HandDesign(rest_angles=rest_angles, stiffness_ratio=stiffness_ratio, friction=friction)
    xc, tr = np.meshgrid(MAP_OFFSETS, MAP_TORQUE_RATIOS, indexing="ij")
    res = batch.grasp_batch(scenario, radius, xc, tr, mechanics=mechanics, travel=travel,
                            **hand.core_parameters())
    return ForceMap(MAP_TORQUE_RATIOS, MAP_OFFSETS, res.outcome, res.max_force, hand.force_limit)


def force_map(controls: Controls) -> ForceMap:
    """The Fig. 9-style force map of the object size and hand of ``controls`` (cached).

    Computed with :func:`underact.core.batch.grasp_batch` on the coarse grid
    :data:`MAP_TORQUE_RATIOS` x :data:`MAP_OFFSETS`; the torque ratio and the
    offset of ``controls`` do not enter it.
    """
    hand, obj = controls.design()
    travel = float(controls.travel) if controls.scenario == "1a" else 0.0
    return _force_map(controls.scenario, obj.radius, hand.rest_angles, hand.stiffness_ratio,
                      hand.friction, travel, controls.mechanics)


#: Why each outcome ends the grasp as it does (Section 2.1, docs/model.md).
_WHY = {
    Outcome.SUCCESS: "the contacts envelop the object and the unbalanced force stays within the limit",
    Outcome.FORCE_LIMIT: "the contacts envelop the object, but on the way the unbalanced force "
                         "exceeds the limit: the object would be pushed out of the hand",
    Outcome.TIP_CONTACT: "the tip of finger 2's distal link (link 4) touches the object before its "
                         "proximal link (link 3) does, and pushes the object away",
    Outcome.SIDE_CONTACT: "finger 2's distal link (link 4) touches the object along its length before "
                          "its proximal link (link 3) does",
    Outcome.FOLD: "finger 2's distal joint folds fully closed onto link 3 before touching the object",
    Outcome.NO_ENVELOPE: "the final contacts do not surround more than half of the object, so it "
                         "is not held",
    Outcome.DISTAL_FIRST_CONTACT: "the object first touches the hand on a distal link, a knuckle or "
                                  "a fingertip, not on a proximal link",
    Outcome.MISS: "the object passes beside the hand without touching it",
    Outcome.BASE_CONTACT: "the forward travel pushes a proximal link back to the palm or the object "
                          "onto the base joint",
    Outcome.LIFTOFF: "a proximal link would have to pull on the object (negative normal force) "
                     "while its finger has both links on it: the link lifts off",
    Outcome.NOT_CONVERGED: "the two-link contact equations did not converge",
}


def _peak(result: GraspResult) -> str:
    """Where the unbalanced force peaks and which link pushes hardest there."""
    t = result.trace
    i = int(np.argmax(t.force_magnitude))
    link = int(np.argmax(t.normal[i])) + 1
    return (f"F_Ru l/k1 peaks at {t.force_magnitude[i]:.4g} for τ/k1 = {t.progress[i]:.3f}, where "
            f"link {link} pushes hardest (F_N = {t.normal[i, link - 1]:.3g} k1/l)")


def describe(result: GraspResult) -> str:
    """The outcome of a grasp in words: success or failure, which contact decided it, and why."""
    o = result.outcome
    head = "Success" if result.success else f"Failure ({o.name.lower().replace('_', ' ')})"
    words = f"{head}: {_WHY[o]}."
    if o in (Outcome.TIP_CONTACT, Outcome.SIDE_CONTACT, Outcome.FOLD) and result.events:
        words += f" It happens at τ/k1 = {result.events[-1].progress:.3f}."
    if o == Outcome.DISTAL_FIRST_CONTACT:
        words += f" First contact: {result.first_contact}."
    if result.max_force is not None and math.isfinite(result.max_force):
        words += (f" Max F_Ru l/k1 = {result.max_force:.4g} (limit {result.hand.force_limit:g}); "
                  f"{_peak(result)}.")
    return words
