"""The public calls check their input once, at their edge, in one pass (issue 15: within 2× of the engine), and
refuse exactly as precisely as the checks one by one: the same field and the same reason for a NaN, an infinity,
a value beyond ±MAX_MAGNITUDE, a wrong length or shape, whichever entry holds it; the first offending argument
named when several are wrong; lists, integer and strided arrays still accepted and answered alike."""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from server.models.arm import dynamics, geometric
from server.models.arm.differential import geometric_jacobian
from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_MAGNITUDE
from server.models.engine import build_model, checked_jacobian, checked_tool_pose, frames, kernels, tool_pose
from server.models.presets import load_preset

PUMA = load_preset("puma560")
Q = np.array([0.3, -0.5, 0.8, 0.1, -0.4, 0.6])
QD = np.array([0.5, -0.2, 0.1, 0.3, -0.1, 0.2])
QDD = np.array([0.1, 0.2, -0.3, 0.4, -0.5, 0.6])

FINITE = "joint values must be finite numbers"
WITHIN = f"joint values must be within ±{MAX_MAGNITUDE:g} (rad or m)"


def _with(value: float, index: int, base: np.ndarray = Q) -> np.ndarray:
    q = base.copy()
    q[index] = value
    return q


def _refusal(call) -> tuple[str, str]:
    with pytest.raises(ModelInputError) as err:
        call()
    return err.value.field, err.value.reason


SINGLE = {
    "tool_transform": lambda q: geometric.tool_transform(PUMA, q),
    "geometric_jacobian": lambda q: geometric_jacobian(PUMA, q),
    "inertia_matrix": lambda q: dynamics.inertia_matrix(PUMA, q),
    "inverse_dynamics": lambda q: dynamics.inverse_dynamics(PUMA, q, QD, QDD),
}


@pytest.mark.parametrize("name", SINGLE)
@pytest.mark.parametrize("index", [0, 2, 5])
@pytest.mark.parametrize("value,reason", [(math.nan, FINITE), (math.inf, FINITE), (-math.inf, FINITE),
                                          (1.5 * MAX_MAGNITUDE, WITHIN), (-1e300, WITHIN)])
def test_a_bad_value_of_q_anywhere_is_named_as_before(name, index, value, reason):
    # e.g. a NaN in q[2] is refused as field "q", "joint values must be finite numbers", as check_configuration does
    bad = _with(value, index)
    assert _refusal(lambda: SINGLE[name](bad)) == ("q", reason)
    assert _refusal(lambda: geometric.check_configuration(PUMA, bad)) == ("q", reason)
    assert _refusal(lambda: SINGLE[name](bad.tolist())) == ("q", reason)          # a list says the same


@pytest.mark.parametrize("name", SINGLE)
def test_a_wrong_length_or_shape_is_named_as_before(name):
    assert _refusal(lambda: SINGLE[name](Q[:5])) == ("q", "Puma 560 has 6 joints, got 5 joint values")
    assert _refusal(lambda: SINGLE[name](np.append(Q, 0.0))) == ("q", "Puma 560 has 6 joints, got 7 joint values")
    assert _refusal(lambda: SINGLE[name](Q.reshape(6, 1))) == ("q", "Puma 560 has 6 joints, got an array of shape [6, 1]")
    assert _refusal(lambda: SINGLE[name]("abc")) == ("q", "Puma 560 has 6 joints: give 6 numbers")


@pytest.mark.parametrize("name", SINGLE)
def test_lists_integer_and_strided_arrays_are_answered_as_float_arrays(name):
    expected = SINGLE[name](Q)
    np.testing.assert_array_equal(SINGLE[name](Q.tolist()), expected)
    strided = np.repeat(Q, 2)[::2]                   # float64, 1-d, not contiguous: not the compiled signature
    assert not strided.flags.c_contiguous
    np.testing.assert_array_equal(SINGLE[name](strided), expected)
    readonly = Q.copy()
    readonly.flags.writeable = False
    np.testing.assert_array_equal(SINGLE[name](readonly), expected)
    whole = np.array([1, 0, -1, 2, 0, 1])
    np.testing.assert_array_equal(SINGLE[name](whole), SINGLE[name](whole.astype(float)))


