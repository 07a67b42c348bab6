"""Compile the numba kernels ahead of the first request.

The numeric and closed-form MGI and the compiled forward model (``kernels``, ``equations``,
``inverse_closed_form``) are compiled by numba at their first call — minutes on a fresh clone (README.md gives
the figure measured), then loaded from ``__pycache__`` in seconds. ``robolab serve`` calls :func:`compile_kernels`
before it listens, so that no user waits for the compiler, and shows its progress lines meanwhile.
"""
from __future__ import annotations

import time
from typing import Callable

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


def compile_kernels(progress: Callable[[str], None] | None = None) -> float:
    """Call every kernel once (compiling it, or loading it from the cache); returns the seconds spent.

    ``progress``, if given, receives one line as each kernel group starts, e.g.
    "[2/18] inverse model 'newton' (puma560), 41 s so far", so that a caller can show the compiler at work.
    """
    start = time.perf_counter()
    groups = len(WARM_UP_ROBOTS) * (len(METHODS) + 1)
    k = 0

    def starting(group: str) -> None:
        nonlocal k
        k += 1
        if progress is not None:
            progress(f"[{k}/{groups}] {group}, {time.perf_counter() - start:.0f} s so far")

    for robot_id in WARM_UP_ROBOTS:
        robot = load_preset(robot_id)
        q = robot.q_home()
        for method in METHODS:
            starting(f"inverse model {method!r} ({robot_id})")
            target = tool_transform(robot, q)
            solve_ik(robot, target, method, q0=q, max_iterations=None if method == "analytic" else 2, restarts=0)
        starting(f"forward and differential models ({robot_id})")
        forward_batch(robot, q[None, :])
        forward(robot, q)
        point_jacobian(robot, q, robot.dof)
        tool_pose_and_jacobian(robot, q)
        pseudo_inverse(np.ones((2, robot.dof)))
        pose_error(target, target)
        matrix_to("axis_angle", target[:3, :3])
    return time.perf_counter() - start
