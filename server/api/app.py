"""The FastAPI application: ``create_app()`` builds it, ``app`` is the module-level instance
(``uvicorn server.api.app:app``)."""
from __future__ import annotations

import math
import re
from typing import Any

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field

from server import __version__
from server.api.limits import MAX_BODY_BYTES, BodySizeLimit
from server.api.responses import NumpyJSONResponse, out
from server.api.routers import ROUTERS
from server.models.core.errors import ModelInputError

_INDEX = re.compile(r"\[(\d+)\]")


class HealthOut(BaseModel):
    status: str = Field(description='"ok" when the service answers')
    version: str


def _loc(field: str) -> list[str | int]:
    """"robot.joints[2].sigma" → ["body", "robot", "joints", 2, "sigma"] (FastAPI's own loc style)."""
    loc: list[str | int] = ["body"]
    for part in field.split("."):
        name, *indices = _INDEX.split(part)
        if name:
            loc.append(name)
        loc.extend(int(i) for i in indices if i)
    return loc


# Starlette types a handler as taking any Exception; each is registered for its own class only.
async def _model_input_error(_: Request, exc: Exception) -> JSONResponse:
    if not isinstance(exc, ModelInputError):
        raise exc
    return JSONResponse(
        status_code=422,
        content={"detail": [{"loc": _loc(exc.field), "msg": exc.reason, "type": "value_error"}]},
    )


def _json_safe(value: Any) -> Any:
    """Echoed inputs may hold NaN or ±inf (Python's JSON parser accepts them): show them as text."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


async def _request_validation_error(_: Request, exc: Exception) -> JSONResponse:
    if not isinstance(exc, RequestValidationError):
        raise exc
    errors = [{k: v for k, v in error.items() if k != "ctx"} for error in exc.errors()]
    return JSONResponse(status_code=422, content={"detail": _json_safe(jsonable_encoder(errors))})


def create_app() -> FastAPI:
    """Build the REST API: every router of ``server.api.routers.ROUTERS``, errors as 4xx, a body-size bound."""
    app = FastAPI(
        title="Robot Modeling Lab",
        version=__version__,
        description=(
            "The models of the course *Modélisation robotique II* as a REST API. SI units and radians; "
            "matrices are row-major nested lists; `T` is a 4×4 homogeneous matrix (world → tool). "
            "Malformed requests get a 422 naming the field; a valid question without a solution gets a 200 "
            "that says so (`converged: false`, `reachable: false`, ...)."
        ),
        default_response_class=NumpyJSONResponse,
    )
    app.add_exception_handler(ModelInputError, _model_input_error)
    app.add_exception_handler(RequestValidationError, _request_validation_error)

    app.add_middleware(BodySizeLimit, max_bytes=MAX_BODY_BYTES)

    @app.get("/health", tags=["service"], response_model=HealthOut)
    def health() -> NumpyJSONResponse:
        """Liveness probe: the service answers and says its version."""
        return NumpyJSONResponse(out(HealthOut, None, status="ok", version=__version__))

    for router in ROUTERS:
        app.include_router(router)
    return app


app = create_app()
