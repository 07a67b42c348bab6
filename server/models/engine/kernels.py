"""Compiled loops (numba) of the forward model and of the numeric MGI: the code that runs thousands of
times per request, where Python's per-call overhead would dominate (a numeric MGI iteration costs ~0.6 µs
here against ~12 µs as a Python loop over pinocchio and numpy calls).

The chain is packed by :func:`chain` as C (n, 6), one row per joint: (cos α_{i-1}, sin α_{i-1}, a_{i-1},
θ_i, r_i, σ_i), with the base transform (world → R_0) and the tool transform (R_n → R_{n+1}), 4×4.
Every pose here is world → frame; J is the geometric Jacobian of the tool point O_{n+1} in world axes.
These kernels are the one implementation of what they compute: ``geometric`` (T_{i-1,i}, T_{0,n}, the batch
MGD), ``differential`` (J columns, J⁺), ``spatial`` (the rotation vector θ·u) and ``inverse_geometric`` call
them. The tests hold them equal to pinocchio, to finite differences and to hand-derived cases.
Numba compiles each kernel at its first call and keeps it in ``__pycache__`` (``cache=True``;
``warmup.compile_kernels`` does it ahead of the first request). Numba does not check indices: a kernel writes
only into the output arrays its Python caller allocates, with the shapes its docstring states.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numba
import numpy as np

from server.models.core import spatial

if TYPE_CHECKING:
    from server.models.robot import Robot

#: Codes of the numeric MGI methods in :func:`attempt` (see ``arm.inverse_geometric`` for the formulas).
NEWTON, GRADIENT, PINV, DLS = 0, 1, 2, 3
METHOD_CODES = {"newton": NEWTON, "gradient": GRADIENT, "pinv": PINV, "dls": DLS}
#: How :func:`attempt` ended an attempt.
CONVERGED, EXHAUSTED, STALLED, NOT_FINITE = 0, 1, 2, 3
#: An attempt stalls when ‖e‖ has not dropped by 0.1 % for this many iterations in a row.
STALL_ITERATIONS = 8

#: Compile a function of plain Python and numpy (cached in ``__pycache__``).
compiled = numba.njit(cache=True, fastmath=False)
_jit = compiled

#: The rigid-body tools of ``core.spatial`` that the kernels call, compiled.
rotation_log = compiled(spatial.rotation_log)
remainder = compiled(spatial.angle_remainder)


class Iteration(NamedTuple):
    """The settings of one numeric MGI attempt (:func:`attempt`): ``method`` a code of METHOD_CODES,
    stop at ‖e‖ ≤ ``tolerance`` or after ``budget`` steps; the DLS damping λ = gain·min(‖e‖, 1)² + damping;
    ``max_step`` caps a revolute step (rad); singular values under ``rank_tol``·max(1, σ_1) count as 0."""

    method: int
    tolerance: float
    budget: int
    gain: float
    damping: float
    max_step: float
    rank_tol: float


class Chain(NamedTuple):
    """A robot packed for the kernels: C (n, 6), base and tool (4, 4), joint limits lo, hi (n,) and
    ``wraps`` (n,) True for a revolute joint whose range spans 2π."""

    C: np.ndarray
    base: np.ndarray
    tool: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    wraps: np.ndarray


def chain(robot: Robot) -> Chain:
    """``robot`` packed for the kernels (kept on the immutable robot)."""
    def build() -> Chain:
        a, alpha, r, theta = robot.dhm
        C = np.column_stack([np.cos(alpha), np.sin(alpha), a, theta, r, robot.sigma.astype(float)])
        lo, hi = robot.q_lower, robot.q_upper
        wraps = (robot.sigma == 0) & (hi - lo >= 2 * math.pi - 1e-9)
        C, base, tool, lo, hi = (np.ascontiguousarray(v, dtype=float) for v in (C, robot.base, robot.tool, lo, hi))
        return Chain(C, base, tool, lo, hi, np.ascontiguousarray(wraps))
    return robot.memo("kernel_chain", build)


# --- the DHM product ------------------------------------------------------------------------------

@_jit
def append_joint(F, ca, sa, a, ct, st, r):
    """F ← F·Rot(x, α)·Trans(x, a)·Rot(z, θ)·Trans(z, r) in place, F (3, 4) the top rows of a frame;
    ca = cos α, sa = sin α, ct = cos θ, st = sin θ.

    Rot(x, α)·Trans(x, a) keeps x, turns (y, z) by α about x and moves the origin by a·x;
    Rot(z, θ)·Trans(z, r) then turns (x, y) by θ about the new z and moves the origin by r·z."""
    for row in range(3):
        x, y, z, p = F[row, 0], F[row, 1], F[row, 2], F[row, 3]
        y1 = ca * y + sa * z
        z1 = ca * z - sa * y
        F[row, 0] = ct * x + st * y1
        F[row, 1] = ct * y1 - st * x
        F[row, 2] = z1
        F[row, 3] = p + a * x + r * z1


@_jit
def _append_constant(F, M, out):
    """out ← F·M for a constant transform M (4, 4); F and out (3, 4)."""
    for row in range(3):
        for c in range(4):
            s = F[row, 3] if c == 3 else 0.0
            for k in range(3):
                s += F[row, k] * M[k, c]
            out[row, c] = s


@_jit
def _joint(C, i, q_i):
    """(cos α, sin α, a, cos θ, sin θ, r) of joint i at q_i: θ = θ_i + (1 − σ_i)q_i, r = r_i + σ_i q_i."""
    sigma = C[i, 5]
    theta = C[i, 3] + (1.0 - sigma) * q_i
    return C[i, 0], C[i, 1], C[i, 2], math.cos(theta), math.sin(theta), C[i, 4] + sigma * q_i


@_jit
def tool_pose(C, base, tool, q, T):
    """T (3, 4) ← world → R_{n+1} at q."""
    F = base[:3, :].copy()
    for i in range(C.shape[0]):
        ca, sa, a, ct, st, r = _joint(C, i, q[i])
        append_joint(F, ca, sa, a, ct, st, r)
    _append_constant(F, tool, T)


@numba.njit(cache=True, fastmath=False, nogil=True)
def tool_poses(C, base, tool, Q, out):
    """out (m, 4, 4) ← world → R_{n+1} at each row of Q (m, n). It runs without the GIL (``nogil``): a batch in
    a thread of the API's process leaves its event loop free."""
    for k in range(Q.shape[0]):
        tool_pose(C, base, tool, Q[k], out[k])
        out[k, 3, 0] = out[k, 3, 1] = out[k, 3, 2] = 0.0
        out[k, 3, 3] = 1.0


