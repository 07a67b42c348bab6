"""Differential and inverse models: Jacobians and singularities, MGI (IK), MDI and statics."""
from __future__ import annotations

import math
from typing import Annotated, Literal

from fastapi import APIRouter, Request, Response
from pydantic import BaseModel, ConfigDict, Field
from starlette.concurrency import run_in_threadpool

from server.api.batches import (
                                ConfigurationsRequest,
                                IKBatchRequest,
                                IKBatchResponse,
                                JacobianBatchResponse,
                                ik_batch_reply,
                                jacobian_batch_reply,
)
from server.api.deps import robot_of
from server.api.npy import NPY_ANSWER, ROBOT_QUERY, request_body
from server.api.offload import in_worker
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import (
    FiniteFloat,
    IKMethod,
    JointVector,
    Matrix4,
    MDIMethod,
    OrientationIn,
    Representation,
    RobotRef,
    SecondaryObjective,
    Task,
    Vec3,
)
from server.models.arm import differential as diff
from server.models.arm.inverse_geometric import solve_ik, target_from_matrix, target_from_pose
from server.models.core.limits import MAX_ITERATIONS, MAX_RESTARTS

router = APIRouter(prefix="/v1", tags=["differential"], route_class=OrjsonRoute)

Matrix = list[list[float]]


class JacobianRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q: JointVector = Field(description="joint values (rad for R, m for P)", examples=[[0.3, 0.8]])
    kind: Literal["geometric", "analytic"] = Field("geometric", description="J = [J_P; J_O] or J_a")
    frame: int | Literal["world", "tool"] = Field(
        "world", description="projection frame of the geometric J: 'world', 'tool' or an index 0..n+1 (R_b)")
    representation: Representation = Field("rpy", description="orientation representation of J_a")
    task: Task | None = Field(None, description="rows of [v; ω] kept (default: the robot's own task)")


class EllipsoidOut(BaseModel):
    center: list[float] = Field(description="tool point, world, m")
    axes: Matrix = Field(description="unit axes as rows, world")
    radii: list[float] = Field(description="σ_i along each axis, m/s per unit ‖q̇‖")


class JacobianResponse(BaseModel):
    J: Matrix = Field(description="the Jacobian asked: task rows of [v; ω] (geometric) or J_a, one column per joint")
    singular_values: list[float] = Field(description="σ_1 ≥ … ≥ σ_min(m, n) of J")
    rank: int = Field(description="numerical rank of J")
    condition_number: float | None = Field(description="κ = σ_1/σ_min(m, n) ≥ 1; null: J is singular (κ = ∞)")
    manipulability: float = Field(description="w = √det(J·Jᵀ) = Π σ_i")
    singular: bool = Field(description="rank < min(m, n), or a representation singularity of J_a")
    det: float | None = Field(description="det J for a square J, else null")
    note: str = Field(description="what the singularity is, when there is one")
    ellipsoid: EllipsoidOut = Field(description="velocity ellipsoid of the tool point (linear task rows)")
    kind: Literal["geometric", "analytic"] = Field(description="the kind of J answered")
    task: Task = Field(description="the task of J's rows: the one asked, else the robot's own task (the largest "
                       "its J can perform); 'full' for J_a")
    rows: list[str] = Field(description="the name of each row of J, as in the course: v_x, v_y, v_z, ω_x, ω_y, "
                            "ω_z (Greek ω, UTF-8); for J_a v_x, v_y, v_z then <representation>[i], the rates of "
                            "the representation's values")


@router.post("/jacobian", response_model=JacobianResponse)
async def jacobian(req: JacobianRequest) -> NumpyJSONResponse:
    """J(q) (geometric, world or R_b axes) or J_a(q), its SVD, rank, κ, w and the velocity ellipsoid."""
    robot = await robot_of(req.robot)
    rep = diff.jacobian_report(robot, req.q, req.kind, req.frame, req.representation, req.task)
    # J, singular and note are the report's (J_a, its representation singularities); the SVD is the analysis's
    return NumpyJSONResponse(out(JacobianResponse, rep.analysis, J=rep.J, singular=rep.singular, note=rep.note,
                                 ellipsoid=rep.velocity, kind=rep.kind, task=rep.task, rows=rep.row_names,
                                 condition_number=_finite_or_none(rep.analysis.condition_number)))


