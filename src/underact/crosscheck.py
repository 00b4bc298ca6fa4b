"""Check the quasi-static model against an independent physics engine (MuJoCo).

The hand of :func:`underact.mjcf.hand_mjcf` (the one MJCF builder) is
simulated while its tendons are pulled along a scenario's actuation schedule,
slowly enough to be quasi-static, against the object fixed where the hand
first touched it. The engine knows nothing of the paper's equations: contact
events and forces come from its own collision detection and constraint
solver. The grasp is judged the paper's way (Section 2.2.1), at every
sample: the first moment at which the loaded contacts envelop the object
ends it, and the maximum unbalanced force is taken over the samples before
that moment (:func:`run_engine`).

* :func:`compare`: the event torques and forces of one scenario-1 grasp,
  model beside engine.
* :func:`crosscheck_sample`: a stratified sample of the paper's grid, the
  model's success (for each mechanics) against the engine's, with
  :func:`confusion`.
* :func:`side_contact_survey`: the same, on the cells that the paper's chain
  ends in ``side_contact``.

MuJoCo is an optional dependency (``pip install "underact[physics]"``).
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import __version__
from .core import batch, geometry
from .core import hand as core_hand
from .core import shapes as core_shapes
from .core.analytic import chain as sc
from .core.engine import EngineBatch, contact_links
from .core.options import check_option
from .core.outcomes import NOT_SIMULATED, Outcome
from .design import Finger, GraspObject, Hand, HandDesign, check_number
from .errors import InvalidParameterError, UnderactError
from .mjcf import (
    BODY_NAMES,
    HandLike,
    MujocoSettings,
    ObjectLike,
    as_hand,
    hand_mjcf,
    hardware_of,
    object_centre,
    object_outline,
    object_shape,
    paper_design,
    pulley_radii,
)
from .objects import Circle, Ellipse, Shape, regular_polygon
from .parameters import dollar_howe_2011 as paper

#: Scenarios the engine ramp can follow (1a needs the approach's forward travel).
ENGINE_SCENARIOS = ("1", "2", "2b")


def _require_mujoco():  # type: ignore[no-untyped-def]
    try:
        import mujoco
    except ModuleNotFoundError:
        raise UnderactError(
            "the MuJoCo cross-check needs the optional dependency: pip install \"underact[physics]\""
        ) from None
    return mujoco


@dataclass(frozen=True)
class RampSettings:
    """How the engine's tendons are pulled and how the grasp is judged.

    Parameters
    ----------
    rate : rate of the progress ``s`` [k1/s] while a link that carries no
        load is within ``approach_gap`` of the object. A free joint lags the
        ramp by ``damping_time`` [s] (:class:`~underact.mjcf.MujocoSettings`),
        i.e. by ``rate * damping_time`` [k1] of torque; a contact made late by
        that much carries that torque over its lever arm as extra force.
    fast_rate : rate [k1/s] while every unloaded link is farther than
        ``approach_gap`` (nothing is about to touch).
    approach_gap : clearance [l] below which an unloaded link slows the ramp.
        The lag at ``fast_rate`` moves a link by at most ``(2 + tau_r)``
        times ``fast_rate * damping_time`` [l] after the switch (a bound:
        0.08 l for tau_r = 3 with the defaults), inside the gap.
    end_factor : the end of actuation is ``end_factor`` times the reference
        progress [-]; a grasp not enveloped by then is ``no_envelope``.
    sample_every : integration steps between samples (the controls are held
        over a sample, so the applied torques at each sample are exact).
    load_threshold : normal force above which a contact counts as loaded
        [k1/l] (0.1 % of the paper's force limit).
    tip_tolerance : round-off allowance [l] of the tip rule (:func:`on_tip`):
        a last-link contact whose point projects on the link's axis at or
        beyond its end less this is on the fingertip. MuJoCo's contacts on
        the capsule's end cap project 1e-4 to 3e-3 l beyond the end, those
        along its side inside it.
    hold_time : the unbalanced force counts at the level it keeps for this
        long [s] (a running minimum over the samples of that window): a link
        that reaches the object at speed adds an impact spike, of its inertia
        and the contact's softness, that lasts a few contact time constants
        and that the quasi-static model has no counterpart of.
    """

    rate: float = 0.15
    fast_rate: float = 0.6
    approach_gap: float = 0.1
    end_factor: float = 3.0
    sample_every: int = 4
    load_threshold: float = 1e-3
    tip_tolerance: float = 1e-6
    hold_time: float = 0.02

    def __post_init__(self) -> None:
        for name in ("rate", "fast_rate", "approach_gap", "end_factor", "load_threshold", "tip_tolerance", "hold_time"):
            check_number(name, getattr(self, name), low=0.0, low_open=True)
        if int(self.sample_every) != self.sample_every or self.sample_every < 1:
            raise InvalidParameterError("sample_every", self.sample_every, "an integer >= 1")


#: Smallest reference progress [k1], for grasps whose chain events come at
#: (almost) zero torque.
MIN_REFERENCE = 0.05


def reference_progress(p: sc.GraspPlan) -> float:
    """The chain's distal-contact progress [k1] of a one-grasp plan.

    Where the later finger's distal link reaches its contact angle if no
    failure intervenes: ``max(td, t3)`` in scenario 1 (``t4``), ``t3 + td``
    in scenarios 2 and 2b (link 2). The engine's ramp end and speed scale
    with it.
    """
    t3, td = max(float(p.tc3), 0.0), max(float(p.td), 0.0)
    s = max(td, t3) if p.scenario in ("1", "1a") else t3 + td
    return max(s, MIN_REFERENCE)


def _schedule(scenario: str, s: float, touched: dict[int, float], links: int = 2) -> tuple[float, float]:
    """Proximal torques of fingers 1 and 2 [k1] at progress ``s`` (Section 2.2).

    ``touched`` maps a link (1-based, finger 1's first; ``links`` per finger)
    to the progress at which the engine saw it loaded first. Scenario 2
    actuates finger 1 from finger 2's first contact, with any link (the
    paper: "until the second finger has made contact"; the contact engine's
    schedule); 2b also holds finger 2 once all its links touch.
    """
    if scenario == "1":
        return s, s
    finger2 = [touched.get(k, math.inf) for k in range(links + 1, 2 * links + 1)]
    tau1 = max(s - min(finger2), 0.0)
    if scenario == "2b":
        return tau1, min(s, max(finger2))
    return tau1, s


@dataclass(frozen=True)
class EngineGrasp:
    """How a grasp ended in the engine (progress [k1], forces [k1/l]).

    ``outcome`` is an :class:`~underact.core.outcomes.Outcome` in engine terms:
    ``success`` / ``force_limit`` (enveloped), ``tip_contact`` (a fingertip
    carried load before envelopment), ``fold`` (a distal joint folded back
    to pi), ``no_envelope`` (not enveloped by the end of actuation),
    ``not_converged`` (the simulation went non-finite). ``end_progress`` is the
    progress of that event (the end of actuation for ``no_envelope``);
    ``max_force`` the largest ``|F_Ru|`` over the samples before it; ``links``
    the links loaded then; ``events`` the (progress, "link k contact" /
    "link k release") changes of the loaded set.
    """

    outcome: Outcome
    end_progress: float
    reference_progress: float
    end_factor: float
    max_force: float
    force_limit: float
    links: tuple[int, ...]
    events: tuple[tuple[float, str], ...]

    @property
    def enveloped(self) -> bool:
        """Whether the loaded contacts enveloped the object."""
        return self.outcome in (Outcome.SUCCESS, Outcome.FORCE_LIMIT)

    @property
    def success(self) -> bool:
        """Enveloped with the force never above the limit before."""
        return self.outcome == Outcome.SUCCESS

    def outcome_at(self, end_factor: float) -> Outcome:
        """The outcome had actuation ended at ``end_factor`` (<= the run's) times the reference."""
        if end_factor > self.end_factor + 1e-12:
            raise InvalidParameterError("end_factor", end_factor, f"<= {self.end_factor:g}, the run's end")
        if self.end_progress <= end_factor * self.reference_progress:
            return self.outcome
        return Outcome.NO_ENVELOPE

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        out = asdict(self)
        out["outcome"] = self.outcome.name.lower()
        out["links"] = list(self.links)
        out["events"] = [list(e) for e in self.events]
        return out


@dataclass(frozen=True)
class EngineRun:
    """A ramp simulated by the engine, sampled (arrays over samples).

    ``progress`` [k1]; ``torques``: (samples, 2) proximal torques of fingers
    1 and 2 (tau1, tau3 for the paper's hand) [k1]; ``angles``: (samples, 2 n)
    joint angles (psi1..psi4 for two links) [rad]; ``normal``: (samples, 2 n)
    normal force of each link on the object [k1/l], finger 1's first;
    ``force``: (samples, 2) total contact force on the object [k1/l].
    """

    progress: np.ndarray
    torques: np.ndarray
    angles: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    final_directions: np.ndarray  #: (k, 2) outward object normals at each loaded final contact
    grasp: EngineGrasp
    links_per_finger: int = 2

    @property
    def final_links(self) -> tuple[int, ...]:
        """Links (1-based, finger 1's first) carrying load at the last sample."""
        return self.grasp.links

    @property
    def enveloped(self) -> bool:
        """Whether the run ended with the object enveloped."""
        return self.grasp.enveloped

    def first_touch(self, link: int, threshold: float = 1e-3) -> float:
        """Proximal torque [k1] of link ``link``'s finger when the link first carries load (NaN if never)."""
        idx = np.flatnonzero(self.normal[:, link - 1] > threshold)
        return float(self.torques[idx[0], (link - 1) // self.links_per_finger]) if idx.size else math.nan


class _Sampler:
    """Reads the contacts of a MuJoCo state: loads per link, contact normals, tip loads.

    ``bound`` [l] is the radius of a circle about the object's reference
    point that holds the object (its radius for a circle), for the ramp's
    approach test.
    """

    def __init__(self, mujoco: Any, model: Any, links: int, centre: np.ndarray, bound: float,
                 ramp: RampSettings, shape: Shape) -> None:
        self.mujoco, self.model, self.centre, self.bound, self.ramp = mujoco, model, centre, bound, ramp
        self.kind, self.params = int(shape.kind), np.asarray(shape.params, dtype=float)
        self.n = links
        self.links = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"link{k}") for k in range(1, 2 * links + 1)]
        self.target = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "object")
        distal = BODY_NAMES[links][-1]
        self.tips = {f * links + links - 1: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"finger{f + 1}_{distal}")
                     for f in (0, 1)}
        self.half = np.asarray(model.geom_size[self.links, 1])  # capsule half-lengths [l]
        self.wrench = np.zeros(6)

    def read(self, data: Any) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], bool,
                                       set[int]]:
        """Normal force per link, total force on the object, the shape's outward
        normals at the loaded contacts, tip loaded, links within the approach gap (1-based)."""
        normal, total, dirs, tip = np.zeros(2 * self.n), np.zeros(2), [], False
        for c in range(data.ncon):
            con = data.contact[c]
            if self.target not in (con.geom1, con.geom2):
                continue
            on_geom2 = con.geom2 == self.target
            link = self.links.index(con.geom1 if on_geom2 else con.geom2)
            self.mujoco.mj_contactForce(self.model, data, c, self.wrench)
            frame = np.asarray(con.frame).reshape(3, 3)
            world = frame.T @ self.wrench[:3]
            normal[link] += self.wrench[0]
            total += (world if on_geom2 else -world)[:2]
            if self.wrench[0] <= self.ramp.load_threshold:
                continue
            # the shape's own outward normal where MuJoCo touches it: the mesh's face normals are
            # quantised (opposite faces of a symmetric outline exactly antiparallel), which decides
            # envelopment wherever the gap between two normals is near 180 deg
            pos = np.asarray(con.pos[:2])
            dirs.append(core_shapes.outward_normal(self.kind, self.params, self.centre[0], self.centre[1],
                                                   float(pos[0]), float(pos[1])))
            if link in self.tips:
                body = self.tips[link]
                axis = np.asarray(data.xmat[body]).reshape(3, 3)[:2, 0]
                along = float((pos - data.xpos[body][:2]) @ axis)
                tip |= on_tip(along, 2.0 * float(self.half[link]), self.ramp.tip_tolerance)
        return normal, total, np.array(dirs).reshape(-1, 2), tip, self.near(data)

    def near(self, data: Any) -> set[int]:
        """Links (1-based) whose axis is within ``approach_gap`` of the object's bounding circle."""
        centre = np.asarray(data.geom_xpos[self.links][:, :2])
        axis = np.asarray(data.geom_xmat[self.links]).reshape(-1, 3, 3)[:, :2, 2]
        along = np.clip(np.einsum("ij,ij->i", self.centre - centre, axis), -self.half, self.half)
        clearance = np.linalg.norm(self.centre - centre - along[:, None] * axis, axis=1) - self.bound
        return {int(k) + 1 for k in np.flatnonzero(clearance < self.ramp.approach_gap)}


