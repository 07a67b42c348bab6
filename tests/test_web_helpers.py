"""Lab helpers that need no browser: the frame labels of the scene and the mobile robot's yaw pose."""
import numpy as np
import pytest


def test_coincident_frames_share_one_label():
    from server.models.presets import load_preset
    from web.scene import frame_labels

    # Puma 560: O_0 = O_1 = O_2 (a_0 = r_1 = a_1 = r_2 = 0), then O_3, then the wrist centre O_4 = O_5 = O_6 = O_7
    assert frame_labels(load_preset("puma560")) == ["R₀, R₁, R₂", None, None, "R₃", "R₄, R₅, R₆, R₇", None, None, None]
    # RRPRRR: the prismatic joint 3 moves O_3 away from O_2 (r_3 varies), so they never share a label
    labels = frame_labels(load_preset("rrprrr"))
    assert labels[2] == "R₂" and labels[3].startswith("R₃")
    # grouped frames coincide at any q (and frames labelled apart do not, in general)
    from server.models.arm.geometric import forward
    for robot_id in ("puma560", "rrprrr", "scara", "ur5", "prrrrp"):
        robot = load_preset(robot_id)
        q = np.random.default_rng(5).uniform(robot.q_lower, robot.q_upper)
        fm = forward(robot, q)
        origins = np.vstack([robot.base[:3, 3], fm.frames[:, :3, 3], fm.T[:3, 3]])
        labels = frame_labels(robot)
        owner = 0
        for i, label in enumerate(labels):
            if label is None:
                np.testing.assert_allclose(origins[i], origins[owner], atol=1e-12)
            else:
                owner = i


@pytest.mark.parametrize("theta", [0.0, 0.7, -2.5, 3.5])
def test_yaw_pose_is_the_spatial_quaternion_of_rot_z(theta):
    from server.models.core.spatial import rot_z, to_matrix
    from web.panels.mobile.drawing import _yaw
    wxyz = _yaw(theta)
    np.testing.assert_allclose(to_matrix("quaternion", wxyz), rot_z(theta), atol=1e-15)
    # the rotation of x by the unit quaternion (η, ε) about z: (cos θ, sin θ) with cos θ = η² − ε_z², sin θ = 2ηε_z
    eta, ez = wxyz[0], wxyz[3]
    assert (eta ** 2 - ez ** 2, 2 * eta * ez) == pytest.approx((np.cos(theta), np.sin(theta)))
