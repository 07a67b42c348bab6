"""Trajectory generation (ch. 8): joint-space profiles and Cartesian paths, sampled."""
from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from fastapi import APIRouter
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, WithJsonSchema, model_validator

from server.api.deps import resolve_robot
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import IKMethod, JointVector, Matrix4, OrientationIn, Profile, Representation, RobotRef, Vec3
from server.models.arm.geometric import tool_transform
from server.models.arm.trajectory_cartesian import (
    CARTESIAN_SAMPLES,
    MAX_VIA_POINTS,
    initial_configuration,
    path_pose,
    sample_joint_path,
    task_trajectory,
)
from server.models.arm.trajectory_joint import (
    JointTrajectory,
    ViaTrajectory,
    default_step,
    joint_trajectory,
    robot_joint_trajectory,
    robot_via_trajectory,
    via_trajectory,
)
from server.models.core.errors import ModelInputError
from server.models.core.limits import (
    MAX_IK_SAMPLES,
    MAX_JOINT_VIA_POINTS,
    MAX_JOINTS,
    MAX_SAMPLES,
    MAX_TRAJECTORY_VALUES,
)
from server.models.core.spatial import matrix_to
from server.models.robot import Robot

router = APIRouter(prefix="/v1/trajectories", tags=["trajectories"], route_class=OrjsonRoute)

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]


def _one_or_many(value):
    """A scalar bound applies to every axis: accept it as a one-element list."""
    return [value] if isinstance(value, (int, float)) and not isinstance(value, bool) else value


# K_v / K_a: one number for every axis or one per axis (validated as a list, so errors name the element)
Bounds = Annotated[
    list[PositiveFloat], Field(min_length=1, max_length=MAX_JOINTS), BeforeValidator(_one_or_many),
    WithJsonSchema({"anyOf": [{"type": "number", "exclusiveMinimum": 0},
                              {"type": "array", "items": {"type": "number", "exclusiveMinimum": 0},
                               "minItems": 1, "maxItems": MAX_JOINTS}]}),
]


