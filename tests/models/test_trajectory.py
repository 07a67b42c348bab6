"""Trajectory generation (ch. 8): known answers derived by hand, the course's two-axis example, continuity,
bounds, exact end points, synchronisation; Cartesian lines, orientation and via-point blends."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.models.arm.trajectory_cartesian import orientation_law, point_path, task_trajectory
from server.models.arm.trajectory_joint import PROFILES, joint_trajectory, sample_count
from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_SAMPLES
from server.models.core.spatial import homogeneous, matrix_to, rot_x, rot_y, rot_z

TOL = 1e-12


# --- single axis, by hand --------------------------------------------------------------------------------

def test_trapezoid_single_axis_known_answer():
    # D = 2, K_v = 1, K_a = 2: τ = K_v/K_a = 0.5, t_f = τ + D/K_v = 2.5
    tr = joint_trajectory([0.0], [2.0], 1.0, 2.0, "trapezoid")
    ax = tr.axes[0]
    assert tr.tau == pytest.approx(0.5, abs=TOL) and tr.tf == pytest.approx(2.5, abs=TOL)
    assert not ax.triangular and ax.lam == pytest.approx(1.0) and ax.gamma == pytest.approx(1.0)
    q, qd, qdd = tr.evaluate([0.25, 0.5, 1.25, 2.25, 2.5])
    # q(0.25) = ½·2·0.25², q(τ) = ½·2·0.5², mid-course = D/2, q(2.25) = 2 − ½·2·0.25², q(t_f) = 2
    np.testing.assert_allclose(q[:, 0], [0.0625, 0.25, 1.0, 1.9375, 2.0], atol=TOL)
    np.testing.assert_allclose(qd[:, 0], [0.5, 1.0, 1.0, 0.5, 0.0], atol=TOL)
    np.testing.assert_allclose(qdd[:, 0], [2.0, 0.0, 0.0, -2.0, 0.0], atol=TOL)
    assert tr.switching_times == pytest.approx([0.5, 2.0, 2.5])


def test_trapezoid_single_axis_negative_displacement_mirrors():
    pos = joint_trajectory([1.0], [3.0], 1.0, 2.0).sample(0.01)
    neg = joint_trajectory([1.0], [-1.0], 1.0, 2.0).sample(0.01)
    np.testing.assert_allclose(neg.q - 1.0, -(pos.q - 1.0), atol=TOL)
    np.testing.assert_allclose(neg.qd, -pos.qd, atol=TOL)


def test_triangular_case_known_answer():
    # D = 0.25 < K_v²/K_a = 1: τ = √(D/K_a) = 0.5, t_f = 1, peak speed K_a·τ = 0.5 < K_v
    tr = joint_trajectory([0.0], [0.25], 1.0, 1.0, "trapezoid")
    ax = tr.axes[0]
    assert ax.triangular and tr.tau == pytest.approx(0.5) and tr.tf == pytest.approx(1.0)
    assert ax.lam == pytest.approx(0.5) and ax.gamma == pytest.approx(1.0)
    q, qd, _ = tr.evaluate([0.5])
    assert q[0, 0] == pytest.approx(0.125, abs=TOL) and qd[0, 0] == pytest.approx(0.5, abs=TOL)


@pytest.mark.parametrize("profile, kv, ka, tf", [
    # cubic: |q̇| peaks at 3D/(2t_f) (t = t_f/2), |q̈| at 6D/t_f² (t = 0)
    ("cubic", 1.0, 100.0, 1.5), ("cubic", 100.0, 6.0, 1.0),
    # quintic: |q̇| peaks at 15D/(8t_f), |q̈| at 10D/(√3 t_f²)
    ("quintic", 1.0, 100.0, 15 / 8), ("quintic", 100.0, 10 / math.sqrt(3), 1.0),
])
def test_polynomial_minimum_time_attains_the_bound(profile, kv, ka, tf):
    tr = joint_trajectory([0.0], [1.0], kv, ka, profile)
    assert tr.tf == pytest.approx(tf, rel=1e-12)
    s = tr.sample(tr.tf / 20000)
    peak_v, peak_a = np.abs(s.qd).max(), np.abs(s.qdd).max()
    assert peak_v <= kv * (1 + TOL) and peak_a <= ka * (1 + TOL)
    # minimum time: the binding bound is reached (to the sampling resolution)
    assert max(peak_v / kv, peak_a / ka) == pytest.approx(1.0, rel=1e-6)


def test_polynomial_boundary_conditions():
    for profile in ("cubic", "quintic"):
        tr = joint_trajectory([0.3, -1.0], [1.3, 0.5], [1.0, 2.0], [3.0, 1.0], profile)
        q, qd, qdd = tr.evaluate([0.0, tr.tf])
        np.testing.assert_allclose(q, [[0.3, -1.0], [1.3, 0.5]], atol=TOL)
        np.testing.assert_allclose(qd, 0.0, atol=TOL)
        if profile == "quintic":
            # q̈(0) = 0 (and q̈(t_f) = 0 from the derivative law, before the hold)
            assert np.abs(qdd[0]).max() < TOL
            assert np.abs(tr.evaluate([tr.tf * (1 - 1e-9)])[2]).max() < 1e-6


# --- synchronisation -------------------------------------------------------------------------------------

def test_course_two_axis_example():
    # K_a1 = K_a2, 2·K_v1 = K_v2, Δ_2 = 4·Δ_1 (the course's example): axis 2 sets t_f and τ
    kv, ka, d = np.array([1.0, 2.0]), np.array([1.0, 1.0]), np.array([1.0, 4.0])
    tr = joint_trajectory([0.0, 0.0], d, kv, ka, "trapezoid")
    # the course's formulas, written out for two axes
    lam1 = min(1.0, kv[1] / kv[0] * d[0] / d[1])
    gam1 = min(1.0, ka[1] / ka[0] * d[0] / d[1])
    lam2 = lam1 * kv[0] / kv[1] * d[1] / d[0]
    gam2 = gam1 * ka[0] / ka[1] * d[1] / d[0]
    tau = lam1 * kv[0] / (gam1 * ka[0])
    assert (lam1, gam1, lam2, gam2, tau) == pytest.approx((0.5, 0.25, 1.0, 1.0, 2.0))
    assert [a.lam for a in tr.axes] == pytest.approx([lam1, lam2])
    assert [a.gamma for a in tr.axes] == pytest.approx([gam1, gam2])
    assert tr.tau == pytest.approx(tau) and tr.tf == pytest.approx(tau + d[0] / (lam1 * kv[0]))
    assert tr.tf == pytest.approx(max(a.tf_min for a in tr.axes)) == pytest.approx(4.0)
    s = tr.sample(0.001)
    # new velocity profile of axis 1: peak λ_1·K_v1 = 0.5 reached at τ = 2, held until t_f − τ = 2
    assert np.abs(s.qd[:, 0]).max() == pytest.approx(0.5, abs=1e-9)
    assert np.abs(s.qdd[:, 0]).max() == pytest.approx(0.25, abs=1e-12)


def test_general_case_speed_and_acceleration_limited_by_different_axes():
    # axis 1 limits the speed (K_v/D = 1), axis 2 the acceleration (K_a/D = 2): by hand, ramp to 1 in 0.5 s
    # (0.25 covered), cruise 0.5 s (0.5), ramp down 0.5 s (0.25) → t_f = 1.5, longer than both axes alone
    tr = joint_trajectory([0.0, 0.0], [1.0, 1.0], [1.0, 10.0], [10.0, 2.0], "trapezoid")
    assert tr.case == "general"
    assert tr.tau == pytest.approx(0.5) and tr.tf == pytest.approx(1.5)
    assert [a.tf_min for a in tr.axes] == pytest.approx([1.1, math.sqrt(2.0)])
    assert [a.lam for a in tr.axes] == pytest.approx([1.0, 0.1])
    assert [a.gamma for a in tr.axes] == pytest.approx([0.2, 1.0])


def test_equal_tau_case_slowest_axis_keeps_its_profile():
    # τ_j = K_v/K_a = 0.5 for both; t_f1 = 1.5, t_f2 = 2 → axis 2 sets t_f, axis 1 gets V_1 = D_1/(t_f − τ)
    tr = joint_trajectory([0.0, 0.0], [1.0, 3.0], [1.0, 2.0], [2.0, 4.0], "trapezoid")
    assert tr.case == "equal_tau"
    assert tr.tf == pytest.approx(2.0) and tr.tau == pytest.approx(0.5)
    v1 = 1.0 / (2.0 - 0.5)
    assert tr.axes[0].lam == pytest.approx(v1 / 1.0) and tr.axes[0].gamma == pytest.approx(v1 / 0.5 / 2.0)
    assert tr.axes[1].lam == pytest.approx(1.0) and tr.axes[1].gamma == pytest.approx(1.0)


def test_synchronised_axes_share_tau_and_tf_in_the_samples():
    rng = np.random.default_rng(4)
    for _ in range(20):
        n = int(rng.integers(2, 7))
        q0, qf = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        kv, ka = rng.uniform(0.5, 3, n), rng.uniform(0.5, 6, n)
        tr = joint_trajectory(q0, qf, kv, ka, "trapezoid", synchronize=True)
        assert tr.tf >= max(a.tf_min for a in tr.axes) * (1 - TOL)
        assert {round(a.tf, 12) for a in tr.axes} == {round(tr.tf, 12)}
        assert {round(a.tau, 12) for a in tr.axes} == {round(tr.tau, 12)}
        s = tr.sample(tr.tf / 4000)
        d = qf - q0
        # every axis is q_0 + D·u(t) with the same u: the normalised displacements coincide
        u = (s.q - q0) / d
        np.testing.assert_allclose(u, np.repeat(u[:, :1], n, axis=1), atol=1e-9)
        # the acceleration of every axis stops at the same sample, the first one at t ≥ τ
        if not tr.axes[0].triangular:
            stops = {int(np.argmax(np.abs(s.qdd[:, j]) < 1e-12)) for j in range(n)}
            assert len(stops) == 1
            k = stops.pop()
            assert s.t[k] >= tr.tau - TOL and s.t[k - 1] < tr.tau


def test_zero_displacement_axes():
    tr = joint_trajectory([0.5, 1.0, -1.0], [0.5, 2.0, -1.0], 1.0, 1.0, "trapezoid")
    assert tr.tf == pytest.approx(2.0)  # the moving axis: τ = 1, t_f = 1 + 1
    for j in (0, 2):
        assert tr.axes[j].lam == 0.0 and tr.axes[j].gamma == 0.0
    s = tr.sample(0.01)
    assert np.all(s.q[:, 0] == 0.5) and np.all(s.q[:, 2] == -1.0) and np.all(s.qd[:, [0, 2]] == 0.0)
    for profile in PROFILES:
        still = joint_trajectory([0.1, 0.2], [0.1, 0.2], 1.0, 1.0, profile)
        s = still.sample(0.01)
        assert still.tf == 0.0 and s.t.tolist() == [0.0] and np.all(np.isfinite(s.qdd))
        np.testing.assert_array_equal(s.q[0], [0.1, 0.2])


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("synchronize", [True, False])
def test_limits_continuity_and_end_points(profile, synchronize):
    rng = np.random.default_rng(7)
    for _ in range(10):
        n = 6
        q0, qf = rng.uniform(-3, 3, n), rng.uniform(-3, 3, n)
        j = int(rng.integers(n))
        qf[j] = q0[j]  # one axis does not move
        kv, ka = rng.uniform(0.2, 3, n), rng.uniform(0.2, 8, n)
        tr = joint_trajectory(q0, qf, kv, ka, profile, synchronize)
        dt = tr.tf / 3000
        s = tr.sample(dt)
        assert np.all(np.abs(s.qd) <= kv * (1 + TOL)) and np.all(np.abs(s.qdd) <= ka * (1 + TOL))
        np.testing.assert_array_equal(s.q[0], q0)
        np.testing.assert_array_equal(s.q[-1], qf)   # exactly
        assert s.t[-1] == tr.tf and np.abs(s.qd[-1]).max() < TOL
        # continuity: between two samples q moves at most K_v·dt and q̇ changes at most K_a·dt
        assert np.all(np.abs(np.diff(s.q, axis=0)) <= kv * dt * (1 + 1e-9))
        assert np.all(np.abs(np.diff(s.qd, axis=0)) <= ka * dt * (1 + 1e-9))
        # q̇ is the derivative of q (central differences, away from the acceleration jumps)
        fd = (s.q[2:] - s.q[:-2]) / (2 * dt)
        assert np.abs(fd - s.qd[1:-1]).max() <= 0.5 * ka.max() * dt + 1e-9
        if not synchronize:
            for a in tr.axes:
                assert a.tf == pytest.approx(a.tf_min)


def test_unsynchronised_axes_end_at_their_own_time_and_hold():
    tr = joint_trajectory([0.0, 0.0], [1.0, 4.0], 1.0, 1.0, "trapezoid", synchronize=False)
    assert [a.tf for a in tr.axes] == pytest.approx([2.0, 5.0]) and tr.tf == pytest.approx(5.0)
    q, qd, qdd = tr.evaluate([3.0])
    assert q[0, 0] == 1.0 and qd[0, 0] == 0.0 and qdd[0, 0] == 0.0


def test_sample_grid_and_bound():
    tr = joint_trajectory([0.0], [2.0], 1.0, 2.0)
    s = tr.sample(0.1)
    assert len(s.t) == 26 and s.t[-1] == 2.5 and np.allclose(np.diff(s.t), 0.1)
    s = tr.sample(0.3)  # 0, 0.3, ..., 2.4, then t_f = 2.5
    assert len(s.t) == 10 and s.t[-2] == pytest.approx(2.4) and s.t[-1] == 2.5
    with pytest.raises(ModelInputError) as err:
        tr.sample(2.5 / MAX_SAMPLES)
    assert err.value.field == "dt"
    assert sample_count(2.5, 2.5 / (MAX_SAMPLES - 3)) <= MAX_SAMPLES


@pytest.mark.parametrize("kwargs, field", [
    (dict(q0=[0, 0], qf=[1, 1], kv=0.0, ka=1.0), "kv"),
    (dict(q0=[0, 0], qf=[1, 1], kv=1.0, ka=[1.0, -2.0]), "ka"),
    (dict(q0=[0, 0], qf=[1, 1, 1], kv=1.0, ka=1.0), "qf"),
    (dict(q0=[0, 0], qf=[1, 1], kv=[1.0, 1.0, 1.0], ka=1.0), "kv"),
    (dict(q0=[0, float("nan")], qf=[1, 1], kv=1.0, ka=1.0), "q0"),
    (dict(q0=[0], qf=[1], kv=1.0, ka=1.0, profile="septic"), "profile"),
])
def test_bad_input_names_the_field(kwargs, field):
    with pytest.raises(ModelInputError) as err:
        joint_trajectory(**kwargs)
    assert err.value.field == field


# --- task space ------------------------------------------------------------------------------------------

def _course_line_s(t, L, vm, am):
    """u(t) of the straight line, by hand (the notes' third phase corrected to L − A_M (t − t_f)²/2)."""
    t1, tf = vm / am, L / vm + vm / am
    if t <= t1:
        return 0.5 * am * t * t
    if t <= tf - t1:
        return vm * t - vm * vm / (2 * am)
    return L - 0.5 * am * (t - tf) ** 2


def test_straight_line_timing_law_and_stays_on_the_line():
    Pi, Pf = np.array([0.1, -0.2, 0.3]), np.array([0.5, 0.4, 0.1])
    L, vm, am = float(np.linalg.norm(Pf - Pi)), 0.2, 0.5
    path = point_path([Pi, Pf], vm, am)
    assert path.tf == pytest.approx(L / vm + vm / am, rel=1e-12)
    t = np.linspace(0, path.tf, 2001)
    P, V, A = path.evaluate(t)
    k = (Pf - Pi) / L
    u = (P - Pi) @ k
    off_line = P - Pi - u[:, None] * k
    assert np.abs(off_line).max() < 1e-12
    np.testing.assert_allclose(u, [_course_line_s(x, L, vm, am) for x in t], atol=1e-12)
    assert np.linalg.norm(V, axis=1).max() == pytest.approx(vm, rel=1e-12)
    assert np.linalg.norm(A, axis=1).max() == pytest.approx(am, rel=1e-12)
    np.testing.assert_allclose(P[-1], Pf, atol=1e-12)


def test_short_line_is_triangular():
    path = point_path([[0, 0, 0], [0.02, 0, 0]], 0.5, 0.5)  # L < V_M²/A_M = 0.5
    assert path.tf == pytest.approx(2 * math.sqrt(0.02 / 0.5))
    assert path.speeds[0] == pytest.approx(math.sqrt(0.5 * 0.02))


def test_orientation_interpolation_reaches_R_f_about_a_fixed_axis():
    R_i = rot_z(0.3) @ rot_y(-0.4)
    R_f = rot_x(1.2) @ rot_z(-2.0)
    law = orientation_law(R_i, R_f, 0.8, 2.0)
    th_if = matrix_to("axis_angle", R_i.T @ R_f).value[3]
    assert law.angle == pytest.approx(th_if)
    assert law.tf == pytest.approx(0.8 / 2.0 + th_if / 0.8)  # trapezoid in θ
    t = np.linspace(0, law.tf, 501)
    theta, R, w = law.evaluate(t)
    np.testing.assert_allclose(R[0], R_i, atol=1e-12)
    np.testing.assert_allclose(R[-1], R_f, atol=1e-12)
    # R_iᵀ R(t) is a rotation about the same axis r by θ(t)
    for Rk, th in zip(R[1:-1:50], theta[1:-1:50]):
        aa = matrix_to("axis_angle", R_i.T @ Rk).value
        np.testing.assert_allclose(aa[:3], law.axis, atol=1e-9)
        assert aa[3] == pytest.approx(th, abs=1e-9)
    # ω is the angular velocity: skew(ω) ≈ Ṙ Rᵀ (central differences)
    h = t[1] - t[0]
    Rdot = (R[2:] - R[:-2]) / (2 * h)
    W = Rdot @ np.transpose(R[1:-1], (0, 2, 1))
    w_fd = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
    assert np.abs(w_fd - w[1:-1]).max() < 2.0 * h * 2.0 + 1e-6
    assert np.linalg.norm(w, axis=1).max() <= 0.8 * (1 + TOL)


def test_via_point_blend_course_relations_and_continuity():
    A, B, C = np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([1.0, 1.0, 0])
    vm, am = 0.5, 1.0
    path = point_path([A, B, C], vm, am)
    blend = path.blends[1]
    # ΔT from the speeds: |V_2 K_BC − V_1 K_AB| / A_M = 0.5·√2; d_1 = V_1 ΔT/2, d_2 = V_2 ΔT/2
    assert blend.duration == pytest.approx(0.5 * math.sqrt(2))
    assert blend.d_in == pytest.approx(vm * blend.duration / 2) and blend.d_out == pytest.approx(blend.d_in)
    np.testing.assert_allclose(blend.start, B - blend.d_in * np.array([1, 0, 0]), atol=1e-12)   # A'
    np.testing.assert_allclose(blend.end, B + blend.d_out * np.array([0, 1, 0]), atol=1e-12)    # B'
    dt = 1e-4
    t = np.arange(0, path.tf + dt, dt)
    P, V, Acc = path.evaluate(t)
    assert np.abs(np.diff(V, axis=0)).max() <= am * dt * (1 + 1e-9)     # velocity continuous
    assert np.abs(np.diff(P, axis=0)).max() <= vm * dt * (1 + 1e-9)     # position continuous
    assert np.linalg.norm(Acc, axis=1).max() <= am * (1 + TOL)
    assert np.linalg.norm(V, axis=1).max() <= vm * (1 + TOL)
    np.testing.assert_allclose(P[0], A), np.testing.assert_allclose(path.evaluate([path.tf])[0][0], C, atol=1e-12)
    # the blend stays in the plane of AB and BC (z = 0) and cuts the corner inside the triangle
    assert np.abs(P[:, 2]).max() == 0.0 and np.all(P[:, 0] <= 1.0 + 1e-12)


def test_collinear_via_point_is_passed_straight_through():
    path = point_path([[0, 0, 0], [0.5, 0, 0], [1.0, 0, 0]], 0.2, 1.0)
    assert path.blends[1].duration == 0.0 and np.all(np.isfinite(path.a))
    assert path.tf == pytest.approx(1.0 / 0.2 + 0.2 / 1.0)   # the same timing law as the single line
    P, _, _ = path.evaluate(np.linspace(0, path.tf, 101))
    assert np.all(np.isfinite(P)) and np.abs(P[:, 1:]).max() == 0.0


def test_via_blend_from_a_chosen_distance():
    A, B, C = [0.0, 0, 0], [1.0, 0, 0], [1.0, 0, 1.0]
    path = point_path([A, B, C], 0.4, 2.0, blend_distance=0.1, speeds=[0.4, 0.2])
    blend = path.blends[1]
    # ΔT = 2 d_1 / V_1 and d_2 = d_1 V_2 / V_1, with V_1 = 0.4, V_2 = 0.2 m/s
    assert blend.duration == pytest.approx(2 * 0.1 / 0.4) and blend.d_out == pytest.approx(0.1 * 0.2 / 0.4)
    np.testing.assert_allclose(blend.acceleration, (0.2 * np.array([0, 0, 1]) - 0.4 * np.array([1, 0, 0]))
                               / blend.duration)
    _, V, _ = path.evaluate([1.0, 4.0])
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), [0.4, 0.2])   # cruising at V_1, then V_2
    with pytest.raises(ModelInputError) as err:
        point_path([A, B, C], 0.4, 0.1, blend_distance=0.01)  # needs |ΔV|/ΔT ≈ 11 m/s² > amax
    assert err.value.field == "blend_distance"


