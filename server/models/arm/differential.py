"""Direct and inverse differential models (chapters 5–7): Jacobians, singularities, manipulability,
ellipsoids, statics, the inverse differential model (MDI) and redundancy.

Frames and units: "world" is R_0 placed by ``robot.base``; a Jacobian stacks linear over angular rows,
``J = [J_P; J_O]`` (m/rad or m/m over rad/rad or rad/m), so that ``[v; ω] = J(q)·q̇`` with v the velocity
of the chosen point and ω the angular velocity of its body, both in the world frame unless projected.

Column j of the geometric Jacobian of a point P fixed to body k (j ≤ k, course ch. 5 §3):
    revolute  (σ_j = 0): [z_j × (P − O_j); z_j]        prismatic (σ_j = 1): [z_j; 0]
with z_j, O_j the axis and origin of R_j in the world frame; columns j > k are zero.

Analytic Jacobian (ch. 5 §4): ẋ = [ẋ_p; ẋ_o] = [[I, D], [0, C]]·J_n·q̇, with J_n the Jacobian of O_n,
D = −skew(R_{0,n}·O_nO_{n+1}) (the tool offset) and C the map ω → ẋ_o of the orientation
representation; C does not exist at a representation singularity, which is then reported.

Tasks select rows of [v; ω] (see ``TASKS``): "full" (6), "position" (3), "planar" (x, y),
"planar_pose" (x, y, ω_z), "position_yaw" (x, y, z, ω_z: SCARA-like). Answers name the rows as the course
writes them, ``ROW_NAMES`` = v_x, v_y, v_z, ω_x, ω_y, ω_z (Greek ω, UTF-8, as in the notes).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from server.models.arm.geometric import ForwardModel, check_configuration, forward
from server.models.core.errors import ModelInputError, require_positive
from server.models.core.limits import MAX_MAGNITUDE
from server.models.core.spatial import REPRESENTATIONS, Orientation, matrix_to, rot_x, rot_y, rot_z, skew
from server.models.engine import checked_jacobian, jacobian_from_frames, tool_pose_and_jacobian
from server.models.engine import pseudo_inverse as _pseudo_inverse
from server.models.robot import Robot

#: Task name → rows of [v_x, v_y, v_z, ω_x, ω_y, ω_z] it keeps.
TASKS: dict[str, tuple[int, ...]] = {
    "full": (0, 1, 2, 3, 4, 5),
    "position_yaw": (0, 1, 2, 5),
    "position": (0, 1, 2),
    "planar_pose": (0, 1, 5),
    "planar": (0, 1),
}
#: The names of the rows of [v; ω], as the course writes them (answers list a task's rows by these names).
ROW_NAMES = ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z")
#: A singular value below RANK_TOL·max(1, σ_1) counts as zero (numerical rank).
RANK_TOL = 1e-8
#: Radius reported for a force-ellipsoid axis along which J has no rank (the structure bears any force).
FORCE_RADIUS_CAP = 1e9
_FLOAT64 = np.dtype(np.float64)
#: Finite-difference step of the manipulability gradient, rad or m.
GRADIENT_STEP = 1e-6


# --- geometric Jacobian ---------------------------------------------------------------------

def point_jacobian(robot: Robot, q, body: int, point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Geometric Jacobian (6, n), world frame, of a point fixed to body ``body`` (1..n, the body carrying
    R_body), the point given in R_body coordinates (m). Columns j > body are zero."""
    q = check_configuration(robot, q)
    if not 1 <= int(body) <= robot.dof:
        raise ModelInputError("body", f"body must be in 1..{robot.dof}, got {body}")
    p = np.asarray(point, dtype=float).reshape(3)
    fm = forward(robot, q)
    frame = fm.frames[int(body) - 1]
    return jacobian_from_frames(robot.sigma, fm.frames, frame[:3, :3] @ p + frame[:3, 3], int(body))


def frame_rotation(robot: Robot, fm: ForwardModel, frame: int | str | None) -> np.ndarray | None:
    """World → R_b rotation R_{world,b} for ``frame`` = None/"world", 0 (R_0), 1..n (R_i), n+1 or "tool"."""
    if frame is None or frame == "world":
        return None
    if frame == "tool" or frame == robot.dof + 1:
        return fm.T[:3, :3]
    if isinstance(frame, (int, np.integer)) and 0 <= frame <= robot.dof:
        return robot.base[:3, :3] if frame == 0 else fm.frames[frame - 1][:3, :3]
    raise ModelInputError("frame", f"frame must be 'world', 'tool' or an index 0..{robot.dof + 1}, got {frame!r}")


