"""The batch operations' bodies and their work: /v1/fk/batch, /v1/jacobian/batch and /v1/ik/batch.

Each ``*_reply`` function takes the request's raw body and headers and returns the whole answer (a JSON one as
the pieces of its text, server.api.responses.JSONPieces): decoding, validation (as arrays: server.api.arrays),
the model and the encoding, in the batch worker process that server.api.offload runs it in, or in a thread of
the API process where compiled passes do all of it (``fk_batch_npy_reply``, ``fk_batch_compiled_reply``). A
JSON body names its robot; an ``application/x-npy`` body is the array alone (``?robot=<id>``), and
``Accept: application/x-npy`` answers the array as .npy (server.api.npy).
This module imports no router: a worker process loads it, the models and nothing else.
"""
from __future__ import annotations

from typing import Annotated

import numpy as np
from fastapi import Response
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

from server.api.arrays import documented_as, read_as_array
from server.api.deps import resolve_robot
from server.api.npy import NpyResponse, is_npy, json_body, needed_query, npy_answer, read_npy
from server.api.responses import JSONPieces, PiecesResponse, out
from server.api.routing import JsonBody
from server.api.schemas import FiniteFloat, IKMethod, JointVector, Matrix4, RobotRef, Task
from server.models.arm.batch import inverse_batch, jacobians
from server.models.arm.geometric import check_configurations, forward_batch
from server.models.core.limits import MAX_BATCH, MAX_IK_BATCH, MAX_ITERATIONS, MAX_JOINTS, MAX_RESTARTS
from server.models.robot import Robot

_CONFIGURATIONS = Annotated[list[JointVector], Field(min_length=1, max_length=MAX_BATCH)]
_TARGETS = Annotated[list[Matrix4], Field(min_length=1, max_length=MAX_IK_BATCH)]
_Q_SIZES = ((1, MAX_BATCH), (1, MAX_JOINTS))
_TARGET_SIZES = ((1, MAX_IK_BATCH), (4, 4), (4, 4))
#: Configurations of one batch, read as one (m, n) array.
Configurations = Annotated[np.ndarray, read_as_array(_CONFIGURATIONS, _Q_SIZES), documented_as(_CONFIGURATIONS)]
#: Target frames of one batched MGI, read as one (m, 4, 4) array.
Targets = Annotated[np.ndarray, read_as_array(_TARGETS, _TARGET_SIZES), documented_as(_TARGETS)]


class ConfigurationsRequest(BaseModel):
    """The body of /v1/fk/batch and /v1/jacobian/batch: a robot and its configurations."""

    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    q: Configurations = Field(description=f"one configuration per row, at most {MAX_BATCH}",
                              examples=[[[0.0, 0.0], [0.3, -0.5]]])


class FKBatchResponse(BaseModel):
    positions: list[list[float]] = Field(description="tool point per configuration, m")
    T: list[list[list[float]]] = Field(description="world → tool frame per configuration, 4×4")


class JacobianBatchResponse(BaseModel):
    J: list[list[list[float]]] = Field(description="per configuration, the geometric J (6 × n) of the tool point "
                                       "O_{n+1}, world axes, rows [v; ω] = v_x, v_y, v_z, ω_x, ω_y, ω_z")


class IKBatchRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot: RobotRef
    targets: Targets = Field(description=f"world → tool frames, 4×4 each, at most {MAX_IK_BATCH}")
    method: IKMethod | None = Field(None, description="as /v1/ik (default: analytic where it exists, else dls)")
    q0: JointVector | None = Field(None, description="the initial guess of every solve (default: the robot's home)")
    tolerance: FiniteFloat = Field(1e-9, gt=0, description="accepted ‖e‖ (m and rad) of a numeric method")
    max_iterations: int | None = Field(None, ge=1, le=MAX_ITERATIONS, description="per attempt")
    restarts: int = Field(0, ge=0, le=MAX_RESTARTS, description="random restarts of each numeric solve")
    task: Task | None = Field(None, description="coordinates to match, as /v1/ik (default: the full pose)")


