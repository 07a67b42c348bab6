"""Issue 17: an MGI answer says what it answered — the task and its rows, the rows of the target it left out and
the residual on them, and every closed-form solution marked within or outside the joint limits. Poses are checked
with a DHM product written here and pinocchio's log3, not with the solver's own error."""
import math

import numpy as np
import pinocchio as pin
import pytest

from server.models.arm import inverse_closed_form as closed
from server.models.arm.inverse_geometric import solve_ik, target_from_pose
from server.models.core.spatial import rot_x
from server.models.presets import load_preset

Q_ISSUE = np.array([0.1, 0.4, -0.6, 0.8, 0.5, 0.12])
Q0_ISSUE = np.array([0.0, 0.3, -0.5, 0.7, 0.4, 0.1])


def _dhm(robot, q) -> np.ndarray:
    """world → tool by the course's product Rot(x, α)·Trans(x, a)·Rot(z, θ)·Trans(z, r), written out."""
    T = robot.base.copy()
    for j, qj in zip(robot.joints, q):
        theta = j.theta + (qj if j.sigma == 0 else 0.0)
        r = j.r + (qj if j.sigma == 1 else 0.0)
        ca, sa, ct, st = math.cos(j.alpha), math.sin(j.alpha), math.cos(theta), math.sin(theta)
        T = T @ np.array([[ct, -st, 0, j.a], [ca * st, ca * ct, -sa, -r * sa], [sa * st, sa * ct, ca, r * ca],
                          [0, 0, 0, 1.0]])
    return T @ robot.tool


def _miss(robot, q, T) -> np.ndarray:
    """[p_d − p; log(R_d·Rᵀ)] at q, by the product above and pinocchio."""
    Tq = _dhm(robot, q)
    return np.concatenate([T[:3, 3] - Tq[:3, 3], pin.log3(T[:3, :3] @ Tq[:3, :3].T)])


def test_the_issue_case_reaches_the_full_pose_by_default():
    robot = load_preset("prrrrp")
    T = _dhm(robot, Q_ISSUE)
    res = solve_ik(robot, T, q0=Q0_ISSUE)
    # before: task position_yaw, converged, yet the orientation 0.01–0.02 rad away
    assert res.converged and res.task == "full", res.reason
    assert res.rows == ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z") and res.left_out == () and res.residual == []
    assert np.abs(_miss(robot, res.q, T)).max() < 1e-9
    assert res.method == "dls"


def test_a_full_pose_off_the_reachable_set_says_what_was_left_out():
    robot = load_preset("prrrrp")
    T = _dhm(robot, Q_ISSUE)
    T[:3, :3] = T[:3, :3] @ rot_x(0.3)            # a rotation this rank-5 arm cannot add to its pose
    res = solve_ik(robot, T, q0=Q0_ISSUE)
    assert not res.converged
    assert res.task == "position_yaw" and res.rows == ("v_x", "v_y", "v_z", "ω_z")
    assert res.left_out == ("ω_x", "ω_y")
    e = _miss(robot, res.q, T)
    np.testing.assert_allclose(res.residual, e[[3, 4]], atol=1e-9)
    assert np.linalg.norm(e[[3, 4]]) > 0.1 and np.abs(e[[0, 1, 2, 5]]).max() < 1e-8   # the task rows are met
    assert "ω_x, ω_y" in res.reason and "rank 5" in res.reason


def test_a_named_task_is_what_is_asked_and_the_rest_is_still_reported():
    robot = load_preset("prrrrp")
    T = _dhm(robot, Q_ISSUE)
    T[:3, :3] = T[:3, :3] @ rot_x(0.3)
    res = solve_ik(robot, T, q0=Q0_ISSUE, task="position_yaw")
    assert res.converged and res.task == "position_yaw" and res.left_out == ("ω_x", "ω_y")
    np.testing.assert_allclose(res.residual, _miss(robot, res.q, T)[[3, 4]], atol=1e-9)


def test_newton_on_a_rank_deficient_arm_uses_the_pseudo_inverse_and_says_so():
    robot = load_preset("prrrrp")
    T = _dhm(robot, Q_ISSUE)
    res = solve_ik(robot, T, "newton", q0=Q0_ISSUE)
    assert res.converged and res.task == "full" and res.method == "pinv" and "J⁺ used" in res.reason
    assert np.abs(_miss(robot, res.q, T)).max() < 1e-9


def test_a_position_target_asks_the_position_only():
    robot = load_preset("planar_2r")
    res = solve_ik(robot, target_from_pose([0.5, 0.0, 0.0]))
    assert res.converged and res.task == "planar" and res.left_out == ("v_z",) and res.residual == [0.0]
    assert len(res.solutions) == 2


def test_a_full_frame_on_a_planar_arm_keeps_the_elbow_that_gives_its_orientation():
    robot = load_preset("planar_2r")
    q = np.array([0.4, 1.1])
    T = _dhm(robot, q)
    res = solve_ik(robot, T)
    assert res.converged and len(res.solutions) == 1 and np.allclose(res.q, q)
    assert res.left_out == ("v_z", "ω_x", "ω_y", "ω_z") and np.abs(res.residual).max() < 1e-9


def _wrapped_within(robot, q) -> bool:
    """q brought within the limits by turns of 2π of the revolute joints, if it can be (written here)."""
    for qi, lo, hi, sigma in zip(q, robot.q_lower, robot.q_upper, robot.sigma):
        values = [qi] if sigma == 1 else [qi + 2 * math.pi * k for k in range(-3, 4)]
        if not any(lo - 1e-9 <= v <= hi + 1e-9 for v in values):
            return False
    return True


@pytest.mark.parametrize("robot_id", ["puma560", "tx2_60"])
def test_every_closed_form_solution_is_answered_and_marked(robot_id):
    robot = load_preset(robot_id)
    rng = np.random.default_rng(5)
    form = closed.recognise(robot)
    for _ in range(6):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        T = _dhm(robot, q)
        raw = closed.candidates(robot, form, T, robot.q_home())
        inside = sum(_wrapped_within(robot, c) for c in raw)
        res = solve_ik(robot, T, "analytic")
        assert len(res.all_solutions) == len(raw) == 8
        assert res.within_limits.count(True) == inside == len(res.solutions)
        assert f"{inside} solution{'s' if inside != 1 else ''} within the joint limits, {8 - inside} outside" \
            in res.reason
        for s, ok in zip(res.all_solutions, res.within_limits):
            assert np.abs(_miss(robot, s, T)).max() < 1e-8
            within = bool(np.all(s >= robot.q_lower - 1e-9) and np.all(s <= robot.q_upper + 1e-9))
            assert within == ok
        for s in res.solutions:
            assert any(np.allclose(s, a) for a, ok in zip(res.all_solutions, res.within_limits) if ok)


def test_the_puma_of_the_issue_counts_its_solutions_outside_the_limits():
    robot = load_preset("puma560")
    T = _dhm(robot, [0.3, -0.8, 0.5, 0.4, 0.9, -0.2])
    res = solve_ik(robot, T)
    inside = res.within_limits.count(True)
    assert len(res.all_solutions) == 8 and inside == len(res.solutions) >= 1
    assert res.reason.startswith(f"{inside} solution{'s' if inside != 1 else ''} within the joint limits, "
                                 f"{8 - inside} outside")