def project(J: np.ndarray, R_wb: np.ndarray | None) -> np.ndarray:
    """J_b = diag(R_{b,w}, R_{b,w})·J: the same velocities expressed in the axes of R_b (ch. 5 §3.2)."""
    if R_wb is None:
        return J
    out = np.empty_like(J)
    out[:3] = R_wb.T @ J[:3]
    out[3:] = R_wb.T @ J[3:]
    return out


def tool_jacobian(robot: Robot, fm: ForwardModel) -> np.ndarray:
    """World-frame Jacobian (6, n) of the tool point O_{n+1} from an already computed forward model."""
    return jacobian_from_frames(robot.sigma, fm.frames, fm.T[:3, 3], robot.dof)


def geometric_jacobian(robot: Robot, q, frame: int | str | None = None) -> np.ndarray:
    """Geometric Jacobian (6, n) of the tool point O_{n+1} and the tool body: world axes, or R_b's axes
    when ``frame`` names R_b (0..n, n+1/"tool") (``engine.tool_pose_and_jacobian``).

    Examples:
        The planar 2R arm of chapter 5 (l_1 = 0.4 m, l_2 = 0.3 m): the revolute columns [z_i × (O_3 − O_i); z_i]
        give J_P = [[−l_1·s1 − l_2·s12, −l_2·s12], [l_1·c1 + l_2·c12, l_2·c12]] and ω = (q̇_1 + q̇_2)·z_0;
        at q = (0, π/2):

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> np.round(geometric_jacobian(robot, [0.0, np.pi / 2]), 4) + 0.0
        array([[-0.3, -0.3],
               [ 0.4,  0. ],
               [ 0. ,  0. ],
               [ 0. ,  0. ],
               [ 0. ,  0. ],
               [ 1. ,  1. ]])
    """
    world = frame is None or frame == "world"
    if world and type(q) is np.ndarray and q.dtype is _FLOAT64:
        J = checked_jacobian(robot, q, MAX_MAGNITUDE)  # q checked in the compiled pass
        if J is not None:
            return J
    q = check_configuration(robot, q)                 # names what is wrong, or converts a list
    T, J = tool_pose_and_jacobian(robot, q)
    if world:
        return J
    if frame == "tool" or frame == robot.dof + 1:
        return project(J, T[:3, :3])
    return project(J, frame_rotation(robot, forward(robot, q), frame))


# --- analytic Jacobian ----------------------------------------------------------------------

@dataclass(frozen=True)
class AnalyticJacobian:
    """J_a (3 + k, n) for a representation with k values; ``singular`` flags a representation singularity
    (then the orientation rows are a least-squares C, still finite)."""

    J: np.ndarray
    representation: str
    orientation: Orientation
    singular: bool
    note: str = ""


def _euler_map(representation: str, angles: np.ndarray) -> np.ndarray:
    """E (3, 3) with ω = E·ẋ_o for the angle sets: columns are the rotation axes in the world frame."""
    a, b, c = angles
    ex, ey, ez = np.eye(3)
    if representation == "bryant":          # Rx(λ)·Ry(μ)·Rz(ν), moving axes
        return np.column_stack([ex, rot_x(a) @ ey, rot_x(a) @ rot_y(b) @ ez])
    if representation == "euler_zxz":       # Rz(ψ)·Rx(θ)·Rz(φ), moving axes
        return np.column_stack([ez, rot_z(a) @ ex, rot_z(a) @ rot_x(b) @ ez])
    # rpy [γ, β, α]: Rz(α)·Ry(β)·Rx(γ), fixed axes x, y, z
    return np.column_stack([rot_z(c) @ rot_y(b) @ ex, rot_z(c) @ ey, ez])


