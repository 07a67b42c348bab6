"""Motion generation in the task space (ch. 8, §3): the tool point on straight lines with constant-acceleration
blends at the via points, the orientation by the axis-angle of R_iᵀ·R_f with its own timing law.

Path of the tool point through the corners P_0 (start), P_1 … P_{m-1} (via points), P_m (goal), with unit
directions K_k = (P_{k+1} − P_k)/L_k and cruise speeds V_k ≤ V_M. At each corner k the velocity changes at
constant acceleration from v_in = V_{k-1} K_{k-1} to v_out = V_k K_k (v_in = 0 at the start, v_out = 0 at the
goal) during ΔT_k. Starting the blend at A' = P_k − d_in K_{k-1}:

    P(t) = A' + v_in t + (v_out − v_in) t² / (2 ΔT),   P(ΔT) = A' + ΔT (v_in + v_out) / 2 = P_k + d_out K_k

holds for every pair of directions iff d_in = |v_in| ΔT/2 and d_out = |v_out| ΔT/2 (the course's d_1 = V_1 ΔT/2,
d_2 = V_2 ΔT/2). ΔT comes either from the speeds, ΔT = |v_out − v_in| / A_M (the shortest blend within A_M), or
from a chosen d_1: ΔT = 2 d_1 / V_1, d_2 = d_1 V_2 / V_1. The start and the goal are blends from / to rest, so a
single segment is the trapezoidal timing law of the course: t_1 = V_M/A_M, t_f = L/V_M + V_M/A_M (triangular,
V = √(A_M L), when L < V_M²/A_M), with u(t) = A_M t²/2, V_M t − V_M²/(2A_M), L − A_M (t − t_f)²/2 on the three
phases (u in m along the line; the notes' third phase, −A_M (t − t_f)²/2 + V_M t − V_M²/A_M, is not continuous
with the second). Between blends the point cruises at V_k on the line; when the blends of a
segment would overlap, V_k is lowered until they fit.

Orientation: R = R_iᵀ·R_f = Rot(r, θ_{if}); R(t) = R_i·Rot(r, θ(t)) with a trapezoidal θ(t) under (ω_M, ω̇_M);
ω(t) = θ̇(t)·R_i r in the world frame. Position and orientation start and end together: the slower one sets
t_f; a slower path is time-scaled (speeds / k, accelerations / k²), a faster rotation is stretched to t_f.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from server.models.arm.differential import analyze, default_task, task_rows
from server.models.arm.geometric import check_configuration, tool_transform
from server.models.arm.inverse_geometric import (
    DEFAULT_ITERATIONS,
    resolve_method,
    solve_ik,
    target_from_matrix,
    target_from_pose,
)
from server.models.arm.trajectory_joint import sample_times, trapezoid_for_duration, trapezoid_law, trapezoid_times
from server.models.core.errors import ModelInputError, require_positive
from server.models.core.limits import MAX_DURATION, MAX_IK_SAMPLES, MAX_PATH_ITERATIONS
from server.models.core.spatial import axis_angle_to_matrix, check_rotation, homogeneous, matrix_to
from server.models.engine import tool_pose_and_jacobian
from server.models.robot import Robot

MAX_VIA_POINTS = 100          # via points of one Cartesian path
_SPEED_ITERATIONS = 200       # rounds of lowering the cruise speeds until the blends fit
_FIT_RTOL = 1e-12


@dataclass(frozen=True)
class Blend:
    """The constant-acceleration transition at corner k: from A' (= start) to B' (= end), ΔT in s,
    distances d_in, d_out from the corner in m, acceleration in m/s²."""

    corner: int
    start: np.ndarray
    end: np.ndarray
    duration: float
    d_in: float
    d_out: float
    acceleration: np.ndarray


@dataclass(frozen=True)
class PointPath:
    """Timed path of the tool point: a chain of constant-acceleration phases (blends and cruises).

    Phase i starts at t0[i] (s) at p0[i] (m) with velocity v0[i] (m/s) and acceleration a[i] (m/s²)."""

    corners: np.ndarray
    speeds: np.ndarray
    blends: tuple[Blend, ...]
    t0: np.ndarray
    p0: np.ndarray
    v0: np.ndarray
    a: np.ndarray
    tf: float

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """P, Ṗ, P̈ (m, 3) at times t (m,) in s (held at the ends outside [0, t_f])."""
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, self.tf)
        i = np.clip(np.searchsorted(self.t0, t, side="right") - 1, 0, len(self.t0) - 1)
        h = (t - self.t0[i])[:, None]
        a = self.a[i]
        p = self.p0[i] + self.v0[i] * h + 0.5 * a * h * h
        v = self.v0[i] + a * h
        return p, v, np.where((t >= self.tf)[:, None], 0.0, a)

    def scaled(self, k: float) -> "PointPath":
        """The same path run k ≥ 1 times slower: times × k, speeds / k, accelerations / k²."""
        blends = tuple(Blend(b.corner, b.start, b.end, b.duration * k, b.d_in, b.d_out, b.acceleration / k**2)
                       for b in self.blends)
        return PointPath(self.corners, self.speeds / k, blends, self.t0 * k, self.p0, self.v0 / k, self.a / k**2,
                         self.tf * k)


def _blend_durations(dirs, speeds, amax, blend_distance):
    """ΔT_k at every corner (from the speeds, or from d_1 at the via points) and the velocities in and out."""
    m = len(speeds)
    v_seg = dirs * speeds[:, None]
    zero = np.zeros((1, 3))
    v_in = np.vstack([zero, v_seg])
    v_out = np.vstack([v_seg, zero])
    jump = np.linalg.norm(v_out - v_in, axis=1)
    dT = jump / amax
    if blend_distance is not None and m > 1:
        dT[1:m] = 2.0 * blend_distance / speeds[:m - 1]
        too_hard = jump[1:m] / dT[1:m] > amax * (1 + 1e-9)
        if np.any(too_hard):
            k = int(np.argmax(too_hard)) + 1
            raise ModelInputError("blend_distance", f"a blend of d_1 = {blend_distance:g} m at via point {k} needs "
                                  f"{jump[k] / dT[k]:.3g} m/s² > amax; choose a longer blend or a lower vmax")
    return dT, v_in, v_out


def _consumption(dirs, speeds, amax, blend_distance):
    """Length of each segment taken by the blends at its two ends (m), then per corner ΔT, d_in, d_out, v_in,
    v_out."""
    dT, v_in, v_out = _blend_durations(dirs, speeds, amax, blend_distance)
    d_in = np.linalg.norm(v_in, axis=1) * dT / 2.0
    d_out = np.linalg.norm(v_out, axis=1) * dT / 2.0
    return d_out[:-1] + d_in[1:], dT, d_in, d_out, v_in, v_out


def corner_field(k: int, count: int) -> str:
    """The request field of corner k of a path of ``count`` corners: "start", "via[k-1]" or "goal"."""
    return "start" if k == 0 else "goal" if k == count - 1 else f"via[{k - 1}]"


def point_path(corners, vmax: float, amax: float, blend_distance: float | None = None,
               speeds=None) -> PointPath:
    """The timed path of the tool point through ``corners`` (k, 3): start, via points, goal (m); V_M, A_M > 0;
    ``speeds`` optional cruise speed V_k of each segment (m/s, ≤ V_M; default V_M), lowered where blends would
    overlap."""
    pts = np.asarray(corners, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or not np.all(np.isfinite(pts)):
        raise ModelInputError("via", "points must be finite [x, y, z] triples")
    if pts.shape[0] > MAX_VIA_POINTS + 2:
        raise ModelInputError("via", f"at most {MAX_VIA_POINTS} via points")
    require_positive(vmax, "vmax", "the speed bound", "m/s")
    require_positive(amax, "amax", "the acceleration bound", "m/s²")
    if blend_distance is not None:
        require_positive(blend_distance, "blend_distance", "the blend distance", "m")
    with np.errstate(over="ignore", invalid="ignore"):
        seg = np.diff(pts, axis=0)
        lengths = np.linalg.norm(seg, axis=1)
    if not np.all(np.isfinite(lengths)):
        k = int(np.argmax(~np.isfinite(lengths)))
        far = k if np.abs(pts[k]).max() >= np.abs(pts[k + 1]).max() else k + 1
        raise ModelInputError(corner_field(far, len(pts)), f"the length of segment {k + 1} of the path (start, "
                              "via…, goal) overflows double precision: the point is too far away")
    if pts.shape[0] == 2 and lengths[0] == 0.0:
        z = np.zeros((1, 3))
        return PointPath(pts, np.zeros(1), (), np.zeros(1), pts[:1], z, z, 0.0)
    if np.any(lengths < 1e-12):
        k = int(np.argmax(lengths < 1e-12))
        raise ModelInputError("via", f"points {k} and {k + 1} of the path (start, via…, goal) coincide")
    dirs = seg / lengths[:, None]
    # no segment can reach a speed above √(A_M·L): clamping V_M there changes nothing and keeps V² finite
    reachable_speed = math.sqrt(amax * float(lengths.max())) if math.isfinite(amax * lengths.max()) else math.inf
    if speeds is None:
        speeds = np.full(len(lengths), min(float(vmax), reachable_speed))
    else:
        speeds = np.asarray(speeds, dtype=float).reshape(-1)
        if speeds.shape != lengths.shape or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0):
            raise ModelInputError("segment_speeds", f"expected {len(lengths)} speeds > 0 (one per segment)")
        if np.any(speeds > vmax * (1 + 1e-12)):
            raise ModelInputError("segment_speeds", f"a segment speed exceeds vmax = {vmax:g} m/s")
        speeds = speeds.copy()
    for _ in range(_SPEED_ITERATIONS):
        used, *_ = _consumption(dirs, speeds, amax, blend_distance)
        over = used > lengths * (1 + _FIT_RTOL)
        if not over.any():
            break
        if blend_distance is not None and pts.shape[0] > 2:
            k = int(np.argmax(over))
            raise ModelInputError("blend_distance", f"blends of d_1 = {blend_distance:g} m do not fit on segment "
                                  f"{k} ({lengths[k]:.3g} m long)")
        speeds[over] *= np.sqrt(lengths[over] / used[over]) * (1 - 1e-12)
    else:  # a speed set that always fits: V_k ≤ √(A_M min(L_{k-1}, L_k, L_{k+1}) / 2)
        near = np.minimum.reduce([lengths, np.r_[lengths[0], lengths[:-1]], np.r_[lengths[1:], lengths[-1]]])
        speeds = np.minimum(speeds, np.sqrt(amax * near / 2.0))
    used, dT, d_in, d_out, v_in, v_out = _consumption(dirs, speeds, amax, blend_distance)
    with np.errstate(over="ignore"):  # a t_f beyond double precision is refused below
        cruise = np.maximum(lengths - used, 0.0) / speeds
    t0, p0, v0, acc, blends = [], [], [], [], []
    t = 0.0
    for k in range(len(pts)):
        start = pts[k] - d_in[k] * (dirs[k - 1] if k > 0 else 0.0)
        a_k = (v_out[k] - v_in[k]) / dT[k] if dT[k] > 0 else np.zeros(3)  # ΔT = 0: straight through
        end = pts[k] + d_out[k] * (dirs[k] if k < len(dirs) else 0.0)
        blends.append(Blend(k, start, end, float(dT[k]), float(d_in[k]), float(d_out[k]), a_k))
        t0.append(t)
        p0.append(start)
        v0.append(v_in[k])
        acc.append(a_k)
        t += dT[k]
        if k < len(dirs):
            t0.append(t)
            p0.append(end)
            v0.append(v_out[k])
            acc.append(np.zeros(3))
            t += cruise[k]
    if not t <= MAX_DURATION:
        field = "amax" if not np.all(np.isfinite(dT)) or dT.sum() >= cruise.sum() else "vmax"
        raise ModelInputError(field, f"the path would last {t:.3g} s, more than {MAX_DURATION:g} s: "
                                     f"{'A_M' if field == 'amax' else 'V_M'} is too small for its length")
    return PointPath(pts, speeds, tuple(blends), np.array(t0), np.array(p0), np.array(v0), np.array(acc), t)


@dataclass(frozen=True)
class OrientationLaw:
    """R(t) = R_i·Rot(r, θ(t)) with θ: 0 → θ_{if} on a trapezoid (τ, t_f, peak ω, ω̇); r in R_i."""

    R_i: np.ndarray
    axis: np.ndarray
    angle: float
    tau: float
    tf: float
    w: float
    wd: float

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ (m,) in rad, R (m, 3, 3) world → tool, ω (m, 3) in rad/s in the world frame."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.angle == 0.0:
            return np.zeros(len(t)), np.broadcast_to(self.R_i, (len(t), 3, 3)).copy(), np.zeros((len(t), 3))
        u, du, _ = trapezoid_law(t, self.tf, self.tau, self.w / self.angle, self.wd / self.angle)
        theta = self.angle * u
        R = np.array([self.R_i @ axis_angle_to_matrix([*self.axis, th]) for th in theta])
        return theta, R, (self.angle * du)[:, None] * (self.R_i @ self.axis)


def orientation_law(R_i, R_f, wmax: float, wdmax: float, tf: float | None = None) -> OrientationLaw:
    """The axis-angle interpolation R_i → R_f; minimum time under ω_M, ω̇_M, or stretched to a longer t_f."""
    R_i = check_rotation(np.asarray(R_i, dtype=float), "start.orientation")
    R_f = check_rotation(np.asarray(R_f, dtype=float), "goal.orientation")
    require_positive(wmax, "wmax", "the angular speed bound", "rad/s")
    require_positive(wdmax, "wdmax", "the angular acceleration bound", "rad/s²")
    aa = matrix_to("axis_angle", R_i.T @ R_f).value
    axis, angle = aa[:3], float(aa[3])
    if angle == 0.0:
        return OrientationLaw(R_i, axis, 0.0, 0.0, 0.0, 0.0, 0.0)
    tau, t_min, w, triangular = trapezoid_times(angle, wmax, wdmax)
    if not t_min <= MAX_DURATION:
        field = "wdmax" if triangular else "wmax"      # a triangular law never reaches ω_M: ω̇_M is too small
        raise ModelInputError(field, f"the rotation of {angle:.3g} rad would last {t_min:.3g} s, more than "
                                     f"{MAX_DURATION:g} s: {'ω_M' if field == 'wmax' else 'ω̇_M'} is too small")
    if tf is not None and tf > t_min:
        tau, w = trapezoid_for_duration(angle, wdmax, tf)
        t_min = tf
    return OrientationLaw(R_i, axis, angle, tau, t_min, w, w / tau)


@dataclass(frozen=True)
class TaskTrajectory:
    """Position and orientation of the tool, both on [0, t_f]."""

    path: PointPath
    orientation: OrientationLaw
    tf: float

    @property
    def switching_times(self) -> list[float]:
        """Phase changes of the point path and of the orientation law, s."""
        times = set(self.path.t0.tolist()) | {self.tf}
        if self.orientation.angle:
            times |= {self.orientation.tau, self.orientation.tf - self.orientation.tau}
        return sorted(times)


def path_pose(robot: Robot, name: str, q=None, T=None, position=None, orientation: tuple[str, Any] | None = None,
              R_default: np.ndarray | None = None) -> np.ndarray:
    """The world → tool frame a Cartesian path starts or ends at (4, 4), given by a configuration ``q``, a
    homogeneous ``T``, or a ``position`` (m) with an ``orientation`` (representation, value) — ``R_default``
    when none is given. Checked like an IK target; errors name ``name.q`` / ``name.T`` / ``name.position`` /
    ``name.orientation.…``."""
    if q is not None:
        return tool_transform(robot, check_configuration(robot, q, f"{name}.q"))
    if T is not None:
        return target_from_matrix(T, f"{name}.T").T
    if orientation is None:
        return homogeneous(R_default if R_default is not None else np.eye(3),
                           target_from_pose(position, field=name).T[:3, 3])
    representation, value = orientation
    return target_from_pose(position, representation, value, field=name).T


def initial_configuration(robot: Robot, q0=None, start_q=None) -> np.ndarray:
    """The configuration the path's first IK solve starts from: ``q0``, else the start's q, else q_home."""
    if q0 is not None:
        return check_configuration(robot, q0, "q0")
    if start_q is not None:
        return check_configuration(robot, start_q, "start.q")
    return robot.q_home()


def task_trajectory(T_start, T_goal, via=(), vmax: float = 0.1, amax: float = 0.5, wmax: float = 1.0,
                    wdmax: float = 1.0, blend_distance: float | None = None,
                    segment_speeds=None) -> TaskTrajectory:
    """Straight lines of the tool point start → via… → goal (V_M m/s, A_M m/s², optional cruise speed per
    segment) with blends, and the orientation R_start → R_goal (ω_M rad/s, ω̇_M rad/s²); both start and end
    together.

    Examples:
        Example 1 of chapter 8 §3 (straight line, V_i = V_f = 0): L = ‖P_f − P_i‖ = 0.2 m, V_M = 0.1 m/s,
        A_M = 0.5 m/s² give t_1 = V_M/A_M = 0.2 s and t_f = L/V_M + V_M/A_M = 2.2 s; the abscissa is
        u = A_M·t²/2 = 0.0025 m at t = 0.1 s and u = V_M·t − V_M²/(2·A_M) = 0.1 m at t = 1.1 s (half-way):

        >>> T_start = homogeneous(np.eye(3), [0.5, 0.0, 0.3])
        >>> T_goal = homogeneous(np.eye(3), [0.5, 0.2, 0.3])
        >>> motion = task_trajectory(T_start, T_goal, vmax=0.1, amax=0.5)
        >>> round(float(motion.tf), 4), [round(float(t), 4) for t in motion.switching_times]
        (2.2, [0.0, 0.2, 2.0, 2.2])
        >>> P, V, _ = motion.path.evaluate([0.1, 1.1, 2.2])
        >>> np.round(P, 4) + 0.0
        array([[0.5   , 0.0025, 0.3   ],
               [0.5   , 0.1   , 0.3   ],
               [0.5   , 0.2   , 0.3   ]])
        >>> np.round(V[1], 4) + 0.0                # cruising at V_M along y
        array([0. , 0.1, 0. ])
    """
    T_start, T_goal = np.asarray(T_start, dtype=float), np.asarray(T_goal, dtype=float)
    via = np.asarray(via, dtype=float).reshape(-1, 3) if len(via) else np.zeros((0, 3))
    path = point_path(np.vstack([T_start[:3, 3], via, T_goal[:3, 3]]), vmax, amax, blend_distance, segment_speeds)
    rot = orientation_law(T_start[:3, :3], T_goal[:3, :3], wmax, wdmax)
    if rot.tf > path.tf and path.tf > 0:
        path = path.scaled(rot.tf / path.tf)
    elif path.tf > rot.tf and rot.angle:
        rot = orientation_law(T_start[:3, :3], T_goal[:3, :3], wmax, wdmax, path.tf)
    tf = max(path.tf, rot.tf)
    if not math.isfinite(tf):
        raise ModelInputError("vmax", f"the motion takes longer than double precision can hold (t_f = {tf:g} s)")
    return TaskTrajectory(path, rot, tf)


# --- samples converted to joint values by the inverse models ---------------------------------------------

#: Samples (inverse-model solves) of a Cartesian path when the caller gives no step: dt = t_f / CARTESIAN_SAMPLES.
CARTESIAN_SAMPLES = 200
#: Condition number κ of the task Jacobian above which a sample is reported near a singularity.
NEAR_SINGULAR_KAPPA = 100.0
#: Distance (rad or m) under which a joint counts as at its limit.
LIMIT_MARGIN = 1e-9


@dataclass(frozen=True)
class Issue:
    """A run of consecutive samples with the same problem: from t to t_end (s), ``kind`` one of
    "out of reach", "joint limit", "near singularity", "joint speed"; ``detail`` a sentence."""

    t: float
    t_end: float
    kind: str
    detail: str
    samples: int


@dataclass(frozen=True)
class CartesianSamples:
    """The sampled task trajectory and its joint values: t (m,) s; position, velocity (m, 3) m, m/s;
    rotation (m, 3, 3) world → tool; omega (m, 3) rad/s; q (m, n); ``converged`` (m,) per sample;
    ``reachable`` when every sample was solved within the joint limits."""

    trajectory: TaskTrajectory
    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    rotation: np.ndarray
    omega: np.ndarray
    q: np.ndarray
    converged: np.ndarray
    reachable: bool
    issues: tuple[Issue, ...]


def _merge(events: list[tuple[int, str, str]], t: np.ndarray) -> tuple[Issue, ...]:
    """Consecutive samples with the same kind → one Issue (detail of the first)."""
    out: list[Issue] = []
    open_runs: dict[str, list] = {}
    for k, kind, detail in sorted(events):
        run = open_runs.get(kind)
        if run is not None and run[1] == k - 1:
            run[1], run[3] = k, run[3] + 1
        else:
            if run is not None:
                out.append(Issue(float(t[run[0]]), float(t[run[1]]), kind, run[2], run[3]))
            open_runs[kind] = [k, k, detail, 1]
    out.extend(Issue(float(t[r[0]]), float(t[r[1]]), kind, r[2], r[3]) for kind, r in open_runs.items())
    return tuple(sorted(out, key=lambda i: (i.t, i.kind)))


def sample_joint_path(robot: Robot, trajectory: TaskTrajectory, dt: float, q0=None, method: str | None = None,
                      task: str | None = None) -> CartesianSamples:
    """Sample the task trajectory every dt (s) and solve the inverse geometric model at each sample, warm-started
    from the previous one (q0, or the robot's home configuration, for the first). Reports the samples out of
    reach, against a joint limit, near a singularity (κ > NEAR_SINGULAR_KAPPA) or whose joint speed
    |Δq|/dt exceeds K_v (a jump of solution branch or the approach of a singularity). A sample that is not
    reached keeps the previous sample's q (the IK's best effort for the first one). At most MAX_IK_SAMPLES
    samples (inverse-model solves) and MAX_TRAJECTORY_VALUES values per array, refused before any solve; at
    most MAX_PATH_ITERATIONS numeric iterations for all the samples together (the samples left when they are
    spent are not solved, and reported so)."""
    columns = max(robot.dof, 9)   # widest array per sample: q (n joints) or the rotation matrices (9 values)
    t = sample_times(trajectory.tf, dt, "dt", MAX_IK_SAMPLES, columns)
    task = task or default_task(robot)
    rows = list(task_rows(task, robot))
    P, V, _ = trajectory.path.evaluate(t)
    _, R, W = trajectory.orientation.evaluate(t)
    lo, hi, kv = robot.q_lower, robot.q_upper, robot.qd_max
    q_prev = None if q0 is None else np.asarray(q0, dtype=float)
    Q = np.empty((len(t), robot.dof))
    ok = np.zeros(len(t), dtype=bool)
    events: list[tuple[int, str, str]] = []
    resolved = resolve_method(robot, method, task)
    budget = MAX_PATH_ITERATIONS
    for k in range(len(t)):
        if budget <= 0:                    # the solves so far spent the path's iterations: stop solving
            events.extend((j, "iteration budget", f"not solved: the samples before spent the path's "
                           f"{MAX_PATH_ITERATIONS} iterations") for j in range(k, len(t)))
            Q[k:] = Q[k - 1]
            break
        res = solve_ik(robot, homogeneous(R[k], P[k]), method=method, q0=q_prev, task=task,
                       restarts=10 if k == 0 else 0,
                       max_iterations=None if resolved == "analytic" else min(DEFAULT_ITERATIONS[resolved], budget))
        budget -= res.iterations
        q = np.asarray(res.q, dtype=float)
        at_limit = (q <= lo + LIMIT_MARGIN) | (q >= hi - LIMIT_MARGIN)
        if res.converged:
            ok[k] = True
        elif res.beyond_limits or at_limit.any():
            names = [f"q{j + 1}" for j in np.flatnonzero(at_limit)]
            where = f"{', '.join(names)} at {'its limit' if len(names) == 1 else 'their limits'}" if names \
                else "joint limits"
            events.append((k, "joint limit", f"{where}: {res.reason}"))
        else:
            events.append((k, "out of reach", res.reason))
        kappa = analyze(tool_pose_and_jacobian(robot, q)[1][rows]).condition_number
        if res.converged and kappa > NEAR_SINGULAR_KAPPA:      # κ = ∞ at a singular J
            events.append((k, "near singularity", f"condition number κ = {kappa:.3g} of the Jacobian"
                           if math.isfinite(kappa) else "the Jacobian is singular (κ = ∞)"))
        if k > 0 and ok[k] and ok[k - 1]:
            speed = np.abs(q - Q[k - 1]) / (t[k] - t[k - 1])
            fast = speed > kv
            if fast.any():
                j = int(np.argmax(speed / kv))
                events.append((k, "joint speed", f"q{j + 1} would move at {speed[j]:.3g} > K_v = {kv[j]:.3g}"))
        if not res.converged and k > 0:
            q = Q[k - 1]  # the robot holds its last reached configuration
        Q[k] = q
        q_prev = q
    issues = _merge(events, t)
    reachable = not any(i.kind in ("out of reach", "joint limit", "iteration budget") for i in issues)
    return CartesianSamples(trajectory, t, P, V, R, W, Q, ok, reachable, issues)
