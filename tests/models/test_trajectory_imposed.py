"""Imposed final time and joint-space via points (ch. 8): the course's formulas, hand-derived cases and finite
differences of the sampled motion."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.models.arm.trajectory_joint import joint_trajectory, robot_via_trajectory, via_trajectory
from server.models.core.errors import ModelInputError
from server.models.presets import load_preset


def finite_differences(motion, dt=1e-4):
    s = motion.sample(dt)
    return s, np.gradient(s.q, s.t, axis=0), np.gradient(s.qd, s.t, axis=0)


@pytest.mark.parametrize("profile", ["cubic", "quintic"])
def test_imposed_tf_of_a_polynomial_scales_the_course_law(profile):
    # D = 2, K_v = 1, K_a = 1; cubic q = q0 + D(3s² − 2s³): peaks 3D/(2t_f) and 6D/t_f²
    motion = joint_trajectory([0.5], [2.5], kv=1.0, ka=1.0, profile=profile, tf=6.0)
    cv, ca = (1.5, 6.0) if profile == "cubic" else (15 / 8, 10 / math.sqrt(3))
    assert motion.tf == 6.0 and motion.case == "imposed"
    assert motion.tf_min == pytest.approx(max(cv * 2.0, math.sqrt(ca * 2.0)))
    assert motion.axes[0].lam == pytest.approx(cv * 2 / 6) and motion.axes[0].gamma == pytest.approx(ca * 2 / 36)
    s, qd_fd, qdd_fd = finite_differences(motion)
    s_ = s.t / 6.0
    law = 3 * s_**2 - 2 * s_**3 if profile == "cubic" else 10 * s_**3 - 15 * s_**4 + 6 * s_**5
    np.testing.assert_allclose(s.q[:, 0], 0.5 + 2.0 * law, atol=1e-12)
    np.testing.assert_allclose(s.qd[1:-1], qd_fd[1:-1], atol=1e-6)
    assert np.abs(s.qd).max() == pytest.approx(cv * 2 / 6, rel=1e-6)


def test_imposed_tf_of_the_trapezoid_keeps_the_acceleration_and_lowers_the_speed():
    # hand-derived: D = 4, K_a = 2, t_f = 4: V² − K_a t_f V + K_a D = 0 → V = 4 − 2√2, τ = V / K_a
    motion = joint_trajectory([0.0], [4.0], kv=2.0, ka=2.0, tf=4.0)
    V = 4.0 - 2.0 * math.sqrt(2.0)
    assert motion.tau == pytest.approx(V / 2.0) and motion.axes[0].lam * 2.0 == pytest.approx(V)
    assert motion.tf_min == pytest.approx(3.0)             # τ + D/K_v = 1 + 2, the course's t_f
    s, qd_fd, qdd_fd = finite_differences(motion)
    assert s.q[-1, 0] == 4.0 and np.abs(s.qd).max() == pytest.approx(V, rel=1e-9)
    assert np.abs(s.qdd).max() == pytest.approx(2.0)
    np.testing.assert_allclose(s.qd[2:-2], qd_fd[2:-2], atol=2e-3)
    # the course's trapezoid: q = A t²/2 until τ, then V(t − τ/2)
    t = np.array([0.3, 2.0])
    q = motion.evaluate(t)[0][:, 0]
    np.testing.assert_allclose(q, [2.0 * 0.3**2 / 2, V * (2.0 - V / 4.0)], rtol=1e-12)


def test_imposed_tf_synchronises_two_axes_of_the_course_example():
    # ch. 8 §3-2: K_v = (1, 2), K_a = (2, 2), Δ = (1, 4), minimum t_f = 3 s; imposed 5 s
    motion = joint_trajectory([0.0, 0.0], [1.0, 4.0], kv=[1.0, 2.0], ka=[2.0, 2.0], tf=5.0)
    assert motion.tf_min == pytest.approx(3.0) and motion.tf == 5.0
    s, qd_fd, _ = finite_differences(motion, 1e-3)
    np.testing.assert_allclose(s.q[-1], [1.0, 4.0])
    assert np.all(np.abs(s.qd).max(axis=0) <= [1.0 + 1e-12, 2.0 + 1e-12])
    assert np.all(np.abs(s.qdd).max(axis=0) <= [2.0 + 1e-12, 2.0 + 1e-12])
    # both axes follow the one normalised law: q_2 / q_1 = Δ_2 / Δ_1 at every instant
    np.testing.assert_allclose(s.q[1:, 1], 4.0 * s.q[1:, 0], rtol=1e-12)
    # imposing exactly the minimum gives back the minimum-time law
    fastest = joint_trajectory([0.0, 0.0], [1.0, 4.0], kv=[1.0, 2.0], ka=[2.0, 2.0])
    again = joint_trajectory([0.0, 0.0], [1.0, 4.0], kv=[1.0, 2.0], ka=[2.0, 2.0], tf=3.0)
    assert again.tau == pytest.approx(fastest.tau)


@pytest.mark.parametrize("profile", ["cubic", "quintic", "trapezoid"])
def test_an_imposed_tf_below_the_minimum_is_refused_with_the_reason(profile):
    with pytest.raises(ModelInputError) as info:
        joint_trajectory([0.0, 0.0], [1.0, 4.0], kv=[1.0, 2.0], ka=[2.0, 2.0], profile=profile, tf=1.0)
    assert info.value.field == "tf" and "minimum time" in info.value.reason and "axis 2" in info.value.reason
    with pytest.raises(ModelInputError, match="synchronize"):
        joint_trajectory([0.0], [1.0], kv=1.0, ka=1.0, profile=profile, synchronize=False, tf=10.0)


def test_via_points_are_passed_with_continuous_q_and_qd_within_the_bounds():
    kv, ka = np.array([1.0, 2.0]), np.array([3.0, 1.5])
    via = [[0.6, 0.2], [1.0, 1.4], [0.2, 1.6]]
    motion = via_trajectory([0.0, 0.0], via, [-0.5, 0.5], kv=kv, ka=ka)
    # it passes every via point at its time
    q_at = motion.evaluate(np.array(motion.via_times))[0]
    np.testing.assert_allclose(q_at, via, atol=1e-12)
    # q̇ continuous at the via points: left and right limits agree, and agree with the finite difference
    for t in motion.via_times:
        q, qd, _ = motion.evaluate(np.array([t - 1e-7, t + 1e-7]))
        np.testing.assert_allclose(qd[0], qd[1], atol=1e-5)
        np.testing.assert_allclose((q[1] - q[0]) / 2e-7, qd[0], atol=1e-5)
    s, qd_fd, qdd_fd = finite_differences(motion, 1e-4)
    # (q̈ jumps at the knots: a central difference straddling one is off by up to dt·|Δq̈|/4 ≤ dt·K_a/2)
    np.testing.assert_allclose(s.qd[1:-1], qd_fd[1:-1], atol=1e-4 * ka.max() / 2)
    # the bounds hold, and one of them is reached (the fastest time scale)
    peak_v, peak_a = np.abs(s.qd).max(axis=0), np.abs(s.qdd).max(axis=0)
    assert np.all(peak_v <= kv * (1 + 1e-9)) and np.all(peak_a <= ka * (1 + 1e-9))
    assert max(np.max(peak_v / kv), np.max(peak_a / ka)) == pytest.approx(1.0, abs=1e-3)
    np.testing.assert_allclose(s.q[0], [0, 0]), np.testing.assert_allclose(s.q[-1], [-0.5, 0.5])
    np.testing.assert_allclose(s.qd[[0, -1]], 0.0, atol=1e-12)
    # the axis that turns back at a via point stops there (q1 goes up to 1.0 then down)
    assert motion.velocities[2, 0] == 0.0 and motion.velocities[1, 0] > 0


def test_via_points_with_an_imposed_tf():
    fastest = via_trajectory([0.0], [[1.0], [3.0]], [4.0], kv=1.0, ka=1.0)
    slower = via_trajectory([0.0], [[1.0], [3.0]], [4.0], kv=1.0, ka=1.0, tf=2 * fastest.tf)
    assert slower.tf == pytest.approx(2 * fastest.tf) and slower.tf_min == pytest.approx(fastest.tf)
    np.testing.assert_allclose(np.array(slower.via_times), 2 * np.array(fastest.via_times))
    # doubling the time halves q̇ and quarters q̈ along the same path (q(t) = Q(t/c))
    a, b = fastest.evaluate(np.array([0.7])), slower.evaluate(np.array([1.4]))
    np.testing.assert_allclose(b[0], a[0]), np.testing.assert_allclose(b[1], a[1] / 2)
    np.testing.assert_allclose(b[2], a[2] / 4)
    with pytest.raises(ModelInputError, match="shorter than the minimum") as info:
        via_trajectory([0.0], [[1.0], [3.0]], [4.0], kv=1.0, ka=1.0, tf=0.9 * fastest.tf)
    assert info.value.field == "tf"


def test_via_without_via_points_is_the_cubic_law():
    cubic = joint_trajectory([0.0, 1.0], [2.0, -1.0], kv=[1.0, 3.0], ka=[2.0, 1.0], profile="cubic")
    spline = via_trajectory([0.0, 1.0], [], [2.0, -1.0], kv=[1.0, 3.0], ka=[2.0, 1.0])
    assert spline.tf == pytest.approx(cubic.tf)
    t = np.linspace(0, cubic.tf, 7)
    for a, b in zip(cubic.evaluate(t), spline.evaluate(t)):
        np.testing.assert_allclose(a, b, atol=1e-12)


def test_via_points_of_a_robot_are_checked_against_its_limits():
    robot = load_preset("planar_2r")
    motion = robot_via_trajectory(robot, [0, 0], [[0.5, 0.5]], [1.0, 0.0])
    assert motion.tf > 0 and len(motion.via_times) == 1
    with pytest.raises(ModelInputError) as info:
        robot_via_trajectory(robot, [0, 0], [[0.5, 4.0]], [1.0, 0.0])
    assert info.value.field == "via[0]"
    with pytest.raises(ModelInputError, match="expected 2 values"):
        via_trajectory([0, 0], [[1.0]], [1, 1], kv=1, ka=1)
