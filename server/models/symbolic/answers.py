"""What a symbolic derivation answers, as plain data: expressions printed as text, LaTeX and MathML, with
the numbers and names around them.

A worker process renders its derivation into one of these and sends it back through a pipe (pickled), so
they hold only str, int, float, None, lists, dicts and each other, and this module imports no sympy: the
caller unpickles them without importing it. Expressions are in the course's notation (c1, s23, D4, qdot_1).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar


@dataclass(frozen=True)
class Intermediate:
    """One intermediate variable D_k of the MGD, or one compound abbreviation (c34 = c3·c4 − s3·s4)."""

    name: str
    expr: str
    latex: str
    kind: str                          # "D" or "abbreviation"


@dataclass(frozen=True)
class ForwardAnswer:
    """The symbolic MGD: T_{i-1,i}, T_{0,n} with the D_i, the D_i and abbreviations, X, the MGD algorithm."""

    transforms: list[list[list[str]]]  # T_{i-1,i}, i = 1…n
    T: list[list[str]]                 # T_{0,n} written with the D_i
    intermediates: list[Intermediate]
    X: dict[str, str]                  # x, y, z of O_{n+1} in R_0 and the partial cosines x_x … z_z
    latex: str                         # the derivation as a LaTeX document
    mathml: dict[str, list[str]]       # presentation MathML blocks by section
    text: str
    algorithm: str                     # Python source of the MGD algorithm
    symbols: dict[str, float]          # the table cells named as symbols → the robot's values


@dataclass(frozen=True)
class SingularConfiguration:
    """One factor of the Jacobian's determinant that depends on q, and its roots when it involves one joint."""

    condition: str                     # "sin(q5) = 0"
    latex: str                         # the factor
    solutions: list[dict[str, str]]    # {joint variable: root}
    note: str | None = None            # a factor relating several joints is stated, not solved


@dataclass(frozen=True)
class JacobianAnswer:
    """The symbolic geometric Jacobian (6×n, rows [v; ω] of O_{n+1}, axes of R_0) and, once computed, its
    determinant and the singular configurations (None and [] before)."""

    J: list[list[str]]
    det: str | None                    # course notation
    det_q: str | None                  # as a function of q (trigonometric)
    det_of: str                        # which determinant: det J_t or det(J_t·J_tᵀ)
    task: str                          # the task whose rows give the determinant
    det_method: str                    # how: wrist blocks, intermediate frame, square, gram, identically zero, refused
    det_note: str | None               # why there is no determinant, or what the technique did
    singular_configurations: list[SingularConfiguration]
    latex: str
    mathml: dict[str, list[str]]
    symbols: dict[str, float]


@dataclass(frozen=True)
class DynamicsAnswer:
    """Lagrange's dynamic model: K, V, A(q), c_ijk, C(q, q̇), g(q) (q̇_i written qdot_i)."""

    K: str
    V: str
    A: list[list[str]]
    christoffel: list[list[list[str]]]  # christoffel[i][j][k] = c_ijk
    C: list[list[str]]
    g: list[str]
    latex: str
    mathml: dict[str, list[str]]
    symbols: dict[str, float]
    missing_inertia: list[int]          # bodies (1-based) without inertial parameters: they add nothing


@dataclass(frozen=True)
class PaulSystem:
    """Two equations solved together (types 2 to 7), at resolution ``step``, for ``unknowns`` given ``known``."""

    type: str
    form: str
    equations: list[int]                # indices in the derivation's equations
    step: int
    unknowns: list[str]
    known: list[str]


@dataclass(frozen=True)
class PaulEquationAnswer:
    """One scalar equation lhs = rhs of Paul's matrix equation, cell (row, column) 1-based, with its type."""

    lhs: str
    rhs: str
    type: str | None                    # "1"…"7", "linear" or None (not solvable at any step)
    form: str | None                    # the type's general form
    unknowns: list[str]
    cell: list[int]
    step: int | None
    known: list[str]                    # joint variables solved at earlier steps
    partner: int | None                 # index of the other equation of a system
    coefficients: dict[str, str]        # X, Y, Z … of its type
    latex: str


@dataclass(frozen=True)
class PaulAnswer:
    """Paul's method for split p: the matrix equation, its two sides, its scalar equations and systems."""

    p: int
    matrix_equation: str
    left: list[list[str]]
    right: list[list[str]]
    equations: list[PaulEquationAnswer]
    systems: list[PaulSystem]
    symbols: dict[str, float]


A = TypeVar("A", ForwardAnswer, JacobianAnswer, DynamicsAnswer, PaulAnswer)


@dataclass(frozen=True)
class BoundedAnswer(Generic[A]):
    """A derivation run under its wall-clock bound: the last answer received (None when none came in time),
    whether the bound cut it short, whether it is complete, why not, and its wall time (s)."""

    answer: A | None
    timed_out: bool
    complete: bool
    reason: str | None
    seconds: float