def test_many_short_segments_lower_the_cruise_speed_and_stay_continuous():
    pts = [[0, 0, 0], [0.01, 0, 0], [0.01, 0.01, 0], [0.3, 0.2, 0.1], [0.3, 0.2, 0.0]]
    path = point_path(pts, 0.5, 1.0)
    assert np.all(path.speeds <= 0.5) and path.speeds[0] < 0.5
    dt = 1e-4
    P, V, Acc = path.evaluate(np.arange(0, path.tf + dt, dt))
    assert np.abs(np.diff(V, axis=0)).max() <= 1.0 * dt * (1 + 1e-9)
    assert np.linalg.norm(Acc, axis=1).max() <= 1.0 * (1 + TOL)
    np.testing.assert_allclose(P[-1], pts[-1], atol=1e-12)


def test_task_trajectory_synchronises_position_and_orientation():
    Ti = homogeneous(np.eye(3), [0.0, 0.0, 0.0])
    Tf = homogeneous(rot_z(1.5), [0.05, 0.0, 0.0])
    tr = task_trajectory(Ti, Tf, vmax=0.5, amax=1.0, wmax=0.5, wdmax=1.0)
    # rotation alone: τ = 0.5, t_f = 0.5 + 1.5/0.5 = 3.5 s; the 5 cm line is stretched to the same t_f
    assert tr.tf == pytest.approx(3.5) and tr.path.tf == pytest.approx(3.5)
    P, _, _ = tr.path.evaluate([tr.tf])
    _, R, _ = tr.orientation.evaluate([tr.tf])
    np.testing.assert_allclose(P[0], [0.05, 0, 0], atol=1e-12)
    np.testing.assert_allclose(R[0], rot_z(1.5), atol=1e-12)
    # a long line and a small rotation: the rotation is stretched to the line's t_f
    tr = task_trajectory(Ti, homogeneous(rot_z(0.1), [2.0, 0, 0]), vmax=0.5, amax=1.0, wmax=0.5, wdmax=1.0)
    assert tr.orientation.tf == pytest.approx(tr.path.tf) == pytest.approx(2.0 / 0.5 + 0.5)
    _, _, w = tr.orientation.evaluate(np.linspace(0, tr.tf, 1001))
    assert np.linalg.norm(w, axis=1).max() <= 0.5


