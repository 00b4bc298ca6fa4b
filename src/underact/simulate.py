"""Simulate one grasp: :func:`simulate` returns a :class:`GraspResult`.

The result carries the outcome, the maximum unbalanced force, the contact
events and a quasi-static trace over the actuation, all computed by the same
batch kernels (:mod:`underact.core.analytic.chain`) that sweeps use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import __version__
from .core import engine, geometry
from .core.analytic import chain as sc
from .core.batch import CHAIN_ONLY
from .core.options import CONTACT_LAWS, DEFAULT_MECHANICS, check_option
from .core.outcomes import Outcome
from .design import GraspObject, HandDesign
from .errors import InvalidParameterError
from .parameters.dollar_howe_2011 import CITATION
from .validation import check


@dataclass(frozen=True)
class Event:
    """A contact event of the grasp sequence.

    ``progress`` and ``torques`` are in [k1]: progress is finger 2's proximal
    torque schedule variable; ``torques`` are the proximal torques
    ``(tau1/k1, tau3/k1)`` at the event.
    """

    name: str
    progress: float
    torques: tuple[float, float]


@dataclass(frozen=True)
class Trace:
    """The quasi-static state sampled along the actuation (arrays over samples).

    ``angles``: (psi1, psi2, psi3, psi4) [rad]; ``normal`` / ``tangential``:
    the contact forces ``F_N`` and ``F_T`` of links 1-4 on the object [k1/l]
    (zero without contact), ``F_N`` along the object's inward normal at the
    contact and ``F_T`` along its tangent, positive towards the link's joint
    for a contact on the link's face (the paper's convention; under the
    contact engine these are the contact's own forces, whose ``F_N`` the
    release event watches, see ``docs/model.md``); ``force``: the unbalanced
    force vector (x, y) in the hand frame [k1/l]; ``torques``: (tau1, tau3) [k1].
    """

    progress: np.ndarray
    torques: np.ndarray
    angles: np.ndarray
    normal: np.ndarray
    tangential: np.ndarray
    force: np.ndarray

    @property
    def force_magnitude(self) -> np.ndarray:
        """``|F_Ru| l/k1`` along the trace."""
        return np.linalg.norm(self.force, axis=-1)


@dataclass(frozen=True)
class GraspResult:
    """Everything :func:`simulate` found about one grasp.

    ``max_force`` is ``F_Ru l/k1`` maximised over the grasp before enclosure
    (``None`` for outcomes that end before actuation: miss, distal first
    contact, base contact). ``object_center`` is the object's centre in the
    hand frame at the start of actuation [l]; the hand's joints 1 and 3 sit at
    the origin, finger 1 towards ``+x`` when ``offset >= 0``.
    """

    scenario: str
    hand: HandDesign
    obj: GraspObject
    travel: float
    outcome: Outcome
    max_force: float | None
    first_contact: str
    object_center: tuple[float, float]
    events: tuple[Event, ...]
    trace: Trace
    side_contact: str = "fail"
    distal_force: str = "derived"
    mechanics: str = DEFAULT_MECHANICS
    #: Links (1-4) in contact at the end: the enveloping contacts, or those at the failure.
    final_contacts: tuple[int, ...] = ()
    #: The engine's tangential contact law (:data:`~underact.core.options.CONTACT_LAWS`).
    contact_law: str = CONTACT_LAWS[0]
    #: Largest ``|F_T|/F_N`` of any contact up to the end [-] (the friction the
    #: path needs; ``mu`` once a contact slid); None under the paper's chain.
    friction_demand: float | None = None
    version: str = field(default=__version__)

    @property
    def success(self) -> bool:
        """True when the object was enveloped with the force below the limit."""
        return self.outcome == Outcome.SUCCESS

    @property
    def final_angles(self) -> np.ndarray:
        """Joint angles (psi1, psi2, psi3, psi4) [rad] at the end of the sequence."""
        return self.trace.angles[-1]

    def to_dict(self, trace: bool = True) -> dict[str, Any]:
        """A JSON-ready dictionary: outcome, success, max_force, parameters, events, trace."""
        out: dict[str, Any] = {
            "outcome": self.outcome.name.lower(),
            "success": self.success,
            "max_force": self.max_force,
            "force_limit": self.hand.force_limit,
            "first_contact": self.first_contact,
            "scenario": self.scenario,
            "final_contacts": list(self.final_contacts),
            "friction_demand": self.friction_demand,
            "parameters": {
                "object_radius": self.obj.radius,
                "object_offset": self.obj.offset,
                "torque_ratio": self.hand.torque_ratio,
                "stiffness_ratio": self.hand.stiffness_ratio,
                "rest_angles_deg": list(self.hand.rest_angles),
                "skin_stiffness": self.hand.skin_stiffness,
                "friction": self.hand.friction,
                "travel": self.travel,
                "side_contact": self.side_contact,
                "distal_force": self.distal_force,
                "mechanics": self.mechanics,
                "contact_law": self.contact_law,
            },
            "units": "lengths in l, torques in k1, forces in k1/l, angles in rad",
            "object_center": list(self.object_center),
            "events": [
                {"name": e.name, "progress": e.progress, "torques": list(e.torques)} for e in self.events
            ],
            "underact_version": self.version,
            "citation": CITATION,
        }
        if trace:
            t = self.trace
            out["trace"] = {
                "progress": t.progress.tolist(),
                "torques": t.torques.tolist(),
                "angles": t.angles.tolist(),
                "normal_force": t.normal.tolist(),
                "tangential_force": t.tangential.tolist(),
                "unbalanced_force": t.force.tolist(),
            }
        return out

    def plot(self, **kwargs: Any) -> Any:
        """Draw the grasp and its force history (see :func:`underact.figures.grasp.plot_grasp_summary`)."""
        from .figures.grasp import plot_grasp_summary

        return plot_grasp_summary(self, **kwargs)


_FAILURE_EVENTS = {
    Outcome.TIP_CONTACT: "link 4 tip touches before link 3 (failure)",
    Outcome.SIDE_CONTACT: "link 4 side touches before link 3 (failure)",
    Outcome.FOLD: "joint 4 folds onto link 3 (failure)",
}


def _events(p: sc.GraspPlan, outcome: Outcome) -> list[tuple[str, float]]:
    """Names and progress values of the contact events of a single-grasp plan."""
    s_end = float(p.s_end)
    t3 = max(float(p.tc3), 0.0)
    if outcome in _FAILURE_EVENTS:
        return [("actuation starts", 0.0), (_FAILURE_EVENTS[outcome], s_end)]
    events = [("actuation starts", 0.0)]
    if float(p.tc3) <= 0 and float(p.travel) > 0:
        events.append(("link 3 in contact after travel", 0.0))
    else:
        events.append(("link 3 contact", t3))
    if p.scenario in ("1", "1a"):
        events.append(("links 2 and 4 contact", s_end))
    else:
        events.append(("link 4 contact", float(p.t4)))
        if not bool(p.three_contact):
            events.append(("link 2 contact", s_end))
    return [(n, min(s, s_end)) for n, s in events]


def simulate(
    hand: HandDesign,
    obj: GraspObject,
    scenario: str = "1",
    travel: float = 0.0,
    samples: int = 200,
    *,
    side_contact: str = "fail",
    distal_force: str = "derived",
    mechanics: str = DEFAULT_MECHANICS,
    contact_law: str = CONTACT_LAWS[0],
) -> GraspResult:
    """Simulate one quasi-static grasp (Section 2.2).

    Parameters
    ----------
    hand : the hand design.
    obj : the object; it must fit the hand (:meth:`GraspObject.check_fits`): an
        object that misses the hand is refused, as by :func:`underact.hands.grasp`
        (neither returns the outcome ``miss``; a sweep does).
    scenario : "1", "1a", "2" or "2b" (see :mod:`underact.core.analytic.chain`).
    travel : forward travel ``y`` after first contact [l], scenario 1a only, in [0, 2].
    samples : number of trace samples over the actuation (>= 2).
    side_contact, distal_force : str
        Options of the paper's chain, see
        :func:`underact.core.analytic.chain.plan` and ``docs/model.md``.
    mechanics : "paper" (the closed-form event chain of Section 2.2) or
        "contacts" (the contact engine, :mod:`underact.core.engine`).
    contact_law : the engine's tangential contact law, "skin" (the paper's
        elastic skin, sticking inside its friction cone) or "creep" (no
        tangential force: the quasi-static limit of regularised friction);
        the paper's chain takes "skin" only (docs/model.md, "The contact law").

    Raises
    ------
    InvalidParameterError
        For a travel outside its range or outside scenario 1a, an object that
        cannot be grasped by this hand at all, a chain option with the
        contact engine, or (from the core) an unknown scenario or model option.
    """
    travel = check("travel", travel)
    if travel > 0 and scenario != "1a":
        raise InvalidParameterError("travel", travel, "0 unless scenario is 1a (the others ignore travel)")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 2:
        raise InvalidParameterError("samples", samples, "an integer >= 2")
    obj.check_fits(hand)
    check_option("mechanics", mechanics)
    check_option("contact_law", contact_law)
    params = hand.core_parameters()
    if mechanics == "contacts":
        for name, value in (("side_contact", side_contact), ("distal_force", distal_force)):
            if value != CHAIN_ONLY[name]:
                raise InvalidParameterError(name, value, f"{CHAIN_ONLY[name]} with mechanics=contacts")
        return _simulate_contacts(hand, obj, scenario, travel, params, contact_law)
    if contact_law != CONTACT_LAWS[0]:
        raise InvalidParameterError("contact_law", contact_law, f"{CONTACT_LAWS[0]} with mechanics=paper")
    p = sc.plan(scenario, obj.radius, obj.offset, hand.torque_ratio, travel=travel,
                side_contact=side_contact, distal_force=distal_force, **params)
    batch = sc.evaluate(p)
    outcome = Outcome(int(batch.outcome))
    events = _events(p, outcome) if math.isfinite(float(batch.max_force)) else []
    grid = np.linspace(0.0, float(p.s_end), samples)
    # The force peaks at an event of the kernel (chain.event_progress), some of
    # which are not named events of a failed grasp: sample them all.
    grid = np.unique(np.concatenate([grid, [s for _, s in events], sc.event_progress(p).ravel()]))
    st = sc.state(p, grid)
    ev_state = sc.state(p, np.array([s for _, s in events])) if events else None
    side = float(p.side)
    trace = Trace(progress=grid, torques=st.torques, angles=st.angles, normal=st.normal,
                  tangential=st.tangential, force=st.force)
    max_force = float(batch.max_force)
    return GraspResult(
        scenario=scenario, hand=hand, obj=obj, travel=travel, outcome=outcome,
        max_force=max_force if math.isfinite(max_force) else None,
        first_contact=geometry.FIRST_CONTACT_NAMES[int(p.first)],
        object_center=(side * float(p.x_c), float(p.y_c)),
        events=tuple(
            Event(n, float(s), (float(ev_state.torques[i, 0]), float(ev_state.torques[i, 1])))
            for i, (n, s) in enumerate(events)
        ) if ev_state is not None else (),
        trace=trace,
        side_contact=side_contact,
        distal_force=distal_force,
        mechanics=mechanics,
    )


def _event_name(code: int, finger: int, link: int, links: tuple[int, ...]) -> str:
    """Words for an engine event (links numbered 1-4 as in the paper)."""
    what = engine.EVENT_NAMES[code]
    number = 2 * finger + link + 1
    if code == engine.EV_MAKE:
        return f"link {number} contact"
    if code == engine.EV_RELEASE:
        return f"link {number} lifts off"
    if code in (engine.EV_SLIP, ):
        return f"link {number} slips"
    if code == engine.EV_ENVELOPED:
        return f"enveloped by links {', '.join(map(str, links))}"
    if code in (engine.EV_TIP, engine.EV_FOLD, engine.EV_BASE, engine.EV_END, engine.EV_NOT_CONVERGED):
        return f"{what} (failure)"
    return what


def _simulate_contacts(hand: HandDesign, obj: GraspObject, scenario: str, travel: float,
                       params: dict[str, Any], contact_law: str) -> GraspResult:
    """:func:`simulate` under the contact engine: its accepted states are the trace
    (``samples`` does not apply: see :func:`underact.core.engine.trace_grasp`)."""
    kw = {k: params[k] for k in ("stiffness_ratio", "skin_stiffness", "friction", "force_limit")}
    run = engine.trace_grasp(scenario, obj.radius, obj.offset, hand.torque_ratio,
                             rest1=params["rest1"], rest2=params["rest2"], travel=travel,
                             contact_law=contact_law, **kw)
    side = 1.0 if obj.offset >= 0 else -1.0
    outcome = Outcome(run.outcome)
    first = geometry.FIRST_CONTACT_NAMES[run.first_contact]
    if outcome == Outcome.MISS:
        empty = np.empty((0,))
        return GraspResult(scenario=scenario, hand=hand, obj=obj, travel=travel, outcome=outcome,
                           max_force=None, first_contact=first, object_center=(side * run.x_c, math.nan),
                           events=(), trace=Trace(empty, np.empty((0, 2)), np.empty((0, 4)),
                                                  np.empty((0, 4)), np.empty((0, 4)), np.empty((0, 2))),
                           mechanics="contacts", contact_law=contact_law)
    rows = run.rows[run.rows[:, 0] == 1] if np.any(run.rows[:, 0] == 1) else run.rows[-1:]
    col = {name: k for k, name in enumerate(engine.TRACE_COLUMNS)}
    mirror = np.array([side, 1.0])
    angles = rows[:, col["q1"]:col["q4"] + 1]
    # Each contact's own forces, as the engine's release and slip events see them:
    # F_N along the object's normal at the contact (not the link's: at a link's
    # end, or once a skin has slid, the two differ, and the force's part along the
    # link normal can be negative while F_N is not). The engine's F_T runs along
    # the object's tangent that, for a contact on a link's face, is the link's
    # direction away from its joint: negated, it is positive towards the joint,
    # the convention of the paper's chain.
    normal = rows[:, [col[f"fn{k}"] for k in range(1, 5)]]
    tangential = -rows[:, [col[f"ft{k}"] for k in range(1, 5)]]
    trace = Trace(progress=rows[:, col["progress"]], torques=rows[:, col["tau1"]:col["tau3"] + 1],
                  angles=angles, normal=normal, tangential=tangential,
                  force=rows[:, col["fx"]:col["fy"] + 1] * mirror)
    events = []
    for code, finger, link, phase, p in run.events:
        if int(code) in (engine.EV_START, engine.EV_ROLL, engine.EV_STICK):
            continue
        name = _event_name(int(code), int(finger), int(link), run.final_contacts)
        if phase == 0 and scenario == "1a":
            name = f"{name} (during travel)"
            p = 0.0
        k = int(np.searchsorted(trace.progress, p)) if trace.progress.size else 0
        k = min(k, len(trace.progress) - 1)
        events.append(Event(name, float(p), (float(trace.torques[k, 0]), float(trace.torques[k, 1]))))
    return GraspResult(
        scenario=scenario, hand=hand, obj=obj, travel=travel, outcome=outcome,
        max_force=run.max_force, first_contact=first,
        object_center=(side * run.x_c, float(rows[-1, col["yc"]])), events=tuple(events),
        trace=trace, mechanics="contacts", final_contacts=run.final_contacts,
        contact_law=contact_law, friction_demand=run.friction_demand,
    )
