"""Symbolic derivations (sympy), the course's way: T_{i-1,i}, the D_i and the MGD algorithm, J and
det J, Lagrange's dynamic model, Paul's method. Each runs in a bounded worker; an answer over the
bound is 200 with ``timed_out: true`` and a ``reason`` (with the parts finished in time, if any)."""
from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict, Field

from server.api.deps import resolve_robot
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import RobotRef
from server.models.core.limits import MAX_JOINTS, MAX_SYMBOLIC_DYNAMICS_JOINTS, MAX_SYMBOLIC_JOINTS, SYMBOLIC_TIMEOUT_S
from server.models.symbolic import BoundedAnswer, SingularConfiguration, derive

router = APIRouter(prefix="/v1/symbolic", tags=["symbolic"], route_class=OrjsonRoute)

SymbolNames = Annotated[list[Annotated[str, Field(max_length=16)]], Field(max_length=8 * MAX_JOINTS)]
_SYMBOLS_DOC = ("table cells kept as symbols, named the course's way: a{i-1}, alpha{i-1} (row i's a_{i-1}, "
                "α_{i-1}), r{i}, theta{i}; a{n} and r{n+1} the tool point's x and z in R_n; m{i}, cx{i} cy{i} "
                "cz{i}, Ixx{i} … Iyz{i} the inertial parameters of body i; g the gravity magnitude")


_SIZE_DOC = (f"at most {MAX_SYMBOLIC_JOINTS} joints for fk, jacobian and paul, {MAX_SYMBOLIC_DYNAMICS_JOINTS} for "
             "dynamics; a larger robot is a 422 (loc robot) before any derivation starts")


class SymbolicRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef = Field(description=f"a preset id or an inline DHM description; {_SIZE_DOC}")
    symbols: SymbolNames = Field(default_factory=list, description=_SYMBOLS_DOC, examples=[["a1", "a2"]])


class PaulRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef = Field(description=f"a preset id or an inline DHM description; at most {MAX_SYMBOLIC_JOINTS} "
                                        "joints (else 422 before any derivation starts)")
    p: int = Field(ge=0, lt=MAX_JOINTS, description="the split: T_{p,p-1}···T_{1,0}·U_0 = T_{p,p+1}···T_{n-1,n}")


class Bounded(BaseModel):
    timed_out: bool = Field(description=f"true when the derivation exceeded its bound ({SYMBOLIC_TIMEOUT_S:g} s)")
    complete: bool = Field(description="false when timed out or when sympy gave up")
    reason: str | None = Field(None, description="why the answer is incomplete")
    seconds: float = Field(description="wall time of the derivation, s")


# Each answer's fields are absent when no part of it was finished in time (timed_out: true).
Symbols = Field(None, description="the table cells named in `symbols` → the robot's values")


class Intermediate(BaseModel):
    name: str = Field(description="its name, e.g. D1 or c12")
    expr: str = Field(description="its expression, sympy text")
    latex: str = Field(description="its expression in LaTeX")
    kind: str = Field(description='"D" (intermediate variable) or "abbreviation" (c34 = c3·c4 − s3·s4)')


class FKSymbolicAnswer(BaseModel):
    transforms: list[list[list[str]]] | None = Field(None, description="T_{i-1,i}, i = 1…n")
    T: list[list[str]] | None = Field(None, description="T_{0,n} written with the D_i")
    intermediates: list[Intermediate] | None = Field(None, description="the intermediate variables D_i and abbreviations, in the order of computation")
    X: dict[str, str] | None = Field(None, description="x, y, z of O_{n+1} in R_0 and x_x … z_z")
    latex: str | None = Field(None, description="the derivation as a LaTeX document")
    mathml: dict[str, list[str]] | None = Field(None, description="presentation MathML blocks")
    text: str | None = Field(None, description="the whole derivation as plain text")
    algorithm: str | None = Field(None, description="Python source of the MGD algorithm")
    symbols: dict[str, float] | None = Symbols