# --- task-space samples through the inverse geometric model -----------------------------------------------

def _planar(q_min2: float | None = None):
    from server.models.presets import load_preset
    from server.models.robot import robot_from_dict

    robot = load_preset("planar_2r")
    if q_min2 is None:
        return robot
    d = robot.to_dict()
    d["joints"][1]["q_min"] = q_min2
    return robot_from_dict(d)


def test_line_samples_solved_by_the_inverse_model():
    from server.models.arm.geometric import forward_batch, tool_transform
    from server.models.arm.trajectory_cartesian import sample_joint_path

    robot = _planar()
    qa, qb = np.array([0.3, 0.8]), np.array([1.2, 0.4])
    tr = task_trajectory(tool_transform(robot, qa), tool_transform(robot, qb), vmax=0.3, amax=1.0)
    s = sample_joint_path(robot, tr, 0.01, q0=qa)
    assert s.reachable and s.converged.all() and s.issues == ()
    np.testing.assert_allclose(forward_batch(robot, s.q)[:, :3, 3], s.position, atol=1e-9)
    np.testing.assert_allclose(s.q[0], qa, atol=1e-9), np.testing.assert_allclose(s.q[-1], qb, atol=1e-9)
    # warm-started from the previous sample: the joint path is continuous (within K_v·dt)
    assert np.all(np.abs(np.diff(s.q, axis=0)) <= robot.qd_max * 0.01)


