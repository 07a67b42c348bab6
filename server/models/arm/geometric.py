"""Forward geometric model (MGD, chapter 3): T_{i-1,i}(q_i), T_{0,i}, the tool frame R_{n+1}, X.

The DHM product is written once, in ``server.models.engine.kernels.append_joint`` (compiled by numba):
right-multiplying a frame by ``T_{i-1,i} = Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i)``
only mixes its columns (x, y, z axes and origin). This module checks q at its edge and builds T_{i-1,i},
the frames R_i, the tool pose and the batch MGD with the engine (``server.models.engine``); the tests hold
them equal to pinocchio's own chain and to hand-derived cases.

Frames: "world" is the reference of every result; the robot's base transform places R_0 in it
(identity for the DHM presets, so world = R_0 there). ``frames[i]`` is world → R_{i+1}.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import numpy.typing as npt

from server.models import engine
from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_BATCH, MAX_MAGNITUDE
from server.models.core.spatial import Orientation, matrix_to
from server.models.engine import checked
from server.models.engine import dhm_transform as dhm_transform  # T_{i-1,i}, the MGD's elementary transform
from server.models.robot import Robot


@dataclass(frozen=True)
class ForwardModel:
    """The forward model at one configuration (all 4×4, world frame unless stated)."""

    transforms: np.ndarray  # (n, 4, 4): T_{i-1,i}(q_i)
    frames: np.ndarray      # (n, 4, 4): world → R_i, i = 1..n
    T: np.ndarray           # (4, 4): world → tool frame R_{n+1}
    T_0n: np.ndarray        # (4, 4): T_{0,n} = T_{0,1}···T_{n-1,n}, R_0 → R_n (no base, no tool)


_FLOAT64 = np.dtype(np.float64)


def _within_magnitude(values: list[float]) -> bool:
    """True when every value (Python floats) is a number within ±MAX_MAGNITUDE, in three builtin passes (no numpy
    call: on a few values its overhead is the whole cost): min and max bound the numbers, and a NaN, which min and
    max may step over, makes the sum NaN (a sum of values within ±MAX_MAGNITUDE cannot overflow)."""
    total = sum(values)
    return -MAX_MAGNITUDE <= min(values) and max(values) <= MAX_MAGNITUDE and total == total


def _as_configuration(robot: Robot, q: npt.ArrayLike, field: str) -> np.ndarray:
    """q as a float array of the robot's q_shape (no copy of a float64 array); ModelInputError otherwise."""
    try:
        arr = q if type(q) is np.ndarray and q.dtype is _FLOAT64 else np.asarray(q, dtype=float)
    except (TypeError, ValueError):                   # text, ragged lists, None
        raise ModelInputError(field, f"{robot.name} has {robot.dof} joints: give {robot.dof} numbers") from None
    if arr.shape != robot.q_shape:
        got = f"{arr.size} joint values" if arr.ndim == 1 else f"an array of shape {list(arr.shape)}"
        raise ModelInputError(field, f"{robot.name} has {robot.dof} joints, got {got}")
    return arr


def check_configuration(robot: Robot, q: npt.ArrayLike, field: str = "q") -> np.ndarray:
    """q as a float array of the robot's dof, finite; raises ModelInputError otherwise.

    Examples:
        A NaN, an infinity or a value beyond ±MAX_MAGNITUDE is refused, naming the argument:

        >>> from server.models.presets import load_preset
        >>> check_configuration(load_preset("planar_2r"), [0.1, float("nan")], "q0")
        Traceback (most recent call last):
        ...
        server.models.core.errors.ModelInputError: q0: joint values must be finite numbers
    """
    arr = q if type(q) is np.ndarray and q.dtype is _FLOAT64 and q.shape == robot.q_shape \
        else _as_configuration(robot, q, field)
    if not _within_magnitude(arr.tolist()):           # look closer only when something is wrong
        _check_values(arr, field)
    return arr


