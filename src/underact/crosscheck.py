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
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import __version__
from .core import batch, geometry
from .core.analytic import chain as sc
from .core.options import check_option
from .core.outcomes import NOT_SIMULATED, Outcome
from .design import GraspObject, HandDesign, check_number
from .errors import InvalidParameterError, UnderactError
from .mjcf import MujocoSettings, hand_mjcf, hardware_of, pulley_radii
from .parameters import dollar_howe_2011 as paper

#: Links 1-4 as named in the MJCF model.
LINKS = ("link1", "link2", "link3", "link4")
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
    tip_tolerance : a distal-link contact farther than ``1 - tip_tolerance``
        [l] from its joint is on the fingertip.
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
    tip_tolerance: float = 1e-3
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


def _schedule(scenario: str, s: float, touched: dict[int, float]) -> tuple[float, float]:
    """Proximal torques (tau1, tau3) [k1] at progress ``s`` (Section 2.2).

    ``touched`` maps a link to the progress at which the engine saw it loaded
    first. Scenario 2 actuates finger 1 from finger 2's first contact, with
    either link (the paper: "until the second finger has made contact"; the
    contact engine's schedule); 2b also holds finger 2 once both its links touch.
    """
    if scenario == "1":
        return s, s
    first = min(touched.get(3, math.inf), touched.get(4, math.inf))
    tau1 = max(s - first, 0.0)
    if scenario == "2b":
        return tau1, min(s, max(touched.get(3, math.inf), touched.get(4, math.inf)))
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

    ``progress`` [k1]; ``torques``: (samples, 2) proximal torques (tau1, tau3)
    [k1]; ``angles``: (samples, 4) joint angles (psi1..psi4) [rad];
    ``normal``: (samples, 4) normal force of links 1-4 on the object [k1/l];
    ``force``: (samples, 2) total contact force on the object [k1/l].
    """

    progress: np.ndarray
    torques: np.ndarray
    angles: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    final_directions: np.ndarray  #: (k, 2) unit vectors, object centre to each loaded final contact
    grasp: EngineGrasp

    @property
    def final_links(self) -> tuple[int, ...]:
        """Links (1-4) carrying load at the last sample."""
        return self.grasp.links

    @property
    def enveloped(self) -> bool:
        """Whether the run ended with the object enveloped."""
        return self.grasp.enveloped

    def first_touch(self, link: int, threshold: float = 1e-3) -> float:
        """Proximal torque [k1] of link ``link``'s finger when the link first carries load (NaN if never)."""
        idx = np.flatnonzero(self.normal[:, link - 1] > threshold)
        return float(self.torques[idx[0], (link - 1) // 2]) if idx.size else math.nan


class _Sampler:
    """Reads the contacts of a MuJoCo state: loads per link, directions, tip loads."""

    def __init__(self, mujoco: Any, model: Any, centre: np.ndarray, radius: float, ramp: RampSettings) -> None:
        self.mujoco, self.model, self.centre, self.radius, self.ramp = mujoco, model, centre, radius, ramp
        self.links = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in LINKS]
        self.target = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "object")
        self.bodies = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"finger{n}_{part}")
                       for n in (1, 2) for part in ("proximal", "distal")]
        self.wrench = np.zeros(6)

    def read(self, data: Any) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], bool,
                                       set[int]]:
        """Normal force per link, total force on the object, loaded directions,
        tip loaded, links within the approach gap (1-4)."""
        normal, total, dirs, tip = np.zeros(4), np.zeros(2), [], False
        for c in range(data.ncon):
            con = data.contact[c]
            if self.target not in (con.geom1, con.geom2):
                continue
            geom = con.geom1 if con.geom2 == self.target else con.geom2
            link = self.links.index(geom)
            self.mujoco.mj_contactForce(self.model, data, c, self.wrench)
            world = np.asarray(con.frame).reshape(3, 3).T @ self.wrench[:3]
            normal[link] += self.wrench[0]
            total += (world if con.geom2 == self.target else -world)[:2]
            if self.wrench[0] <= self.ramp.load_threshold:
                continue
            pos = np.asarray(con.pos[:2])
            d = pos - self.centre
            dirs.append(d / np.linalg.norm(d))
            if link % 2:  # distal link: where along it, from its joint [l] (body frame: x along the link)
                body = self.bodies[link]
                axis = np.asarray(data.xmat[body]).reshape(3, 3)[:2, 0]
                along = float((pos - data.xpos[body][:2]) @ axis)
                tip |= along > 1.0 - self.ramp.tip_tolerance
        return normal, total, np.array(dirs).reshape(-1, 2), tip, self.near(data)

    def near(self, data: Any) -> set[int]:
        """Links (1-4) whose axis is within ``approach_gap`` of the object's surface."""
        centre = np.asarray(data.geom_xpos[self.links][:, :2])
        axis = np.asarray(data.geom_xmat[self.links]).reshape(-1, 3, 3)[:, :2, 2]
        along = np.clip(np.einsum("ij,ij->i", self.centre - centre, axis), -0.5, 0.5)
        clearance = np.linalg.norm(self.centre - centre - along[:, None] * axis, axis=1) - self.radius
        return {int(k) + 1 for k in np.flatnonzero(clearance < self.ramp.approach_gap)}