class JointTrajectoryIn(BaseModel):
    """A joint motion q0 → (via…) → qf under K_v, K_a: at minimum time, or ending at an imposed t_f."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [
        {"q0": [0, 0], "qf": [1, 4], "kv": [1, 2], "ka": [2, 2], "profile": "trapezoid", "tf": 5.0, "dt": 0.01},
        {"robot": "planar_2r", "q0": [0, 0], "via": [[0.6, 0.2], [1.0, 1.4]], "qf": [0.2, 1.6], "dt": 0.01}]})
    robot: RobotRef | None = Field(None, description="optional: its joint limits give the default kv and ka")
    q0: JointVector = Field(description="start configuration, rad or m")
    qf: JointVector = Field(description="end configuration, rad or m (same length as q0)")
    kv: Bounds | None = Field(None, description="K_v > 0: one value for all axes or one per axis, rad/s or m/s; "
                                                "default: the robot's qd_max")
    ka: Bounds | None = Field(None, description="K_a > 0: one value or one per axis, rad/s² or m/s²; "
                                                "default: the robot's qdd_max")
    profile: Profile | None = Field(None, description="the law of each axis: trapezoid by default; with via points "
                                                      "only cubic (the C¹ piecewise cubic, also the default then)")
    synchronize: bool = Field(True, description="all axes start and end together (and share τ for the trapezoid); "
                                                "an imposed t_f or via points need it true")
    tf: PositiveFloat | None = Field(None, description="imposed final time, s: every axis ends at t_f (a t_f shorter "
                                                       "than the minimum the bounds allow is a 422 that says why and "
                                                       "names that minimum); default: the minimum time")
    via: Annotated[list[JointVector], Field(max_length=MAX_JOINT_VIA_POINTS)] = Field(
        default_factory=list, description=f"joint-space via points q_1 … q_k passed without stopping (at most "
                                          f"{MAX_JOINT_VIA_POINTS}): q and q̇ continuous, q̇ the mean of the adjacent "
                                          "slopes (0 where an axis turns back), the whole path run at the fastest "
                                          "time scale within K_v, K_a (or at the imposed t_f)")
    dt: PositiveFloat | None = Field(
        None, description=f"sampling step, s; at most {MAX_SAMPLES} samples and at most {MAX_TRAJECTORY_VALUES} "
                          "values (samples × axes) in each of q, qd, qdd (a finer step is a 422 that names the "
                          "step that fits); default: about 1000 samples")


class AxisOut(BaseModel):
    model_config = ConfigDict(populate_by_name=True)
    lambda_: float = Field(alias="lambda", description="peak |q̇| / K_v")
    gamma: float = Field(description="peak |q̈| / K_a")
    tf_min: float = Field(description="minimum time of this axis alone, s")
    triangular: bool = Field(description="trapezoid only: K_v is never reached")
    tau: float | None = Field(description="switching time of this axis, s (null for polynomials)")
    tf: float = Field(description="end of this axis's motion, s")
    delta: float = Field(description="q_f − q_0, rad or m")


class JointTrajectoryOut(BaseModel):
    tf: float = Field(description="final time, s")
    tf_min: float = Field(description="the shortest t_f K_v and K_a allow for this motion, s (= tf unless imposed)")
    via_times: list[float] = Field(description="when each via point is passed, s (empty without via points)")
    tau: float | None = Field(description="switching time (shared when synchronised; of the slowest axis "
                                          "otherwise), s; null for polynomials")
    profile: str = Field(description="the law used: cubic, quintic or trapezoid")
    synchronized: bool = Field(description="all axes start and end together")
    case: str | None = Field(description='"equal_tau" or "general" for a synchronised minimum-time trapezoid, '
                                         '"imposed" for an imposed t_f, "via" with via points')
    switching_times: list[float] = Field(description="times where the trapezoid's phases change (end of acceleration, start of deceleration), s")
    dt: float = Field(description="sampling step, s")
    t: list[float] = Field(description="sample times, s")
    q: list[list[float]] = Field(description="one row per sample")
    qd: list[list[float]] = Field(description="q̇ per sample, rad/s or m/s")
    qdd: list[list[float]] = Field(description="q̈ per sample, rad/s² or m/s²")
    axes: list[AxisOut] = Field(description="per axis: its own law's figures (D, τ, t_f, peak speed)")


@router.post("/joint", response_model=JointTrajectoryOut)
def joint(req: JointTrajectoryIn) -> NumpyJSONResponse:
    """Cubic, quintic or trapezoidal joint motion with the minimum final time respecting K_v and K_a, or ending
    at an imposed t_f; through joint-space via points, the C¹ piecewise cubic (ch. 8)."""
    robot = resolve_robot(req.robot) if req.robot is not None else None
    if robot is None:
        for name in ("kv", "ka"):
            if getattr(req, name) is None:
                raise ModelInputError(name, "required when no robot is given")
    traj: JointTrajectory | ViaTrajectory
    if req.via:
        if req.profile not in (None, "cubic"):
            raise ModelInputError("profile", "via points are joined by the C¹ piecewise cubic: send profile "
                                             "'cubic' or leave it out")
        if not req.synchronize:
            raise ModelInputError("synchronize", "every axis passes each via point at the same time: leave "
                                                 "synchronize true")
        traj = (robot_via_trajectory(robot, req.q0, req.via, req.qf, req.kv, req.ka, req.tf) if robot is not None
                else via_trajectory(req.q0, req.via, req.qf, req.kv, req.ka, req.tf))
    else:
        profile = req.profile or "trapezoid"
        traj = (robot_joint_trajectory(robot, req.q0, req.qf, req.kv, req.ka, profile, req.synchronize, req.tf)
                if robot is not None else joint_trajectory(req.q0, req.qf, req.kv, req.ka, profile,
                                                           req.synchronize, req.tf))
    dt = req.dt if req.dt is not None else default_step(traj.tf)
    s = traj.sample(dt)
    return NumpyJSONResponse(out(JointTrajectoryOut, traj, dt=dt, t=s.t, q=s.q, qd=s.qd, qdd=s.qdd,
                                 axes=[out(AxisOut, a, lambda_=a.lam) for a in traj.axes]))


# --- Cartesian ------------------------------------------------------------------------------------------



class PoseIn(BaseModel):
    """A tool pose (world → tool), given by exactly one of: a configuration q (through the forward model),
    a 4×4 T, or a position with an optional orientation (default: the start's orientation)."""

    model_config = ConfigDict(extra="forbid")
    q: JointVector | None = Field(None, description="configuration, rad or m")
    T: Matrix4 | None = Field(None, description="4×4 world → tool")
    position: Vec3 | None = Field(None, description="tool point, m")
    orientation: OrientationIn | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> "PoseIn":
        given = [k for k in ("q", "T", "position") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of q, T or position")
        if self.orientation is not None and self.position is None:
            raise ValueError("orientation goes with position")
        return self


class CartesianTrajectoryIn(BaseModel):
    """Straight lines of the tool point start → via… → goal with constant-acceleration blends, the orientation
    interpolated by the axis-angle of R_startᵀ·R_goal; every sample converted to q by the inverse models."""

    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    start: PoseIn
    goal: PoseIn
    via: Annotated[list[Vec3], Field(max_length=MAX_VIA_POINTS)] = Field(
        default_factory=list, description="via points of the tool point, m (passed near, with blends)")
    vmax: PositiveFloat = Field(description="V_M: speed bound of the tool point, m/s")
    amax: PositiveFloat = Field(description="A_M: acceleration bound of the tool point, m/s²")
    wmax: PositiveFloat = Field(1.0, description="angular speed bound of the orientation law, rad/s")
    wdmax: PositiveFloat = Field(1.0, description="angular acceleration bound of the orientation law, rad/s²")
    segment_speeds: Annotated[list[PositiveFloat], Field(max_length=MAX_VIA_POINTS + 1)] | None = Field(
        None, description="cruise speed of each segment (len(via) + 1 values ≤ vmax), m/s; default vmax")
    blend_distance: PositiveFloat | None = Field(
        None, description="d_1: blends start this far before each via point (default: the shortest blend "
                          "within amax, ΔT = |V_2 K_BC − V_1 K_AB| / A_M)")
    dt: PositiveFloat | None = Field(None, description=f"sampling step, s; at most {MAX_IK_SAMPLES} samples and at "
                                                        f"most {MAX_TRAJECTORY_VALUES} values (samples × joints, or "
                                                        "samples × 9 for the orientation) in each array; default: "
                                                        "about 200 samples")
    q0: JointVector | None = Field(None, description="configuration the first inverse solve starts from "
                                                     "(default: start.q, else the robot's home)")
    method: IKMethod | None = Field(None, description="inverse geometric method (default: analytic when "
                                                              "the robot has a closed form, else dls)")
    representation: Representation = Field("quaternion", description="representation of `orientation`")


class IssueOut(BaseModel):
    t: float = Field(description="first sample with the problem, s")
    t_end: float = Field(description="last consecutive sample with the problem, s")
    kind: Literal["out of reach", "joint limit", "near singularity", "joint speed", "iteration budget"] = Field(description="the problem")
    detail: str = Field(description="the problem at its first sample, in words")
    samples: int = Field(description="number of consecutive samples with the problem")


class CartesianTrajectoryOut(BaseModel):
    tf: float = Field(description="final time t_f, s")
    dt: float = Field(description="sampling step, s")
    switching_times: list[float] = Field(description="times where the tool point's speed law changes phase (accelerate, cruise, blend, decelerate), s")
    t: list[float] = Field(description="sample times, s")
    position: list[list[float]] = Field(description="tool point per sample, m")
    velocity: list[list[float]] = Field(description="tool point velocity per sample, m/s")
    orientation: list[list[float] | list[list[float]]] = Field(
        description="commanded tool orientation per sample, in `representation` (a robot whose task has no "
                    "orientation rows, e.g. a planar 2R, follows the position only)")
    representation: str = Field(description="the representation of `orientation`")
    q: list[list[float]] = Field(description="joint values per sample")
    converged: list[bool] = Field(description="per sample: the inverse geometric model reached the commanded pose")
    reachable: bool = Field(description="every sample was reached within the joint limits")
    issues: list[IssueOut] = Field(description="the problems met along the path (out of reach, joint limit, near singularity, joint speed, iteration budget), each with its time span")


def _pose(robot: Robot, pose: PoseIn, name: str, R_default: np.ndarray) -> np.ndarray:
    orientation = None if pose.orientation is None else (pose.orientation.representation, pose.orientation.value)
    return path_pose(robot, name, pose.q, pose.T, pose.position, orientation, R_default)


@router.post("/cartesian", response_model=CartesianTrajectoryOut)
def cartesian(req: CartesianTrajectoryIn) -> NumpyJSONResponse:
    """Task-space motion of the tool, sampled and converted to joint values; unreachable samples, joint
    limits, singularities and joint-speed jumps are reported in ``issues`` (200 with ``reachable: false``)."""
    robot = resolve_robot(req.robot)
    q0 = initial_configuration(robot, req.q0, req.start.q)
    T_start = _pose(robot, req.start, "start", tool_transform(robot, q0)[:3, :3])
    T_goal = _pose(robot, req.goal, "goal", T_start[:3, :3])
    traj = task_trajectory(T_start, T_goal, req.via, req.vmax, req.amax, req.wmax, req.wdmax, req.blend_distance,
                           req.segment_speeds)
    dt = req.dt if req.dt is not None else default_step(traj.tf, CARTESIAN_SAMPLES)
    s = sample_joint_path(robot, traj, dt, q0=q0, method=req.method)
    return NumpyJSONResponse(out(CartesianTrajectoryOut, s, tf=traj.tf, dt=dt, switching_times=traj.switching_times,
                                 orientation=[matrix_to(req.representation, R).value for R in s.rotation],
                                 representation=req.representation))