def on_tip(along: float, length: float, tolerance: float) -> bool:
    """The tip rule, the same on both sides: a contact is on the fingertip when
    its point on the link's axis is the link's end point.

    ``along`` [l] is the contact's position projected on the link's axis from
    its joint, ``length`` [l] the link's. The contact engine's line link
    touches with its end point exactly (its contact point at ``u = length``,
    within 1e-9 l); a MuJoCo capsule touches with its rounded end cap, whose
    contacts project beyond the end (by up to the capsule radius), while a
    contact along the capsule's side projects inside it. ``tolerance`` [l]
    only absorbs MuJoCo's contact-point round-off.
    """
    return along >= length - tolerance


def _paper_start(design: HandDesign, obj: GraspObject, scenario: str) -> tuple[sc.GraspPlan, float]:
    """The chain's plan of a paper-hand grasp and its reference progress [k1]."""
    obj.check_fits(design)
    p = sc.plan(scenario, obj.radius, obj.offset, design.torque_ratio, **design.core_parameters())
    if int(p.outcome) in NOT_SIMULATED:
        raise UnderactError(f"the engine ramp starts from a first contact on a proximal link; "
                            f"this grasp ends in {Outcome(int(p.outcome)).name.lower()} before actuation")
    return p, reference_progress(p)


