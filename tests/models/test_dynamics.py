"""Dynamic model (ch. 9) against hand-derived cases, pinocchio and identities.

Planar 2R, derived by hand (the ``planar_2r`` preset: z_1 = z_2 vertical, G_i on x_i at l_ci,
inertia I_i about z_i at G_i). With c_2 = cos q_2, s_2 = sin q_2, c_1 = cos q_1, c_12 = cos(q_1 + q_2):
    O_G1 = l_c1 (c_1, s_1),   O_G2 = l_1 (c_1, s_1) + l_c2 (c_12, s_12)
    a_11 = m_1 l_c1² + I_1 + m_2 (l_1² + l_c2² + 2 l_1 l_c2 c_2) + I_2
    a_12 = a_21 = m_2 (l_c2² + l_1 l_c2 c_2) + I_2,   a_22 = m_2 l_c2² + I_2
    only ∂a_11/∂q_2 = 2h and ∂a_12/∂q_2 = h are non-zero, with h = −m_2 l_1 l_c2 s_2, so
    c_121 = c_211 = c_221 = h, c_112 = −h, the other c_ijk = 0, and (C_kj = Σ_i c_ijk q̇_i)
    C = [[h q̇_2, h (q̇_1 + q̇_2)], [−h q̇_1, 0]]
    with gravity g₀ = (0, −g, 0) in the plane (V = Σ m_i g y_Gi):
    g_1 = g (m_1 l_c1 c_1 + m_2 (l_1 c_1 + l_c2 c_12)),  g_2 = g m_2 l_c2 c_12;  with g₀ along −z: g = 0.

PPP gantry (``ppp``): the axes z_1, z_2, z_3 are orthogonal and carry the bodies i ≥ j, nothing rotates:
    A = diag(m_1 + m_2 + m_3, m_2 + m_3, m_3), C = 0, g = (−(m_1 + m_2 + m_3) z_1ᵀ g₀, −(m_2 + m_3) z_2ᵀ g₀, −m_3 z_3ᵀ g₀).

Test plan: closed forms above; the course's sum Σ m J_vᵀJ_v + J_ωᵀ I J_ω = pinocchio's CRBA for every preset with
inertia; A symmetric positive definite; ∂A/∂q and Ȧ against finite differences; Ȧ − 2C skew-symmetric;
c_ijk = c_jik; C = pinocchio's computeCoriolisMatrix; τ from the split terms = RNEA; g = ∂V/∂q (finite differences of the course's V);
forward ∘ inverse = identity (with friction and a wrench); τ = Jᵀ F at rest against pinocchio's frame Jacobian;
simulation: constant torque on a prismatic axis gives x = ½ (τ/m) t², the energy of a free frictionless motion
stays constant (RK4 at 1 ms: within 1e-6 of the peak kinetic energy, at least 1 J), gravity compensation holds still, computed torque tracks its reference.
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from server.models.arm import dynamics as D
from server.models.core.errors import ModelInputError
from server.models.engine.pinocchio_model import build_model
from server.models.presets import list_presets, load_preset
from server.models.robot import robot_from_dict

G = 9.81
IN_PLANE = (0.0, -G, 0.0)
PRESETS_WITH_INERTIA = [p["id"] for p in list_presets() if not load_preset(p["id"]).missing_inertia]


def random_state(robot, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.uniform(robot.q_lower, robot.q_upper)
    return q, rng.normal(size=robot.dof), rng.normal(size=robot.dof)


# --- planar 2R, by hand ----------------------------------------------------------------------------

M1, LC1, I1, L1, M2, LC2, I2 = 2.0, 0.2, 0.02712, 0.4, 1.5, 0.15, 0.0115875


def planar_2r_by_hand(q, qd):
    c1, c2, c12, s2 = math.cos(q[0]), math.cos(q[1]), math.cos(q[0] + q[1]), math.sin(q[1])
    a11 = M1 * LC1**2 + I1 + M2 * (L1**2 + LC2**2 + 2 * L1 * LC2 * c2) + I2
    a12 = M2 * (LC2**2 + L1 * LC2 * c2) + I2
    a22 = M2 * LC2**2 + I2
    h = -M2 * L1 * LC2 * s2
    A = np.array([[a11, a12], [a12, a22]])
    C = np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])
    g = G * np.array([M1 * LC1 * c1 + M2 * (L1 * c1 + LC2 * c12), M2 * LC2 * c12])
    c = np.zeros((2, 2, 2))
    c[0, 1, 0] = c[1, 0, 0] = c[1, 1, 0] = h
    c[0, 0, 1] = -h
    return A, C, g, c


@pytest.mark.parametrize("q, qd, qdd", [((0.3, -0.7), (1.2, -0.4), (0.5, 2.0)),
                                        ((2.0, 1.1), (-0.3, 2.5), (-1.0, 0.0)),
                                        ((0.0, 0.0), (0.0, 0.0), (0.0, 0.0))])
def test_planar_2r_closed_form(q, qd, qdd):
    robot = load_preset("planar_2r")
    A, C, g, c = planar_2r_by_hand(q, qd)
    terms = D.dynamic_terms(robot, q, qd, qdd, gravity=IN_PLANE)
    np.testing.assert_allclose(terms.A, A, atol=1e-12)
    np.testing.assert_allclose(D.inertia_matrix_lesson(robot, q), A, atol=1e-12)
    np.testing.assert_allclose(terms.C, C, atol=1e-12)
    np.testing.assert_allclose(D.christoffel(robot, q), c, atol=1e-12)
    np.testing.assert_allclose(terms.g, g, atol=1e-12)
    tau = A @ qdd + C @ qd + g
    np.testing.assert_allclose(D.inverse_dynamics(robot, q, qd, qdd, gravity=IN_PLANE), tau, atol=1e-12)
    # with gravity along −z (the default), parallel to the joint axes, g(q) = 0
    np.testing.assert_allclose(D.gravity_torque(robot, q), 0.0, atol=1e-12)


def test_planar_2r_static_arm_holds_its_weight():
    """Arm horizontal (q = 0) in a vertical plane: τ_1 = g (m_1 l_c1 + m_2 (l_1 + l_c2)), τ_2 = g m_2 l_c2."""
    tau = D.inverse_dynamics(load_preset("planar_2r"), [0, 0], [0, 0], [0, 0], gravity=IN_PLANE)
    np.testing.assert_allclose(tau, [G * (2.0 * 0.2 + 1.5 * 0.55), G * 1.5 * 0.15], atol=1e-12)


# --- PPP gantry ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("q", [(0.0, 0.0, 0.0), (0.5, 0.1, 0.3), (0.2, 0.6, 0.05)])
def test_ppp_diagonal_inertia_and_constant_gravity(q):
    robot = load_preset("ppp")
    m1, m2, m3 = (j.mass for j in robot.joints)
    terms = D.dynamic_terms(robot, q, [0.3, -0.2, 0.1], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(terms.A, np.diag([m1 + m2 + m3, m2 + m3, m3]), atol=1e-12)
    np.testing.assert_allclose(D.inertia_matrix_lesson(robot, q), terms.A, atol=1e-12)
    # q1 moves every carriage along z_0 (up), q2 along y_0, q3 along x_0: only joint 1 carries weight
    np.testing.assert_allclose(terms.g, [(m1 + m2 + m3) * G, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(terms.C, 0.0, atol=1e-12)
    np.testing.assert_allclose(D.christoffel(robot, q), 0.0, atol=1e-12)


# --- every preset: lesson vs engine, identities --------------------------------------------------------

@pytest.mark.parametrize("robot_id", PRESETS_WITH_INERTIA)
def test_course_sum_equals_pinocchio_crba(robot_id):
    robot = load_preset(robot_id)
    for seed in range(3):
        q, _, _ = random_state(robot, seed)
        A = D.inertia_matrix_lesson(robot, q)
        built = build_model(robot)
        crba = pin.crba(built.model, built.data, q)
        np.testing.assert_allclose(A, np.triu(crba) + np.triu(crba, 1).T, atol=1e-10)
        np.testing.assert_allclose(D.inertia_matrix(robot, q), A, atol=1e-10)


@pytest.mark.parametrize("robot_id", PRESETS_WITH_INERTIA)
def test_inertia_matrix_symmetric_positive_definite(robot_id):
    robot = load_preset(robot_id)
    q, _, _ = random_state(robot, 1)
    A = D.inertia_matrix(robot, q)
    assert np.array_equal(A, A.T)
    assert np.linalg.eigvalsh(A).min() > 0.0
    np.linalg.cholesky(A)


@pytest.mark.parametrize("robot_id", PRESETS_WITH_INERTIA)
def test_inertia_derivatives_match_finite_differences(robot_id):
    robot = load_preset(robot_id)
    q, _, _ = random_state(robot, 2)
    dA = D.inertia_derivatives(robot, q)
    eps = 1e-6
    for k in range(robot.dof):
        e = np.zeros(robot.dof)
        e[k] = eps
        fd = (D.inertia_matrix(robot, q + e) - D.inertia_matrix(robot, q - e)) / (2 * eps)
        np.testing.assert_allclose(dA[:, :, k], fd, atol=1e-6)


@pytest.mark.parametrize("robot_id", PRESETS_WITH_INERTIA)
def test_adot_minus_2c_is_skew_symmetric(robot_id):
    robot = load_preset(robot_id)
    q, qd, _ = random_state(robot, 3)
    eps = 1e-6
    A_dot = (D.inertia_matrix(robot, q + eps * qd) - D.inertia_matrix(robot, q - eps * qd)) / (2 * eps)
    N = A_dot - 2.0 * D.coriolis_matrix(robot, q, qd)
    np.testing.assert_allclose(N, -N.T, atol=1e-6)
    assert np.abs(N).max() > 1e-4 or robot_id == "ppp"  # the identity is not trivially 0 = 0


@pytest.mark.parametrize("robot_id", PRESETS_WITH_INERTIA)
def test_christoffel_symmetry_and_rnea(robot_id):
    robot = load_preset(robot_id)
    q, qd, qdd = random_state(robot, 4)
    c = D.christoffel(robot, q)
    np.testing.assert_allclose(c, np.transpose(c, (1, 0, 2)), atol=1e-12)
    terms = D.dynamic_terms(robot, q, qd, qdd, friction=False)
    built = build_model(robot)
    np.testing.assert_allclose(terms.tau, pin.rnea(built.model, built.data, q, qd, qdd), atol=1e-9)
    np.testing.assert_allclose(terms.coriolis, np.einsum("ijk,i,j->k", c, qd, qd), atol=1e-12)
    # pinocchio's own Coriolis matrix (a different algorithm) is the Christoffel one too
    np.testing.assert_allclose(terms.C, pin.computeCoriolisMatrix(built.model, built.data, q, qd), atol=1e-10)


@pytest.mark.parametrize("robot_id", PRESETS_WITH_INERTIA)
def test_gravity_is_gradient_of_potential(robot_id):
    robot = load_preset(robot_id)
    q, _, _ = random_state(robot, 5)
    gravity = (1.0, -2.0, -9.81)
    eps = 1e-6
    fd = np.array([(D.potential_energy_lesson(robot, q + eps * e, gravity)
                    - D.potential_energy_lesson(robot, q - eps * e, gravity)) / (2 * eps) for e in np.eye(robot.dof)])
    np.testing.assert_allclose(D.gravity_torque(robot, q, gravity), fd, atol=1e-6)
    np.testing.assert_allclose(D.gravity_torque_lesson(robot, q, gravity), D.gravity_torque(robot, q, gravity),
                               atol=1e-10)


@pytest.mark.parametrize("robot_id", PRESETS_WITH_INERTIA)
def test_energy_matches_the_lesson(robot_id):
    robot = load_preset(robot_id)
    q, qd, _ = random_state(robot, 6)
    K, V = D.energy(robot, q, qd)
    assert K == pytest.approx(0.5 * qd @ D.inertia_matrix_lesson(robot, q) @ qd, rel=1e-12)
    assert V == pytest.approx(D.potential_energy_lesson(robot, q), rel=1e-12, abs=1e-12)


def friction_robot():
    d = load_preset("rrp").to_dict()
    for row, (fv, fs) in zip(d["joints"], [(0.5, 0.2), (0.3, 0.1), (2.0, 1.5)]):
        row["fv"], row["fs"] = fv, fs
    return robot_from_dict(d)


@pytest.mark.parametrize("robot_id", PRESETS_WITH_INERTIA + ["friction"])
def test_forward_after_inverse_is_identity(robot_id):
    robot = friction_robot() if robot_id == "friction" else load_preset(robot_id)
    q, qd, qdd = random_state(robot, 7)
    wrench = [3.0, -1.0, 2.0, 0.2, 0.1, -0.3]
    tau = D.inverse_dynamics(robot, q, qd, qdd, wrench=wrench)
    np.testing.assert_allclose(D.forward_dynamics(robot, q, qd, tau, wrench=wrench), qdd, atol=1e-8)
    terms = D.dynamic_terms(robot, q, qd, qdd, wrench=wrench)
    np.testing.assert_allclose(terms.tau, tau, atol=1e-9)


def test_friction_opposes_motion():
    robot = friction_robot()
    qd = np.array([1.0, -2.0, 0.0])
    np.testing.assert_allclose(D.friction_torque(robot, qd), [0.5 + 0.2, -0.6 - 0.1, 0.0])
    q = np.zeros(3)
    no_friction = D.inverse_dynamics(robot, q, qd, np.zeros(3), friction=False)
    np.testing.assert_allclose(D.inverse_dynamics(robot, q, qd, np.zeros(3)) - no_friction, [0.7, -0.7, 0.0])


@pytest.mark.parametrize("robot_id", ["planar_2r", "rrp", "puma560", "panda"])
def test_static_wrench_is_transposed_jacobian(robot_id):
    """At rest without gravity, τ = Jᵀ F_e with F_e the wrench the tool exerts, the course's (pinocchio's J)."""
    robot = load_preset(robot_id)
    q, _, _ = random_state(robot, 8)
    F_e = np.array([4.0, -2.0, 1.0, 0.3, -0.5, 0.2])
    zero = np.zeros(robot.dof)
    tau = D.inverse_dynamics(robot, q, zero, zero, gravity=(0, 0, 0), wrench=F_e)
    built = build_model(robot)
    J = pin.computeFrameJacobian(built.model, built.data, q, built.tool_frame_id, pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(tau, J.T @ F_e, atol=1e-10)


def test_missing_inertia_is_refused_naming_the_links():
    d = load_preset("planar_2r").to_dict()
    del d["joints"][1]["mass"]
    robot = robot_from_dict(d)
    with pytest.raises(ModelInputError) as err:
        D.inverse_dynamics(robot, [0, 0], [0, 0], [0, 0])
    assert err.value.field == "robot" and "joints[1]" in err.value.reason and "joints[0]" not in err.value.reason


def test_christoffel_is_bounded():
    row = {"sigma": 0, "a": 0.1, "mass": 1.0, "com": [0.05, 0, 0], "inertia": np.eye(3).tolist()}
    robot = robot_from_dict({"joints": [row] * 13})
    with pytest.raises(ModelInputError, match="at most 12 joints"):
        D.christoffel(robot, np.zeros(13))


# --- simulation ------------------------------------------------------------------------------------

def test_constant_force_on_a_prismatic_axis():
    """PPP without gravity, F_3 = 1 N on the x carriage (A_33 = m_3): q_3 = q_3(0) + ½ (F_3/m_3) t² (RK4 exact)."""
    robot = load_preset("ppp")
    sim = D.simulate(robot, [0.1, 0.2, 0.0], [0, 0, 0], 1.0, 0.01, D.Control("constant", tau=[0, 0, 1.0]),
                     gravity=(0, 0, 0))
    np.testing.assert_allclose(sim.q[:, 2], 0.5 * (1.0 / 2.0) * sim.t**2, atol=1e-12)
    np.testing.assert_allclose(sim.q[:, :2], [[0.1, 0.2]] * len(sim.t), atol=1e-12)
    assert sim.t[-1] == pytest.approx(1.0) and len(sim.t) == 101


@pytest.mark.parametrize("robot_id, gravity, duration", [("planar_2r", IN_PLANE, 3.0), ("puma560", None, 2.0),
                                                         ("panda", None, 2.0)])
def test_free_motion_conserves_energy(robot_id, gravity, duration):
    """Zero torque, no friction: E = K + V stays within 1e-6 of the peak kinetic energy (at least 1 J)
    (RK4, 1 ms) while the robot falls."""
    robot = load_preset(robot_id)
    q0 = robot.q_home() + 0.3
    sim = D.simulate(robot, q0, np.full(robot.dof, 0.5), duration, 1e-3, D.Control("zero"), gravity=gravity,
                     friction=False)
    assert not sim.diverged
    assert np.abs(sim.q[-1] - q0).max() > 0.1              # it moved (fell)
    K = np.array([D.energy(robot, q, v, gravity)[0] for q, v in zip(sim.q[::10], sim.qd[::10])])
    assert K.max() - K.min() > 0.1                         # energy changed form: a non-trivial check
    assert np.abs(sim.energy - sim.energy[0]).max() < 1e-6 * max(1.0, K.max())


def test_simulation_energy_is_kinetic_plus_potential():
    """Each sample: energy = kinetic + potential, and (K, V) are those of D.energy at (q, q̇)."""
    robot = load_preset("puma560")
    sim = D.simulate(robot, robot.q_home() + 0.3, np.full(robot.dof, 0.5), 0.2, 1e-3, D.Control("zero"))
    assert sim.potential.shape == sim.energy.shape == sim.kinetic.shape == sim.t.shape
    np.testing.assert_allclose(sim.energy, sim.kinetic + sim.potential, rtol=0, atol=1e-12)
    for k in (0, len(sim.t) // 2, len(sim.t) - 1):
        K, V = D.energy(robot, sim.q[k], sim.qd[k])
        assert sim.kinetic[k] == pytest.approx(K, abs=1e-12) and sim.potential[k] == pytest.approx(V, abs=1e-12)
    assert np.ptp(sim.potential) > 0.01                    # V changes as the robot falls: a non-trivial check


def test_semi_implicit_is_first_order():
    """Semi-implicit Euler is first order here (A depends on q: not symplectic in (q, q̇)): halving dt about
    halves its energy error; RK4 at the coarser step is orders of magnitude better."""
    robot = load_preset("planar_2r")

    def drift(dt, integrator):
        sim = D.simulate(robot, [0.5, 0.0], [0, 0], 2.0, dt, gravity=IN_PLANE, integrator=integrator)
        return np.abs(sim.energy - sim.energy[0]).max()

    coarse, fine = drift(2e-3, "semi_implicit"), drift(1e-3, "semi_implicit")
    assert 0.35 < fine / coarse < 0.7
    assert drift(2e-3, "rk4") < 1e-4 * coarse


def test_friction_dissipates_energy():
    d = load_preset("rrp").to_dict()
    for row in d["joints"]:
        row["fv"] = 0.4
    viscous = robot_from_dict(d)
    sim = D.simulate(viscous, [0.0, 0.0, -0.1], [2.0, -1.0, 0.1], 2.0, 1e-3, gravity=(0, 0, 0))
    assert np.all(np.diff(sim.energy) <= 1e-12)            # dE/dt = −q̇ᵀ F_v q̇ ≤ 0
    assert sim.energy[-1] < 0.5 * sim.energy[0]
    # Coulomb friction stops the motion (sgn(q̇) switching near q̇ = 0 chatters at the 1e-7 J level)
    coulomb = D.simulate(friction_robot(), [0.0, 0.0, -0.1], [2.0, -1.0, 0.1], 2.0, 1e-3, gravity=(0, 0, 0))
    assert np.all(np.diff(coulomb.energy) <= 1e-6)
    assert coulomb.energy[-1] < 1e-3 * coulomb.energy[0]


def test_gravity_compensation_holds_still():
    robot = load_preset("puma560")
    q0 = np.array([0.2, -0.5, 0.3, 0.1, 0.4, -0.2])
    sim = D.simulate(robot, q0, np.zeros(6), 1.0, 1e-3, D.Control("gravity"))
    np.testing.assert_allclose(sim.q, np.tile(q0, (len(sim.t), 1)), atol=1e-9)
    fall = D.simulate(robot, q0, np.zeros(6), 1.0, 1e-3, D.Control("zero"))
    assert np.abs(fall.q[-1] - q0).max() > 0.1


@pytest.mark.parametrize("robot_id", ["planar_2r", "puma560", "rrp"])
def test_computed_torque_tracks_its_reference(robot_id):
    robot = load_preset(robot_id)
    q0 = robot.q_home()
    goal = np.clip(q0 + 0.4, robot.q_lower, robot.q_upper) if robot_id != "rrp" else np.array([0.5, -0.4, -0.1])
    sim = D.simulate(robot, q0, np.zeros(robot.dof), 3.0, 1e-3, D.Control("computed_torque", q_ref=goal))
    assert sim.q_ref is not None and not sim.diverged
    np.testing.assert_allclose(sim.q_ref[-1], goal, atol=1e-12)   # the reference reached its goal
    assert np.abs(sim.q - sim.q_ref).max() < 1e-3
    np.testing.assert_allclose(sim.q[-1], goal, atol=1e-4)


def test_pd_with_gravity_compensation_reaches_set_point():
    robot = load_preset("planar_2r")
    goal = np.array([0.8, -0.5])
    sim = D.simulate(robot, [0, 0], [0, 0], 3.0, 1e-3, D.Control("pd", q_ref=goal, gravity_compensation=True),
                     gravity=IN_PLANE)
    np.testing.assert_allclose(sim.q[-1], goal, atol=1e-3)
    plain = D.simulate(robot, [0, 0], [0, 0], 3.0, 1e-3, D.Control("pd", q_ref=goal), gravity=IN_PLANE)
    assert np.abs(plain.q[-1] - goal).max() > 1e-2           # without compensation: a static error


def test_divergence_is_reported_with_finite_samples():
    robot = load_preset("puma560")
    sim = D.simulate(robot, np.zeros(6), np.zeros(6), 1.0, 1e-2,
                     D.Control("pd", q_ref=np.full(6, 0.5), kp=1e7, kd=0.0))
    assert sim.diverged and "diverged" in sim.reason
    assert len(sim.t) < 101
    assert all(np.all(np.isfinite(x)) for x in (sim.q, sim.qd, sim.tau, sim.energy))


def test_simulation_is_bounded():
    with pytest.raises(ModelInputError) as err:
        D.simulate(load_preset("planar_2r"), [0, 0], [0, 0], 1000.0, 1e-4)
    assert err.value.field == "dt"
    with pytest.raises(ModelInputError) as err:
        D.simulate(load_preset("planar_2r"), [0, 0], [0, 0], 1.0, 1e-3, D.Control("pd"))
    assert err.value.field == "control.q_ref"
