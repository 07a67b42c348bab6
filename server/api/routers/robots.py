"""Robot presets: list them, read one's description, export it as URDF."""
from __future__ import annotations

from fastapi import APIRouter, HTTPException
from fastapi.responses import Response
from pydantic import BaseModel

from server.api.responses import NumpyJSONResponse
from server.models.robot import UnknownRobotError, list_presets, load_robot
from server.models.urdf import robot_to_urdf

router = APIRouter(prefix="/v1/robots", tags=["robots"])


class RobotSummary(BaseModel):
    id: str
    name: str
    dof: int
    joints: str
    source: str
    description: str = ""


def _robot(robot_id: str):
    try:
        return load_robot(robot_id)
    except UnknownRobotError as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from exc


@router.get("", response_model=list[RobotSummary])
def robots() -> NumpyJSONResponse:
    """The presets of the course: id, name, number of joints, joint types ("RRPRRR"), source."""
    return NumpyJSONResponse(list_presets())


@router.get("/{robot_id}")
def robot(robot_id: str) -> NumpyJSONResponse:
    """The full description (DHM table, limits, inertial parameters, base and tool), usable inline."""
    r = _robot(robot_id)
    return NumpyJSONResponse({"id": robot_id, "source": r.source, "dof": r.dof, "structure": r.structure,
                              "description": r.description, **r.to_dict()})


@router.get("/{robot_id}/urdf", response_class=Response, responses={200: {"content": {"application/xml": {}}}})
def robot_urdf(robot_id: str) -> Response:
    """The robot exported as URDF (link_i carries R_i; pinocchio's model of it has the same forward model)."""
    return Response(robot_to_urdf(_robot(robot_id)), media_type="application/xml")