def run_engine(hand: HandLike, obj: ObjectLike, scenario: str = "1", *, offset: float | None = None,
               ramp: RampSettings | None = None, settings: MujocoSettings | None = None,
               reference: float | None = None) -> EngineRun:
    """Pull the tendons along the scenario's schedule in MuJoCo until the grasp ends.

    The progress ``s`` [k1] rises from 0 to ``end_factor`` times the
    reference progress, at ``rate`` while an unloaded link is near the object
    and at ``fast_rate`` otherwise (:class:`RampSettings`); the proximal
    torques follow the scenario's schedule and each tendon's tension is
    ``tau / r1``. At every sample the contacts carrying more than
    ``load_threshold`` are read; the run ends at the first of: the shape's
    outward normals at their points envelop the object (largest angular gap below pi, Section 2.2.1,
    the contact engine's rule), a fingertip is loaded (:func:`on_tip`), a
    joint reaches pi, the end of actuation. Lengths [l], torques [k1], forces
    [k1/l].

    Parameters
    ----------
    hand : a :class:`~underact.design.HandDesign` or any
        :class:`~underact.design.Hand`.
    obj : a :class:`~underact.design.GraspObject`, a shape of
        :mod:`underact.objects` (at ``offset`` [l]) or a radius.
    scenario : "1", "2" or "2b" for the paper's hand and a circle; "1" otherwise.
    reference : reference progress [k1]; default :func:`reference_progress`
        of the paper's chain for the paper's hand and a circle, and the
        contact engine's own end of actuation
        (:func:`underact.core.hand.end_torque`) for any other hand or shape.
    """
    mujoco = _require_mujoco()
    if scenario not in ENGINE_SCENARIOS:
        raise InvalidParameterError("scenario", scenario, f"one of {', '.join(ENGINE_SCENARIOS)} for the engine ramp")
    ramp = ramp or RampSettings()
    settings = settings or MujocoSettings()
    shape, x_c = object_shape(obj, offset)
    if shape is None:
        raise InvalidParameterError("obj", obj, "an object")
    design = paper_design(hand)
    model_hand = as_hand(hand)
    if design is not None and isinstance(shape, Circle):
        p, s_ref = _paper_start(design, obj if isinstance(obj, GraspObject) else GraspObject(shape.radius, x_c),
                                scenario)
        centre = np.array([x_c, float(p.y_c)])
        bound = shape.radius
    else:
        if scenario != "1":
            raise InvalidParameterError("scenario", scenario, "1 for a hand not of the paper's form or a "
                                        "shape other than a circle")
        centre = np.array(object_centre(model_hand, shape, x_c))
        arrays, _, rho = model_hand.core_arrays()
        s_ref = core_hand.end_torque(arrays, rho)
        bound = float(np.max(np.linalg.norm(object_outline(shape, 0.0, 64, 1.0), axis=1)))
    if reference is not None:
        s_ref = reference
    model = mujoco.MjModel.from_xml_string(hand_mjcf(hand, shape, scenario, offset=x_c,
                                                     centre=(centre[0], centre[1]), settings=settings))
    model.actuator_ctrllimited[:] = 0  # the ramp's end bounds the tension, not the file's range
    data = mujoco.MjData(model)
    n = model_hand.links
    sampler = _Sampler(mujoco, model, n, centre, bound, ramp, shape)
    r1, _ = pulley_radii(hand, hardware_of(hand), settings)
    rate = ramp.rate
    s_max = ramp.end_factor * s_ref
    chunk = int(ramp.sample_every)
    hold = max(math.ceil(ramp.hold_time / (chunk * model.opt.timestep)), 1)

    progress, torques, angles, normals, forces = [], [], [], [], []
    touched: dict[int, float] = {}
    loaded: frozenset[int] = frozenset()
    events: list[tuple[float, str]] = []
    max_force, outcome, dirs = 0.0, Outcome.NO_ENVELOPE, np.zeros((0, 2))
    magnitude: list[float] = []
    s = 0.0
    dt = chunk * model.opt.timestep
    while s < s_max:
        s = min(s + rate * dt, s_max)
        tau = _schedule(scenario, s, touched, n)
        data.ctrl[:] = (tau[0] / r1,) if scenario == "1" else (tau[0] / r1, tau[1] / r1)
        mujoco.mj_step(model, data, chunk)
        if not np.all(np.isfinite(data.qpos)):
            outcome = Outcome.NOT_CONVERGED
            break
        normal, total, dirs, tip, near = sampler.read(data)
        now = frozenset(int(k) + 1 for k in np.flatnonzero(normal > ramp.load_threshold))
        rate = ramp.rate if near - now else ramp.fast_rate
        events += [(s, f"link {k} contact") for k in sorted(now - loaded)]
        events += [(s, f"link {k} release") for k in sorted(loaded - now)]
        for k in now - loaded:
            touched.setdefault(k, s)
        loaded = now
        progress.append(s)
        torques.append(tau)
        angles.append(data.qpos[:2 * n].copy())
        normals.append(normal)
        forces.append(total)
        if len(dirs) >= 3 and geometry.max_angular_gap(dirs) < np.pi:
            outcome = Outcome.SUCCESS if max_force <= model_hand.force_limit else Outcome.FORCE_LIMIT
            break
        if tip:
            outcome = Outcome.TIP_CONTACT
            break
        if np.any(data.qpos[:2 * n] >= np.pi):  # a joint at its limit (proximal absolute, others relative)
            outcome = Outcome.FOLD
            break
        magnitude.append(float(np.linalg.norm(total)))
        max_force = max(max_force, min(magnitude[-hold:]))
    grasp = EngineGrasp(outcome=outcome, end_progress=s, reference_progress=s_ref,
                        end_factor=ramp.end_factor, max_force=max_force, force_limit=model_hand.force_limit,
                        links=tuple(sorted(loaded)), events=tuple(events))
    return EngineRun(np.array(progress), np.array(torques).reshape(-1, 2), np.array(angles).reshape(-1, 2 * n),
                     np.array(normals).reshape(-1, 2 * n), np.array(forces).reshape(-1, 2), dirs, grasp, n)


@dataclass(frozen=True)
class Comparison:
    """Model and engine side by side for one grasp (torques [k1], forces [k1/l])."""

    link3_torque: tuple[float, float]
    distal_torque: tuple[float, float]
    link1_force_mid: tuple[float, float]
    force_before_distal: tuple[float, float]

    def rows(self) -> list[tuple[str, float, float, float]]:
        """(quantity, model, engine, relative difference) rows."""
        out = []
        for name in ("link3_torque", "distal_torque", "link1_force_mid", "force_before_distal"):
            m, e = getattr(self, name)
            out.append((name, m, e, abs(e - m) / abs(m) if m else math.nan))
        return out


def compare(hand: HandDesign, obj: GraspObject, **kwargs: Any) -> Comparison:
    """Compare the scenario-1 event torques and forces of the model and of MuJoCo.

    The object must be enveloped by the model's scenario 1 (proximal first
    contact, no early link-4 contact), so that both events exist. ``kwargs``
    go to :func:`run_engine`; the default ramp keeps the slow rate
    throughout (the switch from the fast rate leaves a transient of a few
    percent in the early proximal force, which this comparison samples).
    """
    slow = RampSettings().rate
    kwargs.setdefault("ramp", RampSettings(rate=slow, fast_rate=slow))
    obj.check_fits(hand)
    p = sc.plan("1", obj.radius, obj.offset, hand.torque_ratio, **hand.core_parameters())
    if int(p.outcome) != Outcome.SUCCESS or not np.isfinite(float(p.td)):
        raise UnderactError("the cross-check needs a grasp whose scenario-1 chain reaches distal contact")
    t3, td = max(float(p.tc3), 0.0), float(p.td)
    run = run_engine(hand, obj, "1", **kwargs)
    mid = 0.5 * t3 if t3 > 0 else 0.5 * td
    k_mid = int(np.argmin(np.abs(run.progress - mid)))
    before = 0.97 * td
    k_before = int(np.argmin(np.abs(run.progress - before)))
    model_before = float(np.linalg.norm(sc.state(p, np.array([run.progress[k_before]])).force))
    model_mid = float(sc.state(p, np.array([run.progress[k_mid]])).normal[0, 0])
    return Comparison(
        link3_torque=(t3, run.first_touch(3)),
        distal_torque=(td, min(run.first_touch(2), run.first_touch(4))),
        link1_force_mid=(model_mid, float(run.normal[k_mid, 0])),
        force_before_distal=(model_before, float(np.linalg.norm(run.force[k_before]))),
    )


