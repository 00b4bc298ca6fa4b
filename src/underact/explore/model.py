"""What the explorer computes, without any web framework: one grasp, its story, its maps, its export.

Controls are validated one field at a time with the command line's checks
(:mod:`underact.validation`, :class:`~underact.design.GraspObject`), so every
bad field is named with its allowed range (:func:`field_errors`), and
:meth:`Controls.design` raises :class:`~underact.errors.InvalidParameterError`
for the first one.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import shlex
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any
from urllib.parse import urlencode

import numpy as np
import xarray as xr

from ..core import batch
from ..core.kinematics import forward
from ..core.options import CONTACT_LAWS, DEFAULT_MECHANICS, MECHANICS, SCENARIOS, check_option
from ..core.outcomes import Outcome
from ..design import GraspObject, HandDesign
from ..errors import InvalidParameterError
from ..figures.grasp import last_event
from ..parameters import dollar_howe_2011 as paper
from ..quality import quality
from ..simulate import GraspResult, Trace, simulate
from ..units import HandHardware
from ..validation import LIMITS, check, check_rest_angles

#: Grid of the force map: every second paper torque ratio, and x_c/l in steps of 0.02.
MAP_TORQUE_RATIOS = paper.TORQUE_RATIOS[::2]
MAP_OFFSETS = paper.offsets(0.02)
#: Object sizes r/l of the Q map (the paper's, those the hand can hold).
Q_RADII = paper.RADII
#: Target position x_t/l of the Q map: the hand aimed at the object's expected centre.
Q_TARGET = 0.0
#: Samples of a grasp's trace under the paper's chain.
TRACE_SAMPLES = 120
#: Frames of a grasp drawn by the slider and play (uniform in tau/k1, plus every model state).
FRAMES = 120
#: Forward travel y/l of scenario 1a in the paper's figures (Section 2.2).
PAPER_TRAVEL = 0.09

#: Numeric controls: field, the validation limit it is checked against, its label.
NUMERIC_FIELDS: dict[str, tuple[str, str]] = {
    "radius": ("object_radius", "object radius r/l"),
    "offset": ("object_offset", "object offset x_c/l"),
    "torque_ratio": ("torque_ratio", "torque ratio τr/kr"),
    "rest_proximal": ("phi1", "rest angle φ1 [deg]"),
    "rest_distal": ("phi2", "rest angle φ2 [deg]"),
    "stiffness_ratio": ("stiffness_ratio", "stiffness ratio kr = k2/k1"),
    "friction": ("friction", "friction μ"),
    "travel": ("travel", "forward travel y/l (scenario 1a)"),
    "link_length_mm": ("link_length", "link length l [mm]"),
    "proximal_stiffness": ("proximal_stiffness", "proximal stiffness k1 [N m/rad]"),
    "sigma": ("sigma", "σ/l of the Q map"),
}
#: Choice controls and their allowed values (one more select: one more entry here and in Controls).
CHOICE_FIELDS: dict[str, tuple[str, ...]] = {"scenario": SCENARIOS, "mechanics": MECHANICS,
                                             "contact_law": CONTACT_LAWS}
#: Millimetres per metre: the explorer shows the link length in mm, the package takes metres.
MM = 1e3


@dataclass(frozen=True)
class Controls:
    """The explorer's inputs, in the paper's units (as the ``underact grasp`` flags).

    ``radius``, ``offset``, ``travel`` [l]; ``rest_proximal``, ``rest_distal``
    [deg]; ``torque_ratio``, ``stiffness_ratio``, ``friction`` [-];
    ``scenario`` one of :data:`~underact.core.options.SCENARIOS`;
    ``mechanics`` one of :data:`~underact.core.options.MECHANICS`;
    ``contact_law`` one of :data:`~underact.core.options.CONTACT_LAWS` (the engine's; the
    paper's chain takes ``skin`` only);
    ``link_length_mm`` [mm] and ``proximal_stiffness`` [N m/rad] give the
    forces in newtons; ``sigma`` [l] is the Q map's spread of object
    position. Values are not checked here but by :func:`field_errors`.
    ``travel`` applies to scenario 1a only.
    """

    radius: Any = 0.7
    offset: Any = 0.1
    torque_ratio: Any = 2.0
    rest_proximal: Any = paper.REST_ANGLES_DEG[0]
    rest_distal: Any = paper.REST_ANGLES_DEG[1]
    stiffness_ratio: Any = paper.STIFFNESS_RATIO
    friction: Any = paper.FRICTION
    scenario: str = SCENARIOS[0]
    travel: Any = PAPER_TRAVEL
    mechanics: str = DEFAULT_MECHANICS
    contact_law: str = CONTACT_LAWS[0]
    link_length_mm: Any = 1e3 * HandHardware.link_length
    proximal_stiffness: Any = HandHardware.proximal_stiffness
    sigma: Any = paper.SIGMAS[1]

    @property
    def rest_angles(self) -> tuple[Any, Any]:
        """(φ1, φ2) [deg]."""
        return self.rest_proximal, self.rest_distal

    @property
    def used_travel(self) -> float:
        """The forward travel the grasp uses [l]: ``travel`` in scenario 1a, else 0."""
        return float(self.travel) if self.scenario == "1a" else 0.0

    def design(self) -> tuple[HandDesign, GraspObject]:
        """The validated hand and object (raises InvalidParameterError for the first bad field).

        Cached: a page's answer asks for them several times (its grasp, maps, SI scale and files).
        """
        try:
            return _validated_design(self)
        except TypeError:  # a value that cannot be a cache key
            return _validated_design.__wrapped__(self)

    def _design(self) -> tuple[HandDesign, GraspObject]:
        hand = HandDesign(rest_angles=(float(self.rest_proximal), float(self.rest_distal)),
                          torque_ratio=float(self.torque_ratio),
                          stiffness_ratio=float(self.stiffness_ratio), friction=float(self.friction))
        return hand, GraspObject(float(self.radius), float(self.offset))

    def hardware(self) -> HandHardware:
        """The physical scale of the hand (link length and stiffnesses in SI units)."""
        hand, _ = self.design()
        return _hardware(hand, float(self.link_length_mm) / MM, float(self.proximal_stiffness))

    def with_values(self, **changes: Any) -> Controls:
        """A copy with some controls changed."""
        return replace(self, **changes)

    def values(self) -> dict[str, Any]:
        """Every control by field name."""
        return dataclasses.asdict(self)


@functools.lru_cache(maxsize=256)
def _validated_design(controls: Controls) -> tuple[HandDesign, GraspObject]:
    errors = field_errors(controls)
    if errors:
        raise next(iter(errors.values()))
    return controls._design()


@functools.lru_cache(maxsize=64)
def _hardware(hand: HandDesign, link_length: float, proximal_stiffness: float) -> HandHardware:
    return HandHardware.of_hand(hand, link_length, proximal_stiffness)


def _check_field(name: str, value: Any) -> None:
    limit, _ = NUMERIC_FIELDS[name]
    if name == "link_length_mm":
        lim = LIMITS[limit]
        shown = f"a finite number in [{MM * lim.low:g}, {MM * lim.high:g}] mm"
        if value is None or isinstance(value, bool):
            raise InvalidParameterError(name, value, shown)
        try:
            check(limit, float(value) / MM, as_name=name)
        except (InvalidParameterError, TypeError, ValueError):
            raise InvalidParameterError(name, value, shown) from None
        return
    check(limit, value, as_name=name)


def field_errors(controls: Controls) -> dict[str, InvalidParameterError]:
    """Every invalid control, by field name, with the error that names it and its range.

    An empty field (``None``) is invalid. ``travel`` is checked in scenario 1a
    only (the others ignore it). The combinations are checked once the
    fields they involve are valid on their own: the rest angles keep the fingertips apart
    (fields ``rest_proximal`` and ``rest_distal``) and the object fits the
    hand (``radius``, or ``offset`` when it misses the hand). Cached: do not
    change the dictionary returned.
    """
    try:
        return _field_errors(controls)
    except TypeError:  # a value that cannot be a cache key (not a number, None or text)
        return _field_errors.__wrapped__(controls)


@functools.lru_cache(maxsize=256)
def _field_errors(controls: Controls) -> dict[str, InvalidParameterError]:
    errors: dict[str, InvalidParameterError] = {}
    for name, allowed in CHOICE_FIELDS.items():
        value = getattr(controls, name)
        try:
            check_option(name, value)
        except InvalidParameterError as exc:
            errors[name] = exc
        except (TypeError, ValueError):
            errors[name] = InvalidParameterError(name, value, f"one of {', '.join(allowed)}")
    if "contact_law" not in errors and controls.mechanics == "paper" and controls.contact_law != "skin":
        errors["contact_law"] = InvalidParameterError(
            "contact_law", controls.contact_law, "skin with the paper's mechanics (its chain is built "
            "on the elastic skin)")
    for name in NUMERIC_FIELDS:
        if name == "travel" and controls.scenario != "1a":
            continue
        value = getattr(controls, name)
        try:
            if value is None and name != "link_length_mm":
                raise InvalidParameterError(name, "", LIMITS[NUMERIC_FIELDS[name][0]].allowed)
            _check_field(name, value)
        except InvalidParameterError as exc:
            errors[name] = exc
    if "rest_proximal" in errors or "rest_distal" in errors:
        return errors
    try:
        check_rest_angles(controls.rest_proximal, controls.rest_distal)
    except InvalidParameterError as exc:
        return {**errors, "rest_proximal": exc, "rest_distal": exc}
    if "radius" in errors or "offset" in errors:
        return errors
    # The fit depends on the object and the rest angles only.
    hand = HandDesign(rest_angles=(float(controls.rest_proximal), float(controls.rest_distal)))
    try:
        GraspObject(float(controls.radius), float(controls.offset)).check_fits(hand)
    except InvalidParameterError as exc:
        errors["offset" if exc.name == "object_offset" else "radius"] = exc
    return errors


def run_grasp(controls: Controls) -> GraspResult:
    """Simulate the grasp of ``controls`` (raises InvalidParameterError)."""
    hand, obj = controls.design()
    return _grasp(controls.scenario, obj, hand, controls.used_travel, controls.mechanics,
                  controls.contact_law)


@functools.lru_cache(maxsize=256)
def _grasp(scenario: str, obj: GraspObject, hand: HandDesign, travel: float, mechanics: str,
           contact_law: str) -> GraspResult:
    return simulate(hand, obj, scenario=scenario, travel=travel, samples=TRACE_SAMPLES, mechanics=mechanics,
                    contact_law=contact_law)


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


def hand_key(controls: Controls) -> tuple[Any, ...]:
    hand, _ = controls.design()
    return (controls.scenario, hand.rest_angles, hand.stiffness_ratio, hand.friction,
            controls.used_travel, controls.mechanics, controls.contact_law)


#: Force maps computed so far, by hand and object size (oldest dropped first).
_MAPS: dict[tuple[Any, ...], ForceMap] = {}
MAPS_KEPT = 64


def _map_key(controls: Controls) -> tuple[Any, ...]:
    return (*hand_key(controls), float(controls.radius))


def _compute_map(scenario: str, rest_angles: tuple[float, float], stiffness_ratio: float,
                 friction: float, travel: float, mechanics: str, contact_law: str,
                 radius: float) -> ForceMap:
    hand = HandDesign(rest_angles=rest_angles, stiffness_ratio=stiffness_ratio, friction=friction)
    xc, tr = np.meshgrid(MAP_OFFSETS, MAP_TORQUE_RATIOS, indexing="ij")
    res = batch.grasp_batch(scenario, radius, xc, tr, mechanics=mechanics, travel=travel,
                            contact_law=contact_law, **hand.core_parameters())
    return ForceMap(MAP_TORQUE_RATIOS, MAP_OFFSETS, res.outcome, res.max_force, hand.force_limit)


def force_map(controls: Controls) -> ForceMap:
    """The Fig. 9-style force map of the object size and hand of ``controls`` (cached).

    Computed with :func:`underact.core.batch.grasp_batch` on the coarse grid
    :data:`MAP_TORQUE_RATIOS` x :data:`MAP_OFFSETS`; the torque ratio and the
    offset of ``controls`` do not enter it. Raises InvalidParameterError.
    """
    key = _map_key(controls)
    fmap = _MAPS.get(key)
    return fmap if fmap is not None else _keep(_MAPS, key, _compute_map(*key), MAPS_KEPT)


def force_map_cached(controls: Controls) -> ForceMap | None:
    """The force map of ``controls`` if it is computed already, else ``None`` (never computes)."""
    return _MAPS.get(_map_key(controls))


@dataclass(frozen=True)
class QualityMap:
    """The overall quality ``Q`` [l/k1] over (object size r/l, torque ratio) at one σ (Fig. 11).

    ``q`` has shape ``(radius, torque_ratio)``; sizes the hand cannot hold are
    left out of ``radius``. ``x_cmax`` [l] is the successful range (envelope
    rule) at each point.
    """

    radius: np.ndarray
    torque_ratio: np.ndarray
    sigma: float
    x_t: float
    q: np.ndarray
    x_cmax: np.ndarray

    def best(self, radius: float) -> float | None:
        """The torque ratio of the largest Q at the size nearest ``radius`` (None: Q = 0 everywhere)."""
        i = int(np.argmin(np.abs(self.radius - radius)))
        row = self.q[i]
        if not np.any(row > 0):
            return None
        return float(self.torque_ratio[int(np.nanargmax(row))])


#: Grasps of the Q map computed so far, by hand (oldest dropped first).
_SIZES: dict[tuple[Any, ...], xr.Dataset] = {}
SIZES_KEPT = 16
#: Q maps computed so far, by hand and sigma.
_QUALITY: dict[tuple[Any, ...], QualityMap] = {}


def _sizes_sweep(scenario: str, rest: tuple[float, float], kr: float, mu: float, travel: float,
                 mechanics: str, contact_law: str) -> xr.Dataset:
    hand = HandDesign(rest_angles=rest, stiffness_ratio=kr, friction=mu)
    radii = np.array([r for r in Q_RADII if r < hand.fingertip_half_gap])
    r, xc, tr = np.meshgrid(radii, MAP_OFFSETS, MAP_TORQUE_RATIOS, indexing="ij")
    res = batch.grasp_batch(scenario, r, xc, tr, mechanics=mechanics, travel=travel,
                            contact_law=contact_law, **hand.core_parameters())
    dims = ("r", "x_c", "torque_ratio")
    return xr.Dataset(
        {"outcome": (dims, res.outcome), "max_force": (dims, res.max_force),
         "success": (dims, res.outcome == Outcome.SUCCESS)},
        coords={"r": radii, "x_c": MAP_OFFSETS, "torque_ratio": MAP_TORQUE_RATIOS},
        attrs={"rest_proximal": rest[0], "rest_distal": rest[1]})


def _keep(cache: dict[tuple[Any, ...], Any], key: tuple[Any, ...], value: Any, kept: int) -> Any:
    cache[key] = value
    while len(cache) > kept:
        cache.pop(next(iter(cache)))
    return value


def sizes_cached(controls: Controls) -> bool:
    """Whether the grasps of the Q map of ``controls``' hand are computed already."""
    return hand_key(controls) in _SIZES


def compute_map_for(controls: Controls) -> ForceMap:
    """Compute (not cache) the force map of ``controls``: a job for a worker process."""
    return _compute_map(*_map_key(controls))


def compute_sizes_for(controls: Controls) -> xr.Dataset:
    """Compute (not cache) the grasps of the Q map of ``controls``: a job for a worker process."""
    return _sizes_sweep(*hand_key(controls))


def store(kind: str, controls: Controls, value: Any) -> Any:
    """Cache a worker's result (``kind`` "map" or "quality") for ``controls``; return it."""
    if kind == "map":
        return _keep(_MAPS, _map_key(controls), value, MAPS_KEPT)
    return _keep(_SIZES, hand_key(controls), value, SIZES_KEPT)


def quality_map(controls: Controls) -> QualityMap:
    """Q over object size and torque ratio for the hand of ``controls`` at its ``sigma``.

    The grasps are those of :func:`force_map` at every size of :data:`Q_RADII`
    the hand can hold (cached per hand); Q is
    :func:`underact.quality.quality` at ``sigma`` and the target
    :data:`Q_TARGET`. Raises InvalidParameterError.
    """
    key = hand_key(controls)
    done = _QUALITY.get((key, float(controls.sigma)))
    if done is not None:
        return done
    ds = _SIZES.get(key)
    if ds is None:
        ds = _keep(_SIZES, key, _sizes_sweep(*key), SIZES_KEPT)
    q = quality(ds, sigma=[float(controls.sigma)], x_t=[Q_TARGET])
    qmap = QualityMap(ds["r"].values, ds["torque_ratio"].values, float(controls.sigma), Q_TARGET,
                      q["Q"].isel(sigma=0, x_t=0).transpose("r", "torque_ratio").values,
                      q["x_cmax"].transpose("r", "torque_ratio").values)
    return _keep(_QUALITY, (key, float(controls.sigma)), qmap, MAPS_KEPT)


@dataclass(frozen=True)
class Frames:
    """A grasp drawn at evenly spaced instants: what the slider and play show.

    ``progress`` [k1] is finger 2's proximal torque ``τ/k1``: :data:`FRAMES`
    instants from 0 to the end, plus every state the model computed, so the
    drawing passes through each of them. Between two computed states the joint
    angles and the forces of links touching in both are interpolated linearly
    in ``τ/k1``; a link's force appears at the state where its contact is made.
    ``state`` is True at the computed states. Lengths [l], forces [k1/l].
    """

    progress: np.ndarray
    state: np.ndarray
    angles: np.ndarray
    normal: np.ndarray
    tangential: np.ndarray
    force: np.ndarray

    def at(self, result: GraspResult) -> GraspResult:
        """``result`` with these frames as its trace (for :func:`underact.figures.grasp.grasp_scene`)."""
        return replace(result, trace=Trace(self.progress, np.zeros((self.progress.size, 2)), self.angles,
                                           self.normal, self.tangential, self.force))


def _interp(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(x, xp, fp[:, k]) for k in range(fp.shape[1])], axis=-1)


