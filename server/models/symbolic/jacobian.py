"""Symbolic geometric Jacobian (ch. 5), its determinant and the singular configurations.

Column j of J (6×n, rows [v; ω], point O_{n+1}, axes of R_0):
revolute [z_j × (O_{n+1} − O_j); z_j], prismatic [z_j; 0], with z_j, O_j from T_{0,j} (products
left to right, regrouped into c_i, s_i, c_{ij}). The determinant is taken on the rows of the robot's
task (:func:`server.models.arm.differential.default_task`: the largest task its Jacobian can perform, e.g.
(v_x, v_y) for a planar 2R, all six rows for a 6-joint arm): det J_t when J_t is square, otherwise the
Gram determinant det(J_t·J_tᵀ), which vanishes exactly where J_t loses rank. Singular configurations
solve det = 0 factor by factor where sympy can.

How the determinant is obtained is planned before any expansion (:func:`plan_determinant`, numeric and cheap),
and said in the answer (``det_method``, ``det_note``):

* "wrist blocks" — a 6-joint arm with a spherical wrist (joints 4–6 revolute, a_4 = r_5 = a_5 = 0: z_4, z_5, z_6
  meet at the wrist centre P = O_4 = O_5). det J does not depend on the point (moving it multiplies J by the
  unimodular [[I, −[d]×], [0, I]]) nor on the axes (diag(R, R), det 1), so take J of P in the axes of R_3
  (the course's preferred frame, j = n/2): the wrist columns have no linear part, J = [[A, 0], [B, C]], and
  det J = det A · det C with A the 3×3 linear block of joints 1–3 and C = [z_4 z_5 z_6] in R_3 (course ch. 5).
* "intermediate frame" — another square 6×6 J: J in the axes of R_j or R_{j+1} (j = n/2) of the point O_j or
  O_{j+1}, whichever leaves the most zero entries (far smaller entries), expanded.
* "square" / "gram" — a smaller task: det J_t, or det(J_t·J_tᵀ) when J_t has fewer rows than joints.
* "identically zero" — J_t has rank < its rows at every configuration (checked at random q): det ≡ 0, said,
  not expanded.
* "refused" — det(J_t·J_tᵀ) of a robot of ``MAX_GRAM_JOINTS`` + 1 joints or more (e.g. the PRRRRP's 4×6
  position-yaw task, the Panda's 6×7 J): the Gram expansion does not finish within the bound (measured: both
  exceed 20 s), so it is not started; the note says why, and the rank of the 6-row J.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import sympy as sp

from server.models.arm.differential import ROW_NAMES, TASKS, default_task, tool_jacobian
from server.models.arm.geometric import forward
from server.models.robot import Robot
from server.models.symbolic import render
from server.models.symbolic.answers import JacobianAnswer, SingularConfiguration
from server.models.symbolic.bounds import require_size
from server.models.symbolic.notation import Notation
from server.models.symbolic.table import SymbolicRobot, frames, inverse_transform, point_columns, symbolic_robot

#: Largest number of joints for which det(J_t·J_tᵀ) of a non-square task is expanded (6 joints measured over
#: the 20 s bound: PRRRRP 4×6, Panda 6×7).
MAX_GRAM_JOINTS = 5
#: Random configurations at which the structural rank of J_t is read.
RANK_PROBES = 3


@dataclass(frozen=True)
class Singularity:
    """A factor of det that depends on q (``expr``, with its text ``condition`` and ``latex``) and its roots
    {joint variable: root} when it involves one joint variable; ``note`` says why not otherwise."""

    condition: str
    latex: str
    expr: sp.Expr
    solutions: list[dict[str, str]] = field(default_factory=list)
    note: str | None = None


@dataclass
class JacobianDerivation:
    table: SymbolicRobot
    frames: list[sp.Matrix]        # T_{0,j}, j = 1…n (course notation)
    J: sp.Matrix                   # 6×n, course notation
    task: str                      # the task whose rows give the determinant
    rows: tuple[int, ...]
    square: bool                   # det J_t (True) or det(J_t·J_tᵀ) (False)
    det: sp.Expr | None = None     # simplified, as a function of q (trig); None until computed
    singular: list[Singularity] = field(default_factory=list)
    det_method: str = ""           # how det is obtained (see the module docstring)
    det_note: str | None = None    # why there is no determinant, or what the technique did

    @property
    def det_of(self) -> str:
        rows = ", ".join(ROW_NAMES[r] for r in self.rows)
        return f"det J_t, J_t = rows ({rows}) of J" if self.square else \
            f"det(J_t·J_tᵀ), J_t = rows ({rows}) of J (J_t is not square)"

    def det_course(self) -> sp.Expr:
        return self.table.notation.from_trig(self.det)

    def in_q(self, expr: sp.Basic) -> sp.Basic:
        return self.table.notation.to_trig(sp.sympify(expr))

    def latex(self) -> str:
        if self.det is None:
            return render.latex_document(f"Jacobian of {self.table.robot.name}", [
                ("Geometric Jacobian (point $O_{n+1}$, axes of $R_0$)", render.latex_align([("J", self.J)]))])
        det_name = "\\det J_t" if self.square else "\\det(J_t J_t^T)"
        sections = [("Geometric Jacobian (point $O_{n+1}$, axes of $R_0$)", render.latex_align([("J", self.J)])),
                    ("Determinant", self.det_of + "\n" + render.latex_align([(det_name, self.det_course())]))]
        if self.singular:
            body = "\n".join(f"\\[ {s.latex} = 0 \\]" for s in self.singular)
            sections.append(("Singular configurations", body))
        return render.latex_document(f"Jacobian of {self.table.robot.name}", sections)

    def mathml(self) -> dict[str, list[str]]:
        det_mi = "<mi>det</mi><msub><mi>J</mi><mi>t</mi></msub>" if self.square else \
            "<mi>det</mi><mo>(</mo><msub><mi>J</mi><mi>t</mi></msub><msubsup><mi>J</mi><mi>t</mi><mi>T</mi></msubsup><mo>)</mo>"
        if self.det is None:
            return {"J": [render.math_block("<mi>J</mi>", self.J)], "det": [], "singular": []}
        return {"J": [render.math_block("<mi>J</mi>", self.J)],
                "det": [render.math_block(det_mi, self.det_course())],
                "singular": [f'<math display="block"><mrow>{render.mathml(s.expr)}'
                             f'<mo>=</mo><mn>0</mn></mrow></math>' for s in self.singular]}

    def answer(self) -> JacobianAnswer:
        """The derivation rendered: plain-text expressions, LaTeX and MathML (det None until computed)."""
        return JacobianAnswer(
            J=render.matrix_text(self.J),
            det=None if self.det is None else render.text(self.det_course()),
            det_q=None if self.det is None else render.text(self.det),
            det_of=self.det_of,
            task=self.task,
            det_method=self.det_method,
            det_note=self.det_note,
            singular_configurations=[SingularConfiguration(s.condition, s.latex, s.solutions, s.note)
                                     for s in self.singular],
            latex=self.latex(),
            mathml=self.mathml(),
            symbols=self.table.values(),
        )


def _singularities(notation: Notation, det: sp.Expr) -> list[Singularity]:
    """One entry per factor of det that depends on q: the factor, and its roots when it involves a single
    joint variable (a factor relating several is stated, not solved)."""
    out = []
    qset = set(notation.q)
    for factor in {f.as_base_exp()[0] for f in sp.Mul.make_args(det)}:
        unknowns = sorted(factor.free_symbols & qset, key=str)
        if not unknowns:
            continue
        condition, latex = f"{render.text(factor)} = 0", render.latex(factor)
        if len(unknowns) == 1:
            try:
                roots = sp.solve(factor, unknowns[0])
            except (NotImplementedError, ValueError):
                roots = []
            solutions = [{str(unknowns[0]): render.text(r)} for r in roots if r.is_real is not False]
            out.append(Singularity(condition, latex, factor, solutions))
        else:
            note = "a relation between " + ", ".join(map(str, unknowns)) + " (not solved)"
            out.append(Singularity(condition, latex, factor, note=note))
    return out


def _jacobian_in_frame(table: SymbolicRobot, robot: Robot, k: int, point: int | None = None) -> sp.Matrix:
    """^kJ of the point O_point (default O_n) in the axes of R_k (1 ≤ k ≤ n). For a 6×6 J, det J = det ^kJ:
    rotating both row blocks by R_{k,0} and moving the point (a unimodular [[I, −[d]×], [0, I]]) keep the
    determinant, and the entries are far smaller (the course's "Jacobian in an intermediate frame"); with a
    spherical wrist (O_{n-2} = O_{n-1} = O_n) the matrix is block triangular."""
    notation, Ts, n = table.notation, table.transforms, len(table.transforms)
    rel: dict[int, sp.Matrix] = {k: sp.eye(4)}        # T_{k,j}
    for j in range(k + 1, n + 1):
        rel[j] = (rel[j - 1] * Ts[j - 1]).applyfunc(notation.regroup)
    back = sp.eye(4)                                  # T_{j,k}
    for j in range(k - 1, -1, -1):
        back = (Ts[j] * back).applyfunc(notation.regroup)
        rel[j] = inverse_transform(back).applyfunc(notation.regroup)
    J = point_columns([rel[j] for j in range(1, n + 1)], robot.joints, rel[n if point is None else point][:3, 3])
    return J.applyfunc(notation.regroup)


def _preferred_jacobian(table: SymbolicRobot, robot: Robot) -> sp.Matrix:
    """The course's preferred form of a 6×6 J (ch. 5: frame R_j, j = Ent(n/2), point O_{j+1}), tried with the
    frames R_j, R_{j+1} and the points O_j, O_{j+1} (det is the same for all): the one with the most zero
    entries, then the fewest operations, is expanded. On the UR5 the Berkowitz expansion and its reduction
    take 0.5 s from O_4 in R_4 against 8 s from O_6 in R_3."""
    n = robot.dof
    j = max(1, n // 2)
    options = [_jacobian_in_frame(table, robot, k, p) for k in (j, min(j + 1, n)) for p in (k, min(k + 1, n))]
    return min(options, key=lambda M: (-sum(1 for e in M if e == 0), sum(sp.count_ops(e) for e in M)))


def jacobian_derivation(robot: Robot, symbols: Sequence[str] = (), determinant: bool = True) -> JacobianDerivation:
    """The symbolic Jacobian of ``robot`` at the tool point; with ``determinant`` also det and the
    singular configurations (:func:`add_determinant`, the slow part); at most MAX_SYMBOLIC_JOINTS joints."""
    require_size("jacobian", robot)
    table = symbolic_robot(robot, symbols)
    notation = table.notation
    chain = frames(table)
    T = chain[-1] if chain else sp.eye(4)
    p = (T * table.tool)[:3, 3].applyfunc(notation.regroup)
    n = len(chain)
    J = point_columns(chain, robot.joints, p)
    J = J.applyfunc(lambda e: sp.factor_terms(notation.regroup(e)))
    task = default_task(robot)
    rows = TASKS[task]
    derivation = JacobianDerivation(table, chain, J, task, rows, len(rows) == n)
    derivation.det_method, derivation.det_note = plan_determinant(robot, rows)
    return add_determinant(derivation, robot) if determinant else derivation


def spherical_wrist(robot: Robot) -> bool:
    """Joints 4–6 revolute with a_4 = r_5 = a_5 = 0 (DHM): z_4, z_5, z_6 meet at O_4 = O_5 (6-joint arms)."""
    if robot.dof != 6:
        return False
    j4, j5, j6 = robot.joints[3], robot.joints[4], robot.joints[5]
    return (not (j4.is_prismatic or j5.is_prismatic or j6.is_prismatic)
            and j5.a == 0.0 and j5.r == 0.0 and j6.a == 0.0)


def structural_rank(robot: Robot, rows: Sequence[int]) -> int:
    """The largest numerical rank of the ``rows`` of the tool Jacobian at RANK_PROBES random configurations
    within the limits (a rank lower everywhere is the structure's, not a singularity's)."""
    rng = np.random.default_rng(7)
    best = 0
    for _ in range(RANK_PROBES):
        q = rng.uniform(np.maximum(robot.q_lower, -3.0), np.minimum(robot.q_upper, 3.0))
        J = tool_jacobian(robot, forward(robot, q))[list(rows)]
        best = max(best, int(np.linalg.matrix_rank(J, tol=1e-9 * max(1.0, float(np.abs(J).max())))))
    return best


def plan_determinant(robot: Robot, rows: Sequence[int]) -> tuple[str, str | None]:
    """(det_method, det_note) of the task ``rows``, decided before any symbolic expansion (module docstring)."""
    m, n = len(rows), robot.dof
    names = ", ".join(ROW_NAMES[r] for r in rows)
    rank = structural_rank(robot, rows)
    if rank < min(m, n):
        return "identically zero", (f"J_t (rows {names}) has rank {rank} < {min(m, n)} at every configuration: "
                                    "its determinant is identically 0 (the structure, not a singularity)")
    if m == n:
        if m == 6 and spherical_wrist(robot):
            return "wrist blocks", ("spherical wrist: J of the wrist centre O_4 = O_5 in the axes of R_3 is block "
                                    "triangular [[A, 0], [B, C]], det J = det A · det C")
        if m == 6:
            return "intermediate frame", (f"J in the axes of R_{max(1, n // 2)} or R_{max(1, n // 2) + 1}, of the "
                                          "point among O_j, O_{j+1} that leaves the most zeros, expanded (no "
                                          "spherical wrist)")
        return "square", None
    if n > MAX_GRAM_JOINTS:
        full = structural_rank(robot, range(6))
        why = (f"the 6-row J has rank {full} < 6 at every configuration: det J ≡ 0 and no full-pose task"
               if full < 6 and n == 6 else f"{n} joints for {m} rows: {n - m} redundant")
        return "refused", (f"J_t (rows {names}) is {m}×{n}: it has no determinant ({why}). Its singularities are "
                           f"where all its {m}×{m} minors vanish; det(J_t·J_tᵀ) is not expanded for more than "
                           f"{MAX_GRAM_JOINTS} joints (it does not finish within the bound)")
    return "gram", None


def _wrist_blocks(table: SymbolicRobot, robot: Robot) -> sp.Expr:
    """det A · det C of J at the wrist centre P = O_4 = O_5 in the axes of R_3 (see the module docstring)."""
    notation, Ts, n, k = table.notation, table.transforms, len(table.transforms), 3
    rel: dict[int, sp.Matrix] = {k: sp.eye(4)}        # T_{3,j}
    for j in range(k + 1, n + 1):
        rel[j] = (rel[j - 1] * Ts[j - 1]).applyfunc(notation.regroup)
    back = sp.eye(4)
    for j in range(k - 1, -1, -1):
        back = (Ts[j] * back).applyfunc(notation.regroup)
        rel[j] = inverse_transform(back).applyfunc(notation.regroup)
    P = rel[5][:3, 3]
    J = point_columns([rel[j] for j in range(1, n + 1)], robot.joints, P).applyfunc(notation.regroup)
    A, C = J[:3, :3], J[3:, 3:]
    return notation.reduce(A.det(method="berkowitz")) * notation.reduce(C.det(method="berkowitz"))


def add_determinant(d: JacobianDerivation, robot: Robot) -> JacobianDerivation:
    """Fill in d.det (simplified, trig form) and d.singular, by the planned ``d.det_method``."""
    notation, n = d.table.notation, d.J.cols
    method = d.det_method or plan_determinant(robot, d.rows)[0]
    if method == "refused":
        return d
    if method == "identically zero":
        d.det = sp.Integer(0)
        return d
    if method == "wrist blocks":
        det = notation.reduce(_wrist_blocks(d.table, robot))
    else:
        if method == "intermediate frame":
            M = _preferred_jacobian(d.table, robot)
        else:
            Jt = d.J.extract(list(d.rows), list(range(n)))
            M = Jt if d.square else Jt * Jt.T
        det = notation.reduce(M.det(method="berkowitz"))
    d.det = sp.Mul(*[notation.to_trig(f) for f in sp.Mul.make_args(det)])
    d.singular = _singularities(notation, d.det)
    return d