@_jit
def joint_transforms(C, q, out):
    """out (n, 4, 4) ← T_{i-1,i}(q_i) for each joint i."""
    for i in range(C.shape[0]):
        F = out[i]
        F[:, :] = 0.0
        F[0, 0] = F[1, 1] = F[2, 2] = F[3, 3] = 1.0
        ca, sa, a, ct, st, r = _joint(C, i, q[i])
        append_joint(F, ca, sa, a, ct, st, r)


@_jit
def tool_pose_jacobian(C, base, tool, q, T, J):
    """T (3, 4) ← world → R_{n+1} at q; J (6, n) ← the tool point's geometric Jacobian, world axes
    (:func:`jacobian_columns` with P = O_{n+1})."""
    n = C.shape[0]
    _tool_pose_jacobian(C, base, tool, q, T, J, np.empty((3, 4)), np.empty((n, 3)), np.empty((n, 3)))


@_jit
def _tool_pose_jacobian(C, base, tool, q, T, J, F, axes, origins):
    """:func:`tool_pose_jacobian` in the caller's workspace F (3, 4), axes and origins (n, 3): the numeric MGI
    allocates it once per attempt, not once per iteration."""
    n = C.shape[0]
    for row in range(3):
        for c in range(4):
            F[row, c] = base[row, c]
    for i in range(n):
        ca, sa, a, ct, st, r = _joint(C, i, q[i])
        append_joint(F, ca, sa, a, ct, st, r)
        for k in range(3):
            axes[i, k] = F[k, 2]
            origins[i, k] = F[k, 3]
    _append_constant(F, tool, T)
    jacobian_columns(C[:, 5], axes, origins, T[0, 3], T[1, 3], T[2, 3], n, J)


@_jit
def jacobian_columns(sigma, axes, origins, px, py, pz, body, J):
    """J (6, n) ← [J_P; J_O] of the world point P = (px, py, pz) fixed to body ``body`` (1..n): column
    j < body is [z_j × (P − O_j); z_j] for a revolute joint, [z_j; 0] for a prismatic one (σ_j = 1),
    with z_j = axes[j], O_j = origins[j] in world coordinates; the columns j ≥ body are zero."""
    J[:, :] = 0.0
    for i in range(body):
        zx, zy, zz = axes[i, 0], axes[i, 1], axes[i, 2]
        if sigma[i] != 0.0:
            J[0, i], J[1, i], J[2, i] = zx, zy, zz
        else:
            dx, dy, dz = px - origins[i, 0], py - origins[i, 1], pz - origins[i, 2]
            J[0, i] = zy * dz - zz * dy
            J[1, i] = zz * dx - zx * dz
            J[2, i] = zx * dy - zy * dx
            J[3, i], J[4, i], J[5, i] = zx, zy, zz


