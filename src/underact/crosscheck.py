"""Check the quasi-static model against an independent physics engine (MuJoCo).

The same hand is built as a planar MuJoCo model: capsule links with hinge
joints whose springs rest at the rest angles, motors applying the scenario-1
torque schedule (``tau1 = tau3 = T``, ``tau2 = tau4 = tau_r T``), heavy joint
damping and a slow torque ramp so the motion is quasi-static, and the object
as a fixed cylinder placed where the approaching hand first touches it. The
engine knows nothing of the paper's equations: contact events and forces come
from its own collision detection and constraint solver. :func:`compare`
reports the torques at which links 3 and 2/4 touch and the contact forces,
next to the model's.

MuJoCo is an optional dependency (``pip install "underact[physics]"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .core import geometry
from .core.analytic import chain as sc
from .core.outcomes import Outcome
from .design import GraspObject, HandDesign
from .errors import UnderactError

#: Radius of the capsule links [l]; the cylinder is shrunk by it so that the
#: link axes touch the object as the model's line links do.
LINK_RADIUS = 0.004


def _require_mujoco():  # type: ignore[no-untyped-def]
    try:
        import mujoco
    except ModuleNotFoundError:
        raise UnderactError(
            "the MuJoCo cross-check needs the optional dependency: pip install \"underact[physics]\""
        ) from None
    return mujoco


def hand_mjcf(hand: HandDesign, centre: tuple[float, float], radius: float, damping: float = 0.2) -> str:
    """MJCF text of the planar hand and a fixed cylindrical object (lengths in l, torques in k1)."""
    phi1, phi2 = hand.rest_angles
    k2 = hand.stiffness_ratio
    mu = hand.friction
    cr = LINK_RADIUS

    def finger(name: str, base_deg: float, dist_deg: float, axis: str) -> str:
        return f"""
    <body name="{name}p" euler="0 0 {base_deg}">
      <joint name="{name}1" type="hinge" axis="{axis}" stiffness="1" springref="0" damping="{damping}"/>
      <geom name="{name}_proximal" type="capsule" fromto="0 0 0 1 0 0" size="{cr}" mass="0.01"/>
      <body name="{name}d" pos="1 0 0" euler="0 0 {dist_deg}">
        <joint name="{name}2" type="hinge" axis="{axis}" stiffness="{k2}" springref="0" damping="{damping * k2}"/>
        <geom name="{name}_distal" type="capsule" fromto="0 0 0 1 0 0" size="{cr}" mass="0.01"/>
      </body>
    </body>"""

    return f"""<mujoco model="underact-hand">
  <compiler angle="degree"/>
  <option timestep="0.0005" gravity="0 0 0" cone="elliptic" noslip_iterations="20"/>
  <default>
    <geom contype="1" conaffinity="0" condim="3" friction="{mu} 0.005 0.0001" solref="0.001 1" solimp="0.99 0.999 0.0005"/>
  </default>
  <worldbody>
    <geom name="object" type="cylinder" pos="{centre[0]} {centre[1]} 0" size="{radius - cr} 0.05"
          contype="0" conaffinity="1"/>
    {finger("f1", phi1, phi2, "0 0 1")}
    {finger("f2", 180 - phi1, -phi2, "0 0 -1")}
  </worldbody>
  <actuator>
    <motor name="m1" joint="f11"/><motor name="m2" joint="f12"/>
    <motor name="m3" joint="f21"/><motor name="m4" joint="f22"/>
  </actuator>
