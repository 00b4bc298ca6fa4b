"""Any two-finger hand under the contact engine: links, palm width, asymmetry, any shape.

The paper's hand (Section 2.1) is one point of this space: two fingers of two
unit links on one base joint, mirror images of each other, closing on a
circle. Here each finger has its own links (length, rest angle, joint
stiffness and the torque ratio of each distal joint), the two base joints sit
``palm_width`` apart on the palm line, and the object is any shape of
:mod:`underact.core.shapes`. The mechanics are the engine's
(:func:`underact.core.engine.grasp_kernel`); this module builds its arrays,
finds the first contact of the approach, and runs batches.

Conventions (docs/model.md, "Any hand"):

* Hand frame: the palm line is ``y = 0``, the hand's centre ``x = 0``; finger
  1's base joint at ``(+w/2, 0)`` and finger 2's at ``(-w/2, 0)``. Each finger
  is described in its own frame, finger 2's mirrored in ``x``, so equal
  parameters give mirror-image fingers.
* One tendon: the actuator torque ``tau`` [k1] drives every proximal joint
  with ``tau``; distal joint ``j`` of a finger gets ``tau_r,j tau`` with
  ``tau_r,j = rho_j k_j / k_0`` (``rho_j`` its torque ratio over stiffness
  ratio, the paper's ``tau_r/k_r``, and ``k_0`` the finger's proximal stiffness).
* The approach (Section 2.1): the object moves towards the palm along
  ``x = x_c`` until it first touches the hand in its rest shape. The grasp is
  then followed with the finger touched first as finger 1, mirroring the
  problem when finger 2 is touched first (so scenario 2 leaves the touched
  finger unactuated, as in the paper, for any hand and any ``x_c``). An object
  that first touches the palm ends as ``base_contact``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..parameters import dollar_howe_2011 as dh
from . import shapes
from .engine import (
    _LEN,
    _RATIO,
    _REST,
    _STIFF,
    END_FACTOR,
    MAX_EVENTS,
    MAX_STEP_FRACTION,
    MAX_TRACE,
    SCENARIO_CODES,
    follow_grasp,
    grasp_kernel,
    scratch,
    trace_columns,
)
from .kinematics import joints_scalar
from .options import check_option, law_friction
from .outcomes import Outcome

Array = NDArray[np.float64]

#: ``first_feature`` of a grasp whose object first touches the palm, and of a miss.
PALM = 100
NO_CONTACT = -1
#: Distance [l] from a link's end within which a first touch counts as at the end.
END_TOLERANCE = 1e-9
_MISS = int(Outcome.MISS)
_BASE = int(Outcome.BASE_CONTACT)


def hand_arrays(lengths: ArrayLike, rest: ArrayLike, stiffness: ArrayLike,
                torque_ratio: ArrayLike, palm_width: float = 0.0) -> tuple[Array, Array]:
    """The engine's arrays of a hand.

    Parameters
    ----------
    lengths : (2, n) link lengths per finger, proximal first [l].
    rest : (2, n) rest angles [rad]: the proximal link's from the palm line,
        each other link's relative to the link before it.
    stiffness : (2, n) joint stiffnesses [k1].
    torque_ratio : (2, n - 1) ``rho_j = tau_r,j / k_r,j`` of each distal joint [-].
    palm_width : distance between the two base joints [l].

    Returns
    -------
    hand : (2, n, 4) length, rest angle, stiffness and torque per unit
        actuator torque, per finger and joint.
    base : (2, 2) each finger's base ``x`` [l] and frame mirror sign.
    """
    lengths, rest, stiffness = (np.asarray(v, dtype=float) for v in (lengths, rest, stiffness))
    n = lengths.shape[1]
    rho = np.broadcast_to(np.asarray(torque_ratio, dtype=float), (2, n - 1))
    hand = np.empty((2, n, 4))
    hand[:, :, _LEN] = lengths
    hand[:, :, _REST] = rest
    hand[:, :, _STIFF] = stiffness
    hand[:, 0, _RATIO] = 1.0
    # the paper's tau_r = rho k_r with k_r = k_j / k_0 (Section 2.3)
    hand[:, 1:, _RATIO] = rho * (stiffness[:, 1:] / stiffness[:, :1])
    half = 0.5 * float(palm_width)
    return hand, np.array([[half, 1.0], [-half, -1.0]])


def end_torque(hand: Array, rho: ArrayLike) -> float:
    """Actuator torque [k1] at which actuation ends: the last free distal joint folded.

    :data:`~underact.core.engine.END_FACTOR` times the largest
    ``(pi - phi_j) k_0 / rho_j``, the torque at which distal joint ``j`` of a
    finger free of contact folds onto its link; for the paper's hand
    :func:`underact.core.engine.actuation_end`.
    """
    rho = np.broadcast_to(np.asarray(rho, dtype=float), (2, hand.shape[1] - 1))
    fold = END_FACTOR * (np.pi - hand[:, 1:, _REST]) * hand[:, :1, _STIFF] / rho
    return float(np.max(fold))


def mirrored(hand: Array, base: Array) -> tuple[Array, Array]:
    """The same hand seen in a mirror (``x -> -x``): the fingers swap places."""
    return hand[::-1].copy(), np.array([[-base[1, 0], 1.0], [-base[0, 0], -1.0]])


def shape_rows(kind: int, params: ArrayLike) -> tuple[Array, Array]:
    """The shape's parameters in each finger's frame, for the hand and its mirror image."""
    params = np.asarray(params, dtype=float)
    flipped = shapes.mirrored(kind, params)
    return np.stack([params, flipped]), np.stack([flipped, params])


@numba.njit(cache=True)
def first_touch(kind: int, sp: Array, hand: Array, base: Array, xc: float,
                joints: Array) -> tuple[float, int, int]:
    """Where the approaching object first touches the hand at rest.

    Returns ``(y_c, finger, feature)``: the object's height at first touch
    [l], the finger touched first (0 or 1; finger 1 on a tie) and the feature:
    ``2 j`` inside link ``j``, ``2 j + 1`` at its far end, :data:`PALM`, or
    :data:`NO_CONTACT` with ``y_c = -inf``.
    """
    n = hand.shape[1]
    best = -np.inf
    finger = -1
    link = -1
    for f in range(2):
        cfx = base[f, 1] * (xc - base[f, 0])
        joints_scalar(hand[f, :, _REST], hand[f, :, _LEN], joints)
        for j in range(n):
            h = shapes.first_touch_height(kind, sp[f], cfx, joints[j, 0], joints[j, 1],
                                          joints[j + 1, 0], joints[j + 1, 1])
            if h > best:
                best, finger, link = h, f, j
    width = base[0, 0] - base[1, 0]
    if width > 0.0:
        h = shapes.first_touch_height(kind, sp[0], xc - base[0, 0], -width, 0.0, 0.0, 0.0)
        if h > best:
            return h, 0, PALM
    if finger < 0:
        return best, -1, NO_CONTACT
    cfx = base[finger, 1] * (xc - base[finger, 0])
    joints_scalar(hand[finger, :, _REST], hand[finger, :, _LEN], joints)
    _, u = shapes.segment_gap(kind, sp[finger], cfx, best, joints[link, 0], joints[link, 1],
                              joints[link + 1, 0], joints[link + 1, 1])
    at_end = (1.0 - u) * hand[finger, link, _LEN] <= END_TOLERANCE
    return best, finger, 2 * link + (1 if at_end else 0)


@numba.njit(cache=True)
def _swap_fingers(mask: int, n: int) -> int:
    low = mask & ((1 << n) - 1)
    return (mask >> n) | (low << n)


@numba.njit(cache=True)
def _batch(scenario: int, kind: int, sp: Array, sp_m: Array, hand: Array, base: Array,
           hand_m: Array, base_m: Array, xc: Array, travel: float, k_s: float, mu: float,
           limit: float, t_end: float, out: Array, codes: NDArray[np.int64]) -> None:
    """Every grasp of one hand and one shape at the offsets ``xc``.

    ``out`` columns: outcome, maximum force, first-touch height, end progress,
    friction demand; ``codes`` columns: first finger, first feature, final contact mask.
    """
    n = hand.shape[1]
    joints = np.empty((n + 1, 2))
    trace = np.empty((1, 7 + 6 * n))
    events = np.empty((1, 5))
    sc = scratch(n)
    for i in range(xc.shape[0]):
        y, f, feature = first_touch(kind, sp, hand, base, xc[i], joints)
        out[i, 2] = y
        codes[i, 0], codes[i, 1], codes[i, 2] = f, feature, 0
        if feature == NO_CONTACT:
            out[i, 0], out[i, 1], out[i, 3], out[i, 4] = _MISS, np.nan, np.nan, np.nan
            continue
        if feature == PALM:
            out[i, 0], out[i, 1], out[i, 3], out[i, 4] = _BASE, 0.0, 0.0, 0.0
            continue
        if f == 0:
            res = follow_grasp(sc, scenario, kind, sp, xc[i], y, travel, hand, base, k_s, mu,
                               limit, t_end, False, trace, events, MAX_STEP_FRACTION)
            mask = res[5]
        else:
            res = follow_grasp(sc, scenario, kind, sp_m, -xc[i], y, travel, hand_m, base_m,
                               k_s, mu, limit, t_end, False, trace, events, MAX_STEP_FRACTION)
            mask = _swap_fingers(res[5], n)
        out[i, 0], out[i, 1], out[i, 3], out[i, 4] = res[0], res[1], res[2], res[9]
        codes[i, 2] = mask


@dataclass(frozen=True)
class HandBatch:
    """Grasps of one hand and one object at many offsets (arrays of the offsets' shape)."""

    outcome: NDArray[np.int8]  #: :class:`~underact.core.outcomes.Outcome` codes
    max_force: Array  #: largest unbalanced force before the end [k1/l] (NaN for a miss)
    first_finger: NDArray[np.int8]  #: finger touched first (0, 1; -1 for a miss)
    first_feature: NDArray[np.int8]  #: see :func:`first_touch`
    contact_height: Array  #: object height at first touch [l]
    end_progress: Array  #: actuator torque at the end [k1]
    final_contacts: NDArray[np.int16]  #: bit ``n f + j``: link ``j`` of finger ``f`` touches at the end
    #: largest ``|F_T|/F_N`` up to the end [-] (:attr:`~underact.core.engine.EngineBatch.friction_demand`)
    friction_demand: Array


def _checked(scenario: str, travel: float) -> tuple[int, float]:
    check_option("scenario", scenario)
    return SCENARIO_CODES[scenario], float(travel) if scenario == "1a" else 0.0


def hand_batch(scenario: str, hand: Array, base: Array, rho: ArrayLike, kind: int,
               params: ArrayLike, x_c: ArrayLike, *, skin_stiffness: float = dh.SKIN_STIFFNESS,
               friction: float = dh.FRICTION, force_limit: float = dh.FORCE_LIMIT,
               travel: float = 0.0, contact_law: str = "skin") -> HandBatch:
    """Outcome and maximum unbalanced force of one hand grasping one object at offsets ``x_c``.

    Parameters
    ----------
    scenario : "1", "1a", "2" or "2b" (:data:`~underact.core.options.SCENARIOS`).
    hand, base : :func:`hand_arrays`; ``rho`` its torque ratios (for :func:`end_torque`).
    kind, params : the object's shape and parameters (:mod:`underact.core.shapes`),
        hand frame, reference point at ``(x_c, y_c)``.
    x_c : offsets of the object from the hand's centre [l], any shape (signed:
        an asymmetric hand is not mirror-symmetric).
    skin_stiffness, friction, force_limit, travel, contact_law : as
        :func:`underact.core.engine.grasp_batch`.
    """
    code, travel = _checked(scenario, travel)
    friction = law_friction(contact_law, friction)
    x = np.asarray(x_c, dtype=float)
    flat = np.ascontiguousarray(x).ravel()
    sp, sp_m = shape_rows(kind, params)
    hand_m, base_m = mirrored(hand, base)
    out = np.empty((flat.size, 5))
    codes = np.empty((flat.size, 3), dtype=np.int64)
    _batch(code, int(kind), sp, sp_m, np.ascontiguousarray(hand), base, hand_m, base_m, flat,
           travel, float(skin_stiffness), float(friction), float(force_limit),
           end_torque(hand, rho), out, codes)
    shape = x.shape
    return HandBatch(outcome=out[:, 0].astype(np.int8).reshape(shape),
                     max_force=out[:, 1].reshape(shape),
                     first_finger=codes[:, 0].astype(np.int8).reshape(shape),
                     first_feature=codes[:, 1].astype(np.int8).reshape(shape),
                     contact_height=out[:, 2].reshape(shape),
                     end_progress=out[:, 3].reshape(shape),
                     final_contacts=codes[:, 2].astype(np.int16).reshape(shape),
                     friction_demand=out[:, 4].reshape(shape))


@dataclass(frozen=True)
class HandTrace:
    """One grasp of any hand with its path.

    ``rows``: accepted states, columns :func:`~underact.core.engine.trace_columns`
    of ``n`` links, in the frame in which the grasp was followed: when
    ``mirrored``, finger 1 of the rows is the hand's finger 2 and ``x`` is
    negated (the figures mirror it back). ``events`` as
    :class:`~underact.core.engine.EngineTrace`.
    """

    outcome: int
    max_force: float
    first_finger: int
    first_feature: int
    x_c: float  #: offset the grasp was followed at [l] (negated when ``mirrored``)
    y_c: float  #: object height at first touch [l]
    mirrored: bool
    rows: Array
    events: Array
    final_contacts: int
    friction_demand: float = float("nan")  #: as :attr:`HandBatch.friction_demand`


def hand_trace(scenario: str, hand: Array, base: Array, rho: ArrayLike, kind: int,
               params: ArrayLike, x_c: float, *, skin_stiffness: float = dh.SKIN_STIFFNESS,
               friction: float = dh.FRICTION, force_limit: float = dh.FORCE_LIMIT,
               travel: float = 0.0, contact_law: str = "skin") -> HandTrace:
    """Follow one grasp of :func:`hand_batch` and keep its path (its steps are the batch's)."""
    code, travel = _checked(scenario, travel)
    friction = law_friction(contact_law, friction)
    n = hand.shape[1]
    sp, sp_m = shape_rows(kind, params)
    joints = np.empty((n + 1, 2))
    y, f, feature = first_touch(int(kind), sp, np.ascontiguousarray(hand), base, float(x_c), joints)
    width = len(trace_columns(n))
    if feature in (NO_CONTACT, PALM):
        outcome = Outcome.MISS if feature == NO_CONTACT else Outcome.BASE_CONTACT
        none = float("nan") if feature == NO_CONTACT else 0.0
        return HandTrace(int(outcome), none, f, feature, float(x_c), y, False,
                         np.empty((0, width)), np.empty((0, 5)), 0, none)
    t_end = end_torque(hand, rho)
    flip = f == 1
    if flip:
        hand, base = mirrored(hand, base)
        sp, x_c = sp_m, -float(x_c)
    trace = np.empty((MAX_TRACE, width))
    events = np.empty((MAX_EVENTS, 5))
    out = grasp_kernel(code, int(kind), sp, float(x_c), y, travel, np.ascontiguousarray(hand),
                       base, float(skin_stiffness), float(friction), float(force_limit),
                       t_end, True, trace, events)
    mask = int(_swap_fingers(out[5], n)) if flip else int(out[5])
    return HandTrace(int(out[0]), float(out[1]), f, feature, float(x_c), y, flip,
                     trace[:out[3]].copy(), events[:out[4]].copy(), mask, float(out[9]))
