"""MGI: every closed-form solution reproduces its target and the set equals what a numeric solver finds
from many seeds; numeric methods converge on reachable targets, respect the limits, and report the
unreachable ones within their bounds."""
import math

import numpy as np
import pinocchio as pin
import pytest

from server.models.arm import inverse_closed_form as closed
from server.models.arm.differential import TASKS
from server.models.arm.geometric import tool_transform
from server.models.arm.inverse_geometric import pose_error, solve_ik
from server.models.core.limits import MAX_ITERATIONS
from server.models.presets import load_preset
from server.models.robot import robot_from_dict

TASK_ROW_NAMES = ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z")
ANALYTIC = {"planar_2r": 2, "planar_3r": 2, "rrp": 2, "scara": 2, "rrprrr": 4, "puma560": 8, "tx2_60": 8}


def _targets(robot, count, seed=11):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(robot.q_lower, robot.q_upper)
        yield q, tool_transform(robot, q)


def _task_miss(robot, q, T, rows) -> float:
    """‖task rows of [p_d − p; log(R_d·Rᵀ)]‖ at q, from pinocchio's pose and log3 alone (the solvers minimise
    ``kernels.pose_error``; this check does not share it)."""
    T_q = tool_transform(robot, q)
    e = np.concatenate([T[:3, 3] - T_q[:3, 3], pin.log3(T[:3, :3] @ T_q[:3, :3].T)])
    return float(np.linalg.norm(e[list(rows)]))


def test_pose_error_known_values():
    from server.models.core.spatial import homogeneous, rot_x, rot_z

    T_d = homogeneous(rot_z(0.3), [1.0, 2.0, 3.0])
    np.testing.assert_allclose(pose_error(np.eye(4), T_d), [1, 2, 3, 0, 0, 0.3], atol=1e-15)
    T = homogeneous(rot_x(0.2), [0.5, 0.0, 0.0])
    # remaining rotation R_d·Rᵀ = Rot(z, 0.3)·Rot(x, −0.2): its rotation vector, from pinocchio
    np.testing.assert_allclose(pose_error(T, T_d)[3:], pin.log3(rot_z(0.3) @ rot_x(-0.2)), atol=1e-14)
    np.testing.assert_allclose(pose_error(T, T_d)[:3], [0.5, 2.0, 3.0], atol=1e-15)


def _same_q(robot, a, b, tol=1e-6):
    diff = a - b
    diff = np.where(robot.sigma == 0, np.remainder(diff + math.pi, 2 * math.pi) - math.pi, diff)
    return np.max(np.abs(diff)) < tol


@pytest.mark.parametrize("robot_id,max_solutions", ANALYTIC.items())
def test_every_analytic_solution_reproduces_its_target(robot_id, max_solutions):
    robot = load_preset(robot_id)
    assert closed.recognise(robot) is not None
    for q, T in _targets(robot, 15):
        res = solve_ik(robot, T, "analytic")
        assert res.converged, res.reason
        assert 1 <= len(res.solutions) <= max_solutions
        rows = TASKS[res.task]
        for s in res.solutions:
            assert np.all(s >= robot.q_lower - 1e-9) and np.all(s <= robot.q_upper + 1e-9)
            assert _task_miss(robot, s, T, rows) < 1e-8
        if res.task == "full" or robot_id in ("planar_2r", "planar_3r"):
            assert any(_same_q(robot, s, q) for s in res.solutions)   # the generating q is found


def test_puma_and_tx2_have_eight_solutions_before_joint_limits():
    for robot_id in ("puma560", "tx2_60"):
        robot = load_preset(robot_id)
        form = closed.recognise(robot)
        for _, T in _targets(robot, 10):
            raw = closed.candidates(robot, form, T, robot.q_home())
            assert len(raw) == 8
            for q in raw:
                assert _task_miss(robot, q, T, range(6)) < 1e-9
            assert not any(_same_q(robot, raw[i], raw[k]) for i in range(8) for k in range(i))