# --- What a sample is drawn from -------------------------------------------------------------

#: MuJoCo's no-slip iterations in the rigid-stick regime (paired with the skin law).
NOSLIP_ITERATIONS = 50


def mujoco_regime(contact_law: str, settings: MujocoSettings | None = None) -> MujocoSettings:
    """MuJoCo's settings that match the contact engine's ``contact_law``.

    * ``creep``: MuJoCo's soft contacts without the no-slip pass. Its
      friction is a velocity-level constraint with impedance and no
      tangential memory: under a sustained tangential load a "sticking"
      contact creeps, so over a slow ramp the tangential forces relax to
      zero, as the engine's ``creep`` law (friction 0) has them
      (docs/crosscheck.md, "Which law MuJoCo is").
    * ``skin``: the no-slip pass on (:data:`NOSLIP_ITERATIONS`), which
      removes the creep: a contact that sticks holds its tangential force, as
      the skin does inside its cone.

    Every other setting is ``settings``' (default :class:`MujocoSettings`);
    ``settings.frictionless`` (``creep`` only) takes the creep's quasi-static
    limit in MuJoCo, contacts without friction, where the ramp is too fast
    for MuJoCo's creep to finish.
    """
    law = check_option("contact_law", contact_law)
    base = settings or MujocoSettings()
    if base.frictionless and law != "creep":
        raise InvalidParameterError("frictionless", True, "False unless contact_law is creep")
    return replace(base, noslip_iterations=NOSLIP_ITERATIONS if law == "skin" else 0)


@dataclass(frozen=True)
class Family:
    """Hands and objects of one kind over a grid of size, torque ratio and offset.

    ``build(size, torque_ratio)`` gives the hand and the object; the grid
    is ``sizes`` [l] x ``torque_ratios`` [-] x ``offsets`` [l].
    """

    name: str
    description: str
    build: Callable[[float, float], tuple[HandLike, Shape]]
    sizes: tuple[float, ...]
    torque_ratios: tuple[float, ...]
    offsets: tuple[float, ...]

    @property
    def small(self) -> float:
        """Sizes below this [l] are the "small" stratum."""
        return float(np.median(self.sizes))


def _paper_hand(size: float, ratio: float) -> tuple[HandLike, Shape]:
    return Hand.from_design(HandDesign(torque_ratio=ratio)), Circle(size)


def _palm_hand(size: float, ratio: float) -> tuple[HandLike, Shape]:
    return Hand.from_design(HandDesign(torque_ratio=ratio), palm_width=0.3), Circle(size)


def _ellipse(angle: float) -> Callable[[float, float], tuple[HandLike, Shape]]:
    return functools.partial(_ellipse_at, angle)


def _ellipse_at(angle: float, size: float, ratio: float) -> tuple[HandLike, Shape]:
    return Hand.from_design(HandDesign(torque_ratio=ratio)), Ellipse(size, 0.6 * size, angle)


def _square(size: float, ratio: float) -> tuple[HandLike, Shape]:
    return Hand.from_design(HandDesign(torque_ratio=ratio)), regular_polygon(4, size, 45.0)


def _asymmetric(size: float, ratio: float) -> tuple[HandLike, Shape]:
    return Hand((Finger((25.0, 45.0), torque_ratios=(ratio,)),
                 Finger((35.0, 30.0), (1.0, 0.8), (1.0, 0.6), (ratio,)))), Circle(size)


def _three_link(size: float, ratio: float) -> tuple[HandLike, Shape]:
    return Hand.symmetric(Finger((25.0, 30.0, 30.0), (0.7, 0.7, 0.6), (1.0, 1.0, 1.0), (ratio, ratio))), Circle(size)


_SIZES = tuple(np.round(np.arange(3, 10) * 0.1, 10).tolist())
_RATIOS = tuple(np.round(np.arange(0.5, 3.0 + 1e-9, 0.25), 10).tolist())
_OFFSETS = tuple(np.round(np.arange(-0.6, 0.6 + 1e-9, 0.02), 10).tolist())

#: The general families of the cross-check (scenario 1): sizes 0.3-0.9 l, torque
#: ratios 0.5-3, offsets -0.6 to 0.6 l (both signs: not every family is mirror-symmetric).
FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("palm", "the paper's hand on a palm 0.3 l wide, circles of radius SIZE", _palm_hand,
           _SIZES, _RATIOS, _OFFSETS),
    Family("ellipse0", "the paper's hand, ellipses of semi-axes SIZE x 0.6 SIZE, major axis along x",
           _ellipse(0.0), _SIZES, _RATIOS, _OFFSETS),
    Family("ellipse45", "the paper's hand, ellipses of semi-axes SIZE x 0.6 SIZE turned 45 deg",
           _ellipse(45.0), _SIZES, _RATIOS, _OFFSETS),
    Family("ellipse90", "the paper's hand, ellipses of semi-axes SIZE x 0.6 SIZE, major axis along y",
           _ellipse(90.0), _SIZES, _RATIOS, _OFFSETS),
    Family("square", "the paper's hand, squares of half-diagonal SIZE, sides along x and y", _square,
           _SIZES, _RATIOS, _OFFSETS),
    Family("asymmetric", "finger 1 the paper's, finger 2 rest 35/30 deg, links 1/0.8 l, "
           "stiffnesses 1/0.6 k1; circles of radius SIZE", _asymmetric, _SIZES, _RATIOS, _OFFSETS),
    Family("three_link", "two 3-link fingers, rest 25/30/30 deg, links 0.7/0.7/0.6 l, unit stiffnesses, "
           "one torque ratio at both distal joints; circles of radius SIZE", _three_link,
           _SIZES, _RATIOS, _OFFSETS),
)}
#: The paper's grid as a family name (circles, the paper's hand, Section 2.3's grid).
PAPER = "paper"


@dataclass(frozen=True)
class Cell:
    """One grid cell: object radius r [l], offset x_c [l], torque ratio [-]."""

    radius: float
    offset: float
    torque_ratio: float


def paper_grid() -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The paper's grid (Section 2.3): r/l 0.1-0.9, x_c/l step 0.0025, tau_r/k_r 0.1-3 step 0.05."""
    r, x_c, ratio = np.meshgrid(paper.RADII, paper.offsets(), paper.TORQUE_RATIOS, indexing="ij")
    return r.ravel(), x_c.ravel(), ratio.ravel()


@functools.lru_cache(maxsize=8)
def _grid_outcomes(scenario: str, hand: HandDesign) -> NDArray[np.int8]:
    """The paper chain's outcome on every cell of :func:`paper_grid`."""
    r, x_c, ratio = paper_grid()
    return batch.grasp_batch(scenario, r, x_c, ratio, mechanics="paper", **hand.core_parameters()).outcome


@dataclass(frozen=True)
class Population:
    """The cells a sample is drawn from, with the contact engine's grasp of each (arrays over cells).

    ``size`` is the object's size [l] (the circle's radius, the family's
    size parameter), ``offset`` [l], ``torque_ratio`` [-]; ``outcome`` the
    engine's :class:`~underact.core.outcomes.Outcome` under ``contact_law``,
    ``friction_demand`` its largest ``|F_T|/F_N`` [-] up to the end, ``friction``
    the hand's mu [-].
    """

    family: str
    contact_law: str
    size: NDArray[np.float64]
    offset: NDArray[np.float64]
    torque_ratio: NDArray[np.float64]
    outcome: NDArray[np.int8]
    friction_demand: NDArray[np.float64]
    friction: float
    small: float

    def strata_keys(self) -> NDArray[np.str_]:
        """Each cell's stratum: the engine's outcome, its friction demand, its size."""
        return stratum_keys(self.outcome, self.friction_demand, self.friction, self.contact_law,
                            self.size < self.small)