</mujoco>"""


@dataclass(frozen=True)
class EngineRun:
    """Torque ramp simulated by the engine.

    ``torque``: proximal torque T [k1] per sample; ``normal``: (samples, 4)
    normal force of links 1-4 on the object [k1/l]; ``force``: (samples, 2)
    total contact force on the object [k1/l].
    """

    torque: np.ndarray
    normal: np.ndarray
    force: np.ndarray
    final_directions: np.ndarray  #: (k, 2) unit vectors, object centre to each final contact

    @property
    def final_links(self) -> tuple[int, ...]:
        """Links (1-4) carrying load at the end of the ramp."""
        return tuple(int(k) + 1 for k in np.flatnonzero(self.normal[-1] > 1e-3))

    @property
    def enveloped(self) -> bool:
        """Whether the final contacts envelop the object (largest gap < 180 deg)."""
        d = self.final_directions
        return bool(len(d) >= 3 and geometry.max_angular_gap(d) < np.pi)

    def first_touch(self, link: int, threshold: float = 1e-3) -> float:
        """Torque [k1] at which link ``link`` (1-4) first carries load (NaN if never)."""
        idx = np.flatnonzero(self.normal[:, link - 1] > threshold)
        return float(self.torque[idx[0]]) if idx.size else math.nan


def run_engine(hand: HandDesign, obj: GraspObject, torque_max: float, *, ramp_time: float = 40.0,
               samples: int = 400) -> EngineRun:
    """Ramp the scenario-1 torques from 0 to ``torque_max`` [k1] in MuJoCo."""
    mujoco = _require_mujoco()
    p = sc.plan("1", obj.radius, abs(obj.offset), hand.torque_ratio, **hand.core_parameters())
    model = mujoco.MjModel.from_xml_string(hand_mjcf(hand, (float(p.x_c), float(p.y_c)), obj.radius))
    data = mujoco.MjData(model)
    geoms = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n)
             for n in ("f1_proximal", "f1_distal", "f2_proximal", "f2_distal")]
    target = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "object")
    ratio = hand.torque_ratio * hand.stiffness_ratio
    steps = int(ramp_time / model.opt.timestep)
    every = max(steps // samples, 1)
    torques, normals, forces = [], [], []
    wrench = np.zeros(6)
    centre = np.array([float(p.x_c), float(p.y_c)])
    directions: list[np.ndarray] = []
    for i in range(steps):
        t = torque_max * i / steps
        data.ctrl[:] = (t, ratio * t, t, ratio * t)
        mujoco.mj_step(model, data)
        if i % every:
            continue
        normal, total = np.zeros(4), np.zeros(2)
        directions = []
        for c in range(data.ncon):
            con = data.contact[c]
            pair = {con.geom1, con.geom2}
            if target not in pair:
                continue
            link = geoms.index((pair - {target}).pop())
            mujoco.mj_contactForce(model, data, c, wrench)
            world = np.asarray(con.frame).reshape(3, 3).T @ wrench[:3]
            on_object = world if con.geom2 == target else -world
            normal[link] += wrench[0]
            total += on_object[:2]
            if wrench[0] > 1e-3:
                d = np.asarray(con.pos[:2]) - centre
                directions.append(d / np.linalg.norm(d))
        torques.append(t)
        normals.append(normal)
        forces.append(total)
    return EngineRun(np.array(torques), np.array(normals), np.array(forces),
                     np.array(directions).reshape(-1, 2))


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
    contact, no early link-4 contact), so that both events exist.
    """
    obj.check_fits(hand)
    p = sc.plan("1", obj.radius, abs(obj.offset), hand.torque_ratio, **hand.core_parameters())
    if int(p.outcome) not in (0,) or not np.isfinite(float(p.td)):
        raise UnderactError("the cross-check needs a grasp whose scenario-1 chain reaches distal contact")
    t3, td = max(float(p.tc3), 0.0), float(p.td)
    run = run_engine(hand, obj, 1.25 * td, **kwargs)
    mid = 0.5 * t3 if t3 > 0 else 0.5 * td
    k_mid = int(np.argmin(np.abs(run.torque - mid)))
    before = 0.97 * td
    k_before = int(np.argmin(np.abs(run.torque - before)))
    model_before = float(np.linalg.norm(sc.state(p, np.array([before])).force))
    model_mid = float(sc.state(p, np.array([run.torque[k_mid]])).normal[0, 0])
    return Comparison(
        link3_torque=(t3, run.first_touch(3)),
        distal_torque=(td, min(run.first_touch(2), run.first_touch(4))),
        link1_force_mid=(model_mid, float(run.normal[k_mid, 0])),
        force_before_distal=(model_before, float(np.linalg.norm(run.force[k_before]))),
    )


def side_contact_survey(count: int = 24, seed: int = 0, hand: HandDesign | None = None) -> list[dict[str, object]]:
    """Run ``count`` random scenario-1 grasps that the model ends in ``side_contact``
    through the engine, with the torque ramped well past distal contact.

    Returns one row per grasp: r, x_c, torque ratio, the links loaded at the
    end and whether they envelop the object. This is the evidence behind the
    default ``side_contact="fail"`` (docs/model.md, OPEN-QUESTIONS 4).
    """
    base = hand or HandDesign()
    rng = np.random.default_rng(seed)
    rows: list[dict[str, object]] = []
    while len(rows) < count:
        r, x_c, ratio = float(rng.choice([0.1, 0.3, 0.5, 0.7])), float(rng.uniform(0, 0.8)), float(rng.uniform(0.3, 3))
        p = sc.plan("1", r, x_c, ratio, **base.core_parameters())
        if int(p.outcome) != Outcome.SIDE_CONTACT:
            continue
        hand_i = HandDesign(base.rest_angles, ratio, base.stiffness_ratio, base.skin_stiffness,
                            base.friction, base.force_limit)
        run = run_engine(hand_i, GraspObject(r, x_c), max(3 * float(p.td), 2.0), ramp_time=20, samples=100)
        rows.append({"r": r, "x_c": x_c, "torque_ratio": ratio, "final_links": run.final_links,
                     "enveloped": run.enveloped})
    return rows
