"""The one MJCF builder: loads in MuJoCo, free fingers settle where the model says."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from underact.cli import app
from underact.core import shapes as core_shapes
from underact.design import Finger, GraspObject, Hand, HandDesign
from underact.errors import InvalidParameterError
from underact.mjcf import (
    MujocoSettings,
    hand_mjcf,
    hardware_of,
    object_centre,
    object_outline,
    pulley_radii,
    tendon_arms,
    write_mjcf,
)
from underact.objects import Circle

mujoco = pytest.importorskip("mujoco")

HAND = HandDesign(rest_angles=(30.0, 40.0), torque_ratio=1.7, stiffness_ratio=0.6, friction=1.5)
#: A palm 0.3 l wide and two different fingers (finger 2: 35/30 deg, links 1/0.8 l, k 1/0.6 k1, 1.5).
PALM = Hand((Finger((25.0, 45.0)), Finger((35.0, 30.0), (1.0, 0.8), (1.0, 0.6), (1.5,))), palm_width=0.3)
#: Two equal three-link fingers.
THREE = Hand.symmetric(Finger((25.0, 30.0, 30.0), (1.0, 0.8, 0.6), (1.0, 0.7, 0.5), (1.2, 1.5)))
#: Columns of Hand.core_arrays()[0]: length, rest angle, stiffness, torque per unit actuator torque.
LEN, REST, STIFF, RATIO = range(4)
needs_outline = pytest.mark.skipif(not hasattr(core_shapes, "outline"),
                                   reason="needs the shape outlines of underact.core.shapes")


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
    assert "--radius" in result.output and "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1


def _still(model, tensions, tol=1e-9, chunk=500, most=40_000):  # type: ignore[no-untyped-def]
    """Step with the tendon tensions held until every joint velocity is below ``tol``."""
    data = mujoco.MjData(model)
    data.ctrl[:] = tensions
    for _ in range(most // chunk):
        mujoco.mj_step(model, data, chunk)
        if np.abs(data.qvel).max() < tol:
            return data
    raise AssertionError(f"still moving after {most} steps: {np.abs(data.qvel).max():.3g}")


def test_closed_form_of_the_free_fingers():
    """The model's free finger (core.engine): tau_j = tau tau_r,j balances k_j (q_j - rest_j).
    For THREE, tau_r = (1, 1.2 x 0.7, 1.5 x 0.5) = (1, 0.84, 0.75), so at tau = 0.4 k1
    the deflections are 0.4, 0.4 x 0.84 / 0.7 = 0.48 and 0.4 x 0.75 / 0.5 = 0.6 rad."""
    arrays, _, _ = THREE.core_arrays()
    np.testing.assert_allclose(0.4 * arrays[:, :, RATIO] / arrays[:, :, STIFF], [[0.4, 0.48, 0.6]] * 2)


@pytest.mark.parametrize("link_length", [None, 0.05])
@pytest.mark.parametrize("hand", [PALM, THREE], ids=["palm-asymmetric", "three-link"])
def test_any_hand_loads_and_free_fingers_settle_at_the_model_angles(tmp_path, hand, link_length):
    """No object, the one tendon pulled to the actuator torque tau = 0.4 k1
    (tension tau k1 / r1, as the cross-check's ramp): every joint settles at
    q_j = rest_j + tau tau_r,j / k_j (Hand.core_arrays), within 1 % of the
    deflection (run until the joint velocities vanish)."""
    path = write_mjcf(tmp_path / "hand.xml", hand, None, "1", link_length=link_length)
    model = mujoco.MjModel.from_xml_path(str(path))
    n = hand.links
    assert (model.njnt, model.ntendon, model.nu) == (2 * n, 1, 1)
    arrays, _, _ = hand.core_arrays()
    np.testing.assert_allclose(model.qpos0, arrays[:, :, REST].ravel())
    hw = hardware_of(hand, link_length)
    r1, _ = pulley_radii(hand, hw)
    tau = 0.4
    data = _still(model, [tau * hw.proximal_stiffness / r1])
    deflection = data.qpos.reshape(2, n) - arrays[:, :, REST]
    np.testing.assert_allclose(deflection, tau * arrays[:, :, RATIO] / arrays[:, :, STIFF], rtol=0.01)


def test_one_tendon_per_finger_of_an_asymmetric_hand():
    """Scenario 2: each finger's own tendon at its own tension; finger 2's distal
    joint gets tau_r = 1.5 x 0.6 = 0.9 times its proximal torque."""
    model = mujoco.MjModel.from_xml_string(hand_mjcf(PALM, None, "2"))
    arms = tendon_arms(PALM, hardware_of(PALM))
    np.testing.assert_allclose(arms[:, 1] / arms[:, 0], [1.0, 0.9])
    taus = np.array([0.3, 0.5])
    data = _still(model, taus / arms[0, 0])
    arrays, _, _ = PALM.core_arrays()
    expected = taus[:, None] * arrays[:, :, RATIO] / arrays[:, :, STIFF]
    np.testing.assert_allclose(data.qpos.reshape(2, 2) - arrays[:, :, REST], expected, rtol=0.01)


@pytest.mark.parametrize("link_length", [None, 0.05])
def test_rest_shape_palm_and_first_touch(link_length):
    """At rest the fingertips are the Hand's (base joints at +-w/2, finger 2
    mirrored, its links 1 and 0.8 l); the circle sits where the model's
    approach first touches it: on link 1 (capsule-to-cylinder distance 0, the
    cylinder shrunk by the capsule radius) and clear of every other link."""
    length = 1.0 if link_length is None else link_length
    model = mujoco.MjModel.from_xml_string(hand_mjcf(PALM, Circle(0.5), offset=0.1,
                                                     link_length=link_length))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for f, tip in enumerate(PALM.tips()):
        body = model.body(f"finger{f + 1}_distal").id
        end = data.xpos[body][:2] + data.xmat[body].reshape(3, 3)[:2, 0] * PALM.fingers[f].link_lengths[1] * length
        np.testing.assert_allclose(end / length, tip, atol=1e-12)
    np.testing.assert_allclose(model.geom("palm").size[1], 0.15 * length)  # half-length w/2
    gaps = [mujoco.mj_geomDistance(model, data, model.geom(f"link{k}").id, model.geom("object").id,
                                   length, None) / length for k in range(1, 5)]
    assert abs(gaps[0]) < 1e-9 and min(gaps[1:]) > 0.05
    x, y = object_centre(PALM, Circle(0.5), 0.1)
    np.testing.assert_allclose(model.geom("object").pos[:2] / length, (x, y), atol=1e-12)


def test_paper_form_hand_is_written_as_its_design():
    """Hand.from_design(d) and d give the same text (one builder), whatever the object's form."""
    hand = Hand.from_design(HAND)
    for scenario in ("1", "2"):
        for link_length in (None, 0.05):
            text = hand_mjcf(HAND, GraspObject(0.4, 0.1), scenario, link_length=link_length)
            assert hand_mjcf(hand, GraspObject(0.4, 0.1), scenario, link_length=link_length) == text
            assert hand_mjcf(hand, Circle(0.4), scenario, offset=0.1, link_length=link_length) == text
            assert hand_mjcf(HAND, 0.4, scenario, offset=0.1, link_length=link_length) == text