#: Friction demand below which a grasp is "low demand" [-] (rubber on most objects holds it).
LOW_DEMAND = 0.3


def stratum_keys(outcome: NDArray[np.int8], demand: NDArray[np.float64], friction: float, contact_law: str,
                 small: NDArray[np.bool_]) -> NDArray[np.str_]:
    """Stratum names ``"outcome, demand bin, size bin"`` of cells (arrays of one shape).

    Demand bins under ``skin``: below :data:`LOW_DEMAND`, at or above it
    with every contact sticking, and ``slid`` (the demand reached ``friction``:
    a contact slid). Under ``creep`` every contact slides on a frictionless
    skin, so there is one bin.
    """
    names = np.array([Outcome(int(o)).name.lower() for o in range(max(Outcome) + 1)], dtype=object)
    if contact_law == "creep":
        bins = np.full(outcome.shape, "frictionless", dtype=object)
    else:
        slid = demand >= friction * (1.0 - 1e-9)
        bins = np.where(slid, "slid", np.where(demand < LOW_DEMAND, f"demand<{LOW_DEMAND:g}",
                                               f"demand>={LOW_DEMAND:g}")).astype(object)
    size = np.where(small, "small", "large").astype(object)
    return (names[outcome.astype(int)] + ", " + bins + ", " + size).astype(str)


@functools.lru_cache(maxsize=8)
def paper_population(scenario: str, hand: HandDesign, contact_law: str) -> Population:
    """The paper's grid cells that reach actuation under the chain (proximal first contact),
    with the contact engine's grasps under ``contact_law``."""
    r, x_c, ratio = paper_grid()
    live = np.flatnonzero(~np.isin(_grid_outcomes(scenario, hand), NOT_SIMULATED))
    res = batch.grasp_batch(scenario, r[live], x_c[live], ratio[live], mechanics="contacts",
                            contact_law=contact_law, **hand.core_parameters())
    assert isinstance(res, EngineBatch)
    demand = np.asarray(res.friction_demand, dtype=float)
    return Population(PAPER, contact_law, r[live], x_c[live], ratio[live], res.outcome, demand,
                      hand.friction, 0.5)


@functools.lru_cache(maxsize=16)
def family_population(name: str, contact_law: str) -> Population:
    """Every cell of family ``name`` (:data:`FAMILIES`) that the hand touches
    (not a miss, not the palm first), with the contact engine's grasps."""
    family = _family(name)
    size, ratio, offset, outcome, demand = [], [], [], [], []
    mu = math.nan
    for a in family.sizes:
        for rho in family.torque_ratios:
            hand, shape = family.build(a, rho)
            model = as_hand(hand)
            mu = model.friction
            h, base, rhos = model.core_arrays()
            res = core_hand.hand_batch("1", h, base, rhos, shape.kind, shape.params, np.array(family.offsets),
                                       contact_law=contact_law, **model.engine_options())
            keep = ~np.isin(res.first_feature, (core_hand.NO_CONTACT, core_hand.PALM))
            size.append(np.full(keep.sum(), a))
            ratio.append(np.full(keep.sum(), rho))
            offset.append(np.array(family.offsets)[keep])
            outcome.append(res.outcome[keep])
            demand.append(res.friction_demand[keep])
    return Population(name, contact_law, np.concatenate(size), np.concatenate(offset), np.concatenate(ratio),
                      np.concatenate(outcome).astype(np.int8), np.concatenate(demand), mu, family.small)


def _family(name: str) -> Family:
    if name not in FAMILIES:
        raise InvalidParameterError("family", name, f"one of {', '.join((PAPER, *FAMILIES))}")
    return FAMILIES[name]


@dataclass(frozen=True)
class Stratum:
    """Cells of one stratum: its name, grid count, drawn count."""

    key: str
    grid_cells: int
    drawn: int

    @property
    def weight(self) -> float:
        """Grid cells each drawn cell stands for."""
        return self.grid_cells / self.drawn if self.drawn else math.nan

    @property
    def success(self) -> bool:
        """Whether the stratum's cells are successes of the model that defines the strata."""
        return self.key.split(",")[0] == "success"


