"""Size a hand's hardware: springs, pulleys, tendon tension and actuator torque.

The model is non-dimensional (lengths in the link length ``l``, torques in the
stiffness unit ``k1``, forces in ``k1/l``, Section 2.1), so a design fixes
every ratio and leaves two scales: ``l`` (the designer's choice) and ``k1``.
:func:`spec_sheet` picks ``k1`` from a force budget and turns the rest of the
design into metres, newtons and newton-metres, with the conversions of
:class:`underact.units.HandHardware`. The result is a :class:`SpecSheet`
(``to_markdown()`` for a hardware engineer, ``to_dict()``/``write()`` for the
record).

*The sizing rule.* For each object the hand's grasps are computed over offsets ``x_c`` every
:data:`OFFSET_STEP` (0.01 l) across the whole hand. The object's *successful
run* is the contiguous run of enveloped grasps (outcome ``success`` or
``force_limit``, the package's ``envelope`` range rule) that contains the
centre ``x_c = 0``, in both directions (an asymmetric hand is not mirror
symmetric). The hand's own non-dimensional ``force_limit`` is not used: the
physical budget replaces it. Over the run the model gives the maximum
unbalanced force ``F_Ru l/k1`` [k1/l] of each grasp; the object with the
largest such force is the one that drives the sizing, and
``k1 = F_budget l / max F_Ru l/k1`` is the stiffest spring unit for which no grasp of any object anywhere in its
run pushes the object with more than ``F_budget`` newtons (forces scale as
``k1/l``; a stiffer hand would exceed the budget at the worst offset, a softer
one grips more weakly than it may). Every joint then has ``k_j = s_j k1``
(``s_j`` the design's stiffness in ``k1``; ``k2 = k_r k1`` for the paper's hand).
A budget is typically the force that slides the object on its support,
``mu m g`` (:func:`underact.units.sliding_force`).

*Pulleys.* One tendon of tension ``T`` over a pulley of radius ``r_j`` gives
joint ``j`` the torque ``T r_j`` (Fig. 2), so ``r_j = tau_r,j r1`` with the
model's ``tau_r,j = (tau_r/k_r)_j k_j/k_0`` (:func:`underact.units.tendon_ratios`);
all proximal joints share ``r1``, because the model drives both proximal
joints with the same torque. The default ``r1`` makes the largest pulley of
the hand ``0.15 l`` in radius, ``r1 = 0.15 l / max(1, max tau_r)``: a pulley
of diameter ``0.3 l`` fits across a finger link about a third as wide as it
is long, and the largest pulley that fits keeps the tendon tension
``T = tau / r1`` lowest.

*Tendon and actuator.* At the end of a grasp (envelopment) the actuator's proximal torque is the
engine's ``end_progress`` ``tau_end`` [k1]; the largest over every object's
run sets the tendon tension ``T = tau_end k1 / r1`` [N] and the actuator
torque ``T r_s`` [N m] on a spool of radius ``r_s`` (default ``r1``, for which
the actuator torque is the proximal joint torque ``tau_end k1``).

Not included: tendon friction and stretch, gravity and the links' inertia,
the tendon's excursion; the model is quasi-static (Section 2.1).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import __version__
from .core import shapes as core_shapes
from .core.options import check_option
from .core.outcomes import Outcome, is_enveloped
from .design import Hand, HandDesign
from .errors import InvalidParameterError
from .hands import grasps, hand_attrs
from .io import write_json, write_text
from .objects import Shape, as_shape
from .parameters import dollar_howe_2011 as paper
from .units import HandHardware, pulley_radii_of, tendon_ratios
from .validation import LIMITS, check

#: Step of the offsets ``x_c`` over which the successful run is found [l].
OFFSET_STEP = 0.01
#: Radius of the hand's largest pulley with the default ``r1`` [l].
LARGEST_PULLEY = 0.15

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ObjectRun:
    """One object's successful run and the model's forces and torques over it.

    Offsets ``x_c`` [l] of the object's reference point from the hand's
    centre; forces [k1/l]; torques [k1].
    """

    label: str
    kind: int
    params: tuple[float, ...]
    run: tuple[float, float]  #: first and last offset of the enveloped run around x_c = 0 [l]
    points: int  #: grid offsets in the run
    max_force: float  #: largest F_Ru l/k1 over the run [k1/l]
    max_force_offset: float  #: where it occurs [l]
    end_torque: float  #: largest actuator torque at the end of a grasp over the run [k1]
    end_torque_offset: float  #: where it occurs [l]
    centre_force: float  #: F_Ru l/k1 at x_c = 0 [k1/l]
    centre_end_torque: float  #: actuator torque at the end at x_c = 0 [k1]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields, units in the keys."""
        return {"object": self.label, "shape_kind": self.kind, "shape_params": list(self.params),
                "run_l": list(self.run), "run_points": self.points,
                "max_force_k1_per_l": self.max_force, "max_force_offset_l": self.max_force_offset,
                "end_torque_k1": self.end_torque, "end_torque_offset_l": self.end_torque_offset,
                "centre_force_k1_per_l": self.centre_force,
                "centre_end_torque_k1": self.centre_end_torque}


