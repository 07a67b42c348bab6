"""Printing symbolic results three ways: plain text, LaTeX and presentation MathML.

Exact decimals of the table (17/40) are printed as decimals (0.425); q̇_i (``qdot_i``) gets its dot.
"""
from __future__ import annotations

from typing import Iterable

import sympy as sp
from sympy.printing.mathml import MathMLPresentationPrinter
from sympy.printing.pycode import PythonCodePrinter


def _is_decimal(r: sp.Rational) -> bool:
    q = int(r.q)
    for p in (2, 5):
        while q % p == 0:
            q //= p
    return q == 1


def decimals(expr: sp.Basic) -> sp.Basic:
    """Rationals with a finite decimal expansion (k/2^a·5^b) → Floats (15 digits, printed shortest), so
    0.425 prints as 0.425, not 17/40; a decimal factor in front of a sum distributes over it."""
    expr = sp.sympify(expr)
    subs = {r: sp.Float(r, 15) for r in expr.atoms(sp.Rational) if not r.is_Integer and _is_decimal(r)}
    return expr.xreplace(subs) if subs else expr


def text(expr: sp.Basic) -> str:
    return sp.sstr(decimals(expr))


def latex(expr: sp.Basic) -> str:
    return sp.latex(decimals(expr))


_MATHML = MathMLPresentationPrinter({"mul_symbol": None})


#: A matrix's brackets drawn as CSS borders: stretchy MathML fences need a MATH font the reader may lack.
_MATRIX_STYLE = ("border-left:1.5px solid currentColor;border-right:1.5px solid currentColor;"
                 "border-radius:5px;padding:0 3px")


def mathml(expr: sp.Basic) -> str:
    """Presentation MathML of one expression or matrix (no <math> wrapper)."""
    out = _MATHML.doprint(decimals(expr))
    out = out.replace("<mrow><mo>[</mo><mtable>", f'<mrow><mtable style="{_MATRIX_STYLE}">')
    out = out.replace("</mtable><mo>]</mo></mrow>", "</mtable></mrow>")
    return out.replace("<mi>qdot</mi>", "<mover><mi>q</mi><mo>&#729;</mo></mover>")


def math_block(lhs: str, expr: sp.Basic) -> str:
    """A displayed ``lhs = expr`` as a <math> element; ``lhs`` is MathML already."""
    return f'<math display="block"><mrow>{lhs}<mo>=</mo>{mathml(expr)}</mrow></math>'


def mi(name: str, sub: str | None = None) -> str:
    """An identifier with an optional subscript, e.g. mi("T", "0,6")."""
    return f"<msub><mi>{name}</mi><mn>{sub}</mn></msub>" if sub else f"<mi>{name}</mi>"


def matrix_text(M: sp.Matrix) -> list[list[str]]:
    return [[text(M[i, j]) for j in range(M.cols)] for i in range(M.rows)]


def latex_align(lines: Iterable[tuple[str, sp.Basic]]) -> str:
    """A LaTeX ``align*`` environment of ``lhs &= rhs`` lines (lhs already LaTeX)."""
    body = " \\\\\n".join(f"{lhs} &= {latex(rhs)}" for lhs, rhs in lines)
    return "\\begin{align*}\n" + body + "\n\\end{align*}"


def latex_document(title: str, sections: Iterable[tuple[str, str]]) -> str:
    """A complete LaTeX document (amsmath) with one ``\\section*`` per (heading, body)."""
    parts = ["\\documentclass{article}", "\\usepackage{amsmath}", "\\usepackage[margin=2cm]{geometry}",
             "\\allowdisplaybreaks", "\\begin{document}", f"\\section*{{{title}}}"]
    for heading, body in sections:
        parts += [f"\\subsection*{{{heading}}}", body]
    parts.append("\\end{document}")
    return "\n".join(parts) + "\n"


def code(expr: sp.Basic) -> str:
    """Python source of one expression for the generated algorithms (``math.cos`` …, decimals kept)."""
    return PythonCodePrinter({"fully_qualified_modules": True}).doprint(decimals(expr))
