"""Closed-form inverse geometric models (MGI, chapter 4), recognised from the structure of the DHM table.

A family is recognised from σ_i, α_{i-1}, a_{i-1}, r_i only, so a user's own table of the same structure
is solved like the preset. Each solver returns *every* candidate q (n,) built from the equation types of
``server.models.engine.equations``; the caller checks each one with the forward model.

Families
    ``parallel``  all α_{i-1} ∈ {0, π} (every z_i parallel to z_0), 2 or 3 revolute joints and at most one
        prismatic joint: planar 2R (task x, y), planar 3R (x, y, yaw), RRP (x, y, z), SCARA RRPR
        (x, y, z, yaw). Revolute joint k turns the chain about z_0 by ψ_k = ±θ_k (sign of z_k·z_0); the
        constant links between two revolute joints reduce the plane problem to a type 6 (two-link arm);
        the prismatic joint gives z directly.
    ``wrist``  six joints ending in a spherical wrist (a_4 = r_5 = a_5 = 0, |sin α_4| = |sin α_5| = 1,
        joints 4–6 revolute), a shoulder with |sin α_1| = 1, and either a revolute elbow parallel to the
        shoulder (α_2 = 0, a_2 ≠ 0: Puma 560, Stäubli TX2-60, up to 8 solutions) or a prismatic arm with
        |sin α_2| = 1 (RRPRRR / Stanford, up to 4 solutions in range). The wrist centre O_4 depends on
        q_1..q_3 only: q_1 from a type 1, (q_2, q_3) from a type 6 (revolute elbow) or a type 3 / sum of
        squares (prismatic arm); then R_{3,6} = R_{0,3}ᵀ·R_{0,6} gives q_5 (type 1), q_4 and q_6 (type 2).
    ``three_parallel``  six revolute joints with z_2 ∥ z_3 ∥ z_4 (α_2 = α_3 = 0, a_2, a_3 ≠ 0), |sin α_1| =
        |sin α_4| = |sin α_5| = 1 and a_4 = a_5 = 0: the UR3/5/10 arms, no spherical wrist, up to 8 solutions.
        O_5 = O_6 − r_6·z_6 has a constant coordinate along z_2 in R_1 (the offsets r_2 + r_3 + r_4 and r_5·z_5
        ⟂ z_2 move nothing along it): q_1 from a type 1; z_6·z_4 = −sin α_4·sin α_5·cos θ_5 gives q_5 (type 1);
        z_4 seen in R_6 gives q_6; then T_{1,4} = T_{0,1}⁻¹·T_{0,6}·T_{4,6}⁻¹ is a planar two-link arm (type 6)
        for q_2, q_3, and its rotation about z gives q_4.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from server.models.core.spatial import inverse_transform
from server.models.engine import closed_form, dhm_transform
from server.models.engine import equations as eq
from server.models.robot import Robot

ANGLE_TOL = 1e-9


@dataclass(frozen=True)
class ClosedForm:
    """A recognised family: its name, the task it solves (``differential.TASKS``) and a short description."""

    family: str
    task: str
    description: str


def _is(angle: float, value: float) -> bool:
    return abs(math.remainder(angle - value, 2 * math.pi)) < ANGLE_TOL


_UNKNOWN = object()


def recognise(robot: Robot) -> ClosedForm | None:
    """The closed-form family of ``robot`` from its DHM table, or None when there is none (kept on the
    immutable robot after the first call).

    Examples
    --------
    The Stanford-type RRPRRR arm of ch. 4 has a spherical wrist, the UR5 three parallel axes; the 7-joint Panda
    has no closed form here (redundant: its MGI is numeric):

    >>> from server.models.presets import load_preset
    >>> [recognise(load_preset(name)).family for name in ("planar_2r", "rrprrr", "ur5")]
    ['parallel', 'wrist', 'three_parallel']
    >>> recognise(load_preset("rrprrr")).task, recognise(load_preset("panda")) is None
    ('full', True)
    """
    known = robot.kept("closed_form", _UNKNOWN)             # None is a known answer: no closed form
    return robot.memo("closed_form", lambda: _recognise(robot)) if known is _UNKNOWN else known


def _recognise(robot: Robot) -> ClosedForm | None:
    joints = robot.joints
    if all(_is(j.alpha, 0.0) or _is(j.alpha, math.pi) for j in joints):
        n_rev, n_pri = robot.structure.count("R"), robot.structure.count("P")
        flat_prismatic = all(abs(j.theta) < ANGLE_TOL for j in joints if j.sigma)
        if joints[0].sigma == 0 and n_rev in (2, 3) and n_pri <= 1 and flat_prismatic:
            task = {(2, 0): "planar", (3, 0): "planar_pose", (2, 1): "position", (3, 1): "position_yaw"}[(n_rev, n_pri)]
            return ClosedForm("parallel", task, f"parallel axes, {robot.structure}: planar two-link arm (type 6)")
    if robot.dof == 6 and robot.structure in ("RRRRRR", "RRPRRR"):
        j = joints
        wrist = (abs(j[4].a) < ANGLE_TOL and abs(j[4].r) < ANGLE_TOL and abs(j[5].a) < ANGLE_TOL
                 and abs(abs(math.sin(j[4].alpha)) - 1) < ANGLE_TOL and abs(abs(math.sin(j[5].alpha)) - 1) < ANGLE_TOL)
        shoulder = abs(abs(math.sin(j[1].alpha)) - 1) < ANGLE_TOL
        if j[2].sigma == 0:
            elbow = _is(j[2].alpha, 0.0) and abs(j[2].a) > ANGLE_TOL
        else:
            elbow = abs(abs(math.sin(j[2].alpha)) - 1) < ANGLE_TOL
        if wrist and shoulder and elbow:
            return ClosedForm("wrist", "full", f"{robot.structure} with a spherical wrist (types 1, 6/3, 2)")
        if robot.structure == "RRRRRR" and _three_parallel(j):
            return ClosedForm("three_parallel", "full",
                              "RRRRRR with z_2 ∥ z_3 ∥ z_4, no spherical wrist: UR type (types 1, 1, 6)")
    return None


def _three_parallel(j: tuple) -> bool:
    """The UR family: α_2 = α_3 = 0 with a_2, a_3 ≠ 0, |sin α_1| = |sin α_4| = |sin α_5| = 1, a_4 = a_5 = 0."""
    def perpendicular(alpha: float) -> bool:
        return abs(abs(math.sin(alpha)) - 1) < ANGLE_TOL
    return (_is(j[2].alpha, 0.0) and _is(j[3].alpha, 0.0) and abs(j[2].a) > ANGLE_TOL and abs(j[3].a) > ANGLE_TOL
            and perpendicular(j[1].alpha) and perpendicular(j[4].alpha) and perpendicular(j[5].alpha)
            and abs(j[4].a) < ANGLE_TOL and abs(j[5].a) < ANGLE_TOL)


# --- parallel-axes chains -----------------------------------------------------------------------

def _solve_parallel(robot: Robot, T: np.ndarray, free: np.ndarray) -> list[np.ndarray]:
    """Parallel-axes chains: plane problem as a two-link arm (type 6), z from the prismatic joint."""
    Tl = inverse_transform(robot.base) @ T           # target in R_0
    joints = robot.joints
    n = len(joints)
    sign = []                                        # s_i = z_i·z_0 = ±1
    s = 1.0
    for jt in joints:
        s *= 1.0 if _is(jt.alpha, 0.0) else -1.0
        sign.append(s)
    rev = [i for i, jt in enumerate(joints) if not jt.sigma]
    pri = [i for i, jt in enumerate(joints) if jt.sigma]
    # Links in the plane: a_{i-1} lies along x_{i-1}, whose direction is fixed between revolute joints.
    # P_xy = L_0 + Rz(Ψ_1)·L_1 + Rz(Ψ_2)·L_2 (+ Rz(Ψ_3)·L_3), Ψ_k = ψ_1 + … + ψ_k, ψ_k = s_k·θ_k.
    links = [np.zeros(2) for _ in range(len(rev) + 1)]
    for i, jt in enumerate(joints):
        k = sum(1 for r in rev if r < i)             # revolute joints before joint i
        links[k][0] += jt.a
    tool = robot.tool
    links[-1] += np.array([tool[0, 3], sign[-1] * tool[1, 3]])
    # Tool x axis in the plane, relative to x_n: yaw offset of the tool.
    tool_yaw = math.atan2(sign[-1] * tool[1, 0], tool[0, 0])
    p = Tl[:3, 3]
    target = p[:2] - links[0]
    psi_sets: list[list[float]] = []
    if len(rev) == 3:
        yaw = math.atan2(Tl[1, 0], Tl[0, 0]) - tool_yaw      # Ψ_3
        c, s_ = math.cos(yaw), math.sin(yaw)
        target = target - np.array([c * links[3][0] - s_ * links[3][1], s_ * links[3][0] + c * links[3][1]])
        pairs = _two_link(links[1], links[2], target, free_first=sign[rev[0]] * (free[rev[0]] + joints[rev[0]].theta))
        for psi1, psi2 in pairs:
            psi_sets.append([psi1, psi2, yaw - psi1 - psi2])
    else:
        pairs = _two_link(links[1], links[2], target, free_first=sign[rev[0]] * (free[rev[0]] + joints[rev[0]].theta))
        psi_sets = [[a, b] for a, b in pairs]
    out = []
    for psis in psi_sets:
        q = np.array(free, dtype=float)
        for k, i in enumerate(rev):
            q[i] = sign[i] * psis[k] - joints[i].theta
        if pri:
            i = pri[0]
            # z of the tool point: Σ s_i·r_i (+ s_i·q_i for the prismatic joint) + s_n·t_z
            z_const = sum(sign[k] * joints[k].r for k in range(n)) + sign[-1] * tool[2, 3]
            q[i] = (p[2] - z_const) / sign[i]
        out.append(q)
    return out


def _two_link(L1: np.ndarray, L2: np.ndarray, target: np.ndarray, free_first: float) -> list[tuple[float, float]]:
    """World angles (Ψ_1, ψ_2) with Rz(Ψ_1)·(L_1 + Rz(ψ_2)·L_2) = target (type 6, L_1 along x)."""
    X, Y = float(L1[0]), float(np.hypot(*L2))
    beta = math.atan2(L2[1], L2[0])
    if Y < eq.EPS:                                   # the second joint moves nothing in the plane
        psi1 = math.atan2(target[1], target[0])
        return [(psi1, 0.0)] if abs(np.hypot(*target) - X) < 1e-9 else []
    return [(a, b - beta) for a, b in eq.type6(X, Y, float(target[0]), float(target[1]), free=free_first)]


# --- spherical-wrist arms ------------------------------------------------------------------------

def wrist_constants(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """The target-independent inputs of ``closed_form.wrist_candidates`` (kept on the immutable robot): the table
    (6, 5) of (a_{i-1}, α_{i-1}, r_i, θ_i, σ_i) and, stacked in one array (3, 4, 4), base⁻¹, tool⁻¹ and
    A_0⁻¹ = (Rot(x, α_0)·Trans(x, a_0))⁻¹."""
    j = robot.joints
    return robot.memo("wrist_constants", lambda: (
        np.array([[jt.a, jt.alpha, jt.r, jt.theta, jt.sigma] for jt in j], dtype=float),
        np.stack([inverse_transform(robot.base), inverse_transform(robot.tool),
                  inverse_transform(dhm_transform(j[0].a, j[0].alpha, 0.0, 0.0))]).astype(float, order="C")))


def _solve_wrist(robot: Robot, T: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Every candidate q (k, 6) of a spherical-wrist arm for world → tool T (``closed_form.wrist_candidates``)."""
    table, inverses = wrist_constants(robot)
    return closed_form.wrist_candidates(np.ascontiguousarray(T, dtype=float), np.ascontiguousarray(free, dtype=float),
                                        table, inverses[0], inverses[1], inverses[2])