def offsets(hand: Hand, shape: Shape, step: float = OFFSET_STEP) -> Array:
    """Offsets ``x_c`` [l] every ``step`` across the hand, symmetric about and including 0.

    They reach past the hand's reach plus the object's extent in ``x`` (where
    every grasp is a miss), within the offset limit ``|x_c| < 4`` l.
    """
    params = np.asarray(shape.params, dtype=float)
    extent = max(core_shapes.support(int(shape.kind), params, 1.0, 0.0),
                 core_shapes.support(int(shape.kind), params, -1.0, 0.0))
    n = min(math.ceil((hand.reach + extent) / step) + 1,
            math.floor((LIMITS["object_offset"].high - 1e-9) / step))
    return np.round(np.arange(-n, n + 1) * step, 10)


def object_run(hand: Hand, shape: Shape | float, scenario: str = "1",
               step: float = OFFSET_STEP) -> ObjectRun:
    """The successful run of ``shape`` around the centre and the model's worst force and torque on it.

    Raises :class:`InvalidParameterError` (``objects``) if the hand does not
    envelop the object at the centre: there is no run to size for.
    """
    shape = as_shape(shape)
    x = offsets(hand, shape, step)
    batch = grasps(hand, shape, x, scenario)
    ok = is_enveloped(batch.outcome)
    centre = int(np.flatnonzero(x == 0.0)[0])
    if not ok[centre]:
        outcome = Outcome(int(batch.outcome[centre])).name.lower()
        raise InvalidParameterError(
            "objects", shape.label, f"objects the hand envelops at the centre x_c = 0 (this one ends in "
            f"{outcome} there: no successful run to size the hand for)")
    lo = centre
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    hi = centre
    while hi < x.size - 1 and ok[hi + 1]:
        hi += 1
    force = batch.max_force[lo:hi + 1]
    torque = batch.end_progress[lo:hi + 1]
    i, j = int(np.argmax(force)), int(np.argmax(torque))
    return ObjectRun(label=shape.label, kind=int(shape.kind),
                     params=tuple(float(p) for p in shape.params),
                     run=(float(x[lo]), float(x[hi])), points=hi - lo + 1,
                     max_force=float(force[i]), max_force_offset=float(x[lo + i]),
                     end_torque=float(torque[j]), end_torque_offset=float(x[lo + j]),
                     centre_force=float(batch.max_force[centre]),
                     centre_end_torque=float(batch.end_progress[centre]))


def default_pulley_radius(hand: Hand, link_length: float) -> float:
    """Default proximal pulley radius ``r1 = 0.15 l / max(1, max tau_r)`` [m]: the largest pulley 0.15 l."""
    return LARGEST_PULLEY * link_length / max(1.0, float(tendon_ratios(hand).max()))


@dataclass(frozen=True)
class Quantity:
    """One row of the spec sheet: a value [SI unit] and where it comes from."""

    name: str
    symbol: str
    value: Any  #: a number or per-finger lists of numbers
    unit: str
    equation: str

    def to_dict(self) -> dict[str, Any]:
        return {"symbol": self.symbol, "value": self.value, "unit": self.unit,
                "equation": self.equation}