class FKSymbolicResponse(Bounded, FKSymbolicAnswer):
    pass


class SingularConfigurationOut(BaseModel):
    condition: str = Field(description='a factor of the determinant set to 0, e.g. "sin(q5) = 0"')
    latex: str = Field(description="the factor")
    solutions: list[dict[str, str]] = Field(description="its roots {joint variable: value} (one joint only)")
    note: str | None = Field(None, description="present for a factor relating several joints (not solved)")


class JacobianSymbolicAnswer(BaseModel):
    J: list[list[str]] | None = Field(None, description="6×n, rows [v; ω] of O_{n+1}, axes of R_0")
    det: str | None = Field(None, description="the determinant (course notation)")
    det_q: str | None = Field(None, description="the determinant as a function of q (trigonometric)")
    det_of: str | None = Field(None, description="which determinant: det J_t or det(J_t·J_tᵀ)")
    task: str | None = Field(None, description="the task whose rows give the determinant")
    det_method: str | None = Field(None, description="how the determinant is obtained: 'wrist blocks' (spherical "
                                   "wrist: det A·det C of J at the wrist centre in R_3), 'intermediate frame' (J in "
                                   "R_{n/2}, expanded), 'square' (det J_t), 'gram' (det(J_t·J_tᵀ)), 'identically zero' "
                                   "(J_t has rank < its rows everywhere) or 'refused' (det(J_t·J_tᵀ) of more than 5 "
                                   "joints does not finish within the bound: not started)")
    det_note: str | None = Field(None, description="why there is no determinant, or what the technique did")
    singular_configurations: list[SingularConfigurationOut] | None = Field(None, description="the configurations where det J = 0, each with its condition")
    latex: str | None = Field(None, description="J and its determinant in LaTeX")
    mathml: dict[str, list[str]] | None = Field(None, description="J and its determinant in MathML")
    symbols: dict[str, float] | None = Symbols


class JacobianSymbolicResponse(Bounded, JacobianSymbolicAnswer):
    pass


class DynamicsSymbolicAnswer(BaseModel):
    K: str | None = Field(None, description="kinetic energy K(q, q̇), J")
    V: str | None = Field(None, description="potential energy V(q), J")
    A: list[list[str]] | None = Field(None, description="inertia matrix A(q), rows of expressions")
    christoffel: list[list[list[str]]] | None = Field(None, description="christoffel[i][j][k] = c_ijk")
    C: list[list[str]] | None = Field(None, description="C_kj = Σ_i c_ijk q̇_i (q̇_i is qdot_i)")
    g: list[str] | None = Field(None, description="gravity vector g(q) = ∂V/∂q, one expression per joint")
    latex: str | None = Field(None, description="the model written in LaTeX")
    mathml: dict[str, list[str]] | None = Field(None, description="the model written in MathML")
    symbols: dict[str, float] | None = Symbols
    missing_inertia: list[int] | None = Field(None, description="bodies (1-based) without inertial parameters")


class DynamicsSymbolicResponse(Bounded, DynamicsSymbolicAnswer):
    pass


class PaulEquationOut(BaseModel):
    lhs: str = Field(description="left-hand side, sympy text")
    rhs: str = Field(description="right-hand side, sympy text")
    type: str | None = Field(None, description='course type "1"…"7", "linear" (X·q_j = Y) or null')
    form: str | None = Field(None, description="the equation rewritten in its type's form (null without a type)")
    unknowns: list[str] = Field(description="the joint variables it holds that are not yet known")
    cell: list[int] = Field(description="(row, column) of the matrix equation, 1-based")
    step: int | None = Field(None, description="the step of the resolution at which it is used (null when unused)")
    known: list[str] = Field(description="joint variables solved at earlier steps")
    with_: int | None = Field(None, alias="with", description="index of the other equation of a system")
    coefficients: dict[str, str] = Field(description="X, Y, Z … of its type")
    latex: str = Field(description="the equation in LaTeX")


