"""The played motion of the Redundancy panel: q(t) driven by the inverse differential model.

At each step of ``STEP_S`` seconds the model gives q̇ = K·ẋ_c + (I − K·J)·q̇_0
(``differential.solve_mdi`` with the chosen method K and secondary objective q̇_0), and q moves by q̇·Δt.
The commanded ẋ_c is the student's ẋ plus ``CORRECTION_GAIN`` times the task error of
``inverse_geometric.pose_error`` against the pose the tool should have reached (the course's closed-loop
scheme): without it the explicit steps would let the tool drift off a point that should stay still.
Everything but that sum is a model call; the loop could move to ``server.models.arm.differential``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from server.models.arm import differential, geometric, inverse_geometric
from server.models.core import spatial
from server.models.robot import Robot
from web.inputs import vector

#: Integration step (s): small, so that the first-order steps follow the model's q̇ closely.
STEP_S = 0.005
#: Gain (1/s) of the task-error correction added to ẋ.
CORRECTION_GAIN = 20.0
#: Longest motion (s) the panel plays (bounded work per Play).
MAX_DURATION_S = 10.0


@dataclass(frozen=True)
class Request:
    """What the student asked: ẋ (task rows, m/s and rad/s, world axes), method, W, μ, and q̇_0: the name of
    a secondary objective (``differential.SECONDARY_OBJECTIVES``, times ``gain``), a typed vector, or None."""

    task: str
    xdot: np.ndarray
    method: str
    weights: np.ndarray | None
    damping: float
    qdot0: str | np.ndarray | None
    gain: float


@dataclass
class Motion:
    """The sampled motion: times t (s), q(t) (k, n), the method's q̇(t) (k, n), ‖q̇(t)‖ and the tool T(t)."""

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    speed: np.ndarray
    tool: list[np.ndarray] = field(default_factory=list)

    def at(self, time_s: float) -> int:
        """The index of the sample shown at time_s."""
        return int(np.clip(np.searchsorted(self.t, time_s, side="right") - 1, 0, len(self.t) - 1))


def qdot_at(robot: Robot, q: np.ndarray, request: Request, xdot: np.ndarray | None = None,
            objective: bool = True) -> differential.MDIResult:
    """The model's MDI at q for ``xdot`` (default: the request's ẋ), with or without the secondary term."""
    qdot0 = request.qdot0 if objective else None
    if isinstance(qdot0, str):
        qdot0 = differential.secondary_velocity(robot, vector(q), qdot0, request.gain, request.task)
    return differential.solve_mdi(robot, vector(q), request.xdot if xdot is None else xdot, request.method,
                                  request.weights, request.damping, qdot0, request.task)


def _goal(start: np.ndarray, request: Request, time_s: float) -> np.ndarray:
    """The tool pose the task asks for at time_s: the task rows of ẋ held constant from ``start``."""
    twist = np.zeros(6)
    twist[list(differential.task_rows(request.task))] = request.xdot
    angle = float(np.linalg.norm(twist[3:]) * time_s)
    axis = twist[3:] if angle > 0 else np.array([0.0, 0.0, 1.0])
    R = spatial.axis_angle_to_matrix([*axis, angle]) @ start[:3, :3]
    return spatial.homogeneous(R, start[:3, 3] + twist[:3] * time_s)


def play(robot: Robot, q0: np.ndarray, request: Request, duration_s: float, frame_s: float) -> Motion:
    """The motion from q0 over ``duration_s`` (≤ MAX_DURATION_S), sampled every ``frame_s`` seconds."""
    duration_s = float(np.clip(duration_s, frame_s, MAX_DURATION_S))
    rows = list(differential.task_rows(request.task))
    start = geometric.tool_transform(robot, vector(q0))
    q = np.asarray(q0, dtype=float).copy()
    per_frame = max(1, int(round(frame_s / STEP_S)))
    times, qs, qdots, tools = [], [], [], []
    for k in range(int(round(duration_s / STEP_S)) + 1):
        time_s = k * STEP_S
        T = geometric.tool_transform(robot, vector(q))
        error = inverse_geometric.pose_error(T, _goal(start, request, time_s))[rows]
        qdot = qdot_at(robot, q, request, request.xdot + CORRECTION_GAIN * error).qdot
        if k % per_frame == 0:
            times.append(time_s)
            qs.append(q.copy())
            qdots.append(qdot)
            tools.append(T)
        q = np.clip(q + STEP_S * qdot, robot.q_lower, robot.q_upper)
    qdot_rows = np.array(qdots)
    return Motion(np.array(times), np.array(qs), qdot_rows, np.linalg.norm(qdot_rows, axis=1), tools)
