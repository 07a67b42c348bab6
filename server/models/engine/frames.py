"""The forward model and the Jacobian of a robot, one function per quantity, on checked inputs.

Thin public functions over the compiled kernels (``engine.kernels``): they pack the robot once
(``kernels.chain``), allocate the outputs and call the kernel. Callers (``server.models.arm``) check q at
their edge; nothing here checks it again. A single pose costs about as much as pinocchio's, so each Python
step here counts: the packed chain is read straight from the robot, and outputs are copied from templates
(``np.eye(4)`` costs twice the kernel call).
"""
from __future__ import annotations

import math

import numpy as np

from server.models.engine import checked, kernels
from server.models.robot import Robot

_IDENTITY = np.eye(4)
_IDENTITY.flags.writeable = False


def _chain(robot: Robot) -> kernels.Chain:
    """``kernels.chain(robot)``, read with ``Robot.kept`` once it is built: the per-call cost of ``memo`` (a
    closure and a method call) is a third of a pose."""
    ch = robot.kept("kernel_chain")
    return ch if ch is not None else kernels.chain(robot)


def dhm_transform(a: float, alpha: float, r: float, theta: float) -> np.ndarray:
    """T_{i-1,i} = Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i), 4×4 (m, rad)."""
    out = np.empty((1, 4, 4))
    kernels.joint_transforms(np.array([[math.cos(alpha), math.sin(alpha), a, theta, r, 0.0]]), np.zeros(1), out)
    return out[0]


def joint_transforms(robot: Robot, q: np.ndarray) -> np.ndarray:
    """T_{i-1,i}(q_i) for i = 1..n, shape (n, 4, 4)."""
    out = np.empty((robot.dof, 4, 4))
    kernels.joint_transforms(_chain(robot).C, q, out)
    return out


def tool_pose(robot: Robot, q: np.ndarray) -> np.ndarray:
    """world → tool frame R_{n+1} at q (4×4): base · T_{0,n}(q) · tool."""
    ch = _chain(robot)
    T = _IDENTITY.copy()                               # the kernel writes the top three rows
    kernels.tool_pose(ch.C, ch.base, ch.tool, q, T)
    return T


def checked_tool_pose(robot: Robot, q: np.ndarray, bound: float) -> np.ndarray | None:
    """world → tool frame R_{n+1} at q (4×4) when q is a C-contiguous float64 vector of the robot's dof with
    every |q_i| ≤ ``bound``, checked in the same compiled pass (``checked.checked_tool_pose``); None otherwise:
    the caller then checks q itself and names what is wrong. ``q`` must already be a float64 array (any
    other argument would cost the compiled layer's type error)."""
    ch = _chain(robot)
    T = _IDENTITY.copy()
    try:
        ok = checked.checked_tool_pose(ch.C, ch.base, ch.tool, q, T, bound)
    except TypeError:                                  # strided or read-only: not the compiled signature
        return None
    return T if ok else None


def checked_jacobian(robot: Robot, q: np.ndarray, bound: float) -> np.ndarray | None:
    """The geometric Jacobian J (6, n) of the tool point O_{n+1}, world axes, [v; ω], when q passes the check
    of :func:`checked_tool_pose` (same compiled pass, ``checked.checked_jacobian``), else None."""
    ch = _chain(robot)
    J = np.empty((6, ch.C.shape[0]))
    try:
        ok = checked.checked_jacobian(ch.C, ch.base, ch.tool, q, J, bound)
    except TypeError:
        return None
    return J if ok else None


def tool_poses(robot: Robot, Q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """world → tool frame for each row of Q (m, n) → (m, 4, 4), one compiled loop; written into ``out`` when
    given (float64, C order, (m, 4, 4))."""
    ch = _chain(robot)
    if out is None:
        out = np.empty((Q.shape[0], 4, 4))
    elif out.shape != (Q.shape[0], 4, 4) or out.dtype != np.float64 or not out.flags.c_contiguous:
        raise ValueError(f"out must be a C-ordered float64 array of shape {(Q.shape[0], 4, 4)}")
    kernels.tool_poses(ch.C, ch.base, ch.tool, np.ascontiguousarray(Q, dtype=float), out)
    return out


def tool_pose_and_jacobian(robot: Robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(world → tool T (4, 4), geometric Jacobian J (6, n) of the tool point O_{n+1}, world axes, [v; ω])."""
    ch = _chain(robot)
    T, J = _IDENTITY.copy(), np.empty((6, robot.dof))
    kernels.tool_pose_jacobian(ch.C, ch.base, ch.tool, q, T, J)
    return T, J


def jacobian_from_frames(sigma: np.ndarray, frames: np.ndarray, point: np.ndarray, body: int) -> np.ndarray:
    """[J_P; J_O] (6, n) of the world point ``point`` fixed to body ``body`` (1..n), from the frames
    world → R_i (``frames[i-1]`` is R_i) and σ (n,): revolute column [z_j × (P − O_j); z_j], prismatic
    [z_j; 0], zero beyond ``body``."""
    J = np.empty((6, frames.shape[0]))
    kernels.jacobian_columns(np.asarray(sigma, dtype=float), np.ascontiguousarray(frames[:, :3, 2]),
                             np.ascontiguousarray(frames[:, :3, 3]), float(point[0]), float(point[1]),
                             float(point[2]), int(body), J)
    return J


def pose_error(T: np.ndarray, T_target: np.ndarray) -> np.ndarray:
    """e = [p_d − p; θ·u] (6,), θ·u = log(R_d·Rᵀ) the remaining rotation, world axes (θ ∈ [0, π])."""
    e = np.empty(6)
    kernels.pose_error(np.ascontiguousarray(T, dtype=float), np.ascontiguousarray(T_target, dtype=float), e)
    return e


def pseudo_inverse(J: np.ndarray, rank_tol: float) -> np.ndarray:
    """J⁺ = V·Σ⁺·Uᵀ (n, m) by the SVD; singular values under rank_tol·max(1, σ_1) count as zero."""
    return kernels.pseudo_inverse(np.ascontiguousarray(J, dtype=float), rank_tol)