def orientation_rate_map(representation: str, R: np.ndarray) -> tuple[np.ndarray, Orientation, bool, str]:
    """C (k, 3) with ẋ_o = C·ω for the orientation R in ``representation``; returns (C, x_o, singular, note)."""
    orient = matrix_to(representation, R)
    v = orient.value
    if representation == "matrix":          # Ṙ = skew(ω)·R, row-major: d t_ab = −skew(R[:, b])[a]·ω
        C = np.vstack([-skew(R[:, b])[a] for a in range(3) for b in range(3)])
        return C, orient, False, ""
    if representation == "partial_cosines":   # ẋ_n = ω × x_n, ż_n = ω × z_n
        return np.vstack([-skew(v[:3]), -skew(v[3:])]), orient, False, ""
    if representation == "quaternion":      # η̇ = −½ εᵀω, ε̇ = ½ (η I − skew(ε))·ω
        eta, eps = v[0], v[1:]
        return 0.5 * np.vstack([-eps[None, :], eta * np.eye(3) - skew(eps)]), orient, False, ""
    if representation == "axis_angle":      # θ̇ = rᵀω, ṙ = −½ (skew(r) + cot(θ/2)·skew(r)²)·ω
        r, theta = v[:3], v[3]
        if theta < 1e-6:
            note = "θ = 0: the axis r is undefined, its rate has no value (rows set to 0)"
            return np.vstack([np.zeros((3, 3)), r[None, :]]), orient, True, note
        S = skew(r)
        C = np.vstack([-0.5 * (S + S @ S / math.tan(theta / 2)), r[None, :]])
        return C, orient, orient.singular, orient.note
    E = _euler_map(representation, v)
    if abs(np.linalg.det(E)) < 1e-9:
        note = f"{representation} is singular here ({orient.note or 'det E = 0'}): C = E⁺, not a true inverse"
        return np.linalg.pinv(E), orient, True, note
    return np.linalg.inv(E), orient, False, ""


def analytic_jacobian(robot: Robot, q, representation: str = "rpy") -> AnalyticJacobian:
    """J_a = [[I, D], [0, C]]·J_n (3 + k, n): rates of the tool position (world) and of the orientation
    values of ``representation`` (names of ``spatial.REPRESENTATIONS``)."""
    if representation not in REPRESENTATIONS:
        raise ModelInputError("representation", f"unknown representation {representation!r}; known: "
                              + ", ".join(REPRESENTATIONS))
    q = check_configuration(robot, q)
    fm = forward(robot, q)
    frame_n = fm.frames[-1]
    J_n = jacobian_from_frames(robot.sigma, fm.frames, frame_n[:3, 3], robot.dof)
    D = -skew(fm.T[:3, 3] - frame_n[:3, 3])
    C, orient, singular, note = orientation_rate_map(representation, fm.T[:3, :3])
    J_a = np.vstack([J_n[:3] + D @ J_n[3:], C @ J_n[3:]])
    return AnalyticJacobian(J_a, representation, orient, singular, note)


# --- singular values, manipulability, ellipsoids --------------------------------------------

def row_names(rows) -> tuple[str, ...]:
    """The course's names of rows of [v; ω] (``ROW_NAMES``), e.g. (0, 1, 5) → ("v_x", "v_y", "ω_z")."""
    return tuple(ROW_NAMES[int(r)] for r in rows)


def task_rows(task: str | None, robot: Robot | None = None) -> tuple[int, ...]:
    """Rows of [v; ω] kept by ``task`` (None: the default task of ``robot``, see ``default_task``)."""
    if task is None:
        task = default_task(robot) if robot is not None else "full"
    if task not in TASKS:
        raise ModelInputError("task", f"unknown task {task!r}; known: " + ", ".join(TASKS))
    return TASKS[task]




def default_task(robot: Robot) -> str:
    """The largest task of ``TASKS`` (in its order) that the robot can perform in full, judged by the rank
    of its tool Jacobian at a fixed generic configuration; "position" when none fits."""
    return robot.memo("default_task", lambda: _largest_task(robot))


def _largest_task(robot: Robot) -> str:
    q = np.clip(np.linspace(0.31, 0.83, robot.dof) * np.where(robot.sigma == 1, 0.2, 1.0),
                robot.q_lower, robot.q_upper)
    J = tool_jacobian(robot, forward(robot, q))
    for name, rows in TASKS.items():
        if len(rows) <= robot.dof and np.linalg.matrix_rank(J[list(rows)], tol=1e-6) == len(rows):
            return name
    return "position"