def test_out_of_reach_samples_reported():
    from server.models.arm.geometric import tool_transform
    from server.models.arm.trajectory_cartesian import sample_joint_path

    robot = _planar()  # l1 = 0.4, l2 = 0.3: |P| ≤ 0.7 m
    Ta = tool_transform(robot, [0.0, 1.0])
    tr = task_trajectory(Ta, homogeneous(Ta[:3, :3], [1.0, 0.2, 0.0]), vmax=0.5, amax=1.0)
    s = sample_joint_path(robot, tr, 0.02, q0=[0.0, 1.0])
    assert not s.reachable
    out = [i for i in s.issues if i.kind == "out of reach"]
    assert len(out) == 1 and out[0].t_end == pytest.approx(tr.tf)
    # the first unreachable sample is the first one beyond the 0.7 m circle
    radius = np.linalg.norm(s.position[:, :2], axis=1)
    first = s.t[np.argmax(radius > 0.7 + 1e-9)]
    assert out[0].t == pytest.approx(first, abs=0.021)
    # unreached samples hold the last reached configuration
    k = int(np.searchsorted(s.t, out[0].t))
    assert not s.converged[k:].any() and s.converged[:k].all()
    np.testing.assert_array_equal(s.q[k:], np.repeat(s.q[k - 1:k], len(s.t) - k, axis=0))


