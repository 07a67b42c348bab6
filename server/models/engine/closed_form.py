"""Compiled parts of the closed-form MGI (chapter 4): the spherical-wrist candidates and the check of
every candidate against the target (forward model, joint limits, repeats, order).

The arm-level solver (``server.models.arm.inverse_closed_form``) recognises the family from the DHM table
and calls these; they run on every drag of the lab's gizmo, hence compiled.
"""
from __future__ import annotations

import math

import numpy as np

from server.models.engine import equations as eq
from server.models.engine.kernels import _pose_error, append_joint, compiled, remainder, tool_pose


@compiled
def _turn(F, alpha, theta):
    """F ← F·Rot(x, α)·Rot(z, θ) (the rotation part of the DHM product, F (3, 4))."""
    append_joint(F, math.cos(alpha), math.sin(alpha), 0.0, math.cos(theta), math.sin(theta), 0.0)


@compiled
def _transpose_times(F, R, out):
    """out (3, 3) ← (rotation of F)ᵀ·R, F (3, 4), R (3, 3); returns out."""
    for i in range(3):
        for j in range(3):
            out[i, j] = 0.0
            for k in range(3):
                out[i, j] += F[k, i] * R[k, j]
    return out


@compiled
def wrist_candidates(T, free, table, base_inv, tool_inv, A0_inv):
    """Every candidate q (k, 6) of a spherical-wrist arm (compiled: it runs on every drag of the lab)."""
    a, alpha, r, theta = table[:, 0], table[:, 1], table[:, 2], table[:, 3]
    revolute_elbow = table[2, 4] == 0.0
    T06 = base_inv @ T @ tool_inv
    # Remove the constant Rot(x, α_0)·Trans(x, a_0) of joint 1: P = A_0⁻¹·O_4, O_4 = O_6 − r_6·z_6.
    P = A0_inv[:3, 3].copy()
    for i in range(3):
        for k in range(3):
            P[i] += A0_inv[i, k] * (T06[k, 3] - r[5] * T06[k, 2])
    # O_4 in R_3: Rot(x, α_3)·(a_3, 0, r_4)
    c3 = (a[3], -math.sin(alpha[3]) * r[3], math.cos(alpha[3]) * r[3])
    s1 = math.sin(alpha[1])
    arms = [(0.0, 0.0, 0.0) for _ in range(0)]          # (θ_1, θ_2, θ_3 or r_3 total)
    if revolute_elbow:
        p2z = c3[2] + r[2]                               # O_4 in R_2, z: constant (α_2 = 0)
        e = s2a = 0.0
    else:
        s2a = math.sin(alpha[2])
        ct3, st3 = math.cos(theta[2]), math.sin(theta[2])
        p2z = s2a * (st3 * c3[0] + ct3 * c3[1])          # constant (θ_3 fixed)
        e = a[2] + ct3 * c3[0] - st3 * c3[1]
    d = -s1 * (p2z + r[1])                               # O_4 in R_1, y: constant
    k1, th1_a, th1_b = eq.type1_roots(P[1], -P[0], d, free[0] + theta[0])
    for m1 in range(k1):
        th1 = th1_a if m1 == 0 else th1_b
        U = math.cos(th1) * P[0] + math.sin(th1) * P[1] - a[1]
        V = (P[2] - r[0]) / s1
        if revolute_elbow:
            beta = math.atan2(c3[1], c3[0])
            for th2, th23 in eq.type6(a[2], math.hypot(c3[0], c3[1]), U, V, free[1] + theta[1]):
                arms.append((th1, th2, th23 - beta))
        elif abs(e) < eq.EPS:
            # (U, V) = Rz(θ_2)·(e, p2y), p2y = −sin α_2·(c3z + r_3 + q_3): e = 0 is the course's type 3.
            for th2, p2y in eq.type3(-1.0, U, 1.0, V):
                arms.append((th1, th2, -p2y / s2a - c3[2]))
        else:
            rho2 = U * U + V * V - e * e
            if rho2 < -1e-12:
                continue
            root = math.sqrt(max(rho2, 0.0))
            for p2y in (root, -root):
                if p2y == -root and root == 0.0:         # a double root counts once
                    continue
                for th2 in eq.type2(-p2y, e, U, e, p2y, V):
                    arms.append((th1, th2, -p2y / s2a - c3[2]))
    R06 = T06[:3, :3]
    s4, s5 = math.sin(alpha[4]), math.sin(alpha[5])
    ca = np.array([math.cos(alpha[i]) for i in range(4)])   # the turns' constant cos α_i, sin α_i: once per call
    sa = np.array([math.sin(alpha[i]) for i in range(4)])
    out = np.empty((2 * len(arms), 6))
    count = 0
    F = np.empty((3, 4))
    M = np.empty((3, 3))
    N = np.empty((3, 3))
    for th1, th2, x3 in arms:
        # M = (R_{0,3}·Rot(x, α_3))ᵀ·R_{0,6} = Rz(θ_4)·Rx(α_4)·Rz(θ_5)·Rx(α_5)·Rz(θ_6)
        F[:, :] = 0.0
        F[0, 0] = F[1, 1] = F[2, 2] = 1.0
        th3 = x3 if revolute_elbow else theta[2]
        append_joint(F, ca[0], sa[0], 0.0, math.cos(th1), math.sin(th1), 0.0)      # _turn(F, α_0, θ_1)
        append_joint(F, ca[1], sa[1], 0.0, math.cos(th2), math.sin(th2), 0.0)
        append_joint(F, ca[2], sa[2], 0.0, math.cos(th3), math.sin(th3), 0.0)
        append_joint(F, ca[3], sa[3], 0.0, 1.0, 0.0, 0.0)                          # cos 0, sin 0
        _transpose_times(F, R06, M)
        c5 = min(1.0, max(-1.0, -s4 * s5 * M[2, 2]))
        k5, th5_a, th5_b = eq.type1_roots(1.0, 0.0, c5)
        for m5 in range(k5):
            th5 = th5_a if m5 == 0 else th5_b
            sth5 = math.sin(th5)
            if abs(sth5) < 1e-9:                         # wrist singular: keep θ_4, solve θ_6
                th4 = free[3] + theta[3]
                F[:, :] = 0.0
                F[0, 0] = F[1, 1] = F[2, 2] = 1.0
                _turn(F, 0.0, th4)
                _turn(F, alpha[4], th5)
                _turn(F, alpha[5], 0.0)                  # (Rz(θ_4)·Rx(α_4)·Rz(θ_5)·Rx(α_5))ᵀ·M = Rz(θ_6)
                _transpose_times(F, M, N)
                th6 = math.atan2(N[1, 0], N[0, 0])
            elif s4 * s5 != 0.0:           # the usual case, no lists: (s, c) of θ_4 and θ_6 in ratio, so Cramer's
                # rule holds however small sin θ_5 (type2_independent's absolute EPS on (sin α·sin θ_5)² would take
                # a wrist within 1e-5 rad of singular for dependent equations, and find no θ_4)
                th4 = eq.type2_root(0.0, s5 * sth5, M[0, 2], s5 * sth5, 0.0, M[1, 2])
                th6 = eq.type2_root(0.0, s4 * sth5, M[2, 0], -s4 * sth5, 0.0, M[2, 1])
            else:
                th4s = eq.type2(0.0, s5 * sth5, M[0, 2], s5 * sth5, 0.0, M[1, 2])
                th6s = eq.type2(0.0, s4 * sth5, M[2, 0], -s4 * sth5, 0.0, M[2, 1])
                if len(th4s) == 0 or len(th6s) == 0:
                    continue
                th4, th6 = th4s[0], th6s[0]
            out[count, 0], out[count, 1] = th1 - theta[0], th2 - theta[1]
            out[count, 2] = x3 - (theta[2] if revolute_elbow else r[2])
            out[count, 3], out[count, 4], out[count, 5] = th4 - theta[3], th5 - theta[4], th6 - theta[5]
            count += 1
    return out[:count]


