"""Many configurations or targets at once, for scripts and graders: the Jacobian at each row of a batch of
configurations, and the MGI of each of many targets (ch. 5 and 4, 6), each within the bounds of
server.models.core.limits. The forward model of a batch is :func:`server.models.arm.geometric.forward_batch`."""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from server.models import engine
from server.models.arm.geometric import check_configurations
from server.models.arm.inverse_geometric import DEFAULT_ITERATIONS, solve_ik, target_from_matrix
from server.models.core.errors import ModelInputError
from server.models.core.limits import MAX_IK_BATCH, MAX_IK_BATCH_ITERATIONS
from server.models.robot import Robot


def jacobians(robot: Robot, Q: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    """J(q) for each row q of Q (m, n) → (m, 6, n): the geometric Jacobian of the tool point O_{n+1}, world
    axes, rows [v; ω] (the compiled kernel of the single J, row after row).

    Examples:
        The planar 2R arm (l_1 = 0.4 m, l_2 = 0.3 m) at q = 0: v_y = (l_1 + l_2)·q̇_1 + l_2·q̇_2, ω_z = q̇_1 + q̇_2.

        >>> from server.models.presets import load_preset
        >>> J = jacobians(load_preset("planar_2r"), [[0.0, 0.0], [0.0, np.pi / 2]])
        >>> np.round(J[0], 4) + 0.0
        array([[0. , 0. ],
               [0.7, 0.3],
               [0. , 0. ],
               [0. , 0. ],
               [0. , 0. ],
               [1. , 1. ]])
        >>> np.round(J[1][:2], 4) + 0.0       # l_2 along y: v_x = −l_2·(q̇_1 + q̇_2), v_y = l_1·q̇_1
        array([[-0.3, -0.3],
               [ 0.4,  0. ]])
    """
    Q = check_configurations(robot, Q)
    out = np.empty((Q.shape[0], 6, robot.dof))
    for k, q in enumerate(Q):
        out[k] = engine.tool_pose_and_jacobian(robot, q)[1]
    return out


@dataclass(frozen=True)
class IKBatch:
    """The MGI of each target: ``q`` (m, n) the solution (for a closed form, the one nearest q0; the last
    iterate where a numeric solve did not converge), ``converged`` (m,), ``error`` (m,) ‖e‖ on the task rows,
    ``iterations`` (m,), and the ``method`` and ``task`` of the first target (the same for all: one robot)."""

    q: np.ndarray
    converged: np.ndarray
    error: np.ndarray
    iterations: np.ndarray
    method: str
    task: str


def inverse_batch(robot: Robot, targets: npt.ArrayLike, method: str | None = None, q0: npt.ArrayLike | None = None,
                  tolerance: float = 1e-9, max_iterations: int | None = None, restarts: int = 0,
                  task: str | None = None) -> IKBatch:
    """:func:`solve_ik` for each world → tool frame of ``targets`` (m, 4, 4), from the same q0, bounded in all:
    at most MAX_IK_BATCH targets, and m × (restarts + 1) × max_iterations ≤ MAX_IK_BATCH_ITERATIONS.

    Examples:
        Two points of the planar 2R arm's annulus (0.1 m ≤ r ≤ 0.7 m), and one beyond it (the planar task
        (x, y): a frame's orientation asks of a planar arm more than it can, but at the stretched q):

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> T = np.repeat(np.eye(4)[None], 3, axis=0)
        >>> T[:, 0, 3] = [0.5, 0.7, 0.9]
        >>> result = inverse_batch(robot, T, task="planar")
        >>> result.converged.tolist(), result.method
        ([True, True, False], 'analytic')
    """
    T = np.asarray(targets, dtype=float)
    if T.ndim != 3 or T.shape[1:] != (4, 4) or not 1 <= T.shape[0] <= MAX_IK_BATCH:
        raise ModelInputError("targets", f"expected 1 to {MAX_IK_BATCH} 4×4 frames, got shape {T.shape}")
    # the first solve checks every other argument (restarts, max_iterations, method, task, q0, tolerance)
    first = solve_ik(robot, target_from_matrix(T[0], "targets[0]"), method, q0, tolerance, max_iterations,
                     restarts, task)
    per_target = (restarts + 1) * (max_iterations or DEFAULT_ITERATIONS.get(first.method, 0))
    if first.method != "analytic" and T.shape[0] * per_target > MAX_IK_BATCH_ITERATIONS:
        raise ModelInputError("targets", f"{T.shape[0]} targets × {per_target} iterations each is more than "
                              f"{MAX_IK_BATCH_ITERATIONS} iterations in all: send fewer targets or iterations")
    results = [first] + [solve_ik(robot, target_from_matrix(T_k, f"targets[{k}]"), method, q0, tolerance,
                                  max_iterations, restarts, task) for k, T_k in enumerate(T[1:], start=1)]
    return IKBatch(q=np.array([r.q for r in results]), converged=np.array([r.converged for r in results]),
                   error=np.array([r.error for r in results]), iterations=np.array([r.iterations for r in results]),
                   method=first.method, task=first.task)