@pytest.mark.parametrize("robot_id", ["puma560", "rrprrr", "scara"])
def test_analytic_set_matches_a_many_seed_numeric_search(robot_id):
    robot = load_preset(robot_id)
    q_true, T = next(_targets(robot, 1, seed=4))
    analytic = solve_ik(robot, T, "analytic").solutions
    rng = np.random.default_rng(0)
    found = []
    for _ in range(120):
        res = solve_ik(robot, T, "dls", q0=rng.uniform(robot.q_lower, robot.q_upper), restarts=0,
                       task=solve_ik(robot, T, "analytic").task)
        if res.converged and not any(_same_q(robot, res.q, f, 1e-5) for f in found):
            found.append(res.q)
    assert all(any(_same_q(robot, f, a, 1e-5) for a in analytic) for f in found)   # nothing beyond the set
    assert len(found) == len(analytic)                                              # and the whole set


def test_a_users_own_table_of_the_same_structure_is_solved():
    puma = load_preset("puma560").to_dict()
    mine = dict(puma, name="my 6R")
    joints = [dict(j) for j in puma["joints"]]
    joints[2]["a"] = 0.55            # other link lengths and offsets, same structure
    joints[2]["r"] = 0.12
    joints[3]["r"] = 0.37
    joints[0]["r"] = 0.6
    mine["joints"] = joints
    robot = robot_from_dict(mine)
    assert closed.recognise(robot).family == "wrist"
    for q, T in _targets(robot, 5):
        res = solve_ik(robot, T)
        assert res.method == "analytic" and res.converged
        assert any(_same_q(robot, s, q) for s in res.solutions)
    planar = robot_from_dict({"name": "my 2R", "joints": [{"sigma": 0, "r": 0.1}, {"sigma": 0, "a": 1.2}],
                              "tool": {"xyz": [0.5, 0.2, 0.0], "rpy": [0, 0, 0]}})
    q = np.array([0.7, -1.1])
    res = solve_ik(planar, tool_transform(planar, q), task="planar")
    assert res.method == "analytic" and len(res.solutions) == 2 and any(_same_q(planar, s, q) for s in res.solutions)
    # a full T asks the orientation too: of the two elbows, only the generating one gives q_1 + q_2
    res = solve_ik(planar, tool_transform(planar, q))
    assert res.converged and len(res.solutions) == 1 and _same_q(planar, res.solutions[0], q)


def test_analytic_at_a_wrist_singularity():
    robot = load_preset("puma560")
    q = np.array([0.2, -0.5, 0.3, 0.4, 0.0, 0.1])           # q5 = 0: z4 and z6 aligned
    T = tool_transform(robot, q)
    res = solve_ik(robot, T, "analytic", q0=q)
    assert res.converged and _task_miss(robot, res.q, T, range(6)) < 1e-9


@pytest.mark.parametrize("robot_id", ["puma560", "tx2_60"])
@pytest.mark.parametrize("q5", [1e-8, 1e-7, 1e-6, 3e-6])
def test_analytic_within_a_hair_of_a_wrist_singularity(robot_id, q5):
    # sin θ_5 between 1e-9 (the singular case) and 1e-5, where θ_4 and θ_6 are now read by Cramer's rule (their
    # type 2 determinant (sin α·sin θ_5)² is below EPS): each wrist still reaches T
    robot = load_preset(robot_id)
    q = np.array([0.3, -0.4, 0.5, 0.7, q5, -0.2])
    T = tool_transform(robot, q)
    res = solve_ik(robot, T, "analytic", q0=q)
    assert res.converged and _task_miss(robot, res.q, T, TASKS["full"]) < 1e-7
    assert any(_task_miss(robot, s, T, TASKS["full"]) < 1e-7 for s in res.solutions)


