"""Symbolic dynamic model by Lagrange's equations (ch. 9), for robots of at most
:data:`~server.models.core.limits.MAX_SYMBOLIC_DYNAMICS_JOINTS` joints.

Same conventions as :mod:`server.models.arm.dynamics` (derived there): G_i the centre of mass of body i,
    K = ½ q̇ᵀ A(q) q̇,  A(q) = Σ_i m_i J_viᵀ J_vi + J_ωiᵀ I_i⁰ J_ωi,  I_i⁰ = R_{0,i} I_i R_{0,i}ᵀ,
    V = −Σ_i m_i g₀ᵀ O_{G_i},  g(q) = ∂V/∂q,
    c_ijk = ½ (∂a_kj/∂q_i + ∂a_ki/∂q_j − ∂a_ij/∂q_k),  C_kj = Σ_i c_ijk q̇_i,
with g₀ = R_{world,0}ᵀ·(0, 0, −g) (gravity down the world z axis; ``g`` = 9.81 m/s² unless named as a
symbol). A body without inertial parameters (and none named as symbols) contributes nothing.
q̇_i is the symbol ``qdot_i``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import sympy as sp

from server.models.robot import Robot
from server.models.symbolic import render
from server.models.symbolic.answers import DynamicsAnswer
from server.models.symbolic.bounds import require_size
from server.models.symbolic.table import SymbolicRobot, exact, frames, point_columns, symbolic_robot


@dataclass
class DynamicsDerivation:
    table: SymbolicRobot
    qd: tuple[sp.Symbol, ...]
    K: sp.Expr                     # kinetic energy (course notation)
    V: sp.Expr                     # potential energy
    A: sp.Matrix                   # n×n
    christoffel: list[list[list[sp.Expr]]]  # c[i][j][k] = c_ijk
    C: sp.Matrix                   # n×n, C_kj = Σ_i c_ijk q̇_i
    g: sp.Matrix                   # n×1

    def in_q(self, expr: sp.Basic) -> sp.Basic:
        return self.table.notation.to_trig(sp.sympify(expr))

    def _christoffel_lines(self) -> list[tuple[str, str, sp.Expr]]:
        n = len(self.qd)
        return [(f"c{i + 1}{j + 1}{k + 1}", f"c_{{{i + 1}{j + 1}{k + 1}}}", self.christoffel[i][j][k])
                for k in range(n) for i in range(n) for j in range(i, n) if self.christoffel[i][j][k] != 0]

    def latex(self) -> str:
        sections = [("Energies", render.latex_align([("K", self.K), ("V", self.V)])),
                    ("Inertia matrix", render.latex_align([("A(q)", self.A)])),
                    ("Christoffel symbols (non-zero, $c_{ijk} = c_{jik}$)",
                     render.latex_align([(lx, e) for _, lx, e in self._christoffel_lines()]) if
                     self._christoffel_lines() else "All zero."),
                    ("Coriolis and centrifugal matrix", render.latex_align([("C(q,\\dot q)", self.C)])),
                    ("Gravity", render.latex_align([("g(q)", self.g)]))]
        return render.latex_document(f"Dynamic model of {self.table.robot.name}", sections)

    def mathml(self) -> dict[str, list[str]]:
        cq = "<mi>C</mi><mo>(</mo><mi>q</mi><mo>,</mo><mover><mi>q</mi><mo>&#729;</mo></mover><mo>)</mo>"
        return {"K": [render.math_block("<mi>K</mi>", self.K)], "V": [render.math_block("<mi>V</mi>", self.V)],
                "A": [render.math_block("<mi>A</mi><mo>(</mo><mi>q</mi><mo>)</mo>", self.A)],
                "christoffel": [render.math_block(render.mi("c", name[1:]), e)
                                for name, _, e in self._christoffel_lines()],
                "C": [render.math_block(cq, self.C)],
                "g": [render.math_block("<mi>g</mi><mo>(</mo><mi>q</mi><mo>)</mo>", self.g)]}

    def answer(self) -> DynamicsAnswer:
        """The derivation rendered: plain-text expressions, LaTeX and MathML."""
        n = len(self.qd)
        return DynamicsAnswer(
            K=render.text(self.K), V=render.text(self.V),
            A=render.matrix_text(self.A),
            christoffel=[[[render.text(self.christoffel[i][j][k]) for k in range(n)] for j in range(n)]
                         for i in range(n)],
            C=render.matrix_text(self.C),
            g=[render.text(e) for e in self.g],
            latex=self.latex(), mathml=self.mathml(),
            symbols=self.table.values(),
            missing_inertia=[i + 1 for i, b in enumerate(self.table.inertial) if b is None],
        )


def dynamics_derivation(robot: Robot, symbols: Sequence[str] = ()) -> DynamicsDerivation:
    """A(q), the c_ijk, C(q, q̇), g(q), K and V of ``robot`` (≤ MAX_SYMBOLIC_DYNAMICS_JOINTS joints)."""
    require_size("dynamics", robot)
    table = symbolic_robot(robot, symbols)
    nt = table.notation
    n = robot.dof
    q = nt.q
    qd = tuple(sp.Symbol(f"qdot_{i}", real=True) for i in range(1, n + 1))
    chain = frames(table)
    down = sp.Matrix([exact(v) for v in table.base_rotation.T @ [0.0, 0.0, -1.0]])
    g0 = table.gravity * down
    A, V = sp.zeros(n, n), sp.Integer(0)
    for i, body in enumerate(table.inertial):
        if body is None:
            continue
        mass, com, inertia = body
        R, O = chain[i][:3, :3], chain[i][:3, 3]
        G = (O + R * com).applyfunc(nt.regroup)
        J = point_columns(chain[:i + 1], robot.joints[:i + 1], G, n)
        Jv, Jw = J[:3, :], J[3:, :]
        I0 = R * inertia * R.T
        A += mass * Jv.T * Jv + Jw.T * I0 * Jw
        V += -mass * (g0.T * G)[0, 0]
    A = A.applyfunc(nt.reduce)
    V = nt.reduce(V)
    A_q = A.applyfunc(nt.to_trig)
    dA = [[[sp.diff(A_q[a, b], q[k]) for k in range(n)] for b in range(n)] for a in range(n)]
    c = [[[nt.reduce(nt.from_trig(sp.Rational(1, 2) * (dA[k][j][i] + dA[k][i][j] - dA[i][j][k])))
           for k in range(n)] for j in range(n)] for i in range(n)]
    C = sp.Matrix(n, n, lambda k, j: nt.reduce(sum((c[i][j][k] * qd[i] for i in range(n)), sp.Integer(0))))
    g = sp.Matrix([nt.reduce(nt.from_trig(sp.diff(nt.to_trig(V), q[k]))) for k in range(n)])
    qdv = sp.Matrix(qd)
    K = sp.expand(sp.Rational(1, 2) * (qdv.T * A * qdv)[0, 0])
    return DynamicsDerivation(table, qd, K, V, A, c, C, g)