@router.post("/jacobian/batch", response_model=JacobianBatchResponse, responses=NPY_ANSWER,
             openapi_extra=request_body(ConfigurationsRequest, "Q, (m, n) float64: one configuration per row"))
async def jacobian_batch(request: Request, robot: str | None = ROBOT_QUERY) -> Response:
    """J (6 × n, world axes, of the tool point) at many configurations at once: a JSON body, or an
    application/x-npy body (``?robot=<id>``); the (m, 6, n) answer as JSON or, with ``Accept:
    application/x-npy``, as .npy."""
    return await in_worker(jacobian_batch_reply, await request.body(), request.headers.get("content-type"),
                           request.headers.get("accept"), robot)


def _finite_or_none(value: float) -> float | None:
    """JSON has no ∞: an infinite κ is answered null (its description says so), never NaN."""
    return value if math.isfinite(value) else None


class TargetT(BaseModel):
    model_config = ConfigDict(extra="forbid")
    T: Matrix4 = Field(description="world → tool frame, 4×4")


class TargetX(BaseModel):
    model_config = ConfigDict(extra="forbid")
    position: Vec3 = Field(description="tool point, world, m")
    orientation: OrientationIn | None = Field(None, description="tool orientation (identity when omitted)")


class IKRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    target: TargetT | TargetX = Field(description="the target: a 4×4 frame T, or a tool point with an optional orientation")
    method: IKMethod | None = Field(
        None, description="analytic | newton | gradient | pinv | dls (default: analytic where it exists, else dls)")
    q0: JointVector | None = Field(None, description="initial guess / preferred configuration")
    tolerance: FiniteFloat = Field(1e-9, gt=0, description="accepted ‖e‖ (m and rad) of a numeric method; "
                                   "closed-form solutions are exact and checked by the forward model at 1e-7")
    max_iterations: int | None = Field(None, ge=1, le=MAX_ITERATIONS, description="per attempt")
    restarts: int = Field(40, ge=0, le=MAX_RESTARTS, description="random restarts within the joint limits")
    task: Task | None = Field(None, description="coordinates to match (default: what the target asks — the full "
                              "pose for T, solved on all six rows whenever it is reachable, falling back to the "
                              "robot's own task when it is not; the position for a position without orientation)")


class IKResponse(BaseModel):
    converged: bool = Field(description="the asked target is reached: the named task, else every row of the target "
                            "(left-out rows included, within the tolerance)")
    q: list[float] = Field(description="the solution (the one nearest q0 for a closed form), rad or m")
    solutions: list[list[float]] = Field(description="every analytic solution within limits; one for a numeric method")
    all_solutions: list[list[float]] = Field(
        description="every solution of the closed form, within the joint limits first (= solutions), then those "
                    "outside (revolute angles at the turn nearest q0); a numeric method: = solutions")
    within_limits: list[bool] = Field(description="one per all_solutions: within the joint limits")
    iterations: int = Field(description="iterations of a numeric method (0 for a closed form)")
    error: float = Field(description="‖e‖ of q, task rows of [p_d − p; θu]")
    reason: str = Field(description="why the solve ended, in words")
    history: list[float] = Field(description="‖e‖ after each numeric iteration")
    method: IKMethod = Field(description="the method used (pinv where Newton met a J of rank < 6)")
    task: Task = Field(description="the task solved")
    rows: list[str] = Field(description="its rows of [v; ω], as in the course: v_x, v_y, v_z, ω_x, ω_y, ω_z "
                            "(Greek ω, UTF-8)")
    left_out: list[str] = Field(description="rows of the target the task does not hold (the robot's J has rank < 6, "
                                "or a smaller task was named)")
    residual: list[float] = Field(description="the error [p_d − p; θu] on each left_out row at q, m and rad")