@dataclass(frozen=True)
class Ellipsoid:
    """An ellipsoid in the world frame: centre (3,), unit axes as rows (3, 3), radii (3,)."""

    center: np.ndarray
    axes: np.ndarray
    radii: np.ndarray


@dataclass(frozen=True)
class JacobianAnalysis:
    """SVD J = U·Σ·Vᵀ of the task Jacobian and what it says (ch. 6 §3–4).

    ``rank`` numerical rank; ``det`` for a square J (else None); ``condition_number`` κ = σ_1/σ_min(m, n), ∞ at a
    rank-deficient J (the course's κ → ∞ at a singularity);
    ``manipulability`` w = √det(J·Jᵀ) = Π σ_i (0 when m > n); ``singular`` rank < min(m, n);
    ``task_directions`` rows: unit task-space directions J cannot produce (U columns of zero σ);
    ``null_space`` rows: joint velocities giving no task motion (V columns of zero σ, plus n − m)."""

    J: np.ndarray
    singular_values: np.ndarray
    rank: int
    det: float | None
    condition_number: float
    manipulability: float
    singular: bool
    task_directions: np.ndarray
    null_space: np.ndarray
    U: np.ndarray = field(repr=False)
    Vt: np.ndarray = field(repr=False)


def analyze(J: np.ndarray) -> JacobianAnalysis:
    """SVD, rank, det, κ, w and singular directions of a Jacobian (any m × n)."""
    m, n = J.shape
    U, s, Vt = np.linalg.svd(J)
    tol = RANK_TOL * max(1.0, float(s[0]) if s.size else 1.0)
    rank = int(np.sum(s > tol))
    # κ over all min(m, n) singular values: a zero one (rank < min(m, n)) makes it infinite, as in the course
    kappa = float(s[0] / s[rank - 1]) if rank == min(m, n) and rank else math.inf
    w = float(np.prod(s)) if m <= n else 0.0
    return JacobianAnalysis(
        J=J, singular_values=s, rank=rank,
        det=float(np.linalg.det(J)) if m == n else None,
        condition_number=kappa, manipulability=w, singular=rank < min(m, n),
        task_directions=U[:, rank:].T.copy(), null_space=Vt[rank:].copy(), U=U, Vt=Vt,
    )


def lost_directions(info: JacobianAnalysis, names: Sequence[str]) -> str:
    """In words, the task directions a singular J cannot produce (the left singular vectors of its zero singular
    values), e.g. "J has rank 1 of 2: the tool cannot move along 0.955 v_x + 0.296 v_y"."""
    directions = []
    for u in info.task_directions:
        u = u if u[np.argmax(np.abs(u))] > 0 else -u          # its sign is arbitrary: the largest part positive
        terms = [(c, name) for c, name in zip(u, names) if abs(c) >= 5e-4]
        text = " ".join(f"{'−' if c < 0 else '+'} {'' if f'{abs(c):.3g}' == '1' else f'{abs(c):.3g} '}{name}"
                        for c, name in terms)
        directions.append(text.removeprefix("+ "))
    m, n = info.J.shape
    return (f"J has rank {info.rank} of {min(m, n)}: the tool cannot move along "
            + "; nor along ".join(directions) if directions else f"J has rank {info.rank} of {min(m, n)}")


def manipulability(robot: Robot, q, task: str | None = None) -> float:
    """w(q) = √det(J·Jᵀ) of the tool Jacobian restricted to the task rows."""
    _, J = tool_pose_and_jacobian(robot, check_configuration(robot, q))   # called 2n times per gradient
    return analyze(J[list(task_rows(task, robot))]).manipulability


def _linear_block(J: np.ndarray, rows: tuple[int, ...]) -> tuple[np.ndarray, list[int]]:
    lin = [r for r in rows if r < 3] or [0, 1, 2]
    return J[lin], lin


def velocity_ellipsoid(J: np.ndarray, center, rows: tuple[int, ...] = (0, 1, 2)) -> Ellipsoid:
    """Image of ‖q̇‖ ≤ 1 by the linear rows of J among ``rows``: axes U_i, radii σ_i (m/s per unit q̇).
    With fewer than 3 linear rows (planar task) the missing directions get radius 0."""
    return _ellipsoid(J, center, rows, force=False)


