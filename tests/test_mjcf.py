"""The one MJCF builder: loads in MuJoCo, free fingers settle where the model says."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from underact.cli import app
from underact.design import GraspObject, HandDesign
from underact.errors import InvalidParameterError
from underact.mjcf import hand_mjcf, hardware_of, pulley_radii, write_mjcf

mujoco = pytest.importorskip("mujoco")

HAND = HandDesign(rest_angles=(30.0, 40.0), torque_ratio=1.7, stiffness_ratio=0.6, friction=1.5)


def _settle(model, tensions, steps=4000):  # type: ignore[no-untyped-def]
    data = mujoco.MjData(model)
    data.ctrl[:] = tensions
    mujoco.mj_step(model, data, steps)
    return data


@pytest.mark.parametrize("link_length", [None, 0.05])
@pytest.mark.parametrize("scenario", ["1", "2"])
def test_file_loads_with_one_motor_per_tendon(tmp_path, link_length, scenario):
    path = write_mjcf(tmp_path / "hand.xml", HAND, GraspObject(0.4, 0.1), scenario, link_length=link_length)
    model = mujoco.MjModel.from_xml_path(str(path))
    tendons = 1 if scenario == "1" else 2
    assert (model.njnt, model.ntendon, model.nu) == (4, tendons, tendons)
    assert model.ngeom == 5  # four links and the object
    # qpos0 is the rest shape: the joint positions are the paper's angles.
    phi1, phi2 = HAND.rest_radians
    np.testing.assert_allclose(model.qpos0, [phi1, phi2, phi1, phi2])


@pytest.mark.parametrize("link_length", [None, 0.05])
def test_free_fingers_settle_at_the_model_angles(link_length):
    """Free fingers (no object): a tendon tension T gives tau1 = T r1 and
    tau2 = T r2 = tau_r tau1, so psi1 = phi1 + tau1/k1 and psi2 = phi2 +
    tau2/k2 = phi2 + (tau_r/k_r) tau1/k1 (Section 2.1); the deflections agree
    to 1 % (static equilibrium: the only error is the settling left after
    4 s, about 100 damping times)."""
    hw = hardware_of(HAND, link_length)
    r1, _ = pulley_radii(HAND, hw)
    taus = np.array([0.3, 0.5]) * hw.proximal_stiffness  # finger 1, finger 2 [N m or k1]
    model = mujoco.MjModel.from_xml_string(hand_mjcf(HAND, None, "2", link_length=link_length))
    data = _settle(model, taus / r1)
    phi1, phi2 = HAND.rest_radians
    for finger, tau in enumerate(taus):
        deflection = data.qpos[2 * finger: 2 * finger + 2] - (phi1, phi2)
        expected = (tau / hw.proximal_stiffness, HAND.torque_ratio * HAND.stiffness_ratio * tau / hw.distal_stiffness)
        np.testing.assert_allclose(deflection, expected, rtol=0.01)


def test_one_tendon_gives_equal_proximal_torques():
    """Scenario 1's single tendon spans both fingers: both close alike."""
    hw = hardware_of(HAND)
    r1, _ = pulley_radii(HAND, hw)
    model = mujoco.MjModel.from_xml_string(hand_mjcf(HAND, None, "1"))
    data = _settle(model, [0.4 / r1])
    np.testing.assert_allclose(data.qpos[:2], data.qpos[2:], atol=1e-9)
    assert data.qpos[0] - HAND.rest_radians[0] == pytest.approx(0.4, rel=0.01)


def test_si_file_is_the_scaled_unit_file():
    """Lengths scale by l, torques by k1, masses by k1/l^2, time is unchanged:
    the same scaled tension gives the same joint angles at every instant."""
    length, k1 = 0.05, 0.2
    unit = mujoco.MjModel.from_xml_string(hand_mjcf(HAND, GraspObject(0.4, 0.1), "1"))
    si = mujoco.MjModel.from_xml_string(hand_mjcf(HAND, GraspObject(0.4, 0.1), "1", link_length=length,
                                                  proximal_stiffness=k1))
    r1_unit, _ = pulley_radii(HAND, hardware_of(HAND))
    r1_si, _ = pulley_radii(HAND, hardware_of(HAND, length, k1))
    a = _settle(unit, [0.6 / r1_unit], steps=1500)
    b = _settle(si, [0.6 * k1 / r1_si], steps=1500)
    np.testing.assert_allclose(a.qpos, b.qpos, atol=1e-6)
    assert a.ncon == b.ncon >= 1


def test_bad_scale_names_the_parameter():
    with pytest.raises(InvalidParameterError, match="link_length"):
        hand_mjcf(HAND, None, link_length=-1.0)
    with pytest.raises(InvalidParameterError, match="proximal_stiffness"):
        hand_mjcf(HAND, None, proximal_stiffness=0.1)
    with pytest.raises(InvalidParameterError, match="scenario"):
        hand_mjcf(HAND, None, "3")


def test_cli_export_writes_a_loadable_file(tmp_path):
    out = tmp_path / "hand.xml"
    result = CliRunner().invoke(app, ["export-mjcf", str(out), "--radius", "0.5", "--xc", "0.1",
                                      "--torque-ratio", "2", "--link-length", "0.075"])
    assert result.exit_code == 0, result.output
    model = mujoco.MjModel.from_xml_path(str(out))
    cylinder = model.geom("object")
    assert cylinder.size[0] == pytest.approx(0.075 * (0.5 - 0.004))  # shrunk by the capsule radius [m]
    assert math.isclose(model.geom("link1").size[0], 0.075 * 0.004)


def test_cli_export_bad_radius_is_one_line(tmp_path):
    result = CliRunner().invoke(app, ["export-mjcf", str(tmp_path / "h.xml"), "--radius", "3"])
    assert result.exit_code == 2
    assert "object_radius" in result.output and "Traceback" not in result.output
