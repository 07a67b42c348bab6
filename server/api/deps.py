"""Turning request fields into model objects, with the API's error semantics."""
from __future__ import annotations

from fastapi import HTTPException
from starlette.concurrency import run_in_threadpool

from server.api.schemas import RobotIn
from server.models.core.errors import ModelInputError
from server.models.presets import UnknownRobotError
from server.models.robot import Robot, robot_from_dict
from server.storage import is_saved_id, load_robot


def resolve_robot(ref: str | RobotIn, field: str = "robot") -> Robot:
    """A preset/saved id → its Robot (404 when unknown); an inline description → a validated Robot (422)."""
    if isinstance(ref, str):
        try:
            return load_robot(ref)
        except UnknownRobotError as exc:
            raise HTTPException(status_code=404, detail=f"{exc}; GET /v1/robots lists the presets") from exc
    try:
        return robot_from_dict(ref.model_dump(exclude_none=True))
    except ModelInputError as exc:
        raise ModelInputError(f"{field}.{exc.field}" if exc.field else field, exc.reason) from exc


async def robot_of(ref: str | RobotIn, field: str = "robot") -> Robot:
    """:func:`resolve_robot` for a handler on the event loop: a saved robot is read from the store in a worker
    thread (the store may be a PostgreSQL server away); a preset (in memory) or an inline robot (at most
    MAX_JOINTS rows, checked in microseconds) is built here."""
    if isinstance(ref, str) and is_saved_id(ref):
        return await run_in_threadpool(resolve_robot, ref, field)
    return resolve_robot(ref, field)
