"""Symbolic forward geometric model (MGD, ch. 3) computed the way the course does it by hand.

T_{0,n} is the product T_{0,1}·T_{1,2}···T_{n-1,n} evaluated from the right: T_{n-1,n}, then
T_{n-2,n} = T_{n-2,n-1}·T_{n-1,n}, …, T_{0,n}. After each product every coefficient is regrouped with
the abbreviations c_i, s_i, c_{34} = cos(q3 + q4) (consecutive rotations about parallel axes), and each
new *compound* coefficient (a sum, or a product of two variables) of columns 1, 3 and 4 is stored in
an intermediate variable D_1, D_2, … that later products use as an opaque symbol. Column 2 (y_n, which
the course does not compute) is carried as a plain expression. Once the remaining left factors
T_{0,1}…T_{k-1,k} no longer rotate (identity rotation, e.g. the PRRRRP's T_{0,1}), the coefficients of
T_{k,n} are final and get no D. The tool point is X_p = P_{0,n} + R_{0,n}·O_nO_{n+1}(n); the
orientation is given by the partial direction cosines of R_{0,n+1} (x_x, x_y, x_z, z_x, z_y, z_z).
Everything is expressed in R_0 (the robot's base transform world → R_0 is not included).

For the PRRRRP example of ch. 3 this reproduces the notes' D_1 … D_8 and its algorithm, except for a
typo of the notes: y = s2·(D_7 + s_{34}·r_7) (the printed vector has c2).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import sympy as sp

from server.models.robot import Robot
from server.models.symbolic import render
from server.models.symbolic.answers import ForwardAnswer, Intermediate
from server.models.symbolic.bounds import require_size
from server.models.symbolic.table import SymbolicRobot, symbolic_robot

#: Names of the operational coordinates returned by the MGD algorithm (position, partial cosines).
X_NAMES = ("x", "y", "z", "x_x", "x_y", "x_z", "z_x", "z_y", "z_z")
_D_COLUMNS = (0, 2, 3)


@dataclass
class ForwardDerivation:
    """T_{i-1,i}, the right-to-left products T_{k,n} with their D_i, T_{0,n} and X of one robot."""

    table: SymbolicRobot
    transforms: list[sp.Matrix]                  # T_{i-1,i}, i = 1…n
    steps: list[tuple[int, sp.Matrix]]           # (k, T_{k,n}) for k = n-1 … 0
    intermediates: list[tuple[sp.Symbol, sp.Expr]] = field(default_factory=list)  # (D_k, expression)
    X: list[sp.Expr] = field(default_factory=list)  # x, y, z, x_x, x_y, x_z, z_x, z_y, z_z (X_NAMES)

    @property
    def T(self) -> sp.Matrix:
        """T_{0,n} written with the D_i."""
        return self.steps[-1][1]

    @property
    def n(self) -> int:
        return len(self.transforms)

    # --- back to functions of q ----------------------------------------------------------------
    def substitute_d(self, expr: sp.Basic) -> sp.Basic:
        """Replace the D_i by their expressions (recursively), leaving course-notation symbols."""
        for symbol, value in reversed(self.intermediates):
            expr = expr.xreplace({symbol: value}) if hasattr(expr, "xreplace") else expr
        return expr

    def in_q(self, expr: sp.Basic) -> sp.Basic:
        """The expression as an explicit function of q and the named parameters (trig functions)."""
        return self.table.notation.to_trig(self.substitute_d(sp.sympify(expr)))

    # --- abbreviations used ----------------------------------------------------------------------
    def abbreviations(self) -> list[tuple[sp.Symbol, sp.Expr]]:
        """The compound abbreviations (c34, s34, …) used anywhere, with the course's definition."""
        notation = self.table.notation
        used: set[sp.Symbol] = set()
        exprs = [v for _, v in self.intermediates] + list(self.X) + list(self.T)
        for e in exprs:
            used |= {s for s in sp.sympify(e).free_symbols if notation.is_abbreviation(s)}
        out: list[tuple[sp.Symbol, sp.Expr]] = []

        def add(symbol: sp.Symbol) -> None:
            if len(notation.indices(symbol)) == 1 or any(symbol == s for s, _ in out):
                return
            definition = notation.definition(symbol)
            for dep in sorted(definition.free_symbols, key=str):
                add(dep)
            out.append((symbol, definition))

        for symbol in sorted(used, key=lambda s: (len(notation.indices(s)), str(s))):
            add(symbol)
        return out

    # --- the MGD algorithm -----------------------------------------------------------------------
    def algorithm(self, name: str = "mgd") -> str:
        """Python source of the course's "algorithme de calcul du MGD": reads q (sequence, rad or m),
        evaluates c_i, s_i, the D_i and the compound abbreviations in order, and returns
        (x, y, z, x_x, x_y, x_z, z_x, z_y, z_z): O_{n+1} in R_0 (m) and the partial cosines of R_{n+1}.
        Named table parameters are keyword arguments defaulting to the robot's values."""
        notation = self.table.notation
        params = sorted(self.table.parameters, key=str)
        args = "".join(f", {p}={self.table.parameters[p]!r}" for p in params)
        defined: set[sp.Symbol] = set(notation.q) | set(params)
        lines: list[str] = []
        definitions = {s: d for s, d in self.abbreviations()}
        for s, d in self.intermediates:
            definitions[s] = d

        def emit(symbol: sp.Symbol) -> None:
            if symbol in defined:
                return
            if symbol in definitions:
                for dep in sorted(sp.sympify(definitions[symbol]).free_symbols, key=str):
                    emit(dep)
                lines.append(f"    {symbol} = {render.code(definitions[symbol])}")
            elif notation.is_abbreviation(symbol):
                (i,) = notation.indices(symbol)
                fn = "cos" if str(symbol).startswith("c") else "sin"
                lines.append(f"    {symbol} = math.{fn}(q{i})")
            defined.add(symbol)

        needed: set[sp.Symbol] = set()
        for e in [v for _, v in self.intermediates] + list(self.X) + [v for _, v in self.abbreviations()]:
            needed |= sp.sympify(e).free_symbols
        singles = sorted((s for s in needed | {d for v in definitions.values() for d in sp.sympify(v).free_symbols}
                          if notation.is_abbreviation(s) and len(notation.indices(s)) == 1),
                         key=lambda s: (notation.indices(s), str(s)))
        for s in singles:
            emit(s)
        for s, _ in self.intermediates:
            emit(s)
        for s, _ in self.abbreviations():
            emit(s)
        for name_, e in zip(X_NAMES, self.X):
            for dep in sorted(sp.sympify(e).free_symbols, key=str):
                emit(dep)
            lines.append(f"    {name_} = {render.code(e)}")
        q_names = ", ".join(str(q) for q in notation.q)
        head = [
            "import math",
            "",
            "",
            f"def {name}(q{args}):",
            f'    """MGD of {self.table.robot.name}: X_p = (x, y, z) of O_{{n+1}} in R_0 (m) and the partial',
            '    direction cosines (x_x, x_y, x_z, z_x, z_y, z_z) of R_{n+1}, from q (rad or m)."""',
            f"    {q_names}{',' if self.n == 1 else ''} = q",
        ]
        tail = ["    return " + ", ".join(X_NAMES)]
        return "\n".join(head + lines + tail) + "\n"

    # --- renderings ------------------------------------------------------------------------------
    def latex_sections(self) -> list[tuple[str, str]]:
        n = self.n
        out = [("Elementary transforms", render.latex_align(
            (f"T_{{{i - 1},{i}}}", T) for i, T in enumerate(self.transforms, start=1)))]
        out.append(("Products from the right", render.latex_align(
            (f"T_{{{k},{n}}}", M) for k, M in self.steps)))
        inter = [(render.latex(s), e) for s, e in self.intermediates] + \
                [(render.latex(s), e) for s, e in self.abbreviations()]
        if inter:
            out.append(("Intermediate variables", render.latex_align(inter)))
        out.append(("Tool point and orientation", render.latex_align(
            (render.latex(sp.Symbol(name)), e) for name, e in zip(X_NAMES, self.X))))
        return out

    def latex(self) -> str:
        return render.latex_document(f"MGD of {self.table.robot.name}", self.latex_sections())

    def mathml(self) -> dict[str, list[str]]:
        """MathML blocks: transforms, steps, intermediates, T, X (each a list of <math> elements)."""
        n = self.n
        return {
            "transforms": [render.math_block(render.mi("T", f"{i - 1},{i}"), T)
                           for i, T in enumerate(self.transforms, start=1)],
            "steps": [render.math_block(render.mi("T", f"{k},{n}"), M) for k, M in self.steps],
            "intermediates": [render.math_block(render.mathml(s), e)
                              for s, e in self.intermediates + self.abbreviations()],
            "T": [render.math_block(render.mi("T", f"0,{n}"), self.T)],
            "X": [render.math_block(render.mathml(sp.Symbol(name)), e) for name, e in zip(X_NAMES, self.X)],
        }

    def text(self) -> str:
        lines = [f"T{i - 1},{i} = {render.matrix_text(T)}" for i, T in enumerate(self.transforms, start=1)]
        lines += [f"T{k},{self.n} = {render.matrix_text(M)}" for k, M in self.steps]
        lines += [f"{s} = {render.text(e)}" for s, e in self.intermediates + self.abbreviations()]
        lines += [f"{name} = {render.text(e)}" for name, e in zip(X_NAMES, self.X)]
        return "\n".join(lines)

    def answer(self) -> ForwardAnswer:
        """The derivation rendered: plain-text expressions, LaTeX, MathML and the algorithm."""
        return ForwardAnswer(
            transforms=[render.matrix_text(T) for T in self.transforms],
            T=render.matrix_text(self.T),
            intermediates=[Intermediate(str(s), render.text(e), render.latex(e),
                                        "D" if str(s).startswith("D") else "abbreviation")
                           for s, e in self.intermediates + self.abbreviations()],
            X={name: render.text(e) for name, e in zip(X_NAMES, self.X)},
            latex=self.latex(),
            mathml=self.mathml(),
            text=self.text(),
            algorithm=self.algorithm(),
            symbols=self.table.values(),
        )