def test_joint_limit_and_singularity_reported():
    from server.models.arm.geometric import tool_transform
    from server.models.arm.trajectory_cartesian import sample_joint_path

    # elbow q2 limited to ≥ 0.3 rad: radii above 0.6923 m need q2 < 0.3 (cos q2 = (r² − l1² − l2²)/(2 l1 l2))
    robot = _planar(q_min2=0.3)
    Ta = tool_transform(robot, [0.0, 1.0])
    tr = task_trajectory(Ta, homogeneous(Ta[:3, :3], [0.698, 0.0, 0.0]), vmax=0.3, amax=1.0)
    s = sample_joint_path(robot, tr, 0.01, q0=[0.0, 1.0])
    kinds = {i.kind for i in s.issues}
    assert "joint limit" in kinds and not s.reachable
    radius = np.linalg.norm(s.position[:, :2], axis=1)
    limited = [i for i in s.issues if i.kind == "joint limit"][0]
    assert radius[np.searchsorted(s.t, limited.t)] > 0.6923 - 1e-3
    # without the limit, a line to r = 0.6999 m ends at q2 ≈ 0.034 rad, near the stretched singularity q2 = 0
    # (κ ≈ σ_1² / (l1 l2 sin q2) ≈ 120 > NEAR_SINGULAR_KAPPA)
    tr = task_trajectory(Ta, homogeneous(Ta[:3, :3], [0.6999, 0.0, 0.0]), vmax=0.3, amax=1.0)
    s = sample_joint_path(_planar(), tr, 0.01, q0=[0.0, 1.0])
    assert s.reachable and "near singularity" in {i.kind for i in s.issues}
    near = [i for i in s.issues if i.kind == "near singularity"][0]
    assert near.t_end == pytest.approx(tr.tf) and abs(s.q[-1, 1]) < 0.05


