"""The inverse differential model played over time (ch. 6–7): q(t) driven by q̇ = K·ẋ_c + (I − K·J)·q̇_0.

At each step of ``STEP_S`` seconds, :func:`~server.models.arm.differential.solve_mdi` gives q̇ for the commanded
ẋ_c with the chosen inverse K (J⁻¹, J⁺, J⁺_W, J⁺_λ) and secondary motion q̇_0 (an objective of
``differential.SECONDARY_OBJECTIVES`` times a gain, or a given vector), and q moves by q̇·Δt, clipped to its limits.
The explicit steps alone would let the tool drift: ẋ_c = ẋ + K_p·e closes the loop on the task error e of
``inverse_geometric.pose_error`` against the pose the tool should have reached (ẋ held from the start pose), so
that with ẋ = 0 a redundant arm moves in its null space while the tool stays where it is (self-motion).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from server.models.arm import differential, geometric, inverse_geometric
from server.models.core import spatial
from server.models.core.errors import ModelInputError
from server.models.robot import Robot

#: Integration step (s): small, so that the first-order steps follow the model's q̇ closely.
STEP_S = 0.005
#: Gain K_p (1/s) of the task-error correction added to ẋ.
CORRECTION_GAIN = 20.0
#: Longest motion (s) one call plays (bounded work: MAX_DURATION_S / STEP_S solves).
MAX_DURATION_S = 10.0


@dataclass(frozen=True)
class Request:
    """What is asked: ẋ (task rows, m/s and rad/s, world axes), the method of ``solve_mdi``, W, μ, and q̇_0: the
    name of a secondary objective (``differential.SECONDARY_OBJECTIVES``, times ``gain``), a vector, or None."""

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


def qdot_at(robot: Robot, q: npt.ArrayLike, request: Request, xdot: np.ndarray | None = None,
            objective: bool = True) -> differential.MDIResult:
    """The MDI at q for ``xdot`` (default: the request's ẋ), with or without the secondary term."""
    q = np.asarray(q, dtype=float)
    qdot0 = request.qdot0 if objective else None
    if isinstance(qdot0, str):
        qdot0 = differential.secondary_velocity(robot, q, qdot0, request.gain, request.task)
    return differential.solve_mdi(robot, q, request.xdot if xdot is None else xdot, request.method,
                                  request.weights, request.damping, qdot0, request.task)


def _goal(start: np.ndarray, request: Request, time_s: float) -> np.ndarray:
    """The tool pose the task asks for at time_s: the task rows of ẋ held constant from ``start``."""
    twist = np.zeros(6)
    twist[list(differential.task_rows(request.task))] = request.xdot
    angle = float(np.linalg.norm(twist[3:]) * time_s)
    axis = twist[3:] if angle > 0 else np.array([0.0, 0.0, 1.0])
    R = spatial.axis_angle_to_matrix([*axis, angle]) @ start[:3, :3]
    return spatial.homogeneous(R, start[:3, 3] + twist[:3] * time_s)


def play(robot: Robot, q0: npt.ArrayLike, request: Request, duration_s: float, frame_s: float) -> Motion:
    """The motion from q0 over ``duration_s`` (s, at most MAX_DURATION_S), sampled every ``frame_s`` seconds.

    Examples
    --------
    The planar 3R of the presets is redundant for a planar position task (ch. 7): with ẋ = 0 and a secondary
    motion q̇_0 = (0.3, 0.3, 0.3) rad/s, only its null-space part (I − J⁺J)·q̇_0 remains: the joints move while
    the tool point stays where it is:

    >>> from server.models.presets import load_preset
    >>> robot = load_preset("planar_3r")
    >>> still = Request("planar", np.zeros(2), "pinv", None, 0.05, np.full(3, 0.3), 1.0)
    >>> motion = play(robot, [0.9, 0.9, 0.9], still, duration_s=1.0, frame_s=0.1)
    >>> np.round(motion.q[-1] - motion.q[0], 2) + 0.0          # rad: the self-motion of the first second
    array([ 0.03, -0.07,  0.1 ])
    >>> bool(np.linalg.norm(motion.tool[-1][:3, 3] - motion.tool[0][:3, 3]) < 1e-6)
    True
    """
    if not (np.isfinite(frame_s) and frame_s > 0):
        raise ModelInputError("frame_s", "the sampling period must be a number > 0 s")
    duration_s = float(np.clip(duration_s, frame_s, MAX_DURATION_S))
    rows = list(differential.task_rows(request.task))
    q = np.asarray(q0, dtype=float).copy()
    start = geometric.tool_transform(robot, q)
    per_frame = max(1, int(round(frame_s / STEP_S)))
    times, qs, qdots, tools = [], [], [], []
    for k in range(int(round(duration_s / STEP_S)) + 1):
        time_s = k * STEP_S
        T = geometric.tool_transform(robot, q)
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