def _is_identity_rotation(T: sp.Matrix) -> bool:
    return T[:3, :3] == sp.eye(3)


def _compound(expr: sp.Expr, variables: set[sp.Symbol]) -> bool:
    """A sum, or a product of at least two variable factors (c_i, s_i, q_i, D_k …)."""
    if not (expr.free_symbols & variables):
        return False
    if isinstance(expr, sp.Add):
        return True
    count = 0
    for factor in sp.Mul.make_args(expr):
        if factor.free_symbols & variables:
            base, exp = factor.as_base_exp()
            count += int(exp) if exp.is_Integer and exp > 0 else 2
    return count >= 2


def forward_derivation(robot: Robot, symbols: Sequence[str] = ()) -> ForwardDerivation:
    """The symbolic MGD of ``robot`` with the table cells named in ``symbols`` kept as symbols
    (naming: :mod:`server.models.symbolic.table`); at most MAX_SYMBOLIC_JOINTS joints."""
    require_size("fk", robot)
    table = symbolic_robot(robot, symbols)
    notation = table.notation
    transforms = table.transforms
    n = len(transforms)
    derivation = ForwardDerivation(table, transforms, [])
    known: dict[sp.Expr, sp.Symbol] = {}

    def store(M: sp.Matrix, k: int) -> sp.Matrix:
        final = all(_is_identity_rotation(T) for T in transforms[:k])
        if final:
            return M
        variables = notation.variables() | {s for s, _ in derivation.intermediates}
        for c in _D_COLUMNS:
            for r in range(3):
                e = M[r, c]
                if not _compound(e, variables):
                    continue
                if e in known:
                    M[r, c] = known[e]
                elif -e in known:
                    M[r, c] = -known[-e]
                else:
                    d = sp.Symbol(f"D{len(derivation.intermediates) + 1}", real=True)
                    derivation.intermediates.append((d, e))
                    known[e] = d
                    M[r, c] = d
        return M

    current = store(transforms[-1].applyfunc(notation.regroup), n - 1)
    derivation.steps.append((n - 1, current.copy()))
    for k in range(n - 2, -1, -1):
        current = store((transforms[k] * current).applyfunc(notation.regroup), k)
        derivation.steps.append((k, current.copy()))

    T, tool = derivation.T, table.tool
    p = T[:3, 3] + T[:3, :3] * tool[:3, 3]
    R = T[:3, :3] * tool[:3, :3]
    raw = list(p) + list(R[:, 0]) + list(R[:, 2])
    derivation.X = [sp.factor_terms(notation.regroup(e)) for e in raw]
    return derivation
