"""Pydantic schemas shared by several routers: the robot reference and its inline description, and the named
choices of the models (written out so that type checkers read them; tests/api/test_contract.py holds each
equal to the model's own tuple)."""
from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag

from server.models.core.limits import MAX_JOINTS

FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
#: The orientation representations of server.models.core.spatial.REPRESENTATIONS (kept equal by a test).
Representation = Literal["matrix", "bryant", "euler_zxz", "rpy", "axis_angle", "quaternion", "partial_cosines"]
#: The task rows of server.models.arm.differential.TASKS.
Task = Literal["full", "position_yaw", "position", "planar_pose", "planar"]
#: The MGI methods of server.models.arm.inverse_geometric.METHODS.
IKMethod = Literal["analytic", "newton", "gradient", "pinv", "dls"]
#: The MDI methods and named secondary objectives of server.models.arm.differential.
MDIMethod = Literal["inverse", "pinv", "weighted", "dls"]
SecondaryObjective = Literal["joint_limits", "manipulability"]
#: The joint motion laws of server.models.arm.trajectory_joint.PROFILES.
Profile = Literal["cubic", "quintic", "trapezoid"]
#: The joint controllers and integrators of server.models.arm.dynamics.
ControlKind = Literal["zero", "constant", "gravity", "pd", "computed_torque"]
Integrator = Literal["rk4", "semi_implicit"]
#: The mobile robots' controllers of server.models.mobile.control.KINDS.
MobileControllerKind = Literal["path_following", "tracking", "posture", "pure_pursuit"]
Vec3 = Annotated[list[FiniteFloat], Field(min_length=3, max_length=3)]
Matrix3 = Annotated[list[Vec3], Field(min_length=3, max_length=3)]
#: A 4×4 homogeneous matrix, row-major.
Matrix4 = Annotated[list[Annotated[list[FiniteFloat], Field(min_length=4, max_length=4)]], Field(min_length=4, max_length=4)]
#: One value per joint (q, q̇, q̈, τ, …): rad or m (and their rates) per joint.
JointVector = Annotated[list[FiniteFloat], Field(min_length=1, max_length=MAX_JOINTS)]


class OrientationIn(BaseModel):
    """An orientation given by its representation's name and values."""

    model_config = ConfigDict(extra="forbid")
    representation: Representation = Field(description="the representation of `value`")
    value: list[FiniteFloat] | list[list[FiniteFloat]] = Field(description="its values (a 3×3 list for matrix)")


class Placement(BaseModel):
    """A fixed transform, URDF style: translation then roll-pitch-yaw (R = Rz(yaw)·Ry(pitch)·Rx(roll))."""

    model_config = ConfigDict(extra="forbid")
    xyz: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="translation, m")
    rpy: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="[roll, pitch, yaw], rad")


class JointIn(BaseModel):
    """One row of the DHM table: T_{i-1,i} = Rot(x, α_{i-1})·Trans(x, a_{i-1})·Rot(z, θ_i)·Trans(z, r_i)."""

    model_config = ConfigDict(extra="forbid")
    name: str | None = Field(description="the joint's name (default q1, q2, …)", default=None, max_length=64)
    sigma: Literal[0, 1] = Field(description="0 revolute (q adds to θ_i), 1 prismatic (q adds to r_i)")
    a: FiniteFloat = Field(0.0, description="a_{i-1}, m")
    alpha: FiniteFloat = Field(0.0, description="α_{i-1}, rad")
    r: FiniteFloat = Field(0.0, description="r_i (constant part), m")
    theta: FiniteFloat = Field(0.0, description="θ_i (constant part), rad")
    q_min: FiniteFloat | None = Field(None, description="lower joint limit, rad or m")
    q_max: FiniteFloat | None = Field(None, description="upper joint limit, rad or m")
    qd_max: FiniteFloat | None = Field(None, gt=0, description="K_v, rad/s or m/s")
    qdd_max: FiniteFloat | None = Field(None, gt=0, description="K_a, rad/s² or m/s²")
    mass: FiniteFloat | None = Field(None, ge=0, description="link mass, kg")
    com: Vec3 | None = Field(None, description="centre of mass in R_i, m")
    inertia: Matrix3 | None = Field(None, description="inertia about the centre of mass, R_i axes, kg·m²")
    fv: FiniteFloat = Field(0.0, ge=0, description="viscous friction F_v, N·m·s/rad or N·s/m")
    fs: FiniteFloat = Field(0.0, ge=0, description="Coulomb friction F_s, N·m or N")


_READ_ONLY = "read-only, as GET /v1/robots/{id} answers it: accepted and ignored"


class RobotIn(BaseModel):
    """An inline robot: a serial chain of DHM joints, with optional base and tool transforms. The answer of
    GET /v1/robots/{id} is one as it stands (its id, source, dof, structure and description are ignored)."""

    model_config = ConfigDict(extra="forbid")
    name: str = Field("robot", description="the robot's name, shown in answers", max_length=64)
    joints: list[JointIn] = Field(description="the DHM table, one row per joint from the base", min_length=1, max_length=MAX_JOINTS)
    base: Placement | None = Field(None, description="world → R_0")
    tool: Placement | None = Field(None, description="R_n → R_{n+1} (tool frame)")
    # GET /v1/robots/{id} answers these beside the description; taken back and ignored, so that its answer
    # posts back as an inline robot unchanged (exclude: they never reach the model)
    id: str | None = Field(None, max_length=200, exclude=True, description=_READ_ONLY)
    source: str | None = Field(None, max_length=200, exclude=True, description=_READ_ONLY)
    dof: int | None = Field(None, exclude=True, description=_READ_ONLY)
    structure: str | None = Field(None, max_length=MAX_JOINTS, exclude=True, description=_READ_ONLY)
    description: str | None = Field(None, max_length=10_000, exclude=True, description=_READ_ONLY)


def _robot_kind(value: Any) -> str:
    return "id" if isinstance(value, str) else "inline"


RobotRef = Annotated[
    Annotated[str, Tag("id")] | Annotated[RobotIn, Tag("inline")],
    Discriminator(_robot_kind),
    Field(description="a preset id (GET /v1/robots) or an inline DHM description", examples=["planar_2r"]),
]
