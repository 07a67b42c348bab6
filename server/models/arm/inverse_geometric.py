"""Inverse geometric model (MGI, chapters 4 and 6 §4c): closed form (all solutions) and numeric.

    solve_ik(robot, target, method=None, q0=None, tolerance=1e-9, max_iterations=None,
             restarts=40, task=None, seed=0) -> IKResult

``target`` is the wanted world → tool frame R_{n+1}: a 4×4 T, checked by ``target_from_matrix``, or an
``IKTarget`` already checked by ``target_from_matrix`` / ``target_from_pose`` (position ‖p‖ ≤
``MAX_TARGET_DISTANCE``, orientation in any representation of ``spatial.REPRESENTATIONS``).
``task`` (names of ``differential.TASKS``: "full", "position_yaw", "position", "planar_pose", "planar";
default: the robot's ``default_task``) says which coordinates must match. ``method``:

* "analytic": closed form of ``inverse_closed_form`` (recognised from the DHM table) → every solution
  within the joint limits, each checked by the forward model; ``q`` is the one closest to ``q0``.
* "newton":   q_{k+1} = q_k + J⁻¹·e  (J⁺·e when J is not square or singular)
* "gradient": q_{k+1} = q_k + α_k·Jᵀ·e, α_k = (eᵀJJᵀe)/‖JJᵀe‖² (the best step along Jᵀe)
* "pinv":     q_{k+1} = q_k + J⁺·e (SVD, truncated at the rank)
* "dls":      Levenberg–Marquardt q_{k+1} = q_k + (JᵀJ + λ_k I)⁻¹Jᵀ·e, λ_k = 0.05·min(‖e‖, 1)² + λ_0
Default: "analytic" when the robot has a closed form for the task, else "dls".

e is the task error [p_d − p; θ·u] (θ·u the rotation vector of R_d·Rᵀ, world axes) restricted to the
task rows; J the world Jacobian of the tool point, same rows. Every numeric iterate is kept within the
joint limits (revolute joints with a 2π range wrap, others are clipped). A numeric solve runs at most
``max_iterations`` per attempt, then restarts from a random q within the limits (``restarts`` times,
``seed`` fixed: reproducible); the whole solve is bounded by ``limits.MAX_ITERATIONS`` iterations.
Nothing raises for an unreachable target: ``converged`` is False and ``reason`` says why; every number
of an answer is finite.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from server.models import engine
from server.models.arm import inverse_closed_form as closed
from server.models.arm.differential import RANK_TOL, TASKS, default_task, task_rows
from server.models.arm.geometric import check_configuration, tool_transform
from server.models.core.errors import ModelInputError, require_positive
from server.models.core.limits import MAX_ITERATIONS, MAX_MAGNITUDE, MAX_RESTARTS
from server.models.core.spatial import check_rotation, homogeneous, to_matrix
from server.models.engine import closed_form, kernels
from server.models.robot import Robot

METHODS = ("analytic", "newton", "gradient", "pinv", "dls")
#: The method used when none is named and the robot has no closed form for the task.
DEFAULT_NUMERIC = "dls"
#: Default iterations per attempt of each numeric method.
DEFAULT_ITERATIONS = {"newton": 60, "gradient": 2000, "pinv": 60, "dls": 100}
#: Levenberg–Marquardt damping λ_k = LM_GAIN·min(‖e‖, 1)² + LM_DAMPING (m², rad²): strong far from the
#: target, vanishing near it (quadratic convergence at the end), and no stronger beyond an error of 1 (m, rad),
#: where more damping would only shorten the steps (a far prismatic target); the gain was tuned on the
#: Puma 560 bench.
LM_GAIN = 0.05
LM_DAMPING = 1e-12
#: Largest revolute step of one numeric iteration (rad): keeps Newton sane near singularities (a prismatic
#: joint may move max(MAX_STEP, ‖e‖) m, see ``kernels.iterate``).
MAX_STEP = 1.0
#: Task error accepted for a closed-form solution checked by the forward model.
ANALYTIC_CHECK_TOL = 1e-7
#: Largest distance of a target position from the world origin (m): far beyond any manipulator's reach,
#: and small enough that ‖e‖² and the closed-form products of coordinates stay finite.
MAX_TARGET_DISTANCE = MAX_MAGNITUDE


@dataclass
class IKResult:
    """Answer of the MGI. ``q`` (n,) best configuration; ``solutions`` every solution found (analytic:
    all within limits; numeric: the converged one, or none); ``iterations`` done; ``error`` ‖e‖ of ``q``
    (m and rad mixed); ``reason`` a sentence; ``history`` ‖e‖ at each numeric iteration, before its step;
    ``beyond_limits`` True when the closed form reaches the target only outside the joint limits."""

    converged: bool
    q: np.ndarray
    solutions: list[np.ndarray]
    iterations: int
    error: float
    reason: str
    history: list[float] = field(default_factory=list)
    method: str = ""
    task: str = "full"
    beyond_limits: bool = False


# --- task error -----------------------------------------------------------------------------

def pose_error(T: np.ndarray, T_target: np.ndarray) -> np.ndarray:
    """e = [p_d − p; θ·u] (6,), θ·u = log(R_d·Rᵀ) the rotation vector of the remaining rotation, world axes
    (θ ∈ [0, π]; the one the compiled iterations use)."""
    return engine.pose_error(T, T_target)


def task_error(T: np.ndarray, T_target: np.ndarray, rows: tuple[int, ...]) -> np.ndarray:
    """The task rows of ``pose_error``."""
    return pose_error(T, T_target)[list(rows)]


#: The rows of each task as index arrays, for the kernels.
_TASK_ROWS = {task: np.array(rows) for task, rows in TASKS.items()}


# --- closed form --------------------------------------------------------------------------------

def analytic_ik(robot: Robot, T_target: np.ndarray, q0: np.ndarray, task: str) -> IKResult | None:
    """All closed-form solutions within the joint limits, each checked by the forward model; None when
    the robot has no closed form for ``task``."""
    form = closed.recognise(robot)
    if form is None or form.task != task:
        return None
    rows = TASKS[task]
    Q = np.array(closed.candidates(robot, form, T_target, q0), dtype=float).reshape(-1, robot.dof)
    ch = kernels.chain(robot)
    S, errors, reaching = closed_form.select_solutions(ch.C, ch.base, ch.tool, ch.lo, ch.hi, Q, T_target,
                                                   _TASK_ROWS[task], q0, ANALYTIC_CHECK_TOL)
    if not len(S):
        reason = ("out of reach: every solution is beyond the joint limits" if reaching
                  else "out of reach: the target is outside the workspace")
        # the best pose within the limits: q0, or a candidate clipped into the limits
        poses = [q0] + [np.clip(q, robot.q_lower, robot.q_upper) for q in Q if np.isfinite(q).all()]
        errs = [float(np.linalg.norm(task_error(tool_transform(robot, p), T_target, rows))) for p in poses]
        k = int(np.argmin(errs))
        return IKResult(False, poses[k], [], 0, errs[k], reason, [], "analytic", task, beyond_limits=reaching > 0)
    sols = list(S)
    n = len(sols)
    reason = f"{n} solution{'s' if n > 1 else ''} ({form.description})"
    return IKResult(True, sols[0], sols, 0, float(errors[0]), reason, [], "analytic", task)


def has_closed_form(robot: Robot, task: str | None = None) -> bool:
    """True when ``inverse_closed_form`` solves this robot for ``task`` (default: its default task)."""
    form = closed.recognise(robot)
    return form is not None and form.task == (task or default_task(robot))


# --- numeric --------------------------------------------------------------------------------

def numeric_ik(robot: Robot, T_target: np.ndarray, method: str, q0: np.ndarray, task: str,
               tolerance: float, max_iterations: int, restarts: int, seed: int = 0) -> IKResult:
    """Iterate ``method`` from q0, then from random starts within the limits, until ‖e‖ ≤ tolerance
    (the iterations run compiled: ``kernels.iterate``)."""
    ch = kernels.chain(robot)
    rows = _TASK_ROWS[task]
    code = kernels.METHOD_CODES[method]
    T_d = np.ascontiguousarray(T_target)
    history = np.empty(min(max_iterations, MAX_ITERATIONS))
    done: list[np.ndarray] = []                        # history of each attempt
    rng = None                                         # the random starts, made at the first restart
    best_q, best_err = q0, math.inf
    total = 0
    for attempt in range(restarts + 1):
        if attempt == 0:
            start = q0.copy()
            kernels.project_limits(start, ch.lo, ch.hi, ch.wraps)
        else:
            rng = rng or np.random.default_rng(seed)
            start = rng.uniform(robot.q_lower, robot.q_upper)
        budget = min(max_iterations, MAX_ITERATIONS - total)
        settings = kernels.Iteration(code, float(tolerance), int(budget), LM_GAIN, LM_DAMPING, MAX_STEP, RANK_TOL)
        q, err, steps, status = kernels.iterate(ch, T_d, rows, start, settings, history)
        total += steps
        done.append(history[:steps].copy())
        if err < best_err:
            best_q, best_err = q, err
        if status == kernels.CONVERGED:
            return IKResult(True, q, [q.copy()], total, err,
                            f"converged in {total} iterations" + (f" after {attempt} restarts" if attempt else ""),
                            np.concatenate(done).tolist(), method, task)
        if total >= MAX_ITERATIONS:
            break
    reason = (f"not converged after {total} iterations and {restarts} restarts: the target seems out of reach "
              f"(best task error {best_err:.3g})")
    return IKResult(False, best_q, [], total, best_err, reason, np.concatenate(done).tolist(), method, task)


# --- entry point ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class IKTarget:
    """A checked world → tool frame T (4, 4) (rotation in SO(3), ‖p‖ ≤ ``MAX_TARGET_DISTANCE``); build it
    with :func:`target_from_matrix` or :func:`target_from_pose`, so that :func:`solve_ik` need not check it."""

    T: np.ndarray


def _check_position(p: np.ndarray, field: str) -> np.ndarray:
    distance = math.hypot(*p)                        # no overflow, unlike p·p
    if distance > MAX_TARGET_DISTANCE:
        raise ModelInputError(field, f"the target position is {distance:.3g} m from the world origin; "
                              f"at most {MAX_TARGET_DISTANCE:.0e} m is accepted")
    return p


_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def target_from_matrix(T_target, field: str = "target.T") -> IKTarget:
    """The target frame from a homogeneous matrix T (4, 4), checked; errors name ``field``."""
    reason = "T is a 4×4 matrix of finite numbers"
    try:
        T = np.array(T_target, dtype=float)
    except (TypeError, ValueError):
        raise ModelInputError(field, reason) from None
    if T.shape != (4, 4) or not all(map(math.isfinite, T.ravel().tolist())):
        raise ModelInputError(field, reason)
    if T[3].tolist() != [0.0, 0.0, 0.0, 1.0] and np.abs(T[3] - _LAST_ROW).max() > 1e-9:
        raise ModelInputError(field, "the last row of a homogeneous matrix is [0, 0, 0, 1]")
    check_rotation(T[:3, :3], field)
    _check_position(T[:3, 3], field)
    return IKTarget(T)


def target_from_pose(position, representation: str | None = None, value=None, field: str = "target") -> IKTarget:
    """The target frame from a tool position p (3,) (world, m) and an orientation given by its
    ``representation`` and ``value`` (identity when ``representation`` is None), checked; errors name
    ``field.position`` and ``field.orientation.representation`` / ``field.orientation.value``."""
    try:
        p = np.array(position, dtype=float)
    except (TypeError, ValueError):
        p = np.empty(0)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ModelInputError(f"{field}.position", "a position is 3 finite numbers (m)")
    _check_position(p, f"{field}.position")
    if representation is None:
        return IKTarget(homogeneous(np.eye(3), p))
    try:
        R = to_matrix(representation, value)        # checks the value: R is a rotation
    except ModelInputError as exc:
        raise ModelInputError(f"{field}.orientation.{exc.field}", exc.reason) from None
    return IKTarget(homogeneous(R, p))


def _finite_answer(result: IKResult) -> IKResult:
    """``result`` when every number in it is finite (an answer never carries NaN or ±inf)."""
    finite = (math.isfinite(result.error) and all(map(math.isfinite, result.history))
              and np.isfinite(np.concatenate([result.q, *result.solutions])).all())
    if not finite:
        raise ModelInputError("target", "the task error of this target is not a finite number "
                              "(the target or the robot's dimensions are too large)")
    return result


def resolve_method(robot: Robot, method: str | None, task: str) -> str:
    """``method``, checked; when None, "analytic" where the robot has a closed form for ``task``, else
    ``DEFAULT_NUMERIC``."""
    if method is None:
        return "analytic" if has_closed_form(robot, task) else DEFAULT_NUMERIC
    if method not in METHODS:
        raise ModelInputError("method", f"unknown method {method!r}; known: " + ", ".join(METHODS))
    return method


def _count(value, field: str, low: int, high: int) -> int:
    """``value`` as a whole number in low..high, else ModelInputError(field)."""
    try:
        count = int(value)
        whole = count == value
    except (TypeError, ValueError, OverflowError):
        whole = False
    if not whole or not low <= count <= high:
        raise ModelInputError(field, f"{field} is a whole number in {low}..{high}")
    return count


def solve_ik(robot: Robot, target: IKTarget | np.ndarray, method: str | None = None, q0=None,
             tolerance: float = 1e-9, max_iterations: int | None = None, restarts: int = 40,
             task: str | None = None, seed: int = 0) -> IKResult:
    """The MGI of ``robot`` for the world → tool frame ``target``: see the module docstring.

    Examples:
        The planar 2R arm (l_1 = 0.4 m, l_2 = 0.3 m, ``robots/planar_2r.yaml``) and the tool point (x, y) = (0.5, 0):
        cos q_2 = (x² + y² − l_1² − l_2²) / (2·l_1·l_2) = 0, so q_2 = ±π/2, and
        q_1 = atan2(y, x) − atan2(l_2·sin q_2, l_1 + l_2·cos q_2) = ∓atan(3/4) (a 3-4-5 triangle): two solutions.

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> result = solve_ik(robot, target_from_pose([0.5, 0.0, 0.0]))
        >>> result.method, result.task, result.converged
        ('analytic', 'planar', True)
        >>> [np.round(q, 4) + 0.0 for q in result.solutions]
        [array([-0.6435,  1.5708]), array([ 0.6435, -1.5708])]
    """
    T = target.T if isinstance(target, IKTarget) else target_from_matrix(target).T
    task = task or default_task(robot)
    task_rows(task)
    q0 = robot.q_home() if q0 is None else check_configuration(robot, q0, "q0")
    method = resolve_method(robot, method, task)
    require_positive(tolerance, "tolerance", "the tolerance")
    restarts = _count(restarts, "restarts", 0, MAX_RESTARTS)
    if method == "analytic":
        result = analytic_ik(robot, T, q0, task)
        if result is None:
            e = float(np.linalg.norm(task_error(tool_transform(robot, q0), T, TASKS[task])))
            result = IKResult(False, q0, [], 0, e, f"no closed-form MGI for {robot.structure} and task {task!r}: "
                              "use a numeric method (newton, gradient, pinv, dls)", [], "analytic", task)
        return _finite_answer(result)
    iterations = DEFAULT_ITERATIONS[method] if max_iterations is None else \
        _count(max_iterations, "max_iterations", 1, MAX_ITERATIONS)
    return _finite_answer(numeric_ik(robot, T, method, q0, task, tolerance, iterations, restarts, seed))
