"""Jacobians, singularities, ellipsoids, statics and the MDI, checked against finite differences of the
forward model, pinocchio, and hand-derived planar 2R values."""
import math

import numpy as np
import pinocchio as pin
import pytest

from server.models.arm import differential as d
from server.models.arm.geometric import forward, tool_transform
from server.models.core.errors import ModelInputError
from server.models.core.spatial import matrix_to
from server.models.engine.pinocchio_model import build_model
from server.models.presets import list_presets, load_preset

PRESETS = [p["id"] for p in list_presets()]
H = 1e-6


def _random_q(robot, seed=3):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.q_lower, robot.q_upper) * 0.9


def _rotation_vector(R):
    aa = matrix_to("axis_angle", R).value
    return aa[:3] * aa[3]


def _fd_jacobian(robot, q):
    T0 = tool_transform(robot, q)
    J = np.zeros((6, robot.dof))
    for j in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[j] = H
        Tp, Tm = tool_transform(robot, q + dq), tool_transform(robot, q - dq)
        J[:3, j] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * H)
        J[3:, j] = (_rotation_vector(Tp[:3, :3] @ T0[:3, :3].T) - _rotation_vector(Tm[:3, :3] @ T0[:3, :3].T)) / (2 * H)
    return J


@pytest.mark.parametrize("robot_id", PRESETS)
def test_jacobian_matches_finite_differences(robot_id):
    robot = load_preset(robot_id)
    for seed in (1, 2):
        q = _random_q(robot, seed)
        fd = _fd_jacobian(robot, q)
        np.testing.assert_allclose(d.tool_jacobian(robot, forward(robot, q)), fd, atol=1e-6)   # course formula
        np.testing.assert_allclose(d.geometric_jacobian(robot, q), fd, atol=1e-6)              # fast path


