"""Inverse geometric model (MGI, chapters 4 and 6 §4c): closed form (all solutions) and numeric.

    solve_ik(robot, target, method=None, q0=None, tolerance=1e-9, max_iterations=None,
             restarts=40, task=None, seed=0) -> IKResult

``target`` is the wanted world → tool frame R_{n+1}: a 4×4 T, checked by ``target_from_matrix``, or an
``IKTarget`` already checked by ``target_from_matrix`` / ``target_from_pose`` (position ‖p‖ ≤
``MAX_TARGET_DISTANCE``, orientation in any representation of ``spatial.REPRESENTATIONS``).
``task`` (names of ``differential.TASKS``: "full", "position_yaw", "position", "planar_pose", "planar")
says which coordinates must match. Without a ``task`` the target itself says what is asked (``IKTarget.rows``):
a full frame asks the full pose, a position without orientation asks the position. A full pose is then
solved as the "full" task whenever it is reachable: on a robot whose J has rank < 6 (``default_task`` is not
"full") least squares on all six rows still converge when the target lies on the reachable set, so a
numeric method tries "full" first (half of the iteration bound) and falls back to the robot's
``default_task`` only when that fails; a closed form solves its own task. Whatever the task, the answer names
its ``rows`` (``differential.ROW_NAMES``: v_x … ω_z), the target's rows it ``left_out`` and the ``residual`` on
them; ``converged`` means the asked target is reached (without a named task: left-out rows included). ``method``:

* "analytic": closed form of ``inverse_closed_form`` (recognised from the DHM table) → every solution of
  the closed form, each checked by the forward model and marked within or outside the joint limits
  (``all_solutions``, ``within_limits``); ``solutions`` are those within, ``q`` the one closest to ``q0``.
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
import operator
from dataclasses import dataclass, field

import numpy as np

from server.models import engine
from server.models.arm import inverse_closed_form as closed
from server.models.arm.differential import RANK_TOL, TASKS, default_task, row_names, task_rows, tool_jacobian
from server.models.arm.geometric import check_configuration, forward, tool_transform
from server.models.core.errors import ModelInputError, require_positive
from server.models.core.limits import MAX_ITERATIONS, MAX_MAGNITUDE, MAX_RESTARTS
from server.models.core.spatial import ORTHONORMAL_TOL, check_rotation_entries, homogeneous, to_matrix
from server.models.engine import checked, closed_form, kernels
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
#: joint may move max(MAX_STEP, ‖e‖) m, see ``kernels.attempt``).
MAX_STEP = 1.0
#: Task error accepted for a closed-form solution checked by the forward model.
ANALYTIC_CHECK_TOL = 1e-7
#: Largest distance of a target position from the world origin (m): far beyond any manipulator's reach,
#: and small enough that ‖e‖² and the closed-form products of coordinates stay finite.
MAX_TARGET_DISTANCE = MAX_MAGNITUDE


@dataclass
class IKResult:
    """Answer of the MGI. ``q`` (n,) best configuration; ``solutions`` every solution found within the joint
    limits (analytic: all of them; numeric: the converged one, or none); ``iterations`` done; ``error`` ‖e‖
    of ``q`` on the task rows (m and rad mixed); ``reason`` a sentence; ``history`` ‖e‖ at each numeric
    iteration, before its step; ``beyond_limits`` True when the closed form reaches the target only outside
    the joint limits; ``method`` and ``task`` those used; ``rows`` the names of the task's rows (v_x … ω_z);
    ``left_out`` the rows the target asks that the task does not hold and ``residual`` (same order) the
    error [p_d − p; θu] on them at ``q``; ``all_solutions`` every solution (analytic: of the closed form,
    within the limits first, then those outside; numeric: ``solutions``) and ``within_limits`` one flag each."""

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
    rows: tuple[str, ...] = ()
    left_out: tuple[str, ...] = ()
    residual: list[float] = field(default_factory=list)
    all_solutions: list[np.ndarray] = field(default_factory=list)
    within_limits: list[bool] = field(default_factory=list)


# --- task error -----------------------------------------------------------------------------

def pose_error(T: np.ndarray, T_target: np.ndarray) -> np.ndarray:
    """e = [p_d − p; θ·u] (6,), θ·u = log(R_d·Rᵀ) the rotation vector of the remaining rotation, world axes
    (θ ∈ [0, π]; the one the compiled iterations use)."""
    return engine.pose_error(T, T_target)


def task_error(T: np.ndarray, T_target: np.ndarray, rows: tuple[int, ...]) -> np.ndarray:
    """The task rows of ``pose_error``."""
    return pose_error(T, T_target)[list(rows)]


#: The rows of each task as index arrays, for the kernels, and by their names (``differential.ROW_NAMES``).
_TASK_ROWS = {task: np.array(rows) for task, rows in TASKS.items()}
_TASK_ROW_NAMES = {task: row_names(rows) for task, rows in TASKS.items()}


# --- closed form --------------------------------------------------------------------------------

def _plural(k: int, what: str = "solution") -> str:
    return f"{k} {what}{'s' if k != 1 else ''}"


def analytic_ik(robot: Robot, T_target: np.ndarray, q0: np.ndarray, task: str) -> IKResult | None:
    """All closed-form solutions, each checked by the forward model: ``solutions`` those within the joint
    limits, ``all_solutions`` those and then the ones outside, ``within_limits`` which is which; None when
    the robot has no closed form for ``task``. A spherical-wrist arm is solved, checked and ordered in one
    compiled call (``closed_form.wrist_solutions``); the other families' candidates come from Python and are
    checked in one compiled call (``closed_form.select_solutions``)."""
    form = closed.recognise(robot)
    if form is None or form.task != task:
        return None
    rows = _TASK_ROWS[task]
    if form.family == "wrist":
        K, ends, table, inverses = _wrist_inputs(robot)
        A, k, error, reaching, finite = closed_form.wrist_solutions(K, ends, table, inverses, T_target, q0, rows,
                                                             ANALYTIC_CHECK_TOL)
    else:
        K, ends = _kernel_chain(robot)
        A, k, error, reaching, finite = closed_form.select_solutions(K, ends, _candidates(robot, form, T_target, q0),
                                                              T_target, rows, q0, ANALYTIC_CHECK_TOL)
    if not finite:                                   # the guard of _finite_answer, on A in the compiled pass
        raise ModelInputError("target", _NOT_FINITE)
    if k:
        return _solved(form, A, k, error, task)
    every = list(A)                                  # every solution is outside the limits
    reason = (f"out of reach: every solution is beyond the joint limits ({_plural(len(every))} outside "
              f"the joint limits, {form.description})" if reaching
              else "out of reach: the target is outside the workspace")
    # the best pose within the limits: q0, or a candidate clipped into the limits
    Q = _candidates(robot, form, T_target, q0)
    poses = [q0] + [np.clip(q, robot.q_lower, robot.q_upper) for q in Q if np.isfinite(q).all()]
    errs = [float(np.linalg.norm(task_error(tool_transform(robot, p), T_target, TASKS[task]))) for p in poses]
    best = int(np.argmin(errs))
    return IKResult(False, poses[best], [], 0, errs[best], reason, [], "analytic", task,
                    beyond_limits=reaching > 0, all_solutions=every, within_limits=[False] * len(every))


def _solved(form: closed.ClosedForm, A: np.ndarray, k: int, error: float, task: str) -> IKResult:
    """The answer of a closed form that reaches the target within the limits: A (m, n) its solutions, the k ≥ 1
    within the limits first, then those outside; ``error`` the task error of A[0]."""
    every = list(A)
    m = len(every)
    return IKResult(True, every[0], every[:k], 0, error,
                    f"{_plural(k)} within the joint limits, {m - k} outside ({form.description})", [], "analytic",
                    task, all_solutions=every, within_limits=[True] * k + [False] * (m - k))


def _wrist_solve(robot: Robot, T: np.ndarray, q0) -> IKResult | None:
    """:func:`analytic_ik`'s answer for a spherical-wrist arm whose own task is the full pose, given a C-ordered
    float64 T (4, 4) and q0 (n,), in two compiled calls: the checks of T and q0 (``checked``), then the solve
    (``closed_form.wrist_solutions``). None for anything else (another robot, other arrays, a T or q0 refused,
    no solution within the limits): the usual path then answers, and names a fault. A drag of the lab's
    gizmo on such an arm takes this path."""
    form = closed.recognise(robot)
    if (form is None or form.family != "wrist" or form.task != "full" or T.shape != (4, 4)
            or (robot.kept("default_task") or default_task(robot)) != "full"):
        return None
    try:                                             # TypeError: not the compiled signatures' arrays
        if (checked.homogeneous_fault(T, ORTHONORMAL_TOL, MAX_TARGET_DISTANCE)
                or not checked.within(q0, robot.dof, MAX_MAGNITUDE)):
            return None
    except TypeError:
        return None
    K, ends, table, inverses = _wrist_inputs(robot)
    A, k, error, _, finite = closed_form.wrist_solutions(K, ends, table, inverses, T, q0, _TASK_ROWS["full"],
                                                         ANALYTIC_CHECK_TOL)
    return _solved(form, A, k, error, "full") if k and finite else None


def _candidates(robot: Robot, form: closed.ClosedForm, T_target: np.ndarray, q0: np.ndarray) -> np.ndarray:
    """The closed form's candidates (k, n), unchecked."""
    return np.array(closed.candidates(robot, form, T_target, q0), dtype=float).reshape(-1, robot.dof)


