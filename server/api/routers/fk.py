"""Forward geometric model (MGD): one configuration with every frame, or a batch of tool poses."""
from __future__ import annotations

from fastapi import APIRouter, Request, Response
from pydantic import BaseModel, ConfigDict, Field
from starlette.concurrency import run_in_threadpool

from server.api.batches import (
    ConfigurationsRequest,
    FKBatchResponse,
    fk_batch_compiled_reply,
    fk_batch_npy_reply,
    fk_batch_reply,
)
from server.api.deps import robot_of
from server.api.npy import NPY_ANSWER, ROBOT_QUERY, is_npy, request_body
from server.api.offload import in_worker
from server.api.responses import NumpyJSONResponse, out
from server.api.routing import OrjsonRoute
from server.api.schemas import JointVector, Representation, RobotRef
from server.models.arm.geometric import forward, operational_coordinates

router = APIRouter(prefix="/v1", tags=["geometric"], route_class=OrjsonRoute)


class FKRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q: JointVector = Field(description="joint values q_i (rad for R, m for P)", examples=[[0.3, -0.5]])
    orientation: Representation = Field("rpy", description="representation of X_r in the answer")


class OrientationOut(BaseModel):
    representation: str = Field(description="the representation of `value`")
    value: list[float] | list[list[float]] = Field(description="the orientation's values (a 3×3 list for matrix), rad")
    singular: bool = Field(description="true at a singularity of the representation")
    note: str = Field(description="what was chosen at a singular case, else empty")


class FKResponse(BaseModel):
    T: list[list[float]] = Field(description="world → tool frame R_{n+1}, 4×4")
    T_0n: list[list[float]] = Field(description="T_{0,n} = T_{0,1}···T_{n-1,n}: R_0 → R_n, 4×4 (no base, no tool)")
    frames: list[list[list[float]]] = Field(description="frames[i]: world → R_{i+1} (the base times T_{0,i+1})")
    transforms: list[list[list[float]]] = Field(description="transforms[i] = T_{i,i+1}(q_{i+1})")
    position: list[float] = Field(description="X_p: the tool point in world coordinates, m")
    orientation: OrientationOut = Field(description="X_r in the requested representation")


@router.post("/fk", response_model=FKResponse)
async def fk(req: FKRequest) -> NumpyJSONResponse:
    """T_{0,n}(q), every frame and T_{i-1,i}, and the operational coordinates X = (X_p, X_r)."""
    robot = await robot_of(req.robot)
    model = forward(robot, req.q)
    position, orientation = operational_coordinates(model.T, req.orientation)
    return NumpyJSONResponse(out(FKResponse, model, position=position, orientation=orientation))


@router.post("/fk/batch", response_model=FKBatchResponse, responses=NPY_ANSWER,
             openapi_extra=request_body(ConfigurationsRequest, "Q, (m, n) float64: one configuration per row"))
async def fk_batch(request: Request, robot: str | None = ROBOT_QUERY) -> Response:
    """The tool pose for many configurations at once (one compiled loop): a JSON body, or an application/x-npy
    body (``?robot=<id>``); the answer as JSON, or as the (m, 4, 4) poses T in .npy with
    ``Accept: application/x-npy``.

    Where every step is a compiled pass that leaves the GIL (.npy in and out; or a JSON answer, its body .npy or
    a JSON one whose configurations the compiled reader reads, its arrays written by the compiled writer) the
    batch runs in a thread of this process, which spares the copies of the arrays to a worker process and
    back. Any other (a body the reader does not take: seconds of orjson and pydantic holding the GIL) runs in a
    batch worker."""
    body, content_type, accept = await request.body(), request.headers.get("content-type"), request.headers.get("accept")
    if is_npy(accept):
        if is_npy(content_type):
            return await run_in_threadpool(fk_batch_npy_reply, body, content_type, robot)
    elif (answer := await run_in_threadpool(fk_batch_compiled_reply, body, content_type, robot)) is not None:
        return answer
    return await in_worker(fk_batch_reply, body, content_type, accept, robot)