@pytest.mark.parametrize("robot_id", PRESETS)
def test_jacobian_matches_pinocchio_local_world_aligned(robot_id):
    robot = load_preset(robot_id)
    pr = build_model(robot)
    q = _random_q(robot, 5)
    pin.computeJointJacobians(pr.model, pr.data, q)
    pin.updateFramePlacements(pr.model, pr.data)
    J_pin = pin.getFrameJacobian(pr.model, pr.data, pr.tool_frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    fm = forward(robot, q)
    J_course = d.tool_jacobian(robot, fm)          # z_j × (P − O_j), z_j columns from the DHM frames
    np.testing.assert_allclose(J_course, J_pin, atol=1e-10)
    # projected in the tool frame R_{n+1}: pinocchio's LOCAL Jacobian
    J_local = pin.computeFrameJacobian(pr.model, pr.data, q, pr.tool_frame_id, pin.ReferenceFrame.LOCAL)
    np.testing.assert_allclose(d.project(J_course, fm.T[:3, :3]), J_local, atol=1e-10)
    np.testing.assert_allclose(d.geometric_jacobian(robot, q, frame="tool"), J_local, atol=1e-10)
    # projected in R_2: the same velocities in R_2's axes
    R2 = fm.frames[1][:3, :3]
    np.testing.assert_allclose(d.geometric_jacobian(robot, q, frame=2)[:3], R2.T @ J_course[:3], atol=1e-10)


def test_point_jacobian_of_a_body_point():
    robot = load_preset("puma560")
    q = _random_q(robot)
    point = np.array([0.05, -0.02, 0.1])
    J = d.point_jacobian(robot, q, 3, point)
    assert np.all(J[:, 3:] == 0.0)
    fm = forward(robot, q)
    for j in range(3):
        dq = np.zeros(6)
        dq[j] = H
        p = [forward(robot, q + s * dq).frames[2] @ np.append(point, 1.0) for s in (1, -1)]
        np.testing.assert_allclose(J[:3, j], (p[0][:3] - p[1][:3]) / (2 * H), atol=1e-7)
    np.testing.assert_allclose(J[3:, 0], fm.frames[0][:3, 2])
    with pytest.raises(ModelInputError):
        d.point_jacobian(robot, q, 7)


@pytest.mark.parametrize("representation", ["bryant", "euler_zxz", "rpy", "quaternion", "axis_angle",
                                            "partial_cosines", "matrix"])
def test_analytic_jacobian_is_the_derivative_of_the_representation(representation):
    robot = load_preset("puma560")
    q = np.array([0.3, -0.6, 0.4, 0.5, 0.7, -0.4])
    Ja = d.analytic_jacobian(robot, q, representation)
    assert not Ja.singular
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = H
        Tp, Tm = tool_transform(robot, q + dq), tool_transform(robot, q - dq)
        xp = np.concatenate([Tp[:3, 3], np.ravel(matrix_to(representation, Tp[:3, :3]).value)])
        xm = np.concatenate([Tm[:3, 3], np.ravel(matrix_to(representation, Tm[:3, :3]).value)])
        np.testing.assert_allclose(Ja.J[:, j], (xp - xm) / (2 * H), atol=1e-6)


def test_representation_singularity_is_reported():
    robot = load_preset("planar_2r")                        # tool z stays z_0: Euler θ = 0
    Ja = d.analytic_jacobian(robot, [0.3, 0.4], "euler_zxz")
    assert Ja.singular and np.all(np.isfinite(Ja.J))
    assert not d.analytic_jacobian(robot, [0.3, 0.4], "quaternion").singular


def test_planar_2r_manipulability_singularity_and_ellipsoid():
    robot = load_preset("planar_2r")                        # l1 = 0.4, l2 = 0.3
    rows = d.TASKS["planar"]
    J = d.geometric_jacobian(robot, [0.2, 0.7])[list(rows)]
    info = d.analyze(J)
    assert info.manipulability == pytest.approx(0.4 * 0.3 * math.sin(0.7))   # w = l1·l2·|sin q2|
    assert abs(info.det) == pytest.approx(0.4 * 0.3 * math.sin(0.7))
    assert info.rank == 2 and not info.singular
    assert info.condition_number == pytest.approx(info.singular_values[0] / info.singular_values[1])
    stretched = d.analyze(d.geometric_jacobian(robot, [0.2, 0.0])[list(rows)])
    assert stretched.singular and stretched.rank == 1 and stretched.manipulability == pytest.approx(0, abs=1e-12)
    # the lost task direction is along the stretched arm
    np.testing.assert_allclose(abs(stretched.task_directions[0] @ [math.cos(0.2), math.sin(0.2)]), 1.0, atol=1e-9)
    J_full = d.geometric_jacobian(robot, [0.2, 0.7])
    ell = d.velocity_ellipsoid(J_full, tool_transform(robot, [0.2, 0.7])[:3, 3], rows)
    np.testing.assert_allclose(ell.radii[:2], info.singular_values)
    assert ell.radii[2] == 0.0
    np.testing.assert_allclose(ell.axes @ ell.axes.T, np.eye(3), atol=1e-12)
    force = d.force_ellipsoid(J_full, ell.center, rows)
    np.testing.assert_allclose(force.radii[:2], 1 / info.singular_values)
    other = d.velocity_ellipsoid(d.geometric_jacobian(robot, [0.2, 1.5]), ell.center, rows)
    assert not np.allclose(other.radii, ell.radii)


def test_default_tasks_of_the_presets():
    assert d.default_task(load_preset("planar_2r")) == "planar"
    assert d.default_task(load_preset("planar_3r")) == "planar_pose"
    assert d.default_task(load_preset("scara")) == "position_yaw"
    assert d.default_task(load_preset("rrp")) == "position"
    assert d.default_task(load_preset("puma560")) == "full"


def test_statics_known_answer_and_virtual_work():
    robot = load_preset("planar_2r")
    np.testing.assert_allclose(d.statics(robot, [0.0, 0.0], [0, 1, 0, 0, 0, 0]), [0.7, 0.3])
    robot = load_preset("puma560")
    q, F, qdot = _random_q(robot), np.arange(1.0, 7.0), np.linspace(-1, 1, 6)
    tau = d.statics(robot, q, F)
    assert tau @ qdot == pytest.approx(F @ (d.geometric_jacobian(robot, q) @ qdot))
    with pytest.raises(ModelInputError):
        d.statics(robot, q, [1, 2, 3])


def test_mdi_methods_solve_compatible_velocities():
    robot = load_preset("puma560")
    q = np.array([0.3, -0.6, 0.4, 0.5, 0.7, -0.4])
    J = d.geometric_jacobian(robot, q)
    xdot = np.array([0.1, -0.05, 0.02, 0.1, 0.0, -0.2])
    for method in ("inverse", "pinv", "weighted"):
        res = d.mdi_from_jacobian(J, xdot, method, weights=np.arange(1.0, 7.0))
        assert res.compatible
        np.testing.assert_allclose(J @ res.qdot, xdot, atol=1e-10)
        np.testing.assert_allclose(res.residual, 0, atol=1e-10)
    np.testing.assert_allclose(d.mdi_from_jacobian(J, xdot, "inverse").qdot, np.linalg.solve(J, xdot))


def test_weighted_pseudo_inverse_minimises_the_weighted_norm():
    robot = load_preset("planar_3r")
    J = d.geometric_jacobian(robot, [0.3, 0.5, 0.2])[[0, 1]]
    xdot = np.array([0.1, 0.05])
    W = np.diag([1.0, 10.0, 100.0])
    qw = d.mdi_from_jacobian(J, xdot, "weighted", weights=W).qdot
    qp = d.mdi_from_jacobian(J, xdot, "pinv").qdot
    np.testing.assert_allclose(qw, np.linalg.inv(W) @ J.T @ np.linalg.solve(J @ np.linalg.inv(W) @ J.T, xdot))
    assert qw @ W @ qw < qp @ W @ qp
    assert np.linalg.norm(qp) < np.linalg.norm(qw)


def test_null_space_term_leaves_the_task_velocity_unchanged():
    robot = load_preset("panda")
    q = _random_q(robot)
    J = d.geometric_jacobian(robot, q)
    xdot = np.array([0.1, 0.0, -0.1, 0.2, 0.1, 0.0])
    base = d.mdi_from_jacobian(J, xdot, "pinv")
    for qdot0 in (np.linspace(-1, 1, 7), d.secondary_velocity(robot, q, "joint_limits"),
                  d.secondary_velocity(robot, q, "manipulability")):
        res = d.mdi_from_jacobian(J, xdot, "pinv", qdot0=qdot0)
        assert not np.allclose(res.qdot, base.qdot)
        np.testing.assert_allclose(J @ res.qdot, J @ base.qdot, atol=1e-10)


def test_secondary_objectives_improve_their_criterion():
    robot = load_preset("planar_3r")
    q = np.array([0.3, 0.2, 0.1])
    g = d.manipulability_gradient(robot, q, "planar")
    assert d.manipulability(robot, q + 1e-3 * g, "planar") > d.manipulability(robot, q, "planar")
    robot = load_preset("puma560")
    q = robot.q_upper * 0.9
    step = q + 0.01 * d.joint_limit_gradient(robot, q)
    centre = (robot.q_lower + robot.q_upper) / 2
    assert np.all(np.abs(step - centre) < np.abs(q - centre))       # every joint moves back towards its centre


def test_dls_stays_bounded_at_a_singularity_and_compatibility_is_tested():
    robot = load_preset("planar_2r")
    J = d.geometric_jacobian(robot, [0.0, 0.0])[[0, 1]]          # arm stretched along x
    radial, tangential = np.array([0.1, 0.0]), np.array([0.0, 0.1])
    mu = 0.05
    res = d.mdi_from_jacobian(J, radial, "dls", damping=mu)
    assert np.all(np.isfinite(res.qdot)) and np.linalg.norm(res.qdot) <= np.linalg.norm(radial) / (2 * mu) + 1e-12
    assert not res.compatible and np.linalg.norm(res.residual) == pytest.approx(0.1)
    assert not d.mdi_from_jacobian(J, radial, "inverse").compatible
    assert d.mdi_from_jacobian(J, tangential, "pinv").compatible
    near = d.geometric_jacobian(robot, [0.0, 1e-7])[[0, 1]]
    assert np.linalg.norm(d.mdi_from_jacobian(near, radial, "dls", damping=mu).qdot) <= 0.1 / (2 * mu) + 1e-12


def test_bad_inputs_raise_model_input_errors():
    robot = load_preset("planar_2r")
    with pytest.raises(ModelInputError):
        d.geometric_jacobian(robot, [0.0])
    J = d.geometric_jacobian(robot, [0.1, 0.2])
    with pytest.raises(ModelInputError):
        d.mdi_from_jacobian(J, np.zeros(6), "inverse")                    # 6×2 is not square
    with pytest.raises(ModelInputError):
        d.mdi_from_jacobian(J[[0, 1]], [1.0, 0.0], "weighted", weights=[1.0, -1.0])
    with pytest.raises(ModelInputError):
        d.task_rows("sideways")


def test_single_joint_robot_has_a_6_by_1_jacobian():
    from server.models.robot import robot_from_dict
    robot = robot_from_dict({"name": "1R", "joints": [{"sigma": 0}], "tool": {"xyz": [0.5, 0, 0], "rpy": [0, 0, 0]}})
    J = d.geometric_jacobian(robot, [0.0])
    assert J.shape == (6, 1)
    np.testing.assert_allclose(J[:, 0], [0, 0.5, 0, 0, 0, 1])
    assert d.tool_pose_and_jacobian(robot, np.array([0.0]))[1].shape == (6, 1)


def test_ragged_or_overflowing_mdi_inputs_name_their_field():
    robot = load_preset("panda")
    q = _random_q(robot)
    for weights in ([[1.0, 2.0], [3.0]], [[1.0] * 7] * 6, "heavy"):
        with pytest.raises(ModelInputError) as err:
            d.solve_mdi(robot, q, [1, 0, 0, 0, 0, 0], "weighted", weights=weights)
        assert err.value.field == "weights"
    with pytest.raises(ModelInputError) as err:
        d.solve_mdi(load_preset("puma560"), [0.1] * 6, [1e308] * 6)
    assert err.value.field == "xdot"
    with pytest.raises(ModelInputError) as err:
        d.solve_mdi(robot, q, [1e-3] * 6, qdot0=[1e308] * 7)
    assert err.value.field == "qdot0"


def test_solve_mdi_takes_the_task_from_the_size_of_xdot():
    robot = load_preset("planar_3r")
    q = np.array([0.3, 0.5, 0.2])
    J = d.tool_jacobian(robot, forward(robot, q))
    for xdot, rows in (([0.1, -0.2], [0, 1]), ([0.1, -0.2, 0.0], [0, 1, 2])):
        res = d.solve_mdi(robot, q, xdot)
        np.testing.assert_allclose(res.qdot, np.linalg.pinv(J[rows]) @ np.array(xdot), atol=1e-12)
    res = d.solve_mdi(robot, q, [0.1, -0.2, 0.3], task="planar_pose", qdot0="joint_limits")
    np.testing.assert_allclose(J[[0, 1, 5]] @ res.qdot, [0.1, -0.2, 0.3], atol=1e-12)
    with pytest.raises(ModelInputError) as err:
        d.solve_mdi(robot, q, [0.1] * 5)
    assert err.value.field == "xdot"


def test_jacobian_report_rows_frame_and_ellipsoids():
    robot = load_preset("puma560")
    q = _random_q(robot)
    J = d.geometric_jacobian(robot, q)
    R = tool_transform(robot, q)[:3, :3]
    rep = d.jacobian_report(robot, q, frame="tool", task="position")
    assert rep.rows == (0, 1, 2) and rep.task == "position"
    np.testing.assert_allclose(rep.J, R.T @ J[:3], atol=1e-12)
    np.testing.assert_allclose(rep.analysis.singular_values, np.linalg.svd(J[:3], compute_uv=False), atol=1e-12)
    np.testing.assert_allclose(rep.velocity.radii, np.linalg.svd(J[:3], compute_uv=False), atol=1e-12)
    np.testing.assert_allclose(rep.force.radii, 1 / rep.velocity.radii, rtol=1e-9)
    np.testing.assert_allclose(rep.velocity.center, tool_transform(robot, q)[:3, 3])
    assert d.jacobian_report(robot, np.zeros(6)).singular                     # wrist singular at q = 0
    analytic = d.jacobian_report(load_preset("planar_2r"), [0.3, 0.2], "analytic", representation="euler_zxz")
    assert analytic.singular and analytic.J.shape == (6, 2) and analytic.note
    with pytest.raises(ModelInputError) as err:
        d.jacobian_report(robot, q, "hessian")
    assert err.value.field == "kind"
    with pytest.raises(ModelInputError) as err:
        d.jacobian_report(robot, q[:5])
    assert err.value.field == "q"
