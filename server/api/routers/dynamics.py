"""Dynamic model (ch. 9): inverse and direct dynamics, Christoffel symbols, simulation."""
from __future__ import annotations

from typing import Annotated

import numpy as np
from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict, Field

from server.api.deps import resolve_robot
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import ControlKind, FiniteFloat, Integrator, JointVector, Profile, RobotRef, Vec3
from server.models.arm import dynamics
from server.models.core.limits import MAX_CHRISTOFFEL_JOINTS, MAX_SIMULATION_SAMPLES, MAX_SIMULATION_WORK

router = APIRouter(prefix="/v1/dynamics", tags=["dynamics"], route_class=OrjsonRoute)

Wrench = Annotated[list[FiniteFloat], Field(min_length=6, max_length=6)]
Gains = FiniteFloat | JointVector
GRAVITY_FIELD = Field(default_factory=lambda: list(dynamics.DEFAULT_GRAVITY),
                      description="gravity g₀ in world axes, m/s² (points down)")
MATRICES_NOTE = "Robots without inertial parameters (mass, com, inertia on every link) get a 422 naming the links."


class InverseRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q: JointVector = Field(description="q, rad or m", examples=[[0.3, -0.5]])
    qd: JointVector = Field(description="q̇, rad/s or m/s", examples=[[1.0, 0.5]])
    qdd: JointVector = Field(description="q̈, rad/s² or m/s²", examples=[[0.0, 0.0]])
    gravity: Vec3 = GRAVITY_FIELD
    friction: bool = Field(True, description="add F_v q̇ + F_s sgn(q̇)")
    wrench: Wrench | None = Field(None, description="F_e = [f; m] exerted BY the tool on the environment (N, "
                                                    "N·m, world axes, moment about O_{n+1}), the course's F_e and "
                                                    "the same as /v1/statics: it adds Jᵀ F_e to τ")


class InverseResponse(BaseModel):
    tau: list[float] = Field(description="τ = A q̈ + C q̇ + g + friction + Jᵀ F_e, N·m or N")
    A: list[list[float]] = Field(description="inertia matrix A(q)")
    C: list[list[float]] = Field(description="C(q, q̇), C_kj = Σ_i c_ijk q̇_i")
    g: list[float] = Field(description="g(q) = ∂V/∂q")
    friction: list[float] = Field(description="F_v q̇ + F_s sgn(q̇) (zeros when friction is false)")
    inertial: list[float] = Field(description="A(q) q̈")
    coriolis: list[float] = Field(description="C(q, q̇) q̇ (centrifugal and Coriolis)")
    external: list[float] = Field(description="Jᵀ F_e: the share of τ that exerts the wrench (as /v1/statics)")


class ForwardRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q: JointVector = Field(description="q, rad or m", examples=[[0.3, -0.5]])
    qd: JointVector = Field(description="q̇, rad/s or m/s", examples=[[0.0, 0.0]])
    tau: JointVector = Field(description="τ, N·m or N", examples=[[0.0, 0.0]])
    gravity: Vec3 = GRAVITY_FIELD
    friction: bool = Field(True, description="subtract F_v q̇ + F_s sgn(q̇)")
    wrench: Wrench | None = Field(None, description="F_e exerted BY the tool on the environment, as /v1/statics "
                                                    "(see /v1/dynamics/inverse)")


class ForwardResponse(BaseModel):
    qdd: list[float] = Field(description="q̈ = A⁻¹(τ − C q̇ − g − friction + Jᵀ F_e)")


class ChristoffelRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q: JointVector = Field(description="q, rad or m", examples=[[0.3, -0.5]])


class ChristoffelResponse(BaseModel):
    c: list[list[list[float]]] = Field(
        description="c[i][j][k] = c_ijk = ½(∂a_kj/∂q_i + ∂a_ki/∂q_j − ∂a_ij/∂q_k)")


class ControlIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: ControlKind = Field(
        description="zero: τ = 0; constant: τ = tau; gravity: τ = g(q); pd: τ = K_p (q_ref − q) − K_d q̇ "
                    "(+ g(q) with gravity_compensation); computed_torque: τ = A(q̈_r + K_d ė + K_p e) + C q̇ + g "
                    "+ friction along the trajectory models' motion q0 → q_ref")
    tau: JointVector | None = Field(default=None, description="constant: τ, N·m or N")
    q_ref: JointVector | None = Field(default=None, description="pd: set point; computed_torque: goal of the "
                                                                 "reference")
    kp: Gains | None = Field(default=None, description="pd: N·m/rad (default ω² a_ii(q0)); computed_torque: s⁻² "
                                              "(default ω² = 100)")
    kd: Gains | None = Field(default=None, description="pd: N·m·s/rad (default 2ω a_ii(q0)); computed_torque: s⁻¹ "
                                              "(default 2ω = 20)")
    profile: Profile = Field(default="quintic", description="computed_torque reference law")
    gravity_compensation: bool = Field(default=False, description="pd: add g(q)")


class SimulateRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q0: JointVector = Field(description="initial q", examples=[[0.5, 0.0]])
    qd0: JointVector = Field(description="initial q̇", examples=[[0.0, 0.0]])
    duration: FiniteFloat = Field(gt=0, le=3600, description="s", examples=[2.0])
    dt: FiniteFloat = Field(gt=0, description=f"fixed integration step, s; the work is bounded: (duration / dt) "
                            f"steps × 2n state values (q, q̇) ≤ {MAX_SIMULATION_WORK}", examples=[0.001])
    output_dt: FiniteFloat | None = Field(
        None, gt=0, description=f"time between returned samples, s: a whole multiple of dt, at most "
        f"{MAX_SIMULATION_SAMPLES} samples returned (t_f always is); default every step, or the smallest multiple "
        "of dt that fits")
    control: ControlIn = Field(description="the joint controller: zero, constant, gravity, pd or computed_torque", default_factory=lambda: ControlIn(kind="zero"))
    gravity: Vec3 = GRAVITY_FIELD
    friction: bool = Field(True, description="include the joints' friction F_v q̇ + F_s sgn(q̇)")
    integrator: Integrator = Field("rk4", description="rk4 (Runge–Kutta 4) or semi_implicit (symplectic Euler)")


class SimulateResponse(BaseModel):
    t: list[float] = Field(description="s")
    q: list[list[float]] = Field(description="q per sample, rad or m")
    qd: list[list[float]] = Field(description="q̇ per sample, rad/s or m/s")
    tau: list[list[float]] = Field(description="the controller's efforts, held over each step")
    energy: list[float] = Field(description="E = K + V, J")
    kinetic: list[float] = Field(description="K = ½ q̇ᵀ A q̇, J")
    potential: list[float] = Field(description="V, J (energy = kinetic + potential)")
    q_ref: list[list[float]] | None = Field(description="computed_torque: the reference q_r(t)")
    diverged: bool = Field(description="the run stopped early (|q| or |q̇| over the divergence bound)")
    reason: str = Field(description="why the simulation stopped early, else empty")
    dt: float = Field(description="integration step, s")
    output_dt: float = Field(description="time between returned samples, s (a multiple of dt; the last is t_f)")
    steps: int = Field(description="integration steps done")


def _array(values: list[float] | None) -> np.ndarray | None:
    return None if values is None else np.asarray(values, dtype=float)


def _gain(value: float | list[float] | None) -> np.ndarray | float | None:
    """A gain as dynamics.Control takes it: one number for every joint stays a number."""
    return value if value is None or isinstance(value, float) else np.asarray(value, dtype=float)


@router.post("/inverse", response_model=InverseResponse, description=MATRICES_NOTE)
def inverse(req: InverseRequest) -> NumpyJSONResponse:
    """τ for (q, q̇, q̈), with A(q), C(q, q̇), g(q) and the friction efforts."""
    robot = resolve_robot(req.robot)
    terms = dynamics.dynamic_terms(robot, req.q, req.qd, req.qdd, req.gravity, req.friction, req.wrench)
    return NumpyJSONResponse(out(InverseResponse, terms))


@router.post("/forward", response_model=ForwardResponse, description=MATRICES_NOTE)
def forward(req: ForwardRequest) -> NumpyJSONResponse:
    """q̈ for (q, q̇, τ): the direct dynamic model."""
    robot = resolve_robot(req.robot)
    qdd = dynamics.forward_dynamics(robot, req.q, req.qd, req.tau, req.gravity, req.friction, req.wrench)
    return NumpyJSONResponse(out(ForwardResponse, None, qdd=qdd))


@router.post("/christoffel", response_model=ChristoffelResponse,
             description=f"At most {MAX_CHRISTOFFEL_JOINTS} joints. {MATRICES_NOTE}")
def christoffel(req: ChristoffelRequest) -> NumpyJSONResponse:
    """The Christoffel symbols c_ijk(q) of A(q)."""
    robot = resolve_robot(req.robot)
    return NumpyJSONResponse(out(ChristoffelResponse, None, c=dynamics.christoffel(robot, req.q)))


@router.post("/simulate", response_model=SimulateResponse, description=MATRICES_NOTE)
def simulate(req: SimulateRequest) -> NumpyJSONResponse:
    """Integrate the dynamic model from (q0, q̇0) under a controller, with a fixed step."""
    robot = resolve_robot(req.robot)
    c = req.control
    control = dynamics.Control(c.kind, _array(c.tau), _array(c.q_ref), _gain(c.kp), _gain(c.kd), c.profile,
                               c.gravity_compensation)
    sim = dynamics.simulate(robot, req.q0, req.qd0, req.duration, req.dt, control, req.gravity, req.friction,
                            req.integrator, req.output_dt)
    return NumpyJSONResponse(out(SimulateResponse, sim))
