"""Chapter 2 tools: elementary rotations, transforms and every orientation representation, both ways,
checked against hand-derived values and against scipy's Rotation (an independent implementation)."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from server.models.core import spatial
from server.models.core.errors import ModelInputError

REPS = [name for name in spatial.REPRESENTATIONS if name != "matrix"]


def random_rotations(n=200, seed=1):
    return Rotation.random(n, random_state=seed).as_matrix()


def test_elementary_rotations_turn_axes_the_right_way():
    x, y, z = np.eye(3)
    assert np.allclose(spatial.rot_z(math.pi / 2) @ x, y)
    assert np.allclose(spatial.rot_x(math.pi / 2) @ y, z)
    assert np.allclose(spatial.rot_y(math.pi / 2) @ z, x)


def test_skew_is_the_cross_product_and_inverse_transform_inverts():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(2, 3))
    assert np.allclose(spatial.skew(a) @ b, np.cross(a, b))
    T = spatial.homogeneous(random_rotations(1)[0], rng.normal(size=3))
    assert np.allclose(spatial.inverse_transform(T) @ T, np.eye(4))
    assert np.allclose(T @ spatial.inverse_transform(T), np.eye(4))


@pytest.mark.parametrize("rep", REPS)
def test_round_trip_at_random_rotations(rep):
    for R in random_rotations():
        out = spatial.matrix_to(rep, R)
        assert np.all(np.isfinite(out.value))
        np.testing.assert_allclose(spatial.to_matrix(rep, out.value), R, rtol=0, atol=1e-12)


def test_against_scipy_at_random_rotations():
    for R in random_rotations(50, seed=7):
        rot = Rotation.from_matrix(R)
        assert np.allclose(spatial.matrix_to("bryant", R).value, rot.as_euler("XYZ"))      # intrinsic x-y-z
        assert np.allclose(spatial.matrix_to("euler_zxz", R).value, rot.as_euler("ZXZ"))  # intrinsic z-x-z
        assert np.allclose(spatial.matrix_to("rpy", R).value, rot.as_euler("xyz"))        # extrinsic x, y, z
        x, y, z, w = rot.as_quat()
        q = np.array([w, x, y, z]) * (1 if w >= 0 else -1)
        assert np.allclose(spatial.matrix_to("quaternion", R).value, q)
        rotvec = rot.as_rotvec()
        axis_angle = spatial.matrix_to("axis_angle", R).value
        assert np.allclose(axis_angle[:3] * axis_angle[3], rotvec)


def test_ranges_of_the_angles():
    for R in random_rotations():
        assert -math.pi / 2 <= spatial.matrix_to("bryant", R).value[1] <= math.pi / 2
        assert 0 <= spatial.matrix_to("euler_zxz", R).value[1] <= math.pi
        assert 0 <= spatial.matrix_to("axis_angle", R).value[3] <= math.pi
        assert spatial.matrix_to("quaternion", R).value[0] >= 0


def test_hand_values():
    assert np.allclose(spatial.matrix_to("bryant", spatial.rot_x(0.3)).value, [0.3, 0, 0])
    R = spatial.rot_z(0.5) @ spatial.rot_y(0.2) @ spatial.rot_x(0.1)
    assert np.allclose(spatial.matrix_to("rpy", R).value, [0.1, 0.2, 0.5])
    R = spatial.rot_z(0.4) @ spatial.rot_x(1.1) @ spatial.rot_z(-0.7)
    assert np.allclose(spatial.matrix_to("euler_zxz", R).value, [0.4, 1.1, -0.7])
    # Rot(z, π/2) is the quaternion (cos π/4, 0, 0, sin π/4) and the axis-angle (z, π/2)
    assert np.allclose(spatial.matrix_to("quaternion", spatial.rot_z(math.pi / 2)).value,
                       [math.sqrt(0.5), 0, 0, math.sqrt(0.5)])
    assert np.allclose(spatial.matrix_to("axis_angle", spatial.rot_z(math.pi / 2)).value, [0, 0, 1, math.pi / 2])
    # partial direction cosines are x_n then z_n
    R = random_rotations(1)[0]
    assert np.allclose(spatial.matrix_to("partial_cosines", R).value, np.r_[R[:, 0], R[:, 2]])
    # the course's explicit R(θ, r) matrix
    r, t = np.array([1.0, 2.0, 2.0]) / 3.0, 0.9
    c, s = math.cos(t), math.sin(t)
    course = np.array([
        [r[0] ** 2 * (1 - c) + c, r[0] * r[1] * (1 - c) - r[2] * s, r[0] * r[2] * (1 - c) + r[1] * s],
        [r[0] * r[1] * (1 - c) + r[2] * s, r[1] ** 2 * (1 - c) + c, r[1] * r[2] * (1 - c) - r[0] * s],
        [r[0] * r[2] * (1 - c) - r[1] * s, r[1] * r[2] * (1 - c) + r[0] * s, r[2] ** 2 * (1 - c) + c]])
    assert np.allclose(spatial.axis_angle_to_matrix([*r, t]), course)


SINGULAR_CASES = [
    ("bryant", [spatial.bryant_to_matrix([lam, s * math.pi / 2, nu]) for lam, nu in [(0.3, -1.0), (2.0, 0.5)] for s in (1, -1)]),
    ("euler_zxz", [spatial.euler_zxz_to_matrix([psi, th, phi]) for psi, phi in [(0.3, -1.0), (2.5, 2.0)] for th in (0.0, math.pi)]),
    ("rpy", [spatial.rpy_to_matrix([g, s * math.pi / 2, a]) for g, a in [(0.3, -1.0), (2.0, 0.5)] for s in (1, -1)]),
    ("axis_angle", [np.eye(3)] + [spatial.axis_angle_to_matrix([*ax, math.pi]) for ax in
                                  ([1, 0, 0], [0, -1, 0], [1, -2, 3], [-1, -1, 0])]),
]


@pytest.mark.parametrize("rep,matrices", SINGULAR_CASES)
def test_singular_cases_are_reported_and_still_reproduce_R(rep, matrices):
    for R in matrices:
        out = spatial.matrix_to(rep, R)
        assert out.singular and out.note
        assert np.all(np.isfinite(out.value))
        assert np.allclose(spatial.to_matrix(rep, out.value), R, atol=1e-9)


def test_near_singular_axis_angle_is_accurate():
    for t in (math.pi - 1e-9, math.pi - 1e-5, 1e-8):
        R = spatial.axis_angle_to_matrix([0.6, 0.0, 0.8, t])
        out = spatial.matrix_to("axis_angle", R)
        np.testing.assert_allclose(out.value, [0.6, 0.0, 0.8, t], rtol=1e-9, atol=1e-15)   # the axis, and θ itself


def test_quaternion_uses_its_largest_component():
    # θ = π about x: η = 0, ε = (1, 0, 0) — the trace formula alone would divide by zero
    out = spatial.matrix_to("quaternion", spatial.rot_x(math.pi))
    assert np.allclose(np.abs(out.value), [0, 1, 0, 0]) and "ε_x" in out.note
    assert not out.singular


def test_convert_goes_through_the_matrix():
    out = spatial.convert("rpy", [0.1, 0.2, 0.3], "quaternion")
    assert np.allclose(spatial.quaternion_to_matrix(out.value), spatial.rpy_to_matrix([0.1, 0.2, 0.3]))


@pytest.mark.parametrize("rep,value,reason", [
    ("bryantx", [0, 0, 0], "unknown representation"),
    ("rpy", [0, 0], "takes 3 numbers"),
    ("quaternion", [0, 0, 0, 0], "non-zero norm"),
    ("matrix", [[1, 0, 0], [0, 1, 0], [0, 0, 2]], "not a rotation matrix"),
    ("matrix", [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "not a rotation matrix"),
    ("rpy", [0, float("nan"), 0], "finite"),
    ("axis_angle", [0, 0, 0, 1.0], "non-zero vector"),
    ("partial_cosines", [1, 0, 0, 1, 0, 0], "orthogonal"),
])
def test_bad_input_is_refused_with_a_reason(rep, value, reason):
    with pytest.raises(ModelInputError, match=reason):
        spatial.to_matrix(rep, value)


def test_huge_quaternions_and_axes_do_not_overflow():
    R = spatial.to_matrix("quaternion", [1e300, 1e300, 1e300, 1e300])
    assert np.allclose(R, spatial.axis_angle_to_matrix([1, 1, 1, 2 * math.pi / 3]))
    assert np.allclose(spatial.to_matrix("axis_angle", [1e300, 0, 0, 0.5]), spatial.rot_x(0.5))
    out = spatial.convert("quaternion", [1e300, 1e300, 1e300, 1e300], "axis_angle")
    assert np.all(np.isfinite(out.value)) and np.isclose(out.value[3], 2 * math.pi / 3)