def run_engine(hand: HandDesign, obj: GraspObject, scenario: str = "1", *,
               ramp: RampSettings | None = None, settings: MujocoSettings | None = None,
               reference: float | None = None) -> EngineRun:
    """Pull the tendons along the scenario's schedule in MuJoCo until the grasp ends.

    The progress ``s`` [k1] rises from 0 to ``end_factor`` times the
    reference progress (default :func:`reference_progress` of the paper's
    chain), at ``rate`` while an unloaded link is near the object and at
    ``fast_rate`` otherwise (:class:`RampSettings`); the proximal torques
    follow the scenario's schedule and each tendon's tension is ``tau / r1``. At
    every sample the contacts carrying more than ``load_threshold`` are read;
    the run ends at the first of: their directions from the object centre
    envelop it (largest angular gap below pi, Section 2.2.1), a fingertip is
    loaded, a distal joint reaches pi, the end of actuation. Lengths [l],
    torques [k1], forces [k1/l].
    """
    mujoco = _require_mujoco()
    if scenario not in ENGINE_SCENARIOS:
        raise InvalidParameterError("scenario", scenario, f"one of {', '.join(ENGINE_SCENARIOS)} for the engine ramp")
    ramp = ramp or RampSettings()
    settings = settings or MujocoSettings()
    obj.check_fits(hand)
    p = sc.plan(scenario, obj.radius, obj.offset, hand.torque_ratio, **hand.core_parameters())
    if int(p.outcome) in NOT_SIMULATED:
        raise UnderactError(f"the engine ramp starts from a first contact on a proximal link; "
                            f"this grasp ends in {Outcome(int(p.outcome)).name.lower()} before actuation")
    s_ref = reference_progress(p) if reference is None else reference
    centre = np.array([obj.offset, float(p.y_c)])
    model = mujoco.MjModel.from_xml_string(hand_mjcf(hand, obj, scenario, centre=(centre[0], centre[1]),
                                                     settings=settings))
    model.actuator_ctrllimited[:] = 0  # the ramp's end bounds the tension, not the file's range
    data = mujoco.MjData(model)
    sampler = _Sampler(mujoco, model, centre, obj.radius, ramp)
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
        tau = _schedule(scenario, s, touched)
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
        angles.append(data.qpos[:4].copy())
        normals.append(normal)
        forces.append(total)
        if len(dirs) >= 3 and geometry.max_angular_gap(dirs) < np.pi:
            outcome = Outcome.SUCCESS if max_force <= hand.force_limit else Outcome.FORCE_LIMIT
            break
        if tip:
            outcome = Outcome.TIP_CONTACT
            break
        if data.qpos[1] >= np.pi or data.qpos[3] >= np.pi:
            outcome = Outcome.FOLD
            break
        magnitude.append(float(np.linalg.norm(total)))
        max_force = max(max_force, min(magnitude[-hold:]))
    grasp = EngineGrasp(outcome=outcome, end_progress=s, reference_progress=s_ref,
                        end_factor=ramp.end_factor, max_force=max_force, force_limit=hand.force_limit,
                        links=tuple(sorted(loaded)), events=tuple(events))
    return EngineRun(np.array(progress), np.array(torques).reshape(-1, 2), np.array(angles).reshape(-1, 4),
                     np.array(normals).reshape(-1, 4), np.array(forces).reshape(-1, 2), dirs, grasp)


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


def _model_outcomes(scenario: str, cells: Sequence[Cell], hand: HandDesign,
                    mechanics: str) -> batch.BatchResult:
    """The model's outcome and force of each cell under ``mechanics``."""
    r, x_c, ratio = (np.array([getattr(c, f) for c in cells]) for f in ("radius", "offset", "torque_ratio"))
    return batch.grasp_batch(scenario, r, x_c, ratio, mechanics=mechanics, **hand.core_parameters())