@pytest.mark.parametrize("which", [0, 1, 2])
@pytest.mark.parametrize("value,reason", [(math.nan, FINITE), (math.inf, FINITE), (2e6, WITHIN)])
def test_inverse_dynamics_names_the_vector_at_fault(which, value, reason):
    state = [Q, QD, QDD]
    state[which] = _with(value, 2, state[which])
    field = ("q", "qd", "qdd")[which]
    assert _refusal(lambda: dynamics.inverse_dynamics(PUMA, *state)) == (field, reason)
    assert _refusal(lambda: dynamics.inverse_dynamics(PUMA, *state, gravity=[0, 0, -9.81])) == (field, reason)
    assert _refusal(lambda: dynamics.inverse_dynamics(PUMA, *(v.tolist() for v in state))) == (field, reason)
    short = [Q, QD, QDD]
    short[which] = short[which][:4]
    assert _refusal(lambda: dynamics.inverse_dynamics(PUMA, *short)) == (field, "Puma 560 has 6 joints, got 4 joint values")


def test_inverse_dynamics_refuses_the_first_argument_at_fault_then_gravity_then_overflow():
    assert _refusal(lambda: dynamics.inverse_dynamics(PUMA, _with(math.nan, 1), QD[:3], QDD))[0] == "q"
    assert _refusal(lambda: dynamics.inverse_dynamics(PUMA, Q, _with(math.inf, 0, QD), QDD[:2]))[0] == "qd"
    assert _refusal(lambda: dynamics.inverse_dynamics(PUMA, _with(math.nan, 1), QD, QDD, gravity=[0, 0]))[0] == "q"
    assert _refusal(lambda: dynamics.inverse_dynamics(PUMA, Q, QD, QDD, gravity=[0, 0]))[0] == "gravity"
    field, reason = _refusal(lambda: dynamics.inverse_dynamics(PUMA, Q, QD, QDD, gravity=[0, 0, -1e308]))
    assert field == "" and reason.startswith("τ overflows double precision")


