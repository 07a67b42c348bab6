"""Wheeled mobile robots (chapter 10): kinematic models, simulation with controllers, controllability, and the
steerable-wheel robot. Parameters: unicycle {r, l} (wheel radius, half the distance between the wheels, m);
car {L, phi_max} (wheelbase m, steering bound rad; optional phi_dot_max rad/s, r and l for rear wheel speeds)."""
from __future__ import annotations

from typing import Annotated, Any, Literal

from fastapi import APIRouter
from pydantic import BaseModel, ConfigDict, Field

from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import FiniteFloat, MobileControllerKind
from server.models.core.limits import MAX_SIMULATION_SAMPLES, MAX_SIMULATION_WORK, MAX_WAYPOINTS, MAX_WHEELS
from server.models.mobile import (
    BROCKETT,
    controllability,
    kinematics,
    make_vehicle,
    simulate_spec,
    steerable_wheel_commands,
)
from server.models.mobile.controllability import Field as VectorField

router = APIRouter(prefix="/v1/mobile", tags=["mobile robots"], route_class=OrjsonRoute)

Model = Literal["unicycle", "car"]
Vec2 = Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)]
Params = Annotated[dict[str, FiniteFloat | None], Field(
    description="unicycle {r, l}: wheel radius and half-track (m); car {L, phi_max}: wheelbase (m) and steering "
                "bound (rad, < π/2), optional phi_dot_max (rad/s), r and l (m, for the rear wheel speeds)",
    examples=[{"r": 0.05, "l": 0.2}])]
State = Annotated[list[FiniteFloat], Field(min_length=3, max_length=4,
                                           description="unicycle [x, y, θ]; car [x, y, θ, φ] (m, rad)")]


class InputsIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    wheel_speeds: Vec2 | None = Field(None, description="[ω_right, ω_left], rad/s (unicycle)")
    v: FiniteFloat | None = Field(None, description="u_1 = v, m/s")
    omega: FiniteFloat | None = Field(None, description="ω, rad/s (unicycle)")
    phi_dot: FiniteFloat | None = Field(None, description="u_2 = φ̇, rad/s (car)")


class KinematicsIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    model: Model = Field(description="the wheeled robot: unicycle or car")
    params: Params
    state: State
    inputs: InputsIn = Field(description="the inputs: wheel speeds, or (v, ω) / (v, φ̇)", examples=[{"wheel_speeds": [10.0, 8.0]}])
    point: Vec2 | None = Field(None, description="a body point P = (p, q) in the robot frame (m): its velocity "
                                                 "(ẋ_P, ẏ_P) = H(X)·(v, ω); H is invertible iff p ≠ 0")


class PointOut(BaseModel):
    position: list[float] = Field(description="P in world coordinates, m")
    velocity: list[float] = Field(description="(ẋ_P, ẏ_P), m/s")
    H: list[list[float]] = Field(description="H(X) of (ẋ_P, ẏ_P) = H(X)·(v, ω)")
    det_H: float = Field(description="det H = p (zero when the point lies on the wheel axis)")
    invertible: bool = Field(description="H is invertible (p ≠ 0): the point can be steered along any velocity")


class KinematicsOut(BaseModel):
    state_dot: list[float] = Field(description="Ẋ = B(X)·U")
    v: float = Field(description="m/s")
    omega: float = Field(description="rad/s")
    inputs: list[float] = Field(description="U applied: (v, ω) or (v, φ̇) after the steering bounds")
    wheel_speeds: list[float] | None = Field(description="[ω_right, ω_left] (rear wheels for the car), rad/s")
    B: list[list[float]] = Field(description="B(X) of Ẋ = B(X)·U, one column per input")
    r_min: float | None = Field(description="car: minimum turning radius L / tan φ_max, m")
    point: PointOut | None = Field(description="the body point's velocity when `inputs.point` is given, else null")


@router.post("/kinematics", response_model=KinematicsOut)
def post_kinematics(req: KinematicsIn) -> NumpyJSONResponse:
    """Ẋ = B(X)·U of the unicycle or the car; wheel speeds ↔ (v, ω); optionally a body point's velocity."""
    vehicle = make_vehicle(req.model, req.params)
    k = kinematics(vehicle, req.state, req.inputs.model_dump(), req.point)
    point = None if req.point is None else out(PointOut, k, position=k.point_position, velocity=k.point_velocity,
                                                invertible=k.H_invertible)
    return NumpyJSONResponse(out(KinematicsOut, k, inputs=k.U, r_min=getattr(vehicle, "r_min", None), point=point))


class ReferenceIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: Literal["line", "circle", "figure_eight", "waypoints"] = Field(description="the path: line, circle, figure_eight or waypoints")
    point: Vec2 | None = Field(None, description="line: a point (m)")
    heading: FiniteFloat | None = Field(None, description="line: direction ψ (rad)")
    center: Vec2 | None = Field(None, description="circle / figure_eight: centre (m)")
    radius: FiniteFloat | None = Field(None, gt=0, description="circle: radius (m)")
    clockwise: bool | None = Field(None, description="circle: run clockwise")
    size: FiniteFloat | None = Field(None, gt=0, description="figure_eight: overall width (m)")
    points: Annotated[list[Vec2], Field(min_length=2, max_length=MAX_WAYPOINTS)] | None = Field(
        None, description="waypoints [[x, y], …] (m)")
    closed: bool | None = Field(None, description="waypoints: loop back to the first")


class ControllerIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: MobileControllerKind = Field(description="the controller: path_following, tracking, posture or pure_pursuit")
    reference: ReferenceIn | None = Field(None, description="the path (not for posture)")
    speed: FiniteFloat | None = Field(None, description="path speed, or the reference vehicle's speed (m/s)")
    goal: Annotated[list[FiniteFloat], Field(min_length=3, max_length=3)] | None = Field(
        None, description="posture: [x, y, θ] (m, rad)")
    point: Vec2 | None = Field(None, description="tracking: body point P = (p, q), p ≠ 0 (m)")
    s0: FiniteFloat | None = Field(None, description="tracking: reference vehicle's start arc length (m)")
    k: FiniteFloat | None = Field(None, description="tracking / posture gain (1/s)")
    k_d: FiniteFloat | None = Field(None, description="path following: lateral gain (1/m²)")
    k_theta: FiniteFloat | None = Field(None, description="path following: heading gain (1/m)")
    gamma: FiniteFloat | None = Field(None, description="posture: distance gain γ (1/s)")
    h: FiniteFloat | None = Field(None, description="posture: gain h on the goal direction")
    v_max: FiniteFloat | None = Field(None, description="posture: speed bound (m/s)")
    lookahead: FiniteFloat | None = Field(None, description="pure pursuit: look-ahead arc length L_d (m)")
    goal_tolerance: FiniteFloat | None = Field(None, description="pure pursuit: stop radius at the end (m)")
    steering_gain: FiniteFloat | None = Field(None, description="car: steering servo gain k_s (1/s)")


class SimulateIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    model: Model = Field(description="the wheeled robot: unicycle or car")
    params: Params
    x0: State
    dt: FiniteFloat = Field(0.01, gt=0, description="integration step, s")
    duration: FiniteFloat = Field(gt=0, description=f"s; the work is bounded: (duration / dt) steps × state size "
                                  f"(3 unicycle, 4 car) ≤ {MAX_SIMULATION_WORK}")
    output_dt: FiniteFloat | None = Field(
        None, gt=0, description=f"time between returned samples, s: a whole multiple of dt, at most "
        f"{MAX_SIMULATION_SAMPLES} samples returned (the last step always is); default every step, or the "
        "smallest multiple of dt that fits")
    inputs: Annotated[list[Vec2], Field(min_length=1, max_length=MAX_SIMULATION_SAMPLES)] | None = Field(
        None, description="one row U = [u_1, u_2] per integration step, or a single row held for the whole duration")
    inputs_as: Literal["U", "wheel_speeds"] = Field(
        "U", description="rows are U = (v, ω) / (v, φ̇), or unicycle wheel speeds [ω_right, ω_left] (rad/s)")
    controller: ControllerIn | None = Field(None, description="a feedback controller instead of open-loop inputs")


class ReferenceOut(BaseModel):
    path: list[list[float]] | None = Field(description="points of the reference path (or the goal), m")
    points: list[list[float]] | None = Field(description="tracking: the reference vehicle's point per sample")