def force_ellipsoid(J: np.ndarray, center, rows: tuple[int, ...] = (0, 1, 2)) -> Ellipsoid:
    """Forces f with ‖J_Pᵀ f‖ ≤ 1 (unit joint effort): axes U_i, radii 1/σ_i (N per unit τ), capped at
    ``FORCE_RADIUS_CAP`` along singular directions."""
    return _ellipsoid(J, center, rows, force=True)


def _ellipsoid(J: np.ndarray, center, rows: tuple[int, ...], force: bool) -> Ellipsoid:
    Jl, lin = _linear_block(J, rows)
    U, s, _ = np.linalg.svd(Jl)
    sig = np.zeros(len(lin))
    sig[: s.size] = s
    axes = np.zeros((3, 3))
    axes[np.ix_(range(len(lin)), lin)] = U.T     # rows: axes in world coordinates
    radii = np.zeros(3)
    if force:
        radii[: len(lin)] = np.minimum(1.0 / np.maximum(sig, 1.0 / FORCE_RADIUS_CAP), FORCE_RADIUS_CAP)
    else:
        radii[: len(lin)] = sig
    missing = [k for k in range(3) if k not in lin]
    for row, k in zip(range(len(lin), 3), missing):
        axes[row, k] = 1.0
    return Ellipsoid(np.asarray(center, dtype=float).copy(), axes, radii)


JACOBIAN_KINDS = ("geometric", "analytic")


@dataclass(frozen=True)
class JacobianReport:
    """Everything said about J at one q (the REST answer of /v1/jacobian and the lab's Differential panel).

    ``J`` the reported matrix: the task rows of the geometric J (world axes, or R_b's axes) or the whole
    J_a (3 + k rows); ``analysis`` its SVD figures; ``singular`` rank deficiency or a representation
    singularity of J_a (``note`` says which); ``velocity`` / ``force`` the ellipsoids of the tool point
    O_{n+1} from the world-frame linear task rows. ``task`` the task of J's rows ("full" for J_a, whose
    rows cover the whole pose), ``rows`` their indices in [v; ω] (those of the ellipsoids), ``row_names``
    the name of each row of J: the course's v_x … ω_z (``ROW_NAMES``), for J_a v_x, v_y, v_z then the rates
    of the representation's values, named ``<representation>[i]``; ``kind`` the kind of J."""

    J: np.ndarray
    analysis: JacobianAnalysis
    singular: bool
    task: str
    rows: tuple[int, ...]
    velocity: Ellipsoid
    force: Ellipsoid
    note: str = ""
    row_names: tuple[str, ...] = ()
    kind: str = "geometric"


def jacobian_report(robot: Robot, q, kind: str = "geometric", frame: int | str | None = None,
                    representation: str = "rpy", task: str | None = None) -> JacobianReport:
    """J(q) of ``kind`` ("geometric": projected in ``frame``, see :func:`frame_rotation`, task rows kept;
    "analytic": J_a in ``representation``), its analysis and the ellipsoids at the tool point.

    Examples:
        The planar 2R arm (l_1 = 0.4 m, l_2 = 0.3 m; task "planar": the rows of x, y): det J = l_1·l_2·sin q_2,
        so w = √det(J·Jᵀ) = 0.12 at q_2 = π/2, and the arm is singular when stretched out (q_2 = 0), where J
        cannot move the tool point along the arm, u = (cos q_1, sin q_1):

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> report = jacobian_report(robot, [0.0, np.pi / 2])
        >>> report.task, report.row_names, round(report.analysis.det, 4), round(report.analysis.manipulability, 4)
        ('planar', ('v_x', 'v_y'), 0.12, 0.12)
        >>> report.singular
        False
        >>> report = jacobian_report(robot, [0.3, 0.0])
        >>> report.analysis.rank, report.singular
        (1, True)
        >>> np.round(np.abs(report.analysis.task_directions), 4) + 0.0     # ±(cos 0.3, sin 0.3)
        array([[0.9553, 0.2955]])
    """
    if kind not in JACOBIAN_KINDS:
        raise ModelInputError("kind", f"unknown kind {kind!r}; known: " + ", ".join(JACOBIAN_KINDS))
    q = check_configuration(robot, q)
    task = task or default_task(robot)
    rows = task_rows(task)
    fm = forward(robot, q)
    J_world = tool_jacobian(robot, fm)
    note, representation_singular = "", False
    if kind == "analytic":
        J_a = analytic_jacobian(robot, q, representation)
        matrix, representation_singular, note = J_a.J, J_a.singular, J_a.note
        answered_task = "full"
        names = ROW_NAMES[:3] + tuple(f"{representation}[{i}]" for i in range(matrix.shape[0] - 3))
    else:
        matrix = project(J_world, frame_rotation(robot, fm, frame))[list(rows)]
        answered_task, names = task, row_names(rows)
    info = analyze(matrix)
    if info.singular:
        note = "; ".join(filter(None, [note, lost_directions(info, names)]))
    centre = fm.T[:3, 3]
    return JacobianReport(matrix, info, bool(info.singular or representation_singular), answered_task, rows,
                          velocity_ellipsoid(J_world, centre, rows), force_ellipsoid(J_world, centre, rows), note,
                          names, kind)