def test_the_checked_paths_equal_the_engine_and_pinocchio():
    pr = build_model(PUMA, gravity=np.array(dynamics.DEFAULT_GRAVITY))     # an own model: the shared one's g₀ varies
    np.testing.assert_array_equal(geometric.tool_transform(PUMA, Q), tool_pose(PUMA, Q))
    pin.forwardKinematics(pr.model, pr.data, Q)
    T_pin = pin.updateFramePlacement(pr.model, pr.data, pr.tool_frame_id).homogeneous
    J_pin = pin.computeFrameJacobian(pr.model, pr.data, Q, pr.tool_frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    tau_pin = pin.rnea(pr.model, pr.data, Q, QD, QDD)
    A_pin = pin.crba(pr.model, pr.data, Q)
    np.testing.assert_allclose(geometric.tool_transform(PUMA, Q), T_pin, atol=1e-12)
    np.testing.assert_allclose(geometric_jacobian(PUMA, Q), J_pin, atol=1e-12)
    np.testing.assert_allclose(dynamics.inverse_dynamics(PUMA, Q, QD, QDD), tau_pin, atol=1e-9)
    np.testing.assert_allclose(dynamics.inertia_matrix(PUMA, Q), A_pin, atol=1e-12)
    # the same τ whether the fast path (default g₀, arrays) or the ordered one (g₀ given) answers
    np.testing.assert_array_equal(dynamics.inverse_dynamics(PUMA, Q, QD, QDD),
                                  dynamics.inverse_dynamics(PUMA, Q, QD, QDD, gravity=list(dynamics.DEFAULT_GRAVITY)))


def test_the_compiled_check_is_the_path_taken_for_the_presets():
    # the packed chain is what the compiled signature takes (C-contiguous, writeable float64), and frames reads it
    # where Robot.memo keeps it
    for robot_id in ("puma560", "planar_2r", "rrprrr", "scara", "ur5"):
        robot = load_preset(robot_id)
        q = robot.q_home()
        assert frames._chain(robot) is kernels.chain(robot)
        assert checked_tool_pose(robot, q, MAX_MAGNITUDE) is not None
        assert checked_jacobian(robot, q, MAX_MAGNITUDE) is not None
        bad = q.copy()
        bad[-1] = math.nan
        assert checked_tool_pose(robot, bad, MAX_MAGNITUDE) is None
        assert checked_jacobian(robot, bad, MAX_MAGNITUDE) is None
        assert checked_tool_pose(robot, q[:-1], MAX_MAGNITUDE) is None


def test_check_state_returns_the_arrays_or_refuses_in_order():
    q, qd, qdd = geometric.check_state(PUMA, Q, QD, QDD)
    assert q is Q and qd is QD and qdd is QDD
    converted = geometric.check_state(PUMA, Q.tolist(), QD.tolist(), QDD.tolist())
    assert all(isinstance(v, np.ndarray) and v.dtype == float for v in converted)
    assert _refusal(lambda: geometric.check_state(PUMA, Q, _with(math.nan, 3, QD), _with(math.nan, 3, QDD))) \
        == ("qd", FINITE)
    assert _refusal(lambda: geometric.check_state(PUMA, Q, QD, QDD[:2], ("q", "qd", "tau")))[0] == "tau"


# --- the MGI's edge: the target and q0 checked once, on Python floats ---------------------------------------

def _target() -> np.ndarray:
    return geometric.tool_transform(PUMA, Q)


@pytest.mark.parametrize("entry", [(0, 0), (1, 2), (2, 3), (3, 3)])
@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_a_non_finite_target_entry_anywhere_is_named_as_before(entry, value):
    from server.models.arm.inverse_geometric import solve_ik, target_from_matrix
    T = _target()
    T[entry] = value
    assert _refusal(lambda: solve_ik(PUMA, T, "dls")) == ("target.T", "T is a 4×4 matrix of finite numbers")
    assert _refusal(lambda: target_from_matrix(T.tolist(), "T")) == ("T", "T is a 4×4 matrix of finite numbers")


def test_the_target_refusals_keep_their_order_and_reasons():
    from server.models.arm.inverse_geometric import solve_ik, target_from_matrix
    T = _target()
    assert _refusal(lambda: target_from_matrix(T[:3])) == ("target.T", "T is a 4×4 matrix of finite numbers")
    assert _refusal(lambda: target_from_matrix("T")) == ("target.T", "T is a 4×4 matrix of finite numbers")
    bottom = T.copy()
    bottom[3, 0] = 1e-6
    assert _refusal(lambda: target_from_matrix(bottom)) == ("target.T", "the last row of a homogeneous matrix is "
                                                                        "[0, 0, 0, 1]")
    assert np.array_equal(target_from_matrix(T + np.diag([0, 0, 0, 1e-12])).T[3], [0, 0, 0, 1 + 1e-12])
    skewed = T.copy()
    skewed[0, 1] += 1e-3
    assert _refusal(lambda: target_from_matrix(skewed)) == ("target.T", "not a rotation matrix: RᵀR must be I and "
                                                                        "det R must be 1")
    mirrored = T.copy()
    mirrored[:3, 0] *= -1
    assert _refusal(lambda: target_from_matrix(mirrored))[1].startswith("not a rotation matrix")
    far = T.copy()
    far[:3, 3] = [1e6, 1e6, 0.0]
    field, reason = _refusal(lambda: target_from_matrix(far))
    assert field == "target.T" and reason.startswith("the target position is 1.41e+06 m from the world origin")
    # the last row is judged before the rotation, the rotation before the distance
    both = far.copy()
    both[0, 1] += 1e-3
    both[3, 2] = 0.5
    assert _refusal(lambda: target_from_matrix(both))[1].startswith("the last row")
    both[3, 2] = 0.0
    assert _refusal(lambda: target_from_matrix(both))[1].startswith("not a rotation matrix")
    assert _refusal(lambda: solve_ik(PUMA, T, "dls", q0=_with(math.nan, 2))) == ("q0", FINITE)


def test_the_numeric_mgi_reaches_its_targets_with_a_plain_history():
    from server.models.arm.inverse_geometric import pose_error, solve_ik
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = rng.uniform(PUMA.q_lower, PUMA.q_upper)
        T = geometric.tool_transform(PUMA, q)
        result = solve_ik(PUMA, T, "dls", q0=PUMA.q_home())
        assert result.converged and np.linalg.norm(pose_error(geometric.tool_transform(PUMA, result.q), T)) < 1e-8
        assert isinstance(result.history, list) and len(result.history) == result.iterations
        assert all(isinstance(e, float) for e in result.history)
        assert np.all(result.q >= PUMA.q_lower - 1e-12) and np.all(result.q <= PUMA.q_upper + 1e-12)


def test_a_target_in_any_memory_order_or_as_lists_is_taken_alike():
    from server.models.arm.inverse_geometric import target_from_matrix
    T = _target()
    for given in (T, np.asfortranarray(T), T.tolist(), np.repeat(T, 2, axis=1)[:, ::2]):
        checked = target_from_matrix(given)
        np.testing.assert_array_equal(checked.T, T)
        assert checked.T is not given and checked.T.flags.c_contiguous