def test_the_stretched_tx2_60_is_reached_at_the_pose_the_lab_shows():
    # upright (q = 0) its elbow is stretched and its wrist singular; the Inverse tab shows that tool pose rounded to
    # 1 mm, 2e-16 m off the exact one: the elbow's double root then splits by ~1e-8 rad, sin θ_5 is no longer 0, and
    # the wrist found no θ_4: "out of reach: the target is outside the workspace"
    robot = load_preset("tx2_60")
    T = tool_transform(robot, np.zeros(6)).round(3)
    res = solve_ik(robot, T, q0=np.zeros(6))
    assert res.converged and res.method == "analytic"
    assert np.abs(res.q).max() < 1e-6 and _task_miss(robot, res.q, T, TASKS["full"]) < 1e-7


def test_analytic_out_of_reach_is_a_stated_answer():
    robot = load_preset("puma560")
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.0]
    res = solve_ik(robot, T, "analytic")
    assert not res.converged and "out of reach" in res.reason and res.solutions == []
    assert np.all(np.isfinite(res.q)) and math.isfinite(res.error)


def test_solutions_beyond_the_joint_limits_are_counted_and_said():
    puma = load_preset("puma560")
    q = np.array([1.2, -0.5, 0.3, 0.4, 0.6, 0.1])
    T = tool_transform(puma, q)
    description = puma.to_dict()
    description["joints"][0] = dict(description["joints"][0], q_min=-0.5, q_max=0.5)   # q1 = 1.2 now out of range
    narrow = robot_from_dict(description)
    every = solve_ik(puma, T, "analytic")
    assert every.converged and all(abs(s[0]) > 0.5 for s in every.solutions)   # no solution has |q1| ≤ 0.5
    res = solve_ik(narrow, T, "analytic")
    assert not res.converged and res.solutions == []
    assert res.reason.startswith("out of reach: every solution is beyond the joint limits")
    # the solutions are still answered, each marked outside the limits, and counted in the reason
    assert len(res.all_solutions) == len(every.all_solutions) and not any(res.within_limits)
    assert f"{len(res.all_solutions)} solutions outside the joint limits" in res.reason
    assert np.all(res.q >= narrow.q_lower) and np.all(res.q <= narrow.q_upper)


def test_analytic_solutions_do_not_depend_on_a_q0_outside_the_limits():
    robot = load_preset("puma560")
    T = tool_transform(robot, np.array([0.3, -0.6, 0.4, 0.2, 0.5, -0.1]))
    inside = solve_ik(robot, T, "analytic")
    outside = solve_ik(robot, T, "analytic", q0=np.array([10.0, 0, 0, 0, 0, 0]))
    assert outside.converged and len(outside.solutions) == len(inside.solutions)


def _answer(result) -> tuple:
    """Every field of an IKResult, arrays as lists."""
    return (result.converged, result.q.tolist(), [q.tolist() for q in result.solutions], result.iterations,
            result.error, result.reason, result.history, result.method, result.task, result.beyond_limits,
            result.rows, result.left_out, result.residual, [q.tolist() for q in result.all_solutions],
            result.within_limits)


@pytest.mark.parametrize("robot_id", ["rrprrr", "puma560", "tx2_60"])
def test_a_float64_frame_on_a_wrist_arm_answers_as_the_checked_path(robot_id):
    # a float64 T and q0 take the compiled checks and solve (_wrist_solve); a T given as lists goes through
    # target_from_matrix's checks, analytic_ik and _account: the same answer, field for field, bit for bit,
    # including the targets with no solution within the limits and those out of reach (answered by the latter)
    robot = load_preset(robot_id)
    rng = np.random.default_rng(5)
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    wide = rng.uniform(robot.q_lower - 1.0, robot.q_upper + 1.0, size=(12, robot.dof))
    frames = [T for _, T in _targets(robot, 24)] + [tool_transform(robot, q) for q in wide] + [far]
    for T in frames:
        for q0 in (None, rng.uniform(robot.q_lower, robot.q_upper)):
            fast = solve_ik(robot, T, q0=q0)
            usual = solve_ik(robot, T.tolist(), q0=None if q0 is None else q0.tolist())
            assert _answer(fast) == _answer(usual)
            assert _answer(solve_ik(robot, T, "analytic", q0=q0)) == _answer(usual)