def _equal_shares(pools: dict[str, int], count: int) -> dict[str, int]:
    """``count`` draws shared equally among ``pools`` (name: size); a pool smaller
    than its share is taken whole and the rest shared among the others."""
    share = dict.fromkeys(pools, 0)
    left = count
    while left > 0 and any(share[k] < pools[k] for k in pools):
        open_ = [k for k in pools if share[k] < pools[k]]
        each = max(left // len(open_), 1)
        for k in open_:
            add = min(each, pools[k] - share[k], left)
            share[k] += add
            left -= add
    return share


#: Smallest share of a sample drawn from the model's successes.
MIN_SUCCESS_SHARE = 1.0 / 3.0


def stratum_shares(pools: dict[str, int], count: int, success: Iterable[str],
                   min_success_share: float = MIN_SUCCESS_SHARE) -> dict[str, int]:
    """Draws per stratum: equal shares, with at least ``min_success_share`` of
    ``count`` from the ``success`` strata (as far as they have cells).

    The success strata get ``max(ceil(min_success_share count), their equal
    share)``, shared equally among them; the others the rest, shared equally;
    what a group cannot take goes to the other.
    """
    ok = [k for k in pools if k in set(success)]
    rest = [k for k in pools if k not in set(ok)]
    count = min(count, sum(pools.values()))
    equal = _equal_shares(pools, count)
    want = max(math.ceil(min_success_share * count), sum(equal[k] for k in ok))
    n_ok = min(want, sum(pools[k] for k in ok))
    n_rest = min(count - n_ok, sum(pools[k] for k in rest))
    n_ok = min(count - n_rest, sum(pools[k] for k in ok))
    return _equal_shares({k: pools[k] for k in ok}, n_ok) | _equal_shares({k: pools[k] for k in rest}, n_rest)


def draw_stratified(keys: NDArray[np.str_], count: int, seed: int,
                    min_success_share: float = MIN_SUCCESS_SHARE) -> tuple[NDArray[np.intp], list[Stratum]]:
    """Draw ``count`` cells stratified by ``keys`` (:func:`stratum_shares`; a key
    starting ``success,`` is a success stratum). Deterministic for a seed.

    Returns the drawn cells' indices (grouped by stratum, sorted within) and
    the strata with their grid and drawn counts.
    """
    if count < 1:
        raise InvalidParameterError("sample", count, "an integer >= 1")
    names, counts = np.unique(keys, return_counts=True)
    pools = {str(k): int(c) for k, c in zip(names, counts, strict=True)}
    share = stratum_shares(pools, count, [k for k in pools if k.split(",")[0] == "success"], min_success_share)
    rng = np.random.default_rng(seed)
    picked = [np.sort(rng.choice(np.flatnonzero(keys == k), share[k], replace=False)) for k in pools]
    strata = [Stratum(k, pools[k], share[k]) for k in pools]
    return np.concatenate(picked).astype(np.intp), strata


def stratified_cells(count: int, seed: int, scenario: str = "1", hand: HandDesign | None = None,
                     outcomes: Iterable[Outcome] | None = None,
                     contact_law: str | None = None) -> tuple[list[Cell], list[str], list[Stratum]]:
    """Draw ``count`` cells of the paper's grid, stratified.

    Only cells that reach actuation under the chain are drawn (the engine
    ramp starts from a proximal first contact; miss, distal first contact and
    base contact end before it). With ``contact_law`` the strata are the
    contact engine's outcome under that law, its friction demand and the
    object's size (:func:`stratum_keys`), at least a third of the cells
    engine successes; without it, the paper chain's outcomes (or
    ``outcomes`` only), each an equal share. Deterministic for a seed.
    Returns the cells, their strata's names and the strata.
    """
    hand = hand or HandDesign()
    r, x_c, ratio = paper_grid()
    if contact_law is not None:
        pop = paper_population(scenario, hand, check_option("contact_law", contact_law))
        keys = pop.strata_keys()
        idx, strata = draw_stratified(keys, count, seed)
        cells = [Cell(float(pop.size[i]), float(pop.offset[i]), float(pop.torque_ratio[i])) for i in idx]
        return cells, [str(keys[i]) for i in idx], strata
    code = _grid_outcomes(scenario, hand)
    wanted = [o for o in Outcome if o not in NOT_SIMULATED] if outcomes is None else list(outcomes)
    live = np.flatnonzero(np.isin(code, wanted))
    names = np.array([Outcome(int(c)).name.lower() for c in code[live]])
    if count < 1:
        raise InvalidParameterError("sample", count, "an integer >= 1")
    pools = {Outcome(o).name.lower(): int(np.sum(names == Outcome(o).name.lower())) for o in wanted}
    pools = {k: v for k, v in pools.items() if v}
    share = _equal_shares(pools, count)
    rng = np.random.default_rng(seed)
    cells, strata_of = [], []
    for k in pools:
        for i in np.sort(rng.choice(live[names == k], share[k], replace=False)):
            cells.append(Cell(float(r[i]), float(x_c[i]), float(ratio[i])))
            strata_of.append(k)
    return cells, strata_of, [Stratum(k, pools[k], share[k]) for k in pools]


# --- Running the cells in MuJoCo ------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """One grasp to run in MuJoCo: the hand, the object and its offset [l]."""

    hand: HandLike
    obj: ObjectLike
    offset: float | None = None


def _engine_task(args: tuple[Case, str, RampSettings, MujocoSettings]) -> EngineGrasp:
    case, scenario, ramp, settings = args
    return run_engine(case.hand, case.obj, scenario, offset=case.offset, ramp=ramp, settings=settings).grasp


def engine_grasps(cases: Sequence[Case | Cell], scenario: str = "1", hand: HandDesign | None = None, *,
                  ramp: RampSettings | None = None, settings: MujocoSettings | None = None,
                  jobs: int = 2, progress: bool | None = None, label: str = "MuJoCo") -> list[EngineGrasp]:
    """Run every case in the engine (:func:`run_engine`), on ``jobs`` processes.

    A :class:`Cell` is the paper's hand (``hand``, default
    :class:`HandDesign`, at the cell's torque ratio) and a circle.
    """
    from tqdm.auto import tqdm

    _require_mujoco()
    base = hand or HandDesign()
    tasks = [(c if isinstance(c, Case) else Case(replace(base, torque_ratio=c.torque_ratio),
                                                 GraspObject(c.radius, c.offset)),
              scenario, ramp or RampSettings(), settings or MujocoSettings()) for c in cases]
    show = sys.stderr.isatty() if progress is None else progress
    with tqdm(total=len(tasks), unit="grasp", file=sys.stderr, disable=not show, desc=label) as bar:
        if jobs <= 1:
            out = []
            for t in tasks:
                out.append(_engine_task(t))
                bar.update()
            return out
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            out = []
            for g in pool.map(_engine_task, tasks, chunksize=1):
                out.append(g)
                bar.update()
            return out


# --- Statistics -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Confusion:
    """2 x 2 counts of a yes/no judgement: model (rows) against engine (columns)."""

    both: int  #: model yes, engine yes
    model_only: int  #: model yes, engine no
    engine_only: int  #: model no, engine yes
    neither: int  #: model no, engine no

    @classmethod
    def of(cls, model: Sequence[bool], engine: Sequence[bool]) -> Confusion:
        """Count the pairs."""
        m, e = np.asarray(model, dtype=bool), np.asarray(engine, dtype=bool)
        return cls(int(np.sum(m & e)), int(np.sum(m & ~e)), int(np.sum(~m & e)), int(np.sum(~m & ~e)))

    @property
    def total(self) -> int:
        """Number of cells."""
        return self.both + self.model_only + self.engine_only + self.neither

    @property
    def agreement(self) -> float:
        """Fraction of cells on which model and engine agree."""
        return (self.both + self.neither) / self.total if self.total else math.nan

    @property
    def iou(self) -> float:
        """Overlap of the two yes-sets on the sample, ``|both| / |either|`` (NaN if neither has one)."""
        either = self.both + self.model_only + self.engine_only
        return self.both / either if either else math.nan


def weighted_iou(model: ArrayLike, engine: ArrayLike, weight: ArrayLike) -> float:
    """The overlap of two success sets estimated for the grid [-].

    ``sum(w [model and engine]) / sum(w [model or engine])`` over the drawn
    cells, each weighted by the grid cells it stands for (its stratum's grid
    count over its draws): the ratio of the two estimated set sizes. NaN when
    neither set has a drawn cell.
    """
    m, e, w = np.asarray(model, dtype=bool), np.asarray(engine, dtype=bool), np.asarray(weight, dtype=float)
    either = float(np.sum(w * (m | e)))
    return float(np.sum(w * (m & e))) / either if either else math.nan


def bootstrap_iou(model: ArrayLike, engine: ArrayLike, strata: ArrayLike, weight: ArrayLike, *,
                  resamples: int = 2000, level: float = 0.95, seed: int = 0) -> tuple[float, float]:
    """Confidence interval of :func:`weighted_iou` by a stratified bootstrap.

    Each resample draws, within every stratum, as many cells as were drawn
    there, with replacement, and keeps the strata's weights; the interval is
    the ``(1 - level)/2`` and ``(1 + level)/2`` percentiles of the resampled
    overlaps (resamples in which neither set has a cell are left out).
    """
    m, e = np.asarray(model, dtype=bool), np.asarray(engine, dtype=bool)
    s, w = np.asarray(strata), np.asarray(weight, dtype=float)
    rng = np.random.default_rng(seed)
    both, either = np.zeros(resamples), np.zeros(resamples)
    for key in np.unique(s):
        cells = np.flatnonzero(s == key)
        pick = cells[rng.integers(0, cells.size, (resamples, cells.size))]
        both += w[cells[0]] * np.sum(m[pick] & e[pick], axis=1)
        either += w[cells[0]] * np.sum(m[pick] | e[pick], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        values = both / either
    values = values[np.isfinite(values)]
    if not values.size:
        return math.nan, math.nan
    lo, hi = np.percentile(values, [50 * (1 - level), 50 * (1 + level)])
    return float(lo), float(hi)


@dataclass(frozen=True)
class Overlap:
    """Estimated overlap (IoU) of the model's and MuJoCo's success sets on the grid, with its interval."""

    estimate: float  #: weighted to the grid [-]
    low: float  #: lower end of the confidence interval [-]
    high: float  #: upper end [-]
    raw: float  #: on the drawn cells, unweighted [-]
    level: float = 0.95


# --- Naming the disagreements ---------------------------------------------------------------

#: Within this fraction of the force limit, success against force_limit is "at the force limit".
LIMIT_BAND = 0.02


def disagreement_class(model: dict[str, Any], engine: dict[str, Any]) -> str:
    """The class of a disagreement on success between the model and MuJoCo.

    ``model`` and ``engine`` are a row's entries (outcome, forces, links,
    end progress; MuJoCo's events and ramp end). The first rule that holds
    names it:

    1. both enveloped, one within :data:`LIMIT_BAND` of the force limit:
       ``at the force limit (within 2 %)``; both enveloped otherwise:
       ``force: model X -> MuJoCo Y``;
    2. the model envelops after MuJoCo's actuation ended:
       ``model envelops after MuJoCo's end of actuation``;
    3. a fingertip on one side only: ``tip contact in MuJoCo: model X`` or
       ``tip contact in the model: MuJoCo Y``;
    4. the same links loaded at the end, one side enveloped, the other not:
       ``same contacts, enveloped in MuJoCo only (a gap at 180 deg)`` (or in
       the model only): the largest gap between the contact normals is at
       the 180 deg of the envelopment rule;
    5. the model succeeds, MuJoCo ends not enveloped after a link the model
       keeps lifted off: ``model success, MuJoCo link-k lift-off -> no_envelope``;
    6. otherwise ``model X -> MuJoCo Y`` (the outcomes).
    """
    m, e = model["outcome"], engine["outcome"]
    wrapped = ("success", "force_limit")
    if m in wrapped and e in wrapped:
        limit = engine["force_limit"]
        forces = [f for f in (model.get("max_force"), engine["max_force"]) if f is not None]
        if any(abs(f - limit) <= LIMIT_BAND * limit for f in forces):
            return f"at the force limit (within {LIMIT_BAND:.0%})"
        return f"force: model {m} -> MuJoCo {e}"
    mujoco_end = engine["end_factor"] * engine["reference_progress"]
    end = model.get("end_progress")
    if m in wrapped and e == "no_envelope" and end is not None and end > mujoco_end * (1 + 1e-9):
        return "model envelops after MuJoCo's end of actuation"
    same = sorted(model.get("links", [])) == sorted(engine["links"])
    if same and {m, e} & set(wrapped) and {m, e} & {"no_envelope"}:
        side = "MuJoCo" if e in wrapped else "the model"
        return f"same contacts, enveloped in {side} only (a gap at 180 deg)"
    if (m == "tip_contact") != (e == "tip_contact"):
        return f"tip contact in MuJoCo: model {m}" if e == "tip_contact" else f"tip contact in the model: MuJoCo {e}"
    if m == "success" and e == "no_envelope":
        released = [int(name.split()[1]) for _, name in engine["events"] if name.endswith("release")]
        lifted = [k for k in dict.fromkeys(released) if k not in engine["links"] and k in model.get("links", [])]
        if lifted:
            return f"model success, MuJoCo link-{lifted[0]} lift-off -> no_envelope"
    return f"model {m} -> MuJoCo {e}"


# --- The cross-check --------------------------------------------------------------------------


@dataclass(frozen=True)
class CrosscheckResult:
    """A stratified cross-check under one contact law: one row per cell, the strata, the settings."""

    scenario: str
    mechanics: tuple[str, ...]
    seed: int
    hand: HandDesign | None
    ramp: RampSettings
    settings: MujocoSettings
    strata: list[Stratum]
    rows: list[dict[str, Any]]
    contact_law: str = "skin"
    family: str = PAPER
    version: str = field(default=__version__)

    def _weights(self) -> NDArray[np.float64]:
        weight = {s.key: s.weight for s in self.strata}
        return np.array([weight[row["stratum"]] for row in self.rows])

    def confusion(self, mechanics: str, judgement: str = "success", end_factor: float | None = None) -> Confusion:
        """Model (``mechanics``) against engine on ``judgement`` ("success" or "enveloped").

        ``end_factor`` (<= the ramp's) judges the engine as if actuation had
        ended earlier.
        """
        model = [row["model"][mechanics][judgement] for row in self.rows]
        engine = [_engine_judgement(row["engine"], judgement, end_factor) for row in self.rows]
        return Confusion.of(model, engine)

    def weighted_agreement(self, mechanics: str, judgement: str = "success") -> float:
        """Agreement weighted back to the whole grid (each cell by its stratum's weight)."""
        w = self._weights()
        ok = np.array([row["model"][mechanics][judgement] == _engine_judgement(row["engine"], judgement, None)
                       for row in self.rows])
        return float(np.sum(w * ok) / np.sum(w))

    def overlap(self, mechanics: str, resamples: int = 2000, level: float = 0.95) -> Overlap:
        """Estimated IoU of the success sets, weighted to the grid, with a
        stratified-bootstrap interval (:func:`bootstrap_iou`, seeded by the sample's seed)."""
        m = [row["model"][mechanics]["success"] for row in self.rows]
        e = [row["engine"]["success"] for row in self.rows]
        s = [row["stratum"] for row in self.rows]
        w = self._weights()
        lo, hi = bootstrap_iou(m, e, s, w, resamples=resamples, level=level, seed=self.seed)
        return Overlap(weighted_iou(m, e, w), lo, hi, Confusion.of(m, e).iou, level)

    def disagreements(self, mechanics: str) -> list[dict[str, Any]]:
        """Rows where the model's and the engine's success differ."""
        return [row for row in self.rows if row["model"][mechanics]["success"] != row["engine"]["success"]]

    def disagreement_classes(self, mechanics: str) -> dict[str, int]:
        """Count of disagreements by :func:`disagreement_class`."""
        out: dict[str, int] = {}
        for row in self.disagreements(mechanics):
            key = disagreement_class(row["model"][mechanics], row["engine"])
            out[key] = out.get(key, 0) + 1
        return dict(sorted(out.items(), key=lambda kv: (-kv[1], kv[0])))

    @property
    def step_checked(self) -> bool:
        """Whether every cell was also run at half the time step."""
        return bool(self.rows) and all("engine_half_step" in row for row in self.rows)

    def step_flips(self) -> list[dict[str, Any]]:
        """Rows whose MuJoCo success changes at half the time step (empty when not checked)."""
        return [row for row in self.rows
                if "engine_half_step" in row and row["engine_half_step"]["success"] != row["engine"]["success"]]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: rows with their parameters, the strata, the statistics, settings and version."""
        summary: dict[str, Any] = {}
        for m in self.mechanics:
            summary[m] = {j: asdict(self.confusion(m, j)) | {"agreement": self.confusion(m, j).agreement,
                                                            "weighted_agreement": self.weighted_agreement(m, j)}
                          for j in ("success", "enveloped")}
            summary[m]["success_iou"] = asdict(self.overlap(m))
            summary[m]["disagreement_classes"] = self.disagreement_classes(m)
        return {
            "scenario": self.scenario, "family": self.family, "contact_law": self.contact_law,
            "family_description": FAMILIES[self.family].description if self.family in FAMILIES else
            "the paper's hand and grid (Section 2.3)",
            "mechanics": list(self.mechanics), "seed": self.seed,
            "hand": None if self.hand is None else asdict(self.hand), "ramp": asdict(self.ramp),
            "mujoco": asdict(self.settings),
            "strata": [{"stratum": s.key, "grid_cells": s.grid_cells, "drawn": s.drawn} for s in self.strata],
            "statistics": summary,
            "step_check": {"checked": self.step_checked, "flips": len(self.step_flips())},
            "rows": self.rows,
            "units": "lengths in l, torques in k1, forces in k1/l",
            "underact_version": self.version, "citation": paper.CITATION,
        }


def _engine_judgement(engine: dict[str, Any], judgement: str, end_factor: float | None) -> bool:
    if end_factor is None:
        return bool(engine[judgement])
    within = engine["end_progress"] <= end_factor * engine["reference_progress"]
    return bool(engine[judgement]) and within


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _model_row(code: int, force: float, end: float, demand: float, links: tuple[int, ...]) -> dict[str, Any]:
    outcome = Outcome(int(code))
    return {"outcome": outcome.name.lower(), "success": outcome == Outcome.SUCCESS,
            "enveloped": outcome in (Outcome.SUCCESS, Outcome.FORCE_LIMIT), "max_force": _finite(force),
            "end_progress": _finite(end), "friction_demand": _finite(demand), "links": list(links)}


def _paper_models(scenario: str, cells: Sequence[Cell], hand: HandDesign, mechanics: str,
                  contact_law: str) -> list[dict[str, Any]]:
    """The model's grasp of each paper-grid cell under ``mechanics`` (the chain: the skin law only)."""
    r, x_c, ratio = (np.array([getattr(c, f) for c in cells]) for f in ("radius", "offset", "torque_ratio"))
    res = batch.grasp_batch(scenario, r, x_c, ratio, mechanics=mechanics, contact_law=contact_law,
                            **hand.core_parameters())
    nan = np.full(len(cells), math.nan)
    end = np.asarray(getattr(res, "end_progress", nan), dtype=float)
    demand = np.asarray(getattr(res, "friction_demand", nan), dtype=float)
    masks = getattr(res, "final_contacts", None)
    return [_model_row(int(res.outcome[i]), float(res.max_force[i]), float(end[i]), float(demand[i]),
                       () if masks is None else contact_links(int(masks[i]))) for i in range(len(cells))]


def _hand_model(case: Case, contact_law: str) -> dict[str, Any]:
    """The contact engine's grasp of one case of a family (scenario 1)."""
    model = as_hand(case.hand)
    shape, x_c = object_shape(case.obj, case.offset)
    assert shape is not None
    h, base, rho = model.core_arrays()
    res = core_hand.hand_batch("1", h, base, rho, shape.kind, shape.params, np.array([x_c]),
                               contact_law=contact_law, **model.engine_options())
    mask, n = int(res.final_contacts[0]), model.links
    links = tuple(k + 1 for k in range(2 * n) if mask >> k & 1)
    return _model_row(int(res.outcome[0]), float(res.max_force[0]), float(res.end_progress[0]),
                      float(res.friction_demand[0]), links)


def _half_step(ramp: RampSettings, settings: MujocoSettings) -> tuple[RampSettings, MujocoSettings]:
    """The same run at half the integration step, sampled at the same times."""
    return (replace(ramp, sample_every=2 * ramp.sample_every),
            replace(settings, timestep=0.5 * settings.timestep))


def crosscheck_sample(count: int, seed: int = 0, scenario: str = "1", mechanics: Sequence[str] = ("contacts",),
                      hand: HandDesign | None = None, *, contact_law: str = "skin", family: str = PAPER,
                      ramp: RampSettings | None = None, settings: MujocoSettings | None = None, jobs: int = 2,
                      progress: bool | None = None, step_check: bool = False,
                      outcomes: Iterable[Outcome] | None = None) -> CrosscheckResult:
    """The model's success against MuJoCo's on a stratified sample, under one contact law.

    Parameters
    ----------
    count : cells to draw (:func:`draw_stratified`: strata on the contact
        engine's outcome under ``contact_law``, its friction demand and the
        object's size; at least a third engine successes).
    family : ``"paper"`` (the paper's grid, Section 2.3, scenarios 1, 2, 2b)
        or a name of :data:`FAMILIES` (scenario 1, mechanics ``contacts``).
    mechanics : the model's mechanics judged on the cells (``paper``: the
        chain, under the skin law only).
    contact_law : the engine's law; MuJoCo runs in the regime that matches it
        (:func:`mujoco_regime`).
    ramp : default :class:`RampSettings`; for a family the ramp ends at the
        contact engine's end of actuation (``end_factor`` 1 of it).
    step_check : also run every cell at half the time step (its outcome in
        ``engine_half_step``; :meth:`CrosscheckResult.step_flips`).
    outcomes : stratify by the paper chain's outcome instead, these only
        (the side-contact survey).

    The model's outcomes are computed first, so an unavailable mechanics
    fails before any MuJoCo run.
    """
    check_option("scenario", scenario)
    law = check_option("contact_law", contact_law)
    mechanics = tuple(check_option("mechanics", m) for m in mechanics)
    settings = mujoco_regime(law, settings)
    if family == PAPER:
        if scenario not in ENGINE_SCENARIOS:
            raise InvalidParameterError("scenario", scenario, f"one of {', '.join(ENGINE_SCENARIOS)}")
        if law != "skin" and "paper" in mechanics:
            raise InvalidParameterError("mechanics", ",".join(mechanics),
                                        "contacts under the creep law (the paper's chain has the skin only)")
        hand = hand or HandDesign()
        ramp = ramp or RampSettings()
        cells, strata_of, strata = stratified_cells(count, seed, scenario, hand, outcomes,
                                                    None if outcomes is not None else law)
        models = {m: _paper_models(scenario, cells, hand, m, law) for m in mechanics}
        cases: list[Case | Cell] = list(cells)
        params = [{"radius": c.radius, "size": c.radius, "offset": c.offset, "torque_ratio": c.torque_ratio}
                  for c in cells]
    else:
        fam = _family(family)
        if scenario != "1":
            raise InvalidParameterError("scenario", scenario, f"1 for the family {family}")
        if mechanics != ("contacts",):
            raise InvalidParameterError("mechanics", ",".join(mechanics), f"contacts for the family {family}")
        ramp = ramp or RampSettings(end_factor=1.0)
        pop = family_population(family, law)
        keys = pop.strata_keys()
        idx, strata = draw_stratified(keys, count, seed)
        strata_of = [str(keys[i]) for i in idx]
        cases = []
        for i in idx:
            h, shape = fam.build(float(pop.size[i]), float(pop.torque_ratio[i]))
            cases.append(Case(h, shape, float(pop.offset[i])))
        models = {"contacts": [_hand_model(c, law) for c in cases if isinstance(c, Case)]}
        params = [{"size": float(pop.size[i]), "offset": float(pop.offset[i]),
                   "torque_ratio": float(pop.torque_ratio[i])} for i in idx]
        hand = None
    grasps = engine_grasps(cases, scenario, hand, ramp=ramp, settings=settings, jobs=jobs, progress=progress,
                           label=f"MuJoCo {family} {law}")
    half: list[EngineGrasp] = []
    if step_check:
        ramp2, settings2 = _half_step(ramp, settings)
        half = engine_grasps(cases, scenario, hand, ramp=ramp2, settings=settings2, jobs=jobs, progress=progress,
                             label=f"MuJoCo {family} {law}, half step")
    rows = []
    for i, (p, stratum, g) in enumerate(zip(params, strata_of, grasps, strict=True)):
        row = p | {"stratum": stratum, "model": {m: models[m][i] for m in models},
                   "engine": g.to_dict() | {"success": g.success, "enveloped": g.enveloped}}
        if half:
            row["engine_half_step"] = half[i].to_dict() | {"success": half[i].success,
                                                           "enveloped": half[i].enveloped}
        rows.append(row)
    return CrosscheckResult(scenario, mechanics, seed, hand, ramp, settings, strata, rows, law, family)


def side_contact_survey(count: int = 24, seed: int = 0, hand: HandDesign | None = None,
                        **kwargs: Any) -> CrosscheckResult:
    """:func:`crosscheck_sample` on the cells the paper's chain ends in ``side_contact``
    (scenario 1, the chain and the skin law): how such grasps end in MuJoCo under the
    first-envelopment rule."""
    return crosscheck_sample(count, seed, "1", ("paper",), hand, outcomes=[Outcome.SIDE_CONTACT], **kwargs)