# --- task error ---------------------------------------------------------------------------------

@_jit
def pose_error(T, T_d, e):
    """e (6,) ← [p_d − p; θ·u], θ·u = log(R_d·Rᵀ) the remaining rotation in world axes; T, T_d world
    → tool (the top 3 rows are read)."""
    _pose_error(T, T_d, e, np.empty((3, 3)))


@_jit
def _pose_error(T, T_d, e, Re):
    """:func:`pose_error` in the caller's workspace Re (3, 3) (R_d·Rᵀ)."""
    for i in range(3):
        e[i] = T_d[i, 3] - T[i, 3]
        for j in range(3):
            Re[i, j] = T_d[i, 0] * T[j, 0] + T_d[i, 1] * T[j, 1] + T_d[i, 2] * T[j, 2]
    rotation_log(Re, e[3:])


# --- numeric MGI ----------------------------------------------------------------------------------

@_jit
def pseudo_inverse(J, rank_tol):
    """J⁺ = V·Σ⁺·Uᵀ (n, m) by the SVD of J (m, n); singular values under rank_tol·max(1, σ_1) count as 0."""
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    tol = rank_tol * max(1.0, s[0]) if s.size else rank_tol
    out = np.zeros((J.shape[1], J.shape[0]))
    for k in range(s.size):
        if s[k] > tol:
            out += np.outer(Vt[k], U[:, k]) / s[k]
    return out