def test_a_float64_frame_on_a_wrist_arm_skips_the_python_checks(monkeypatch):
    from server.models.arm import inverse_geometric

    def unused(*_):
        raise AssertionError("the Python path ran")

    robot = load_preset("puma560")
    T = tool_transform(robot, np.array([0.3, -0.6, 0.4, 0.2, 0.5, -0.1]))
    solve_ik(robot, T)                                     # the robot's closed form and task, found once
    monkeypatch.setattr(inverse_geometric, "_checked_matrix", unused)
    monkeypatch.setattr(inverse_geometric, "analytic_ik", unused)
    result = solve_ik(robot, T, q0=robot.q_home())
    assert result.converged and len(result.all_solutions) == 8 and result.rows == TASK_ROW_NAMES
    assert _task_miss(robot, result.q, T, TASKS["full"]) < 1e-9


def test_a_q0_within_wide_limits_is_kept_as_it_is():
    # UR5 joints range over ±2π: a q0 that already reaches the target comes back unchanged, not 2π away
    robot = load_preset("ur5")
    q0 = np.array([0.3, -1.0, 1.0, 0.2, 0.5, 0.1])
    res = solve_ik(robot, tool_transform(robot, q0), "dls", q0=q0)
    assert res.converged and res.iterations == 0
    np.testing.assert_array_equal(res.q, q0)


@pytest.mark.parametrize("method", ["newton", "pinv", "dls"])
@pytest.mark.parametrize("robot_id", ["puma560", "ur5", "panda", "prrrrp"])
def test_numeric_ik_converges_on_reachable_targets_within_limits(robot_id, method):
    robot = load_preset(robot_id)
    for _, T in _targets(robot, 4, seed=21):
        res = solve_ik(robot, T, method, q0=robot.q_home())
        assert res.converged, res.reason
        assert res.error <= 1e-9 and len(res.history) == res.iterations
        assert np.all(res.q >= robot.q_lower) and np.all(res.q <= robot.q_upper)
        rows = TASKS[res.task]
        assert _task_miss(robot, res.q, T, rows) < 1e-8


def test_gradient_method_converges_on_a_planar_arm():
    robot = load_preset("planar_2r")
    q = np.array([0.4, 1.2])
    res = solve_ik(robot, tool_transform(robot, q), "gradient", q0=[0.0, 0.5], tolerance=1e-7)
    assert res.converged and res.history[0] > res.history[-1]


def test_numeric_out_of_reach_is_bounded_and_reported():
    robot = load_preset("ur5")
    T = np.eye(4)
    T[:3, 3] = [4.0, 0.0, 0.0]
    res = solve_ik(robot, T, "dls", max_iterations=50, restarts=5)
    assert not res.converged and "out of reach" in res.reason
    assert res.iterations <= 6 * 50 <= MAX_ITERATIONS
    assert np.all(np.isfinite(res.q))


def test_warm_started_solve_follows_a_small_target_motion():
    robot = load_preset("panda")
    q = robot.q_home() + 0.2
    T = tool_transform(robot, q)
    T[:3, 3] += [0.01, -0.005, 0.0]
    res = solve_ik(robot, T, "dls", q0=q, restarts=0)
    assert res.converged and res.iterations < 10 and np.linalg.norm(res.q - q) < 0.2


def test_default_method_is_analytic_where_it_exists():
    assert solve_ik(load_preset("puma560"), tool_transform(load_preset("puma560"), np.zeros(6))).method == "analytic"
    assert solve_ik(load_preset("ur5"), tool_transform(load_preset("ur5"), np.full(6, 0.3))).method == "analytic"
    assert solve_ik(load_preset("panda"), tool_transform(load_preset("panda"), np.full(7, 0.3))).method == "dls"