class SimulateOut(BaseModel):
    t: list[float] = Field(description="sample times, s")
    states: list[list[float]] = Field(description="the state X per sample (see state_names), m and rad")
    inputs: list[list[float]] = Field(description="U per sample (the last one is the command at the end)")
    wheel_speeds: list[list[float]] | None = Field(description="[ω_right, ω_left] per sample, rad/s")
    errors: dict[str, list[float]] = Field(description="controller errors per sample, by name")
    tolerance: dict[str, float] = Field(description="the controller's stated tolerance on |error| at the end")
    converged: bool | None = Field(description="final errors within tolerance (null without a controller)")
    state_names: list[str] = Field(description="the state coordinates, in order")
    input_names: list[str] = Field(description="the inputs, in order")
    steering_saturated: int = Field(description="car: integration steps where the steering bounds cut φ̇")
    reference: ReferenceOut = Field(description="the controller's reference path as drawn (empty without one)")
    dt: float = Field(description="integration step, s")
    output_dt: float = Field(description="time between returned samples, s (a multiple of dt; the last may be closer)")
    steps: int = Field(description="integration steps done")


@router.post("/simulate", response_model=SimulateOut)
def post_simulate(req: SimulateIn) -> NumpyJSONResponse:
    """Fixed-step (RK4) simulation from an input sequence or a controller: path following, tracking of a
    reference vehicle through P and H(X)⁻¹, posture stabilisation (unicycle), pure pursuit."""
    vehicle = make_vehicle(req.model, req.params)
    controller = None
    if req.controller is not None:
        controller = req.controller.model_dump(exclude_none=True)
        if req.controller.reference is not None:
            controller["reference"] = req.controller.reference.model_dump(exclude_none=True)
    sim = simulate_spec(vehicle, req.x0, req.dt, req.duration, inputs=req.inputs, controller=controller,
                        inputs_as=req.inputs_as, output_dt=req.output_dt)
    return NumpyJSONResponse(out(SimulateOut, sim, state_names=vehicle.state_names, input_names=vehicle.input_names,
                                 reference=out(ReferenceOut, None, path=sim.reference_path,
                                               points=sim.reference_points)))


class ControllabilityIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    model: Literal["unicycle", "car", "wheel"] = Field(
        description="unicycle (x, y, θ), car (x, y, θ, φ), or one wheel rolling on the plane (x, y, θ, ψ)")
    state: dict[str, FiniteFloat] | None = Field(
        None, description="optional values (state names, L, r) where the rank is also evaluated",
        examples=[{"theta": 0.5}])


class FieldOut(BaseModel):
    name: str = Field(description="the field's name: g_i for an input, [g_i, g_j] for a bracket")
    components: list[str] = Field(description="one expression per state coordinate")
    latex: str = Field(description="the field in LaTeX")
    adds_dimension: bool = Field(description="independent of the fields listed before it")


class ConstraintsOut(BaseModel):
    A: list[list[str]] = Field(description="A(X) as rows of expressions (columns: the constraints A(X)ᵀ·Ẋ = 0)")
    count: int = Field(description="number of constraints (columns of A(X))")
    annihilates_fields: bool = Field(description="A(X)ᵀ·B(X) = 0 identically")


class BrockettOut(BaseModel):
    statement: str = Field(description="Brockett's necessary condition for a smooth time-invariant stabilising feedback, in words")
    inputs_rank: int = Field(description="rank(g_1, …, g_m)")
    satisfied: bool = Field(description="the condition holds for this model")
    consequence: str = Field(description="what the condition implies for posture stabilisation")


