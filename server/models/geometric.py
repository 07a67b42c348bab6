"""Forward geometric model (MGD, chapter 3): T_{i-1,i}(q_i), T_{0,i}, the tool frame R_{n+1}, X.

The DHM product is written once, in :func:`_append_joint`: right-multiplying a frame by
``T_{i-1,i} = Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i)`` only mixes its columns
(x, y, z axes and origin). The same arithmetic runs on Python floats (one configuration, fast) and on
numpy arrays (a batch of configurations, vectorised: no Python loop over configurations).

Frames: "world" is the reference of every result; the robot's base transform places R_0 in it
(identity for the DHM presets, so world = R_0 there). ``frames[i]`` is world → R_{i+1}.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import pinocchio as pin

from server.models.errors import ModelInputError
from server.models.limits import MAX_BATCH
from server.models.pinocchio_model import engine
from server.models.robot import Robot
from server.models.spatial import Orientation, matrix_to

# A frame as the 12 entries of the top 3×4 block, row-major; each entry a float or an array (batch).
Frame12 = list


@dataclass(frozen=True)
class ForwardModel:
    """The forward model at one configuration (all 4×4, world frame unless stated)."""

    transforms: np.ndarray  # (n, 4, 4): T_{i-1,i}(q_i)
    frames: np.ndarray      # (n, 4, 4): world → R_i, i = 1..n
    T: np.ndarray           # (4, 4): world → tool frame R_{n+1}


def check_configuration(robot: Robot, q: Sequence[float], field: str = "q") -> np.ndarray:
    """q as a float array of the robot's dof, finite; raises ModelInputError otherwise."""
    arr = q if type(q) is np.ndarray and q.dtype == np.float64 else np.asarray(q, dtype=float)
    if arr.shape != (robot.dof,):
        raise ModelInputError(field, f"{robot.name} has {robot.dof} joints, got {arr.size} joint values")
    if not math.isfinite(arr.sum()) and not np.all(np.isfinite(arr)):  # the sum is NaN/inf if any q_i is
        raise ModelInputError(field, "joint values must be finite numbers")
    return arr


