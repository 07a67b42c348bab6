"""Robots: list the presets, read one's description, export it as URDF; save a robot (inline or URDF) in the
durable store and delete it with the owner token returned at save."""
from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Header, HTTPException, Path, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field
from starlette.concurrency import run_in_threadpool

from server.api.deps import resolve_robot
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import JointIn, Placement, RobotIn
from server.models.core.limits import MAX_URDF_BYTES
from server.models.presets import UnknownRobotError, list_presets
from server.models.robot import Robot
from server.models.urdf import robot_from_urdf, robot_to_urdf
from server.storage import NotOwner, QuotaExceeded, RobotTooLarge, default_store, load_robot

#: Seconds a client over its hourly save quota is told to wait (Retry-After).
QUOTA_RETRY_AFTER_S = 600

#: The path parameter of a robot.
RobotId = Annotated[str, Path(description="a preset id (GET /v1/robots) or a saved robot's id")]

router = APIRouter(prefix="/v1/robots", tags=["robots"], route_class=OrjsonRoute)


class RobotSummary(BaseModel):
    id: str = Field(description="the preset id, usable as `robot` in any request")
    name: str = Field(description="the robot's name")
    dof: int = Field(description="number of joints n")
    joints: str = Field(description='joint types, e.g. "RRPRRR"')
    source: str = Field(description='"preset" or "urdf" (a URDF preset)')
    description: str = Field("", description="what the robot is, in words")


class SaveRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotIn


class Saved(BaseModel):
    id: str = Field(description="use it as `robot` in any request, like a preset id")
    name: str = Field(description="the robot's name")
    dof: int = Field(description="number of joints n")
    joints: str = Field(description='joint types, e.g. "RRPRRR"')
    token: str = Field(description="the owner key: shown once, here; send it as `X-Robot-Token` to "
                                   "`DELETE /v1/robots/{id}` to delete the robot (only its hash is kept)")


class RobotOut(BaseModel):
    """A robot's full description; its name, joints, base and tool are the inline form (RobotIn) accepted back."""

    id: str = Field(description="the preset or saved id")
    source: str = Field(description='"preset", "urdf" (a URDF preset), "saved" or "exercise"')
    dof: int = Field(description="number of joints n")
    structure: str = Field(description='joint types, e.g. "RRPRRR"')
    description: str = Field(description="what the robot is, in words")
    name: str = Field(description="the robot's name")
    joints: list[JointIn] = Field(description="the DHM table (optional cells present only when set)")
    base: Placement = Field(description="world → R_0")
    tool: Placement = Field(description="R_n → R_{n+1} (tool frame)")


def _client(request: Request) -> str:
    """Whom the save quota counts: the request's client address."""
    return request.client.host if request.client else "unknown"


def _saved(robot: Robot, request: Request) -> NumpyJSONResponse:
    try:
        saved = default_store().save(robot, _client(request))
    except RobotTooLarge as exc:
        raise HTTPException(status_code=413, detail=exc.reason) from exc
    except QuotaExceeded as exc:
        raise HTTPException(status_code=429, detail=exc.reason,
                            headers={"Retry-After": str(QUOTA_RETRY_AFTER_S)}) from exc
    return NumpyJSONResponse(out(Saved, saved.robot, joints=saved.robot.structure, token=saved.token),
                             status_code=201)


_SAVE_ERRORS: dict[int | str, dict[str, object]] = {
    413: {"description": "the robot's description is over the store's size bound"},
    429: {"description": "this client's hourly save quota is used up (see Retry-After)"},
}


@router.post("", response_model=Saved, status_code=201, responses=_SAVE_ERRORS)
def save(req: SaveRequest, request: Request) -> NumpyJSONResponse:
    """Save an inline DHM description under an unguessable id, durably (shared by every API process); the
    answer's `token` deletes it. Saves per client address are bounded per hour."""
    return _saved(resolve_robot(req.robot), request)


def urdf_text(body: bytes) -> str:
    """The text of an uploaded URDF: UTF-8 (a BOM allowed); a 413 over the size bound, a 422 naming the problem
    for any other encoding (UTF-16 included) or for an empty body."""
    if len(body) > MAX_URDF_BYTES:
        raise HTTPException(status_code=413, detail=f"a URDF upload is at most {MAX_URDF_BYTES} bytes")
    if not body.strip():
        raise _urdf_error("missing", "the body is empty; send the URDF document itself")
    if body[:2] in (b"\xff\xfe", b"\xfe\xff") or b"\x00" in body[:1000]:
        raise _urdf_error("string_unicode", "a URDF upload must be UTF-8; this one looks like UTF-16")
    try:
        return body.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise _urdf_error("string_unicode", f"a URDF upload must be UTF-8; byte {exc.start} is not") from None


def _urdf_error(kind: str, msg: str) -> RequestValidationError:
    return RequestValidationError([{"type": kind, "loc": ("body",), "msg": msg, "input": ""}])


@router.post("/urdf", response_model=Saved, status_code=201, responses=_SAVE_ERRORS,
             openapi_extra={"requestBody": {"required": True, "content": {"application/xml": {
                 "schema": {"type": "string", "maxLength": MAX_URDF_BYTES}}}}})
async def save_urdf(request: Request) -> NumpyJSONResponse:
    """Upload a URDF serial chain (at most 2 MB, UTF-8); it is converted to a DHM table and saved under an id
    (as `POST /v1/robots`)."""
    # the body is read here, not declared, so that its bytes are decoded by urdf_text (its errors named)
    urdf = urdf_text(await request.body())
    robot = await run_in_threadpool(robot_from_urdf, urdf)
    return await run_in_threadpool(_saved, robot, request)


@router.delete("/{robot_id}", status_code=204, response_class=Response,
               responses={403: {"description": "the token is not the owner's"},
                          404: {"description": "no saved robot has this id"}})
def delete(robot_id: RobotId, x_robot_token: str = Header(..., max_length=200,
                                                       description="the `token` returned when it was saved")) -> Response:
    """Delete a saved robot; only its owner can (the token of its save). Presets cannot be deleted."""
    try:
        default_store().delete(robot_id, x_robot_token)
    except NotOwner as exc:
        raise HTTPException(status_code=403, detail=exc.reason) from exc
    except UnknownRobotError as exc:
        raise HTTPException(status_code=404, detail=f"no saved robot {robot_id[:100]!r}") from exc
    return Response(status_code=204)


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
def robot(robot_id: RobotId) -> NumpyJSONResponse:
    """The full description (DHM table, limits, inertial parameters, base and tool): the whole answer is usable
    as an inline `robot` in any request (its id, source, dof, structure and description are read-only there,
    and ignored)."""
    r = _robot(robot_id)
    return NumpyJSONResponse(out(RobotOut, r, id=robot_id, **r.to_dict()))


@router.get("/{robot_id}/urdf", response_class=Response, responses={200: {"content": {"application/xml": {}}}})
def robot_urdf(robot_id: RobotId) -> Response:
    """The robot exported as URDF (link_i carries R_i; pinocchio's model of it has the same forward model)."""
    return Response(robot_to_urdf(_robot(robot_id)), media_type="application/xml")