@router.post("/ik", response_model=IKResponse)
async def ik(req: IKRequest) -> NumpyJSONResponse:
    """The inverse geometric model: every closed-form solution, or a bounded numeric solve."""
    robot = await robot_of(req.robot)
    if isinstance(req.target, TargetT):
        target = target_from_matrix(req.target.T, "target.T")
    else:
        o = req.target.orientation
        target = target_from_pose(req.target.position, None if o is None else o.representation,
                                  None if o is None else o.value, "target")
    args = (robot, target, req.method, req.q0, req.tolerance, req.max_iterations, req.restarts, req.task)
    # one attempt (or the closed form) takes microseconds, here; random restarts may take milliseconds: a thread
    res = solve_ik(*args) if req.restarts == 0 or req.method == "analytic" else await run_in_threadpool(solve_ik, *args)
    return NumpyJSONResponse(out(IKResponse, res))


@router.post("/ik/batch", response_model=IKBatchResponse, openapi_extra=request_body(IKBatchRequest))
async def ik_batch(request: Request) -> Response:
    """The MGI of many target frames, each solved as /v1/ik solves one (restarts 0 by default), bounded in all."""
    return await in_worker(ik_batch_reply, await request.body(), request.headers.get("content-type"))


class MDIRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q: JointVector = Field(description="joint values, rad or m")
    xdot: Annotated[list[FiniteFloat], Field(min_length=2, max_length=6)] = Field(
        description="task velocity ẋ: 6 → [v; ω], 4 → [v; ω_z], 3 → v, 2 → (v_x, v_y), world axes")
    method: MDIMethod = Field("pinv", description="inverse (J⁻¹), pinv (J⁺), weighted (W-weighted J⁺) or dls (damped least squares)")
    weights: list[FiniteFloat] | list[list[FiniteFloat]] | None = Field(None, description="W (n) or (n×n)")
    damping: FiniteFloat = Field(0.05, gt=0, description="μ of the damped least squares")
    qdot0: JointVector | SecondaryObjective | None = Field(
        None, description="q̇_0 of the null-space term (I − K·J)·q̇_0, or a named secondary objective")
    task: Task | None = Field(None, description="rows of [v; ω] (default from the length of ẋ)")


class MDIResponse(BaseModel):
    qdot: list[float] = Field(description="joint velocities q̇, rad/s or m/s")
    residual: list[float] = Field(description="ẋ − J·q̇")
    compatible: bool = Field(description="rank([J | ẋ]) = rank(J)")
    method: MDIMethod = Field(description="the inverse used (pinv where 'inverse' met a singular J, note says so)")
    note: str = Field(description="what was done at a singular J (e.g. J⁺ used instead of J⁻¹), else empty")
    task: Task = Field(description="the rows of [v; ω] that ẋ holds")
    rows: list[str] = Field(description="their names, as in the course: v_x, v_y, v_z, ω_x, ω_y, ω_z (Greek ω)")


@router.post("/mdi", response_model=MDIResponse)
async def mdi(req: MDIRequest) -> NumpyJSONResponse:
    """The inverse differential model q̇ = K(q)·ẋ (+ null-space term)."""
    robot = await robot_of(req.robot)
    res = diff.solve_mdi(robot, req.q, req.xdot, req.method, req.weights, req.damping, req.qdot0, req.task)
    return NumpyJSONResponse(out(MDIResponse, res))


class StaticsRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q: JointVector = Field(description="joint values, rad or m")
    wrench: Annotated[list[FiniteFloat], Field(min_length=6, max_length=6)] = Field(
        description="F_e = [f; m] exerted BY the tool on the environment at O_{n+1} (the course's F_e, as /v1/dynamics), world axes, N and N·m")


class StaticsResponse(BaseModel):
    tau: list[float] = Field(description="τ = Jᵀ·F, N·m or N")


@router.post("/statics", response_model=StaticsResponse)
async def statics(req: StaticsRequest) -> NumpyJSONResponse:
    """Statics τ = Jᵀ(q)·F."""
    robot = await robot_of(req.robot)
    return NumpyJSONResponse(out(StaticsResponse, None, tau=diff.statics(robot, req.q, req.wrench)))
