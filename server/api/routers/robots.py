"""Robot presets: list them, read one's description, export it as URDF."""
from __future__ import annotations

from fastapi import APIRouter, Body, HTTPException
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field

from server.api.deps import resolve_robot
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import JointIn, Placement, RobotIn
from server.models.core.limits import MAX_URDF_BYTES
from server.models.presets import UnknownRobotError, list_presets
from server.models.robot import Robot
from server.models.urdf import robot_from_urdf, robot_to_urdf
from server.storage import load_robot, save_robot

router = APIRouter(prefix="/v1/robots", tags=["robots"], route_class=OrjsonRoute)


class RobotSummary(BaseModel):
    id: str
    name: str
    dof: int
    joints: str
    source: str
    description: str = ""


class SaveRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotIn


class Saved(BaseModel):
    id: str = Field(description="use it as `robot` in any request, like a preset id")
    name: str
    dof: int
    joints: str = Field(description='joint types, e.g. "RRPRRR"')


class RobotOut(BaseModel):
    """A robot's full description; its name, joints, base and tool are the inline form (RobotIn) accepted back."""

    id: str
    source: str
    dof: int
    structure: str = Field(description='joint types, e.g. "RRPRRR"')
    description: str
    name: str
    joints: list[JointIn] = Field(description="the DHM table (optional cells present only when set)")
    base: Placement = Field(description="world → R_0")
    tool: Placement = Field(description="R_n → R_{n+1} (tool frame)")


def _saved(robot: Robot) -> NumpyJSONResponse:
    saved = save_robot(robot)
    return NumpyJSONResponse(out(Saved, saved, joints=saved.structure), status_code=201)


@router.post("", response_model=Saved, status_code=201)
def save(req: SaveRequest) -> NumpyJSONResponse:
    """Save an inline DHM description under an id (kept in memory by this server, the 256 latest)."""
    return _saved(resolve_robot(req.robot))


@router.post("/urdf", response_model=Saved, status_code=201,
             openapi_extra={"requestBody": {"content": {"application/xml": {"schema": {"type": "string"}}}}})
def save_urdf(urdf: str = Body(..., media_type="application/xml", max_length=MAX_URDF_BYTES)) -> NumpyJSONResponse:
    """Upload a URDF serial chain (at most 2 MB); it is converted to a DHM table and saved under an id."""
    return _saved(robot_from_urdf(urdf))


def _robot(robot_id: str) -> Robot:
    try:
        return load_robot(robot_id)
    except UnknownRobotError as exc:
        raise HTTPException(status_code=404, detail=f"{exc}; GET /v1/robots lists the presets") from exc


@router.get("", response_model=list[RobotSummary])
def robots() -> NumpyJSONResponse:
    """The presets of the course: id, name, number of joints, joint types ("RRPRRR"), source."""
    return NumpyJSONResponse([out(RobotSummary, None, **summary) for summary in list_presets()])


@router.get("/{robot_id}", response_model=RobotOut)
def robot(robot_id: str) -> NumpyJSONResponse:
    """The full description (DHM table, limits, inertial parameters, base and tool), usable inline."""
    r = _robot(robot_id)
    return NumpyJSONResponse(out(RobotOut, r, id=robot_id, **r.to_dict()))


@router.get("/{robot_id}/urdf", response_class=Response, responses={200: {"content": {"application/xml": {}}}})
def robot_urdf(robot_id: str) -> Response:
    """The robot exported as URDF (link_i carries R_i; pinocchio's model of it has the same forward model)."""
    return Response(robot_to_urdf(_robot(robot_id)), media_type="application/xml")
