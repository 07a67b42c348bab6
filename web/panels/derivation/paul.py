"""Paul's method (ch. 4) as the Derivation panel shows it: the matrix equation of the split p, then the
resolution step by step — each scalar equation with its cell, its type (1–7, or "linear"), the type's form,
its coefficients X, Y, Z … and how the course solves that type — and the LaTeX of the whole.

Everything is read off ``server.models.symbolic.PaulAnswer`` (``derive("paul", robot, p=…)``); the solution of
each type is the course's statement (labels ``derivation.paul.solve.<type>``), not a computation.
"""
from __future__ import annotations

import html
from typing import TYPE_CHECKING

from server.models.symbolic import PaulAnswer, PaulEquationAnswer
from web.i18n import t

if TYPE_CHECKING:
    from web.session import LabSession

_BOX = "overflow-x:auto;font-size:0.85em;line-height:1.4;margin:2px 0"
_CODE = "font-family:ui-monospace,'DejaVu Sans Mono',monospace;white-space:nowrap"


def _equation(s: LabSession, k: int, e: PaulEquationAnswer) -> str:
    """One equation: (k) [row, col] lhs = rhs, its type, form, coefficients and the type's solution."""
    head = (f"<div style='{_CODE}' data-paul-equation='{k}' data-type='{html.escape(e.type or '')}'>"
            f"({k + 1}) [{e.cell[0]},{e.cell[1]}] {html.escape(e.lhs)} = {html.escape(e.rhs)}</div>")
    if not e.type:
        return head
    coefficients = ", ".join(f"{name} = {value}" for name, value in e.coefficients.items())
    lines = [t(s, "derivation.paul.type", type=e.type, unknowns=", ".join(e.unknowns),
               known=", ".join(e.known) or "—"),
             e.form or "", coefficients, t(s, "derivation.paul.solutions") + " " + t(s, f"derivation.paul.solve.{e.type}")]
    body = "".join(f"<div style='margin-left:1.5em'>{html.escape(line)}</div>" for line in lines if line)
    return head + body


def paul_html(s: LabSession, answer: PaulAnswer) -> str:
    """The steps of the resolution, then the equations that no step solves (identities and constraints)."""
    parts = [f"<div style='font-weight:600'>{html.escape(t(s, 'derivation.paul.equation'))}</div>",
             f"<div style='{_CODE}'>{html.escape(answer.matrix_equation)}</div>"]
    steps = sorted({e.step for e in answer.equations if e.step is not None})
    for step in steps:
        solved = sorted({u for e in answer.equations if e.step == step for u in e.unknowns})
        parts.append(f"<div style='font-weight:600;margin-top:6px' data-paul-step='{step}'>"
                     f"{html.escape(t(s, 'derivation.paul.step', step=step, unknowns=', '.join(solved)))}</div>")
        for system in (x for x in answer.systems if x.step == step):
            pair = " & ".join(f"({i + 1})" for i in system.equations)
            parts.append(f"<div>{html.escape(t(s, 'derivation.paul.system', type=system.type, pair=pair))}</div>")
        parts += [_equation(s, k, e) for k, e in enumerate(answer.equations) if e.step == step]
    rest = [_equation(s, k, e) for k, e in enumerate(answer.equations) if e.step is None]
    if rest:
        parts.append(f"<div style='font-weight:600;margin-top:6px'>{html.escape(t(s, 'derivation.paul.rest'))}</div>")
        parts += rest
    return f"<div data-testid='derivation-math' data-kind='paul' style='{_BOX}'>{''.join(parts)}</div>"


def paul_latex(s: LabSession, robot_name: str, answer: PaulAnswer) -> str:
    """A LaTeX document of the derivation: the matrix equation, then each equation with its step and type."""
    lines = [r"\documentclass{article}", r"\usepackage{amsmath}", r"\begin{document}",
             rf"\section*{{{t(s, 'derivation.model.paul')}: {robot_name}, p = {answer.p}}}",
             rf"\texttt{{{answer.matrix_equation}}}", r"\begin{align*}"]
    for k, e in enumerate(answer.equations):
        tag = t(s, "derivation.paul.latex_tag", step=e.step, type=e.type) if e.type else "—"
        lines.append(rf"{e.latex} && \text{{({k + 1}) {tag}}} \\")
    lines += [r"\end{align*}", r"\end{document}", ""]
    return "\n".join(lines)
