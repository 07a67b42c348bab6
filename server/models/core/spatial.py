"""Rigid-body tools of chapter 2: rotations, homogeneous transforms, orientation representations.

Conventions (all angles in radians):

- ``R_{i,j}`` has the axes of R_j expressed in R_i as its columns; ``T_{i,j} = [[R_{i,j}, P_{i,j}], [0, 1]]``.
- ``bryant`` (λ, μ, ν): R = Rot(x, λ)·Rot(y, μ)·Rot(z, ν) about moving axes, μ ∈ [-π/2, π/2].
- ``euler_zxz`` (ψ, θ, φ): R = Rot(z, ψ)·Rot(x, θ)·Rot(z, φ) about moving axes, θ ∈ [0, π].
- ``rpy`` [roll γ, pitch β, yaw α]: R = Rot(z, α)·Rot(y, β)·Rot(x, γ) (fixed axes x, then y, then z).
- ``axis_angle`` [r_x, r_y, r_z, θ]: unit axis r, θ ∈ [0, π].
- ``quaternion`` [η, ε_x, ε_y, ε_z]: scalar first, η = cos(θ/2) ≥ 0, ε = sin(θ/2)·r.
- ``partial_cosines`` [x_x, x_y, x_z, z_x, z_y, z_z]: x_n and z_n in R_0; y_n = z_n × x_n.
- ``matrix``: the 3×3 matrix itself, row-major.

Extracting angles from R has singular cases (Bryant t13 = ±1, Euler t33 = ±1, RPY t31 = ±1, axis-angle
θ = 0 or π): there one angle is chosen (stated in ``note``), the result still reproduces R exactly, and
``singular`` is true. No conversion returns NaN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np
import numpy.typing as npt

from server.models.core.errors import ModelInputError

#: Representation name → number of values it takes.
REPRESENTATIONS: dict[str, int] = {
    "matrix": 9,
    "bryant": 3,
    "euler_zxz": 3,
    "rpy": 3,
    "axis_angle": 4,
    "quaternion": 4,
    "partial_cosines": 6,
}

#: Distance to a singular case below which it is treated as singular.
SINGULAR_EPS = 1e-9
#: Tolerance on orthonormality of a matrix given by a user.
ORTHONORMAL_TOL = 1e-6


@dataclass(frozen=True)
class Orientation:
    """An orientation in a named representation; ``singular`` flags a representation singularity."""

    representation: str
    value: np.ndarray
    singular: bool = False
    note: str = ""


# --- the rotation vector and angle remainders (plain Python; ``engine.kernels`` compiles them) -------

def angle_remainder(angle: float) -> float:
    """angle − 2π·k, k the nearest integer: in [-π, π]."""
    return angle - 2.0 * math.pi * math.floor(angle / (2.0 * math.pi) + 0.5)


def rotation_log(R, out):
    """out (3,) ← θ·u with R = Rot(u, θ), θ ∈ [0, π] (the inverse of Rodrigues' formula).

    v = vee(R − Rᵀ)/2 = sin θ·u and cos θ = (tr R − 1)/2 give θ = atan2(‖v‖, cos θ) at any angle; u = v/‖v‖
    while sin θ is not small against 1 − cos θ; near θ = π, where v vanishes, u comes from the
    symmetric part R + Rᵀ = 2 cos θ·I + 2(1 − cos θ)·u·uᵀ (its largest diagonal term), signed by v."""
    vx = 0.5 * (R[2, 1] - R[1, 2])
    vy = 0.5 * (R[0, 2] - R[2, 0])
    vz = 0.5 * (R[1, 0] - R[0, 1])
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    s = math.sqrt(vx * vx + vy * vy + vz * vz)
    theta = math.atan2(s, c)
    if c > -0.9:
        f = theta / s if s > 1e-8 else 1.0 + s * s / 6.0      # θ/sin θ, its series near 0
        out[0], out[1], out[2] = f * vx, f * vy, f * vz
        return
    k = 1.0 - c
    d0, d1, d2 = R[0, 0] - c, R[1, 1] - c, R[2, 2] - c     # k·u_i²
    if d0 >= d1 and d0 >= d2:
        u0 = math.sqrt(d0 * k)
        u1, u2 = 0.5 * (R[0, 1] + R[1, 0]) * k / u0, 0.5 * (R[0, 2] + R[2, 0]) * k / u0
    elif d1 >= d2:
        u1 = math.sqrt(d1 * k)
        u0, u2 = 0.5 * (R[0, 1] + R[1, 0]) * k / u1, 0.5 * (R[1, 2] + R[2, 1]) * k / u1
    else:
        u2 = math.sqrt(d2 * k)
        u0, u1 = 0.5 * (R[0, 2] + R[2, 0]) * k / u2, 0.5 * (R[1, 2] + R[2, 1]) * k / u2
    norm = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)             # (k·u_i)/‖k·u‖ = u_i
    if u0 * vx + u1 * vy + u2 * vz < 0.0:
        norm = -norm
    out[0], out[1], out[2] = theta * u0 / norm, theta * u1 / norm, theta * u2 / norm



# --- elementary rotations and transforms ------------------------------------------------------

def rot_x(angle: float) -> np.ndarray:
    """Rot(x, angle), 3×3."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """Rot(y, angle), 3×3."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """Rot(z, angle), 3×3."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def homogeneous(R: np.ndarray, p: npt.ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
    """T = [[R, p], [0, 1]], 4×4."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def inverse_transform(T: np.ndarray) -> np.ndarray:
    """T^{-1} = [[Rᵀ, -Rᵀ·P], [0, 1]] (T is not orthogonal: never use T.T)."""
    R, p = T[:3, :3], T[:3, 3]
    return homogeneous(R.T, -R.T @ p)


def skew(v: Sequence[float] | np.ndarray) -> np.ndarray:
    """Pre-product matrix: skew(a) @ b = a × b."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def placement_to_transform(xyz: npt.ArrayLike, rpy: Sequence[float] | np.ndarray) -> np.ndarray:
    """URDF origin {xyz, rpy} → 4×4 transform (rpy = [roll, pitch, yaw], fixed axes)."""
    return homogeneous(rpy_to_matrix(rpy), xyz)


def transform_to_placement(T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """4×4 transform → URDF origin (xyz, rpy)."""
    return T[:3, 3].copy(), matrix_to_rpy(T[:3, :3]).value


# --- representation → matrix -------------------------------------------------------------------

def bryant_to_matrix(angles: Sequence[float] | np.ndarray) -> np.ndarray:
    """(λ, μ, ν) → Rot(x, λ)·Rot(y, μ)·Rot(z, ν)."""
    lam, mu, nu = angles
    return rot_x(lam) @ rot_y(mu) @ rot_z(nu)


def euler_zxz_to_matrix(angles: Sequence[float] | np.ndarray) -> np.ndarray:
    """(ψ, θ, φ) → Rot(z, ψ)·Rot(x, θ)·Rot(z, φ)."""
    psi, theta, phi = angles
    return rot_z(psi) @ rot_x(theta) @ rot_z(phi)


def rpy_to_matrix(angles: Sequence[float] | np.ndarray) -> np.ndarray:
    """[roll γ, pitch β, yaw α] → Rot(z, α)·Rot(y, β)·Rot(x, γ)."""
    gamma, beta, alpha = angles
    return rot_z(alpha) @ rot_y(beta) @ rot_x(gamma)


def axis_angle_to_matrix(value: Sequence[float] | np.ndarray) -> np.ndarray:
    """[r_x, r_y, r_z, θ] → R(θ, r) (Rodrigues); the axis is normalised, any axis goes with θ = 0."""
    axis, theta = np.asarray(value[:3], dtype=float), float(value[3])
    scale = float(np.abs(axis).max())
    if scale < SINGULAR_EPS:
        if abs(theta) < SINGULAR_EPS:
            return np.eye(3)
        raise ModelInputError("value", "the rotation axis must be a non-zero vector")
    r = axis / scale  # scaled first, so that the norm of a huge axis does not overflow
    r = r / np.linalg.norm(r)
    c, s = math.cos(theta), math.sin(theta)
    return c * np.eye(3) + (1.0 - c) * np.outer(r, r) + s * skew(r)


def quaternion_to_matrix(value: npt.ArrayLike) -> np.ndarray:
    """[η, ε_x, ε_y, ε_z] → R(η, ε); the quaternion is normalised first."""
    quat = np.asarray(value, dtype=float)
    scale = float(np.abs(quat).max())
    if scale < SINGULAR_EPS:
        raise ModelInputError("value", "a quaternion must have a non-zero norm")
    quat = quat / scale  # scaled first, so that the norm of a huge quaternion does not overflow
    eta, ex, ey, ez = quat / np.linalg.norm(quat)
    return np.array([
        [2 * (eta**2 + ex**2) - 1, 2 * (ex * ey - eta * ez), 2 * (ex * ez + eta * ey)],
        [2 * (ex * ey + eta * ez), 2 * (eta**2 + ey**2) - 1, 2 * (ey * ez - eta * ex)],
        [2 * (ex * ez - eta * ey), 2 * (ey * ez + eta * ex), 2 * (eta**2 + ez**2) - 1],
    ])


def partial_cosines_to_matrix(value: Sequence[float] | np.ndarray) -> np.ndarray:
    """[x_n; z_n] (6 values) → R = [x_n, z_n × x_n, z_n]; x_n and z_n must be orthonormal."""
    x, z = np.asarray(value[:3], dtype=float), np.asarray(value[3:], dtype=float)
    if abs(np.linalg.norm(x) - 1) > ORTHONORMAL_TOL or abs(np.linalg.norm(z) - 1) > ORTHONORMAL_TOL:
        raise ModelInputError("value", "x_n and z_n must be unit vectors")
    if abs(float(x @ z)) > ORTHONORMAL_TOL:
        raise ModelInputError("value", "x_n and z_n must be orthogonal")
    return np.column_stack([x, np.cross(z, x), z])


def check_rotation(R: np.ndarray, field: str = "value") -> np.ndarray:
    """Return R as a 3×3 array if it is in SO(3) (RᵀR = I, det R = 1), else raise ModelInputError."""
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise ModelInputError(field, f"a rotation matrix is 3×3, got shape {list(R.shape)}")
    rows = R.tolist()
    check_rotation_entries(rows[0] + rows[1] + rows[2], field)
    return R


def check_rotation_entries(entries: Sequence[float], field: str = "value", finite: bool = False) -> None:
    """Raise ModelInputError unless the 9 Python floats ``entries`` (R row by row) are finite and R is in SO(3):
    the check of :func:`check_rotation`, for a caller that already holds R's entries as floats (``finite``: and
    has checked them finite)."""
    if not finite and not all(map(math.isfinite, entries)):
        raise ModelInputError(field, "a rotation matrix holds finite numbers only")
    defect, det = so3_defect(*entries)
    if defect > ORTHONORMAL_TOL or abs(det - 1) > ORTHONORMAL_TOL:
        raise ModelInputError(field, "not a rotation matrix: RᵀR must be I and det R must be 1")


def so3_defect(a: float, b: float, c: float, d: float, e: float, f: float, g: float, h: float,
               i: float) -> tuple[float, float]:
    """(max |RᵀR − I| entry, det R) of R = [[a, b, c], [d, e, f], [g, h, i]], on floats (plain arithmetic: no
    numpy call overhead, and the compiled layer compiles it as it is, ``engine.checked``)."""
    # RᵀR − I entry by entry and det R by cofactors; an overflow makes a diagonal term inf, listed first so that
    # a later NaN cannot hide it from max
    defect = max(abs(a * a + d * d + g * g - 1), abs(b * b + e * e + h * h - 1), abs(c * c + f * f + i * i - 1),
                 abs(a * b + d * e + g * h), abs(a * c + d * f + g * i), abs(b * c + e * f + h * i))
    return defect, a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


_TO_MATRIX = {
    "bryant": bryant_to_matrix,
    "euler_zxz": euler_zxz_to_matrix,
    "rpy": rpy_to_matrix,
    "axis_angle": axis_angle_to_matrix,
    "quaternion": quaternion_to_matrix,
    "partial_cosines": partial_cosines_to_matrix,
}


def to_matrix(representation: str, value: Sequence[float] | Sequence[Sequence[float]]) -> np.ndarray:
    """Any representation of DESIGN.md → rotation matrix, with its input validated."""
    size = _check_name(representation)
    arr = np.asarray(value, dtype=float)
    if representation == "matrix":
        return check_rotation(arr)
    if arr.shape != (size,):
        raise ModelInputError("value", f"{representation} takes {size} numbers, got shape {list(arr.shape)}")
    if not np.all(np.isfinite(arr)):
        raise ModelInputError("value", "orientation values must be finite numbers")
    return _TO_MATRIX[representation](arr)


# --- matrix → representation -------------------------------------------------------------------

def matrix_to_bryant(R: np.ndarray) -> Orientation:
    """R → (λ, μ, ν). Singular when t13 = ±1 (μ = ±π/2): then λ = 0 and ν = Atan2(t21, t22)."""
    t13 = float(np.clip(R[0, 2], -1.0, 1.0))
    if 1.0 - abs(t13) > SINGULAR_EPS:
        lam = math.atan2(-R[1, 2], R[2, 2])
        mu = math.atan2(t13, math.hypot(R[0, 0], R[0, 1]))
        nu = math.atan2(-R[0, 1], R[0, 0])
        return Orientation("bryant", np.array([lam, mu, nu]))
    mu = math.copysign(math.pi / 2, t13)
    nu = math.atan2(R[1, 0], R[1, 1])
    note = "t13 = ±1: μ = ±π/2, only t13·λ + ν is defined; λ = 0 chosen"
    return Orientation("bryant", np.array([0.0, mu, nu]), True, note)


def matrix_to_euler_zxz(R: np.ndarray) -> Orientation:
    """R → (ψ, θ, φ). Singular when t33 = ±1 (θ = 0 or π): then φ = 0 and ψ = Atan2(t21, t11)."""
    t33 = float(np.clip(R[2, 2], -1.0, 1.0))
    if 1.0 - abs(t33) > SINGULAR_EPS:
        psi = math.atan2(R[0, 2], -R[1, 2])
        theta = math.atan2(math.hypot(R[0, 2], R[1, 2]), t33)
        phi = math.atan2(R[2, 0], R[2, 1])
        return Orientation("euler_zxz", np.array([psi, theta, phi]))
    theta = 0.0 if t33 > 0 else math.pi
    psi = math.atan2(R[1, 0], R[0, 0])
    note = "t33 = ±1: θ = 0 or π, only ψ + t33·φ is defined; φ = 0 chosen"
    return Orientation("euler_zxz", np.array([psi, theta, 0.0]), True, note)


def matrix_to_rpy(R: np.ndarray) -> Orientation:
    """R → [γ, β, α]. Singular when t31 = ±1 (β = ∓π/2): then α = 0 and γ = Atan2(sin β·t12, t22)."""
    t31 = float(np.clip(R[2, 0], -1.0, 1.0))
    if 1.0 - abs(t31) > SINGULAR_EPS:
        alpha = math.atan2(R[1, 0], R[0, 0])
        beta = math.atan2(-t31, math.hypot(R[0, 0], R[1, 0]))
        gamma = math.atan2(R[2, 1], R[2, 2])
        return Orientation("rpy", np.array([gamma, beta, alpha]))
    beta = math.copysign(math.pi / 2, -t31)
    gamma = math.atan2(math.copysign(1.0, -t31) * R[0, 1], R[1, 1])
    note = "t31 = ±1: pitch β = ∓π/2, only γ ∓ α is defined; yaw α = 0 chosen"
    return Orientation("rpy", np.array([gamma, beta, 0.0]), True, note)


def matrix_to_axis_angle(R: np.ndarray) -> Orientation:
    """R → [r, θ] with θ ∈ [0, π], from the rotation vector θ·r of :func:`rotation_log` (well conditioned
    at every angle). Singular at θ = 0 (any axis; z chosen) and θ = π (r and −r equal)."""
    theta_r = np.empty(3)
    rotation_log(np.asarray(R, dtype=float), theta_r)
    theta = float(np.linalg.norm(theta_r))
    if theta < SINGULAR_EPS:
        return Orientation("axis_angle", np.array([0.0, 0.0, 1.0, 0.0]), True,
                           "θ = 0: the axis is arbitrary; z chosen")
    r = theta_r / theta
    if math.pi - theta < 1e-7:
        # Canonical sign at θ = π: first non-zero component positive.
        nz = r[np.abs(r) > 1e-12]
        if nz.size and nz[0] < 0:
            r = -r
        return Orientation("axis_angle", np.array([*r, theta]), True,
                           "θ = π: the rotations of axis r and −r are the same; r chosen with its first non-zero component > 0")
    return Orientation("axis_angle", np.array([*r, theta]))


def matrix_to_quaternion(R: np.ndarray) -> Orientation:
    """R → [η, ε_x, ε_y, ε_z], η ≥ 0, computed from its largest component (the well-conditioned way)."""
    squares = 0.25 * np.array([
        1.0 + R[0, 0] + R[1, 1] + R[2, 2],   # η²
        1.0 + R[0, 0] - R[1, 1] - R[2, 2],   # ε_x²
        1.0 - R[0, 0] + R[1, 1] - R[2, 2],   # ε_y²
        1.0 - R[0, 0] - R[1, 1] + R[2, 2],   # ε_z²
    ])
    k = int(np.argmax(squares))
    big = math.sqrt(max(squares[k], 0.0))
    # Off-diagonal relations: 4ηε_x = t32 − t23, 4ηε_y = t13 − t31, 4ηε_z = t21 − t12,
    # 4ε_xε_y = t21 + t12, 4ε_xε_z = t13 + t31, 4ε_yε_z = t32 + t23.
    d = 4.0 * big
    if k == 0:
        components = [big, (R[2, 1] - R[1, 2]) / d, (R[0, 2] - R[2, 0]) / d, (R[1, 0] - R[0, 1]) / d]
    elif k == 1:
        components = [(R[2, 1] - R[1, 2]) / d, big, (R[1, 0] + R[0, 1]) / d, (R[0, 2] + R[2, 0]) / d]
    elif k == 2:
        components = [(R[0, 2] - R[2, 0]) / d, (R[1, 0] + R[0, 1]) / d, big, (R[2, 1] + R[1, 2]) / d]
    else:
        components = [(R[1, 0] - R[0, 1]) / d, (R[0, 2] + R[2, 0]) / d, (R[2, 1] + R[1, 2]) / d, big]
    quat = np.array(components)
    if quat[0] < 0.0:
        quat = -quat
    quat /= np.linalg.norm(quat)
    names = ("η", "ε_x", "ε_y", "ε_z")
    return Orientation("quaternion", quat, False, f"computed from its largest component, {names[k]}")


def matrix_to_partial_cosines(R: np.ndarray) -> Orientation:
    """R → [x_n; z_n], the first and third columns."""
    return Orientation("partial_cosines", np.concatenate([R[:, 0], R[:, 2]]))


_FROM_MATRIX = {
    "bryant": matrix_to_bryant,
    "euler_zxz": matrix_to_euler_zxz,
    "rpy": matrix_to_rpy,
    "axis_angle": matrix_to_axis_angle,
    "quaternion": matrix_to_quaternion,
    "partial_cosines": matrix_to_partial_cosines,
    "matrix": lambda R: Orientation("matrix", np.array(R, dtype=float)),
}


def matrix_to(representation: str, R: np.ndarray) -> Orientation:
    """Rotation matrix → the named representation (singular cases reported, never NaN)."""
    _check_name(representation)
    return _FROM_MATRIX[representation](np.asarray(R, dtype=float))


def convert(src: str, value: Sequence[float] | Sequence[Sequence[float]], dst: str) -> Orientation:
    """Convert an orientation from one representation to another (through the rotation matrix).

    Examples:
        A rotation of θ = 2π/3 about r = (1, 1, 1)/√3 (chapter 2, R(θ, r)): with cθ = −1/2, sθ = √3/2 and
        r_i = 1/√3, the diagonal terms r_i²(1 − cθ) + cθ vanish and R permutes the axes (x → y → z → x); the
        quaternion is η = cos(θ/2) = 1/2, ε = sin(θ/2)·r = (1/2, 1/2, 1/2):

        >>> R = convert("axis_angle", [1.0, 1.0, 1.0, 2 * math.pi / 3], "matrix")
        >>> np.round(R.value, 4) + 0.0
        array([[0., 0., 1.],
               [1., 0., 0.],
               [0., 1., 0.]])
        >>> np.round(convert("axis_angle", [1.0, 1.0, 1.0, 2 * math.pi / 3], "quaternion").value, 4) + 0.0
        array([0.5, 0.5, 0.5, 0.5])

        A singular case: Bryant angles with μ = π/2 (t13 = 1), where only t13·λ + ν = Atan2(t21, t22) is
        defined; λ = 0 is chosen, so ν = 0.3 + 0.2:

        >>> bryant = convert("bryant", [0.3, math.pi / 2, 0.2], "bryant")
        >>> np.round(bryant.value, 4) + 0.0, bryant.singular
        (array([0.    , 1.5708, 0.5   ]), True)
    """
    result = matrix_to(dst, to_matrix(src, value))
    if src == "quaternion":
        norm = _scaled_norm(np.asarray(value, dtype=float).reshape(-1))
        if abs(norm - 1.0) > UNIT_NORM_TOL:
            said = f"the quaternion's norm is {norm:.6g}, not 1: it was normalised to a unit quaternion first"
            result = replace(result, note="; ".join(filter(None, [result.note, said])))
    return result


#: How far from 1 the norm of a given quaternion may be before the answer says it was normalised.
UNIT_NORM_TOL = 1e-9


def _scaled_norm(v: np.ndarray) -> float:
    """‖v‖ without overflow for huge entries."""
    scale = float(np.abs(v).max()) if v.size else 0.0
    return scale * float(np.linalg.norm(v / scale)) if scale > 0 else 0.0


def _check_name(representation: str) -> int:
    if representation not in REPRESENTATIONS:
        known = ", ".join(REPRESENTATIONS)
        raise ModelInputError("representation", f"unknown representation {representation!r}; known: {known}")
    return REPRESENTATIONS[representation]
