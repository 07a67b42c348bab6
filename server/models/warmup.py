"""Compile the numba kernels ahead of the first request.

The numeric and closed-form MGI and the compiled forward model (``kernels``, ``equations``,
``inverse_closed_form``) are compiled by numba at their first call — about 20 s on a fresh clone, then
loaded from ``__pycache__`` in well under a second. ``robolab serve`` calls :func:`compile_kernels`
before it listens, so that no user waits for the compiler.
"""
from __future__ import annotations

import time

import numpy as np

from server.models import kernels
from server.models.geometric import tool_transform
from server.models.inverse_geometric import METHODS, solve_ik
from server.models.robot import load_robot

#: Presets whose solves reach every compiled path: a revolute-elbow wrist, a prismatic-arm wrist and a
#: parallel-axes chain (closed forms), every numeric method.
WARM_UP_ROBOTS = ("puma560", "rrprrr", "scara")


def compile_kernels() -> float:
    """Call every kernel once (compiling it, or loading it from the cache); returns the seconds spent."""
    start = time.perf_counter()
    for robot_id in WARM_UP_ROBOTS:
        robot = load_robot(robot_id)
        q = robot.q_home()
        target = tool_transform(robot, q)
        for method in METHODS:
            solve_ik(robot, target, method, q0=q, max_iterations=None if method == "analytic" else 2, restarts=0)
        ch = kernels.chain(robot)
        kernels.tool_poses(ch.C, ch.base, ch.tool, q[None, :], np.empty((1, 3, 4)))
    return time.perf_counter() - start