def frames(result: GraspResult, n: int = FRAMES) -> Frames:
    """The instants of ``result`` to draw (:class:`Frames`); a grasp without actuation is one frame."""
    t = result.trace
    if t.progress.size == 0:
        rest = np.radians(np.array([*result.hand.rest_angles, *result.hand.rest_angles], dtype=float))
        z4 = np.zeros((1, 4))
        return Frames(np.zeros(1), np.ones(1, bool), rest[None, :], z4, z4, np.zeros((1, 2)))
    s_end = float(t.progress[-1])
    grid = np.unique(np.concatenate([np.linspace(0.0, s_end, n), t.progress]))
    state = np.isin(grid, t.progress)
    # A frame takes the forces of the state before it, interpolated where the link
    # touches at both ends of the step (so no contact is drawn before it is made).
    before = np.clip(np.searchsorted(t.progress, grid, side="right") - 1, 0, t.progress.size - 1)
    after = np.minimum(before + 1, t.progress.size - 1)
    touching = (t.normal[before] > 0) & (t.normal[after] > 0)
    normal = np.where(touching, _interp(grid, t.progress, t.normal), t.normal[before])
    tangential = np.where(touching, _interp(grid, t.progress, t.tangential), t.tangential[before])
    both = touching.any(axis=1, keepdims=True)
    force = np.where(both, _interp(grid, t.progress, t.force), t.force[before])
    # At a computed state the frame is that state exactly.
    normal[state], tangential[state] = t.normal[before[state]], t.tangential[before[state]]
    force[state] = t.force[before[state]]
    return Frames(grid, state, _interp(grid, t.progress, t.angles), normal, tangential, force)


