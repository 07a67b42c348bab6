"""Nonholonomic constraints, Lie brackets and controllability of the wheeled robots (chapter 10.1, 10.4).

A driftless system Ẋ = B(X)·U = Σ g_i(X)·u_i (X ∈ ℝⁿ, U ∈ ℝᵐ) is controllable when the g_i and their successive
Lie brackets span n independent directions: dim Lie(g_i) = n. The bracket used here (the course's) is
[g, h] = (∂h/∂X)·g − (∂g/∂X)·h. For the unicycle, g = (cos θ, sin θ, 0), h = (0, 0, 1) give
[g, h] = −∂g/∂θ = (sin θ, −cos θ, 0): rank(g, h, [g, h]) = 3.

Frobenius: with constraints A(X)ᵀ·Ẋ = 0 and B(X) of full rank m with A(X)ᵀ·B(X) = 0, if the Lie algebra of the
columns of B has dimension p (m ≤ p ≤ n), then n − p of the constraints are integrable (holonomic).

Brockett's necessary condition: if a continuous static feedback U = K(X) makes an equilibrium X* of Ẋ = f(X, U)
asymptotically stable, the map (X, U) ↦ f(X, U) is onto a neighbourhood of 0. For Ẋ = Σ g_i(X)·u_i with
independent g_i the image near X* is (close to) the m-dimensional span of the g_i(X*), so the condition holds iff
rank(g_1(X*), …, g_m(X*)) = n, i.e. m = n. Wheeled robots with fewer inputs than states (m < n) fail it: no
continuous static state feedback stabilises them at a fixed posture — hence discontinuous or time-varying laws.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from server.models.core.errors import ModelInputError
from server.models.mobile.kinematics import car_fields, unicycle_fields, wheel_fields

#: Deepest bracket tried when growing the Lie algebra ([g, [g, [g, h]]] has depth 4).
MAX_BRACKET_DEPTH = 4
#: Generic point where the numeric ranks are evaluated (no special angle, no special length).
_GENERIC = {"theta": 0.3717, "phi": 0.2113, "psi": 0.9, "x": 0.17, "y": -0.41, "L": 1.37, "r": 0.29}

MODELS = ("unicycle", "car", "wheel")

BROCKETT = (
    "Brockett's necessary condition: if a continuous static feedback U = K(X) makes an equilibrium X* of "
    "Ẋ = f(X, U) asymptotically stable, then f maps every neighbourhood of (X*, 0) onto a neighbourhood of 0. "
    "For a driftless system Ẋ = Σ g_i(X)·u_i with independent g_i this holds iff rank(g_1(X*), …, g_m(X*)) = n."
)


@dataclass(frozen=True)
class Field:
    """A named vector field: sympy components, their text and LaTeX, and whether it enlarged the algebra."""

    name: str
    expr: sp.Matrix
    adds_dimension: bool = True

    @property
    def text(self) -> list[str]:
        return [sp.sstr(e) for e in self.expr]

    @property
    def latex(self) -> str:
        return sp.latex(self.expr.T) + "^T"


@dataclass(frozen=True)
class Controllability:
    """The Lie-algebra test for one model (symbols: θ, φ, ψ angles; L, r lengths)."""

    model: str
    state: tuple[str, ...]
    inputs: tuple[str, ...]
    fields: tuple[Field, ...]
    brackets: tuple[Field, ...]
    constraints: sp.Matrix            # A(X), n×k, columns are the constraints A(X)ᵀ·Ẋ = 0
    rank: int                         # dim Lie(g_i) at a generic point
    dimension: int                    # n
    inputs_rank: int                  # rank(g_1, …, g_m) (= m here)
    lengths: tuple[str, ...] = ()     # length symbols of the fields (L, r), > 0

    @property
    def controllable(self) -> bool:
        return self.rank == self.dimension

    @property
    def integrable_constraints(self) -> int:
        """n − p: how many constraints are holonomic (Frobenius)."""
        return self.dimension - self.rank

    @property
    def brockett_satisfied(self) -> bool:
        return self.inputs_rank == self.dimension

    @property
    def brockett_consequence(self) -> str:
        """What Brockett's condition implies for posture stabilisation of this model."""
        if self.brockett_satisfied:
            return "a continuous static state feedback can stabilise a posture"
        return (f"rank(g_1, …, g_m) = {self.inputs_rank} < n = {self.dimension}: no continuous static state "
                "feedback U = K(X) stabilises a fixed posture; use a discontinuous or time-varying law")

    @property
    def constraints_text(self) -> list[list[str]]:
        """A(X) as rows of expressions (columns: the constraints A(X)ᵀ·Ẋ = 0)."""
        A = self.constraints
        return [[sp.sstr(A[i, j]) for j in range(A.shape[1])] for i in range(A.shape[0])]

    def constraints_annihilate_fields(self) -> bool:
        """A(X)ᵀ·B(X) = 0 identically."""
        B = sp.Matrix.hstack(*(f.expr for f in self.fields))
        return sp.simplify(self.constraints.T * B) == sp.zeros(self.constraints.shape[1], B.shape[1])

    def rank_at(self, values: dict[str, float], field: str = "state") -> int:
        """Rank of the kept fields and brackets at a point (state names and lengths → values; other values take
        the generic point). ModelInputError(field.<name>) for a name that is not the model's, or a length ≤ 0."""
        for name, value in values.items():
            if name not in self.state and name not in self.lengths:
                raise ModelInputError(f"{field}.{name}", f"not a coordinate or length of the {self.model} "
                                                         f"(use {list(self.state + self.lengths)})")
            if name in self.lengths and not value > 0.0:
                raise ModelInputError(f"{field}.{name}", f"the length {name} must be > 0 (m), got {value}")
        return _rank([f.expr for f in self.fields + self.brackets if f.adds_dimension], {**_GENERIC, **values})

    def tangent_linearization_controllable(self) -> bool:
        """Linearised at an equilibrium (U = 0): δẊ = 0·δX + B(X*)·δU, Kalman rank = rank B(X*): the same rank
        test as Brockett's condition (m < n fails both)."""
        return self.brockett_satisfied