@_jit
def _solve_spd(A, b):
    """b ← A⁻¹·b for a symmetric positive definite A (its lower triangle is overwritten by the Cholesky
    factor L, A = L·Lᵀ); False, and b untouched, when A is not positive definite."""
    n = b.size
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        if not d > 0.0:
            return False
        A[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / A[j, j]
    for i in range(n):                                     # L·y = b
        s = b[i]
        for k in range(i):
            s -= A[i, k] * b[k]
        b[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):                         # Lᵀ·x = y
        s = b[i]
        for k in range(i + 1, n):
            s -= A[k, i] * b[k]
        b[i] = s / A[i, i]
    return True


@_jit
def _dls_step(J, e, lam, rank_tol, A, b):
    """b (n,) ← (JᵀJ + λI)⁻¹Jᵀe, by a Cholesky solve of the n×n normal equations in the workspace A (n, n)
    (J⁺e if they are not definite)."""
    m, n = J.shape
    for i in range(n):
        s = 0.0
        for k in range(m):
            s += J[k, i] * e[k]
        b[i] = s
        for j in range(i + 1):
            s = 0.0
            for k in range(m):
                s += J[k, i] * J[k, j]
            A[i, j] = s
        A[i, i] += lam
    if not _solve_spd(A, b):
        b[:] = pseudo_inverse(J, rank_tol) @ e


@_jit
def _step(method, J, e, err, gain, damping, rank_tol, A, dq):
    """dq (n,) ← the joint step of one iteration (codes of METHOD_CODES); A (n, n) the DLS workspace."""
    if method == DLS:                                      # λ = gain·min(‖e‖, 1)² + damping
        c = min(err, 1.0)
        _dls_step(J, e, gain * c * c + damping, rank_tol, A, dq)
    elif method == NEWTON and J.shape[0] == J.shape[1]:    # J⁻¹e, J⁺e where J is singular
        try:
            dq[:] = np.linalg.solve(J, e)
        except Exception:
            dq[:] = pseudo_inverse(J, rank_tol) @ e
    elif method == GRADIENT:                               # α·Jᵀe, α the best step along Jᵀe
        g = J.T @ e
        Jg = J @ g
        denom = Jg @ Jg
        dq[:] = g * ((e @ Jg) / denom) if denom > 0.0 else g
    else:
        dq[:] = pseudo_inverse(J, rank_tol) @ e            # PINV (and NEWTON on a non-square J)


@_jit
def project_limits(q, lo, hi, wraps):
    """q within the limits, in place: a joint that wraps (revolute, range ≥ 2π) and is outside [lo, hi]
    is brought into [lo, lo + 2π[ by a multiple of 2π; then every joint is clipped to [lo, hi]. A q
    within the limits is left as it is."""
    two_pi = 2.0 * math.pi
    for i in range(q.size):
        v = q[i]
        if wraps[i] and (v < lo[i] or v > hi[i]):
            v = lo[i] + (v - lo[i]) % two_pi
        q[i] = min(max(v, lo[i]), hi[i])


@_jit
def pack(C, base, tool, lo, hi, wraps):
    """A :class:`Chain`'s arrays in the two that :func:`attempt` reads (numba unboxes each array argument of a
    call from Python: 0.1 µs or more each): K (n, 9) = [C | lo | hi | wraps (1.0 or 0.0)], ends (2, 4, 4) =
    [base, tool]."""
    n = C.shape[0]
    K = np.empty((n, 9))
    for i in range(n):
        for j in range(6):
            K[i, j] = C[i, j]
        K[i, 6], K[i, 7], K[i, 8] = lo[i], hi[i], 1.0 if wraps[i] else 0.0
    ends = np.empty((2, 4, 4))
    ends[0] = base
    ends[1] = tool
    return K, ends


@_jit
def attempt(K, ends, T_d, rows, q, settings, history):
    """One attempt of the numeric MGI on a chain packed by :func:`pack` (K, ends) from q, first brought within the
    limits (:func:`project_limits`), with the :class:`Iteration` ``settings``, at most ``settings.budget`` steps: at each
    iteration e = task rows of pose_error, stop when ‖e‖ ≤ tolerance, else q ← project(q + dq), the step
    scaled so that no revolute joint turns more than ``max_step`` (rad) and no prismatic joint moves more
    than max(``max_step``, ‖e‖) (m: a longer move is never useful, a shorter cap would make a long stroke
    take thousands of iterations). history[k] ← ‖e‖ before step k.

    q (n,) is overwritten by the converged configuration (status CONVERGED) or the best one met; returns
    (‖e‖ there, steps, status), status EXHAUSTED (budget spent), STALLED (‖e‖ not dropping) or NOT_FINITE.
    The arrays are allocated once per attempt (none per iteration) and nothing is returned as an array: at
    ~0.6 µs an iteration, an allocation or the boxing of an array for Python costs as much as a tenth of one."""
    C, lo, hi, wraps = K, K[:, 6], K[:, 7], K[:, 8]        # C: K's first six columns are the chain's
    base, tool = ends[0], ends[1]
    method, tolerance, budget, gain, damping, max_step, rank_tol = settings
    n, m = q.size, rows.size
    project_limits(q, lo, hi, wraps)
    best, best_err = q.copy(), np.inf
    T = np.empty((3, 4))
    F = np.empty((3, 4))
    axes = np.empty((n, 3))
    origins = np.empty((n, 3))
    Re = np.empty((3, 3))
    J_full = np.empty((6, n))
    e_full = np.empty(6)
    whole = m == 6                                         # the full task: rows 0..5, nothing to gather
    for i in range(m):
        whole = whole and rows[i] == i
    J = J_full if whole else np.empty((m, n))
    e = e_full if whole else np.empty(m)
    A = np.empty((n, n))
    dq = np.empty(n)
    last, stall = np.inf, 0
    for k in range(budget):
        _tool_pose_jacobian(C, base, tool, q, T, J_full, F, axes, origins)
        _pose_error(T, T_d, e_full, Re)
        if not whole:
            for i in range(m):
                e[i] = e_full[rows[i]]
                J[i] = J_full[rows[i]]
        s = 0.0                                            # e·e in order: the bits of BLAS ddot on so few terms
        for i in range(m):
            s += e[i] * e[i]
        err = math.sqrt(s)
        if not math.isfinite(err):
            q[:] = best
            return best_err, k, NOT_FINITE
        if err < best_err:
            best[:] = q
            best_err = err
        if err <= tolerance:
            return err, k, CONVERGED
        stall = stall + 1 if err > 0.999 * last else 0
        if stall >= STALL_ITERATIONS:
            q[:] = best
            return best_err, k, STALLED
        last = err
        history[k] = err
        _step(method, J, e, err, gain, damping, rank_tol, A, dq)
        scale = 1.0
        for i in range(n):
            cap = max_step if C[i, 5] == 0.0 else max(max_step, err)
            if abs(dq[i]) * scale > cap:
                scale = cap / abs(dq[i])
        for i in range(n):
            q[i] += dq[i] * scale
        project_limits(q, lo, hi, wraps)
    q[:] = best
    return best_err, budget, EXHAUSTED