class IKBatchResponse(BaseModel):
    q: list[list[float]] = Field(description="per target, the solution (a closed form's nearest q0; a numeric "
                                 "solve's last iterate where it did not converge), rad or m")
    converged: list[bool] = Field(description="per target, reached within the tolerance")
    error: list[float] = Field(description="per target, ‖e‖ on the task rows at q, m and rad")
    iterations: list[int] = Field(description="per target, numeric iterations (0 for a closed form)")
    method: IKMethod = Field(description="the method used")
    task: Task = Field(description="the task solved")


_CONFIGURATIONS_BODY = JsonBody(TypeAdapter(ConfigurationsRequest), arrays={"q": _Q_SIZES})
_IK = JsonBody(TypeAdapter(IKBatchRequest), arrays={"targets": _TARGET_SIZES})


def _configurations(body: bytes, content_type: str | None, robot_id: str | None) -> tuple[Robot, np.ndarray]:
    if is_npy(content_type):
        return resolve_robot(needed_query(robot_id, "robot", "an application/x-npy body")), read_npy(body)
    req = _CONFIGURATIONS_BODY.value(json_body(body, content_type, robot_id, "robot"))
    return resolve_robot(req.robot), req.q


def _compiled_configurations(body: bytes, content_type: str | None,
                             robot_id: str | None) -> tuple[Robot, np.ndarray] | None:
    """:func:`_configurations` when no step of it holds the GIL for long (an .npy body, or a JSON one whose
    configurations the compiled reader reads); None otherwise."""
    if is_npy(content_type):
        return _configurations(body, content_type, robot_id)
    req = _CONFIGURATIONS_BODY.compiled_value(json_body(body, content_type, robot_id, "robot"))
    return None if req is None else (resolve_robot(req.robot), req.q)


def fk_batch_compiled_reply(body: bytes, content_type: str | None, robot_id: str | None) -> Response | None:
    """/v1/fk/batch answered in JSON by compiled passes alone (the body read, the model, the answer written, none
    holding the GIL for long), for a thread of the API process; None where one would not be: the worker path."""
    configurations = _compiled_configurations(body, content_type, robot_id)
    if configurations is None:
        return None
    T = forward_batch(*configurations)
    answer = JSONPieces.compiled(out(FKBatchResponse, None, positions=T[:, :3, 3], T=T))
    return None if answer is None else PiecesResponse(answer)


def fk_batch_reply(body: bytes, content_type: str | None, accept: str | None,
                   robot_id: str | None) -> Response | JSONPieces:
    """/v1/fk/batch: the tool pose T (m, 4, 4) of each configuration (and its point, in JSON)."""
    robot, Q = _configurations(body, content_type, robot_id)
    if is_npy(accept):
        return _npy_poses(robot, Q)
    T = forward_batch(robot, Q)
    return JSONPieces.of(out(FKBatchResponse, None, positions=T[:, :3, 3], T=T))


def fk_batch_npy_reply(body: bytes, content_type: str | None, robot_id: str | None) -> Response:
    """/v1/fk/batch with ``Accept: application/x-npy``: the poses T (m, 4, 4) as .npy."""
    return _npy_poses(*_configurations(body, content_type, robot_id))


def _npy_poses(robot: Robot, Q: np.ndarray) -> Response:
    Q = check_configurations(robot, Q)                    # before the answer's bytes are allocated
    answer, T = npy_answer((len(Q), 4, 4))
    forward_batch(robot, Q, out=T)
    return NpyResponse(answer)


def jacobian_batch_reply(body: bytes, content_type: str | None, accept: str | None,
                         robot_id: str | None) -> Response | JSONPieces:
    """/v1/jacobian/batch: J (m, 6, n) at each configuration."""
    robot, Q = _configurations(body, content_type, robot_id)
    J = jacobians(robot, Q)
    return NpyResponse(J) if is_npy(accept) else JSONPieces.of(out(JacobianBatchResponse, None, J=J))


def ik_batch_reply(body: bytes, content_type: str | None) -> JSONPieces:
    """/v1/ik/batch: the MGI of each target frame (JSON in and out)."""
    req = _IK.value(json_body(body, content_type, None, "robot"))
    result = inverse_batch(resolve_robot(req.robot), req.targets, req.method, req.q0, req.tolerance,
                           req.max_iterations, req.restarts, req.task)
    return JSONPieces.of(out(IKBatchResponse, result))