def candidates(robot: Robot, form: ClosedForm, T: np.ndarray, free: np.ndarray) -> list[np.ndarray] | np.ndarray:
    """Every closed-form candidate q reaching world → tool ``T`` (unchecked), as rows (k, n); ``free``
    fills the joints a singular case leaves undetermined (and the joints a family does not solve)."""
    if form.family == "parallel":
        return _solve_parallel(robot, T, free)
    if form.family == "three_parallel":
        return _solve_three_parallel(robot, T, free)
    return _solve_wrist(robot, T, free)


# --- three parallel axes (UR type) ---------------------------------------------------------------

def _offset_along_z2(robot: Robot) -> float:
    """d = z_2·(O_5 − O_1), constant for the family (kept on the robot): read off the frames at q = 0."""
    def build() -> float:
        F = np.eye(4)
        frames = []
        for jt in robot.joints:
            F = F @ dhm_transform(jt.a, jt.alpha, jt.r, jt.theta)
            frames.append(F)
        return float(frames[1][:3, 2] @ (frames[4][:3, 3] - frames[0][:3, 3]))
    return robot.memo("offset_along_z2", build)


def _solve_three_parallel(robot: Robot, T: np.ndarray, free: np.ndarray) -> list[np.ndarray]:
    """Every candidate q of a UR-type arm for world → tool T (angles θ_i, then q_i = θ_i − θ_i's constant)."""
    j = robot.joints
    T06 = inverse_transform(robot.base) @ T @ inverse_transform(robot.tool)
    A0_inv = inverse_transform(dhm_transform(j[0].a, j[0].alpha, 0.0, 0.0))
    P = A0_inv[:3, :3] @ (T06[:3, 3] - j[5].r * T06[:3, 2]) + A0_inv[:3, 3]     # O_5 before Rz(θ_1)
    s1, s4, s5 = math.sin(j[1].alpha), math.sin(j[4].alpha), math.sin(j[5].alpha)
    out = []
    # z_2 in R_1 is (0, −sin α_1, 0): −s1·(−sin θ_1·P_x + cos θ_1·P_y) = d
    for th1 in eq.type1(-s1 * P[1], s1 * P[0], _offset_along_z2(robot), free[0] + j[0].theta):
        T01 = dhm_transform(j[0].a, j[0].alpha, j[0].r, th1)
        z4 = T01[:3, :3] @ np.array([0.0, -s1, 0.0])
        c5 = min(1.0, max(-1.0, -float(T06[:3, 2] @ z4) / (s4 * s5)))
        for th5 in eq.type1(1.0, 0.0, c5):
            v = T06[:3, :3].T @ z4                 # z_4 in R_6 = s4·(sin θ_5·cos θ_6, −sin θ_5·sin θ_6, −s5·cos θ_5)
            k = s4 * math.sin(th5)
            th6 = math.atan2(-v[1] / k, v[0] / k) if abs(k) > 1e-9 else free[5] + j[5].theta   # wrist singular
            T46 = dhm_transform(j[4].a, j[4].alpha, j[4].r, th5) @ dhm_transform(j[5].a, j[5].alpha, j[5].r, th6)
            M = inverse_transform(dhm_transform(j[1].a, j[1].alpha, 0.0, 0.0)) @ inverse_transform(T01) @ T06 \
                @ inverse_transform(T46)                # Rz(θ_2)·…·Rz(θ_4) with offsets along z: planar
            for th2, th3 in eq.type6(j[2].a, j[3].a, float(M[0, 3]), float(M[1, 3]), free[1] + j[1].theta):
                th4 = math.atan2(M[1, 0], M[0, 0]) - th2 - th3
                out.append(np.array([th1, th2, th3, th4, th5, th6]) - np.array([jt.theta for jt in j]))
    return out