@compiled
def _within_limits(q, q_ref, C, lo, hi, out):
    """out ← q with each revolute angle moved by a multiple of 2π into [lo, hi]: the representative
    closest to q_ref (clipped into the limits) if it is inside, else the next one below, else above;
    False when some joint cannot be brought inside (1e-9 of slack)."""
    two_pi = 2.0 * math.pi
    for i in range(q.size):
        if C[i, 5] != 0.0:                                 # prismatic: no turn to add
            out[i] = q[i]
            if not lo[i] - 1e-9 <= q[i] <= hi[i] + 1e-9:
                return False
            continue
        ref = min(max(q_ref[i], lo[i]), hi[i])
        base = ref - remainder(ref - q[i])             # q_i + 2πk, the one nearest ref
        for v in (base, base - two_pi, base + two_pi):
            if lo[i] - 1e-9 <= v <= hi[i] + 1e-9:
                out[i] = min(max(v, lo[i]), hi[i])
                break
        else:
            return False
    return True


@compiled
def _nearest_turn(q, q_ref, C, lo, hi, out):
    """out ← q with each revolute angle moved by a multiple of 2π to the representative closest to q_ref
    (clipped into the limits): how a candidate outside the limits is shown."""
    for i in range(q.size):
        if C[i, 5] != 0.0:
            out[i] = q[i]
        else:
            ref = min(max(q_ref[i], lo[i]), hi[i])
            out[i] = ref - remainder(ref - q[i])


@compiled
def _is_repeat(kept, count, q):
    """True when some row of kept[:count] is within 1e-9 of q in every entry (max |kept[j] − q| < 1e-9, read
    entry by entry: no temporary array per row)."""
    for j in range(count):
        row = kept[j]
        same = True
        for i in range(q.size):
            if not abs(row[i] - q[i]) < 1e-9:
                same = False
                break
        if same:
            return True
    return False