@pytest.mark.parametrize("method", ["analytic", "newton", "gradient", "pinv", "dls"])
def test_absurd_targets_are_refused_and_far_ones_answer_finite_numbers(method):
    from server.models.arm.inverse_geometric import MAX_TARGET_DISTANCE, target_from_matrix, target_from_pose
    from server.models.core.errors import ModelInputError
    robot = load_preset("puma560")
    T = np.eye(4)
    T[0, 3] = 1e300
    with pytest.raises(ModelInputError) as err:
        solve_ik(robot, T, method)
    assert err.value.field == "target.T"
    with pytest.raises(ModelInputError) as err:
        target_from_matrix(T, "goal.T")
    assert err.value.field == "goal.T"
    with pytest.raises(ModelInputError) as err:
        target_from_pose([1e300, 1e300, 0.0])
    assert err.value.field == "target.position"
    T[0, 3] = 0.99 * MAX_TARGET_DISTANCE
    res = solve_ik(robot, target_from_matrix(T), method, max_iterations=20, restarts=1)
    numbers = np.array([res.error, *res.history, *res.q])
    assert not res.converged and np.all(np.isfinite(numbers)) and res.error > 0.9 * MAX_TARGET_DISTANCE


def test_target_from_pose_names_the_orientation_fields():
    from server.models.arm.inverse_geometric import target_from_pose
    from server.models.core.errors import ModelInputError
    for representation, value, field in (("rpy", [1.0, 2.0], "target.orientation.value"),
                                         ("axis_angle", [0, 0, 0, 1.0], "target.orientation.value"),
                                         ("spin", [1.0], "target.orientation.representation")):
        with pytest.raises(ModelInputError) as err:
            target_from_pose([0.3, 0.0, 0.2], representation, value)
        assert err.value.field == field
    robot = load_preset("tx2_60")
    target = target_from_pose([0.3, 0.1, 0.4], "rpy", [math.pi, 0.0, 0.0])
    np.testing.assert_allclose(target.T[:3, 2], [0, 0, -1], atol=1e-15)
    res = solve_ik(robot, target)
    np.testing.assert_allclose(tool_transform(robot, res.q), target.T, atol=1e-9)


@pytest.mark.parametrize("kwargs, field", [
    ({"q0": ["a"] * 6}, "q0"), ({"q0": [[0.0] * 3, [0.0] * 2]}, "q0"), ({"q0": [[0.0] * 6]}, "q0"),
    ({"tolerance": "x"}, "tolerance"), ({"tolerance": None}, "tolerance"),
    ({"restarts": 1.5}, "restarts"), ({"restarts": None}, "restarts"), ({"max_iterations": "3", "method": "dls"}, "max_iterations"),
])
def test_direct_calls_with_wrong_types_name_their_field(kwargs, field):
    from server.models.core.errors import ModelInputError

    robot = load_preset("puma560")
    with pytest.raises(ModelInputError) as err:
        solve_ik(robot, tool_transform(robot, robot.q_home()), **kwargs)
    assert err.value.field == field


@pytest.mark.parametrize("method", ["newton", "pinv", "dls", "gradient"])
def test_a_far_target_along_a_long_prismatic_stroke_is_reached(method):
    # damping and step caps tuned for arm-sized errors used to stall at 1 m per step: "out of reach"
    rail = robot_from_dict({"name": "rail", "joints": [{"sigma": 1, "q_min": -1e5, "q_max": 1e5}]})
    T = np.eye(4)
    T[2, 3] = 2000.0
    res = solve_ik(rail, T, method, restarts=0)
    assert res.converged, res.reason
    np.testing.assert_allclose(res.q, [2000.0], atol=1e-6)