def test_cartesian_sample_bound():
    from server.models.arm.geometric import tool_transform
    from server.models.arm.trajectory_cartesian import sample_joint_path
    from server.models.core.limits import MAX_IK_SAMPLES

    robot = _planar()
    tr = task_trajectory(tool_transform(robot, [0.3, 0.8]), tool_transform(robot, [1.2, 0.4]), vmax=0.3, amax=1.0)
    with pytest.raises(ModelInputError) as err:
        sample_joint_path(robot, tr, tr.tf / MAX_IK_SAMPLES)
    assert err.value.field == "dt"


def test_extreme_magnitudes_give_finite_laws_or_a_named_refusal():
    """Every combination of tiny and huge D, K_v, K_a either samples to finite numbers or is refused naming
    qf / kv / ka (no ZeroDivisionError, no inf or NaN in the answer)."""
    mags = (1e-320, 1e-300, 1e-10, 1.0, 1e10, 1e300, 1.7e308)
    accepted = set()
    for d in mags:
        for kv in mags:
            for ka in mags:
                for profile in PROFILES:
                    try:
                        tr = joint_trajectory([0.0, 0.0], [d, 1.0], [kv, 1.0], [ka, 1.0], profile)
                    except ModelInputError as err:
                        assert err.field.split("[")[0] in ("qf", "kv", "ka")
                        continue
                    s = tr.sample(tr.tf / 20)
                    assert all(np.isfinite(x).all() for x in (s.t, s.q, s.qd, s.qdd)), (d, kv, ka, profile)
                    assert all(math.isfinite(a.lam) and math.isfinite(a.gamma) for a in tr.axes)
                    accepted.add((d, kv, ka))
    assert (1.0, 1.0, 1.0) in accepted and (1e10, 1e-10, 1.0) in accepted   # the checks are not refusing everything
