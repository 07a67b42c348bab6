"""Compile the numba kernels ahead of the first request.

The numeric and closed-form MGI and the compiled forward model (``kernels``, ``equations``,
``inverse_closed_form``) are compiled by numba at their first call — half a minute of one core on a fresh clone
(README.md gives the figure measured, ``bench/bench_startup.py`` measures it), then loaded from ``__pycache__`` in
a fraction of a second. ``robolab serve`` calls :func:`compile_kernels` before it listens, so that no user waits
for the compiler, and shows its progress lines meanwhile.

Processes that share a cache take turns (a lock file): of several API processes starting on a cold cache
(``uvicorn --workers N``), one compiles and the others then load what it wrote, instead of each compiling the same
kernels on the same cores.
"""
from __future__ import annotations

import contextlib
import hashlib
import os
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Callable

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


def lock_path() -> Path:
    """The lock file of the processes that share this tree's numba cache (``NUMBA_CACHE_DIR`` or ``__pycache__``)."""
    key = f"{Path(__file__).resolve().parents[1]}|{os.environ.get('NUMBA_CACHE_DIR', '')}"
    return Path(tempfile.gettempdir()) / f"robolab-kernels-{hashlib.sha1(key.encode()).hexdigest()[:16]}.lock"


@contextlib.contextmanager
def _one_at_a_time(waiting: Callable[[], None]) -> Iterator[None]:
    """Hold the cache's lock (released by the system if the process dies); ``waiting()`` is called when another
    process holds it. Where no lock can be had (no fcntl, no writable temporary directory), go on without."""
    try:
        import fcntl
    except ImportError:                  # not POSIX: no lock, as before
        yield
        return
    handle: IO[str] | None = None
    for mode in ("a", "r"):              # flock needs no write access: another user's lock file is still usable
        try:
            handle = open(lock_path(), mode)
            break
        except OSError:
            continue
    if handle is None:
        yield
        return
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            waiting()
            fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def compile_kernels(progress: Callable[[str], None] | None = None) -> float:
    """Call every kernel once (compiling it, or loading it from the cache); returns the seconds spent.

    ``progress``, if given, receives one line as each kernel group starts, e.g.
    "[2/18] inverse model 'newton' (puma560), 14 s so far", so that a caller can show the compiler at work (and
    one line first if another process is compiling them: this one waits, then loads them).
    """
    start = time.perf_counter()

    def waiting() -> None:
        if progress is not None:
            progress("another process is compiling the kernels: waiting for it, then loading them")

    with _one_at_a_time(waiting):
        _call_every_kernel(start, progress)
    return time.perf_counter() - start


def _call_every_kernel(start: float, progress: Callable[[str], None] | None) -> None:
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
