"""The compiled kernels against independent sources: the course's DHM product (geometric.forward),
pinocchio's forward kinematics, Jacobian and log3, and finite differences."""
import math

import numpy as np
import pinocchio as pin
import pytest

from server.models.arm.geometric import forward, forward_batch, tool_transform
from server.models.core.spatial import axis_angle_to_matrix
from server.models.engine import kernels
from server.models.engine.pinocchio_model import build_model
from server.models.presets import list_presets, load_preset

PRESETS = [p["id"] for p in list_presets()]


def _configurations(robot, count=5, seed=7):
    rng = np.random.default_rng(seed)
    return [rng.uniform(robot.q_lower, robot.q_upper) for _ in range(count)]


@pytest.mark.parametrize("preset", PRESETS)
def test_tool_pose_and_jacobian_equal_pinocchio(preset):
    robot = load_preset(preset)
    ch = kernels.chain(robot)
    pr = build_model(robot)
    T, J = np.empty((3, 4)), np.empty((6, robot.dof))
    for q in _configurations(robot):
        kernels.tool_pose_jacobian(ch.C, ch.base, ch.tool, q, T, J)
        np.testing.assert_allclose(T, tool_transform(robot, q)[:3], atol=1e-12)   # pinocchio's pose
        J_pin = pin.computeFrameJacobian(pr.model, pr.data, q, pr.tool_frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J, J_pin.reshape(6, robot.dof), atol=1e-12)


def test_jacobian_columns_are_finite_differences_of_the_pose():
    robot = load_preset("prrrrp")                          # revolute and prismatic columns
    ch = kernels.chain(robot)
    q = _configurations(robot, 1)[0]
    T, J = np.empty((3, 4)), np.empty((6, robot.dof))
    kernels.tool_pose_jacobian(ch.C, ch.base, ch.tool, q, T, J)
    h, Tp, Tm = 1e-6, np.empty((3, 4)), np.empty((3, 4))
    for j in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[j] = h
        kernels.tool_pose(ch.C, ch.base, ch.tool, q + dq, Tp)
        kernels.tool_pose(ch.C, ch.base, ch.tool, q - dq, Tm)
        np.testing.assert_allclose((Tp[:, 3] - Tm[:, 3]) / (2 * h), J[:3, j], atol=1e-7)
        omega = pin.log3(Tp[:, :3] @ Tm[:, :3].T) / (2 * h)   # small rotation between the two poses
        np.testing.assert_allclose(omega, J[3:, j], atol=1e-7)


def test_batch_poses_equal_pinocchio_pose_by_pose():
    robot = load_preset("prrrrp")                            # prismatic and revolute joints, a tool offset
    Q = np.array(_configurations(robot, 50))
    batch = forward_batch(robot, Q)
    assert batch.shape == (50, 4, 4)
    for q, T in zip(Q, batch):
        np.testing.assert_allclose(T, tool_transform(robot, q), atol=1e-12)


@pytest.mark.parametrize("theta", [0.0, 1e-12, 1e-7, 0.3, 2.0, 2.7, math.pi - 1e-4, math.pi - 1e-9, math.pi])
def test_rotation_log_equals_pinocchio_log3_at_every_angle(theta):
    rng = np.random.default_rng(1)
    out = np.empty(3)
    for _ in range(20):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        R = axis_angle_to_matrix(np.append(u, theta))
        kernels.rotation_log(R, out)
        expected = pin.log3(R)
        if theta > math.pi - 1e-6:                        # θ·u and −θ·u are the same rotation at θ = π
            assert np.allclose(out, expected, atol=1e-6) or np.allclose(out, -expected, atol=1e-6)
            np.testing.assert_allclose(axis_angle_to_matrix(np.append(out / np.linalg.norm(out), np.linalg.norm(out))),
                                       R, atol=1e-9)
        else:
            np.testing.assert_allclose(out, expected, rtol=1e-9, atol=1e-15)


def test_project_limits_wraps_full_turn_joints_and_clips_the_others():
    lo, hi = np.array([-math.pi, -1.0]), np.array([math.pi, 1.0])
    wraps = np.array([True, False])
    q = np.array([3 * math.pi / 2, 2.5])
    kernels.project_limits(q, lo, hi, wraps)
    np.testing.assert_allclose(q, [-math.pi / 2, 1.0])


def test_dls_attempt_converges_and_reports_its_history():
    robot = load_preset("puma560")
    ch = kernels.chain(robot)
    q_goal = np.array([0.3, -0.6, 0.4, 0.2, 0.5, -0.1])
    T_d = forward(robot, q_goal).T
    history = np.empty(100)
    settings = kernels.Iteration(kernels.DLS, 1e-10, 100, 0.05, 1e-12, 1.0, 1e-8)
    # the chain packed and the settings a plain tuple, as inverse_geometric passes them
    K, ends = kernels.pack(*ch)
    q = q_goal + 0.2
    err, steps, status = kernels.attempt(K, ends, T_d, np.arange(6), q, tuple(settings), history)
    assert status == kernels.CONVERGED and err <= 1e-10 and 1 <= steps < 20
    np.testing.assert_allclose(forward(robot, q).T, T_d, atol=1e-9)
    assert history[0] > history[steps - 1] > 0                # ‖e‖ before each step, decreasing overall


def test_the_compiled_dls_step_is_the_damped_inverse_of_the_mdi():
    from server.models.arm.differential import damped_inverse

    rng = np.random.default_rng(4)
    for shape in ((6, 6), (3, 6), (6, 3)):
        J, e, lam = rng.normal(size=shape), rng.normal(size=shape[0]), 0.07
        # (JᵀJ + λI)⁻¹Jᵀe = Jᵀ(JJᵀ + λI)⁻¹e = J_DLS·e with μ² = λ
        n = shape[1]
        dq = np.empty(n)
        kernels._dls_step(J, e, lam, 1e-8, np.empty((n, n)), dq)
        np.testing.assert_allclose(dq, damped_inverse(J, math.sqrt(lam)) @ e, atol=1e-12)
