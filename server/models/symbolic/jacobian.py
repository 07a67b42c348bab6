"""Symbolic geometric Jacobian (ch. 5), its determinant and the singular configurations.

Column j of J (6×n, rows [v; ω], point O_{n+1}, axes of R_0):
revolute [z_j × (O_{n+1} − O_j); z_j], prismatic [z_j; 0], with z_j, O_j from T_{0,j} (products
left to right, regrouped into c_i, s_i, c_{ij}). The determinant is taken on the rows of the robot's
task (:func:`server.models.arm.differential.default_task`: the largest task its Jacobian can perform, e.g.
(v_x, v_y) for a planar 2R, all six rows for a 6-joint arm): det J_t when J_t is square, otherwise the
Gram determinant det(J_t·J_tᵀ), which vanishes exactly where J_t loses rank. Singular configurations
solve det = 0 factor by factor where sympy can.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import sympy as sp

from server.models.arm.differential import TASKS, default_task
from server.models.robot import Robot
from server.models.symbolic import render
from server.models.symbolic.answers import JacobianAnswer, SingularConfiguration
from server.models.symbolic.bounds import require_size
from server.models.symbolic.notation import Notation
from server.models.symbolic.table import SymbolicRobot, frames, inverse_transform, point_columns, symbolic_robot

ROW_NAMES = ("v_x", "v_y", "v_z", "ω_x", "ω_y", "ω_z")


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


def _jacobian_in_frame(table: SymbolicRobot, robot: Robot, k: int) -> sp.Matrix:
    """^kJ of the point O_n in the axes of R_k (1 ≤ k ≤ n). For a 6×6 J, det J = det ^kJ: rotating both
    row blocks by R_{k,0} and moving the point (a unimodular [[I, −[d]×], [0, I]]) keep the determinant,
    and the entries are far smaller (the course's "Jacobian in an intermediate frame"); with a spherical
    wrist (O_{n-2} = O_{n-1} = O_n) the matrix is block triangular."""
    notation, Ts, n = table.notation, table.transforms, len(table.transforms)
    rel: dict[int, sp.Matrix] = {k: sp.eye(4)}        # T_{k,j}
    for j in range(k + 1, n + 1):
        rel[j] = (rel[j - 1] * Ts[j - 1]).applyfunc(notation.regroup)
    back = sp.eye(4)                                  # T_{j,k}
    for j in range(k - 1, -1, -1):
        back = (Ts[j] * back).applyfunc(notation.regroup)
        rel[j] = inverse_transform(back).applyfunc(notation.regroup)
    J = point_columns([rel[j] for j in range(1, n + 1)], robot.joints, rel[n][:3, 3])
    return J.applyfunc(notation.regroup)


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
    return add_determinant(derivation, robot) if determinant else derivation


def add_determinant(d: JacobianDerivation, robot: Robot) -> JacobianDerivation:
    """Fill in d.det (simplified, trig form) and d.singular."""
    notation, n = d.table.notation, d.J.cols
    if d.task == "full" and d.square:
        M = _jacobian_in_frame(d.table, robot, max(1, n // 2))
    else:
        Jt = d.J.extract(list(d.rows), list(range(n)))
        M = Jt if d.square else Jt * Jt.T
    det = notation.reduce(M.det(method="berkowitz"))
    d.det = sp.Mul(*[notation.to_trig(f) for f in sp.Mul.make_args(det)])
    d.singular = _singularities(notation, d.det)
    return d
