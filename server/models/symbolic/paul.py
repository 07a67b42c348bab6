"""Paul's method for the inverse geometric model (ch. 4): the matrix equation of a split p, its scalar
equations, and the course's equation type of each one.

With U_0 = T*_{0,n} the desired situation of R_n (its entries named as in the ch. 3 algorithm:
column x_n = (x_x, x_y, x_z), y_n = (y_x, …), z_n = (z_x, …), origin (p_x, p_y, p_z)), the split p
(0 ≤ p ≤ n−1) is
    T_{p,p-1}(q_p) ··· T_{1,0}(q_1) · U_0 = T_{p,p+1}(q_{p+1}) ··· T_{n-1,n}(q_n),
whose columns x, z and the origin give 9 scalar equations (column y, redundant, is not used).
Types (numbering of :mod:`server.models.engine.equations`, i revolute, j second unknown):
  1  X·cos q_i + Y·sin q_i = Z (one unknown)
  2  two type-1 equations in the same q_i (solved linearly for sin and cos)
  3  X1·q_j·sin q_i = Y1, X2·q_j·cos q_i = Y2 (q_j prismatic)
  4  X1·sin q_i = Y1 + Z1·q_j, X2·cos q_i = Y2 + Z2·q_j (q_j prismatic)
  5  W·sin q_j = X·cos q_i + Y·sin q_i + Z1, W·cos q_j = X·sin q_i − Y·cos q_i + Z2
  6  X·cos q_i + Y·cos(q_i + q_j) = Z1, X·sin q_i + Y·sin(q_i + q_j) = Z2
  7  W1·cos q_j + W2·sin q_j = X·cos q_i + Y·sin q_i + Z1, W1·sin q_j − W2·cos q_j = X·sin q_i − Y·cos q_i + Z2
and "linear" for X·q_j = Y in a prismatic q_j alone (the direct case the notes do not number).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from itertools import combinations
from typing import Sequence

import sympy as sp

from server.models.core.errors import ModelInputError
from server.models.robot import Robot
from server.models.symbolic import render
from server.models.symbolic.answers import PaulAnswer, PaulEquationAnswer, PaulSystem
from server.models.symbolic.bounds import require_size
from server.models.symbolic.notation import Notation
from server.models.symbolic.table import SymbolicRobot, inverse_transform, symbolic_robot

FORMS = {
    "linear": "X·q_j = Y",
    "1": "X·cos q_i + Y·sin q_i = Z",
    "2": "X1·sin q_i + Y1·cos q_i = Z1 and X2·sin q_i + Y2·cos q_i = Z2",
    "3": "X1·q_j·sin q_i = Y1 and X2·q_j·cos q_i = Y2",
    "4": "X1·sin q_i = Y1 + Z1·q_j and X2·cos q_i = Y2 + Z2·q_j",
    "5": "W·sin q_j = X·cos q_i + Y·sin q_i + Z1 and W·cos q_j = X·sin q_i − Y·cos q_i + Z2",
    "6": "X·cos q_i + Y·cos(q_i + q_j) = Z1 and X·sin q_i + Y·sin(q_i + q_j) = Z2",
    "7": "W1·cos q_j + W2·sin q_j = X·cos q_i + Y·sin q_i + Z1 and "
         "W1·sin q_j − W2·cos q_j = X·sin q_i − Y·cos q_i + Z2",
}
_COLUMNS = (0, 2, 3)


def target_matrix() -> sp.Matrix:
    """U_0 = T*_{0,n} with symbolic entries x_x … p_z."""
    rows = []
    for axis in "xyz":
        rows.append([sp.Symbol(f"{col}_{axis}", real=True) for col in "xyzp"])
    return sp.Matrix(rows + [[0, 0, 0, 1]])


@dataclass
class PaulEquation:
    lhs: sp.Expr
    rhs: sp.Expr
    cell: tuple[int, int]
    unknowns: list[sp.Symbol]
    type: str | None = None
    coefficients: dict[str, sp.Expr] = field(default_factory=dict)
    partner: int | None = None
    step: int | None = None                       # resolution step at which it becomes solvable
    known: list[sp.Symbol] = field(default_factory=list)  # joint variables taken as known then


@dataclass
class PaulDerivation:
    table: SymbolicRobot
    p: int
    left: sp.Matrix
    right: sp.Matrix
    equations: list[PaulEquation]
    systems: list[PaulSystem]

    def matrix_equation(self) -> str:
        n, p = len(self.table.transforms), self.p
        left = {0: "", 1: "T1,0 · "}.get(p, f"T{p},{p - 1}···T1,0 · ")
        right = f"T{p},{p + 1}" if p == n - 1 else f"T{p},{p + 1}···T{n - 1},{n}"
        return f"{left}U0 = {right}"

    def answer(self) -> PaulAnswer:
        """The derivation rendered as plain text (each equation also in LaTeX); cells are 1-based."""
        return PaulAnswer(
            p=self.p,
            matrix_equation=self.matrix_equation(),
            left=render.matrix_text(self.left), right=render.matrix_text(self.right),
            equations=[PaulEquationAnswer(
                lhs=render.text(e.lhs), rhs=render.text(e.rhs),
                type=e.type, form=FORMS.get(e.type) if e.type else None,
                unknowns=[str(u) for u in e.unknowns], cell=[e.cell[0] + 1, e.cell[1] + 1],
                step=e.step, known=[str(u) for u in e.known],
                partner=e.partner,
                coefficients={k: render.text(v) for k, v in e.coefficients.items()},
                latex=f"{render.latex(e.lhs)} = {render.latex(e.rhs)}",
            ) for e in self.equations],
            systems=list(self.systems),
            symbols=self.table.values(),
        )


#: A polynomial as {monomial: coefficient}, a monomial as ((generator, degree), …).
Terms = dict[tuple[tuple[sp.Symbol, int], ...], sp.Expr]


def _poly(nt: Notation, f: sp.Expr, unknowns: list[sp.Symbol], robot: Robot) -> tuple[Terms, list[sp.Symbol]] | None:
    """f as {monomial: coefficient} and the generators, monomials in c_i, s_i (revolute unknowns) and q_j
    (prismatic); None when f is not a polynomial in them."""
    gens: list[sp.Symbol] = []
    for q in unknowns:
        i = nt.q.index(q) + 1
        gens += [q] if robot.joints[i - 1].is_prismatic else [nt.cos(i), nt.sin(i)]
    expr = sp.expand(nt.expand_singles(f))
    if not expr.is_polynomial(*gens):
        return None
    poly = sp.Poly(expr, *gens)
    return {tuple(zip(gens, m)): c for m, c in poly.terms()}, gens


def _residual(e: "PaulEquation") -> sp.Expr:
    """lhs − rhs, or rhs − lhs when the unknowns are all on the right (so that Z is the known side)."""
    unknown = set(e.unknowns)
    return e.lhs - e.rhs if e.lhs.free_symbols & unknown else e.rhs - e.lhs


def _classify_single(nt: Notation, e: PaulEquation, robot: Robot) -> None:
    if len(e.unknowns) != 1:
        return
    q = e.unknowns[0]
    i = nt.q.index(q) + 1
    got = _poly(nt, nt.to_trig(_residual(e)), e.unknowns, robot)
    if got is None:
        return
    terms, gens = got
    degrees = {sum(d for _, d in m) for m in terms}
    if max(degrees) != 1:
        return
    coeff = {tuple(g for g, d in m if d): c for m, c in terms.items()}
    if robot.joints[i - 1].is_prismatic:
        e.type = "linear"
        e.coefficients = {"X": coeff.get((q,), 0), "Y": -coeff.get((), 0)}
    elif coeff.get((nt.cos(i),), 0) != 0 or coeff.get((nt.sin(i),), 0) != 0:
        e.type = "1"
        e.coefficients = {"X": coeff.get((nt.cos(i),), 0), "Y": coeff.get((nt.sin(i),), 0),
                          "Z": -coeff.get((), 0)}


def _linear_terms(nt: Notation, f: sp.Expr, gens: list[sp.Symbol]) -> dict | None:
    """{generator or 1: coefficient} when f is affine in ``gens`` (no products), else None."""
    expr = sp.expand(nt.expand_singles(f))
    if not expr.is_polynomial(*gens):
        return None
    poly = sp.Poly(expr, *gens)
    out: dict = {}
    for m, c in poly.terms():
        if sum(m) > 1:
            return None
        key = 1 if sum(m) == 0 else gens[m.index(1)]
        out[key] = c
    return out


def _zero(expr: sp.Expr) -> bool:
    return sp.expand(expr) == 0


def _classify_pair(nt: Notation, robot: Robot, a: PaulEquation, b: PaulEquation) -> str | None:
    """The two-equation type of (a, b) with the same two unknowns, if any."""
    q1, q2 = a.unknowns
    i1, i2 = nt.q.index(q1) + 1, nt.q.index(q2) + 1
    p1, p2 = robot.joints[i1 - 1].is_prismatic, robot.joints[i2 - 1].is_prismatic
    fa, fb = a.lhs - a.rhs, b.lhs - b.rhs
    if p1 != p2:                                  # one revolute q_i, one prismatic q_j: types 3, 4
        i, qj = (i2, q1) if p1 else (i1, q2)
        ci, si = nt.cos(i), nt.sin(i)
        for f, g in ((fa, fb), (fb, fa)):
            ef, eg = sp.expand(nt.expand_singles(f)), sp.expand(nt.expand_singles(g))
            pf, pg = sp.Poly(ef, qj, ci, si), sp.Poly(eg, qj, ci, si)
            mf, mg = set(pf.monoms()), set(pg.monoms())
            if mf <= {(1, 0, 1), (0, 0, 0)} and (1, 0, 1) in mf and mg <= {(1, 1, 0), (0, 0, 0)} and (1, 1, 0) in mg:
                return "3"
            if (mf <= {(0, 0, 1), (1, 0, 0), (0, 0, 0)} and (0, 0, 1) in mf and
                    mg <= {(0, 1, 0), (1, 0, 0), (0, 0, 0)} and (0, 1, 0) in mg and
                    ((1, 0, 0) in mf or (1, 0, 0) in mg)):
                return "4"
        return None
    if p1 and p2:
        return None
    for i, j in ((i1, i2), (i2, i1)):             # both revolute: types 5, 6, 7
        ci, si, cj, sj = nt.cos(i), nt.sin(i), nt.cos(j), nt.sin(j)
        for f, g in ((fa, fb), (fb, fa)):
            ef, eg = sp.expand(nt.expand_singles(f)), sp.expand(nt.expand_singles(g))
            pf, pg = sp.Poly(ef, ci, si, cj, sj), sp.Poly(eg, ci, si, cj, sj)
            cf, cg = dict(pf.terms()), dict(pg.terms())
            # type 6: X·c_i + Y·(c_i c_j − s_i s_j) − Z1 and X·s_i + Y·(s_i c_j + c_i s_j) − Z2
            if set(cf) <= {(1, 0, 0, 0), (1, 0, 1, 0), (0, 1, 0, 1), (0, 0, 0, 0)} and \
                    set(cg) <= {(0, 1, 0, 0), (0, 1, 1, 0), (1, 0, 0, 1), (0, 0, 0, 0)}:
                Y1, Y1b = cf.get((1, 0, 1, 0), 0), -cf.get((0, 1, 0, 1), 0)
                Y2, Y2b = cg.get((0, 1, 1, 0), 0), cg.get((1, 0, 0, 1), 0)
                X1, X2 = cf.get((1, 0, 0, 0), 0), cg.get((0, 1, 0, 0), 0)
                if Y1 != 0 and X1 != 0 and _zero(Y1 - Y1b) and _zero(Y2 - Y2b) and _zero(X1 * Y2 - X2 * Y1):
                    return "6"
        lf = _linear_terms(nt, fa, [ci, si, cj, sj])
        lg = _linear_terms(nt, fb, [ci, si, cj, sj])
        if lf is None or lg is None:
            continue
        Mj = sp.Matrix([[lf.get(cj, 0), lf.get(sj, 0)], [lg.get(cj, 0), lg.get(sj, 0)]])
        Mi = sp.Matrix([[lf.get(ci, 0), lf.get(si, 0)], [lg.get(ci, 0), lg.get(si, 0)]])
        if Mj.is_zero_matrix or Mi.is_zero_matrix:
            continue
        ok = all(_zero(x) for x in (Mj[:, 0].dot(Mj[:, 0]) - Mj[:, 1].dot(Mj[:, 1]), Mj[:, 0].dot(Mj[:, 1]),
                                     Mi[:, 0].dot(Mi[:, 0]) - Mi[:, 1].dot(Mi[:, 1]), Mi[:, 0].dot(Mi[:, 1])))
        if ok:
            one_each = all(sum(1 for x in Mj.row(r) if not _zero(x)) == 1 for r in range(2))
            return "5" if one_each else "7"
    return None


def paul_equations(robot: Robot, p: int, symbols: Sequence[str] = ()) -> PaulDerivation:
    """The matrix equation of split ``p`` and its 9 scalar equations, each labelled with its type
    (at most MAX_SYMBOLIC_JOINTS joints)."""
    require_size("paul", robot)
    n = robot.dof
    if not isinstance(p, int) or not 0 <= p <= n - 1:
        raise ModelInputError("p", f"the split p is an integer in 0..{n - 1} for this {n}-joint robot")
    table = symbolic_robot(robot, symbols)
    nt = table.notation
    left = target_matrix()
    for T in table.transforms[:p]:
        left = (inverse_transform(T) * left).applyfunc(nt.regroup)
    right = sp.eye(4)
    for T in table.transforms[p:]:
        right = (right * T).applyfunc(nt.regroup)
    qset = set(nt.q)
    equations = []
    for c in _COLUMNS:
        for r in range(3):
            lhs, rhs = left[r, c], right[r, c]
            if _zero(nt.expand_singles(lhs - rhs)):
                continue
            unknowns = sorted(nt.to_trig(lhs - rhs).free_symbols & qset, key=lambda s: nt.q.index(s))
            equations.append(PaulEquation(lhs, rhs, (r, c), unknowns))
    systems: list[PaulSystem] = []
    known: set[sp.Symbol] = set()
    for step in range(1, n + 2):
        solved: set[sp.Symbol] = set()
        pending = [k for k, e in enumerate(equations) if e.type is None]
        for k in pending:
            e = equations[k]
            e.unknowns = [u for u in e.unknowns if u not in known]
            e.known = sorted(known, key=lambda s: nt.q.index(s))
            _classify_single(nt, e, robot)
            if e.type:
                e.step = step
                solved |= set(e.unknowns)
        for ia, ib in combinations(pending, 2):
            a, b = equations[ia], equations[ib]
            if a.unknowns != b.unknowns or not a.unknowns:
                continue
            kind = None
            if len(a.unknowns) == 1 and a.type == "1" and b.type == "1":
                Xa, Ya, Xb, Yb = (a.coefficients["X"], a.coefficients["Y"], b.coefficients["X"], b.coefficients["Y"])
                kind = None if _zero(Xa * Yb - Xb * Ya) else "2"
            elif len(a.unknowns) == 2 and a.type is None and b.type is None:
                kind = _classify_pair(nt, robot, a, b)
            if kind:
                systems.append(PaulSystem(kind, FORMS[kind], [ia, ib], step, [str(u) for u in a.unknowns],
                                          [str(u) for u in a.known]))
                for e, other in ((a, ib), (b, ia)):
                    if e.type is None:
                        e.type, e.partner, e.step = kind, other, step
                solved |= set(a.unknowns)
        if not solved:
            break
        known |= solved
    for e in equations:
        if e.type is None:
            e.unknowns = sorted(nt.to_trig(e.lhs - e.rhs).free_symbols & qset, key=lambda s: nt.q.index(s))
            e.known = []
    return PaulDerivation(table, p, left, right, equations, systems)