def check_state(robot: Robot, q: npt.ArrayLike, qd: npt.ArrayLike, qdd: npt.ArrayLike,
                fields: tuple[str, str, str] = ("q", "qd", "qdd")) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇ and q̈ (``fields`` name them), each checked as by :func:`check_configuration`: float64 arrays in one
    compiled pass over their 3n values (``engine.checked.state_within``), anything else one by one. A refusal
    is the one the checks in order give (the first offending vector, its first fault)."""
    if (type(q) is np.ndarray and type(qd) is np.ndarray and type(qdd) is np.ndarray
            and q.dtype is _FLOAT64 and qd.dtype is _FLOAT64 and qdd.dtype is _FLOAT64):
        try:
            if checked.state_within(q, qd, qdd, robot.dof, MAX_MAGNITUDE):
                return q, qd, qdd
        except TypeError:                             # strided or read-only: not the compiled signature
            pass
    return (check_configuration(robot, q, fields[0]), check_configuration(robot, qd, fields[1]),
            check_configuration(robot, qdd, fields[2]))


def check_within_limits(robot: Robot, q: npt.ArrayLike, field: str = "q") -> np.ndarray:
    """q checked as by :func:`check_configuration` and within the joint limits [q_min, q_max] (rad or m)."""
    arr = check_configuration(robot, q, field)
    outside = (arr < robot.q_lower - 1e-12) | (arr > robot.q_upper + 1e-12)
    if outside.any():
        j = int(np.argmax(outside))
        raise ModelInputError(field, f"q{j + 1} = {arr[j]:.4g} is outside its limits "
                                     f"[{robot.q_lower[j]:.4g}, {robot.q_upper[j]:.4g}] (rad or m)")
    return arr


def _check_values(arr: np.ndarray, field: str) -> None:
    """Raise ModelInputError unless every value is finite and within ±MAX_MAGNITUDE."""
    if not np.all(np.isfinite(arr)):
        raise ModelInputError(field, "joint values must be finite numbers")
    if np.abs(arr).max() > MAX_MAGNITUDE:
        raise ModelInputError(field, f"joint values must be within ±{MAX_MAGNITUDE:g} (rad or m)")


def check_configurations(robot: Robot, Q: Sequence[Sequence[float]] | np.ndarray, field: str = "q") -> np.ndarray:
    """A batch of configurations (m, n), 1 ≤ m ≤ MAX_BATCH, finite."""
    if not isinstance(Q, np.ndarray):
        for i, row in enumerate(Q):
            if not isinstance(row, (list, tuple, np.ndarray)) or len(row) != robot.dof:
                raise ModelInputError(f"{field}[{i}]", f"expected {robot.dof} joint values")
    arr = np.asarray(Q, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != robot.dof:
        raise ModelInputError(field, f"expected one row of {robot.dof} joint values per configuration")
    if not 1 <= arr.shape[0] <= MAX_BATCH:
        raise ModelInputError(field, f"a batch holds 1 to {MAX_BATCH} configurations, got {arr.shape[0]}")
    _check_values(arr, field)
    return arr


def joint_transforms(robot: Robot, q: npt.ArrayLike) -> np.ndarray:
    """T_{i-1,i}(q_i) for i = 1..n, shape (n, 4, 4)."""
    return engine.joint_transforms(robot, check_configuration(robot, q))


def forward(robot: Robot, q: npt.ArrayLike) -> ForwardModel:
    """The whole forward model at q: each T_{i-1,i}, each frame world → R_i = T_{w,0}·T_{0,1}···T_{i-1,i},
    and world → R_{n+1}.

    Examples:
        The PRRRRP robot of chapter 3 (``robots/prrrrp.yaml``: a_2 = 0.3 m, a_3 = 0.25 m, r_7 = 0.1 m on z_6).
        The course's MGD algorithm gives, with D_3 = s4·q_6 + a_3, D_4 = −c4·q_6, D_7 = c3·D_3 − s3·D_4 + a_2,
        D_8 = s3·D_3 + c3·D_4: O_6 = (c2·D_7, s2·D_7, D_8 + q_1) and the tool point O_7 =
        (c2·(D_7 + s34·r_7), s2·(D_7 + s34·r_7), D_8 + q_1 − c34·r_7); here D_7 = 0.4509, D_8 = 0.0802:

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("prrrrp")
        >>> fm = forward(robot, [0.2, np.pi / 6, np.pi / 4, -np.pi / 3, np.pi / 2, 0.1])
        >>> np.round(fm.T_0n[:3, 3], 4) + 0.0     # O_6 (R_0 = world: no base for a preset)
        array([0.3905, 0.2254, 0.2802])
        >>> np.round(fm.T, 4) + 0.0               # x_6 = (x_x, x_y, x_z), z_6 = (z_x, z_y, z_z) = (c2·s34, s2·s34, −c34)
        array([[ 0.5   , -0.8365, -0.2241,  0.3681],
               [-0.866 , -0.483 , -0.1294,  0.2125],
               [ 0.    ,  0.2588, -0.9659,  0.1836],
               [ 0.    ,  0.    ,  0.    ,  1.    ]])
    """
    transforms = joint_transforms(robot, q)
    frames = np.empty_like(transforms)
    T_0n = np.eye(4)
    for i, T_i in enumerate(transforms):
        T_0n = T_0n @ T_i
        frames[i] = robot.base @ T_0n
    return ForwardModel(transforms, frames, frames[-1] @ robot.tool, T_0n)


def tool_transform(robot: Robot, q: npt.ArrayLike) -> np.ndarray:
    """world → tool frame R_{n+1} at q (4×4): base · T_{0,n}(q) · tool (the fast path for one pose).

    A float64 array is checked in the compiled pass that computes the pose; anything else, or a q refused
    there, is checked by :func:`check_configuration`, which says what is wrong."""
    if type(q) is np.ndarray and q.dtype is _FLOAT64:
        T = engine.checked_tool_pose(robot, q, MAX_MAGNITUDE)
        if T is not None:
            return T
    return engine.tool_pose(robot, check_configuration(robot, q))


def forward_batch(robot: Robot, Q: Sequence[Sequence[float]] | np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """world → tool frame for each row of Q (m, n) → (m, 4, 4) (one compiled loop over the configurations),
    written into ``out`` when given (float64, C order, (m, 4, 4): e.g. a view into an answer's bytes)."""
    return engine.tool_poses(robot, check_configurations(robot, Q), out)


def operational_coordinates(T: np.ndarray, representation: str = "rpy") -> tuple[np.ndarray, Orientation]:
    """X = (X_p, X_r): the tool point in world coordinates and the orientation in a representation."""
    return T[:3, 3].copy(), matrix_to(representation, T[:3, :3])