@functools.lru_cache(maxsize=8)
def _grid_outcomes(scenario: str, hand: HandDesign) -> NDArray[np.int8]:
    """The paper chain's outcome on every cell of :func:`paper_grid`."""
    r, x_c, ratio = paper_grid()
    return batch.grasp_batch(scenario, r, x_c, ratio, mechanics="paper", **hand.core_parameters()).outcome


@dataclass(frozen=True)
class Stratum:
    """Cells of the grid that the paper's chain ends in ``outcome``: grid count, drawn count."""

    outcome: Outcome
    grid_cells: int
    drawn: int

    @property
    def weight(self) -> float:
        """Grid cells each drawn cell stands for."""
        return self.grid_cells / self.drawn if self.drawn else math.nan


def stratified_cells(count: int, seed: int, scenario: str = "1", hand: HandDesign | None = None,
                     outcomes: Iterable[Outcome] | None = None) -> tuple[list[Cell], list[Outcome], list[Stratum]]:
    """Draw ``count`` cells of the paper's grid, stratified by the paper chain's outcome.

    Only cells that reach actuation are drawn (the engine ramp starts from a
    proximal first contact; miss, distal first contact and base contact end
    before it in both). The strata are the chain's outcomes (or ``outcomes``
    only); each gets an equal share, a stratum smaller than its share is
    taken whole and the rest shared among the others, so rare outcomes are
    represented. Deterministic for a seed. Returns the cells, their strata
    and the strata's counts (for weights back to the grid).
    """
    if count < 1:
        raise InvalidParameterError("sample", count, "an integer >= 1")
    r, x_c, ratio = paper_grid()
    code = _grid_outcomes(scenario, hand or HandDesign())
    wanted = [o for o in Outcome if o not in NOT_SIMULATED] if outcomes is None else list(outcomes)
    pools = {o: np.flatnonzero(code == o) for o in wanted}
    pools = {o: ix for o, ix in pools.items() if ix.size}
    share: dict[Outcome, int] = dict.fromkeys(pools, 0)
    left = count
    while left > 0 and any(share[o] < pools[o].size for o in pools):
        open_ = [o for o in pools if share[o] < pools[o].size]
        each = max(left // len(open_), 1)
        for o in open_:
            add = min(each, pools[o].size - share[o], left)
            share[o] += add
            left -= add
    rng = np.random.default_rng(seed)
    cells, strata_of = [], []
    for o in pools:
        for i in np.sort(rng.choice(pools[o], share[o], replace=False)):
            cells.append(Cell(float(r[i]), float(x_c[i]), float(ratio[i])))
            strata_of.append(o)
    strata = [Stratum(o, int(pools[o].size), share[o]) for o in pools]
    return cells, strata_of, strata


def _engine_task(args: tuple[HandDesign, Cell, str, RampSettings, MujocoSettings]) -> EngineGrasp:
    hand, cell, scenario, ramp, settings = args
    hand = replace(hand, torque_ratio=cell.torque_ratio)
    return run_engine(hand, GraspObject(cell.radius, cell.offset), scenario, ramp=ramp, settings=settings).grasp


def engine_grasps(cells: Sequence[Cell], scenario: str = "1", hand: HandDesign | None = None, *,
                  ramp: RampSettings | None = None, settings: MujocoSettings | None = None,
                  jobs: int = 2, progress: bool | None = None) -> list[EngineGrasp]:
    """Run every cell in the engine (:func:`run_engine`), on ``jobs`` processes."""
    from tqdm.auto import tqdm

    _require_mujoco()
    tasks = [(hand or HandDesign(), c, scenario, ramp or RampSettings(), settings or MujocoSettings())
             for c in cells]
    show = sys.stderr.isatty() if progress is None else progress
    with tqdm(total=len(tasks), unit="grasp", file=sys.stderr, disable=not show, desc="MuJoCo") as bar:
        if jobs <= 1:
            out = []
            for t in tasks:
                out.append(_engine_task(t))
                bar.update()
            return out
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            out = []
            for g in pool.map(_engine_task, tasks, chunksize=2):
                out.append(g)
                bar.update()
            return out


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


@dataclass(frozen=True)
class CrosscheckResult:
    """A stratified cross-check: one row per cell, the strata, the settings."""

    scenario: str
    mechanics: tuple[str, ...]
    seed: int
    hand: HandDesign
    ramp: RampSettings
    settings: MujocoSettings
    strata: list[Stratum]
    rows: list[dict[str, Any]]
    version: str = field(default=__version__)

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
        weight = {s.outcome.name.lower(): s.weight for s in self.strata}
        w = np.array([weight[row["stratum"]] for row in self.rows])
        ok = np.array([row["model"][mechanics][judgement] == _engine_judgement(row["engine"], judgement, None)
                       for row in self.rows])
        return float(np.sum(w * ok) / np.sum(w))

    def disagreements(self, mechanics: str) -> list[dict[str, Any]]:
        """Rows where the model's and the engine's success differ."""
        return [row for row in self.rows if row["model"][mechanics]["success"] != row["engine"]["success"]]

    def disagreement_classes(self, mechanics: str) -> dict[str, int]:
        """Count of disagreements by (model outcome -> engine outcome)."""
        out: dict[str, int] = {}
        for row in self.disagreements(mechanics):
            key = f"{row['model'][mechanics]['outcome']} -> {row['engine']['outcome']}"
            out[key] = out.get(key, 0) + 1
        return dict(sorted(out.items(), key=lambda kv: -kv[1]))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: rows with their parameters, the strata, settings and version."""
        summary = {m: {j: asdict(self.confusion(m, j)) | {"agreement": self.confusion(m, j).agreement}
                       for j in ("success", "enveloped")} for m in self.mechanics}
        return {
            "scenario": self.scenario, "mechanics": list(self.mechanics), "seed": self.seed,
            "hand": asdict(self.hand), "ramp": asdict(self.ramp), "mujoco": asdict(self.settings),
            "strata": [{"outcome": s.outcome.name.lower(), "grid_cells": s.grid_cells, "drawn": s.drawn}
                       for s in self.strata],
            "confusion": summary, "rows": self.rows,
            "units": "lengths in l, torques in k1, forces in k1/l",
            "underact_version": self.version, "citation": paper.CITATION,
        }


def _engine_judgement(engine: dict[str, Any], judgement: str, end_factor: float | None) -> bool:
    if end_factor is None:
        return bool(engine[judgement])
    within = engine["end_progress"] <= end_factor * engine["reference_progress"]
    return bool(engine[judgement]) and within


def crosscheck_sample(count: int, seed: int = 0, scenario: str = "1", mechanics: Sequence[str] = ("paper",),
                      hand: HandDesign | None = None, *, ramp: RampSettings | None = None,
                      settings: MujocoSettings | None = None, jobs: int = 2, progress: bool | None = None,
                      outcomes: Iterable[Outcome] | None = None) -> CrosscheckResult:
    """The model's success against the engine's on a stratified sample of the paper's grid.

    ``count`` cells are drawn by :func:`stratified_cells`; each mechanics'
    outcome comes from :func:`underact.core.batch.grasp_batch` (computed
    first, so an unavailable mechanics fails before any engine run); each cell
    is ramped in MuJoCo with the first-envelopment rule (:func:`run_engine`).
    """
    check_option("scenario", scenario)
    if scenario not in ENGINE_SCENARIOS:
        raise InvalidParameterError("scenario", scenario, f"one of {', '.join(ENGINE_SCENARIOS)}")
    mechanics = tuple(check_option("mechanics", m) for m in mechanics)
    hand = hand or HandDesign()
    ramp = ramp or RampSettings()
    settings = settings or MujocoSettings()
    cells, strata_of, strata = stratified_cells(count, seed, scenario, hand, outcomes)
    models = {m: _model_outcomes(scenario, cells, hand, m) for m in mechanics}
    grasps = engine_grasps(cells, scenario, hand, ramp=ramp, settings=settings, jobs=jobs, progress=progress)
    rows = []
    for i, (cell, stratum, g) in enumerate(zip(cells, strata_of, grasps, strict=True)):
        model = {}
        for m, res in models.items():
            code = Outcome(int(res.outcome[i]))
            force = float(res.max_force[i])
            model[m] = {"outcome": code.name.lower(), "success": code == Outcome.SUCCESS,
                        "enveloped": code in (Outcome.SUCCESS, Outcome.FORCE_LIMIT),
                        "max_force": force if math.isfinite(force) else None}
        rows.append({"radius": cell.radius, "offset": cell.offset, "torque_ratio": cell.torque_ratio,
                     "stratum": stratum.name.lower(), "model": model,
                     "engine": g.to_dict() | {"success": g.success, "enveloped": g.enveloped}})
    return CrosscheckResult(scenario, mechanics, seed, hand, ramp, settings, strata, rows)


def side_contact_survey(count: int = 24, seed: int = 0, hand: HandDesign | None = None,
                        **kwargs: Any) -> CrosscheckResult:
    """:func:`crosscheck_sample` on the cells the paper's chain ends in ``side_contact``
    (scenario 1): how such grasps end in the engine under the first-envelopment rule."""
    return crosscheck_sample(count, seed, "1", ("paper",), hand, outcomes=[Outcome.SIDE_CONTACT], **kwargs)