def frame_arrays(result: GraspResult, fr: Frames, scale: float = 1.0) -> dict[str, np.ndarray]:
    """What to draw at each frame, as arrays over the frames (the browser's frame source).

    ``finger1``, ``finger2``: (frames, 3, 2) base, joint and tip [l];
    ``contact``: (frames, 4, 2) the contact point of each link and ``tip``
    the end of its force arrow, ``scale`` [l per k1/l] times the link's force
    on the object, NaN where the link does not touch; ``force``: (frames, 2)
    the unbalanced force [k1/l]. The construction of
    :func:`underact.figures.grasp.grasp_scene` (a contact point is the object
    point nearest the link's centre line), for all frames at once.
    """
    side = 1.0 if result.obj.offset >= 0 else -1.0
    f1 = forward(fr.angles[:, :2])
    f2 = forward(fr.angles[:, 2:])
    f1[..., 0] *= side
    f2[..., 0] *= -side
    p0 = np.stack([f1[:, 0], f1[:, 1], f2[:, 0], f2[:, 1]], axis=1)  # (frames, link, xy)
    p1 = np.stack([f1[:, 1], f1[:, 2], f2[:, 1], f2[:, 2]], axis=1)
    centre = np.array(result.object_center, dtype=float)
    e = (p1 - p0) / np.linalg.norm(p1 - p0, axis=-1, keepdims=True)
    along = np.clip(np.sum((centre - p0) * e, axis=-1, keepdims=True), 0.0, 1.0)
    towards = centre - (p0 + along * e)
    n = towards / np.maximum(np.linalg.norm(towards, axis=-1, keepdims=True), 1e-12)
    touching = (fr.normal > 0)[..., None]
    point = np.where(touching, centre - result.obj.radius * n, np.nan)
    tip = point + scale * (fr.normal[..., None] * n - fr.tangential[..., None] * e)
    return {"finger1": f1, "finger2": f2, "contact": point, "tip": tip, "force": fr.force}