# --- statics ------------------------------------------------------------------------------

def statics(robot: Robot, q, wrench) -> np.ndarray:
    """τ = Jᵀ·F (n,): the joint efforts (N·m or N) with which the tool exerts, at rest, the wrench
    F = [f; m] (N, N·m, world axes, moment about O_{n+1}) on the environment (virtual work, ch. 6 §4).

    Examples:
        The planar 2R arm at q = (0, π/2), tool point O_3 = (0.4, 0.3): τ_1 = x·f_y − y·f_x = 0.4·(−10) − 0.3·2
        and τ_2 = (x − 0.4)·f_y − y·f_x = −0.3·2, the moments of f = (2, −10, 0) N about each axis:

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> np.round(statics(robot, [0.0, np.pi / 2], [2.0, -10.0, 0.0, 0.0, 0.0, 0.0]), 4) + 0.0
        array([-4.6, -0.6])
    """
    F = np.asarray(wrench, dtype=float).reshape(-1)
    if F.shape != (6,) or not np.all(np.isfinite(F)):
        raise ModelInputError("wrench", "a wrench is 6 finite numbers [f_x, f_y, f_z, m_x, m_y, m_z]")
    with np.errstate(over="ignore", invalid="ignore"):
        tau = geometric_jacobian(robot, q).T @ F
    return _finite(tau, "wrench", "τ = JᵀF overflows double precision: the wrench is too large for this robot")


# --- inverse differential model -------------------------------------------------------------

MDI_METHODS = ("inverse", "pinv", "weighted", "dls")
SECONDARY_OBJECTIVES = ("joint_limits", "manipulability")


@dataclass(frozen=True)
class MDIResult:
    """q̇ (n,), residual ẋ − J·q̇ (m,), compatible: rank([J | ẋ]) = rank(J) (an exact solution exists);
    ``method`` the inverse used (``MDI_METHODS``: "pinv" where "inverse" met a singular J, ``note`` says so),
    ``task`` and ``rows`` (``ROW_NAMES``) the rows of [v; ω] that ẋ and J hold (empty for a bare J)."""

    qdot: np.ndarray
    residual: np.ndarray
    compatible: bool
    note: str = ""
    method: str = "pinv"
    task: str = ""
    rows: tuple[str, ...] = ()


def pseudo_inverse(J: np.ndarray) -> np.ndarray:
    """J⁺ = V·Σ⁺·Uᵀ (SVD; singular values under the rank tolerance are dropped)."""
    return _pseudo_inverse(J, RANK_TOL)


def damped_inverse(J: np.ndarray, damping: float) -> np.ndarray:
    """J_DLS = Jᵀ(J·Jᵀ + μ²I)⁻¹ = V·diag(σ/(σ² + μ²))·Uᵀ: bounded by 1/(2μ) at any configuration."""
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    return (Vt.T * (s / (s * s + damping * damping))) @ U.T


def _weights_matrix(weights, n: int) -> np.ndarray:
    """W (n, n) from n positive weights or an n×n symmetric positive definite matrix."""
    shape_reason = f"W is {n} positive weights or a symmetric positive definite {n}×{n} matrix of finite numbers"
    try:
        W = np.asarray(weights, dtype=float)
    except (TypeError, ValueError):                     # ragged rows, non-numbers
        raise ModelInputError("weights", shape_reason) from None
    if W.shape == (n,):
        W = np.diag(W)
    if W.shape != (n, n) or not np.all(np.isfinite(W)):
        raise ModelInputError("weights", shape_reason)
    if not np.allclose(W, W.T) or np.linalg.eigvalsh(W).min() <= 0:
        raise ModelInputError("weights", "W must be symmetric positive definite")
    return W