def test_bad_object_names_the_parameter():
    with pytest.raises(InvalidParameterError, match="^object_offset"):
        hand_mjcf(PALM, Circle(0.3))  # lands on the palm first
    with pytest.raises(InvalidParameterError, match="^object_offset"):
        hand_mjcf(PALM, Circle(0.3), offset=3.5)  # misses the hand
    with pytest.raises(InvalidParameterError, match="^offset"):
        hand_mjcf(HAND, GraspObject(0.4, 0.1), offset=0.2)
    with pytest.raises(InvalidParameterError, match="^hand"):
        hand_mjcf("paper", None)
    with pytest.raises(InvalidParameterError, match="^mesh_points"):
        MujocoSettings(mesh_points=3)


@needs_outline
@pytest.mark.parametrize("text", ["ellipse:0.5,0.3,20", "polygon:5,0.5,10"])
def test_ellipse_and_polygon_are_convex_prisms_at_first_touch(text):
    """The mesh's vertices are the outline moved in by the capsule radius: each
    lies that far inside the shape (to the mesh tolerance), and the link the
    approach touches first is in contact (distance within 1e-4 l)."""
    from underact.objects import parse_shape

    shape = parse_shape(text)
    s = MujocoSettings()
    model = mujoco.MjModel.from_xml_string(hand_mjcf(PALM, shape, offset=0.1))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    g = model.geom("object").id
    assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
    mesh = model.geom_dataid[g]
    local = model.mesh_vert[model.mesh_vertadr[mesh]: model.mesh_vertadr[mesh] + model.mesh_vertnum[mesh]]
    world = data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T
    x, y = object_centre(PALM, shape, 0.1)
    params = np.asarray(shape.params, dtype=float)
    depth = [core_shapes.signed_distance(int(shape.kind), params, x, y, px, py) for px, py in world[:, :2]]
    np.testing.assert_allclose(depth, -s.link_radius, atol=2 * s.mesh_tolerance)
    gaps = [mujoco.mj_geomDistance(model, data, model.geom(f"link{k}").id, g, 1.0, None) for k in range(1, 5)]
    assert min(gaps) == pytest.approx(0.0, abs=1e-4)
    assert len(object_outline(shape, s.link_radius)) >= s.mesh_points