def frame_scenes(result: GraspResult, fr: Frames, scale: float = 1.0) -> dict[str, list[Any]]:
    """:func:`frame_arrays` as columns of lists, one row per frame, and the events reached.

    ``f1x``, ``f1y``, ``f2x``, ``f2y``: the fingers' (base, joint, tip) [l];
    ``cx``, ``cy``: contact points of the links that touch, ``ux``, ``uy``: the
    tips of their force arrows; ``fx``, ``fy``: the unbalanced force [k1/l];
    ``event``: the latest event reached; ``progress`` [k1].
    """
    a = frame_arrays(result, fr, scale)
    touching = np.isfinite(a["contact"][..., 0])
    rows = range(fr.progress.size)
    events = [(e.progress, e.name) for e in result.events]
    return {
        "progress": fr.progress.tolist(),
        "f1x": a["finger1"][..., 0].tolist(), "f1y": a["finger1"][..., 1].tolist(),
        "f2x": a["finger2"][..., 0].tolist(), "f2y": a["finger2"][..., 1].tolist(),
        "cx": [a["contact"][i, touching[i], 0].tolist() for i in rows],
        "cy": [a["contact"][i, touching[i], 1].tolist() for i in rows],
        "ux": [a["tip"][i, touching[i], 0].tolist() for i in rows],
        "uy": [a["tip"][i, touching[i], 1].tolist() for i in rows],
        "fx": a["force"][:, 0].tolist(), "fy": a["force"][:, 1].tolist(),
        "event": [last_event(events, float(s)) for s in fr.progress],
    }