def check_configurations(robot: Robot, Q: Sequence[Sequence[float]], field: str = "q") -> np.ndarray:
    """A batch of configurations (m, n), 1 ≤ m ≤ MAX_BATCH, finite."""
    arr = np.asarray(Q, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != robot.dof:
        raise ModelInputError(field, f"expected one row of {robot.dof} joint values per configuration")
    if not 1 <= arr.shape[0] <= MAX_BATCH:
        raise ModelInputError(field, f"a batch holds 1 to {MAX_BATCH} configurations, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise ModelInputError(field, "joint values must be finite numbers")
    return arr


# --- the DHM product ----------------------------------------------------------------------------

def _append_joint(F: Frame12, ca: float, sa: float, a: float, ct, st, r) -> Frame12:
    """F · Rot(x, α)·Trans(x, a)·Rot(z, θ)·Trans(z, r), with ca = cos α, sa = sin α, ct = cos θ, st = sin θ.

    Rot(x, α)Trans(x, a) keeps x, turns (y, z) by α about x and moves the origin by a·x;
    Rot(z, θ)Trans(z, r) then turns (x, y) by θ about the new z and moves the origin by r·z.
    """
    out: Frame12 = []
    for row in range(3):
        x, y, z, p = F[4 * row: 4 * row + 4]
        y1 = ca * y + sa * z
        z1 = ca * z - sa * y
        p1 = p + a * x
        out += [ct * x + st * y1, ct * y1 - st * x, z1, p1 + r * z1]
    return out


def _compose_constant(F: Frame12, M: np.ndarray) -> Frame12:
    """F · M for a constant 4×4 transform M (the tool transform)."""
    out: Frame12 = []
    for row in range(3):
        x, y, z, p = F[4 * row: 4 * row + 4]
        out += [x * M[0, c] + y * M[1, c] + z * M[2, c] + (p if c == 3 else 0.0) for c in range(4)]
    return out


def _frame12(T: np.ndarray) -> Frame12:
    return [float(v) for v in T[:3, :].ravel()]


def _to_matrix(F: Frame12) -> np.ndarray:
    return np.array([*F, 0.0, 0.0, 0.0, 1.0]).reshape(4, 4)


def _joint_terms(robot: Robot, q, cos: Callable, sin: Callable):
    """Per joint: (cos α, sin α, a, cos θ, sin θ, r) with θ = θ_i + (1−σ_i)q_i and r = r_i + σ_i q_i."""
    for j, qi in zip(robot.joints, q):
        theta = j.theta if j.sigma else j.theta + qi
        r = j.r + qi if j.sigma else j.r
        yield math.cos(j.alpha), math.sin(j.alpha), j.a, cos(theta), sin(theta), r


# --- public models ------------------------------------------------------------------------------

def dhm_transform(a: float, alpha: float, r: float, theta: float) -> np.ndarray:
    """T_{i-1,i} = Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i), 4×4."""
    F = _append_joint(_frame12(np.eye(4)), math.cos(alpha), math.sin(alpha), a,
                      math.cos(theta), math.sin(theta), r)
    return _to_matrix(F)


def joint_transforms(robot: Robot, q: Sequence[float]) -> np.ndarray:
    """T_{i-1,i}(q_i) for i = 1..n, shape (n, 4, 4)."""
    q = check_configuration(robot, q)
    identity = _frame12(np.eye(4))
    return np.array([_to_matrix(_append_joint(identity, *terms))
                     for terms in _joint_terms(robot, q.tolist(), math.cos, math.sin)])


def forward(robot: Robot, q: Sequence[float]) -> ForwardModel:
    """The whole forward model at q: each T_{i-1,i}, each frame world → R_i, and world → R_{n+1}."""
    q = check_configuration(robot, q)
    F = _frame12(robot.base)
    frames = []
    for terms in _joint_terms(robot, q.tolist(), math.cos, math.sin):
        F = _append_joint(F, *terms)
        frames.append(_to_matrix(F))
    return ForwardModel(joint_transforms(robot, q), np.array(frames), _to_matrix(_compose_constant(F, robot.tool)))


def tool_transform(robot: Robot, q: Sequence[float]) -> np.ndarray:
    """world → tool frame R_{n+1} at q (4×4): base · T_{0,n}(q) · tool.

    The fast path for one pose (inverse models, trajectories): pinocchio evaluates the same chain
    (its model is the DHM table, see server.models.pinocchio_model); the tests hold it equal to
    :func:`forward`, the course's product.
    """
    q = check_configuration(robot, q)
    pr = engine(robot)
    with pr.lock:
        pin.forwardKinematics(pr.model, pr.data, q)
        return pin.updateFramePlacement(pr.model, pr.data, pr.tool_frame_id).homogeneous


def forward_batch(robot: Robot, Q: Sequence[Sequence[float]]) -> np.ndarray:
    """world → tool frame for each row of Q (m, n) → (m, 4, 4); vectorised over configurations."""
    Q = check_configurations(robot, Q)
    m = Q.shape[0]
    F = [np.full(m, v) for v in _frame12(robot.base)]
    for terms in _joint_terms(robot, Q.T, np.cos, np.sin):
        F = _append_joint(F, *terms)
    out = np.zeros((m, 4, 4))
    out[:, :3, :] = np.stack(_compose_constant(F, robot.tool), axis=1).reshape(m, 3, 4)
    out[:, 3, 3] = 1.0
    return out


def operational_coordinates(T: np.ndarray, representation: str = "rpy") -> tuple[np.ndarray, Orientation]:
    """X = (X_p, X_r): the tool point in world coordinates and the orientation in a representation."""
    return T[:3, 3].copy(), matrix_to(representation, T[:3, :3])