def test_cli_general_hand_is_the_api_hand(tmp_path):
    """--object, --palm-width and finger 2's options build PALM: the same file as the API."""
    out = tmp_path / "hand.xml"
    result = CliRunner().invoke(app, [
        "export-mjcf", str(out), "--object", "circle:0.5", "--xc", "0.1", "--palm-width", "0.3",
        "--rest-angles2", "35,30", "--link-lengths2", "1,0.8", "--stiffnesses2", "1,0.6",
        "--torque-ratios2", "1.5", "--link-length", "0.05"])
    assert result.exit_code == 0, result.output
    assert out.read_text() == hand_mjcf(PALM, Circle(0.5), offset=0.1, link_length=0.05)
    assert mujoco.MjModel.from_xml_path(str(out)).njnt == 4


def test_cli_old_options_fill_in_a_general_hand(tmp_path):
    """Three rest angles make a three-link hand; --torque-ratio and --stiffness-ratio
    then apply to every distal joint, --radius is a circle."""
    out = tmp_path / "hand.xml"
    result = CliRunner().invoke(app, [
        "export-mjcf", str(out), "--rest-angles", "25,30,30", "--link-lengths", "1,0.8,0.6",
        "--torque-ratio", "1.2", "--stiffness-ratio", "0.7", "--radius", "0.5"])
    assert result.exit_code == 0, result.output
    hand = Hand.symmetric(Finger((25.0, 30.0, 30.0), (1.0, 0.8, 0.6), (1.0, 0.7, 0.7), (1.2, 1.2)))
    assert out.read_text() == hand_mjcf(hand, Circle(0.5))


def test_cli_old_options_alone_write_the_design(tmp_path):
    out = tmp_path / "hand.xml"
    result = CliRunner().invoke(app, ["export-mjcf", str(out), "--radius", "0.4", "--xc", "0.1",
                                      "--torque-ratio", "1.7", "--rest-angles", "30,40",
                                      "--stiffness-ratio", "0.6", "--friction", "1.5", "--scenario", "2"])
    assert result.exit_code == 0, result.output
    assert out.read_text() == hand_mjcf(HAND, GraspObject(0.4, 0.1), "2")


@pytest.mark.parametrize(("args", "flag"), [
    (["--radius", "0.5", "--object", "circle:0.5"], "--object"),
    (["--torque-ratio", "1", "--torque-ratios", "1"], "--torque-ratios"),
    (["--stiffness-ratio", "1", "--stiffnesses", "1,1"], "--stiffnesses"),
    (["--rest-angles", "25,30,30", "--link-lengths", "1,0.8"], "--link-lengths"),
    (["--palm-width", "9"], "--palm-width"),
    (["--object", "circle:3"], "--object"),
    (["--object", "circle:0.3", "--palm-width", "0.3"], "--xc"),
    (["--link-length", "-1"], "--link-length"),
    (["--proximal-stiffness", "1"], "--proximal-stiffness"),
    (["--object", "polygon:3.99,0.5"], "--object"),
    (["--object", "polygon:100000,0.5"], "--object"),
    (["--object", "square:-1"], "HALF_WIDTH"),
])
def test_cli_bad_general_options_are_one_line(tmp_path, args, flag):
    result = CliRunner().invoke(app, ["export-mjcf", str(tmp_path / "h.xml"), *args])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0] and "Traceback" not in result.output



def test_cli_proximal_stiffness_names_the_flag_it_needs(tmp_path):
    """Without --link-length, --proximal-stiffness is refused naming --link-length (it said
    "together with link_length", the API's name)."""
    result = CliRunner().invoke(app, ["export-mjcf", str(tmp_path / "h.xml"), "--proximal-stiffness", "1"])
    assert result.exit_code == 2 and "--link-length" in result.stderr and "link_length" not in result.stderr
    assert not (tmp_path / "h.xml").exists()


@pytest.mark.parametrize("name", ["h.txt", "h", "h.xml.gz", "h.mjcf"])
def test_cli_writes_only_xml_names(tmp_path, name):
    """An MJCF file's name ends in .xml: h.txt was written with XML in it."""
    result = CliRunner().invoke(app, ["export-mjcf", str(tmp_path / name)])
    assert result.exit_code == 2 and "OUT = " in result.stderr and ".xml" in result.stderr
    assert list(tmp_path.iterdir()) == []
    assert CliRunner().invoke(app, ["export-mjcf", str(tmp_path / "H.XML")]).exit_code == 0