@compiled
def _finite(q):
    for v in q:
        if not math.isfinite(v):
            return False
    return True


@compiled
def _by_distance(kept, count, q_ref, diff):
    """The order of kept[:count] by ‖kept[j] − q_ref‖: np.argsort of the np.linalg.norm's (BLAS nrm2), diff (n,)
    the workspace of each difference. The squared distances summed in plain arithmetic give that same order
    whenever no two of them are within 1e-12 (relative: far beyond the rounding of either sum), at a tenth of
    the cost; a near tie is left to the norms."""
    n = q_ref.size
    squared = np.empty(count)
    for j in range(count):
        s = 0.0
        for i in range(n):
            d = kept[j, i] - q_ref[i]
            s += d * d
        squared[j] = s
    order = np.argsort(squared)
    for j in range(count - 1):
        if not squared[order[j + 1]] - squared[order[j]] > 1e-12 * squared[order[j + 1]]:
            distance = np.empty(count)                     # a near tie (or an overflow): the norms decide
            for k in range(count):
                for i in range(n):
                    diff[i] = kept[k, i] - q_ref[i]
                distance[k] = np.linalg.norm(diff)
            return np.argsort(distance)
    return order


@compiled
def select_solutions(K, ends, Q, T_d, rows, q_ref, tolerance):
    """The closed-form candidates Q (m, n) that reach T_d (task error ≤ tolerance), brought within the
    limits, without repeats, sorted by their distance to q_ref; then those that reach T_d only outside the
    limits, each revolute angle at its turn nearest q_ref, without repeats, sorted the same way. The chain is
    packed by ``kernels.pack`` (K (n, 9) = [C | lo | hi | wraps], ends = [base, tool]).

    Returns (A (k + k', n), k, error, reaching, finite): A's first k rows the solutions within the limits, the
    k' others after them; ``error`` the task error of A[0] when k > 0 (else NaN); ``reaching`` counts the
    candidates that reach T_d (within the limits or not, repeats included); ``finite`` False when some entry
    of A is not a finite number (the answer's guard, read here rather than row by row in Python). One array and
    four numbers: numba boxes each array it returns to Python at ~1 µs (it unpickles the array's type each time)."""
    C, base, tool, lo, hi = K, ends[0], ends[1], K[:, 6], K[:, 7]   # C: K's first six columns are the chain's
    m, n = Q.shape
    T = np.empty((3, 4))
    e = np.empty(6)
    Re = np.empty((3, 3))
    kept = np.empty((m, n))
    errors = np.empty(m)
    outside = np.empty((m, n))
    count, reaching, count_out = 0, 0, 0
    q_in = np.empty(n)
    for k in range(m):
        if not _finite(Q[k]):                              # a degenerate equation may give no number
            continue
        tool_pose(C, base, tool, Q[k], T)
        _pose_error(T, T_d, e, Re)                        # pose_error in this call's workspace Re
        s = 0.0
        for i in rows:
            s += e[i] * e[i]
        err = math.sqrt(s)
        if not err <= tolerance:
            continue
        reaching += 1
        if not _within_limits(Q[k], q_ref, C, lo, hi, q_in):
            _nearest_turn(Q[k], q_ref, C, lo, hi, q_in)
            if not _is_repeat(outside, count_out, q_in):
                outside[count_out] = q_in
                count_out += 1
            continue
        if not _is_repeat(kept, count, q_in):
            kept[count] = q_in
            errors[count] = err
            count += 1
    order = _by_distance(kept, count, q_ref, q_in)
    order_out = _by_distance(outside, count_out, q_ref, q_in)
    A = np.empty((count + count_out, n))
    for j in range(count):
        A[j] = kept[order[j]]
    for j in range(count_out):
        A[count + j] = outside[order_out[j]]
    finite = True
    for j in range(count + count_out):
        finite = finite and _finite(A[j])
    return A, count, errors[order[0]] if count else math.nan, reaching, finite


@compiled
def wrist_solutions(K, ends, table, inverses, T_d, q_ref, rows, tolerance):
    """The closed-form MGI of a spherical-wrist arm in one compiled call: :func:`wrist_candidates` for the
    world → tool T_d (q_ref fills what a singular wrist leaves free), checked and ordered by
    :func:`select_solutions` (same returns). ``table`` (6, 5) and ``inverses`` (3, 4, 4) = [base⁻¹, tool⁻¹,
    A_0⁻¹] as ``inverse_closed_form.wrist_constants`` gives them."""
    Q = wrist_candidates(T_d, q_ref, table, inverses[0], inverses[1], inverses[2])
    return select_solutions(K, ends, Q, T_d, rows, q_ref, tolerance)