def _wrist_inputs(robot: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The arrays of ``closed_form.wrist_solutions`` that depend on the robot alone (kept on it): the packed chain
    (``_kernel_chain``) and the wrist constants (``inverse_closed_form.wrist_constants``)."""
    found = robot.kept("wrist_inputs")
    return found if found is not None else robot.memo(
        "wrist_inputs", lambda: (*_kernel_chain(robot), *closed.wrist_constants(robot)))


def has_closed_form(robot: Robot, task: str | None = None) -> bool:
    """True when ``inverse_closed_form`` solves this robot for ``task`` (default: its default task)."""
    form = closed.recognise(robot)
    return form is not None and form.task == (task or default_task(robot))


# --- numeric --------------------------------------------------------------------------------

def _kernel_chain(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """``kernels.chain(robot)`` packed in the two arrays of ``kernels.attempt`` (``kernels.pack``), kept on the
    robot: each array argument costs numba's call ~0.1 µs to unbox (two arrays for six save an attempt ~0.6 µs)."""
    packed = robot.kept("kernel_pack")
    return packed if packed is not None else robot.memo("kernel_pack", lambda: kernels.pack(*kernels.chain(robot)))


def numeric_ik(robot: Robot, T_target: np.ndarray, method: str, q0: np.ndarray, task: str,
               tolerance: float, max_iterations: int, restarts: int, seed: int = 0,
               bound: int = MAX_ITERATIONS) -> IKResult:
    """Iterate ``method`` from q0, then from random starts within the limits, until ‖e‖ ≤ tolerance
    (the iterations run compiled: ``kernels.attempt``); ``bound`` iterations in all (at most MAX_ITERATIONS)."""
    K, ends = _kernel_chain(robot)
    rows = _TASK_ROWS[task]
    code = kernels.METHOD_CODES[method]
    T_d = np.ascontiguousarray(T_target)
    bound = min(bound, MAX_ITERATIONS)
    history = np.empty(min(max_iterations, bound))
    done: list[float] = []                             # ‖e‖ of every iteration of every attempt
    rng = None                                         # the random starts, made at the first restart
    best_q, best_err = q0, math.inf
    total = 0
    for attempt in range(restarts + 1):
        if attempt == 0:
            q = q0.copy()                              # kernels.attempt brings it within the limits
        else:
            if rng is None:
                rng = np.random.default_rng(seed)
                lo, span = K[:, 6], K[:, 7] - K[:, 6]  # the limits (kernels.pack); q_min < q_max, both finite
            q = lo + span * rng.random(lo.size)        # rng.uniform(lo, hi) bit for bit, less its ~10 µs of checks
        budget = min(max_iterations, bound - total)
        # kernels.Iteration's fields, as a plain tuple (numba types a NamedTuple on a slow path: ~2 µs a call)
        settings = (code, float(tolerance), int(budget), LM_GAIN, LM_DAMPING, MAX_STEP, RANK_TOL)
        err, steps, status = kernels.attempt(K, ends, T_d, rows, q, settings, history)   # q in place
        total += steps
        done += history[:steps].tolist()
        if err < best_err:
            best_q, best_err = q, err
        if status == kernels.CONVERGED:                # q is this solve's own array (as analytic_ik's sols[0])
            return IKResult(True, q, [q], total, err,
                            f"converged in {total} iterations" + (f" after {attempt} restarts" if attempt else ""),
                            done, method, task, all_solutions=[q], within_limits=[True])
        if total >= bound:
            break
    reason = (f"not converged after {total} iterations and {attempt} restarts: the target seems out of reach "
              f"(best task error {best_err:.3g})")
    return IKResult(False, best_q, [], total, best_err, reason, done, method, task)


# --- entry point ----------------------------------------------------------------------------------

#: The rows of [v; ω] a target asks: a full frame, or a position alone.
FULL_POSE = TASKS["full"]
POSITION = TASKS["position"]


@dataclass(frozen=True)
class IKTarget:
    """A checked world → tool frame T (4, 4) (rotation in SO(3), ‖p‖ ≤ ``MAX_TARGET_DISTANCE``); build it
    with :func:`target_from_matrix` or :func:`target_from_pose`, so that :func:`solve_ik` need not check it.
    ``rows`` the rows of [v; ω] it asks: all six for a frame, those of the position when no orientation
    was given (T then holds the identity rotation, which the robot's own task may still match)."""

    T: np.ndarray
    rows: tuple[int, ...] = FULL_POSE


def _check_distance(distance: float, field: str) -> None:
    if distance > MAX_TARGET_DISTANCE:
        raise ModelInputError(field, f"the target position is {distance:.3g} m from the world origin; "
                              f"at most {MAX_TARGET_DISTANCE:.0e} m is accepted")


def _check_position(p: np.ndarray, field: str) -> np.ndarray:
    _check_distance(math.hypot(*p), field)           # no overflow, unlike p·p
    return p


def target_from_matrix(T_target, field: str = "target.T") -> IKTarget:
    """The target frame from a homogeneous matrix T (4, 4), checked; errors name ``field``.

    T is judged in one compiled pass (``checked.homogeneous_fault``); only a T refused there is looked at closer
    by :func:`_check_homogeneous`, which says what is wrong."""
    return IKTarget(_checked_matrix(T_target, field))


def _checked_matrix(T_target, field: str) -> np.ndarray:
    """The check of :func:`target_from_matrix`: T as a new C-ordered float array (4, 4), else ModelInputError."""
    try:
        T = np.array(T_target, dtype=float, order="C")
    except (TypeError, ValueError):
        raise ModelInputError(field, _NOT_A_MATRIX) from None
    if T.shape != (4, 4):
        raise ModelInputError(field, _NOT_A_MATRIX)
    if checked.homogeneous_fault(T, ORTHONORMAL_TOL, MAX_TARGET_DISTANCE):
        _check_homogeneous(T, field)
    return T


_NOT_A_MATRIX = "T is a 4×4 matrix of finite numbers"


def _check_homogeneous(T: np.ndarray, field: str) -> None:
    """Raise ModelInputError naming the first fault of T (4, 4): a non-finite entry, the last row, the rotation,
    the distance of the origin (the order of ``checked.homogeneous_fault``)."""
    v = T.ravel().tolist()                           # the 16 entries as Python floats: each check reads them
    if not all(map(math.isfinite, v)):
        raise ModelInputError(field, _NOT_A_MATRIX)
    if v[12:] != [0.0, 0.0, 0.0, 1.0] and max(abs(v[12]), abs(v[13]), abs(v[14]), abs(v[15] - 1.0)) > 1e-9:
        raise ModelInputError(field, "the last row of a homogeneous matrix is [0, 0, 0, 1]")
    check_rotation_entries(v[0:3] + v[4:7] + v[8:11], field, finite=True)
    _check_distance(math.hypot(v[3], v[7], v[11]), field)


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
        return IKTarget(homogeneous(np.eye(3), p), POSITION)
    try:
        R = to_matrix(representation, value)        # checks the value: R is a rotation
    except ModelInputError as exc:
        raise ModelInputError(f"{field}.orientation.{exc.field}", exc.reason) from None
    return IKTarget(homogeneous(R, p))


_NOT_FINITE = ("the task error of this target is not a finite number "
               "(the target or the robot's dimensions are too large)")


def _finite_answer(result: IKResult, solutions_checked: bool = False) -> IKResult:
    """``result`` when every number in it is finite (an answer never carries NaN or ±inf). ``solutions_checked``:
    the arrays of ``solutions`` and ``all_solutions`` were judged where they were made (``analytic_ik``: in the
    closed form's compiled pass), so only the other numbers are read here."""
    values = [result.error, *result.history, *result.residual, *result.q.tolist()]
    if not solutions_checked:
        sols, every = result.solutions, result.all_solutions
        # the solutions are most often the first of all_solutions, the same arrays: then each is read once
        arrays = every if len(sols) <= len(every) and all(map(operator.is_, sols, every)) else (*sols, *every)
        for q in arrays:
            if q is not result.q:                     # read above (a numeric solve keeps q as its solution)
                values += q.tolist()
    if not all(map(math.isfinite, values)):           # on Python floats: no numpy call per array
        raise ModelInputError("target", _NOT_FINITE)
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
    if not (type(tolerance) is float and 0.0 < tolerance < math.inf):   # the usual case in one comparison
        require_positive(tolerance, "tolerance", "the tolerance")
    if not (type(restarts) is int and 0 <= restarts <= MAX_RESTARTS):
        restarts = _count(restarts, "restarts", 0, MAX_RESTARTS)
    if method in (None, "analytic") and task is None and max_iterations is None and type(target) is np.ndarray:
        solved = _wrist_solve(robot, target, robot.q_home() if q0 is None else q0)
        if solved is not None:    # its numbers, A's rows and an error ≤ tolerance, were judged finite where made
            return _account(robot, solved, target, FULL_POSE, True, ANALYTIC_CHECK_TOL)
    if isinstance(target, IKTarget):
        T, target_rows = target.T, target.rows
    else:                                            # a frame, checked (an IKTarget of it would cost ~0.4 µs)
        T, target_rows = _checked_matrix(target, "target.T"), FULL_POSE
    named = task
    if task is not None:
        task_rows(task)
    q0 = robot.q_home() if q0 is None else check_configuration(robot, q0, "q0")
    own = robot.kept("default_task") or default_task(robot)
    if task is None:
        task = "full" if target_rows == FULL_POSE else own
    if method is not None:
        resolve_method(robot, method, task)          # checks the name
    iterations = None if max_iterations is None else _count(max_iterations, "max_iterations", 1, MAX_ITERATIONS)
    if task == "full" and own != "full" and (method or resolve_method(robot, None, own)) != "analytic":
        # J has rank < 6: least squares on all six rows reach a full pose on the reachable set; else fall back
        numeric = method or DEFAULT_NUMERIC
        # J⁻¹ does not exist on such an arm (solving with a numerically singular J throws the steps away): Newton
        # on all six rows is the Gauss–Newton step J⁺·e
        full_method = "pinv" if numeric == "newton" else numeric
        first = _solve(robot, T, full_method, q0, "full", tolerance, iterations, restarts, seed, MAX_ITERATIONS // 2)
        if full_method != numeric:
            first.reason += " (Newton's J⁻¹ does not exist: J has rank < 6, J⁺ used)"
        if first.converged:
            return _finite_answer(_account(robot, first, T, target_rows, True, tolerance))
        second = _solve(robot, T, numeric, q0, own, tolerance, iterations, restarts, seed,
                        MAX_ITERATIONS - first.iterations)
        second.iterations += first.iterations
        second.history = first.history + second.history
        second.reason = (f"the full pose was not reached by least squares on all six rows ({first.reason}); "
                         f"task {own!r}: {second.reason}")
        return _finite_answer(_account(robot, second, T, target_rows, True, tolerance))
    full_by_closed_form = task == "full" and own != "full"
    if full_by_closed_form:
        task = own                                   # a closed form solves its own task; the rest is checked
    result = _solve(robot, T, method or resolve_method(robot, None, task), q0, task, tolerance, iterations,
                    restarts, seed, MAX_ITERATIONS)          # a named method was checked above
    if full_by_closed_form:
        result = _reaching_full_pose(robot, result, T)
    analytic = result.method == "analytic"             # its solutions were judged finite by analytic_ik
    return _finite_answer(_account(robot, result, T, target_rows, named is None,
                                   ANALYTIC_CHECK_TOL if analytic else tolerance), analytic)


def _solve(robot: Robot, T: np.ndarray, method: str, q0: np.ndarray, task: str, tolerance: float,
           max_iterations: int | None, restarts: int, seed: int, bound: int) -> IKResult:
    """One solve of ``task`` by ``method`` (checked names), numeric ones within ``bound`` iterations."""
    if method == "analytic":
        result = analytic_ik(robot, T, q0, task)
        if result is None:
            e = float(np.linalg.norm(task_error(tool_transform(robot, q0), T, TASKS[task])))
            result = IKResult(False, q0, [], 0, e, f"no closed-form MGI for {robot.structure} and task {task!r}: "
                              "use a numeric method (newton, gradient, pinv, dls)", [], "analytic", task)
        return result
    iterations = DEFAULT_ITERATIONS[method] if max_iterations is None else max_iterations
    return numeric_ik(robot, T, method, q0, task, tolerance, iterations, restarts, seed, bound)


def _reaching_full_pose(robot: Robot, result: IKResult, T: np.ndarray) -> IKResult:
    """The closed-form solutions of a smaller task that also reach the full pose T (e.g. one of the two
    elbows of a planar 2R gives the asked orientation): when some within the limits do, the others are not
    solutions of the asked target and are dropped; when none does, ``result`` is kept (and found short)."""
    left = [r for r in FULL_POSE if r not in TASKS[result.task]]
    reach = [bool(np.linalg.norm(pose_error(tool_transform(robot, q), T)[left]) <= ANALYTIC_CHECK_TOL)
             for q in result.all_solutions]
    if not any(ok and inside for ok, inside in zip(reach, result.within_limits)):
        return result
    result.all_solutions = [q for q, ok in zip(result.all_solutions, reach) if ok]
    result.within_limits = [inside for inside, ok in zip(result.within_limits, reach) if ok]
    result.solutions = [q for q, inside in zip(result.all_solutions, result.within_limits) if inside]
    result.q = result.solutions[0]
    dropped = len(reach) - len(result.all_solutions)
    if dropped:
        result.reason += f"; {dropped} more of the task {result.task!r} miss the asked orientation"
    return result


def _account(robot: Robot, result: IKResult, T: np.ndarray, target_rows: tuple[int, ...], asked: bool,
             tolerance: float) -> IKResult:
    """Names the task's rows, the rows of the target it left out and the residual on them at ``result.q``;
    when the target is what was ``asked`` (no task named), a solve that met its task but misses the left-out
    rows by more than ``tolerance`` has not reached it."""
    rows = TASKS[result.task]
    result.rows = _TASK_ROW_NAMES[result.task]
    left = () if target_rows == rows else tuple(r for r in target_rows if r not in rows)
    result.left_out = row_names(left) if left else ()
    result.residual = pose_error(tool_transform(robot, result.q), T)[list(left)].tolist() if left else []
    if left and asked and result.converged:
        miss = math.hypot(*result.residual)
        if not miss <= tolerance:
            result.converged = False
            rank = int(np.linalg.matrix_rank(tool_jacobian(robot, forward(robot, result.q)), tol=1e-6))
            result.reason = (f"the asked target is not reached: rows {', '.join(result.left_out)} are left out "
                             f"(J has rank {rank} < 6: this robot cannot take a full-pose task here) and miss "
                             f"by {miss:.3g}; the task {result.task!r} ({', '.join(result.rows)}) is met: "
                             f"{result.reason}")
    return result