class ControllabilityOut(BaseModel):
    model: str = Field(description="the model analysed")
    state_names: list[str] = Field(description="the state coordinates X, in order")
    input_names: list[str] = Field(description="the inputs U, in order (one vector field g_i each)")
    vector_fields: list[FieldOut] = Field(description="columns g_i of B(X)")
    brackets: list[FieldOut] = Field(description="[g, h] = (∂h/∂X)·g − (∂g/∂X)·h, breadth first")
    rank: int = Field(description="dimension of the Lie algebra at a generic point")
    dimension: int = Field(description="n, the state dimension")
    controllable: bool = Field(description="the Lie algebra rank equals the state dimension (rank = dimension)")
    rank_at_state: int | None = Field(description="rank of the fields and brackets at the given `state` values (null when none was given)")
    constraints: ConstraintsOut = Field(description="A(X) (columns: constraints A(X)ᵀ·Ẋ = 0) and the check "
                                                    "A(X)ᵀ·B(X) = 0")
    integrable_constraints: int = Field(description="n − p holonomic constraints (Frobenius)")
    brockett: BrockettOut = Field(description="Brockett's condition for smooth posture stabilisation")
    tangent_linearization_controllable: bool = Field(description="the linearisation about a rest point is controllable (false for a nonholonomic robot)")


def _fields_out(fields: tuple[VectorField, ...]) -> list[dict[str, Any]]:
    return [out(FieldOut, f, components=f.text) for f in fields]


@router.post("/controllability", response_model=ControllabilityOut)
def post_controllability(req: ControllabilityIn) -> NumpyJSONResponse:
    """Input vector fields, their Lie brackets, the rank test dim Lie(g_i) = n, and Brockett's condition."""
    c = controllability(req.model)
    return NumpyJSONResponse(out(
        ControllabilityOut, c, state_names=c.state, input_names=c.inputs, vector_fields=_fields_out(c.fields),
        brackets=_fields_out(c.brackets), rank_at_state=None if req.state is None else c.rank_at(req.state),
        constraints=out(ConstraintsOut, None, A=c.constraints_text, count=c.constraints.shape[1],
                        annihilates_fields=c.constraints_annihilate_fields()),
        brockett=out(BrockettOut, c, statement=BROCKETT, satisfied=c.brockett_satisfied,
                     consequence=c.brockett_consequence),
        tangent_linearization_controllable=c.tangent_linearization_controllable()))


class WheelsIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    wheels: Annotated[list[Vec2], Field(min_length=1, max_length=MAX_WHEELS)] = Field(
        description="contact points ρ_i = (a_i, b_i) in the robot frame, centre at the origin (m)",
        examples=[[[0.3, 0.0], [-0.15, 0.26], [-0.15, -0.26]]])
    theta: FiniteFloat = Field(description="direction of the centre's velocity in the robot frame, rad")
    v: FiniteFloat = Field(description="speed of the centre along θ, m/s")
    omega: FiniteFloat = Field(description="angular speed of the body, rad/s")
    wheel_radius: FiniteFloat | None = Field(None, gt=0, description="m; gives each wheel's spin rate")


class WheelOut(BaseModel):
    position: list[float] = Field(description="the wheel's contact point in the robot frame, m")
    speed: float = Field(description="v_i = |V_i|, m/s")
    angle: float = Field(description="θ_i ∈ [0, 2π[, wheel direction in the robot frame, rad")
    velocity: list[float] = Field(description="V_i = V_C + ω × ρ_i, m/s")
    spin_rate: float | None = Field(description="v_i / wheel_radius, rad/s")
    slip: float = Field(description="lateral velocity of the wheel, m/s (0: rolling without slipping)")
    at_icr: bool = Field(description="the wheel stands at the instantaneous centre of rotation")


class WheelsOut(BaseModel):
    wheels: list[WheelOut] = Field(description="one entry per wheel, in the order given")
    icr: list[float] | None = Field(description="instantaneous centre of rotation in the robot frame, m (null for a "
                                                "translation: ω = 0, or |v / ω| beyond the finite numbers)")


@router.post("/wheels", response_model=WheelsOut)
def post_wheels(req: WheelsIn) -> NumpyJSONResponse:
    """Steerable-wheel robot: each wheel's speed and angle (v_i, θ_i) for the body command (θ, v, ω)."""
    w = steerable_wheel_commands(req.wheels, req.theta, req.v, req.omega, req.wheel_radius)
    wheels = [out(WheelOut, None, position=req.wheels[i], speed=w.speeds[i], angle=w.angles[i],
                  velocity=w.velocities[i], spin_rate=None if w.spin_rates is None else w.spin_rates[i],
                  slip=w.slip[i], at_icr=bool(w.at_icr[i])) for i in range(len(req.wheels))]
    return NumpyJSONResponse(out(WheelsOut, w, wheels=wheels))