def weighted_pseudo_inverse(J: np.ndarray, W: np.ndarray) -> np.ndarray:
    """J_W⁺ = W⁻¹Jᵀ(J·W⁻¹·Jᵀ)⁻¹, minimising q̇ᵀ·W·q̇ under J·q̇ = ẋ; computed as W^{-½}(J·W^{-½})⁺."""
    vals, vecs = np.linalg.eigh(W)
    W_inv_half = (vecs / np.sqrt(vals)) @ vecs.T
    return W_inv_half @ pseudo_inverse(J @ W_inv_half)


def joint_limit_gradient(robot: Robot, q) -> np.ndarray:
    """q̇_0 = −∇H of H(q) = Σ ((q_i − q̄_i)/(q_max,i − q_min,i))²: pushes each joint to its mid-range q̄_i."""
    q = check_configuration(robot, q)
    lo, hi = robot.q_lower, robot.q_upper
    span = np.maximum(hi - lo, 1e-9)
    return -2.0 * (q - 0.5 * (lo + hi)) / span**2


def manipulability_gradient(robot: Robot, q, task: str | None = None) -> np.ndarray:
    """∇w(q) by central differences of ``manipulability`` (step ``GRADIENT_STEP``)."""
    q = check_configuration(robot, q)
    grad = np.zeros(robot.dof)
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = GRADIENT_STEP
        grad[i] = (manipulability(robot, q + dq, task) - manipulability(robot, q - dq, task)) / (2 * GRADIENT_STEP)
    return grad


def secondary_velocity(robot: Robot, q, objective: str, gain: float = 1.0, task: str | None = None) -> np.ndarray:
    """q̇_0 of a named secondary objective: "joint_limits" (−∇H) or "manipulability" (+∇w), times ``gain``."""
    if objective == "joint_limits":
        return gain * joint_limit_gradient(robot, q)
    if objective == "manipulability":
        return gain * manipulability_gradient(robot, q, task)
    raise ModelInputError("qdot0", f"unknown secondary objective {objective!r}; known: "
                          + ", ".join(SECONDARY_OBJECTIVES))


#: Task chosen from the number of values of ẋ when none is named (``solve_mdi``).
TASK_OF_SIZE = {6: "full", 4: "position_yaw", 3: "position", 2: "planar"}


def _finite(values: np.ndarray, field: str, reason: str) -> np.ndarray:
    if not np.all(np.isfinite(values)):
        raise ModelInputError(field, reason)
    return values


