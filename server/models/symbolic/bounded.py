"""Run a symbolic derivation under a wall-clock bound, in a pool of worker processes.

Each worker is a long-lived ``python -m server.models.symbolic.worker`` subprocess that has imported
sympy and this package once; it runs one derivation at a time. A derivation is a generator of
answers, each complete so far (the Jacobian before its determinant); the caller gets the last one
received, an answer dataclass of :mod:`.answers` (pickled through the pipe). Beyond the bound the worker
is killed (and replaced by a fresh one) and the answer says so: ``timed_out`` with a ``reason``. The
caller (the API, the lab) never waits longer than the bound, and at most
:data:`~server.models.core.limits.MAX_SYMBOLIC_WORKERS` derivations run at once. Malformed input
(:class:`ModelInputError`) is re-raised in the caller.

Admission: a robot of ``HEAVY_JOINTS`` joints or more (whose derivations may run to the bound) takes one of
``MAX_SYMBOLIC_WORKERS − 1`` heavy slots before a worker, so such robots never hold every worker: one always
stays for the smaller robots of the course. A derivation known not to finish (the Gram determinant of a
6-joint robot, see :mod:`.jacobian`) is not started by the derivation itself.
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any, Literal, overload

from server.models.core import limits
from server.models.core.errors import ModelInputError
from server.models.robot import Robot
from server.models.symbolic.answers import BoundedAnswer, DynamicsAnswer, ForwardAnswer, JacobianAnswer, PaulAnswer
from server.models.symbolic.bounds import require_size

_ROOT = Path(__file__).resolve().parents[3]


class _Worker:
    """One worker subprocess and the two pipes to it."""

    def __init__(self) -> None:
        to_child_r, to_child_w = os.pipe()
        from_child_r, from_child_w = os.pipe()
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(_ROOT), os.environ.get("PYTHONPATH", "")]))
        self.process = subprocess.Popen(
            [sys.executable, "-m", "server.models.symbolic.worker", str(to_child_r), str(from_child_w)],
            pass_fds=(to_child_r, from_child_w), env=env, cwd=str(_ROOT), stdin=subprocess.DEVNULL)
        os.close(to_child_r)
        os.close(from_child_w)
        self.requests = Connection(to_child_w, readable=False)
        self.answers = Connection(from_child_r, writable=False)

    def alive(self) -> bool:
        return self.process.poll() is None

    def kill(self) -> None:
        self.process.kill()
        self.process.wait(timeout=10)
        self.requests.close()
        self.answers.close()


_LOCK = threading.Lock()
_IDLE: list[_Worker] = []
_SLOTS = threading.BoundedSemaphore(limits.MAX_SYMBOLIC_WORKERS)
#: Joints from which a robot's derivations may take the whole bound (5–8-joint robots measured up to 20 s).
HEAVY_JOINTS = 5
#: Workers the heavy robots may hold together: all but one.
HEAVY_SLOTS = max(1, limits.MAX_SYMBOLIC_WORKERS - 1)
_HEAVY = threading.BoundedSemaphore(HEAVY_SLOTS)


def _take() -> _Worker:
    with _LOCK:
        while _IDLE:
            worker = _IDLE.pop()
            if worker.alive():
                return worker
    return _Worker()


def _give_back(worker: _Worker) -> None:
    with _LOCK:
        _IDLE.append(worker)


def start_workers() -> None:
    """Start the workers ahead of the first derivations (a server's start-up): their start (a fork of the
    caller, sympy's import) then delays no request."""
    with _LOCK:
        missing = limits.MAX_SYMBOLIC_WORKERS - len(_IDLE)
    for _ in range(missing):
        _give_back(_Worker())


def _replace(worker: _Worker) -> None:
    worker.kill()
    _give_back(_Worker())   # a fresh worker starts importing now, ready for the next derivation


@overload
def derive(task: Literal["fk"], robot: Robot, timeout: float | None = None,
           **kwargs: Any) -> BoundedAnswer[ForwardAnswer]: ...
@overload
def derive(task: Literal["jacobian"], robot: Robot, timeout: float | None = None,
           **kwargs: Any) -> BoundedAnswer[JacobianAnswer]: ...
@overload
def derive(task: Literal["dynamics"], robot: Robot, timeout: float | None = None,
           **kwargs: Any) -> BoundedAnswer[DynamicsAnswer]: ...
@overload
def derive(task: Literal["paul"], robot: Robot, timeout: float | None = None,
           **kwargs: Any) -> BoundedAnswer[PaulAnswer]: ...
@overload
def derive(task: str, robot: Robot, timeout: float | None = None, **kwargs: Any) -> BoundedAnswer[Any]: ...


def derive(task: str, robot: Robot, timeout: float | None = None, **kwargs: Any) -> BoundedAnswer[Any]:
    """Run derivation ``task`` ("fk", "jacobian", "dynamics", "paul") of ``robot`` (``kwargs``: its
    ``symbols``, Paul's ``p``) under the bound: its last answer (ForwardAnswer, JacobianAnswer, DynamicsAnswer,
    PaulAnswer; None when none came in time), whether it timed out or is complete, why not, and the wall time.
    ``timeout`` (s) defaults to, and is capped by, limits.SYMBOLIC_TIMEOUT_S. A robot over the derivation's
    joint bound (:data:`~server.models.symbolic.bounds.JOINT_BOUNDS`) is refused (ModelInputError) before a
    worker is taken."""
    require_size(task, robot)
    cap = limits.SYMBOLIC_TIMEOUT_S
    bound = cap if timeout is None else min(float(timeout), cap)
    start = time.monotonic()
    heavy = robot.dof >= HEAVY_JOINTS
    if heavy and not _HEAVY.acquire(timeout=bound):
        return BoundedAnswer(None, timed_out=True, complete=False, seconds=round(time.monotonic() - start, 3),
                             reason=f"the {HEAVY_SLOTS} symbolic worker(s) for robots of {HEAVY_JOINTS} joints or more "
                                    f"stayed busy for {bound:g} s (one worker is kept for smaller robots)")
    try:
        remaining = bound - (time.monotonic() - start)
        if not _SLOTS.acquire(timeout=max(0.0, remaining)):
            return BoundedAnswer(None, timed_out=True, complete=False, seconds=round(time.monotonic() - start, 3),
                                 reason=f"all {limits.MAX_SYMBOLIC_WORKERS} symbolic workers stayed busy for "
                                        f"{bound:g} s")
        try:
            return _run(task, robot, kwargs, start, bound)
        finally:
            _SLOTS.release()
    finally:
        if heavy:
            _HEAVY.release()


def _run(task: str, robot: Robot, kwargs: dict[str, Any], start: float, bound: float) -> BoundedAnswer[Any]:
    worker = _take()
    answer: Any = None
    status, reason = "timeout", None
    try:
        worker.requests.send((task, robot, kwargs))
        while True:
            remaining = bound - (time.monotonic() - start)
            if remaining <= 0 or not worker.answers.poll(remaining):
                break
            kind, payload = worker.answers.recv()
            if kind == "partial":
                answer = payload
                continue
            status = kind
            if kind == "failed":
                reason = f"sympy could not finish this derivation ({payload})"
            break
    except (EOFError, OSError, BrokenPipeError):
        status, reason = "failed", "the symbolic worker stopped unexpectedly"
    if status in ("done", "input", "failed") and worker.alive():
        _give_back(worker)
    else:
        _replace(worker)
    if status == "input":
        raise ModelInputError(*payload)
    timed_out = status == "timeout"
    if timed_out:
        reason = (f"the derivation exceeded the {bound:g} s bound" +
                  (" (the answer holds the parts finished in time)" if answer else ""))
    return BoundedAnswer(answer, timed_out=timed_out, complete=status == "done", reason=reason,
                         seconds=round(time.monotonic() - start, 3))