class PaulSystemOut(BaseModel):
    type: str = Field(description="the course's type of the system")
    form: str = Field(description="the system in its type's form")
    equations: list[int] = Field(description="indices in `equations`")
    step: int = Field(description="the step of the resolution")
    unknowns: list[str] = Field(description="the joint variables it solves")
    known: list[str] = Field(description="the joint variables solved at earlier steps")


class PaulSymbolicAnswer(BaseModel):
    p: int | None = Field(None, description="the split asked")
    matrix_equation: str | None = Field(None, description="the matrix equation of split p, in words")
    left: list[list[str]] | None = Field(None, description="its left-hand matrix, rows of expressions")
    right: list[list[str]] | None = Field(None, description="its right-hand matrix, rows of expressions")
    equations: list[PaulEquationOut] | None = Field(None, description="the scalar equations, one per matrix cell that holds an unknown")
    systems: list[PaulSystemOut] | None = Field(None, description="equations solved together (a pair of the same type), in resolution order")
    symbols: dict[str, float] | None = Symbols


class PaulSymbolicResponse(Bounded, PaulSymbolicAnswer):
    pass


def _answer_out(schema: type[BaseModel], bounded: BoundedAnswer[Any], **given: Any) -> NumpyJSONResponse:
    """The answer's fields (none when no part came in time), then the bound's."""
    answer = {} if bounded.answer is None else out(schema, bounded.answer, **given)
    return NumpyJSONResponse({**answer, **out(Bounded, bounded)})


def _singular_out(s: SingularConfiguration) -> dict[str, Any]:
    content = out(SingularConfigurationOut, s)
    if s.note is None:
        del content["note"]           # a note only for a relation between several joints, absent otherwise
    return content


@router.post("/fk", response_model=FKSymbolicResponse, description=(
    "T_{i-1,i}, T_{0,n} computed from the right with the intermediate variables D_i, X, the MGD algorithm; "
    f"robots of at most {MAX_SYMBOLIC_JOINTS} joints (else 422, see the robot field)."))
def symbolic_fk(req: SymbolicRequest) -> NumpyJSONResponse:
    return _answer_out(FKSymbolicAnswer, derive("fk", resolve_robot(req.robot), symbols=req.symbols))


@router.post("/jacobian", response_model=JacobianSymbolicResponse, description=(
    "The symbolic geometric Jacobian, its simplified determinant and the singular configurations; robots of "
    f"at most {MAX_SYMBOLIC_JOINTS} joints (else 422, see the robot field)."))
def symbolic_jacobian(req: SymbolicRequest) -> NumpyJSONResponse:
    bounded = derive("jacobian", resolve_robot(req.robot), symbols=req.symbols)
    singular = [] if bounded.answer is None else [_singular_out(s) for s in bounded.answer.singular_configurations]
    return _answer_out(JacobianSymbolicAnswer, bounded, singular_configurations=singular)


@router.post("/dynamics", response_model=DynamicsSymbolicResponse, description=(
    f"Lagrange: K, V, A(q), the c_ijk, C(q, q̇), g(q); robots of at most {MAX_SYMBOLIC_DYNAMICS_JOINTS} joints "
    "(else 422, see the robot field)."))
def symbolic_dynamics(req: SymbolicRequest) -> NumpyJSONResponse:
    return _answer_out(DynamicsSymbolicAnswer, derive("dynamics", resolve_robot(req.robot), symbols=req.symbols))


@router.post("/paul", response_model=PaulSymbolicResponse, description=(
    "Paul's method: the matrix equation of split p, its scalar equations and their course types; robots of "
    f"at most {MAX_SYMBOLIC_JOINTS} joints (else 422, see the robot field)."))
def symbolic_paul(req: PaulRequest) -> NumpyJSONResponse:
    bounded = derive("paul", resolve_robot(req.robot), p=req.p)
    equations = [] if bounded.answer is None else [out(PaulEquationOut, e, with_=e.partner)
                                                   for e in bounded.answer.equations]
    return _answer_out(PaulSymbolicAnswer, bounded, equations=equations)
