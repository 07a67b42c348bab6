"""URDF ↔ DHM: the UR5 URDF against pinocchio's own URDF parser, exported presets back through pinocchio."""
import numpy as np
import pinocchio as pin
import pytest

from server.models.arm.geometric import tool_transform
from server.models.core.errors import ModelInputError
from server.models.engine.pinocchio_model import build_model
from server.models.presets import PRESETS_DIR, list_presets, load_preset
from server.models.urdf import resolve_package_path, robot_from_urdf, robot_from_urdf_file, robot_to_urdf

UR5 = "package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"


def test_ur5_from_urdf_matches_pinocchio_on_the_same_file():
    robot = load_preset("ur5")
    model = pin.buildModelFromUrdf(str(resolve_package_path(UR5)))
    data, tool0 = model.createData(), model.getFrameId("tool0")
    rng = np.random.default_rng(2)
    for q in rng.uniform(-3, 3, size=(30, 6)):
        pin.framesForwardKinematics(model, data, q)
        assert np.allclose(tool_transform(robot, q), data.oMf[tool0].homogeneous, atol=1e-12)
    # the inertial parameters moved into the DHM frames give the same joint-space inertia matrix
    ours = build_model(robot)
    for q in rng.uniform(-3, 3, size=(5, 6)):
        assert np.allclose(pin.crba(ours.model, ours.data, q), pin.crba(model, data, q), atol=1e-10)


def test_ur5_meshes_are_found():
    robot = load_preset("ur5")
    assert {v.body for v in robot.visuals} == set(range(7))
    assert all(v.mesh.endswith(".dae") for v in robot.visuals)


def test_the_course_rrp_urdf_equals_its_dhm_table():
    urdf, dhm = robot_from_urdf_file(PRESETS_DIR / "rrp.urdf"), load_preset("rrp")
    assert urdf.structure == "RRP"
    for q in np.random.default_rng(4).uniform(dhm.q_lower, dhm.q_upper, size=(20, 3)):
        assert np.allclose(tool_transform(urdf, q), tool_transform(dhm, q))


@pytest.mark.parametrize("preset", [p["id"] for p in list_presets()])
def test_export_round_trip_through_pinocchio(preset):
    robot = load_preset(preset)
    text = robot_to_urdf(robot)
    model = pin.buildModelFromXML(text)
    data, tool = model.createData(), model.getFrameId("tool")
    ours = build_model(robot)
    again = robot_from_urdf(text, tool_link="tool")
    for q in np.random.default_rng(6).uniform(robot.q_lower, robot.q_upper, size=(10, robot.dof)):
        pin.framesForwardKinematics(model, data, q)
        assert np.allclose(data.oMf[tool].homogeneous, tool_transform(robot, q), atol=1e-9)
        assert np.allclose(tool_transform(again, q), tool_transform(robot, q), atol=1e-9)
        assert np.allclose(pin.crba(model, data, q), pin.crba(ours.model, ours.data, q), atol=1e-9)


@pytest.mark.parametrize("text,reason", [
    ("<robot", "not well-formed XML"),
    ("<link name=\"a\"/>", "<robot name"),
    ('<robot name="x"><link name="a"/><link name="b"/><joint name="j" type="floating"><parent link="a"/>'
     '<child link="b"/></joint></robot>', "floating"),
    ('<robot name="x"><link name="a"/></robot>', "1 to 32 actuated"),
])
def test_bad_urdf_is_refused(text, reason):
    with pytest.raises(ModelInputError, match=reason):
        robot_from_urdf(text)
