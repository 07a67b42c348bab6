"""Compile the numba kernels ahead of the first request.

The numeric and closed-form MGI and the compiled forward model (``kernels``, ``equations``,
``inverse_closed_form``) are compiled by numba at their first call — about 20 s on a fresh clone, then
loaded from ``__pycache__`` in well under a second. ``robolab serve`` calls :func:`compile_kernels`
before it listens, so that no user waits for the compiler.
"""
from __future__ import annotations

import time

import numpy as np

from server.models.arm.differential import point_jacobian, pseudo_inverse
from server.models.arm.geometric import forward, forward_batch, tool_transform
from server.models.arm.inverse_geometric import METHODS, pose_error, solve_ik
from server.models.core.spatial import matrix_to
from server.models.engine import tool_pose_and_jacobian
from server.models.presets import load_preset

#: Presets whose solves reach every compiled path: a revolute-elbow wrist, a prismatic-arm wrist and a
#: parallel-axes chain (closed forms), every numeric method.
WARM_UP_ROBOTS = ("puma560", "rrprrr", "scara")


def compile_kernels() -> float:
    """Call every kernel once (compiling it, or loading it from the cache); returns the seconds spent."""
    start = time.perf_counter()
    for robot_id in WARM_UP_ROBOTS:
        robot = load_preset(robot_id)
        q = robot.q_home()
        target = tool_transform(robot, q)
        for method in METHODS:
            solve_ik(robot, target, method, q0=q, max_iterations=None if method == "analytic" else 2, restarts=0)
        forward_batch(robot, q[None, :])
        forward(robot, q)
        point_jacobian(robot, q, robot.dof)
        tool_pose_and_jacobian(robot, q)
        pseudo_inverse(np.ones((2, robot.dof)))
        pose_error(target, target)
        matrix_to("axis_angle", target[:3, :3])
    return time.perf_counter() - start