def mdi_from_jacobian(J: np.ndarray, xdot, method: str = "pinv", weights=None, damping: float = 0.05,
                      qdot0=None) -> MDIResult:
    """q̇ = K(q)·ẋ (+ (I − K·J)·q̇_0) for the task Jacobian J (m, n) and the task velocity ẋ (m,).

    K: "inverse" J⁻¹ (square J; at a singularity J⁺ is used and said), "pinv" J⁺, "weighted" J_W⁺ with
    ``weights`` W, "dls" J_DLS with damping μ. The null-space term (I − K·J)·q̇_0 (q̇_0 (n,)) leaves
    J·q̇ unchanged (it is exact for "inverse", "pinv" and "weighted"; with "dls" the projector of J⁺ is used).
    An ẋ (or q̇_0) so large that q̇ or the residual overflows is refused, naming the field.
    """
    m, n = J.shape
    xdot = np.asarray(xdot, dtype=float).reshape(-1)
    if xdot.shape != (m,) or not np.all(np.isfinite(xdot)):
        raise ModelInputError("xdot", f"ẋ has {m} finite values for this task, got {xdot.size}")
    note = ""
    if method == "inverse":
        if m != n:
            raise ModelInputError("method", f"J is {m}×{n}: the inverse needs a square J (use pinv, weighted or dls)")
        info = analyze(J)
        if info.singular:
            K, note, method = pseudo_inverse(J), "J is singular: J⁺ used instead of J⁻¹", "pinv"
        else:
            K = np.linalg.inv(J)
    elif method == "pinv":
        K = pseudo_inverse(J)
    elif method == "weighted":
        K = weighted_pseudo_inverse(J, _weights_matrix(np.ones(n) if weights is None else weights, n))
        _finite(K, "weights", "W is too ill-conditioned: J_W⁺ is not finite")
        # any generalised inverse satisfies J·K·J = J; a W so ill-conditioned that the SVD dropped a direction
        # of J does not (its q̇ would silently miss part of ẋ)
        if np.abs(J @ K @ J - J).max() > 1e-8 * max(1.0, float(np.abs(J).max())):
            raise ModelInputError("weights", "W is too ill-conditioned: J_W⁺ loses a direction of J "
                                             "(use weights within a ratio of about 1e12 of each other)")
    elif method == "dls":
        require_positive(damping, "damping", "μ")
        K = damped_inverse(J, damping)
    else:
        raise ModelInputError("method", f"unknown method {method!r}; known: " + ", ".join(MDI_METHODS))
    with np.errstate(over="ignore", invalid="ignore"):
        qdot = _finite(K @ xdot, "xdot", "ẋ is too large: q̇ = K·ẋ is not a finite number")
        if qdot0 is not None:
            z = np.asarray(qdot0, dtype=float).reshape(-1)
            if z.shape != (n,) or not np.all(np.isfinite(z)):
                raise ModelInputError("qdot0", f"q̇_0 has {n} finite values")
            P = K if method in ("inverse", "pinv", "weighted") else pseudo_inverse(J)
            qdot = _finite(qdot + z - P @ (J @ z), "qdot0", "q̇_0 is too large: q̇ is not a finite number")
        residual = _finite(xdot - J @ qdot, "xdot",
                           "ẋ is too large: the residual ẋ − J·q̇ is not a finite number")
    rank_j = analyze(J).rank
    rank_aug = analyze(np.column_stack([J, xdot])).rank if np.any(xdot) else rank_j
    return MDIResult(qdot, residual, rank_aug == rank_j, note, method)


def solve_mdi(robot: Robot, q, xdot, method: str = "pinv", weights=None, damping: float = 0.05,
              qdot0=None, task: str | None = None) -> MDIResult:
    """The MDI of ``robot`` at q for the task velocity ẋ (world axes): J the tool Jacobian's ``task`` rows
    (default: from the size of ẋ, ``TASK_OF_SIZE``); ``qdot0`` a vector (n,) or the name of a secondary
    objective (``SECONDARY_OBJECTIVES``, see :func:`secondary_velocity`). See :func:`mdi_from_jacobian`.

    Examples:
        The planar 2R arm (chapter 6, non-redundant: q̇ = J⁻¹·ẋ) at q = (0, π/2), where
        J = [[−0.3, −0.3], [0.4, 0]] and J⁻¹ = [[0, 0.3], [−0.4, −0.3]] / 0.12: the tool point moves at
        ẋ = (0.1, 0) m/s with q̇ = (0, −0.04/0.12) rad/s (only the elbow turns):

        >>> from server.models.presets import load_preset
        >>> robot = load_preset("planar_2r")
        >>> mdi = solve_mdi(robot, [0.0, np.pi / 2], [0.1, 0.0], method="inverse")
        >>> np.round(mdi.qdot, 4) + 0.0, mdi.compatible, mdi.method, mdi.task, mdi.rows
        (array([ 0.    , -0.3333]), True, 'inverse', 'planar', ('v_x', 'v_y'))
    """
    q = check_configuration(robot, q)
    if task is None:
        size = int(np.size(xdot))
        task = TASK_OF_SIZE.get(size)
        if task is None:
            raise ModelInputError("xdot", f"ẋ has {', '.join(map(str, sorted(TASK_OF_SIZE)))} values "
                                  f"(or name the task), got {size}")
    rows = task_rows(task)
    J = tool_jacobian(robot, forward(robot, q))[list(rows)]
    if isinstance(qdot0, str):
        qdot0 = secondary_velocity(robot, q, qdot0, task=task)
    return replace(mdi_from_jacobian(J, xdot, method, weights, damping, qdot0), task=task, rows=row_names(rows))