@dataclass(frozen=True)
class SpecSheet:
    """The hardware of a design: every quantity in SI units with its equation (:func:`spec_sheet`).

    Parameters
    ----------
    hand : the design.
    scenario : the grasp scenario the runs were computed in.
    link_length : the unit ``l`` [m].
    force_budget : largest unbalanced force allowed on the object [N].
    objects : each object's run (:func:`object_run`), in the order given.
    proximal_pulley_radius : ``r1`` [m].
    spool_radius : the actuator's spool ``r_s`` [m].
    offset_step : step of the offsets of the runs [l].
    version : the package version that computed it.

    Notes
    -----
    The stiffness unit follows from the rule of :mod:`underact.hardware`:
    ``k1 = force_budget * link_length / worst_force``.
    """

    hand: Hand
    scenario: str
    link_length: float
    force_budget: float
    objects: tuple[ObjectRun, ...]
    proximal_pulley_radius: float
    spool_radius: float
    offset_step: float = OFFSET_STEP
    version: str = field(default=__version__)

    def __post_init__(self) -> None:
        if not self.objects:
            raise InvalidParameterError("objects", self.objects, "at least one object")
        worst = self.worst_force
        if not (math.isfinite(worst) and worst > 0.0):
            raise InvalidParameterError(
                "objects", [o.label for o in self.objects],
                "objects on which the model predicts an unbalanced force over their runs "
                f"(here at most {worst:g} k1/l: the budget does not bound k1)")
        k1 = self.force_budget * self.link_length / worst
        lim = LIMITS["proximal_stiffness"]
        if not lim.ok(np.asarray(k1)):
            raise InvalidParameterError(
                "force_budget", self.force_budget,
                f"a budget for which k1 = F_budget l / {worst:.4g} lies in {lim.interval} N m/rad "
                f"(here k1 = {k1:.3g} N m/rad)")

    # ---------------------------------------------------------------- sizing

    @property
    def driving(self) -> int:
        """Index of the object whose worst force drives ``k1`` (the first on a tie)."""
        return int(np.argmax([o.max_force for o in self.objects]))

    @property
    def worst_force(self) -> float:
        """Largest ``F_Ru l/k1`` over every object's run [k1/l]."""
        return max(o.max_force for o in self.objects)

    @property
    def proximal_stiffness(self) -> float:
        """The stiffness unit ``k1 = F_budget l / max F_Ru l/k1`` [N m/rad]."""
        return self.force_budget * self.link_length / self.worst_force

    @property
    def hardware(self) -> HandHardware:
        """The :class:`~underact.units.HandHardware` of the sized hand (its unit conversions)."""
        return HandHardware.of_hand(self.hand, self.link_length, self.proximal_stiffness)

    @property
    def force_unit(self) -> float:
        """One force unit ``k1/l`` [N]."""
        return self.hardware.force_unit

    @property
    def joint_stiffnesses(self) -> Array:
        """(2, n) joint stiffnesses ``k_j = s_j k1`` [N m/rad], per finger."""
        return np.array([f.stiffnesses for f in self.hand.fingers]) * self.proximal_stiffness

    @property
    def link_lengths(self) -> Array:
        """(2, n) link lengths [m], per finger."""
        return np.array([f.link_lengths for f in self.hand.fingers]) * self.link_length

    @property
    def palm_width(self) -> float:
        """Distance between the base joints [m]."""
        return self.hardware.to_metres(self.hand.palm_width)

    @property
    def tendon_ratios(self) -> Array:
        """(2, n) torque per unit actuator torque of every joint, ``tau_r,j`` [-]."""
        return tendon_ratios(self.hand)

    @property
    def pulley_radii(self) -> Array:
        """(2, n) pulley radii ``r_j = tau_r,j r1`` [m]."""
        return pulley_radii_of(self.hand, self.proximal_pulley_radius)

    @property
    def end_object(self) -> int:
        """Index of the object whose grasps end at the largest actuator torque."""
        return int(np.argmax([o.end_torque for o in self.objects]))

    @property
    def end_torque(self) -> float:
        """Largest actuator (proximal) torque at the end of a grasp, over every run [k1]."""
        return self.objects[self.end_object].end_torque

    @property
    def proximal_torque(self) -> float:
        """That torque at each proximal joint [N m]: ``tau_end k1``."""
        return self.end_torque * self.proximal_stiffness

    @property
    def tendon_tension(self) -> float:
        """Tendon tension at the end of the grasp [N]: ``T = tau_end k1 / r1``."""
        return self.proximal_torque / self.proximal_pulley_radius

    @property
    def actuator_torque(self) -> float:
        """Actuator torque on the spool [N m]: ``T r_s``."""
        return self.tendon_tension * self.spool_radius

    def max_force_newtons(self, index: int | None = None) -> float:
        """Largest unbalanced force on object ``index`` (default: the driving one) [N]."""
        run = self.objects[self.driving if index is None else index]
        return self.hardware.to_newtons(run.max_force)

    # ---------------------------------------------------------------- output

    def quantities(self) -> list[Quantity]:
        """Every sized quantity, SI units, with the equation it comes from."""
        hand = self.hand
        drive = self.objects[self.driving]
        ends = self.objects[self.end_object]

        def per_finger(a: Array) -> list[list[float]]:
            return [[float(v) for v in row] for row in a]

        return [
            Quantity("force_unit", "k1/l", self.force_unit, "N",
                     "one model force unit: k1 / l (Section 2.1)"),
            Quantity("proximal_stiffness", "k1", self.proximal_stiffness, "N m/rad",
                     f"F_budget l / max F_Ru l/k1 = {self.force_budget:.4g} N x {self.link_length:.4g} m"
                     f" / {self.worst_force:.4g} ({drive.label} at x_c = {drive.max_force_offset:g} l)"),
            Quantity("joint_stiffnesses", "k_j", per_finger(self.joint_stiffnesses), "N m/rad",
                     "s_j k1, s_j the design's stiffness of joint j [k1] (k2 = k_r k1)"),
            Quantity("link_lengths", "L_j", per_finger(self.link_lengths), "m",
                     "(L_j/l) l, the design's link lengths times l"),
            Quantity("palm_width", "w", self.palm_width, "m", "(w/l) l"),
            Quantity("tendon_ratios", "tau_r,j", per_finger(self.tendon_ratios), "",
                     "1 at the proximal joint, (tau_r/k_r)_j k_j/k_proximal at distal joint j (Section 2.3)"),
            Quantity("pulley_radii", "r_j", per_finger(self.pulley_radii), "m",
                     "tau_r,j r1: tension T gives joint j the torque T r_j (Fig. 2)"),
            Quantity("proximal_pulley_radius", "r1", self.proximal_pulley_radius, "m",
                     "given" if not self._default_r1 else
                     f"{LARGEST_PULLEY:g} l / max(1, max tau_r): the largest pulley {LARGEST_PULLEY:g} l"),
            Quantity("spool_radius", "r_s", self.spool_radius, "m",
                     "r1 (the default)" if self.spool_radius == self.proximal_pulley_radius else "given"),
            Quantity("end_torque", "tau_end", self.end_torque, "k1",
                     f"largest actuator torque at envelopment over the runs (engine end_progress; "
                     f"{ends.label} at x_c = {ends.end_torque_offset:g} l)"),
            Quantity("proximal_torque", "tau_end k1", self.proximal_torque, "N m",
                     "tau_end k1, at each proximal joint"),
            Quantity("tendon_tension", "T", self.tendon_tension, "N", "tau_end k1 / r1"),
            Quantity("actuator_torque", "M", self.actuator_torque, "N m", "T r_s"),
            Quantity("max_unbalanced_force", "F_Ru", self.max_force_newtons(), "N",
                     f"(F_Ru l/k1) k1/l = {self.worst_force:.4g} x {self.force_unit:.4g} N "
                     "(= the budget, by the choice of k1)"),
            Quantity("skin_stiffness", "k_s", self.hardware.skin_stiffness, "N/m",
                     f"(k_s l^2/k1) k1 / l^2 = {hand.skin_stiffness:g} k1/l^2"),
            Quantity("design_force_limit", "F_budget l/k1", self.worst_force, "k1/l",
                     "the budget in model units: the design's force_limit that reproduces it"),
        ]

    @property
    def _default_r1(self) -> bool:
        return self.proximal_pulley_radius == default_pulley_radius(self.hand, self.link_length)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record: parameters, rule, every quantity (SI), the objects' runs, version."""
        attrs = hand_attrs(self.hand)
        attrs["fingers"] = json.loads(attrs["fingers"])
        return {
            "underact_version": self.version,
            "citation": paper.CITATION,
            "parameters": {
                "hand": attrs, "scenario": self.scenario, "link_length_m": self.link_length,
                "force_budget_N": self.force_budget,
                "objects": [{"object": o.label, "shape_kind": o.kind, "shape_params": list(o.params)}
                            for o in self.objects],
                "proximal_pulley_radius_m": self.proximal_pulley_radius,
                "spool_radius_m": self.spool_radius, "offset_step_l": self.offset_step,
            },
            "rule": "k1 = F_budget l / max F_Ru l/k1 over every object's enveloped run around "
                    "x_c = 0; k_j = s_j k1; r_j = tau_r,j r1; T = tau_end k1 / r1; M = T r_s",
            "driving_object": self.objects[self.driving].label,
            "quantities": {q.name: q.to_dict() for q in self.quantities()},
            "objects": [o.to_dict() | {"max_force_N": self.max_force_newtons(i),
                                       "end_tension_N": o.end_torque * self.proximal_stiffness
                                       / self.proximal_pulley_radius}
                        for i, o in enumerate(self.objects)],
        }

    def to_markdown(self) -> str:
        """The spec sheet as Markdown tables: inputs, every sized quantity, the objects."""
        l_mm = 1000.0 * self.link_length
        lines = [
            "# Hand hardware spec sheet", "",
            f"underact {self.version}; the grasp model of {paper.CITATION}", "",
            f"Scenario {self.scenario}; {self.hand.links}-link fingers. Lengths in mm, "
            "stiffnesses in N m/rad, forces in N, torques in N m; model units: l, k1, k1/l.", "",
            "## Inputs", "",
            "| input | value |", "|---|---|",
            f"| link length l | {l_mm:.4g} mm |",
            f"| force budget F_budget | {self.force_budget:.4g} N |",
            f"| objects | {', '.join(o.label for o in self.objects)} (lengths in l) |",
            f"| sizing object (largest worst force) | {self.objects[self.driving].label} |",
            "", "## Sized hardware", "",
            "| quantity | symbol | value | unit | from |", "|---|---|---|---|---|",
        ]
        joints = []
        for q in self.quantities():
            if isinstance(q.value, list):
                joints.append(q)
                continue
            scale, unit = (1000.0, "mm") if q.unit == "m" else (1.0, q.unit or "-")
            lines.append(f"| {q.name.replace('_', ' ')} | {q.symbol} | {scale * q.value:.4g} | "
                         f"{unit} | {q.equation} |")
        heads = [f"{q.name.replace('_', ' ')} {q.symbol} [{'mm' if q.unit == 'm' else q.unit or '-'}]"
                 for q in joints]
        lines += ["", "## Joints (finger f, joint j: j = 1 proximal)", "",
                  "| finger | joint | " + " | ".join(heads) + " |",
                  "|---|---|" + "---|" * len(joints)]
        for f in range(2):
            for j in range(self.hand.links):
                cells = [f"{(1000.0 if q.unit == 'm' else 1.0) * q.value[f][j]:.4g}" for q in joints]
                lines.append(f"| {f + 1} | {j + 1} | " + " | ".join(cells) + " |")
        lines += [""] + [f"* {q.symbol}: {q.equation}" for q in joints]
        lines += ["", "## Objects (offsets x_c in mm, model forces in k1/l, torques in k1)", "",
                  "| object | successful run x_c | worst F_Ru l/k1 | at x_c | F_Ru | end torque | at x_c |",
                  "|---|---|---|---|---|---|---|"]
        for i, o in enumerate(self.objects):
            mark = " (sizes k1)" if i == self.driving else ""
            lines.append(
                f"| {o.label}{mark} | {l_mm * o.run[0]:.4g} to {l_mm * o.run[1]:.4g} mm | "
                f"{o.max_force:.4g} | {l_mm * o.max_force_offset:.4g} mm | "
                f"{self.max_force_newtons(i):.4g} N | {o.end_torque:.4g} | {l_mm * o.end_torque_offset:.4g} mm |")
        lines += [
            "", "## Rule", "",
            "k1 is the stiffest spring unit for which no grasp in any object's successful run "
            "(the enveloped grasps around x_c = 0, every "
            f"{self.offset_step:g} l) pushes the object with more than F_budget: "
            "k1 = F_budget l / max F_Ru l/k1. One tendon drives every joint: r_j = tau_r,j r1, "
            "so the proximal joints share r1. The tension is that at envelopment, T = tau_end k1 / r1. "
            "Quasi-static model (Section 2.1): tendon friction and stretch, gravity and inertia "
            "are not included.", ""]
        return "\n".join(lines)

    def write(self, folder: str | Path) -> list[Path]:
        """Write ``spec.md`` and ``spec.json`` into ``folder`` (created if needed), atomically."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        return [write_text(self.to_markdown(), folder / "spec.md"),
                write_json(self.to_dict(), folder / "spec.json")]


def spec_sheet(hand: Hand, objects: Sequence[Shape | float], *, link_length: float,
               force_budget: float, scenario: str = "1",
               proximal_pulley_radius: float | None = None,
               spool_radius: float | None = None) -> SpecSheet:
    """Size the springs, pulleys, tendon and actuator of ``hand`` (:mod:`underact.hardware`).

    Parameters
    ----------
    hand : any :class:`~underact.design.Hand` (a :class:`~underact.design.HandDesign`
        is converted with :meth:`Hand.from_design`).
    objects : shapes or radii [l] the hand must hold (e.g. the heaviest and the
        largest); the one with the largest worst unbalanced force over its
        successful run sizes ``k1`` (:attr:`SpecSheet.driving`), the one whose
        grasps end at the largest actuator torque sizes the tendon.
    link_length : the unit ``l`` [m], in [1e-4, 10].
    force_budget : the largest unbalanced force allowed on the object [N], in
        [1e-6, 1e5], e.g. ``mu m g`` (:func:`underact.units.sliding_force`).
    scenario : grasp scenario (Section 2.2): "1", "1a" (no travel), "2", "2b".
    proximal_pulley_radius : ``r1`` [m], in [1e-6, 10] with the largest pulley
        ``max(1, tau_r) r1`` at most ``l``; default :func:`default_pulley_radius`.
    spool_radius : the actuator's spool ``r_s`` [m], in [1e-6, 10]; default ``r1``.

    Returns
    -------
    SpecSheet
    """
    if isinstance(hand, HandDesign):
        hand = Hand.from_design(hand)
    if not isinstance(hand, Hand):
        raise InvalidParameterError("hand", hand, "a Hand or a HandDesign")
    check_option("scenario", scenario)
    length = check("link_length", link_length)
    budget = check("force_budget", force_budget)
    if isinstance(objects, (str, bytes)) or not isinstance(objects, Sequence) or not objects:
        raise InvalidParameterError("objects", objects, "a non-empty sequence of shapes or radii [l]")
    shapes = [as_shape(o) for o in objects]
    if proximal_pulley_radius is None:
        r1 = default_pulley_radius(hand, length)
    else:
        r1 = check("proximal_pulley_radius", proximal_pulley_radius)
        largest = max(1.0, float(tendon_ratios(hand).max()))
        if largest * r1 > length:
            raise InvalidParameterError(
                "proximal_pulley_radius", proximal_pulley_radius,
                f"at most l / max(1, max tau_r) = {length / largest:.4g} m (the largest pulley, "
                f"{largest:.4g} r1, no larger than a link)")
    spool = r1 if spool_radius is None else check("spool_radius", spool_radius)
    runs = tuple(object_run(hand, s, scenario) for s in shapes)
    return SpecSheet(hand=hand, scenario=scenario, link_length=length, force_budget=budget,
                     objects=runs, proximal_pulley_radius=r1, spool_radius=spool)


__all__ = ["LARGEST_PULLEY", "OFFSET_STEP", "ObjectRun", "Quantity", "SpecSheet",
           "default_pulley_radius", "object_run", "offsets", "spec_sheet"]