def bracket(g: sp.Matrix, h: sp.Matrix, X: sp.Matrix) -> sp.Matrix:
    """Lie bracket [g, h] = (∂h/∂X)·g − (∂g/∂X)·h."""
    return sp.simplify(h.jacobian(X) * g - g.jacobian(X) * h)


def _rank(columns: list[sp.Matrix], values: dict[str, float]) -> int:
    if not columns:
        return 0
    M = sp.Matrix.hstack(*columns)
    subs = {s: values[s.name] for s in M.free_symbols}
    try:
        M = np.array(M.subs(subs).evalf(), dtype=float)
    except (TypeError, ValueError):
        M = np.array([np.nan])
    if not np.isfinite(M).all():
        raise ModelInputError("state", "the vector fields are not defined at this point (check L, r > 0, |φ| < π/2)")
    return int(np.linalg.matrix_rank(M, tol=1e-9))


def _symbols(names: tuple[str, ...]) -> sp.Matrix:
    return sp.Matrix([sp.Symbol(n, real=True) for n in names])


def _model_fields(model: str):
    """(state names, input names, input fields, A(X), length names) of a model, from the one definition in
    kinematics."""
    theta, phi = sp.Symbol("theta", real=True), sp.Symbol("phi", real=True)
    L, r = sp.Symbol("L", positive=True), sp.Symbol("r", positive=True)
    state: tuple[str, ...]
    inputs: tuple[str, ...]
    if model == "unicycle":
        state, inputs, rows = ("x", "y", "theta"), ("v", "omega"), unicycle_fields(theta, sp.cos, sp.sin)
        A = sp.Matrix([[-sp.sin(theta)], [sp.cos(theta)], [0]])                     # no lateral sliding
    elif model == "car":
        state, inputs = ("x", "y", "theta", "phi"), ("v", "phi_dot")
        rows = car_fields(theta, phi, L, sp.cos, sp.sin, sp.tan)
        A = sp.Matrix([[-sp.sin(theta), -sp.sin(theta + phi)],                       # rear wheels, front wheels
                       [sp.cos(theta), sp.cos(theta + phi)],
                       [0, L * sp.cos(phi)],
                       [0, 0]])
    elif model == "wheel":
        state, inputs, rows = ("x", "y", "theta", "psi"), ("v", "theta_dot"), wheel_fields(theta, r, sp.cos, sp.sin)
        # lateral: −ẋ·sin θ + ẏ·cos θ = 0; rolling, the course's sign: ẋ·cos θ + ẏ·sin θ = −r·ψ̇
        A = sp.Matrix([[-sp.sin(theta), sp.cos(theta)],
                       [sp.cos(theta), sp.sin(theta)],
                       [0, 0],
                       [0, r]])
    else:
        raise ModelInputError("model", f"unknown model {model!r}: use one of {list(MODELS)}")
    B = sp.Matrix(rows)
    lengths = tuple(sorted(str(s) for s in B.free_symbols if s.is_positive))
    return state, inputs, [B[:, j] for j in range(B.shape[1])], A, lengths


