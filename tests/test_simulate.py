"""The single-grasp API: result contents, agreement with the batch engine, errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from underact.core import engine
from underact.core.analytic import chain as sc
from underact.core.options import SCENARIOS
from underact.core.outcomes import Outcome
from underact.design import GraspObject, HandDesign
from underact.errors import InvalidParameterError
from underact.simulate import simulate


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_simulate_matches_batch(scenario):
    rng = np.random.default_rng(7)
    travel = 0.05 if scenario == "1a" else 0.0
    r, x, rho = rng.uniform(0.1, 0.9, 30), rng.uniform(-0.6, 0.6, 30), rng.uniform(0.1, 3, 30)
    batch = sc.grasp_batch(scenario, r, x, rho, travel=travel)
    for i in range(30):
        res = simulate(HandDesign(torque_ratio=rho[i]), GraspObject(r[i], x[i]), scenario, travel,
                       mechanics="paper")
        assert res.outcome == batch.outcome[i]
        if np.isfinite(batch.max_force[i]):
            assert res.max_force == batch.max_force[i]
        else:
            assert res.max_force is None


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_simulate_with_the_engine_matches_its_batch(scenario):
    """A single grasp under the contact engine ends exactly as the same cell of a batch does."""
    rng = np.random.default_rng(7)
    travel = 0.05 if scenario == "1a" else 0.0
    r, x, rho = rng.uniform(0.1, 0.9, 12), rng.uniform(-0.6, 0.6, 12), rng.uniform(0.1, 3, 12)
    batch = engine.grasp_batch(scenario, r, x, rho, travel=travel)
    for i in range(12):
        res = simulate(HandDesign(torque_ratio=rho[i]), GraspObject(r[i], x[i]), scenario, travel)
        assert res.mechanics == "contacts" and res.outcome == batch.outcome[i]
        if np.isfinite(batch.max_force[i]):
            assert res.max_force == batch.max_force[i]
            assert res.trace.force_magnitude.max() == pytest.approx(res.max_force, rel=1e-12)


def test_result_contents_and_json():
    """r/l = 0.5, x_c/l = 0.2, tau_r/k_r = 1, scenario 1: link 3 touches at
    t3 = psi3cont - phi1 = 59.4575 - 25 deg = 0.601396 rad, links 2 and 4 at
    td = psi2cont - phi2 = 95.0540 - 45 deg = 0.873607 rad; the force then is
    the sum of F_N1 = td/a1 = 1.924967 and F_N3 = (td - t3)/a1 = 0.599808 along
    the two inner normals (plus tiny skin shear): |F| = 2.0693."""
    res = simulate(HandDesign(torque_ratio=1.0), GraspObject(0.5, 0.2), mechanics="paper")
    assert res.outcome == Outcome.FORCE_LIMIT and not res.success
    names = [e.name for e in res.events]
    assert names == ["actuation starts", "link 3 contact", "links 2 and 4 contact"]
    assert res.events[1].progress == pytest.approx(0.601396, rel=1e-5)
    assert res.events[2].progress == pytest.approx(0.873607, rel=1e-5)
    assert res.trace.normal[-1, 0] == pytest.approx(1.924967, rel=1e-5)
    assert res.trace.normal[-1, 2] == pytest.approx(0.599808, rel=1e-5)
    assert res.max_force == pytest.approx(2.0693, rel=1e-4)
    assert res.trace.force_magnitude.max() == pytest.approx(res.max_force)
    d = json.loads(json.dumps(res.to_dict()))
    assert {"outcome", "success", "max_force", "events", "trace", "underact_version"} <= set(d)
    assert d["outcome"] == "force_limit"


def test_simulate_errors():
    with pytest.raises(InvalidParameterError, match="scenario"):
        simulate(HandDesign(), GraspObject(0.5), scenario="3")
    with pytest.raises(InvalidParameterError, match="travel"):
        simulate(HandDesign(), GraspObject(0.5), scenario="1", travel=0.1)
    with pytest.raises(InvalidParameterError, match="travel"):
        simulate(HandDesign(), GraspObject(0.5), scenario="1a", travel=-0.1)
    with pytest.raises(InvalidParameterError, match="object_offset"):
        simulate(HandDesign(), GraspObject(0.5, 5.0))


@pytest.mark.parametrize(("radius", "offset", "torque_ratio"), [(0.5, 0.2, 1.0), (0.5, 0.2, 2.0), (0.3, 0.1, 0.5)])
def test_trace_reaches_the_maximum_force(radius, offset, torque_ratio):
    """The trace samples every kernel event, so its peak is ``max_force``, failed grasps included
    (r/l = 0.5, x_c/l = 0.2, tau_r/k_r = 2 fails by side contact after finger 1's peak at link 2 contact)."""
    res = simulate(HandDesign(torque_ratio=torque_ratio), GraspObject(radius, offset))
    assert res.max_force is not None
    assert float(res.trace.force_magnitude.max()) == pytest.approx(res.max_force, rel=1e-12)


def _link_frame(res):
    """The trace's link forces resolved along each link's inner normal and towards its joint."""
    side = 1.0 if res.obj.offset >= 0 else -1.0
    run = engine.trace_grasp(res.scenario, res.obj.radius, res.obj.offset, res.hand.torque_ratio,
                             skin_stiffness=res.hand.skin_stiffness, friction=res.hand.friction,
                             contact_law=res.contact_law)
    col = {name: k for k, name in enumerate(engine.TRACE_COLUMNS)}
    rows = run.rows[run.rows[:, 0] == 1]
    vec = rows[:, col["f1x"]:col["f4y"] + 1].reshape(-1, 4, 2) * np.array([side, 1.0])
    a = res.trace.angles
    theta = np.stack([a[:, 0], a[:, 0] + a[:, 1], a[:, 2], a[:, 2] + a[:, 3]], axis=-1)
    sign = np.array([side, side, -side, -side])
    e = np.stack([sign * np.cos(theta), np.sin(theta)], axis=-1)
    n = np.stack([-np.sin(theta) * sign, np.cos(theta)], axis=-1)
    return np.einsum("tkc,tkc->tk", vec, n), -np.einsum("tkc,tkc->tk", vec, e), rows, col


@pytest.mark.parametrize("offset", [0.2, -0.2])
def test_engine_trace_forces_are_the_contacts_own(offset):
    """Under the engine, ``trace.normal`` / ``trace.tangential`` are the contact's F_N and
    -F_T (the engine's ``fn*``, ``ft*`` columns); for contacts on the links' faces they
    agree with the link forces resolved in the link frames (tangential positive towards
    the joint, the chain's convention) up to the skin's small rotation since contact."""
    res = simulate(HandDesign(torque_ratio=1.0), GraspObject(0.5, offset))
    link_n, link_t, rows, col = _link_frame(res)
    np.testing.assert_array_equal(res.trace.normal, rows[:, [col[f"fn{k}"] for k in range(1, 5)]])
    np.testing.assert_array_equal(res.trace.tangential, -rows[:, [col[f"ft{k}"] for k in range(1, 5)]])
    scale = np.max(np.abs(res.trace.normal))
    np.testing.assert_allclose(res.trace.normal, link_n, atol=0.02 * scale)
    np.testing.assert_allclose(res.trace.tangential, link_t, atol=0.02 * scale)


def test_issue_fold_trace_reports_the_contact_force():
    """The issue's fold (tau_r/k_r 0.0011, k_s 10, r 1.2 at the centre): the trace's normal
    force is the contact's F_N, not its link-frame projection (which differs at a link's end)."""
    res = simulate(HandDesign(torque_ratio=0.0011, skin_stiffness=10), GraspObject(1.2, 0))
    _, _, rows, col = _link_frame(res)
    np.testing.assert_array_equal(res.trace.normal, rows[:, [col[f"fn{k}"] for k in range(1, 5)]])


@pytest.mark.xfail(strict=True, reason="a contact's normal force jumps through zero where its "
                   "finger snaps (a limit point of the quasi-static path), and the engine takes "
                   "the state past the jump as the event's: the fix moves default-grid results")
def test_issue_fold_trace_has_no_pulling_contact():
    """The issue's fold: no contact of the trace pulls beyond round-off."""
    res = simulate(HandDesign(torque_ratio=0.0011, skin_stiffness=10), GraspObject(1.2, 0))
    assert res.trace.normal.min() >= -1e-6
