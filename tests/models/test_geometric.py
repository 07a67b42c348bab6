"""Forward geometric model: hand-derived cases, the course's PRRRRP algorithm, pinocchio, batch = single."""
import math

import numpy as np
import pinocchio as pin
import pytest

from server.models.arm import geometric
from server.models.core.errors import ModelInputError
from server.models.core.spatial import homogeneous, rot_x, rot_z
from server.models.engine.pinocchio_model import build_model
from server.models.presets import list_presets, load_preset

PRESETS = [p["id"] for p in list_presets()]


def random_q(robot, n, seed=0):
    return np.random.default_rng(seed).uniform(robot.q_lower, robot.q_upper, size=(n, robot.dof))


def test_dhm_transform_is_the_product_of_the_four_elementary_moves():
    rng = np.random.default_rng(3)
    for a, alpha, r, theta in rng.normal(size=(20, 4)):
        expected = (homogeneous(rot_x(alpha)) @ homogeneous(np.eye(3), [a, 0, 0])
                    @ homogeneous(rot_z(theta)) @ homogeneous(np.eye(3), [0, 0, r]))
        assert np.allclose(geometric.dhm_transform(a, alpha, r, theta), expected)
        ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
        generic = [[ct, -st, 0, a], [ca * st, ca * ct, -sa, -r * sa], [sa * st, sa * ct, ca, r * ca], [0, 0, 0, 1]]
        assert np.allclose(geometric.dhm_transform(a, alpha, r, theta), generic)  # the matrix of ch. 3


def test_planar_2r_by_hand():
    robot = load_preset("planar_2r")
    for q1, q2 in random_q(robot, 20):
        x = 0.4 * math.cos(q1) + 0.3 * math.cos(q1 + q2)
        y = 0.4 * math.sin(q1) + 0.3 * math.sin(q1 + q2)
        T = geometric.tool_transform(robot, [q1, q2])
        assert np.allclose(T[:3, 3], [x, y, 0]) and np.allclose(T[:3, :3], rot_z(q1 + q2))


def test_prrrrp_matches_the_course_algorithm():
    """The MGD algorithm of ch. 3 (with its y typo corrected: y = s2·(D7 + s34·r7))."""
    robot = load_preset("prrrrp")
    a2, a3, r7 = 0.3, 0.25, 0.1
    for q in random_q(robot, 30):
        c = {i + 1: math.cos(v) for i, v in enumerate(q)}
        s = {i + 1: math.sin(v) for i, v in enumerate(q)}
        D1, D2 = c[4] * c[5], s[4] * c[5]
        D3, D4 = s[4] * q[5] + a3, -c[4] * q[5]
        D5, D6 = c[3] * D1 - s[3] * D2, s[3] * D1 + c[3] * D2
        D7, D8 = c[3] * D3 - s[3] * D4 + a2, s[3] * D3 + c[3] * D4
        s34, c34 = s[3] * c[4] + s[4] * c[3], c[3] * c[4] - s[3] * s[4]
        position = [c[2] * (D7 + s34 * r7), s[2] * (D7 + s34 * r7), D8 + q[0] - c34 * r7]
        x_n = [c[2] * D5 + s[2] * s[5], s[2] * D5 - c[2] * s[5], D6]
        z_n = [c[2] * s34, s[2] * s34, -c34]
        T = geometric.tool_transform(robot, q)
        assert np.allclose(T[:3, 3], position)
        assert np.allclose(T[:3, 0], x_n) and np.allclose(T[:3, 2], z_n)


@pytest.mark.parametrize("preset", PRESETS)
def test_every_preset_against_pinocchio(preset):
    robot = load_preset(preset)
    model = build_model(robot)
    for q in random_q(robot, 25):
        pin.forwardKinematics(model.model, model.data, q)
        pin.updateFramePlacements(model.model, model.data)
        fk = geometric.forward(robot, q)
        assert np.allclose(fk.T, model.data.oMf[model.tool_frame_id].homogeneous, atol=1e-12)
        for i in range(robot.dof):
            assert np.allclose(fk.frames[i], model.data.oMi[i + 1].homogeneous, atol=1e-12)


@pytest.mark.parametrize("preset", PRESETS)
def test_frames_chain_and_batch_equals_one_by_one(preset):
    robot = load_preset(preset)
    Q = random_q(robot, 64, seed=5)
    batch = geometric.forward_batch(robot, Q)
    for q, T in zip(Q, batch):
        np.testing.assert_allclose(T, geometric.tool_transform(robot, q), rtol=0, atol=1e-12)   # pinocchio's pose


def test_a_batch_is_written_into_the_array_it_is_given():
    """``out`` (e.g. a view into the bytes of an answer) receives the poses, equal to the batch's own."""
    robot = load_preset("puma560")
    Q = random_q(robot, 16, seed=6)
    out = np.full((16, 4, 4), np.nan)
    assert geometric.forward_batch(robot, Q, out=out) is out
    np.testing.assert_array_equal(out, geometric.forward_batch(robot, Q))
    for wrong in (np.empty((15, 4, 4)), np.empty((16, 4, 4), dtype=np.float32), np.empty((16, 4, 4), order="F")):
        with pytest.raises(ValueError, match="out must be"):
            geometric.forward_batch(robot, Q, out=wrong)


def test_operational_coordinates():
    robot = load_preset("planar_2r")
    T = geometric.tool_transform(robot, [0.5, 0.25])
    position, orientation = geometric.operational_coordinates(T, "rpy")
    assert np.allclose(position, T[:3, 3]) and np.allclose(orientation.value, [0, 0, 0.75])


def test_bad_configurations():
    robot = load_preset("planar_2r")
    with pytest.raises(ModelInputError, match="2 joints"):
        geometric.forward(robot, [0.0])
    with pytest.raises(ModelInputError, match="finite"):
        geometric.tool_transform(robot, [0.0, math.inf])
    with pytest.raises(ModelInputError, match="expected 2 joint values"):
        geometric.forward_batch(robot, [[0.0, 0.0, 0.0]])
    with pytest.raises(ModelInputError, match="1 to"):
        geometric.forward_batch(robot, np.zeros((200_001, 2)))


def test_ragged_and_huge_configurations_are_refused():
    robot = load_preset("planar_2r")
    with pytest.raises(ModelInputError) as err:
        geometric.forward_batch(robot, [[0.0, 0.0], [0.0]])
    assert err.value.field == "q[1]"
    with pytest.raises(ModelInputError, match="within"):
        geometric.forward(robot, [1e308, 0.0])
    with pytest.raises(ModelInputError, match="within"):
        geometric.forward_batch(robot, [[0.0, 0.0], [0.0, 1e300]])