@lru_cache(maxsize=None)
def controllability(model: str) -> Controllability:
    """Input fields, the brackets that grow the Lie algebra (breadth first, depth ≤ MAX_BRACKET_DEPTH), its rank.

    Examples:
        The unicycle of chapter 10 §4: g = (cos θ, sin θ, 0), h = (0, 0, 1) and [g, h] = (sin θ, −cos θ, 0) have
        rank 3 = n (controllable), while rank(g, h) = 2 < 3 fails Brockett's condition:

        >>> unicycle = controllability("unicycle")
        >>> [(f.name, f.text) for f in unicycle.fields + unicycle.brackets]
        [('g', ['cos(theta)', 'sin(theta)', '0']), ('h', ['0', '0', '1']), ('[g, h]', ['sin(theta)', '-cos(theta)', '0'])]
        >>> unicycle.rank, unicycle.dimension, unicycle.controllable, unicycle.brockett_satisfied
        (3, 3, True, False)
    """
    state, inputs, columns, A, lengths = _model_fields(model)
    X = _symbols(state)
    names = [f"g{i + 1}" for i in range(len(columns))] if model != "unicycle" else ["g", "h"]
    fields = tuple(Field(n, c) for n, c in zip(names, columns))
    kept: list[sp.Matrix] = list(columns)
    rank = _rank(kept, _GENERIC)
    inputs_rank = rank
    brackets: list[Field] = []
    layer = list(fields)
    depth = 1
    while rank < len(state) and depth < MAX_BRACKET_DEPTH and layer:
        depth += 1
        new_layer: list[Field] = []
        for g in fields:
            for h in layer:
                if h.name == g.name or (depth == 2 and names.index(h.name) < names.index(g.name)):
                    continue
                expr = bracket(g.expr, h.expr, X)
                if expr == sp.zeros(len(state), 1):
                    brackets.append(Field(f"[{g.name}, {h.name}]", expr, adds_dimension=False))
                    continue
                grows = _rank(kept + [expr], _GENERIC) > rank
                field = Field(f"[{g.name}, {h.name}]", expr, adds_dimension=grows)
                brackets.append(field)
                if grows:
                    kept.append(expr)
                    rank += 1
                    new_layer.append(field)
        layer = new_layer
    return Controllability(model=model, state=state, inputs=inputs, fields=fields, brackets=tuple(brackets),
                           constraints=A, rank=rank, dimension=len(state), inputs_rank=inputs_rank,
                           lengths=lengths)