def fingers_overlap(cols: Mapping[str, Any]) -> float | None:
    """The first ``τ/k1`` at which a link of finger 1 crosses a link of finger 2 (None: never).

    ``cols``: ``progress`` and the fingers' points ``f1x``, ``f1y``, ``f2x``,
    ``f2y`` (frames by base, joint, tip), as :func:`frame_scenes` gives them.
    Crossing is a proper intersection of the links' centre lines (touching
    ends do not count). The paper's fingers are slightly offset out of the
    plane (Section 2.3), so their links may overlap in the drawing without
    touching.
    """
    f1 = np.stack([cols["f1x"], cols["f1y"]], axis=-1)  # (frames, point, xy)
    f2 = np.stack([cols["f2x"], cols["f2y"]], axis=-1)

    def orient(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    crossing = np.zeros(f1.shape[0], dtype=bool)
    for a in range(2):
        for b in range(2):
            a0, a1, b0, b1 = f1[:, a], f1[:, a + 1], f2[:, b], f2[:, b + 1]
            crossing |= ((orient(b0, b1, a0) * orient(b0, b1, a1) < 0)
                         & (orient(a0, a1, b0) * orient(a0, a1, b1) < 0))
    hits = np.flatnonzero(crossing)
    return float(cols["progress"][hits[0]]) if hits.size else None


# -- the chosen design, as files and a command line ------------------------------------------
def cli_line(controls: Controls) -> str:
    """The ``underact grasp`` command that computes the grasp of ``controls``."""
    c = controls
    args = ["underact", "grasp", "--radius", f"{float(c.radius):g}", f"--xc={float(c.offset):g}",
            "--torque-ratio", f"{float(c.torque_ratio):g}", "--scenario", c.scenario,
            "--mechanics", c.mechanics]
    if c.contact_law != CONTACT_LAWS[0]:
        args += ["--contact-law", c.contact_law]
    if c.scenario == "1a":
        args += ["--travel", f"{float(c.travel):g}"]
    if (float(c.rest_proximal), float(c.rest_distal)) != paper.REST_ANGLES_DEG:
        args += ["--rest-angles", f"{float(c.rest_proximal):g},{float(c.rest_distal):g}"]
    if float(c.stiffness_ratio) != paper.STIFFNESS_RATIO:
        args += ["--stiffness-ratio", f"{float(c.stiffness_ratio):g}"]
    if float(c.friction) != paper.FRICTION:
        args += ["--friction", f"{float(c.friction):g}"]
    args += ["--link-length", f"{float(c.link_length_mm) / MM:g}",
             "--proximal-stiffness", f"{float(c.proximal_stiffness):g}"]
    return shlex.join(args)


def design_json(controls: Controls, result: GraspResult) -> str:
    """The chosen design and its grasp as JSON: :meth:`GraspResult.to_dict` (no trace) plus the SI scale."""
    data = result.to_dict(trace=False)
    hw = controls.hardware()
    data["hardware"] = {"link_length_m": hw.link_length, "proximal_stiffness_Nm_per_rad": hw.proximal_stiffness,
                        "distal_stiffness_Nm_per_rad": hw.distal_stiffness,
                        "force_limit_N": hw.to_newtons(result.hand.force_limit),
                        "max_force_N": None if result.max_force is None else hw.to_newtons(result.max_force)}
    data["command"] = cli_line(controls)
    return json.dumps(data, indent=2, allow_nan=False)


def design_mjcf(controls: Controls) -> str:
    """The chosen hand and object as MuJoCo MJCF in SI units (:func:`underact.mjcf.hand_mjcf`)."""
    from ..mjcf import hand_mjcf

    hand, obj = controls.design()
    return hand_mjcf(hand, obj, controls.scenario, link_length=float(controls.link_length_mm) / MM,
                     proximal_stiffness=float(controls.proximal_stiffness))


# -- the state in the page's address ----------------------------------------------------------
def to_query(controls: Controls) -> str:
    """The controls as a URL query string (``radius=0.7&offset=0.1&...``), every field."""
    return urlencode({k: (f"{v:g}" if isinstance(v, float) else v) for k, v in controls.values().items()
                      if v is not None})


def from_query(arguments: Mapping[str, Any]) -> tuple[Controls, list[str]]:
    """Controls from a URL's query arguments (values as str or bytes, or lists of them).

    Returns the controls and the arguments that were ignored, in words:
    unknown names and numbers that are not numbers. Values out of range are
    kept, so the page shows them as invalid fields.
    """
    values: dict[str, Any] = {}
    ignored: list[str] = []
    for key, raw in arguments.items():
        value = raw[-1] if isinstance(raw, list | tuple) and raw else raw
        text = value.decode(errors="replace") if isinstance(value, bytes) else str(value)
        if key in CHOICE_FIELDS:
            values[key] = text
        elif key in NUMERIC_FIELDS:
            try:
                number = float(text)
            except ValueError:
                ignored.append(f"{key}={text!r} (not a number)")
                continue
            if not math.isfinite(number):
                ignored.append(f"{key}={text!r} (not a finite number)")
                continue
            values[key] = number
        else:
            ignored.append(f"{key} (not a control)")
    return Controls(**values), ignored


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
    return words + _rests_on(result)


def _rests_on(result: GraspResult) -> str:
    """What the grasp's forces rest on: the contact law and the friction it needs."""
    if result.mechanics == "paper":
        return " Contact law: the paper's skin (friction demand not computed by the chain)."
    if result.contact_law == "creep":
        return " Contact law: creep (no tangential force): the grasp needs no friction."
    d = result.friction_demand
    if d is None or not math.isfinite(d):
        return " Contact law: skin."
    if d >= result.hand.friction * (1 - 1e-12):
        return (f" Contact law: skin; a contact slid at μ = {result.hand.friction:g}, so the grasp "
                "depends on the pad's friction.")
    return (f" Contact law: skin; friction demand {d:.3g}: the same grasp for any pad friction "
            f"μ ≥ {d:.3g}.")
