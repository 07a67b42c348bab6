"""The inverse differential model played over time: self-motion keeps the tool still, a commanded ẋ is
followed, and the steps stay within the limits (checked against the forward model, not the MDI itself)."""
from __future__ import annotations

import numpy as np
import pytest

from server.models.arm.geometric import tool_transform
from server.models.arm.resolved_rate import MAX_DURATION_S, Request, play
from server.models.core.errors import ModelInputError
from server.models.presets import load_preset


@pytest.mark.parametrize("robot_id, task, q0", [("planar_3r", "planar", [0.9, 0.9, 0.9]),
                                                ("panda", "full", [0.3, -0.4, 0.2, -1.8, 0.1, 1.6, 0.5])])
def test_self_motion_moves_the_joints_with_the_tool_still(robot_id, task, q0):
    robot = load_preset(robot_id)
    rows = 2 if task == "planar" else 6
    request = Request(task, np.zeros(rows), "pinv", None, 0.05, np.ones(robot.dof) * 0.3, 1.0)
    motion = play(robot, q0, request, duration_s=1.0, frame_s=0.05)
    assert np.abs(motion.q[-1] - motion.q[0]).max() > 0.05
    T0, T1 = tool_transform(robot, motion.q[0]), tool_transform(robot, motion.q[-1])
    assert np.linalg.norm(T1[:3, 3] - T0[:3, 3]) < 1e-5
    if task == "full":
        assert np.abs(T1[:3, :3] - T0[:3, :3]).max() < 1e-5
    assert np.all(motion.q >= robot.q_lower) and np.all(motion.q <= robot.q_upper)


def test_a_commanded_velocity_is_followed():
    robot = load_preset("planar_3r")
    request = Request("planar", np.array([0.05, -0.02]), "dls", None, 0.01, None, 1.0)
    motion = play(robot, [0.3, 0.8, 0.6], request, duration_s=2.0, frame_s=0.5)
    moved = tool_transform(robot, motion.q[-1])[:2, 3] - tool_transform(robot, motion.q[0])[:2, 3]
    np.testing.assert_allclose(moved, [0.1, -0.04], atol=1e-4)
    np.testing.assert_allclose(motion.t, [0.0, 0.5, 1.0, 1.5, 2.0])


def test_the_work_is_bounded_and_bad_sampling_refused():
    robot = load_preset("planar_2r")
    request = Request("planar", np.zeros(2), "pinv", None, 0.05, None, 1.0)
    assert play(robot, [0.3, 0.5], request, duration_s=1e9, frame_s=1.0).t[-1] == MAX_DURATION_S
    with pytest.raises(ModelInputError):
        play(robot, [0.3, 0.5], request, duration_s=1.0, frame_s=0.0)
